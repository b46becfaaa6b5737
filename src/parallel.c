/* The worker pool of a simulation (src/parallel.h): POSIX threads that spin
 * briefly and then sleep between the loops of the step. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "core.h"
#include "parallel.h"

/* Spins (pause instructions) a worker waits for the next loop before it
 * sleeps: about 0.2-0.5 ms, longer than the serial stages between two loops
 * of a step (T1s, wrap), far shorter than a pause between runs. */
#define SPIN_WORKER (1 << 14)
/* Spins of the main thread waiting for the workers before it yields. */
#define SPIN_MAIN (1 << 12)

struct vmr_pool {
    int nthreads;                 /* threads, the main thread included */
    unsigned fork_gen;            /* fork generation that started the threads */
    pthread_t th[VMR_MAX_THREADS];
    int started;                  /* worker threads running (nthreads - 1 when complete) */
    /* the job: written by the main thread before gen is bumped */
    vmr_par_fn fn;
    void *ctx;
    int n, align, chunks;
    int quit;
    _Atomic uint64_t gen;         /* the number of the current job, bumped once per job */
    _Atomic int done;             /* chunks of the current job finished */
    _Atomic int sleepers;         /* workers waiting on cv */
    /* claimed[c]: the last job that chunk c was claimed in (only grows), so a
     * worker that still looks at an older, finished job claims nothing */
    _Atomic uint64_t claimed[VMR_PAR_MAX_CHUNKS];
    pthread_mutex_t mu;
    pthread_cond_t cv;
};

typedef struct {
    vmr_pool *p;
    int thread;
} worker_arg;

/* Forks seen by this process: a pool started in an earlier generation has no
 * threads in this process (the child of a fork). */
static _Atomic unsigned fork_generation;
static pthread_once_t atfork_once = PTHREAD_ONCE_INIT;
static void on_fork_child(void) { atomic_fetch_add(&fork_generation, 1); }
static void install_atfork(void) { pthread_atfork(NULL, NULL, on_fork_child); }

static inline void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

void vmr_par_range(int n, int align, int parts, int k, int *lo, int *hi)
{
    long chunk = ((long)n + parts - 1) / parts;
    chunk = (chunk + align - 1) / align * align;
    long a = chunk * k, b = a + chunk;
    *lo = (int)(a < n ? a : n);
    *hi = (int)(b < n ? b : n);
}

/* Thread t runs the chunks of job g it can claim: first its own share (the
 * chunks [t C / T, (t + 1) C / T), so that a thread keeps to the same data
 * from loop to loop), then any other still unclaimed (a thread the system
 * has descheduled does not hold up the others). Which thread runs a chunk
 * does not change what the chunk computes. */
static void run_chunks(vmr_pool *p, uint64_t g, int t, vmr_par_fn fn, void *ctx, int n, int align, int C)
{
    int T = p->nthreads;
    int first = (int)((long)t * C / T);
    for (int i = 0; i < C; i++) {
        int c = (first + i) % C;
        uint64_t v = atomic_load_explicit(&p->claimed[c], memory_order_relaxed);
        if (v >= g || !atomic_compare_exchange_strong(&p->claimed[c], &v, g))
            continue;
        int lo, hi;
        vmr_par_range(n, align, C, c, &lo, &hi);
        if (lo < hi)
            fn(ctx, c, lo, hi);
        atomic_fetch_add_explicit(&p->done, 1, memory_order_release);
    }
}

static void *worker(void *arg)
{
    worker_arg *w = arg;
    vmr_pool *p = w->p;
    int t = w->thread;
    free(w);
    uint64_t seen = 0;
    for (;;) {
        uint64_t g;
        int spins = 0;
        while ((g = atomic_load(&p->gen)) == seen) {
            if (++spins < SPIN_WORKER) {
                cpu_relax();
                continue;
            }
            pthread_mutex_lock(&p->mu);
            atomic_fetch_add(&p->sleepers, 1);
            while (atomic_load(&p->gen) == seen)
                pthread_cond_wait(&p->cv, &p->mu);
            atomic_fetch_sub(&p->sleepers, 1);
            pthread_mutex_unlock(&p->mu);
            spins = 0;
        }
        seen = g;
        if (p->quit)
            return NULL;
        /* the job of g; if the main thread has already moved on, every chunk
         * was claimed in g or later and none is claimed here */
        vmr_par_fn fn = p->fn;
        void *ctx = p->ctx;
        int n = p->n, align = p->align, C = p->chunks;
        if (atomic_load(&p->gen) != g)
            continue;
        run_chunks(p, g, t, fn, ctx, n, align, C);
    }
}

/* VMR_PIN_THREADS=1 (a benchmarking aid, docs/performance.md): thread k
 * of the pool, the calling thread as 0, is bound to the k-th CPU (mod
 * their count) the process may run on. Without it the system places the
 * threads, and on a loaded machine may put both on the same CPU. */
static void pin_threads(vmr_pool *p)
{
    const char *e = getenv("VMR_PIN_THREADS");
    if (!e || strcmp(e, "1") != 0)
        return;
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) != 0)
        return;
    int cpus[CPU_SETSIZE], n = 0;
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &set))
            cpus[n++] = c;
    if (n == 0)
        return;
    for (int k = 0; k < p->nthreads; k++) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(cpus[k % n], &one);
        pthread_setaffinity_np(k == 0 ? pthread_self() : p->th[k], sizeof one, &one);
    }
}

static vmr_pool *pool_new(int nthreads)
{
    pthread_once(&atfork_once, install_atfork);
    vmr_pool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->nthreads = nthreads;
    p->fork_gen = atomic_load(&fork_generation);
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    for (int k = 1; k < nthreads; k++) {
        worker_arg *w = malloc(sizeof *w);
        if (!w)
            break;
        w->p = p;
        w->thread = k;
        if (pthread_create(&p->th[k], NULL, worker, w) != 0) {
            free(w);
            break;
        }
        p->started++;
    }
    if (p->started != nthreads - 1) {
        vmr_pool_free(p);
        return NULL;
    }
    pin_threads(p);
    return p;
}

/* Wake the workers for the job already written into p; returns its number. */
static uint64_t publish(vmr_pool *p)
{
    atomic_store_explicit(&p->done, 0, memory_order_relaxed);
    uint64_t g = atomic_fetch_add(&p->gen, 1) + 1; /* seq_cst: the job before, the sleepers load after */
    if (atomic_load(&p->sleepers) > 0) {
        pthread_mutex_lock(&p->mu);
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
    }
    return g;
}

void vmr_pool_free(vmr_pool *p)
{
    if (!p)
        return;
    if (p->fork_gen != atomic_load(&fork_generation)) {
        /* inherited through fork: its threads do not exist here, and its mutex
         * may have been held at the fork; nothing to join, nothing safe to free */
        return;
    }
    if (p->started > 0) {
        p->quit = 1;
        publish(p);
        for (int k = 1; k <= p->started; k++)
            pthread_join(p->th[k], NULL);
    }
    pthread_cond_destroy(&p->cv);
    pthread_mutex_destroy(&p->mu);
    free(p);
}

int vmr_par_cpus(void)
{
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) {
        int n = CPU_COUNT(&set);
        if (n > 0)
            return n;
    }
    return 1;
}

int vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;

_Atomic int vmr_par_default_threads = 1;

int vmr_par_threads(const struct vmr_sim *s)
{
    int t = s->threads > 0 ? s->threads : atomic_load_explicit(&vmr_par_default_threads, memory_order_relaxed);
    return t > 1 ? t : 1;
}

int vmr_par_parts(const struct vmr_sim *s)
{
    int t = vmr_par_threads(s);
    if (t <= 1 || s->m.nv < vmr_par_min_vertices || s->par_off)
        return 1;
    int c = VMR_PAR_CHUNKS_PER_THREAD * t;
    return c < VMR_PAR_MAX_CHUNKS ? c : VMR_PAR_MAX_CHUNKS;
}

void vmr_par_for(struct vmr_sim *s, int n, int align, vmr_par_fn fn, void *ctx)
{
    int C = vmr_par_parts(s);
    if (C <= 1) {
        fn(ctx, 0, 0, n);
        return;
    }
    int T = vmr_par_threads(s);
    vmr_pool *p = s->pool;
    if (p && (p->nthreads != T || p->fork_gen != atomic_load(&fork_generation))) {
        vmr_pool_free(p);
        p = s->pool = NULL;
    }
    if (!p && !s->pool_failed) {
        p = s->pool = pool_new(T);
        s->pool_failed = p == NULL;
    }
    if (!p) { /* no threads: the same chunks, one after another */
        for (int k = 0; k < C; k++) {
            int lo, hi;
            vmr_par_range(n, align, C, k, &lo, &hi);
            if (lo < hi)
                fn(ctx, k, lo, hi);
        }
        return;
    }
    p->fn = fn;
    p->ctx = ctx;
    p->n = n;
    p->align = align;
    p->chunks = C;
    uint64_t g = publish(p);
    run_chunks(p, g, 0, fn, ctx, n, align, C);
    int spins = 0;
    while (atomic_load_explicit(&p->done, memory_order_acquire) < C) {
        if (++spins < SPIN_MAIN) {
            cpu_relax();
        } else {
            sched_yield();
            spins = 0;
        }
    }
}

int vmr_par_tune = 1;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int tuned(const struct vmr_sim *s)
{
    return vmr_par_tune && vmr_par_threads(s) > 1 && s->m.nv >= vmr_par_min_vertices;
}

void vmr_par_tune_begin(struct vmr_sim *s)
{
    if (!tuned(s)) {
        s->par_off = 0;
        return;
    }
    long k = s->tune_n % VMR_PAR_TUNE_PERIOD;
    if (k == 0)
        s->tune_sum[0] = s->tune_sum[1] = 0.0;
    if (k < VMR_PAR_TUNE_PROBE)
        s->par_off = 1; /* probe: one thread */
    else if (k < 2 * VMR_PAR_TUNE_PROBE)
        s->par_off = 0; /* probe: the threads */
    else if (k == 2 * VMR_PAR_TUNE_PROBE)
        s->par_off = s->tune_sum[1] > s->tune_sum[0]; /* the rest of the period: the faster */
    s->tune_t0 = now();
}

void vmr_par_tune_end(struct vmr_sim *s)
{
    if (!tuned(s))
        return;
    long k = s->tune_n % VMR_PAR_TUNE_PERIOD;
    if (k < 2 * VMR_PAR_TUNE_PROBE)
        s->tune_sum[k < VMR_PAR_TUNE_PROBE ? 0 : 1] += now() - s->tune_t0;
    s->tune_n++;
}
