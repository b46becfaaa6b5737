/* The rheometer's transient tests through their public API
 * (vmrheo/rheometer.h): against the analytic modulus of the regular
 * hexagonal tissue at T = 0 (step-strain plateau, creep compliance, start-up
 * slope; docs/protocols.md "Hexagonal reference"), the behaviour of a
 * disordered solid (start-up overshoot, creep arrest below and flow above the
 * yield stress, the shear-reversal transient), and bitwise resume. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/io.h"
#include "vmrheo/point.h"
#include "vmrheo/prepare.h"
#include "vmrheo/rheometer.h"
#include "vmrheo/table.h"

/* the regular hexagonal tissue at p0 = 3.6, T = 0, paper convention */
static vmr_sim *hexagonal(vmr_params *p)
{
    vmr_params_default(p);
    p->initial = VMR_INITIAL_HEXAGONAL;
    p->n_species = 1;
    p->A0[0] = 1.0;
    p->N = 36;
    p->p0 = 3.6;
    p->T = 0.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(p, &s), 0);
    return s;
}

/* a disordered solid: p0 = 3.7, prepared, T = 0 (or T) */
static vmr_sim *disordered(double T, uint64_t seed, int N)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = N;
    p.p0 = 3.7;
    p.T = T;
    p.seed = seed;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, NULL, &s, NULL), 0);
    return s;
}

/* Step strain of the hexagonal tissue: the plateau of G(t) is G within 2 %
 * (measured 0.04 %: the nonlinearity at gamma0 = 0.01); G(0+) is the affine
 * modulus 3/2 G (no time to relax). */
static void test_step_strain_hexagonal(void **state)
{
    (void)state;
    vmr_params p;
    vmr_sim *s = hexagonal(&p);
    double G = vmr_hexagonal_shear_modulus(&p, p.stress_convention);
    vmr_step_strain_opts o;
    vmr_step_strain_opts_default(&o);
    o.gamma0 = 0.01;
    o.t_relax = 50;
    o.segment.output_every = 10;
    vmr_step_strain_result r;
    char *d = vmr_test_tmpdir("rh_step");
    assert_int_equal(vmr_step_strain_run(s, d, &o, 0, &r), 0);
    print_message("step strain: G0 %.6g, plateau %.8g +- %.2g, G %.8g (ratio %.5f), tau %.3g, sigma before %.2g\n",
                  r.G0, r.plateau, r.plateau_err, G, r.plateau / G, r.tau, r.sigma_before);
    assert_true(fabs(r.plateau / G - 1) < 0.02);
    assert_true(fabs(r.G0 / (1.5 * G) - 1) < 0.02);
    assert_true(fabs(r.sigma_before) < 1e-12);
    assert_true(r.tau > 0 && r.tau < 10);
    assert_int_equal(r.series.n, 501);
    for (int i = 0; i < r.series.n; i++)
        assert_true(r.series.strain[i] == 0.01);
    /* the CSV has the named columns */
    char path[600];
    snprintf(path, sizeof path, "%s/step.csv", d);
    assert_int_equal(vmr_step_strain_write_csv(path, &r), 0);
    vmr_table *t = NULL;
    assert_int_equal(vmr_table_read(path, &t), 0);
    int cg = vmr_table_column(t, "modulus");
    assert_true(cg >= 0 && vmr_table_column(t, "t") >= 0 && vmr_table_column(t, "sigma_xy") >= 0);
    double g;
    assert_int_equal(vmr_table_number(t, vmr_table_rows(t) - 1, cg, 0, &g), 0);
    assert_true(fabs(g / G - 1) < 0.02);
    vmr_table_free(&t);
    vmr_step_strain_result_free(&r);
    vmr_sim_free(&s);
}

/* Creep of the hexagonal tissue: J(t1) -> 1/G (2 %) and full recovery. With
 * shear.B = 10 the feedback's ringing (period 2 pi / sqrt(B G)) has decayed by
 * t1 = 100; with the default B = 1 it has not, but the late mean of J is 1/G. */
static void test_creep_hexagonal(void **state)
{
    (void)state;
    vmr_params p;
    vmr_sim *s = hexagonal(&p);
    double G = vmr_hexagonal_shear_modulus(&p, p.stress_convention);
    vmr_creep_opts o;
    vmr_creep_opts_default(&o);
    o.sigma0 = 0.01 * G;
    o.t_creep = 100;
    o.t_recovery = 100;
    o.B = 10;
    o.segment.output_every = 100;
    vmr_creep_result r;
    char *d = vmr_test_tmpdir("rh_creep");
    assert_int_equal(vmr_creep_run(s, d, &o, 0, &r), 0);
    print_message("creep B = 10: J(t1) %.6g, late %.6g, 1/G %.6g (ratio %.5f), rate %.2g +- %.2g, flows %d, "
                  "recovered %.5f\n", r.compliance, r.compliance_late, 1 / G, r.compliance * G, r.creep_rate,
                  r.creep_rate_err, r.flows, r.recovered_fraction);
    assert_true(fabs(r.compliance * G - 1) < 0.02);
    assert_int_equal(r.flows, 0);
    assert_true(fabs(r.recovered_fraction - 1) < 0.02);
    assert_int_equal(r.series.n, 201); /* 101 creep rows, 100 recovery rows after the shared one */
    assert_int_equal(r.series.phase[100], 0);
    assert_int_equal(r.series.phase[101], 1);
    assert_true(fabs(r.series.t[200] - 200) < 1e-9);
    vmr_creep_result_free(&r);
    o.B = 0; /* the simulation's, 1 */
    o.t_creep = 300;
    o.t_recovery = 0;
    char *d2 = vmr_test_tmpdir("rh_creep_b1");
    assert_int_equal(vmr_creep_run(s, d2, &o, 0, &r), 0);
    print_message("creep B = 1: J(t1) %.6g, late mean %.6g, 1/G %.6g\n", r.compliance, r.compliance_late, 1 / G);
    assert_true(fabs(r.compliance_late * G - 1) < 0.02);
    assert_int_equal(r.series.n, 301);
    vmr_creep_result_free(&r);
    vmr_sim_free(&s);
}

/* Start-up of the hexagonal tissue at a low rate: sigma = G gamma at small
 * strain (the slope within 2 %). */
static void test_startup_hexagonal(void **state)
{
    (void)state;
    vmr_params p;
    vmr_sim *s = hexagonal(&p);
    double G = vmr_hexagonal_shear_modulus(&p, p.stress_convention);
    vmr_startup_opts o;
    vmr_startup_opts_default(&o);
    o.rate = 1e-4;
    o.strain = 0.03;
    o.segment.output_every = 10;
    vmr_startup_result r;
    char *d = vmr_test_tmpdir("rh_startup");
    assert_int_equal(vmr_startup_run(s, d, &o, 0, &r), 0);
    print_message("start-up: modulus %.6g, G %.6g (ratio %.5f); sigma(0.03) %.6g, closed form %.6g\n", r.modulus, G,
                  r.modulus / G, r.series.sigma[r.series.n - 1],
                  vmr_hexagonal_shear_stress(&p, p.stress_convention, 0.03));
    assert_true(fabs(r.modulus / G - 1) < 0.02);
    assert_true(fabs(r.series.sigma[r.series.n - 1] / vmr_hexagonal_shear_stress(&p, p.stress_convention, 0.03) - 1) <
                0.02);
    assert_int_equal(r.steps, 30000);
    vmr_startup_result_free(&r);
    vmr_sim_free(&s);
}

/* The disordered solid at p0 = 3.7, T = 0, N = 400, sheared at 0.1 and 0.05 from the quenched
 * state: the stress overshoots the stress the tissue flows at, at a strain of order 1, for two
 * seeds. The flow stress sigma_f is measured on the same tissue after a long shear: sheared at
 * 0.1 to strain 4, then a start-up of 4 more (its late mean, strain 6-8); the late mean of the
 * fresh start-up (strain 2-4) is still above it. A start-up without an overshoot, that of the
 * pre-sheared tissue, has peak / sigma_f = 1.07-1.32 per run (the fluctuations' maximum), and
 * the mean over two seeds 1.10-1.28. Over seeds 1-30 (noise 1 and 2 alike) the fresh start-up's
 * peak / sigma_f was 1.21-1.78 (noise 1) and 1.19-1.97 (noise 2) per run, mean 1.51 (sd 0.13),
 * its mean over the 4 runs of two seeds 1.41-1.63 and 1.43-1.67, the peak strain 1.18-2.71: we
 * require 1.1 per run, 1.33 for the mean, the peak strain in (0.5, 3). At N = 100 (this test
 * before) the fluctuations hide the overshoot: the pre-sheared tissue's peak over its late mean
 * is 1.13-1.84, as large as the fresh one's (docs/validation.md, "Unit-test thresholds under
 * noise version 2"). */
static void test_startup_overshoot(void **state)
{
    (void)state;
    double mean = 0;
    for (uint64_t seed = 1; seed <= 2; seed++) {
        vmr_sim *s = disordered(0.0, seed, 400);
        vmr_startup_opts o;
        vmr_startup_opts_default(&o);
        o.rate = 0.1;
        o.strain = 4;
        o.peak_window = 11;
        o.segment.output_every = 10;
        double rates[2] = {0.1, 0.05};
        vmr_startup_result r[2], f;
        char *d = vmr_test_tmpdir("rh_overshoot");
        assert_int_equal(vmr_startup_sweep(s, d, rates, 2, &o, 0, r), 0);
        /* the flow stress: shear to strain 4 at 0.1, then a start-up of 4 more */
        vmr_sim *c = NULL;
        assert_int_equal(vmr_sim_copy(s, &c), 0);
        vmr_params p = *vmr_sim_params(c);
        p.shear_mode = VMR_SHEAR_RATE;
        p.rate = 0.1;
        assert_int_equal(vmr_sim_set_params(c, &p), 0);
        assert_int_equal(vmr_sim_run(c, llround(4.0 / (p.rate * p.dt))), 0);
        char *df = vmr_test_tmpdir("rh_overshoot_flow");
        assert_int_equal(vmr_startup_run(c, df, &o, 0, &f), 0);
        double sf = f.steady_stress;
        print_message("seed %d: flow stress %.4g +- %.2g (pre-sheared start-up: peak / sigma_f %.3f)\n", (int)seed, sf,
                      f.steady_stress_err, f.peak_stress / sf);
        assert_true(sf > 0);
        for (int k = 0; k < 2; k++) {
            print_message("seed %d rate %g: peak %.4g at strain %.3g, late mean %.4g +- %.2g, peak / sigma_f %.3f\n",
                          (int)seed, rates[k], r[k].peak_stress, r[k].peak_strain, r[k].steady_stress,
                          r[k].steady_stress_err, r[k].peak_stress / sf);
            assert_true(r[k].peak_stress > 1.1 * sf);
            assert_true(r[k].peak_strain > 0.5 && r[k].peak_strain < 3);
            mean += r[k].peak_stress / sf / 4;
            vmr_startup_result_free(&r[k]);
        }
        vmr_startup_result_free(&f);
        vmr_sim_free(&c);
        vmr_sim_free(&s);
    }
    print_message("mean peak / sigma_f %.3f\n", mean);
    assert_true(mean > 1.33);
}

/* Creep of the disordered solid at T = 2e-4: below the yield stress it
 * arrests (the late creep rate within 3 errors of 0), above it flows (a rate
 * beyond 3 errors and a strain), the viscosity bifurcation; the yield bracket. */
static void test_creep_bifurcation(void **state)
{
    (void)state;
    vmr_sim *s = disordered(2e-4, 1, 64);
    vmr_creep_opts o;
    vmr_creep_opts_default(&o);
    o.t_creep = 200;
    o.t_recovery = 50;
    o.segment.output_every = 100;
    const double sig[2] = {0.08, 0.4};
    vmr_creep_result r[2];
    char *d = vmr_test_tmpdir("rh_bif");
    assert_int_equal(vmr_creep_sweep(s, d, sig, 2, &o, 0, r), 0);
    for (int k = 0; k < 2; k++)
        print_message("sigma0 %g: J(t1) %.4g, rate %.3g +- %.2g, eta %.3g +- %.2g, flows %d, recovered %.3g\n", sig[k],
                      r[k].compliance, r[k].creep_rate, r[k].creep_rate_err, r[k].viscosity, r[k].viscosity_err,
                      r[k].flows, r[k].recovered_strain);
    /* over seeds 1, 3, .., 19 (noise 1 and 2): |rate| / error at 0.08 was 0.02-0.31, the viscosity's
     * relative error at 0.4 below 0.025, the recovered strain 0.54-0.83 */
    assert_int_equal(r[0].flows, 0);
    assert_true(fabs(r[0].creep_rate) < 3 * r[0].creep_rate_err);
    assert_int_equal(r[1].flows, 1);
    assert_true(r[1].creep_rate > 0 && r[1].viscosity > 0 && r[1].viscosity_err < 0.2 * r[1].viscosity);
    /* an arrested solid recovers part of its strain, elastically */
    assert_true(r[0].recovered_strain > 0);
    double lo, hi;
    vmr_creep_yield_bracket(r, 2, &lo, &hi);
    assert_true(lo == 0.08 && hi == 0.4);
    /* The flowing creep is a point of the flow curve: rate control at its creep rate, continued
     * from the creep's flowing end state (DIR/s001/creep/final.state), gives back sigma0. Over
     * seeds 1-10, 13, 15 (noise 1) and 1-12 (noise 2) sigma / sigma0 - 1 was -3.7 %..+1.3 % and
     * -1.6 %..+0.8 % (seed 1: -0.8 %); we allow 6 %. The combined errors (0.002-0.01) are too
     * small for a 3-error bound (3.2 errors at noise 2, seed 5). Started from the quenched solid
     * instead (as this test did before), the rate-controlled tissue settles, under both
     * versions (2 of seeds 1-10 with noise 1, 3 of seeds 1-12 with noise 2), into a state of
     * 20-53 % higher stress at the same rate for the whole strain (~450): docs/validation.md,
     * "Unit-test thresholds under noise version 2". */
    vmr_point_opts po;
    vmr_point_opts_default(&po);
    po.control = VMR_SHEAR_RATE;
    po.value = r[1].creep_rate;
    po.segment.strain = r[1].strain_creep;
    po.segment.output_every = 100;
    vmr_point_result pr;
    vmr_sim *c = NULL;
    char cp[600];
    snprintf(cp, sizeof cp, "%s/s001/creep/final.state", d);
    assert_int_equal(vmr_sim_load(cp, &c), 0);
    vmr_params cpar = *vmr_sim_params(c);
    cpar.shear_mode = VMR_SHEAR_RATE;
    cpar.rate = po.value;
    assert_int_equal(vmr_sim_set_params(c, &cpar), 0);
    char *dp = vmr_test_tmpdir("rh_bif_point");
    assert_int_equal(vmr_point_run(&c, dp, &po, 0, &pr), 0);
    double err = hypot(pr.sigma_err, sig[1] * r[1].creep_rate_err / r[1].creep_rate);
    print_message("rate control at the creep rate %.4g: sigma %.4g +- %.2g (sigma0 %g, %+.1f %%, %.2f errors)\n",
                  po.value, pr.sigma, pr.sigma_err, sig[1], 100 * (pr.sigma / sig[1] - 1), (pr.sigma - sig[1]) / err);
    assert_true(fabs(pr.sigma / sig[1] - 1) < 0.06);
    vmr_sim_free(&c);
    char path[600];
    snprintf(path, sizeof path, "%s/creep_summary.csv", d);
    assert_int_equal(vmr_creep_table_csv(path, r, 2), 0);
    vmr_table *t = NULL;
    assert_int_equal(vmr_table_read(path, &t), 0);
    assert_int_equal(vmr_table_rows(t), 2);
    assert_true(vmr_table_column(t, "viscosity_err") >= 0 && vmr_table_column(t, "recovered_strain") >= 0);
    vmr_table_free(&t);
    for (int k = 0; k < 2; k++)
        vmr_creep_result_free(&r[k]);
    vmr_sim_free(&s);
}

/* Shear reversal of the disordered solid: the stress changes sign after the
 * reversal, and reaches the reverse steady stress. */
static void test_reversal(void **state)
{
    (void)state;
    vmr_sim *s = disordered(0.0, 1, 64);
    vmr_reversal_opts o;
    vmr_reversal_opts_default(&o);
    o.rate = 0.1;
    o.strain_forward = 3;
    o.strain_reverse = 4;
    o.segment.output_every = 10;
    vmr_reversal_result r;
    char *d = vmr_test_tmpdir("rh_rev");
    assert_int_equal(vmr_reversal_run(s, d, &o, 0, &r), 0);
    print_message("reversal: forward %.4g +- %.2g, reverse %.4g +- %.2g, zero at %.3g, recovered at %.3g, start-up "
                  "%.3g, ratio %.3g\n", r.sigma_forward, r.sigma_forward_err, r.sigma_reverse, r.sigma_reverse_err,
                  r.strain_zero, r.strain_recover, r.strain_startup, r.bauschinger_ratio);
    /* over seeds 1, 3, .., 19 (noise 1 and 2): forward 0.20-0.35, reverse -0.24..-0.17, zero at
     * strain 0.76-1.11, recovered 0.94-1.82 after it */
    assert_true(r.sigma_forward > 0 && r.sigma_reverse < 0);
    assert_true(r.strain_zero > 0 && r.strain_recover > r.strain_zero);
    assert_true(isfinite(r.bauschinger_ratio));
    /* the strain goes back: +3 then -4 */
    assert_true(fabs(r.series.strain[r.series.n - 1] + 1) < 1e-6);
    vmr_reversal_result_free(&r);
    vmr_sim_free(&s);
}

/* stop after a number of polls (once) */
typedef struct stopper {
    long calls, at;
} stopper;
static int stop_at(void *u)
{
    stopper *x = u;
    return ++x->calls == x->at;
}

/* Creep and recovery stopped in each phase and resumed (without a start
 * state) ends bit for bit as the run never stopped. */
static void test_resume_bitwise(void **state)
{
    (void)state;
    vmr_sim *s = disordered(2e-4, 3, 36);
    vmr_creep_opts o;
    vmr_creep_opts_default(&o);
    o.sigma0 = 0.05;
    o.t_creep = 30;
    o.t_recovery = 30;
    o.segment.output_every = 50;
    vmr_creep_result a, b;
    char *d1 = vmr_test_tmpdir("rh_res_a"), *d2 = vmr_test_tmpdir("rh_res_b");
    assert_int_equal(vmr_creep_run(s, d1, &o, 0, &a), 0);
    stopper st = {0, 1234};
    o.segment.stop = stop_at;
    o.segment.stop_user = &st;
    assert_int_equal(vmr_creep_run(s, d2, &o, 0, &b), VMR_ERR_INTERRUPTED);
    vmr_creep_result_free(&b);
    st.calls = 0;
    st.at = 1000; /* 1000 polls into the resumed run: in the creep phase's rest, or the recovery */
    int rc = vmr_creep_run(NULL, d2, &o, 1, &b);
    int rounds = 1;
    while (rc == VMR_ERR_INTERRUPTED && rounds < 10) {
        vmr_creep_result_free(&b);
        st.calls = 0;
        rc = vmr_creep_run(NULL, d2, &o, 1, &b);
        rounds++;
    }
    assert_int_equal(rc, 0);
    print_message("resumed %d times; %d rows\n", rounds, b.series.n);
    assert_true(rounds >= 3);
    assert_int_equal(a.series.n, b.series.n);
    assert_memory_equal(a.series.strain, b.series.strain, a.series.n * sizeof(double));
    assert_memory_equal(a.series.sigma, b.series.sigma, a.series.n * sizeof(double));
    assert_memory_equal(a.series.gdot, b.series.gdot, a.series.n * sizeof(double));
    assert_true(a.compliance == b.compliance && a.recovered_strain == b.recovered_strain);
    assert_int_equal(vmr_test_system("cmp -s %s/recovery/final.state %s/recovery/final.state", d1, d2), 0);
    vmr_creep_result_free(&a);
    vmr_creep_result_free(&b);
    vmr_sim_free(&s);
}

/* Options out of range are refused with a detail. */
static void test_refusals(void **state)
{
    (void)state;
    vmr_params p;
    vmr_sim *s = hexagonal(&p);
    char *d = vmr_test_tmpdir("rh_bad");
    vmr_creep_opts c;
    vmr_creep_opts_default(&c);
    c.late_fraction = 0;
    vmr_creep_result cr;
    assert_int_equal(vmr_creep_run(s, d, &c, 0, &cr), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "late_fraction"));
    vmr_step_strain_opts so;
    vmr_step_strain_opts_default(&so);
    so.gamma0 = 0;
    vmr_step_strain_result sr;
    assert_int_equal(vmr_step_strain_run(s, d, &so, 0, &sr), VMR_ERR_INVALID);
    vmr_startup_opts uo;
    vmr_startup_opts_default(&uo);
    uo.peak_window = 2;
    vmr_startup_result ur;
    assert_int_equal(vmr_startup_run(s, d, &uo, 0, &ur), VMR_ERR_INVALID);
    vmr_reversal_opts ro;
    vmr_reversal_opts_default(&ro);
    ro.rate = -1;
    vmr_reversal_result rr;
    assert_int_equal(vmr_reversal_run(s, d, &ro, 0, &rr), VMR_ERR_INVALID);
    /* a phase of more steps than a long counts (1e30 / dt): refused as too long, not as "shorter
     * than a step" (llround out of range) */
    vmr_creep_opts_default(&c);
    c.t_creep = 1e30;
    assert_int_equal(vmr_creep_run(s, d, &c, 0, &cr), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "steps"));
    assert_null(strstr(vmr_error_detail(), "shorter"));
    vmr_creep_opts_default(&c);
    c.t_recovery = 1e30;
    assert_int_equal(vmr_creep_run(s, d, &c, 0, &cr), VMR_ERR_INVALID);
    assert_null(strstr(vmr_error_detail(), "shorter"));
    vmr_startup_opts_default(&uo);
    uo.strain = 1e30;
    assert_int_equal(vmr_startup_run(s, d, &uo, 0, &ur), VMR_ERR_INVALID);
    assert_null(strstr(vmr_error_detail(), "shorter"));
    vmr_step_strain_opts_default(&so);
    so.t_relax = 1e30;
    assert_int_equal(vmr_step_strain_run(s, d, &so, 0, &sr), VMR_ERR_INVALID);
    assert_null(strstr(vmr_error_detail(), "shorter"));
    vmr_reversal_opts_default(&ro);
    ro.strain_reverse = 1e30;
    assert_int_equal(vmr_reversal_run(s, d, &ro, 0, &rr), VMR_ERR_INVALID);
    assert_null(strstr(vmr_error_detail(), "shorter"));
    vmr_step_strain_opts_default(&so);
    so.gamma0 = 0;
    /* nothing to resume, no start */
    assert_int_equal(vmr_step_strain_run(NULL, d, &so, 1, &sr), VMR_ERR_INVALID);
    vmr_step_strain_opts_default(&so);
    assert_int_equal(vmr_step_strain_run(NULL, d, &so, 1, &sr), VMR_ERR_NOTFOUND);
    vmr_sim_free(&s);
}

/* A sweep point's result.json whose count (steps, flows) is null, not whole
 * or out of range is not a readable result (the point is not done), rather
 * than read as 0 (flows 0: an arrested creep) or converted out of range. */
static void test_point_result_counts(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("rh_counts");
    char pd[600], path[700];
    snprintf(pd, sizeof pd, "%s/points/pt0000", dir);
    assert_int_equal(vmr_mkdirs(pd), 0);
    snprintf(path, sizeof path, "%s/result.json", pd);
    static const char *head = "{\"protocol\": \"creep\", \"index\": 0, \"p0\": 3.7, \"T\": 0, \"seed\": \"1\", "
                              "\"value\": 0.1, \"sigma0\": 0.1, \"strain_creep\": 1, \"compliance\": 10, "
                              "\"compliance_late\": 10, \"creep_rate\": 0.01, \"creep_rate_err\": 0.001, "
                              "\"viscosity\": 10, \"viscosity_err\": 1, \"strain_end\": 1, \"recovered_strain\": 0, "
                              "\"recovered_fraction\": 0";
    static const char *tails[] = {", \"flows\": 1, \"steps\": 1000}", ", \"flows\": null, \"steps\": 1000}",
                                  ", \"flows\": 1, \"steps\": null}", ", \"flows\": 0.5, \"steps\": 1000}",
                                  ", \"flows\": 1, \"steps\": 1e300}"};
    for (int k = 0; k < 5; k++) {
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        fprintf(f, "%s%s\n", head, tails[k]);
        fclose(f);
        vmr_creep_result r;
        vmr_sweep_point pt;
        int done = vmr_creep_sweep_point_done(dir, 0, &pt, &r);
        assert_int_equal(done, k == 0);
        if (k == 0)
            assert_true(r.flows == 1 && r.steps == 1000 && r.sigma0 == 0.1);
    }
}

/* Points of `vmrheo sweep` (vmr_*_sweep_point_run): the result.json read
 * back is the run's summary bit for bit, with the point; two points of one
 * (p0, seed) share one prepared tissue (the same stress at the start) and
 * draw their own noise (different stresses later, T > 0); a point stopped
 * and run again ends bit for bit as the straight one; the table has the
 * named columns. */
static void sweep_opts_for(vmr_sweep_opts *so)
{
    memset(so, 0, sizeof *so);
    vmr_params_default(&so->params);
    so->params.N = 36;
    vmr_prepare_opts_default(&so->prepare);
}

static void test_sweep_points(void **state)
{
    (void)state;
    vmr_sweep_opts so;
    sweep_opts_for(&so);
    vmr_startup_opts uo;
    vmr_startup_opts_default(&uo);
    uo.strain = 0.2;
    uo.segment.output_every = 20;
    vmr_sweep_point pt[2] = {{0, 3.7, 2e-4, 0.02, 5}, {1, 3.7, 2e-4, 0.02, 5}};
    char *d = vmr_test_tmpdir("rh_swp"), *d2 = vmr_test_tmpdir("rh_swp_stop");
    vmr_startup_result r[2], back;
    vmr_sweep_point bp;
    for (int i = 0; i < 2; i++)
        assert_int_equal(vmr_startup_sweep_point_run(d, &pt[i], &so, &uo, &r[i]), 0);
    assert_int_equal(vmr_test_system("test $(ls %s/prepared | wc -l) -eq 1", d), 0);
    assert_int_equal(r[0].series.n, 0); /* the summary only */
    assert_true(r[0].sigma_start == r[1].sigma_start);
    assert_true(r[0].steady_stress != r[1].steady_stress);
    assert_int_equal(vmr_startup_sweep_point_done(d, 1, &bp, &back), 1);
    assert_int_equal(bp.index, 1);
    assert_true(bp.p0 == 3.7 && bp.T == 2e-4 && bp.value == 0.02 && bp.seed == 5);
    assert_true(back.rate == r[1].rate && back.modulus == r[1].modulus && back.peak_stress == r[1].peak_stress &&
                back.steady_stress == r[1].steady_stress && back.steady_stress_err == r[1].steady_stress_err &&
                back.overshoot == r[1].overshoot && back.steps == r[1].steps);
    assert_int_equal(vmr_startup_sweep_point_done(d, 2, NULL, NULL), 0);
    assert_int_equal(vmr_creep_sweep_point_done(d, 0, NULL, NULL), 0); /* not a creep result */
    /* stopped, then run again (twice if need be): the straight point */
    stopper st = {0, 700};
    uo.segment.stop = stop_at;
    uo.segment.stop_user = &st;
    vmr_startup_result x;
    assert_int_equal(vmr_startup_sweep_point_run(d2, &pt[1], &so, &uo, &x), VMR_ERR_INTERRUPTED);
    assert_int_equal(vmr_startup_sweep_point_done(d2, 1, NULL, NULL), 0);
    int rc, rounds = 0;
    do {
        st.calls = 0;
        rc = vmr_startup_sweep_point_run(d2, &pt[1], &so, &uo, &x);
    } while (rc == VMR_ERR_INTERRUPTED && ++rounds < 10);
    assert_int_equal(rc, 0);
    print_message("start-up sweep point: stopped, then %d more stops before it finished\n", rounds);
    assert_int_equal(vmr_test_system("cmp -s %s/points/pt0001/result.json %s/points/pt0001/result.json", d, d2), 0);
    assert_int_equal(vmr_test_system("cmp -s %s/points/pt0001/startup.csv %s/points/pt0001/startup.csv", d, d2), 0);
    /* the table */
    char path[512];
    snprintf(path, sizeof path, "%s/sweep.csv", d);
    double kv[2] = {1.5, 2.5};
    assert_int_equal(vmr_startup_sweep_csv(path, pt, r, 2, "active.v0", kv), 0);
    vmr_table *t = NULL;
    assert_int_equal(vmr_table_read(path, &t), 0);
    assert_int_equal((int)vmr_table_rows(t), 2);
    static const char *const cols[] = {"point", "rate", "modulus", "peak_stress", "steady_stress", "overshoot",
                                       "steps", "p0", "T", "seed", "active.v0"};
    for (size_t k = 0; k < sizeof cols / sizeof cols[0]; k++)
        assert_true(vmr_table_column(t, cols[k]) >= 0);
    double v;
    assert_int_equal(vmr_table_number(t, 1, vmr_table_column(t, "active.v0"), 0, &v), 0);
    assert_true(v == 2.5);
    vmr_table_free(&t);
    /* creep and step strain points: their result.json read back */
    vmr_creep_opts co;
    vmr_creep_opts_default(&co);
    co.t_creep = 5;
    co.t_recovery = 5;
    vmr_sweep_point cp = {2, 3.7, 2e-4, 0.01, 5};
    vmr_creep_result cr, cb;
    assert_int_equal(vmr_creep_sweep_point_run(d, &cp, &so, &co, &cr), 0);
    assert_int_equal(vmr_creep_sweep_point_done(d, 2, &bp, &cb), 1);
    assert_true(cb.sigma0 == 0.01 && cb.compliance == cr.compliance && cb.creep_rate == cr.creep_rate &&
                cb.flows == cr.flows && cb.recovered_strain == cr.recovered_strain && cb.steps == cr.steps);
    vmr_step_strain_opts ko;
    vmr_step_strain_opts_default(&ko);
    ko.t_relax = 5;
    vmr_sweep_point kp = {3, 3.7, 2e-4, 0.03, 5};
    vmr_step_strain_result kr, kb;
    assert_int_equal(vmr_step_strain_sweep_point_run(d, &kp, &so, &ko, &kr), 0);
    assert_int_equal(vmr_step_strain_sweep_point_done(d, 3, &bp, &kb), 1);
    assert_true(kb.gamma0 == 0.03 && kb.G0 == kr.G0 && kb.plateau == kr.plateau && kb.sigma_before == kr.sigma_before);
    /* bad: a step of 2 */
    kp.index = 4;
    kp.value = 2;
    assert_int_equal(vmr_step_strain_sweep_point_run(d, &kp, &so, &ko, &kr), VMR_ERR_INVALID);
    assert_int_equal(vmr_step_strain_sweep_point_done(d, 4, NULL, NULL), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_strain_hexagonal), cmocka_unit_test(test_creep_hexagonal),
        cmocka_unit_test(test_startup_hexagonal),     cmocka_unit_test(test_startup_overshoot),
        cmocka_unit_test(test_creep_bifurcation),     cmocka_unit_test(test_reversal),
        cmocka_unit_test(test_resume_bitwise),        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_sweep_points),
        cmocka_unit_test(test_point_result_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
