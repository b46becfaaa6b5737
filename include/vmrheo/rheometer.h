/* vmrheo: the virtual rheometer's transient tests (docs/protocols.md):
 * creep and recovery, start-up of steady shear, step strain (stress
 * relaxation) and shear reversal.
 *
 * Each protocol runs its phases as checkpointed run segments
 * (vmrheo/segment.h) in subdirectories of its directory (creep: DIR/creep
 * and DIR/recovery; start-up: DIR/startup; step strain: DIR/relax; reversal:
 * DIR/forward and DIR/reverse). A protocol stopped by the segment's stop
 * callback returns VMR_ERR_INTERRUPTED; called again with resume = 1 it
 * skips the completed phases (their final.state), continues the stopped one
 * from its checkpoint and ends bit for bit as a run never stopped. The time
 * series of the whole protocol is returned in the result (vmr_rheo_series)
 * and written by the _write_csv functions; the protocol itself writes only
 * the segments' files. The stress is sigma_xy in the simulation's
 * convention (stress.convention); the strain is the Lees-Edwards strain
 * since the protocol start (x displaced by +gamma y: sigma_xy > 0 resists a
 * positive shear).
 */
#ifndef VMRHEO_RHEOMETER_H
#define VMRHEO_RHEOMETER_H

#include "vmrheo/sim.h"
#include "vmrheo/segment.h"
#include "vmrheo/flowcurve.h" /* vmr_sweep_point, vmr_sweep_opts */

#ifdef __cplusplus
extern "C" {
#endif

/* The time series of a protocol, one row per time-series row of its
 * segments (a phase's first row repeats the previous phase's last one and is
 * dropped): time and strain since the protocol start, sigma_xy, the shear
 * rate, and the phase index (creep 0, recovery 1; forward 0, reverse 1;
 * start-up and step strain 0). */
typedef struct vmr_rheo_series {
    int n;
    double *t, *strain, *sigma, *gdot;
    int *phase;
} vmr_rheo_series;

/* Free the arrays of a series (the struct is the caller's). */
VMR_API void vmr_rheo_series_free(vmr_rheo_series *s);

/* The steps of a test's phase of n = time / dt (or strain / (|rate| dt))
 * steps, as the tests below count them: n rounded, or -1 when n is not below
 * 4e15 (or not a number), where no run would end; a phase of 0 steps is
 * refused by the tests (callers check before any work with this). */
VMR_API long vmr_rheometer_phase_steps(double n);

/* ------------------------------------------------------------------ creep and recovery */

/* Options of a creep-and-recovery test; vmr_creep_opts_default sets the defaults. */
typedef struct vmr_creep_opts {
    double sigma0;        /* the step stress (0.01) */
    double t_creep;       /* time at sigma0 (500) */
    double t_recovery;    /* time at sigma = 0 after it (500; 0: no recovery; else at least one step) */
    double B;             /* feedback gain shear.B (> 0), or 0 to keep the simulation's (0) */
    double late_fraction; /* the creep rate is averaged over this last fraction of the creep (0.5) */
    /* flows: the late creep rate exceeds three standard errors (when it has
     * one) and carries at least this strain over the late part (0.02) */
    double flow_strain;
    /* the segments' output, checkpoints, stop and progress (steps and strain
     * are set by the protocol) */
    vmr_segment_opts segment;
} vmr_creep_opts;

/* The outcome of a creep test. J = gamma / sigma0. */
typedef struct vmr_creep_result {
    double sigma0;
    double strain_creep;        /* gamma(t1) at the end of the creep */
    double compliance;          /* J(t1) = gamma(t1) / sigma0 */
    double compliance_late;     /* mean of J over the late part of the creep */
    double creep_rate, creep_rate_err; /* mean shear rate of the late part, blocking error (NAN: too short) */
    double viscosity, viscosity_err;   /* sigma0 / creep_rate and its propagated error */
    int flows;                  /* the late creep flows (vmr_creep_opts.flow_strain) */
    double strain_end;          /* gamma at the end of the recovery */
    double recovered_strain;    /* gamma(t1) - gamma(t1 + t2) */
    double recovered_fraction;  /* recovered_strain / gamma(t1) */
    long steps;                 /* steps of both phases */
    int refused;                /* a phase's resume was refused (vmr_segment_result.refused) */
    vmr_rheo_series series;
} vmr_creep_result;

/* The defaults above (the segment's: vmr_segment_opts_default). */
VMR_API void vmr_creep_opts_default(vmr_creep_opts *o);

/* Creep and recovery from start (copied; not changed): the shear rate set to
 * 0, then stress control (shear.mode = stress) at sigma0 for t_creep, then at
 * sigma = 0 for t_recovery (the shear rate carries over: the feedback
 * d gdot/dt = B (sigma0 - sigma) is the instrument's inertia, docs/protocols.md).
 * With resume, start may be NULL when the creep phase has begun. Returns 0,
 * VMR_ERR_INTERRUPTED, or a status with its detail; r is filled (free with
 * vmr_creep_result_free) in every case. */
VMR_API int vmr_creep_run(const vmr_sim *start, const char *dir, const vmr_creep_opts *o, int resume,
                          vmr_creep_result *r);
VMR_API void vmr_creep_result_free(vmr_creep_result *r);

/* n creep tests at sigma0[i] from the same start, in DIR/s%03d: the
 * viscosity bifurcation (a solid below its yield stress arrests, above it
 * flows). Stops at the first failure (r[0 .. n-1] filled as far as it got). */
VMR_API int vmr_creep_sweep(const vmr_sim *start, const char *dir, const double *sigma0, int n,
                            const vmr_creep_opts *o, int resume, vmr_creep_result *r);
/* The yield stress bracketed by a creep sweep: *lo the largest sigma0 that
 * arrests below the smallest that flows (*hi); NAN for a side without one. */
VMR_API void vmr_creep_yield_bracket(const vmr_creep_result *r, int n, double *lo, double *hi);

/* DIR/.../creep.csv of one test: t, strain, compliance, sigma_xy, shear_rate, phase ("creep", "recovery"). */
VMR_API int vmr_creep_write_csv(const char *path, const vmr_creep_result *r);
/* The summary of n tests: sigma0, strain_creep, compliance, compliance_late, creep_rate, creep_rate_err,
 * viscosity, viscosity_err, flows, strain_end, recovered_strain, recovered_fraction, steps. */
VMR_API int vmr_creep_table_csv(const char *path, const vmr_creep_result *r, int n);

/* ------------------------------------------------------------------ start-up */

typedef struct vmr_startup_opts {
    double rate;          /* the imposed shear rate (1e-3) */
    double strain;        /* strain to shear to (2) */
    double linear_strain; /* the start-up modulus is the slope of sigma - sigma(0) against gamma up to here (0.02) */
    int peak_window;      /* the peak is taken on a centred moving average of this many rows (odd; 1: none) */
    double late_fraction; /* the steady stress is averaged over this last fraction of the strain (0.5) */
    vmr_segment_opts segment;
} vmr_startup_opts;

typedef struct vmr_startup_result {
    double rate;
    double sigma_start;                 /* sigma_xy at the start (residual stress) */
    double modulus;                     /* least-squares slope of sigma - sigma_start through the origin, gamma <= linear_strain */
    double peak_stress, peak_strain;    /* the maximum of the (smoothed) stress and its strain */
    double steady_stress, steady_stress_err; /* mean of the late part, blocking error (NAN: too short) */
    double overshoot;                   /* peak_stress / steady_stress */
    long steps;
    int refused;
    vmr_rheo_series series;
} vmr_startup_result;

VMR_API void vmr_startup_opts_default(vmr_startup_opts *o);
/* Start-up of steady shear from start (copied): rate control at o->rate from
 * the start's state to o->strain. */
VMR_API int vmr_startup_run(const vmr_sim *start, const char *dir, const vmr_startup_opts *o, int resume,
                            vmr_startup_result *r);
VMR_API void vmr_startup_result_free(vmr_startup_result *r);
/* n start-ups at rates[i] from the same start, in DIR/r%03d. */
VMR_API int vmr_startup_sweep(const vmr_sim *start, const char *dir, const double *rates, int n,
                              const vmr_startup_opts *o, int resume, vmr_startup_result *r);
/* One test's series: t, strain, sigma_xy, shear_rate. */
VMR_API int vmr_startup_write_csv(const char *path, const vmr_startup_result *r);
/* The summary: rate, sigma_start, modulus, peak_stress, peak_strain, steady_stress, steady_stress_err,
 * overshoot, steps. */
VMR_API int vmr_startup_table_csv(const char *path, const vmr_startup_result *r, int n);

/* ------------------------------------------------------------------ step strain */

typedef struct vmr_step_strain_opts {
    double gamma0;        /* the step (0.01) */
    double t_relax;       /* relaxation time at fixed strain (200) */
    double late_fraction; /* the plateau is averaged over this last fraction of the time (0.5) */
    vmr_segment_opts segment;
} vmr_step_strain_opts;

typedef struct vmr_step_strain_result {
    double gamma0;
    double sigma_before;          /* sigma_xy before the step */
    double G0;                    /* G(0+) = sigma(0+) / gamma0, the instantaneous (affine) modulus */
    double plateau, plateau_err;  /* mean of G(t) over the late part, blocking error (NAN: too short) */
    double tau;                   /* first time G(t) - plateau <= (G0 - plateau) / e (NAN: never) */
    long steps;
    int refused;
    vmr_rheo_series series;       /* strain = gamma0 throughout */
} vmr_step_strain_result;

VMR_API void vmr_step_strain_opts_default(vmr_step_strain_opts *o);
/* Step strain from start (copied): every vertex and the box sheared
 * affinely by gamma0 at once (vmr_sim_affine_shear: x += gamma0 y, the
 * Lees-Edwards offset by gamma0 Ly), then rate control at 0 for t_relax;
 * G(t) = sigma_xy(t) / gamma0. */
VMR_API int vmr_step_strain_run(const vmr_sim *start, const char *dir, const vmr_step_strain_opts *o,
                                int resume, vmr_step_strain_result *r);
VMR_API void vmr_step_strain_result_free(vmr_step_strain_result *r);
/* The series: t, strain, sigma_xy, modulus (G(t)). */
VMR_API int vmr_step_strain_write_csv(const char *path, const vmr_step_strain_result *r);
/* One summary row: gamma0, sigma_before, G0, G_plateau, G_plateau_err, tau, steps. */
VMR_API int vmr_step_strain_table_csv(const char *path, const vmr_step_strain_result *r, int n);

/* ------------------------------------------------------------------ shear reversal */

typedef struct vmr_reversal_opts {
    double rate;             /* |gdot| of both phases (1e-3) */
    double strain_forward;   /* strain at +rate before the reversal (2) */
    double strain_reverse;   /* strain at -rate after it (2) */
    double late_fraction;    /* steady stresses over this last fraction of each phase (0.5) */
    double recover_fraction; /* the recovery strain reaches this fraction of the steady stress (0.9) */
    vmr_segment_opts segment;
} vmr_reversal_opts;

typedef struct vmr_reversal_result {
    double rate;
    double sigma_forward, sigma_forward_err; /* steady stress of the forward phase (late part) */
    double sigma_reverse, sigma_reverse_err; /* of the reverse phase (negative) */
    double strain_zero;           /* strain after the reversal at which sigma_xy first reaches 0 (NAN: never) */
    double strain_recover;        /* ... at which sigma_xy first reaches recover_fraction x sigma_reverse */
    double strain_startup;        /* strain of the forward start-up to reach recover_fraction x sigma_forward */
    double bauschinger_ratio;     /* strain_recover / (strain_startup), the reversal against a fresh start-up */
    long steps;
    int refused;
    vmr_rheo_series series;       /* strain: the accumulated strain (goes back down after the reversal) */
} vmr_reversal_result;

VMR_API void vmr_reversal_opts_default(vmr_reversal_opts *o);
/* Shear reversal from start (copied): rate control at +rate to
 * strain_forward, then at -rate for strain_reverse. */
VMR_API int vmr_reversal_run(const vmr_sim *start, const char *dir, const vmr_reversal_opts *o, int resume,
                             vmr_reversal_result *r);
VMR_API void vmr_reversal_result_free(vmr_reversal_result *r);
/* The series: t, strain, strain_since_reversal (0 before it), sigma_xy, shear_rate, phase ("forward", "reverse"). */
VMR_API int vmr_reversal_write_csv(const char *path, const vmr_reversal_result *r);
/* One summary row: rate, sigma_forward, sigma_forward_err, sigma_reverse, sigma_reverse_err, strain_zero,
 * strain_recover, strain_startup, bauschinger_ratio, steps. */
VMR_API int vmr_reversal_table_csv(const char *path, const vmr_reversal_result *r, int n);

/* ------------------------------------------------------------------ points of `vmrheo sweep`
 * (sweep.protocol = startup | creep | step_strain). Each runner prepares or
 * loads the point's tissue exactly as vmr_sweep_point_run does (the tissue
 * shared per (p0, seed) in dir/prepared/, the point's p0, T and seed, its
 * clock at 0, the noise stream VMR_STREAM_POINT_BASE + pt->index; so->point
 * and so->hooks are not used), runs the protocol in dir/points/pt%04d with
 * its value pt->value (start-up: the rate; creep: sigma0; step strain:
 * gamma0), the other options from the options struct, writes the series CSV
 * (startup.csv, creep.csv, step_strain.csv) and result.json (the summary,
 * with the point's index, p0, T, seed and value; not the series). Called
 * again over a stopped point it continues it from its checkpoints, bit for
 * bit. r (may be NULL) gets the summary without its series. 0,
 * VMR_ERR_INTERRUPTED, VMR_ERR_NOCONV (an unconverged tissue refused) or
 * the failing status. */
VMR_API int vmr_startup_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                        const vmr_startup_opts *o, vmr_startup_result *r);
VMR_API int vmr_creep_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                      const vmr_creep_opts *o, vmr_creep_result *r);
VMR_API int vmr_step_strain_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                            const vmr_step_strain_opts *o, vmr_step_strain_result *r);

/* 1 when point index of a sweep in dir has a readable result.json of that
 * protocol: the point (index, p0, T, seed, value) into pt and the summary
 * into r (each may be NULL; the series is empty); else 0. */
VMR_API int vmr_startup_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt, vmr_startup_result *r);
VMR_API int vmr_creep_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt, vmr_creep_result *r);
VMR_API int vmr_step_strain_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt,
                                             vmr_step_strain_result *r);

/* The table of n sweep points, atomically: point, the protocol's summary
 * columns (those of vmr_*_table_csv, in their order and format), p0, T,
 * seed, and, when name is not NULL, one more column named name with
 * value[i] in row i (a sweep over a configuration key). */
VMR_API int vmr_startup_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_startup_result *r, int n,
                                  const char *name, const double *value);
VMR_API int vmr_creep_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_creep_result *r, int n,
                                const char *name, const double *value);
VMR_API int vmr_step_strain_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_step_strain_result *r,
                                      int n, const char *name, const double *value);

#ifdef __cplusplus
}
#endif
#endif
