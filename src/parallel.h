/* Both cores on one tissue (internal): a pool of worker threads that runs
 * the element-wise loops of the step over fixed contiguous ranges.
 *
 * A loop over n elements is cut into a fixed number of chunks (ranges of
 * equal length, rounded up to a multiple of `align`, the last one shorter);
 * each thread runs its own share of the chunks and then takes over any still
 * unclaimed. Each element is computed by the same operations whatever the
 * cut and whichever thread runs it, and the reductions of the step are
 * either flags (OR, order-free) or stay serial,
 * so the results do not depend on the thread count (docs/performance.md
 * "Both cores on one tissue"). The pool is POSIX threads, not OpenMP:
 * libgomp's workers do not survive fork(), and the CLI's worker pool forks
 * after the parent has prepared a tissue (a child's first parallel region
 * hangs); this pool notices a fork (pthread_atfork) and starts new threads.
 */
#ifndef VMRHEO_PARALLEL_H
#define VMRHEO_PARALLEL_H

#include "internal.h"

/* Most threads a simulation uses (vmr_sim_set_threads clamps to it), the
 * chunks of a loop per thread, and the most chunks of a loop. */
#define VMR_MAX_THREADS 64
#define VMR_PAR_CHUNKS_PER_THREAD 4
#define VMR_PAR_MAX_CHUNKS 256
/* Fewer vertices than this: the step runs on the calling thread alone (the
 * cost of waking the workers exceeds the gain; measured in
 * docs/performance.md). */
#define VMR_PAR_MIN_VERTICES 2048

struct vmr_sim;
typedef struct vmr_pool vmr_pool;

/* fn(ctx, part, lo, hi): run elements [lo, hi), chunk number `part`. */
typedef void (*vmr_par_fn)(void *ctx, int part, int lo, int hi);

/* The size threshold in force, VMR_PAR_MIN_VERTICES unless a test lowers
 * it to run small tissues on threads. */
VMR_INTERNAL extern int vmr_par_min_vertices;
/* The thread count of simulations that were not given one
 * (vmr_set_default_threads; s->threads == 0), 1 unless set. */
VMR_INTERNAL extern _Atomic int vmr_par_default_threads;
/* The thread count of s: its own, else the default. */
VMR_INTERNAL int vmr_par_threads(const struct vmr_sim *s);
/* The number of chunks the step of s cuts its loops into (per-chunk result
 * slots are indexed by it): VMR_PAR_CHUNKS_PER_THREAD per thread, or 1 when
 * it has one thread or fewer than VMR_PAR_MIN_VERTICES vertices. */
VMR_INTERNAL int vmr_par_parts(const struct vmr_sim *s);
/* Run fn over [0, n) in vmr_par_parts(s) chunks and return when all are
 * done (one chunk: fn(ctx, 0, 0, n) on the calling thread). align >= 1. If
 * the pool cannot be started, every chunk runs on the calling thread, in
 * order: the same results. */
VMR_INTERNAL void vmr_par_for(struct vmr_sim *s, int n, int align, vmr_par_fn fn, void *ctx);
/* The range of part k of n elements cut into parts ranges of align. */
VMR_INTERNAL void vmr_par_range(int n, int align, int parts, int k, int *lo, int *hi);
/* The step's own check that the threads pay (a shared machine may give the
 * second CPU to other work): of every VMR_PAR_TUNE_PERIOD steps, the first
 * VMR_PAR_TUNE_PROBE run on one thread and the next VMR_PAR_TUNE_PROBE on
 * the threads, timed, and the rest of the period on whichever was faster.
 * Either gives the same bits, so the choice changes only the speed.
 * vmr_par_tune = 0 (tests, vmr_bench --no-tune) always uses the threads. */
#define VMR_PAR_TUNE_PERIOD 512
#define VMR_PAR_TUNE_PROBE 8
VMR_INTERNAL extern int vmr_par_tune;
VMR_INTERNAL void vmr_par_tune_begin(struct vmr_sim *s);
VMR_INTERNAL void vmr_par_tune_end(struct vmr_sim *s);
/* Stop and join the workers (NULL: nothing). */
VMR_INTERNAL void vmr_pool_free(vmr_pool *p);
/* The CPUs this process may run on (at least 1). */
VMR_INTERNAL int vmr_par_cpus(void);

/* A per-chunk flag slot, for OR reductions (written once per chunk: no
 * padding against false sharing, so that the job stays small on the stack). */
typedef struct {
    long v;
} vmr_par_flag;

#endif
