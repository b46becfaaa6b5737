/* The minimisation of the preparation: T1 cycles, fourfold vertices, FIRE 2.0,
 * the converged flag of a state (docs/reliability.md, "Preparation that converges"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "core.h"

/* The preparation protocol up to the minimisation (cli/cmd_run.c): hot run
 * at T = 0.1 for 100 time units on noise stream 3. */
static vmr_sim *hot_tissue(int N, double p0, uint64_t seed)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = N;
    p.p0 = p0;
    p.seed = seed;
    p.T = 0.1;
    p.rate = 0.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    vmr_sim_set_noise_stream(s, 3);
    assert_int_equal(vmr_sim_run(s, 10000), 0);
    return s;
}

/* A tissue whose minimisation cycles: N = 64, p0 = 3.88, seed 9 (noise
 * version 2, the default): today's FIRE (no T1 budget) has not converged after
 * 1e6 iterations (43842 T1s: edges flip back and forth and every flip restarts
 * the inertia); with the per-edge budget it converges in 2660 (2053 flips
 * refused). The seed is chosen for the cycling, which is a property of the
 * tissue, not a threshold: over seeds 1-40 of this preparation, 5 (noise 1)
 * and 3 (noise 2) tissues are still cycling (> 2000 T1s) after 50000
 * iterations without the budget, 15 and 15 use the budget, and the budget
 * converges in all 40 and in 39 (not seed 22: slow with few T1s, near 50000
 * iterations under both versions, FIRE 2.0 too). Under noise
 * version 1 the tissue of seed 14 cycled (565603 iterations unbudgeted, 13259
 * budgeted); docs/validation.md "Unit-test thresholds under noise version 2". */
static void test_t1_cycles_converge(void **state)
{
    (void)state;
    vmr_sim *s = hot_tissue(64, 3.88, 9);
    vmr_sim *s0 = NULL;
    assert_int_equal(vmr_sim_copy(s, &s0), 0);
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    o.max_iter = 50000;
    vmr_minimize_stats st;
    assert_int_equal(vmr_sim_minimize_opts(s, &o, &st), VMR_OK);
    assert_true(st.converged);
    assert_true(st.iterations < 50000);
    assert_true(st.max_force < 1e-8);
    assert_true(st.t1_refused > 0); /* the budget did the work */
    assert_true(st.t1_events <= (long)o.t1_max_per_edge * vmr_sim_nedges(s));
    assert_int_equal(vmr_sim_prep_status(s), VMR_PREP_CONVERGED);
    assert_int_equal(vmr_sim_check(s), 0);
    assert_true(isfinite(vmr_sim_energy(s)));
    /* the same minimisation without the budget (today's FIRE) cycles */
    o.t1_max_per_edge = 0;
    assert_int_equal(vmr_sim_minimize_opts(s0, &o, &st), VMR_ERR_NOCONV);
    assert_false(st.converged);
    assert_true(st.max_force > 1e-8);
    assert_true(st.t1_events > 100);
    assert_int_equal(vmr_sim_prep_status(s0), VMR_PREP_UNCONVERGED);
    vmr_sim_free(&s);
    vmr_sim_free(&s0);
}

static void test_fire2_converges(void **state)
{
    (void)state;
    vmr_sim *s = hot_tissue(64, 3.88, 9); /* the cycling tissue above: 3338 iterations */
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    o.algorithm = VMR_MIN_FIRE2;
    o.max_iter = 50000;
    vmr_minimize_stats st;
    assert_int_equal(vmr_sim_minimize_opts(s, &o, &st), VMR_OK);
    assert_true(st.converged && st.max_force < 1e-8);
    assert_int_equal(vmr_sim_check(s), 0);
    vmr_sim_free(&s);
}

/* While no edge uses its budget the budgeted sweep is today's sweep: the
 * same bits (the default N = 100 preparation keeps its numbers). Seed 1's
 * tissue refuses no flip under either noise version (over seeds 1-40, 14 of
 * 40 refuse none under noise 1, 15 under noise 2). */
static void test_budget_unused_same_bits(void **state)
{
    (void)state;
    vmr_sim *a = hot_tissue(100, 3.9, 1), *b = NULL;
    assert_int_equal(vmr_sim_copy(a, &b), 0);
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    vmr_minimize_stats sa, sb;
    assert_int_equal(vmr_sim_minimize_opts(a, &o, &sa), VMR_OK);
    assert_int_equal(sa.t1_refused, 0);
    o.t1_max_per_edge = 0;
    assert_int_equal(vmr_sim_minimize_opts(b, &o, &sb), VMR_OK);
    assert_int_equal(sa.iterations, sb.iterations);
    int nv = vmr_sim_nverts(a);
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), (size_t)nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), (size_t)nv * sizeof(double));
    vmr_sim_free(&a);
    vmr_sim_free(&b);
}

/* The flag travels with the state: save/load, copy; bad options refused. */
static void test_status_saved(void **state)
{
    (void)state;
    vmr_sim *s = vmr_test_sim(36, 3.9, 2), *c = NULL, *l = NULL;
    assert_int_equal(vmr_sim_prep_status(s), VMR_PREP_UNKNOWN);
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    o.max_iter = 3;
    vmr_minimize_stats st;
    assert_int_equal(vmr_sim_minimize_opts(s, &o, &st), VMR_ERR_NOCONV);
    assert_int_equal(st.iterations, 3);
    assert_int_equal(vmr_sim_prep_status(s), VMR_PREP_UNCONVERGED);
    char path[512];
    snprintf(path, sizeof path, "%s/unconverged.state", vmr_test_tmpdir("minimize"));
    assert_int_equal(vmr_sim_save(s, path), 0);
    assert_int_equal(vmr_sim_load(path, &l), 0);
    assert_int_equal(vmr_sim_prep_status(l), VMR_PREP_UNCONVERGED);
    assert_int_equal(vmr_sim_copy(l, &c), 0);
    assert_int_equal(vmr_sim_prep_status(c), VMR_PREP_UNCONVERGED);
    o.max_iter = 100000;
    assert_int_equal(vmr_sim_minimize_opts(c, &o, &st), VMR_OK);
    assert_int_equal(vmr_sim_prep_status(c), VMR_PREP_CONVERGED);
    o.algorithm = 7;
    assert_int_equal(vmr_sim_minimize_opts(c, &o, &st), VMR_ERR_INVALID);
    vmr_sim_free(&s);
    vmr_sim_free(&c);
    vmr_sim_free(&l);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t1_cycles_converge),
        cmocka_unit_test(test_fire2_converges),
        cmocka_unit_test(test_budget_unused_same_bits),
        cmocka_unit_test(test_status_saved),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
