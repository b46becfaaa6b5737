/* The fit pipelines of vmrheo/fit.h through the public API on synthetic
 * flow curves made from known constants: each pipeline recovers them within
 * a stated tolerance, and the procedures inside them (pooled B and n, the
 * two-pass common C of the yield lines, the automatic start of the solid
 * branch, the grouping of the rows) do what they are documented to do. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "vmrheo/fit.h"

/* |a - b| <= tol |b| */
static void near_rel(double a, double b, double tol, const char *what)
{
    printf("  %-12s %.8g (true %.8g, rel %.2g, tol %.1g)\n", what, a, b, fabs(a - b) / fabs(b),
           tol);
    assert_true(isfinite(a));
    assert_true(fabs(a - b) <= tol * fabs(b));
}

/* Truth of the solid branch: the paper's C, B, n and p0*(T). */
static void truth(vmr_model_params *t)
{
    vmr_model_params_default(t);
}

/* Rate-controlled HB curves sigma = C (p0*(T) - p0) + B gdot^n with 0.2 %
 * noise (and that error), at four temperatures and three p0 each. */
static void make_hb_data(vmr_fit_data *d, const vmr_model_params *t, gsl_rng *rng)
{
    const double Ts[4] = {1e-5, 1e-4, 1e-3, 1e-2};
    for (int iT = 0; iT < 4; iT++) {
        double ps = vmr_model_pstar(t, Ts[iT]);
        for (int ip = 0; ip < 3; ip++) {
            double p0 = ps - 0.05 - 0.04 * ip;
            for (int i = 0; i < 16; i++) {
                double g = pow(10.0, -4.0 + 3.0 * i / 15.0);
                double s = t->C * (ps - p0) + t->B * pow(g, t->n);
                double e = 2e-3 * s;
                s += gsl_ran_gaussian(rng, e);
                assert_int_equal(vmr_fit_data_add(d, &(vmr_fit_row){p0, Ts[iT], s, e, g, NAN,
                                                                    VMR_FIT_RATE, 1}),
                                 VMR_OK);
            }
        }
    }
}

static void test_hb_pipeline(void **state)
{
    (void)state;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345UL);
    vmr_model_params t, p, err;
    truth(&t);
    vmr_fit_data d = {0};
    make_hb_data(&d, &t, rng);
    vmr_model_params_default(&p);
    p.C = p.B = p.n = 1.0; /* the pipeline must replace them */
    vmr_fit_errors_clear(&err);
    vmr_fit_hb_opts o;
    vmr_fit_hb_opts_default(&o);
    vmr_fit_hb_result r;
    assert_int_equal(vmr_fit_hb_run(&d, &o, &p, &err, &r), VMR_OK);
    assert_int_equal(r.stage, VMR_FIT_HB_PSTAR);
    assert_int_equal(r.ncurves, 12);
    for (size_t k = 0; k < r.ncurves; k++)
        assert_int_equal(r.curve[k].status, VMR_FIT_USED);
    /* tolerances: B and n within 2 %, C within 2 %, p0*(T) within 1e-3 */
    assert_true(r.pooled);
    near_rel(p.B, t.B, 0.02, "B");
    near_rel(p.n, t.n, 0.02, "n");
    near_rel(p.C, t.C, 0.02, "C");
    assert_true(isfinite(err.B) && err.B > 0 && isfinite(err.n) && isfinite(err.C));
    /* the common C: pass two refits every line with it held */
    assert_int_equal(r.C_set, 1);
    assert_int_equal(r.nlines, 4);
    for (size_t j = 0; j < r.nlines; j++) {
        assert_true(r.line[j].C == r.C);
        assert_true(r.line[j].C_err == 0.0);
        near_rel(r.line[j].pstar, vmr_model_pstar(&t, r.line[j].T), 1e-3, "pstar(T)");
    }
    /* four temperatures: c, a, b of p0*(T) fitted, pstar unset */
    assert_int_equal(r.pstar_mode, VMR_FIT_PSTAR_T);
    assert_true(isnan(p.pstar));
    for (int i = 0; i < 4; i++) {
        double T = pow(10.0, -5.0 + i);
        near_rel(vmr_model_pstar(&p, T), vmr_model_pstar(&t, T), 1e-3, "p0*(T) fit");
    }
    vmr_fit_hb_result_free(&r);
    assert_null(r.curve);

    /* fix_C holds C; one temperature: pstar from its line */
    vmr_fit_data d1 = {0};
    for (size_t i = 0; i < d.n; i++)
        if (d.row[i].T == 1e-3)
            vmr_fit_data_add(&d1, &d.row[i]);
    vmr_model_params_default(&p);
    vmr_fit_errors_clear(&err);
    o.fix_C = 0.5;
    assert_int_equal(vmr_fit_hb_run(&d1, &o, &p, &err, &r), VMR_OK);
    assert_int_equal(r.C_set, 2);
    assert_true(p.C == 0.5);
    assert_true(isnan(err.C));
    assert_int_equal(r.pstar_mode, VMR_FIT_PSTAR_FIXED);
    assert_true(p.pstar == r.line[0].pstar);
    vmr_fit_hb_result_free(&r);

    /* no usable row */
    vmr_fit_data empty = {0};
    assert_int_equal(vmr_fit_hb_run(&empty, &o, &p, &err, &r), VMR_ERR_INVALID);
    assert_int_equal(r.stage, 0);
    vmr_fit_hb_result_free(&r);
    vmr_fit_data_free(&d1);
    vmr_fit_data_free(&d);
    gsl_rng_free(rng);
}

/* An HB curve result by hand. */
static vmr_fit_hb_curve hb_curve(double p0, double T, int status, double sy, double sy_err,
                                 double B, double B_err, double n, double n_err)
{
    vmr_fit_hb_curve c;
    memset(&c, 0, sizeof c);
    c.p0 = p0;
    c.T = T;
    c.status = status;
    c.fit.npar = 3;
    c.fit.par[0] = sy;
    c.fit.err[0] = sy_err;
    c.fit.par[1] = B;
    c.fit.err[1] = B_err;
    c.fit.par[2] = n;
    c.fit.err[2] = n_err;
    return c;
}

static void test_hb_pool(void **state)
{
    (void)state;
    vmr_fit_hb_curve c[4] = {
        hb_curve(3.9, 1e-3, VMR_FIT_USED, 0.1, 0.01, 0.10, 0.01, 0.30, 0.02),
        hb_curve(3.95, 1e-3, VMR_FIT_USED, 0.1, 0.01, 0.20, 0.02, 0.40, 0.01),
        hb_curve(3.97, 1e-3, VMR_FIT_NO_FIT, 0.1, 0.01, 9.0, 0.001, 9.0, 0.001), /* ignored */
        hb_curve(3.98, 1e-3, VMR_FIT_USED, 0.1, 0.01, 5.0, 0.0, 5.0, 0.0), /* infinite weight: left out */
    };
    int set;
    double B, Be, n, ne;
    assert_int_equal(vmr_fit_hb_pool(c, 4, &set, &B, &Be, &n, &ne), VMR_OK);
    assert_true(set);
    /* inverse-variance means: weights 1/0.01^2 = 1e4 and 1/0.02^2 = 2500 */
    double wB = 1e4 + 2500, Bx = (1e4 * 0.10 + 2500 * 0.20) / wB;
    double wn = 2500 + 1e4, nx = (2500 * 0.30 + 1e4 * 0.40) / wn;
    assert_true(fabs(B - Bx) < 1e-14 && fabs(n - nx) < 1e-14);
    assert_true(fabs(Be - 1.0 / sqrt(wB)) < 1e-14 && fabs(ne - 1.0 / sqrt(wn)) < 1e-14);
    /* no curve with finite errors: B and n untouched */
    B = -1;
    assert_int_equal(vmr_fit_hb_pool(c + 3, 1, &set, &B, &Be, &n, &ne), VMR_OK);
    assert_false(set);
    assert_true(B == -1);
    /* no fitted curve at all */
    assert_int_equal(vmr_fit_hb_pool(c + 2, 1, &set, &B, &Be, &n, &ne), VMR_ERR_INVALID);
}

static void test_yield_two_pass(void **state)
{
    (void)state;
    /* T1 and T2: three curves each on lines of slightly different C; T3: two
     * curves, too few for a free line, enough for the common C */
    const double C1 = 0.50, C2 = 0.54, P1 = 4.05, P2 = 4.00, P3 = 3.98;
    vmr_fit_hb_curve c[8];
    size_t n = 0;
    const double dp[3] = {0.05, 0.10, 0.15};
    for (int i = 0; i < 3; i++)
        c[n++] = hb_curve(P1 - dp[i], 1e-4, VMR_FIT_USED, C1 * dp[i], 1e-3, 0.1, 0.01, 0.3, 0.01);
    for (int i = 0; i < 3; i++)
        c[n++] = hb_curve(P2 - dp[i], 1e-3, VMR_FIT_USED, C2 * dp[i], 2e-3, 0.1, 0.01, 0.3, 0.01);
    for (int i = 0; i < 2; i++)
        c[n++] = hb_curve(P3 - dp[i], 1e-2, VMR_FIT_USED, 0.52 * dp[i], 1e-3, 0.1, 0.01, 0.3, 0.01);
    vmr_fit_hb_result r;
    memset(&r, 0, sizeof r);
    assert_int_equal(vmr_fit_yield_lines_common_C(c, n, 0.0, NAN, &r), VMR_OK);
    assert_int_equal(r.ntemps, 3);
    assert_int_equal(r.temp[2].first_status, VMR_FIT_TOO_FEW);
    assert_int_equal(r.temp[2].ncurves, 2);
    assert_int_equal(r.temp[2].status, VMR_FIT_USED); /* second pass: with the common C */
    assert_int_equal(r.nlines, 3);
    /* the common C: inverse-variance mean of the first-pass C's */
    double ys[3], pp[3], ye[3];
    vmr_fit_result l1, l2;
    for (int i = 0; i < 3; i++) {
        pp[i] = P1 - dp[i];
        ys[i] = C1 * dp[i];
        ye[i] = 1e-3;
    }
    assert_int_equal(vmr_fit_yield_line(pp, ys, ye, 3, NAN, &l1), VMR_OK);
    for (int i = 0; i < 3; i++) {
        pp[i] = P2 - dp[i];
        ys[i] = C2 * dp[i];
        ye[i] = 2e-3;
    }
    assert_int_equal(vmr_fit_yield_line(pp, ys, ye, 3, NAN, &l2), VMR_OK);
    double w1 = 1.0 / (l1.err[0] * l1.err[0]), w2 = 1.0 / (l2.err[0] * l2.err[0]);
    double Cx = (w1 * l1.par[0] + w2 * l2.par[0]) / (w1 + w2);
    assert_true(fabs(r.C - Cx) < 1e-12);
    assert_true(r.C > C1 && r.C < C2);
    for (size_t j = 0; j < 3; j++) {
        assert_true(r.line[j].C == r.C);
        assert_true(r.line[j].C_err == 0.0);
    }
    /* with C held by the common value, p0* of each line moves off its free value */
    assert_true(fabs(r.line[0].pstar - P1) > 1e-4);
    near_rel(r.line[0].pstar, P1, 0.01, "pstar T1");
    near_rel(r.line[2].pstar, P3, 0.01, "pstar T3");
    /* fix_C: one pass, C as given, every temperature fitted */
    assert_int_equal(vmr_fit_yield_lines_common_C(c, n, 0.0, 0.52, &r), VMR_OK);
    assert_int_equal(r.C_set, 2);
    assert_true(r.C == 0.52);
    assert_int_equal(r.nlines, 3);
    /* sigma_y_min leaves the small yield stresses out: T3 keeps none */
    assert_int_equal(vmr_fit_yield_lines_common_C(c, n, 0.06, NAN, &r), VMR_OK);
    assert_int_equal(r.temp[2].ncurves, 0);
    free(r.temp);
    free(r.line);
}

static void test_solid_start(void **state)
{
    (void)state;
    enum { N = 13 };
    double g[N], s[N];
    int use;
    size_t start;
    /* liquid branch (viscosity 10) below gdot = 1e-3, HB above: a clear jump */
    for (int i = 0; i < N; i++) {
        g[i] = pow(10.0, -5.0 + 4.0 * i / (N - 1));
        s[i] = g[i] < 1e-3 ? 10.0 * g[i] : 0.05 + 0.16 * pow(g[i], 0.33);
    }
    size_t first_solid = 0;
    while (g[first_solid] < 1e-3)
        first_solid++;
    assert_int_equal(vmr_fit_solid_start(g, s, N, &use, &start), VMR_OK);
    assert_true(use);
    assert_int_equal(start, first_solid);
    /* Newtonian: no jump, no thinning: liquid-like */
    for (int i = 0; i < N; i++)
        s[i] = 10.0 * g[i];
    assert_int_equal(vmr_fit_solid_start(g, s, N, &use, &start), VMR_OK);
    assert_false(use);
    /* a yield-stress fluid only thins: the whole curve */
    for (int i = 0; i < N; i++)
        s[i] = 0.05 + 0.16 * pow(g[i], 0.33);
    assert_int_equal(vmr_fit_solid_start(g, s, N, &use, &start), VMR_OK);
    assert_true(use);
    assert_int_equal(start, 0);
    /* fewer than 4 points: nothing to fit */
    assert_int_equal(vmr_fit_solid_start(g, s, 3, &use, &start), VMR_OK);
    assert_false(use);

    /* in the pipeline: the automatic selection fits the solid branch only */
    vmr_model_params t, p, err;
    truth(&t);
    vmr_fit_data d = {0};
    for (int k = 0; k < 4; k++) {
        double p0 = 3.95 + 0.01 * k, sy = t.C * (4.05 - p0);
        for (int i = 0; i < N; i++) {
            double sg = g[i] < 1e-3 ? 10.0 * g[i] : sy + t.B * pow(g[i], t.n);
            vmr_fit_data_add(&d, &(vmr_fit_row){p0, 1e-3, sg, NAN, g[i], NAN, VMR_FIT_RATE, 1});
        }
    }
    vmr_fit_hb_opts o;
    vmr_fit_hb_opts_default(&o);
    o.automatic = 1;
    vmr_model_params_default(&p);
    vmr_fit_errors_clear(&err);
    vmr_fit_hb_result r;
    assert_int_equal(vmr_fit_hb_run(&d, &o, &p, &err, &r), VMR_OK);
    for (size_t k = 0; k < r.ncurves; k++) {
        assert_int_equal(r.curve[k].status, VMR_FIT_USED);
        assert_int_equal(r.curve[k].first, first_solid);
        near_rel(r.curve[k].fit.par[VMR_HB_N], t.n, 1e-4, "n (auto)");
    }
    near_rel(r.line[0].pstar, 4.05, 1e-4, "pstar (auto)");
    vmr_fit_hb_result_free(&r);
    /* without it, the liquid points spoil the fit */
    o.automatic = 0;
    assert_int_equal(vmr_fit_hb_run(&d, &o, &p, &err, &r), VMR_OK);
    for (size_t k = 0; k < r.ncurves; k++)
        if (r.curve[k].status == VMR_FIT_USED)
            assert_true(fabs(r.curve[k].fit.par[VMR_HB_N] - t.n) > 1e-3);
    vmr_fit_hb_result_free(&r);
    vmr_fit_data_free(&d);
}

static void test_liquid_pipeline(void **state)
{
    (void)state;
    /* sigma = A gdot / (p0 - p0m)^alpha below the jump, a solid branch above */
    const double A = 0.07, alpha = 1.5, p0m = 3.823;
    vmr_fit_data d = {0};
    for (int k = 0; k < 5; k++) {
        double p0 = 3.84 + 0.02 * k;
        for (int i = 0; i < 10; i++) {
            double g = pow(10.0, -6.0 + 0.5 * i);
            double s = g < 1e-4 ? A * g / pow(p0 - p0m, alpha) : 0.05 + 0.16 * pow(g, 0.33);
            vmr_fit_data_add(&d, &(vmr_fit_row){p0, 1e-3, s, NAN, g, NAN, VMR_FIT_RATE, 1});
        }
    }
    /* a curve with too short a liquid branch is left out */
    for (int i = 0; i < 6; i++) {
        double g = pow(10.0, -5.0 + 0.5 * i);
        double s = g < 1e-4 ? A * g / pow(3.95 - p0m, alpha) : 0.05 + 0.16 * pow(g, 0.33);
        vmr_fit_data_add(&d, &(vmr_fit_row){3.95, 1e-3, s, NAN, g, NAN, VMR_FIT_RATE, 1});
    }
    vmr_model_params p, err;
    vmr_model_params_default(&p);
    p.A = 1.0;
    vmr_fit_errors_clear(&err);
    vmr_fit_liquid_opts o;
    vmr_fit_liquid_opts_default(&o);
    vmr_fit_liquid_result r;
    assert_int_equal(vmr_fit_liquid_run(&d, &o, &p, &err, &r), VMR_OK);
    assert_int_equal(r.ncurves, 6);
    size_t used = 0;
    for (size_t k = 0; k < r.ncurves; k++) {
        if (r.curve[k].p0 == 3.95) {
            assert_int_equal(r.curve[k].status, VMR_FIT_TOO_FEW);
            assert_int_equal(r.curve[k].npoints, 2);
        } else {
            assert_int_equal(r.curve[k].status, VMR_FIT_USED);
            assert_int_equal(r.curve[k].npoints, 4); /* gdot 1e-6 .. 10^-4.5 */
            used++;
        }
    }
    assert_int_equal(r.npoints, 4 * used);
    /* exact data: within 1e-4 */
    near_rel(p.A, A, 1e-4, "A");
    near_rel(p.alpha, alpha, 1e-4, "alpha");
    near_rel(p.p0m, p0m, 1e-5, "p0m");
    vmr_fit_liquid_result_free(&r);
    /* fixed alpha and p0m stay, and get no error */
    vmr_fit_errors_clear(&err);
    o.fix_alpha = 1.5;
    o.fix_p0m = 3.823;
    assert_int_equal(vmr_fit_liquid_run(&d, &o, &p, &err, &r), VMR_OK);
    assert_true(p.alpha == 1.5 && p.p0m == 3.823);
    assert_true(isnan(err.alpha) && isnan(err.p0m));
    near_rel(p.A, A, 1e-6, "A (fixed)");
    vmr_fit_liquid_result_free(&r);
    vmr_fit_data_free(&d);
}

static void test_fstar_pipeline(void **state)
{
    (void)state;
    /* stress-controlled curves of the model itself, sigma* = kappa T^1.5 (p0 - p0m)^1.5 */
    vmr_model_params t;
    vmr_model_params_default(&t);
    t.pstar = 4.1;
    t.delta = 0.8;
    t.kappa = 2.0e4;
    vmr_fit_data d = {0};
    const double p0s[3] = {3.86, 3.90, 3.95}, T = 2e-3;
    for (int k = 0; k < 3; k++) {
        double sg[24];
        vmr_model_point pt[24];
        double ss = t.kappa * pow(T, 1.5) * pow(p0s[k] - t.p0m, 1.5);
        assert_int_equal(vmr_model_log_grid(ss * 1e-2, ss * 1e2, 24, sg), VMR_OK);
        assert_int_equal(vmr_model_flowcurve_stress(&t, p0s[k], T, sg, 24, pt), VMR_OK);
        for (int i = 0; i < 24; i++)
            vmr_fit_data_add(&d, &(vmr_fit_row){p0s[k], T, pt[i].sigma, NAN, pt[i].gdot, NAN,
                                                VMR_FIT_STRESS, 1});
    }
    /* a curve outside (p0m, p0*) is skipped */
    vmr_fit_data_add(&d, &(vmr_fit_row){4.2, T, 0.1, NAN, 1e-3, NAN, VMR_FIT_STRESS, 1});
    vmr_model_params p = t, err;
    p.delta = 0.5;
    p.kappa = 1e4;
    vmr_fit_errors_clear(&err);
    vmr_fit_fstar_opts o;
    vmr_fit_fstar_opts_default(&o);
    vmr_fit_fstar_run_result r;
    assert_int_equal(vmr_fit_fstar_run(&d, &o, &p, &err, &r), VMR_OK);
    assert_int_equal(r.ngroups, 4);
    assert_int_equal(r.group[3].status, VMR_FIT_OUTSIDE);
    assert_int_equal(r.ncurves, 3);
    assert_int_equal(r.sigma_star_mode, VMR_FIT_SIGMA_STAR_KAPPA);
    /* exact model curves: within 1e-3 */
    near_rel(p.delta, t.delta, 1e-3, "delta");
    near_rel(p.kappa, t.kappa, 1e-3, "kappa");
    assert_true(isfinite(err.delta) && isfinite(err.kappa));
    vmr_fit_fstar_run_result_free(&r);
    /* one curve (rates off by +-0.5 %: a zero residual stalls the solver): a constant sigma* */
    vmr_fit_data d1 = {0};
    for (size_t i = 0; i < 24; i++) {
        vmr_fit_row row = d.row[i];
        row.gdot *= i % 2 ? 1.005 : 0.995;
        vmr_fit_data_add(&d1, &row);
    }
    p = t;
    o.fix_delta = t.delta;
    vmr_fit_errors_clear(&err);
    int rc1 = vmr_fit_fstar_run(&d1, &o, &p, &err, &r);
    if (rc1)
        printf("  one curve: %s\n", vmr_error_detail());
    assert_int_equal(rc1, VMR_OK);
    assert_int_equal(r.sigma_star_mode, VMR_FIT_SIGMA_STAR_CONSTANT);
    near_rel(p.sigma_star, t.kappa * pow(T, 1.5) * pow(p0s[0] - t.p0m, 1.5), 1e-2, "sigma*");
    assert_true(isnan(err.delta)); /* held */
    vmr_fit_fstar_run_result_free(&r);
    vmr_fit_data_free(&d1);
    vmr_fit_data_free(&d);
}

static void test_tau_pipeline(void **state)
{
    (void)state;
    const double tau0 = 2.0, alpha = 1.2, p0m = 3.80;
    double p0[5], T[5], tau[5];
    vmr_fit_data flow = {0};
    double gc_expect[5];
    for (int i = 0; i < 5; i++) {
        p0[i] = 3.85 + 0.02 * i;
        T[i] = -1; /* unknown: any curve at this p0 */
        tau[i] = tau0 * pow(p0[i] - p0m, -alpha);
        /* a rate curve jumping between its grid points 3 + i and 4 + i */
        for (int j = 0; j < 10; j++) {
            double g = pow(10.0, -5.0 + 0.5 * j);
            double s = j <= 3 + i ? 10.0 * g : 10.0 * g + 1.0;
            vmr_fit_data_add(&flow, &(vmr_fit_row){p0[i], 1e-3, s, NAN, g, NAN, VMR_FIT_RATE, 1});
        }
        gc_expect[i] = sqrt(pow(10.0, -5.0 + 0.5 * (3 + i)) * pow(10.0, -5.0 + 0.5 * (4 + i)));
    }
    vmr_model_params p, err;
    vmr_model_params_default(&p);
    vmr_fit_errors_clear(&err);
    vmr_fit_tau_opts o;
    vmr_fit_tau_opts_default(&o);
    vmr_fit_tau_result r;
    assert_int_equal(vmr_fit_tau_run(p0, T, tau, NULL, 5, &flow, &o, &p, &err, &r), VMR_OK);
    near_rel(r.fit.par[VMR_TAU_TAU0], tau0, 1e-4, "tau0");
    near_rel(r.fit.par[VMR_TAU_ALPHA], alpha, 1e-4, "alpha");
    near_rel(r.fit.par[VMR_TAU_P0M], p0m, 1e-5, "p0m");
    assert_true(p.alpha == 1.5); /* the model's alpha only with set_model */
    assert_true(r.matched && r.has_line);
    assert_int_equal(r.nmatch, 5);
    double x[5];
    for (int i = 0; i < 5; i++) {
        near_rel(r.gdot_c[i], gc_expect[i], 1e-12, "gdot_c");
        x[i] = 1.0 / r.gdot_c[i];
    }
    vmr_fit_result l;
    assert_int_equal(vmr_fit_line(x, tau, NULL, 5, &l), VMR_OK);
    assert_true(l.par[0] == r.line.par[0] && l.par[1] == r.line.par[1]);
    vmr_fit_tau_result_free(&r);
    /* set_model writes alpha and p0m into the model */
    o.set_model = 1;
    assert_int_equal(vmr_fit_tau_run(p0, T, tau, NULL, 5, NULL, &o, &p, &err, &r), VMR_OK);
    near_rel(p.alpha, alpha, 1e-4, "model alpha");
    near_rel(p.p0m, p0m, 1e-5, "model p0m");
    assert_false(r.matched);
    vmr_fit_tau_result_free(&r);
    assert_int_equal(vmr_fit_tau_run(p0, T, tau, NULL, 0, NULL, &o, &p, &err, &r),
                     VMR_ERR_INVALID);
    vmr_fit_tau_result_free(&r);
    vmr_fit_data_free(&flow);
}

static void test_pstar_pipeline(void **state)
{
    (void)state;
    vmr_model_params t, p, err;
    vmr_model_params_default(&t);
    double T[6], ps[6];
    for (int i = 0; i < 6; i++) {
        T[i] = pow(10.0, -5.0 + 0.7 * i);
        ps[i] = vmr_model_pstar(&t, T[i]);
    }
    vmr_model_params_default(&p);
    p.pstar = 4.0;
    vmr_fit_errors_clear(&err);
    vmr_fit_result r;
    assert_int_equal(vmr_fit_pstar_run(T, ps, NULL, 6, &p, &err, &r), VMR_OK);
    assert_true(isnan(p.pstar));
    near_rel(p.c, t.c, 1e-6, "c");
    near_rel(p.a, t.a, 1e-3, "a");
    near_rel(p.b, t.b, 1e-2, "b");
}

static void test_classify_pipeline(void **state)
{
    (void)state;
    vmr_fit_data d = {0};
    for (int i = 0; i < 8; i++) {
        double g = pow(10.0, -4.0 + 0.5 * i);
        /* Newtonian at p0 4.1; a jump at p0 3.9; mild thickening G = 1.5 at p0 4.0 */
        vmr_fit_data_add(&d, &(vmr_fit_row){4.1, 1e-3, 10 * g, NAN, g, NAN, VMR_FIT_RATE, 1});
        vmr_fit_data_add(&d, &(vmr_fit_row){3.9, 1e-3, i < 4 ? 10 * g : 1000 * g, NAN, g, NAN,
                                            VMR_FIT_RATE, 1});
        vmr_fit_data_add(&d, &(vmr_fit_row){4.0, 1e-3, pow(g, 1.5), NAN, g, NAN, VMR_FIT_RATE, 1});
    }
    vmr_fit_classify_opts o;
    vmr_fit_classify_opts_default(&o);
    vmr_fit_classify_result r;
    assert_int_equal(vmr_fit_classify_run(&d, &o, &r), VMR_OK);
    assert_int_equal(r.n, 3);
    assert_int_equal(r.nused, 3);
    /* groups sorted by T, then p0 */
    assert_true(r.curve[0].p0 == 3.9 && r.curve[1].p0 == 4.0 && r.curve[2].p0 == 4.1);
    assert_int_equal(r.curve[0].c.cls, VMR_MODEL_DST);
    assert_int_equal(r.curve[1].c.cls, VMR_MODEL_CST);
    assert_int_equal(r.curve[2].c.cls, VMR_MODEL_NEWTONIAN);
    vmr_fit_classify_result_free(&r);
    vmr_fit_data empty = {0};
    assert_int_equal(vmr_fit_classify_run(&empty, &o, &r), VMR_ERR_INVALID);
    vmr_fit_classify_result_free(&r);
    vmr_fit_data_free(&d);
}

static void test_all_pipeline(void **state)
{
    (void)state;
    /* rate curves with a liquid branch and a solid one: liquid and hb fit,
     * fstar has no stress-controlled curve and is skipped, tau does not run */
    const double A = 0.07, alpha = 1.5, p0m = 3.823;
    vmr_fit_data d = {0};
    for (int k = 0; k < 4; k++) {
        double p0 = 3.90 + 0.02 * k;
        for (int i = 0; i < 14; i++) {
            double g = pow(10.0, -6.0 + 0.4 * i);
            double s = g < 1e-4 ? A * g / pow(p0 - p0m, alpha)
                                : 0.52 * (4.05 - p0) + 0.16 * pow(g, 0.33);
            vmr_fit_data_add(&d, &(vmr_fit_row){p0, 1e-3, s, NAN, g, NAN, VMR_FIT_RATE, 1});
        }
    }
    vmr_model_params p, err;
    vmr_model_params_default(&p);
    p.A = 1.0;
    vmr_fit_errors_clear(&err);
    vmr_fit_all_opts o;
    vmr_fit_all_opts_default(&o);
    vmr_fit_all_result r;
    assert_int_equal(vmr_fit_all_run(&d, NULL, &o, &p, &err, &r), VMR_OK);
    assert_int_equal(r.status[VMR_FIT_STEP_LIQUID], VMR_OK);
    assert_int_equal(r.status[VMR_FIT_STEP_HB], VMR_OK);
    assert_true(vmr_fit_status_skippable(r.status[VMR_FIT_STEP_FSTAR]));
    assert_int_equal(r.status[VMR_FIT_STEP_TAU], -1);
    assert_int_equal(r.fitted, 2);
    near_rel(p.A, A, 1e-3, "A (all)");
    near_rel(p.pstar, 4.05, 1e-4, "pstar (all)");
    near_rel(p.n, 0.33, 1e-3, "n (all)");
    assert_string_equal(vmr_fit_step_name(VMR_FIT_STEP_FSTAR), "fstar");
    assert_null(vmr_fit_step_name(VMR_FIT_STEP_COUNT));
    vmr_fit_all_result_free(&r);
    /* nothing usable */
    vmr_fit_data none = {0};
    vmr_fit_data_add(&none, &(vmr_fit_row){3.9, 1e-3, 0.1, NAN, 1e-3, NAN, VMR_FIT_RATE, 1});
    assert_int_equal(vmr_fit_all_run(&none, NULL, &o, &p, &err, &r), VMR_ERR_INVALID);
    assert_int_equal(r.fitted, 0);
    vmr_fit_all_result_free(&r);
    vmr_fit_data_free(&none);
    vmr_fit_data_free(&d);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_data_and_groups(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("fit_pipeline");
    char path[4096];
    snprintf(path, sizeof path, "%s/fc.csv", dir);
    /* no p0 column: the default; two seeds at the same rate keep file order */
    write_text(path, "T,control,steady,gdot,sigma,sigma_err\n"
                     "0.001,rate,1,1e-2,0.30,\n"
                     "0.001,rate,true,1e-3,0.20,0.01\n"
                     "0.001,rate,1,1e-2,0.31,\n"
                     "0.001,stress,no,1e-3,0.25,\n");
    vmr_fit_data d = {0};
    assert_int_equal(vmr_fit_data_read(&d, path, 3.9, NAN), VMR_OK);
    assert_int_equal(d.n, 4);
    assert_true(d.row[0].p0 == 3.9 && d.row[0].control == VMR_FIT_RATE);
    assert_true(isnan(d.row[0].sigma_err) && d.row[1].sigma_err == 0.01);
    assert_int_equal(d.row[3].control, VMR_FIT_STRESS);
    assert_int_equal(d.row[3].steady, 0);
    vmr_fit_groups g;
    assert_int_equal(vmr_fit_group_rows(&d, VMR_FIT_RATE, 0, &g), VMR_OK);
    assert_int_equal(g.n, 1);
    assert_int_equal(g.g[0].n, 3);
    assert_int_equal(g.g[0].idx[0], 1); /* gdot 1e-3 first */
    assert_int_equal(g.g[0].idx[1], 0); /* then the two at 1e-2 in file order */
    assert_int_equal(g.g[0].idx[2], 2);
    vmr_fit_groups_free(&g);
    /* the unsteady stress row only with include_unsteady */
    assert_int_equal(vmr_fit_group_rows(&d, VMR_FIT_STRESS, 0, &g), VMR_OK);
    assert_int_equal(g.n, 0);
    vmr_fit_groups_free(&g);
    assert_int_equal(vmr_fit_group_rows(&d, VMR_FIT_STRESS, 1, &g), VMR_OK);
    assert_int_equal(g.n, 1);
    assert_int_equal(g.g[0].n, 1);
    vmr_fit_groups_free(&g);
    vmr_fit_data_free(&d);
    /* no p0 column and no default; a bad control */
    assert_int_equal(vmr_fit_data_read(&d, path, NAN, NAN), VMR_ERR_NOTFOUND);
    assert_non_null(strstr(vmr_error_detail(), "'p0'"));
    vmr_fit_data_free(&d);
    write_text(path, "p0,T,control,gdot,sigma\n3.9,0.001,both,1e-3,0.2\n");
    assert_int_equal(vmr_fit_data_read(&d, path, NAN, NAN), VMR_ERR_FORMAT);
    assert_non_null(strstr(vmr_error_detail(), "fc.csv:2"));
    vmr_fit_data_free(&d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hb_pipeline),      cmocka_unit_test(test_hb_pool),
        cmocka_unit_test(test_yield_two_pass),   cmocka_unit_test(test_solid_start),
        cmocka_unit_test(test_liquid_pipeline),  cmocka_unit_test(test_fstar_pipeline),
        cmocka_unit_test(test_tau_pipeline),     cmocka_unit_test(test_pstar_pipeline),
        cmocka_unit_test(test_classify_pipeline), cmocka_unit_test(test_all_pipeline),
        cmocka_unit_test(test_data_and_groups),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
