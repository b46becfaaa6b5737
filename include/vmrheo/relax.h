/* vmrheo: relaxation dynamics of an unsheared tissue: overlap function Q(t),
 * mean squared displacement and relaxation time, from cell centres; the
 * recorder (vmr_relax_*) and the measurement protocol over p0 and
 * independent runs (vmr_relax_measure, vmr_relax_table_run). */
#ifndef VMRHEO_RELAX_H
#define VMRHEO_RELAX_H
#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How a cell's centre is defined. */
enum { VMR_CENTRE_VERTICES = 0, /* mean of its vertex positions */
       VMR_CENTRE_CENTROID = 1  /* area centroid of its polygon */ };

typedef struct vmr_relax vmr_relax;

/* A recorder of unwrapped cell centres for up to max_samples samples. */
VMR_API int vmr_relax_create(int ncells, int max_samples, int centre, vmr_relax **out);
VMR_API void vmr_relax_free(vmr_relax **r);

/* Record the centres of every cell now (time t). Centres are unwrapped by
 * adding each sample's minimum-image move, so samples must be close enough
 * that no centre moves half a box between two of them. */
VMR_API int vmr_relax_sample(vmr_relax *r, vmr_sim *s, double t);
VMR_API int vmr_relax_nsamples(const vmr_relax *r);

/* Q(t) = (1/N) sum_i w(|d_i(t)|) with w = 1 below cutoff, 0 above, and the
 * mean squared displacement, for lags on a logarithmic grid of about nlags
 * points (lag 0 first), each averaged over up to max_origins time origins
 * spread over the record. d_i is cell i's displacement minus the mean
 * displacement of all cells (centre-of-mass drift removed). Arrays of
 * length nlags; *n receives the number of lags filled. */
VMR_API int vmr_relax_compute(const vmr_relax *r, double cutoff, int nlags, int max_origins, double *t,
                              double *Q, double *msd, int *n);

/* First time at which Q falls to level, by linear interpolation in log t
 * between the bracketing lags; NaN when Q stays above level. */
VMR_API double vmr_relax_tau(const double *t, const double *Q, int n, double level);

/* ---- The measurement protocol (the paper's Fig. 3; `vmrheo relax`) ------
 *
 * One run: a prepared, unsheared tissue runs `equilibrate`, then `time`
 * while the centres are sampled every `sample_every` steps (widened so that
 * at most max_samples are taken), and Q(t), the MSD and tau come from the
 * record (vmr_relax_compute, vmr_relax_tau). A table repeats this for
 * `runs` independent tissues (seeds p.seed, p.seed + 1, ...) at each p0 and
 * gives the mean and the standard error over the runs. */

/* Options of the protocol; start from vmr_relax_opts_default(). */
typedef struct vmr_relax_opts {
    double equilibrate;  /* time run before the record starts, >= 0 (100) */
    double time;         /* recorded time, > 0 (1000) */
    long sample_every;   /* steps between samples, >= 1 (10) */
    int max_samples;     /* most samples of a record, >= 2 (20000) */
    double cutoff;       /* overlap cutoff a, > 0 (0.3) */
    int centre;          /* VMR_CENTRE_VERTICES or VMR_CENTRE_CENTROID (vertices) */
    int nlags;           /* points of the logarithmic lag grid, >= 2 (40) */
    int max_origins;     /* most time origins averaged per lag, >= 1 (64) */
    double tau_level;    /* tau: Q(tau) = tau_level (1/3) */
    /* polled after each sample when set: nonzero stops the run with
     * VMR_ERR_INTERRUPTED (user: stop_user) */
    int (*stop)(void *user);
    void *stop_user;
} vmr_relax_opts;

/* Fill o with the defaults above (those of `vmrheo relax`). */
VMR_API void vmr_relax_opts_default(vmr_relax_opts *o);

/* Check o; on failure the detail names the field. */
VMR_API int vmr_relax_opts_check(const vmr_relax_opts *o);

/* The curves of one run (arrays malloc'd, freed by vmr_relax_curve_free). */
typedef struct vmr_relax_curve {
    int n;               /* lags filled; t[0] = 0, Q[0] = 1, msd[0] = 0 */
    double *t, *Q, *msd; /* n values each */
    double tau;          /* first time Q falls to tau_level; NaN if it stays above */
    int samples;         /* centres recorded */
    long sample_every;   /* steps between them (after widening) */
} vmr_relax_curve;

/* One run from s as it is (prepared; its parameters, shear rate included,
 * are used unchanged): s is advanced by equilibrate + time and out receives
 * the curves (zeroed on failure). */
VMR_API int vmr_relax_measure(vmr_sim *s, const vmr_relax_opts *o, vmr_relax_curve *out);

/* Free the arrays of c and zero it. */
VMR_API void vmr_relax_curve_free(vmr_relax_curve *c);

/* Prepares the tissue of one run of a table: p is the table's parameters with
 * the run's p0 and seed, rate 0 and rate control; *out receives a tissue
 * ready for production (clock at 0). Returns 0 or a vmr_status. */
typedef int (*vmr_relax_prepare_fn)(const vmr_params *p, vmr_sim **out, void *user);

/* The result at one p0: mean and standard error over the runs. */
typedef struct vmr_relax_row {
    double p0;
    int n;                        /* lags common to all runs */
    double *t;                    /* n lag times (those of the last run) */
    double *Q, *Q_err, *msd, *msd_err; /* n values each; errors NaN for one run */
    double tau, tau_err;          /* over the runs whose Q reached tau_level (NaN: none / one) */
    int runs, runs_reached;
} vmr_relax_row;

/* Called before each run of a table (run 0-based, row NULL) and, with
 * run = runs and the completed row, after the last run of a p0. */
typedef void (*vmr_relax_progress_fn)(int ip0, double p0, int run, int runs, const vmr_relax_row *row,
                                      void *user);

/* A table of p0 rows (freed by vmr_relax_table_free). */
typedef struct vmr_relax_table {
    int nrows;
    vmr_relax_row *rows;
    double T;                     /* the temperature of the runs */
    vmr_relax_opts opts;          /* the options it was measured with */
} vmr_relax_table;

/* Measure `runs` tissues at each of the np0 shape indices p0[] (NULL with
 * np0 = 0: p->p0 alone). Run k at a p0 uses p with that p0, seed p->seed + k,
 * rate 0 under rate control, prepared by prepare (NULL: vmr_relax_prepare_default).
 * progress may be NULL. Stops at the first failure (that status; *out is empty). */
VMR_API int vmr_relax_table_run(const vmr_params *p, const double *p0, int np0, int runs,
                                const vmr_relax_opts *o, vmr_relax_prepare_fn prepare,
                                vmr_relax_progress_fn progress, void *user, vmr_relax_table *out);

/* The default preparation: the tessellation of p, FIRE to max|F| < 1e-8
 * (vmr_sim_minimize, at most 100000 iterations, not converging is no error)
 * and the clock reset. The CLI prepares with its hot run first. */
VMR_API int vmr_relax_prepare_default(const vmr_params *p, vmr_sim **out, void *user);

/* Free the rows of t and zero it. */
VMR_API void vmr_relax_table_free(vmr_relax_table *t);

/* Write the table as overlap_csv (p0,T,t,Q,Q_err,msd,msd_err,runs: one row
 * per p0 and lag) and relax_csv (p0,T,tau,tau_err,runs,runs_reached,cutoff,
 * time), each atomically; either path may be NULL. */
VMR_API int vmr_relax_table_write_csv(const vmr_relax_table *t, const char *overlap_csv, const char *relax_csv);

#ifdef __cplusplus
}
#endif
#endif
