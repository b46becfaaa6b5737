/* vmrheo: the preparation protocol (docs/physics.md, "Initial state and
 * preparation"): a periodic Voronoi tessellation, a hot run at T_hot, an
 * instantaneous quench to T = 0 and a minimisation with T1s. The result is a
 * disordered, force-balanced tissue with its clock at zero, ready for a
 * production run.
 */
#ifndef VMRHEO_PREPARE_H
#define VMRHEO_PREPARE_H

#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Progress of a running preparation, passed to the progress callback. */
typedef struct vmr_prepare_progress {
    const char *phase;   /* "hot run" or "FIRE minimisation" */
    long done;           /* hot run: steps done; FIRE: iterations done (all rounds) */
    long total;          /* hot run: its steps; FIRE: the iteration limit minimize.max_iter */
    double max_force;    /* FIRE: max |F| of the last iteration (NaN before the first; hot run: NaN) */
    double ftol;         /* FIRE: the target max |F| (minimize.ftol) */
    double wall;         /* seconds since the preparation began */
    double eta_seconds;  /* hot run: estimated seconds left in it (-1: unknown, always in FIRE) */
} vmr_prepare_progress;

/* Options of vmr_prepare; vmr_prepare_opts_default sets the defaults. */
typedef struct vmr_prepare_opts {
    double T_hot;               /* temperature of the hot run (0.1) */
    double time_hot;            /* its duration in time units, llround(time_hot / dt) steps (100) */
    vmr_minimize_opts minimize; /* the quench's minimisation (vmr_minimize_opts_default) */
    /* polled before every step of the hot run and every minimisation
     * iteration: nonzero stops the preparation (VMR_ERR_INTERRUPTED, no
     * simulation returned); NULL: never */
    int (*stop)(void *user);
    void *stop_user;
    /* called at most every progress_every seconds during the hot run and the
     * minimisation (a large tissue's preparation takes minutes); NULL: none.
     * It only reports: the preparation's numbers do not depend on it. */
    void (*progress)(const vmr_prepare_progress *p, void *user);
    void *progress_user;
    double progress_every; /* seconds (1 by default) */
} vmr_prepare_opts;

/* What the preparation did, filled also on failure as far as it got. */
typedef struct vmr_prepare_stats {
    long hot_steps;          /* steps of the hot run */
    long fire_iterations;    /* minimisation iterations, all rounds */
    int converged;           /* the minimisation reached minimize.ftol */
    double max_force;        /* max |F| at the end of the minimisation (the minimiser's measure) */
    double max_force_vertex; /* max |F| over single vertices (a fourfold vertex's pair carries its
                              * edge's tension) */
    double energy;           /* energy of the prepared tissue */
    long t1_events;          /* T1s of the whole preparation */
    long fire_t1_events, fire_t1_refused; /* T1s of the minimisation alone, and those refused */
    int fire_rounds, short_edges, fourfold; /* vmr_minimize_stats of the minimisation */
    double wall;             /* seconds of the whole preparation */
    double hot_wall;         /* seconds until the end of the hot run (tessellation included) */
    /* the phase reached ("tessellation", "hot run", "FIRE minimisation",
     * "production start"), for the caller's message when it fails or is
     * stopped */
    const char *phase;
    /* why the minimisation did not converge (empty when it did) */
    char noconv_detail[512];
} vmr_prepare_stats;

/* The defaults: T_hot = 0.1, time_hot = 100, the minimiser's defaults, no stop,
 * no progress callback (progress_every 1 s). */
VMR_API void vmr_prepare_opts_default(vmr_prepare_opts *o);

/* Prepare a tissue with the parameters p (tissue, dynamics, seed: the hot run
 * uses p with T = T_hot and no shear, on noise stream VMR_STREAM_PREPARE) and
 * start it as a production run of p (vmr_prepare_start_run). A minimisation
 * that does not converge is not a failure: the simulation is returned marked
 * VMR_PREP_UNCONVERGED, st->converged = 0 and st->noconv_detail says why; the
 * caller decides whether to use it. Returns 0, VMR_ERR_INTERRUPTED (stopped by
 * o->stop), VMR_ERR_BLOWUP (a non-finite prepared tissue) or the status of the
 * failing phase (st->phase); *out is set only on success. o may be NULL for
 * the defaults, st NULL when not wanted. */
VMR_API int vmr_prepare(const vmr_params *p, const vmr_prepare_opts *o, vmr_sim **out, vmr_prepare_stats *st);

/* Start a production run from s: the parameters p, the clock at zero and the
 * noise stream VMR_STREAM_RUN (0 or the status of vmr_sim_set_params). */
VMR_API int vmr_prepare_start_run(vmr_sim *s, const vmr_params *p);

#ifdef __cplusplus
}
#endif
#endif
