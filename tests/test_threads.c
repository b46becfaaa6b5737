/* Both cores on one tissue (src/parallel.c, docs/performance.md "Both cores
 * on one tissue"): the step on 1, 2 and 3 threads gives the same bits, also
 * through a save/load split and in the child of a fork. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "testutil.h"
#include "core.h"
#include "parallel.h"

/* A sheared thermal tissue with T1s, minimised, as the runs start. */
static vmr_sim *sheared(int N)
{
    vmr_sim *s = vmr_test_sim(N, 3.9, 11);
    long it;
    vmr_sim_minimize(s, 1e-8, 20000, &it);
    vmr_params p = *vmr_sim_params(s);
    p.T = 2e-3;
    p.rate = 0.02;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    return s;
}

typedef struct {
    long t1;
    double sig[3];
} summary;

static void summarise(vmr_sim *s, summary *o)
{
    vmr_observables ob;
    vmr_sim_observe(s, &ob);
    o->t1 = vmr_sim_t1_count(s);
    o->sig[0] = ob.sigma_xx;
    o->sig[1] = ob.sigma_xy;
    o->sig[2] = ob.sigma_yy;
}

static void assert_same(vmr_sim *a, vmr_sim *b)
{
    int nv = vmr_sim_nverts(a);
    assert_int_equal(nv, vmr_sim_nverts(b));
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), nv * sizeof(double));
    summary sa, sb;
    summarise(a, &sa);
    summarise(b, &sb);
    assert_int_equal(sa.t1, sb.t1);
    assert_memory_equal(sa.sig, sb.sig, sizeof sa.sig);
}

/* threads 1, 2, 3 from one start: the same positions, stresses and T1
 * counts after a few hundred steps; the tissue below the size threshold
 * runs on threads only because the test lowers it. */
static void run_threads(int N, int min_vertices, long steps)
{
    vmr_par_min_vertices = min_vertices;
    vmr_par_tune = 0; /* the threads on every step, not only where they measure faster */
    vmr_sim *s0 = sheared(N);
    vmr_sim *r[3];
    for (int k = 0; k < 3; k++) {
        assert_int_equal(vmr_sim_copy(s0, &r[k]), 0);
        assert_int_equal(vmr_sim_set_threads(r[k], k + 1), 0);
        assert_int_equal(vmr_sim_threads(r[k]), k + 1);
        assert_int_equal(vmr_sim_run(r[k], steps), 0);
        if (k > 0) /* the workers ran (or could not start: then the chunks ran in turn) */
            assert_true(r[k]->pool != NULL || r[k]->pool_failed);
    }
    assert_true(vmr_sim_t1_count(r[0]) - vmr_sim_t1_count(s0) > 10);
    assert_same(r[0], r[1]);
    assert_same(r[0], r[2]);
    /* a split through a checkpoint on other thread counts: 2 threads, save,
     * load, 3 threads */
    vmr_sim *a;
    assert_int_equal(vmr_sim_copy(s0, &a), 0);
    vmr_sim_set_threads(a, 2);
    assert_int_equal(vmr_sim_run(a, steps / 3), 0);
    vmr_sim *b = vmr_test_reload(a);
    assert_non_null(b);
    assert_int_equal(vmr_sim_threads(b), 1); /* not part of the state */
    vmr_sim_set_threads(b, 3);
    assert_int_equal(vmr_sim_run(b, steps - steps / 3), 0);
    assert_same(r[0], b);
    for (int k = 0; k < 3; k++)
        vmr_sim_free(&r[k]);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&s0);
    vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;
    vmr_par_tune = 1;
}

static void test_small_lowered(void **state)
{
    (void)state;
    run_threads(400, 0, 400); /* 800 vertices: chunks of 64-112, uneven last ones */
}

static void test_above_threshold(void **state)
{
    (void)state;
    run_threads(1600, VMR_PAR_MIN_VERTICES, 200);
}

/* The child of a fork steps a tissue whose workers ran in the parent (the
 * CLI's worker pool forks after the preparation): it starts its own and
 * gives the parent's bits, rather than waiting on threads it does not have. */
static void test_fork(void **state)
{
    (void)state;
    vmr_par_min_vertices = 0;
    vmr_par_tune = 0;
    vmr_sim *s = sheared(100);
    vmr_sim_set_threads(s, 2);
    assert_int_equal(vmr_sim_run(s, 20), 0);
    vmr_sim *ref;
    assert_int_equal(vmr_sim_copy(s, &ref), 0);
    vmr_sim_set_threads(ref, 1);
    assert_int_equal(vmr_sim_run(ref, 50), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        alarm(60);
        int ok = vmr_sim_run(s, 50) == 0 &&
                 memcmp(vmr_sim_x(s), vmr_sim_x(ref), vmr_sim_nverts(s) * sizeof(double)) == 0 &&
                 memcmp(vmr_sim_y(s), vmr_sim_y(ref), vmr_sim_nverts(s) * sizeof(double)) == 0;
        vmr_sim_free(&s);
        _exit(ok ? 0 : 1);
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    /* and the parent's own workers still run */
    assert_int_equal(vmr_sim_run(s, 50), 0);
    assert_memory_equal(vmr_sim_x(s), vmr_sim_x(ref), vmr_sim_nverts(s) * sizeof(double));
    vmr_sim_free(&s);
    vmr_sim_free(&ref);
    vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;
    vmr_par_tune = 1;
}

/* With the tuner on (the default), a run switching between the threads and
 * one thread across its probes ends as the one-thread run. */
static void test_tuned(void **state)
{
    (void)state;
    vmr_par_min_vertices = 0;
    vmr_sim *a = sheared(400), *b;
    assert_int_equal(vmr_sim_copy(a, &b), 0);
    vmr_sim_set_threads(b, 2);
    assert_int_equal(vmr_sim_run(a, VMR_PAR_TUNE_PERIOD + 40), 0);
    assert_int_equal(vmr_sim_run(b, VMR_PAR_TUNE_PERIOD + 40), 0);
    assert_non_null(b->pool); /* the threads' probe ran */
    assert_same(a, b);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;
}

/* A worker that falls behind (here: it sleeps in its first chunk, as if the
 * system had descheduled it) does not hold up the loop: the main thread
 * takes over the chunks of its share it has not claimed, and every chunk
 * still runs exactly once. (The pool's hand-over is measured in
 * docs/performance.md; a version with per-thread counters on their own
 * cache lines and no stealing by workers measured no faster.) */
typedef struct {
    pthread_t main;
    _Atomic int runs[VMR_PAR_MAX_CHUNKS];
    _Atomic int by_main[VMR_PAR_MAX_CHUNKS];
    _Atomic int slept;
} takeover_job;

static void takeover_part(void *ctx, int part, int lo, int hi)
{
    (void)lo;
    (void)hi;
    takeover_job *j = ctx;
    int mine = pthread_equal(pthread_self(), j->main);
    if (!mine && atomic_exchange(&j->slept, 1) == 0) {
        struct timespec ts = {0, 50 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    atomic_fetch_add(&j->runs[part], 1);
    atomic_fetch_add(&j->by_main[part], mine);
}

static void test_take_over(void **state)
{
    (void)state;
    vmr_par_min_vertices = 0;
    vmr_sim *s = vmr_test_sim(100, 3.9, 1);
    vmr_sim_set_threads(s, 2);
    int C = vmr_par_parts(s);
    assert_int_equal(C, 2 * VMR_PAR_CHUNKS_PER_THREAD);
    for (int round = 0; round < 3; round++) {
        takeover_job j;
        memset(&j, 0, sizeof j);
        j.main = pthread_self();
        vmr_par_for(s, 1000, 8, takeover_part, &j);
        int main_took = 0;
        for (int c = 0; c < C; c++) {
            assert_int_equal(j.runs[c], 1);
            if (c >= C / 2)
                main_took += j.by_main[c];
        }
        if (s->pool) /* else the chunks ran in turn on this thread */
            assert_true(main_took >= 1);
        else
            assert_int_equal(main_took, C / 2);
    }
    vmr_sim_free(&s);
    vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;
}

static void test_api(void **state)
{
    (void)state;
    vmr_sim *s = vmr_test_sim(36, 3.9, 1);
    assert_int_equal(vmr_sim_threads(s), 1);
    assert_int_equal(vmr_sim_set_threads(s, -1), VMR_ERR_INVALID);
    assert_int_equal(vmr_sim_set_threads(s, 0), 0);
    assert_true(vmr_sim_threads(s) >= 1 && vmr_sim_threads(s) <= VMR_MAX_THREADS);
    assert_int_equal(vmr_sim_set_threads(s, 1000), 0);
    assert_int_equal(vmr_sim_threads(s), VMR_MAX_THREADS);
    vmr_sim_free(&s);
    /* the chunks cover [0, n) in order, each but the last a multiple of align */
    int n = 1000, C = 12, next = 0;
    for (int k = 0; k < C; k++) {
        int lo, hi;
        vmr_par_range(n, 64, C, k, &lo, &hi);
        assert_int_equal(lo, next);
        assert_true(hi >= lo);
        assert_true(hi == n || (hi - lo) % 64 == 0);
        next = hi;
    }
    assert_int_equal(next, n);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_api),
        cmocka_unit_test(test_small_lowered),
        cmocka_unit_test(test_above_threshold),
        cmocka_unit_test(test_fork),
        cmocka_unit_test(test_tuned),
        cmocka_unit_test(test_take_over),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
