/* vmrheo: flow curves and the points of a sweep.
 *
 * A flow curve runs steady-state points (vmrheo/point.h) at a list of shear
 * rates or stresses, ramped up, down or up then down, each point continuing
 * from the previous one's final state or starting afresh from the prepared
 * state. Point i lives in DIR/points/p%03d (i from 0): running the flow
 * curve again over the same directory skips the points with a result.json,
 * resumes the one with a checkpoint and goes on from there.
 *
 * A sweep's point runner runs one point of a Cartesian product (p0, T, seed,
 * value) from a tissue prepared once per (p0, seed) and shared by the
 * points; a program distributes the points over processes or ranks.
 */
#ifndef VMRHEO_FLOWCURVE_H
#define VMRHEO_FLOWCURVE_H

#include "vmrheo/point.h"
#include "vmrheo/prepare.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The order of a flow curve's values: increasing, decreasing, or
 * increasing then decreasing (the top value once). */
enum vmr_flowcurve_ramp { VMR_FLOWCURVE_UP = 0, VMR_FLOWCURVE_DOWN = 1, VMR_FLOWCURVE_UPDOWN = 2 };

/* Where each point starts: from the previous point's final state (the
 * first from the start state), or from the start state, each point i then
 * drawing its own noise (VMR_STREAM_POINT_BASE + i). */
enum vmr_flowcurve_start { VMR_FLOWCURVE_FROM_PREVIOUS = 0, VMR_FLOWCURVE_FROM_PREPARED = 1 };

/* The state of a point of a flow curve or sweep (manifest "state"). */
enum vmr_point_state { VMR_POINT_PENDING = 0, VMR_POINT_RUNNING = 1, VMR_POINT_DONE = 2, VMR_POINT_FAILED = 3 };

/* Called around each point that runs (not around those already done):
 * begin may adjust the point's options (observers, the segment's progress
 * label) and record the states (nonzero fails the point before it runs);
 * end sees its status and result (before the next point starts). Either
 * may be NULL. */
typedef struct vmr_point_hooks {
    int (*begin)(int index, const char *dir, vmr_point_opts *po, void *user);
    void (*end)(int index, const char *dir, int status, const vmr_point_result *r, void *user);
    void *user;
} vmr_point_hooks;

/* Options of a flow curve; vmr_flowcurve_opts_default sets the defaults. */
typedef struct vmr_flowcurve_opts {
    const double *values;  /* the control values in any order (sorted increasing here); NULL: */
    int n_values;
    double min, max;       /* else points values log-spaced from min to max (1e-4, 1e-1, 7) */
    int points;
    enum vmr_flowcurve_ramp ramp;   /* VMR_FLOWCURVE_UP */
    enum vmr_flowcurve_start start; /* VMR_FLOWCURVE_FROM_PREVIOUS */
    vmr_point_opts point;  /* control, length and averaging of every point (value set per point) */
    vmr_point_hooks hooks;
    /* -1 (default): run every point in order; i >= 0: run only point i (the
     * others are read back when done and left pending otherwise), so that
     * processes can share the points of a curve whose points start from the
     * prepared state (VMR_FLOWCURVE_FROM_PREPARED; refused otherwise) */
    int only;
} vmr_flowcurve_opts;

/* The defaults: 7 values from 1e-4 to 1e-1 ramped up, each point from the
 * previous one, every point, the point defaults (set the point's length). */
VMR_API void vmr_flowcurve_opts_default(vmr_flowcurve_opts *o);

/* The control values in the order they are run, with their directions
 * (dirs may be NULL); returns how many (at most max). */
VMR_API int vmr_flowcurve_values(const vmr_flowcurve_opts *o, double *vals, enum vmr_point_direction *dirs,
                                 int max);

/* Run (or continue) the flow curve in dir from the start state: res[i] and
 * state[i] (n entries, n = vmr_flowcurve_values(o, ...)) receive every
 * point's result and state. Points run in order; the first that fails or is
 * stopped ends the call. Returns 0 when every point is done,
 * VMR_ERR_INTERRUPTED when the stop callback of o->point.segment stopped
 * one (run again to continue), else the failing point's status. */
VMR_API int vmr_flowcurve_run(const vmr_sim *start, const char *dir, const vmr_flowcurve_opts *o,
                              vmr_point_result *res, int *state, int n);

/* One point of a sweep. */
typedef struct vmr_sweep_point {
    int index;             /* its number in the sweep: directory points/pt%04d, noise stream */
    double p0, T, value;   /* the point's p0, temperature and control value */
    uint64_t seed;
} vmr_sweep_point;

/* Options of the sweep's point runner. */
typedef struct vmr_sweep_opts {
    vmr_params params;      /* every parameter except the point's p0, T and seed */
    vmr_prepare_opts prepare; /* preparation of the shared tissues */
    int allow_unconverged;  /* shear a tissue whose minimisation did not converge (flagged) */
    vmr_point_opts point;   /* control, length and averaging (value set per point) */
    vmr_point_hooks hooks;
    /* NULL or "": the shared tissues are dir/prepared/p0_P0_seed_SEED.state;
     * else dir/prepared/p0_P0_seed_SEED_TAG.state (a sweep over a key that
     * the preparation depends on: one tissue per value) */
    const char *prepared_tag;
} vmr_sweep_opts;

/* Run one point of a sweep in dir (dir/points/pt%04d, the shared tissues in
 * dir/prepared/p0_P0_seed_SEED.state, made when missing) and store its
 * result.json; a point with a checkpoint resumes. Its noise stream is
 * VMR_STREAM_POINT_BASE + index. 0, VMR_ERR_INTERRUPTED, VMR_ERR_NOCONV (an
 * unconverged tissue refused), or the failing status; r may be NULL. */
VMR_API int vmr_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *o,
                                vmr_point_result *r);

/* 1 when the sweep point index in dir has a readable result (into r if not NULL). */
VMR_API int vmr_sweep_point_done(const char *dir, int index, vmr_point_result *r);

#ifdef __cplusplus
}
#endif
#endif
