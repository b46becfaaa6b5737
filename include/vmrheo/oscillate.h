/* vmrheo: oscillatory shear (small and large amplitude) and its harmonic
 * analysis (docs/protocols.md, "Oscillatory shear").
 *
 * Strain control (shear.mode = oscillatory): gamma(t) = gamma0 sin(omega t)
 * through the Lees-Edwards offset, t = step dt from the clock's step count.
 * Stress control (shear.mode = oscillatory_stress): the feedback of the
 * stress control drives sigma towards sigma0 sin(omega t).
 *
 * The harmonic analysis fits each whole cycle after the transient cycles,
 * by linear least squares over its samples (whatever their spacing), to
 * x = c0 + sum_{n=1}^{nmax} (a_n sin(n omega t) + b_n cos(n omega t)). The
 * complex amplitude of harmonic n is z_n = a_n + i b_n (x = Im z e^{i n omega t});
 * G* = z_1(sigma) / z_1(gamma) = G' + i G'' per cycle; the values are the
 * means over the kept cycles and the errors their standard errors.
 */
#ifndef VMRHEO_OSCILLATE_H
#define VMRHEO_OSCILLATE_H

#include <stdint.h>
#include "vmrheo/sim.h"
#include "vmrheo/segment.h"
#include "vmrheo/flowcurve.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Highest harmonic vmr_harmonics_fit accepts. */
#define VMR_HARMONICS_MAX 15

/* Least-squares harmonics of one record: x[i] at phase theta[i] (radians),
 * fitted by c0 + sum_{n=1}^{nmax} (a_n sin(n theta) + b_n cos(n theta)).
 * a and b have nmax + 1 entries: a[0] = 0, b[0] = c0 (the mean). Exact for
 * a signal made of those harmonics, at any sampling that determines them
 * (n >= 2 nmax + 1 distinct phases in a cycle); over uniformly sampled whole
 * periods it equals the discrete Fourier projection. 0, or VMR_ERR_INVALID
 * (too few samples, nmax out of 1..VMR_HARMONICS_MAX, a non-finite value). */
VMR_API int vmr_harmonics_fit(const double *theta, const double *x, int n, int nmax, double *a, double *b);

/* Options of the harmonic analysis of an oscillation. */
typedef struct vmr_harmonics_opts {
    double omega;          /* angular frequency (rad / time; > 0) */
    int transient_cycles;  /* whole cycles from t = 0 left out (default 2) */
    int max_cycles;        /* kept cycles at most (0, the default: every complete one) */
    int nmax;              /* highest harmonic fitted per cycle (default 7; >= 5 for I5/I1) */
} vmr_harmonics_opts;

/* The defaults (set omega). */
VMR_API void vmr_harmonics_opts_default(vmr_harmonics_opts *o);

/* Moduli and nonlinearity of a record. Values are means over the kept
 * cycles, errors their standard errors (sd / sqrt(cycles); NAN with one
 * cycle); |G*|, tan delta and their errors follow from G', G'' (errors
 * propagated as independent). */
typedef struct vmr_harmonics_result {
    int cycles;            /* whole cycles kept */
    int first_cycle;       /* index of the first kept cycle (cycle k: omega t in [2 pi k, 2 pi (k + 1))) */
    int min_samples;       /* fewest samples in a kept cycle */
    double G_storage, G_storage_err;  /* G' = Re z1(sigma)/z1(gamma) */
    double G_loss, G_loss_err;        /* G'' = Im z1(sigma)/z1(gamma) */
    double G_star, G_star_err;        /* |G*| */
    double tan_delta, tan_delta_err;  /* G'' / G' */
    double delta;                     /* phase angle atan2(G'', G') (rad) */
    /* |<z3(sigma)>| / |<z1(sigma)>| with <> the mean over the kept cycles
     * (phase-coherent: the noise averages out rather than adding to |z3|);
     * error: |standard error of <z3>| / |<z1>| */
    double I3_I1, I3_I1_err;
    double I5_I1, I5_I1_err;          /* the same for z5 (NAN when nmax < 5) */
    double gamma_amp, gamma_amp_err;  /* |z1(gamma)|: gamma0 under strain control */
    double sigma_amp, sigma_amp_err;  /* |z1(sigma)|: sigma0 under stress control */
    double sigma_mean;                /* the mean stress c0 over the kept cycles */
    double *cycle_G_storage, *cycle_G_loss; /* per kept cycle (malloc'd) */
} vmr_harmonics_result;

/* Analyse n samples (t[i], gamma[i], sigma[i]), t increasing from the start
 * of the oscillation (t = 0 at phase 0). A cycle counts when its samples
 * span it (the first and last within 1.5 mean spacings of its ends) and
 * number at least 2 nmax + 2. 0, or VMR_ERR_INVALID with a detail (no whole
 * cycle after the transient, bad options); free r with
 * vmr_harmonics_result_free. */
VMR_API int vmr_harmonics_analyze(const double *t, const double *gamma, const double *sigma, int n,
                                  const vmr_harmonics_opts *o, vmr_harmonics_result *r);

/* Free the per-cycle arrays of r. */
VMR_API void vmr_harmonics_result_free(vmr_harmonics_result *r);

/* ---- the protocol: one oscillation point ---- */

typedef struct vmr_oscillate_opts {
    enum vmr_shear_mode control; /* VMR_SHEAR_OSCILLATORY (strain, default) or VMR_SHEAR_OSC_STRESS */
    double amplitude;            /* gamma0 (strain control) or sigma0 (stress control) */
    double omega;                /* angular frequency (rad / time) */
    int cycles;                  /* cycles analysed after the transient (default 8) */
    int transient_cycles;        /* cycles run first and left out (default 2) */
    int samples_per_cycle;       /* time-series rows per cycle at least (default 64; output_every is
                                  * the period's steps / this, at least 1) */
    int nmax;                    /* highest harmonic fitted (default 7) */
    /* the point's segment: stop callback, progress, checkpoints, meta,
     * observers (its steps, strain and output_every are set by the protocol) */
    vmr_segment_opts segment;
} vmr_oscillate_opts;

/* The outcome of one point (DIR/result.json). */
typedef struct vmr_oscillate_result {
    enum vmr_shear_mode control;
    double amplitude, omega;
    long steps, output_every;     /* steps of the point, steps between samples */
    int transient_cycles;
    vmr_harmonics_result h;       /* the analysis (its per-cycle arrays not stored) */
    double p0, T;
    uint64_t seed;
    long t1_events;               /* T1s over the point */
    int refused;                  /* the point's resume was refused (not stored) */
} vmr_oscillate_result;

/* The defaults: strain control, gamma0 = 0.01, omega = 0.01, 8 cycles after 2
 * transient ones, 64 samples per cycle, nmax 7, the segment's defaults. */
VMR_API void vmr_oscillate_opts_default(vmr_oscillate_opts *o);

/* Check a point's options against the parameters before any work (the
 * strain per step, the cycles): 0 or VMR_ERR_INVALID naming the value. */
VMR_API int vmr_oscillate_check(const vmr_params *base, const vmr_oscillate_opts *o);

/* Oscillate *s in dir (created if missing): its clock is reset (phase 0 at
 * the start), (transient_cycles + cycles) periods run as a segment
 * (DIR/timeseries.csv, checkpoints), then the series is analysed and
 * DIR/lissajous.csv (the kept cycles: cycle, time, phase, strain,
 * shear_rate, sigma_xy, sigma_linear) and DIR/result.json written. With
 * resume, *s must be NULL and the point continues from dir's checkpoint.
 * Returns 0, VMR_ERR_INTERRUPTED (checkpoint written) or a status. */
VMR_API int vmr_oscillate_run(vmr_sim **s, const char *dir, const vmr_oscillate_opts *o, int resume,
                              vmr_oscillate_result *r);

/* Store a point as JSON (atomically) / read it back (VMR_ERR_FORMAT for a
 * file that is not an oscillation result). The per-cycle arrays are not
 * stored. */
VMR_API int vmr_oscillate_write(const char *path, const vmr_oscillate_result *r);
VMR_API int vmr_oscillate_read(const char *path, vmr_oscillate_result *r);

/* ---- sweeps: amplitude (gamma0 list at one omega), frequency (omega list
 * at one gamma0), or any list of (amplitude, omega) pairs ---- */

/* Called around each point that runs (not around those already done):
 * begin may adjust the point's options (observers, progress label; nonzero
 * fails the point before it runs), end sees its status and result. */
typedef struct vmr_oscillate_hooks {
    int (*begin)(int index, const char *pdir, vmr_oscillate_opts *po, void *user);
    void (*end)(int index, const char *pdir, int status, const vmr_oscillate_result *r, void *user);
    void *user;
} vmr_oscillate_hooks;

/* Run n points (amplitudes[i], omegas[i]) with the other options of o, each
 * from a copy of start with the noise stream VMR_STREAM_POINT_BASE + i, in
 * DIR/points/p%03d. Running it again over the same directory skips the
 * points with a result.json (read into res[i]), resumes the one with a
 * checkpoint and goes on. state[i] receives enum vmr_point_state
 * (vmrheo/flowcurve.h). Stops at the first point that fails or is stopped
 * (its status returned); 0 when every point is done. hooks may be NULL. */
VMR_API int vmr_oscillate_sweep(const vmr_sim *start, const char *dir, const vmr_oscillate_opts *o,
                                const double *amplitudes, const double *omegas, int n,
                                const vmr_oscillate_hooks *hooks, vmr_oscillate_result *res, int *state);

/* One oscillation point of `vmrheo sweep` (sweep.protocol = oscillate):
 * the point's p0, T and seed on the tissue shared per (p0, seed), as
 * vmr_sweep_point_run does (vmrheo/flowcurve.h; so->point and so->hooks are
 * not used), its amplitude pt->value, the other options from oo. The result
 * (result.json in dir/points/pt%04d) without its per-cycle arrays; r may be
 * NULL. 0, VMR_ERR_INTERRUPTED or the failing status. */
VMR_API int vmr_oscillate_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                          const vmr_oscillate_opts *oo, vmr_oscillate_result *r);

/* 1 when the oscillation point index of a sweep in dir has a readable result (into r if not NULL). */
VMR_API int vmr_oscillate_sweep_point_done(const char *dir, int index, vmr_oscillate_result *r);

/* A CSV table of n points (oscillate.csv: point, control, amplitude,
 * gamma0, omega, G_storage, G_storage_err, G_loss, G_loss_err, G_star,
 * G_star_err, tan_delta, tan_delta_err, delta, I3_I1, I3_I1_err, I5_I1,
 * I5_I1_err, sigma_amp, gamma_amp, sigma_mean, cycles, p0, T, seed, steps,
 * t1_events; docs/formats.md), atomically. */
VMR_API int vmr_oscillate_csv(const char *path, const vmr_oscillate_result *r, int n);
/* The same table with one more column at its end, named name, value[i] in
 * row i (a sweep over a configuration key); name NULL: vmr_oscillate_csv. */
VMR_API int vmr_oscillate_csv_column(const char *path, const vmr_oscillate_result *r, int n, const char *name,
                                     const double *value);
/* The same with point[i] in the point column of row i (the point's index in
 * its sweep, e.g. when failed points are left out; NULL: the row numbers). */
VMR_API int vmr_oscillate_csv_points(const char *path, const vmr_oscillate_result *r, const int *point, int n,
                                     const char *name, const double *value);

#ifdef __cplusplus
}
#endif
#endif
