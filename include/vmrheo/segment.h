/* vmrheo: a checkpointed, resumable run segment.
 *
 * A segment shears a simulation in a directory until a number of steps or a
 * strain is reached, streaming the time series to DIR/timeseries.csv (rows
 * every output_every steps; docs/formats.md), writing checkpoints
 * (DIR/checkpoint.state, the previous one kept as checkpoint.prev.state) and
 * at the end DIR/final.state. A segment stopped by its stop callback writes
 * a checkpoint; vmr_segment_run with resume = 1 continues it from there and
 * ends bit for bit in the state, time series and observer sums of a segment
 * that was never stopped. The library installs no signal handler: a program
 * sets a flag in its own handler and returns it from the stop callback.
 */
#ifndef VMRHEO_SEGMENT_H
#define VMRHEO_SEGMENT_H

#include "vmrheo/sim.h"
#include "vmrheo/observe.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Observers of a segment: on_row runs at every time-series row written by
 * this invocation (strain since the segment start, as printed; nonzero stops
 * the segment with VMR_ERR_IO after the observer set a detail); save returns
 * its accumulated state as malloc'd text stored with every checkpoint, load
 * restores it on resume (0 or nonzero). Any member may be NULL. */
typedef struct vmr_segment_hooks {
    int (*on_row)(vmr_sim *s, double strain, void *user);
    char *(*save)(void *user);
    int (*load)(void *user, const char *text);
    void *user;
} vmr_segment_hooks;

/* Progress of a running segment, passed to the progress callback. */
typedef struct vmr_segment_progress {
    long step;           /* steps since the segment start */
    double strain;       /* |strain| since the segment start */
    double fraction;     /* done fraction of the stop condition reached first, [0, 1] */
    int by_strain;       /* fraction counts strain (else steps) */
    double steps_per_second; /* of this invocation's stepping */
    long t1_events;      /* T1s since the segment start */
    double eta_seconds;  /* estimated time left (-1: unknown) */
} vmr_segment_progress;

struct vmr_segment_result;

typedef struct vmr_segment_opts {
    long steps;            /* stop after this many steps of the segment (0: not set) */
    double strain;         /* stop when |strain since the start| reaches this (0: not set) */
    long output_every;     /* steps between time-series rows (> 0) */
    long checkpoint_steps; /* checkpoint every this many steps (0: never) */
    double checkpoint_wall; /* checkpoint every this many seconds (0: never) */
    long check_every;      /* invariant check every this many steps (0: never) */
    /* polled before every step: nonzero stops the segment with a checkpoint
     * (VMR_ERR_INTERRUPTED); NULL: never */
    int (*stop)(void *user);
    void *stop_user;
    /* called at most every progress_every seconds, at time-series rows; NULL: none */
    void (*progress)(const vmr_segment_progress *p, void *user);
    void *progress_user;
    double progress_every;
    const char *meta;      /* text stored with every checkpoint (a program's configuration); may be NULL */
    const char *origin;    /* text stored with every checkpoint: where the run came from; may be NULL */
    const vmr_class_opts *classes; /* cell classes of the solid fractions (NULL: defaults) */
    const vmr_segment_hooks *hooks; /* may be NULL */
    /* keep the checkpoints after a completed segment, for a caller that
     * writes outputs of its own afterwards and must still be resumable when
     * stopped before they are written; it removes them with
     * vmr_segment_remove_checkpoints */
    int keep_checkpoints;
    /* polled after time-series rows (not every row: when the series holds a
     * multiple of max(10, n/50) rows, so that the cost stays O(n log n)):
     * nonzero ends the segment as completed before its steps or strain are
     * reached (a steady point that reached its precision; r->done_early).
     * The decision must depend only on r's series, so that a resumed
     * segment ends at the same row. NULL: never */
    int (*done)(const struct vmr_segment_result *r, void *user);
    void *done_user;
} vmr_segment_opts;

/* What a segment did. Its time series (the columns the steady-state
 * estimator averages, as printed in the file) covers the whole segment, the
 * rows of earlier invocations included. */
typedef struct vmr_segment_result {
    long steps;            /* steps of this invocation */
    double wall_dyn;       /* seconds spent stepping */
    int interrupted;       /* the stop callback stopped the segment (checkpoint written) */
    int resumed;
    /* the resume was refused (no valid checkpoint, a series that does not
     * match it, observers that cannot be restored): nothing was run or
     * changed, the simulation is not returned */
    int refused;
    long step0;            /* absolute step at the segment start */
    double strain0, time0;
    long t1_0;
    long t1r_0;            /* refused T1s at the segment start */
    int n, cap;
    double *strain, *sigma, *gdot;
    double *fperim, *fstress; /* fractions of solid-like cells (perimeter, stress) */
    vmr_observables last;  /* observables of the last row */
    /* invariant checks of this invocation, and the self-intersecting
     * ("bow-tie") cells they saw, which the model allows */
    long checks, bowtie_checks, bowtie_first_step;
    int bowtie_max;
    int done_early;        /* the done callback ended the segment */
} vmr_segment_result;

/* The defaults: no stop condition (set steps or strain), a row every 100
 * steps, no step-counted checkpoints, a checkpoint every 600 s, an invariant
 * check every 10000 steps, progress every second (with no callback). */
VMR_API void vmr_segment_opts_default(vmr_segment_opts *o);

/* Run a segment in dir (which must exist). Without resume, *s is sheared from
 * its current state. With resume, *s must be NULL: the segment restarts from
 * dir's newest valid checkpoint (falling back to the previous one, with a
 * warning through the log handler) and *s receives the simulation; *meta_out
 * (if not NULL) the meta text stored with it (malloc'd). Returns 0 when the
 * segment completed (final.state written), VMR_ERR_INTERRUPTED when the stop
 * callback stopped it (checkpoint written), else a status with its detail
 * (r->refused says whether the resume was refused). r is filled in every
 * case; free it with vmr_segment_result_free. */
VMR_API int vmr_segment_run(vmr_sim **s, const char *dir, const vmr_segment_opts *o, int resume, char **meta_out,
                            vmr_segment_result *r);

/* Load dir's newest valid checkpoint (or the previous one) without running;
 * *user_meta and *origin (if not NULL) receive its meta and origin texts
 * (malloc'd; *origin NULL when it has none). VMR_ERR_NOTFOUND when dir has
 * no valid checkpoint, the detail saying why each one was refused. */
VMR_API int vmr_segment_load_checkpoint(const char *dir, vmr_sim **s, char **user_meta, char **origin);

/* 1 when dir holds a checkpoint (current or previous) to resume. */
VMR_API int vmr_segment_has_checkpoint(const char *dir);

/* Remove dir's checkpoints (after a completed segment kept them). */
VMR_API void vmr_segment_remove_checkpoints(const char *dir);

/* Remove the temporary files NAME.tmp.PID[.N] of writers killed mid-write
 * whose process is gone (never read again, but as large as a state). */
VMR_API void vmr_segment_remove_stale_temps(const char *dir);

/* Free the series of r (r itself is the caller's). */
VMR_API void vmr_segment_result_free(vmr_segment_result *r);

#ifdef __cplusplus
}
#endif
#endif
