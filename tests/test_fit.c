/* Each fit recovers known parameters from synthetic noisy data within its
 * reported errors (|fit - true| < 3 sigma), with a fixed GSL random seed. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "vmrheo/fit.h"

static gsl_rng *rng;

static int setup(void **state)
{
    (void)state;
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 20240611UL);
    return rng ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    gsl_rng_free(rng);
    return 0;
}

/* |fit - true| within 3 standard errors, and the error itself sensible. */
static void within(double fit, double err, double truth, const char *what)
{
    printf("  %-10s %.6g +- %.3g (true %.6g, %.2f sigma)\n", what, fit, err, truth,
           (fit - truth) / err);
    assert_true(isfinite(fit) && isfinite(err) && err > 0);
    assert_true(fabs(fit - truth) < 3.0 * err);
    assert_true(err < 0.5 * fabs(truth) + 1e-12); /* the fit actually constrains it */
}

static void test_hb(void **state)
{
    (void)state;
    enum { N = 30 };
    double g[N], s[N], e[N];
    const double sy = 0.05, B = 0.16, n = 0.33;
    for (int i = 0; i < N; i++) {
        g[i] = pow(10.0, -3.0 + 4.0 * i / (N - 1));
        double t = sy + B * pow(g[i], n);
        e[i] = 0.02 * t;
        s[i] = t + gsl_ran_gaussian(rng, e[i]);
    }
    vmr_fit_result r;
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, e, N, &r), VMR_OK);
    assert_int_equal(r.npar, 3);
    assert_int_equal(r.dof, N - 3);
    assert_true(r.weighted);
    within(r.par[VMR_HB_SIGMA_Y], r.err[VMR_HB_SIGMA_Y], sy, "sigma_y");
    within(r.par[VMR_HB_B], r.err[VMR_HB_B], B, "B");
    within(r.par[VMR_HB_N], r.err[VMR_HB_N], n, "n");
    assert_true(r.chi2 / r.dof < 2.0);
    /* unweighted: errors from the scatter */
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, NULL, N, &r), VMR_OK);
    assert_false(r.weighted);
    within(r.par[VMR_HB_N], r.err[VMR_HB_N], n, "n (unw.)");
    /* bad input */
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, e, 3, &r), VMR_ERR_INVALID);
    e[4] = -1.0;
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, e, N, &r), VMR_ERR_INVALID);
    g[0] = 0.0;
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, NULL, N, &r), VMR_ERR_INVALID);
    /* a logarithmic rise has no Herschel-Bulkley minimum (n -> 0): refused, and the
     * message says why */
    for (int i = 0; i < 6; i++) {
        g[i] = pow(10.0, -4.0 + 0.6 * i);
        s[i] = 0.2 + 0.01 * log(g[i]);
        e[i] = 1e-3;
    }
    int rc = vmr_fit_herschel_bulkley(g, s, e, 6, &r);
    assert_int_not_equal(rc, VMR_OK);
    assert_non_null(strstr(vmr_error_detail(), "n -> 0"));
}

static void test_yield_line(void **state)
{
    (void)state;
    enum { N = 8 };
    double p0[N], sy[N], se[N];
    const double C = 0.52, ps = 4.06;
    for (int i = 0; i < N; i++) {
        p0[i] = 3.70 + 0.04 * i;
        se[i] = 0.003;
        sy[i] = C * (ps - p0[i]) + gsl_ran_gaussian(rng, se[i]);
    }
    vmr_fit_result r;
    assert_int_equal(vmr_fit_yield_line(p0, sy, se, N, NAN, &r), VMR_OK);
    within(r.par[VMR_YIELD_C], r.err[VMR_YIELD_C], C, "C");
    within(r.par[VMR_YIELD_PSTAR], r.err[VMR_YIELD_PSTAR], ps, "p0*");
    assert_true(r.cov[0][1] == r.cov[1][0]);
    /* C fixed, as the paper does across temperatures */
    assert_int_equal(vmr_fit_yield_line(p0, sy, se, N, C, &r), VMR_OK);
    assert_true(r.fixed[VMR_YIELD_C] && r.par[VMR_YIELD_C] == C);
    within(r.par[VMR_YIELD_PSTAR], r.err[VMR_YIELD_PSTAR], ps, "p0* (C)");
    /* increasing sigma_y has no p0* */
    for (int i = 0; i < N; i++)
        sy[i] = 0.1 * p0[i];
    assert_int_equal(vmr_fit_yield_line(p0, sy, NULL, N, NAN, &r), VMR_ERR_INVALID);
}

static void test_pstar_T(void **state)
{
    (void)state;
    enum { N = 14 };
    double T[N], ps[N], pe[N];
    vmr_model_params p;
    vmr_model_params_default(&p);
    for (int i = 0; i < N; i++) {
        T[i] = pow(10.0, -7.0 + 5.5 * i / (N - 1));
        pe[i] = 0.002;
        ps[i] = vmr_model_pstar(&p, T[i]) + gsl_ran_gaussian(rng, pe[i]);
    }
    vmr_fit_result r;
    assert_int_equal(vmr_fit_pstar_T(T, ps, pe, N, &r), VMR_OK);
    within(r.par[VMR_PSTART_C], r.err[VMR_PSTART_C], p.c, "c");
    within(r.par[VMR_PSTART_A], r.err[VMR_PSTART_A], p.a, "a");
    within(r.par[VMR_PSTART_B], r.err[VMR_PSTART_B], p.b, "b");
    /* a point at T = 0 (p0* = c) is part of the data, as in the paper's Fig. 6(b) */
    T[0] = 0.0;
    ps[0] = p.c + gsl_ran_gaussian(rng, pe[0]);
    assert_int_equal(vmr_fit_pstar_T(T, ps, pe, N, &r), VMR_OK);
    within(r.par[VMR_PSTART_C], r.err[VMR_PSTART_C], p.c, "c (with T = 0)");
    within(r.par[VMR_PSTART_B], r.err[VMR_PSTART_B], p.b, "b (with T = 0)");
    T[0] = -1;
    assert_int_equal(vmr_fit_pstar_T(T, ps, pe, N, &r), VMR_ERR_INVALID);
    /* one positive temperature cannot separate a and b */
    double T2[4] = {0, 0, 0, 1e-4};
    assert_int_equal(vmr_fit_pstar_T(T2, ps, pe, 4, &r), VMR_ERR_INVALID);
}

static void test_liquid(void **state)
{
    (void)state;
    enum { NP = 5, NG = 8, N = NP * NG };
    double p0[N], g[N], s[N], e[N];
    vmr_model_params p;
    vmr_model_params_default(&p);
    int k = 0;
    for (int a = 0; a < NP; a++)
        for (int b = 0; b < NG; b++, k++) {
            p0[k] = 3.85 + 0.04 * a;
            g[k] = pow(10.0, -5.0 + 2.0 * b / (NG - 1));
            double t = vmr_model_sigma_liquid(&p, p0[k], g[k]);
            e[k] = 0.03 * t;
            s[k] = t * (1.0 + 0.03 * gsl_ran_gaussian(rng, 1.0));
        }
    vmr_fit_result r;
    assert_int_equal(vmr_fit_liquid(p0, g, s, e, N, NAN, NAN, &r), VMR_OK);
    within(r.par[VMR_LIQ_A], r.err[VMR_LIQ_A], p.A, "A");
    within(r.par[VMR_LIQ_ALPHA], r.err[VMR_LIQ_ALPHA], p.alpha, "alpha");
    within(r.par[VMR_LIQ_P0M], r.err[VMR_LIQ_P0M], p.p0m, "p0m");
    /* alpha held fixed */
    assert_int_equal(vmr_fit_liquid(p0, g, s, e, N, 1.5, NAN, &r), VMR_OK);
    assert_true(r.fixed[VMR_LIQ_ALPHA] && r.err[VMR_LIQ_ALPHA] == 0.0);
    within(r.par[VMR_LIQ_A], r.err[VMR_LIQ_A], p.A, "A (alpha)");
    within(r.par[VMR_LIQ_P0M], r.err[VMR_LIQ_P0M], p.p0m, "p0m (alpha)");
    /* a fixed p0m above a data point is rejected */
    assert_int_equal(vmr_fit_liquid(p0, g, s, e, N, NAN, 3.9, &r), VMR_ERR_INVALID);
    /* one p0 cannot fix alpha and p0m */
    assert_int_equal(vmr_fit_liquid(p0, g, s, e, NG, NAN, NAN, &r), VMR_ERR_INVALID);
}

static void test_tau(void **state)
{
    (void)state;
    enum { N = 9 };
    double p0[N], tau[N], te[N];
    const double tau0 = 247.34, alpha = 1.5, p0m = 3.823;
    for (int i = 0; i < N; i++) {
        p0[i] = 3.835 + 0.025 * i;
        double t = tau0 * pow(p0[i] - p0m, -alpha);
        te[i] = 0.04 * t;
        tau[i] = t * (1.0 + 0.04 * gsl_ran_gaussian(rng, 1.0));
    }
    vmr_fit_result r;
    assert_int_equal(vmr_fit_tau(p0, tau, te, N, NAN, NAN, &r), VMR_OK);
    within(r.par[VMR_TAU_TAU0], r.err[VMR_TAU_TAU0], tau0, "tau0");
    within(r.par[VMR_TAU_ALPHA], r.err[VMR_TAU_ALPHA], alpha, "alpha");
    within(r.par[VMR_TAU_P0M], r.err[VMR_TAU_P0M], p0m, "p0m");
    /* with alpha and p0m held at their true values only tau0 is fitted: a
     * linear problem that must converge (it once ran out of iterations) */
    assert_int_equal(vmr_fit_tau(p0, tau, te, N, alpha, p0m, &r), VMR_OK);
    within(r.par[VMR_TAU_TAU0], r.err[VMR_TAU_TAU0], tau0, "tau0 (alpha, p0m fixed)");
    assert_true(r.err[VMR_TAU_TAU0] < 0.05 * tau0);
    /* the paper's tau = 1 + 0.47 / gdot_c */
    double x[N], y[N], ye[N];
    for (int i = 0; i < N; i++) {
        x[i] = 50.0 + 300.0 * i;
        ye[i] = 3.0;
        y[i] = 1.0 + 0.47 * x[i] + gsl_ran_gaussian(rng, ye[i]);
    }
    assert_int_equal(vmr_fit_line(x, y, ye, N, &r), VMR_OK);
    within(r.par[VMR_LINE_SLOPE], r.err[VMR_LINE_SLOPE], 0.47, "slope");
    assert_true(fabs(r.par[VMR_LINE_INTERCEPT] - 1.0) < 3.0 * r.err[VMR_LINE_INTERCEPT]);
}

static void test_fstar_kappa(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    p.pstar = 3.96;
    enum { NC = 3, NS = 25 };
    const double p0s[NC] = {3.86, 3.90, 3.93}, T = 2e-4;
    static double sg[NC][NS], gd[NC][NS], ge[NC][NS];
    double truth[NC];
    vmr_fit_curve cv[NC];
    for (int c = 0; c < NC; c++) {
        vmr_model_params q = p;
        q.sigma_star = truth[c] = vmr_model_sigma_star(&p, p0s[c], T);
        for (int i = 0; i < NS; i++) {
            sg[c][i] = pow(10.0, -4.0 + 3.5 * i / (NS - 1));
            vmr_model_point pt;
            assert_int_equal(vmr_model_gdot(&q, p0s[c], T, sg[c][i], &pt), VMR_OK);
            ge[c][i] = 0.05 * pt.gdot;
            gd[c][i] = pt.gdot * exp(0.05 * gsl_ran_gaussian(rng, 1.0));
        }
        cv[c] = (vmr_fit_curve){p0s[c], T, NS, sg[c], gd[c], ge[c]};
    }
    vmr_model_params base = p;
    base.delta = 0.8; /* a wrong start */
    vmr_fit_fstar_result fr;
    assert_int_equal(vmr_fit_fstar(&base, cv, NC, NAN, &fr), VMR_OK);
    within(fr.delta, fr.delta_err, p.delta, "delta");
    for (int c = 0; c < NC; c++)
        within(fr.sigma_star[c], fr.sigma_star_err[c], truth[c], "sigma*");
    double Ts[NC] = {T, T, T};
    vmr_fit_result kr;
    assert_int_equal(vmr_fit_kappa(p0s, Ts, fr.sigma_star, fr.sigma_star_err, NC, p.p0m, &kr),
                     VMR_OK);
    within(kr.par[0], kr.err[0], p.kappa, "kappa");
    vmr_fit_fstar_result_free(&fr);
    /* delta held fixed */
    assert_int_equal(vmr_fit_fstar(&base, cv, NC, 0.6, &fr), VMR_OK);
    assert_true(fr.delta == 0.6 && fr.delta_err == 0.0);
    for (int c = 0; c < NC; c++)
        within(fr.sigma_star[c], fr.sigma_star_err[c], truth[c], "sigma* (d)");
    vmr_fit_fstar_result_free(&fr);
    /* a curve outside (p0m, p0*) cannot inform sigma* */
    cv[0].p0 = 3.97;
    assert_int_equal(vmr_fit_fstar(&base, cv, NC, NAN, &fr), VMR_ERR_INVALID);
}

static void test_jump_rate(void **state)
{
    (void)state;
    enum { N = 20 };
    double g[N], s[N];
    for (int i = 0; i < N; i++) {
        g[i] = pow(10.0, -5.0 + 4.0 * i / (N - 1));
        s[i] = g[i] < 1e-3 ? 10.0 * g[i] : 0.05 + 0.16 * pow(g[i], 0.33);
    }
    double gc, jump;
    assert_int_equal(vmr_fit_jump_rate(g, s, N, &gc, &jump), VMR_OK);
    int k = 0;
    while (g[k + 1] < 1e-3)
        k++;
    assert_true(fabs(gc - sqrt(g[k] * g[k + 1])) < 1e-12 * gc);
    assert_true(jump > 0.04);
    /* two seeds per rate, scattered around the curve: the means give the same rate */
    double g2[2 * N], s2[2 * N];
    for (int i = 0; i < N; i++) {
        g2[2 * i] = g2[2 * i + 1] = g[i];
        s2[2 * i] = 0.8 * s[i];
        s2[2 * i + 1] = 1.2 * s[i];
    }
    double gc2, jump2;
    assert_int_equal(vmr_fit_jump_rate(g2, s2, 2 * N, &gc2, &jump2), VMR_OK);
    assert_true(gc2 == gc);
    assert_true(fabs(jump2 - jump) < 1e-12);
    g[3] = g[1]; /* decreasing */
    assert_int_equal(vmr_fit_jump_rate(g, s, N, &gc, &jump), VMR_ERR_INVALID);
    double one[2] = {1e-3, 1e-3};
    assert_int_equal(vmr_fit_jump_rate(one, s, 2, &gc, &jump), VMR_ERR_INVALID);
}

/* Classification of measured curves: analytic slopes, seeds, errors, and
 * the model's own curves classified from their points as the model does. */
static void test_classify(void **state)
{
    (void)state;
    enum { M = 9 };
    double g[M], sg[M], e[M];
    vmr_fit_class c;
    vmr_fit_class_opts o;
    vmr_fit_class_opts_default(&o);
    /* Newtonian: sigma = 3 gdot with 1 % noise, half-decade spacing */
    for (int i = 0; i < M; i++) {
        g[i] = 1e-5 * pow(10.0, 0.5 * i);
        sg[i] = 3.0 * g[i] * (1.0 + 0.01 * gsl_ran_gaussian(rng, 1.0));
        e[i] = 0.01 * sg[i];
    }
    assert_int_equal(vmr_fit_classify(g, sg, e, M, 0, &o, &c), VMR_OK);
    assert_int_equal(c.cls, VMR_MODEL_NEWTONIAN);
    assert_true(fabs(c.G_max - 1.0) < 0.1 && c.G_lo < c.G_max && c.G_max < c.G_hi);
    assert_int_equal((int)c.npoints, M);
    /* shear thinning (Herschel-Bulkley) has no thickening either */
    for (int i = 0; i < M; i++)
        sg[i] = 0.01 + 0.2 * pow(g[i], 0.4);
    assert_int_equal(vmr_fit_classify(g, sg, NULL, M, 0, &o, &c), VMR_OK);
    assert_int_equal(c.cls, VMR_MODEL_NEWTONIAN);
    assert_true(c.G_max < 0.5 && isnan(c.G_lo) && !c.uncertain);
    /* CST: a stretch of sigma ~ gdot^1.6 between Newtonian parts; G_max = 1.6 exactly */
    for (int i = 0; i < M; i++) {
        double lg = log10(g[i]);
        double ls = lg < -3.5 ? lg : lg < -2.5 ? -3.5 + 1.6 * (lg + 3.5) : -1.9 + (lg + 2.5);
        sg[i] = pow(10.0, ls);
    }
    assert_int_equal(vmr_fit_classify(g, sg, NULL, M, 0, &o, &c), VMR_OK);
    assert_int_equal(c.cls, VMR_MODEL_CST);
    assert_true(fabs(c.G_max - 1.6) < 1e-9);
    /* DST: a 20-fold stress jump between two rates half a decade apart */
    for (int i = 0; i < M; i++)
        sg[i] = g[i] * (i >= 4 ? 20.0 : 1.0);
    assert_int_equal(vmr_fit_classify(g, sg, NULL, M, 0, &o, &c), VMR_OK);
    assert_int_equal(c.cls, VMR_MODEL_DST);
    assert_true(fabs(c.G_max - (1.0 + log(20.0) / log(sqrt(10.0)))) < 1e-9);
    assert_true(c.from == g[3] && c.to == g[4]);
    /* the same rows as three seeds each, 30 % scatter: averaged by rate, and
     * the scatter makes the class uncertain near the threshold */
    enum { S = 3 };
    double g3[M * S], s3[M * S];
    for (int i = 0; i < M; i++)
        for (int k = 0; k < S; k++) {
            g3[S * i + k] = g[i];
            s3[S * i + k] = g[i] * (i >= 4 ? 2.4 : 1.0) * (1.0 + 0.3 * (k - 1));
        }
    assert_int_equal(vmr_fit_classify(g3, s3, NULL, M * S, 0, &o, &c), VMR_OK);
    assert_int_equal((int)c.npoints, M);
    assert_true(fabs(c.G_max - (1.0 + log(2.4) / log(sqrt(10.0)))) < 1e-9);
    assert_int_equal(c.cls, VMR_MODEL_CST);
    assert_true(c.uncertain && c.G_lo > 1.2 && c.G_lo < c.G_max && c.G_hi > 2.0);
    /* stress control: gdot falling while sigma rises (S-shape) is DST */
    double sc[5] = {1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2}, gc[5] = {1e-3, 2e-3, 1e-3, 2e-3, 4e-3};
    assert_int_equal(vmr_fit_classify(sc, gc, NULL, 5, 1, &o, &c), VMR_OK);
    assert_int_equal(c.cls, VMR_MODEL_DST);
    assert_true(isinf(c.G_max) && c.from == 2e-3 && c.to == 4e-3);
    /* bad input */
    double gd[3] = {1e-3, 1e-4, 1e-2}, sd[3] = {1, 2, 3}, sz[3] = {1, 0, 3};
    assert_int_equal(vmr_fit_classify(gd, sd, NULL, 3, 0, &o, &c), VMR_ERR_INVALID);
    assert_int_equal(vmr_fit_classify(g, sz, NULL, 3, 0, &o, &c), VMR_ERR_INVALID);
    assert_int_equal(vmr_fit_classify(g3, s3, NULL, S, 0, &o, &c), VMR_ERR_INVALID); /* one rate */
    vmr_fit_class_opts bad = {1.1, 0.2};
    assert_int_equal(vmr_fit_classify(g, sg, NULL, M, 0, &bad, &c), VMR_ERR_INVALID);

    /* the model's curves, sampled densely under stress control, classify as
     * the model does, with the model's G_max where it is finite */
    vmr_model_params p;
    vmr_model_params_default(&p);
    enum { N = 3000 };
    static double sig[N], gd2[N];
    static vmr_model_point pt[N];
    const double cases[][2] = {{3.88, 2e-4}, {3.85, 1e-3}, {4.0, 2e-4}};
    vmr_model_log_grid(1e-6, 1.0, N, sig);
    for (int k = 0; k < 3; k++) {
        vmr_model_class_info ci;
        assert_int_equal(vmr_model_classify(&p, cases[k][0], cases[k][1], &ci), VMR_OK);
        assert_int_equal(vmr_model_flowcurve_stress(&p, cases[k][0], cases[k][1], sig, N, pt), VMR_OK);
        size_t n = 0;
        for (int i = 0; i < N; i++)
            if (pt[i].gdot > 0) { /* flowing points only */
                gd2[n] = pt[i].gdot;
                sig[n] = sig[i];
                n++;
            }
        vmr_fit_class_opts tight = {1e6, 1e-3}; /* the model's own thresholds */
        assert_int_equal(vmr_fit_classify(sig, gd2, NULL, n, 1, &tight, &c), VMR_OK);
        printf("  p0 %.2f T %g: model %s G_max %.4g, from points %s G_max %.4g\n", cases[k][0], cases[k][1],
               vmr_model_class_name(ci.cls), ci.G_max, vmr_model_class_name(c.cls), c.G_max);
        if (ci.cls == VMR_MODEL_DST)
            assert_true(isinf(c.G_max));
        else
            assert_int_equal(c.cls, ci.cls);
        if (isfinite(ci.G_max))
            assert_true(vmr_test_reldiff(c.G_max, ci.G_max, 0) < 1e-2);
        vmr_model_log_grid(1e-6, 1.0, N, sig);
    }
}

/* Weighted straight line y = a + b x by hand (the textbook normal equations,
 * independent of GSL): the unscaled covariance (J^T W J)^-1 gives var a =
 * Sxx / D, var b = S / D, and chi2 of the solution. */
static void line_by_hand(const double *x, const double *y, const double *e, int n, double *a,
                         double *b, double *sa, double *sb, double *chi2)
{
    double S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
    for (int i = 0; i < n; i++) {
        double w = e ? 1.0 / (e[i] * e[i]) : 1.0;
        S += w;
        Sx += w * x[i];
        Sy += w * y[i];
        Sxx += w * x[i] * x[i];
        Sxy += w * x[i] * y[i];
    }
    double D = S * Sxx - Sx * Sx;
    *b = (S * Sxy - Sx * Sy) / D;
    *a = (Sxx * Sy - Sx * Sxy) / D;
    *sa = sqrt(Sxx / D);
    *sb = sqrt(S / D);
    *chi2 = 0;
    for (int i = 0; i < n; i++) {
        double w = e ? 1.0 / (e[i] * e[i]) : 1.0, r = y[i] - *a - *b * x[i];
        *chi2 += w * r * r;
    }
}

/* src/fit.c scales the covariance of a weighted fit by max(1, chi2/dof), so
 * that data errors that understate the scatter do not give overconfident
 * parameters, and that of an unweighted one by chi2/dof. Scatter 10x the
 * stated errors: the errors are the unscaled ones times sqrt(chi2/dof);
 * scatter below the stated errors: the unscaled ones. Removing the scaling
 * (or applying it always) fails here. */
static void test_error_scaling(void **state)
{
    (void)state;
    enum { N = 12 };
    double x[N], y[N], e[N], big[N], small[N];
    for (int i = 0; i < N; i++) {
        x[i] = 0.5 * i;
        e[i] = 0.01 * (1.0 + 0.1 * i); /* unequal weights */
        /* deterministic scatter of zero mean, +-1 and +-0.5 alternating */
        double z = (i % 2 ? 1.0 : -1.0) * (i % 3 ? 1.0 : 0.5);
        big[i] = 1.0 + 2.0 * x[i] + 10.0 * e[i] * z;
        small[i] = 1.0 + 2.0 * x[i] + 0.2 * e[i] * z;
    }
    for (int k = 0; k < 3; k++) {
        const double *yy = k == 1 ? small : big;
        const double *ee = k == 2 ? NULL : e;
        memcpy(y, yy, sizeof y);
        double a, b, sa, sb, chi2;
        line_by_hand(x, y, ee, N, &a, &b, &sa, &sb, &chi2);
        double r = chi2 / (N - 2);
        /* weighted: max(1, chi2/dof); unweighted: chi2/dof */
        double f = ee ? sqrt(r > 1 ? r : 1) : sqrt(r);
        vmr_fit_result fr;
        assert_int_equal(vmr_fit_line(x, y, ee, N, &fr), VMR_OK);
        print_message("case %d: chi2/dof %.4g, slope err %.6g (unscaled %.6g, expected %.6g)\n", k,
                      r, fr.err[VMR_LINE_SLOPE], sb, f * sb);
        assert_int_equal(fr.weighted, ee != NULL);
        assert_int_equal(fr.dof, N - 2);
        assert_true(vmr_test_reldiff(fr.chi2, chi2, 0) < 1e-9);
        if (k == 0)
            assert_true(r > 50); /* the case is what it claims */
        if (k == 1)
            assert_true(r < 0.1);
        assert_true(vmr_test_reldiff(fr.par[VMR_LINE_INTERCEPT], a, 0) < 1e-9);
        assert_true(vmr_test_reldiff(fr.par[VMR_LINE_SLOPE], b, 0) < 1e-9);
        assert_true(vmr_test_reldiff(fr.err[VMR_LINE_INTERCEPT], f * sa, 0) < 1e-9);
        assert_true(vmr_test_reldiff(fr.err[VMR_LINE_SLOPE], f * sb, 0) < 1e-9);
        assert_true(vmr_test_reldiff(fr.cov[1][1], f * f * sb * sb, 0) < 1e-9);
    }

    /* A nonlinear fit (Herschel-Bulkley) goes through the same scaling: with
     * scatter far above the stated errors, stating errors twice as large
     * changes neither the parameters nor their errors (chi2/dof falls 4x but
     * stays above 1); without the scaling the errors would double. */
    enum { M = 20 };
    double g[M], s[M], e1[M], e2[M];
    for (int i = 0; i < M; i++) {
        g[i] = pow(10.0, -3.0 + 3.0 * i / (M - 1));
        double t = 0.05 + 0.16 * pow(g[i], 0.4);
        e1[i] = 1e-4 * t;
        e2[i] = 2e-4 * t;
        s[i] = t * (1.0 + 0.02 * gsl_ran_gaussian(rng, 1.0));
    }
    vmr_fit_result r1, r2;
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, e1, M, &r1), VMR_OK);
    assert_int_equal(vmr_fit_herschel_bulkley(g, s, e2, M, &r2), VMR_OK);
    print_message("HB: chi2/dof %.4g and %.4g, n err %.6g and %.6g\n", r1.chi2 / r1.dof,
                  r2.chi2 / r2.dof, r1.err[VMR_HB_N], r2.err[VMR_HB_N]);
    assert_true(r2.chi2 / r2.dof > 10);
    assert_true(vmr_test_reldiff(r1.chi2, 4 * r2.chi2, 0) < 1e-6);
    for (int j = 0; j < 3; j++) {
        assert_true(vmr_test_reldiff(r1.par[j], r2.par[j], 0) < 1e-6);
        assert_true(vmr_test_reldiff(r1.err[j], r2.err[j], 0) < 1e-4);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hb),     cmocka_unit_test(test_yield_line),
        cmocka_unit_test(test_pstar_T), cmocka_unit_test(test_liquid),
        cmocka_unit_test(test_tau),    cmocka_unit_test(test_fstar_kappa),
        cmocka_unit_test(test_jump_rate), cmocka_unit_test(test_classify),
        cmocka_unit_test(test_error_scaling),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
