/* vmrheo: one steady-state point of a flow curve or sweep.
 *
 * A point shears a simulation at a fixed shear rate or a fixed shear stress
 * (rate or stress control) for a run segment (vmrheo/segment.h) in its own
 * directory, then averages the time series after the transient with the
 * steady-state estimator (vmrheo/steady.h): the stress and the rate with
 * their blocking errors, the viscosity, the fractions of solid-like cells.
 * A point stopped by its stop callback continues bit for bit from its
 * checkpoint. Points are stored as result.json and tabulated as CSV
 * (docs/formats.md).
 */
#ifndef VMRHEO_POINT_H
#define VMRHEO_POINT_H

#include <stdint.h>
#include "vmrheo/sim.h"
#include "vmrheo/segment.h"
#include "vmrheo/steady.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The ramp direction a point was run in (flow curves). */
enum vmr_point_direction { VMR_POINT_NONE = 0, VMR_POINT_UP = 1, VMR_POINT_DOWN = 2 };

/* Options of one point; vmr_point_opts_default sets the defaults. */
typedef struct vmr_point_opts {
    enum vmr_shear_mode control; /* VMR_SHEAR_RATE or VMR_SHEAR_STRESS (rate) */
    double value;                /* the imposed rate or stress */
    /* the point's segment: its length (steps and/or strain; under stress
     * control the strain is not known in advance, set steps), output,
     * checkpoints, stop callback, observers */
    vmr_segment_opts segment;
    vmr_steady_opts steady;      /* the averaging (vmr_steady_opts_default) */
    /* called when the segment has completed, before the average and before
     * the caller stores the result: an observer writes its outputs here, so
     * that a point with a result has them (nonzero fails the point); NULL */
    int (*after_segment)(vmr_sim *s, void *user);
    void *after_user;
    /* early stop (docs/steady.md "Stopping on precision"): with target_rel_err
     * > 0 the point ends as soon as its measured response (the stress under
     * rate control, the rate under stress control) is steady, its blocking
     * error has reached a plateau, the upper bound of that error at
     * stop_confidence (vmr_steady_bound) has stopped rising and is at most
     * target_rel_err of its value, and |strain| >= min_strain; the segment's
     * steps/strain stay the maximum, and a stopped point reports the bound as
     * its response's error. 0: off (the default) */
    double target_rel_err;
    double min_strain;
    double stop_confidence; /* k of the bound SE (1 + k / sqrt(2 (n_blocks - 1))), >= 0 (2) */
} vmr_point_opts;

/* The outcome of a point (result.json). */
typedef struct vmr_point_result {
    enum vmr_shear_mode control;
    enum vmr_point_direction direction;
    double target;          /* imposed rate or stress */
    double sigma, sigma_err, gdot, gdot_err, eta, eta_err;
    double strain;          /* strain of the whole point */
    long steps;
    int steady, reason, n_blocks;
    int plateau;            /* the blocking error reached a plateau (else it is a lower bound) */
    double drift;           /* largest drift statistic of the averaged series */
    double t1_rate;         /* T1 events per cell per unit time */
    double fsolid_p, fsolid_p_err; /* fraction of solid-like cells by perimeter, steady average */
    double fsolid_s, fsolid_s_err; /* ... by stress */
    double p0, T;
    uint64_t seed;
    long checks, bowtie_checks; /* invariant checks of the last invocation, those that saw
                                 * self-intersecting cells (-1: not recorded, older result.json) */
    long t1_refused;        /* T1 flips refused over the point (a cell would keep < 3 sides);
                             * -1: not recorded (older result.json) */
    int prep_converged;     /* the minimisation of the starting state converged: 1, 0, -1 unknown
                             * (a state that does not record it, older result.json) */
    int refused;            /* the point's resume was refused (not stored; vmr_segment_result.refused) */
    int stopped_on_precision; /* the point ended on target_rel_err before its length (0 also for older files) */
    double response_rel_err;  /* error / |value| of the measured response at the end (NaN: undefined) */
} vmr_point_result;

/* Largest relative error of a point's measured response (the rate under
 * stress control, the stress under rate control) for which the point counts
 * as precise: column `precise` of flowcurve.csv and sweep.csv. */
#define VMR_POINT_PRECISE_REL 0.2

/* The defaults: rate control at 0, the segment and steady-state defaults
 * (set the value and the segment's length). */
VMR_API void vmr_point_opts_default(vmr_point_opts *o);

/* The parameters of one point: p with the control's shear mode and value. */
VMR_API void vmr_point_params(vmr_params *p, enum vmr_shear_mode control, double value);

/* Check a point's parameters (base with the control value) before any work,
 * so that a flow curve or sweep is not refused at its last point: 0, or
 * VMR_ERR_INVALID with a detail naming the value and the key. */
VMR_API int vmr_point_check(const vmr_params *base, enum vmr_shear_mode control, double value);

/* Shear *s in dir (created if missing) at the control value and average it
 * into r. With resume, *s must be NULL and the point continues from dir's
 * checkpoint (*s receives the simulation). Returns 0, VMR_ERR_INTERRUPTED
 * (checkpoint written), VMR_ERR_BLOWUP for a non-finite average, or the
 * status of the segment (r->refused for a refused resume). The caller stores
 * r (vmr_point_write), with its direction. */
VMR_API int vmr_point_run(vmr_sim **s, const char *dir, const vmr_point_opts *o, int resume, vmr_point_result *r);

/* Store a point as JSON (result.json, written atomically) / read it back;
 * 0 or a status (VMR_ERR_FORMAT for a file that is not a point result). */
VMR_API int vmr_point_write(const char *path, const vmr_point_result *r);
VMR_API int vmr_point_read(const char *path, vmr_point_result *r);

/* 1 when the response's error is at most VMR_POINT_PRECISE_REL of its value. */
VMR_API int vmr_point_precise(const vmr_point_result *r);

/* "up", "down" or "" (VMR_POINT_NONE). */
VMR_API const char *vmr_point_direction_name(enum vmr_point_direction d);

/* A CSV table of n points (flowcurve.csv, sweep.csv), written atomically. */
VMR_API int vmr_points_csv(const char *path, const vmr_point_result *r, int n);
/* The same table with one more column at its end, named name, value[i] in
 * row i (a sweep over a configuration key); name NULL: vmr_points_csv. */
VMR_API int vmr_points_csv_column(const char *path, const vmr_point_result *r, int n, const char *name,
                                  const double *value);
/* The same with point[i] in the point column of row i (the point's index in
 * its sweep, e.g. when failed or pending points are left out; NULL: the row
 * numbers). */
VMR_API int vmr_points_csv_points(const char *path, const vmr_point_result *r, const int *point, int n,
                                  const char *name, const double *value);

#ifdef __cplusplus
}
#endif
#endif
