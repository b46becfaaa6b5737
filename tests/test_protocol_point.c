/* Steady-state points through their public API (vmrheo/point.h): stress
 * control holds the imposed stress within its error and shears forward
 * (a sign error in the feedback fails here, at library level), result.json
 * reads back what was written, the precision rule, the parameter check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/prepare.h"
#include "vmrheo/point.h"
#include "vmrheo/io.h"

/* a fluid tissue (p0 = 4.2 above the rigidity transition, warm) */
static vmr_sim *fluid(void)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 4.2;
    p.T = 2e-2;
    p.rate = 1e-3;
    vmr_prepare_opts o;
    vmr_prepare_opts_default(&o);
    o.time_hot = 5.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, &o, &s, NULL), 0);
    return s;
}

static void test_stress_control(void **state)
{
    (void)state;
    vmr_sim *s = fluid();
    char *d = vmr_test_tmpdir("pt_stress");
    const double target = 0.005;
    vmr_point_opts o;
    vmr_point_opts_default(&o);
    o.control = VMR_SHEAR_STRESS;
    o.value = target;
    o.segment.steps = 60000;
    o.segment.output_every = 50;
    o.steady.transient_strain = 0.5;
    vmr_point_result r;
    assert_int_equal(vmr_point_run(&s, d, &o, 0, &r), 0);
    print_message("sigma %.6g +- %.2g (target %g), gdot %.4g +- %.2g, steady %d\n", r.sigma, r.sigma_err, target,
                  r.gdot, r.gdot_err, r.steady);
    assert_int_equal(r.control, VMR_SHEAR_STRESS);
    assert_true(r.target == target);
    assert_int_equal(r.steps, 60000);
    /* Over seeds 1-20 (docs/validation.md, "Unit-test thresholds under noise
     * version 2"): sigma_err / target 0.074-0.112 under both noise versions,
     * (sigma - target) / sigma_err -1.5..1.24 (noise 1) and -0.97..1.16 (noise
     * 2), gdot / gdot_err 3.6-6.5 and 3.1-6.1. A stress of the wrong sign would
     * shear the fluid backwards (gdot about -0.008). */
    assert_true(r.sigma_err > 0 && r.sigma_err < 0.2 * target);
    assert_true(fabs(r.sigma - target) <= 2 * r.sigma_err);
    /* a positive stress shears a fluid forward */
    assert_true(r.gdot > 0 && r.gdot > 2 * r.gdot_err);
    assert_true(r.strain > 0);
    assert_true(fabs(r.eta - r.sigma / r.gdot) <= 1e-12 * fabs(r.eta));
    vmr_sim_free(&s);
}

/* A point whose strain never reaches the transient strain: under stress
 * control (a solid tissue held below its yield stress) it is kept, averaged
 * over its second half and flagged unsteady (too short); under rate control
 * it fails with a message, never as a "blow-up". */
static void test_arrested(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 3.7;
    p.T = 0.0;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 5.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, &po, &s, NULL), 0);
    char *d = vmr_test_tmpdir("pt_arrested");
    vmr_point_opts o;
    vmr_point_opts_default(&o);
    o.control = VMR_SHEAR_STRESS;
    o.value = 1e-3;
    o.segment.steps = 20000;
    o.segment.output_every = 50;
    o.steady.transient_strain = 0.5;
    vmr_point_result r;
    assert_int_equal(vmr_point_run(&s, d, &o, 0, &r), 0);
    print_message("arrested: strain %.3g, sigma %.4g +- %.2g, gdot %.3g +- %.2g, steady %d reason %d\n", r.strain,
                  r.sigma, r.sigma_err, r.gdot, r.gdot_err, r.steady, r.reason);
    assert_true(fabs(r.strain) < 0.5);
    assert_int_equal(r.steady, 0);
    assert_int_equal(r.reason, VMR_STEADY_TOO_SHORT);
    assert_true(isfinite(r.sigma) && isfinite(r.gdot));
    /* Over seeds 1-20 (both noise versions): |strain| <= 0.124, |sigma - 1e-3|
     * <= 7e-5, |gdot| <= 1.7e-4 (noise 1) and 1.4e-4 (noise 2), with gdot_err
     * 2e-5-6.6e-4: the mean rate is zero within its error. The old bound 1e-4
     * was below that error (7 of the 40 tissues exceeded it). The fluid of
     * test_stress_control flows at about 1.7e-3 under this stress. */
    assert_true(fabs(r.sigma - 1e-3) < 5e-4); /* the feedback holds the stress */
    assert_true(fabs(r.gdot) < 5e-4);          /* and the solid does not flow */
    char *d2 = vmr_test_tmpdir("pt_short_rate");
    o.control = VMR_SHEAR_RATE;
    o.value = 1e-3;
    o.segment.steps = 1000;
    assert_int_equal(vmr_point_run(&s, d2, &o, 0, &r), VMR_ERR_INVALID);
    print_message("rate control: %s\n", vmr_error_detail());
    assert_non_null(strstr(vmr_error_detail(), "never reached the transient strain"));
    vmr_sim_free(&s);
}

/* Stopping on precision (target_rel_err): the point ends before its maximum
 * strain with the measured error within the target, records it, and a
 * point interrupted and resumed ends at the same step with the same bits;
 * with the target off it runs its whole length. */
static long stop_calls, stop_at;
static int stop_after(void *user)
{
    (void)user;
    return ++stop_calls == stop_at;
}

static void test_stop_on_precision(void **state)
{
    (void)state;
    vmr_point_opts o;
    vmr_point_opts_default(&o);
    o.control = VMR_SHEAR_RATE;
    o.value = 5e-2;
    o.segment.strain = 60.0;
    o.segment.output_every = 10;
    o.steady.transient_strain = 0.2;
    o.target_rel_err = 0.05;
    o.min_strain = 0.5;
    vmr_sim *s = fluid();
    vmr_sim *s2 = NULL;
    assert_int_equal(vmr_sim_copy(s, &s2), 0);
    char *d = vmr_test_tmpdir("pt_prec");
    vmr_point_result r, q;
    /* over seeds 1-20 the point stopped at strain 1.0-41 (noise 1; seed 6 ran
     * its 60 without stopping) and 0.7-41 (noise 2, all stopped) */
    assert_int_equal(vmr_point_run(&s, d, &o, 0, &r), 0);
    print_message("on precision: strain %.3g of 60, steps %ld, sigma %.5g +- %.2g (rel %.3g), stopped %d\n", r.strain,
                  r.steps, r.sigma, r.sigma_err, r.response_rel_err, r.stopped_on_precision);
    assert_int_equal(r.stopped_on_precision, 1);
    assert_true(r.strain >= 0.5 && r.strain < 60.0);
    assert_true(r.response_rel_err <= 0.05 && r.steady && r.plateau);
    assert_true(fabs(r.response_rel_err - r.sigma_err / r.sigma) <= 1e-12);
    assert_true(o.stop_confidence == 2.0); /* the default */
    vmr_point_result rr;
    char *rj = vmr_path_join(d, "result.json");
    assert_int_equal(vmr_point_write(rj, &r), 0);
    assert_int_equal(vmr_point_read(rj, &rr), 0);
    assert_int_equal(rr.stopped_on_precision, 1);
    assert_true(rr.response_rel_err == r.response_rel_err);
    free(rj);
    /* interrupted a third of the way, then resumed: the same end, bit for bit */
    char *d2 = vmr_test_tmpdir("pt_prec_resume");
    vmr_point_opts oi = o;
    stop_calls = 0;
    stop_at = r.steps / 3;
    oi.segment.stop = stop_after;
    assert_int_equal(vmr_point_run(&s2, d2, &oi, 0, &q), VMR_ERR_INTERRUPTED);
    vmr_sim_free(&s2);
    assert_int_equal(vmr_point_run(&s2, d2, &o, 1, &q), 0);
    assert_int_equal(q.steps, r.steps); /* steps of the whole point */
    assert_int_equal(q.stopped_on_precision, 1);
    assert_memory_equal(&q.sigma, &r.sigma, sizeof r.sigma);
    assert_memory_equal(&q.sigma_err, &r.sigma_err, sizeof r.sigma_err);
    vmr_sim_free(&s2);
    /* off: the whole length */
    vmr_point_opts of = o;
    of.target_rel_err = 0.0;
    of.segment.strain = 2.0;
    char *d3 = vmr_test_tmpdir("pt_prec_off");
    assert_int_equal(vmr_point_run(&s, d3, &of, 0, &q), 0);
    assert_int_equal(q.stopped_on_precision, 0);
    assert_true(fabs(q.strain - 2.0) < 1e-6);
    of.target_rel_err = 1.5;
    assert_int_equal(vmr_point_run(&s, d3, &of, 0, &q), VMR_ERR_INVALID);
    of.target_rel_err = 0.05;
    of.stop_confidence = -1.0;
    assert_int_equal(vmr_point_run(&s, d3, &of, 0, &q), VMR_ERR_INVALID);
    vmr_sim_free(&s);
}

/* Under rate control the rate is the imposed one, exactly, and the stress
 * of a fluid is positive. */
static void test_rate_control(void **state)
{
    (void)state;
    vmr_sim *s = fluid();
    char *d = vmr_test_tmpdir("pt_rate");
    vmr_point_opts o;
    vmr_point_opts_default(&o);
    o.value = 2e-2;
    o.segment.strain = 2.0;
    o.segment.output_every = 20;
    o.steady.transient_strain = 0.5;
    vmr_point_result r;
    assert_int_equal(vmr_point_run(&s, d, &o, 0, &r), 0);
    assert_int_equal(r.control, VMR_SHEAR_RATE);
    assert_true(r.gdot == 2e-2 && r.gdot_err == 0);
    assert_true(r.sigma > 0);
    assert_true(fabs(r.strain - 2.0) < 1e-3);
    vmr_sim_free(&s);
}

static void test_result_round_trip(void **state)
{
    (void)state;
    vmr_point_result r, q;
    memset(&r, 0, sizeof r);
    r.control = VMR_SHEAR_STRESS;
    r.direction = VMR_POINT_DOWN;
    r.target = 0.125;
    r.sigma = 0.1250000000000001;
    r.sigma_err = 1e-4;
    r.gdot = 3.3e-3;
    r.gdot_err = 1e-4;
    r.eta = r.sigma / r.gdot;
    r.eta_err = NAN; /* stored as null, read back as NaN */
    r.steps = 123456;
    r.steady = 1;
    r.n_blocks = 16;
    r.seed = 18446744073709551615ull;
    r.checks = 3;
    r.t1_refused = -1;
    r.prep_converged = 0;
    char *d = vmr_test_tmpdir("pt_json");
    char p[600];
    snprintf(p, sizeof p, "%s/result.json", d);
    assert_int_equal(vmr_point_write(p, &r), 0);
    assert_int_equal(vmr_point_read(p, &q), 0);
    assert_int_equal(q.control, VMR_SHEAR_STRESS);
    assert_int_equal(q.direction, VMR_POINT_DOWN);
    assert_true(q.sigma == r.sigma && q.gdot == r.gdot && q.target == r.target);
    assert_true(isnan(q.eta_err));
    assert_int_equal(q.steps, 123456);
    assert_true(q.seed == r.seed);
    assert_int_equal(q.t1_refused, -1);
    assert_int_equal(q.prep_converged, 0);
    /* not a point result */
    FILE *f = fopen(p, "w");
    fputs("{\"control\": 3}\n", f);
    fclose(f);
    assert_int_equal(vmr_point_read(p, &q), VMR_ERR_FORMAT);
}

/* Precise: the measured response's error at most VMR_POINT_PRECISE_REL of it. */
static void test_precise(void **state)
{
    (void)state;
    vmr_point_result r;
    memset(&r, 0, sizeof r);
    r.control = VMR_SHEAR_RATE;
    r.sigma = 1.0;
    r.sigma_err = VMR_POINT_PRECISE_REL;
    r.gdot_err = 100; /* not the response under rate control */
    assert_int_equal(vmr_point_precise(&r), 1);
    r.sigma_err = 1.01 * VMR_POINT_PRECISE_REL;
    assert_int_equal(vmr_point_precise(&r), 0);
    r.control = VMR_SHEAR_STRESS;
    r.gdot = -2.0;
    r.gdot_err = 0.3;
    assert_int_equal(vmr_point_precise(&r), 1);
    r.gdot_err = NAN;
    assert_int_equal(vmr_point_precise(&r), 0);
}

/* A point whose rate the integrator cannot take is refused before any work. */
static void test_check(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    assert_int_equal(vmr_point_check(&p, VMR_SHEAR_RATE, 1e-2), 0);
    assert_int_not_equal(vmr_point_check(&p, VMR_SHEAR_RATE, 2.0 / p.dt), 0);
    assert_non_null(strstr(vmr_error_detail(), "shear.rate"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stress_control), cmocka_unit_test(test_arrested), cmocka_unit_test(test_stop_on_precision), cmocka_unit_test(test_rate_control),
        cmocka_unit_test(test_result_round_trip), cmocka_unit_test(test_precise), cmocka_unit_test(test_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
