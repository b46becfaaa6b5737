/* Stress control at the level of the library (include/vmrheo/sim.h): the
 * feedback d gdot/dt = B (sigma0 - sigma) of src/shear.c, checked step by
 * step and by its steady state in a fluid tissue. Before this test a sign
 * error in the feedback was caught only by the CLI's flow-curve test. */
#include <math.h>
#include <stdio.h>
#include "testutil.h"

/* A small fluid tissue (p0 = 4.2 above p0*, T = 2e-2), run at rest for a
 * while so that it has forgotten the Voronoi tessellation, then switched to
 * stress control with target sigma0 and gdot = 0. */
static vmr_sim *fluid(double sigma0, int convention)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 4.2;
    p.T = 2e-2;
    p.seed = 7;
    p.rate = 0.0;
    p.stress_convention = convention;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), VMR_OK);
    assert_int_equal(vmr_sim_run(s, 2000), VMR_OK);
    p.shear_mode = VMR_SHEAR_STRESS;
    p.stress = sigma0;
    assert_int_equal(vmr_sim_set_params(s, &p), VMR_OK);
    assert_true(vmr_sim_shear_rate(s) == 0.0);
    return s;
}

/* One step: gdot changes by exactly B (sigma0 - sigma) dt, with sigma the
 * sim's convention of the shear stress at the start of the step; sigma below
 * the target speeds the shear up, above it slows it down. Both conventions. */
static void test_feedback_step(void **state)
{
    (void)state;
    for (int conv = 0; conv < 2; conv++) {
        for (int side = -1; side <= 1; side += 2) {
            vmr_sim *s = fluid(0.0, conv);
            double sig[3];
            vmr_sim_stress(s, conv, sig);
            vmr_params p = *vmr_sim_params(s);
            p.stress = sig[1] - side * 0.01; /* side +1: sigma > sigma0 */
            p.B = 2.5;
            assert_int_equal(vmr_sim_set_params(s, &p), VMR_OK);
            double g0 = vmr_sim_shear_rate(s);
            assert_int_equal(vmr_sim_step(s), VMR_OK);
            double dg = vmr_sim_shear_rate(s) - g0;
            double want = p.B * (p.stress - sig[1]) * p.dt;
            print_message("convention %d: sigma %.6g sigma0 %.6g: d gdot %.6g (want %.6g)\n", conv,
                          sig[1], p.stress, dg, want);
            assert_true(side < 0 ? dg > 0 : dg < 0);
            assert_true(fabs(dg - want) <= 1e-12 * fabs(want));
            /* the rate sheared the box in the same step's clock */
            assert_true(vmr_sim_strain(s) == 0.0); /* strain advanced with the old gdot = 0 */
            assert_int_equal(vmr_sim_step(s), VMR_OK);
            assert_true(vmr_test_reldiff(vmr_sim_strain(s), dg * p.dt, 0) < 1e-12);
            vmr_sim_free(&s);
        }
    }
}

/* Mean and standard error of x over nb equal blocks. */
static void block_mean(const double *x, int n, int nb, double *mean, double *err)
{
    int len = n / nb;
    double sum = 0, sum2 = 0;
    for (int b = 0; b < nb; b++) {
        double m = 0;
        for (int i = 0; i < len; i++)
            m += x[b * len + i];
        m /= len;
        sum += m;
        sum2 += m * m;
    }
    *mean = sum / nb;
    *err = sqrt((sum2 / nb - *mean * *mean) / (nb - 1));
}

/* Steady state: a positive target gives a positive mean rate and a negative
 * target a negative one (each beyond 3 standard errors), and the mean stress
 * sampled independently of the feedback (vmr_sim_stress every 10 steps)
 * equals the target within 3 of its standard errors. With the sign of the
 * feedback flipped the rate runs away (VMR_ERR_BLOWUP) or has the wrong sign. */
static void test_steady_state(void **state)
{
    (void)state;
    enum { TRANSIENT = 5000, STEPS = 40000, EVERY = 10, NS = STEPS / EVERY, NB = 10 };
    static double sg[NS], gd[NS];
    const double sigma0 = 0.01;
    double rate[2], rerr[2];
    for (int k = 0; k < 2; k++) {
        double target = k ? -sigma0 : sigma0;
        vmr_sim *s = fluid(target, VMR_STRESS_PAPER);
        assert_int_equal(vmr_sim_run(s, TRANSIENT), VMR_OK);
        double strain0 = vmr_sim_strain(s), t0 = vmr_sim_time(s);
        long t1 = vmr_sim_t1_count(s);
        for (int i = 0; i < NS; i++) {
            double sig[3];
            vmr_sim_stress(s, VMR_STRESS_PAPER, sig);
            sg[i] = sig[1];
            gd[i] = vmr_sim_shear_rate(s);
            assert_int_equal(vmr_sim_run(s, EVERY), VMR_OK);
        }
        double ms, es, mg, eg;
        block_mean(sg, NS, NB, &ms, &es);
        block_mean(gd, NS, NB, &mg, &eg);
        double mean_rate = (vmr_sim_strain(s) - strain0) / (vmr_sim_time(s) - t0);
        print_message("sigma0 %g: sigma %.5g +- %.2g, gdot %.5g +- %.2g (strain/time %.5g), T1s %ld\n",
                      target, ms, es, mg, eg, mean_rate, vmr_sim_t1_count(s));
        assert_true(target > 0 ? mg > 3 * eg : mg < -3 * eg);
        assert_true(target > 0 ? mean_rate > 0 : mean_rate < 0);
        assert_true(fabs(ms - target) < 3 * es);
        assert_true(es < 0.2 * sigma0); /* the error is small enough to mean something */
        assert_true(vmr_sim_t1_count(s) > t1); /* it flowed by rearrangements */
        rate[k] = mg;
        rerr[k] = eg;
        vmr_sim_free(&s);
    }
    /* the same tissue, mirrored target: rates of opposite sign and equal size
     * within the errors */
    assert_true(fabs(rate[0] + rate[1]) < 3 * sqrt(rerr[0] * rerr[0] + rerr[1] * rerr[1]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_feedback_step),
        cmocka_unit_test(test_steady_state),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
