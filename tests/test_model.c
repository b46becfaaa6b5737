/* Tests of the constitutive model: limits, residuals, DST condition, the
 * paper's statements, rate curves, DST region, phase diagram, files. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmrheo/model.h"
#include "vmrheo/table.h"

#define T_PAPER 2e-4

/* The paper's Fig. 4(a): constant sigma* = 0.008, delta = 1, p0* = 3.96. */
static void fig4a(vmr_model_params *p)
{
    vmr_model_params_default(p);
    p->sigma_star = 0.008;
    p->delta = 1.0;
    p->pstar = 3.96;
}

/* Residual of the constitutive equation evaluated from the public pieces.
 * 1 - f is formed from f here, so it is only accurate while 1 - f is not
 * tiny; NAN tells the caller to rely on vmr_model_residual alone. */
static double independent_residual(const vmr_model_params *p, double p0, double T,
                                   const vmr_model_point *q)
{
    double f;
    assert_int_equal(vmr_model_f(p, p0, T, q->sigma, &f, NULL), VMR_OK);
    if (1.0 - f < 1e-4 && p0 > p->p0m)
        return NAN;
    double sl = vmr_model_sigma_liquid(p, p0, q->gdot);
    double ss = vmr_model_sigma_solid(p, p0, T, q->gdot);
    double g = vmr_model_interpolate(f, sl, ss, p->beta);
    return (g - q->sigma) / q->sigma;
}

static void test_params(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    assert_true(p.A == 0.07 && p.alpha == 1.5 && p.p0m == 3.823);
    assert_true(p.C == 0.52 && p.B == 0.16 && p.n == 0.33);
    assert_true(p.c == 4.06 && p.a == 0.0064 && p.b == 304667.0);
    assert_true(isnan(p.pstar) && isnan(p.sigma_star));
    assert_true(fabs(p.kappa - pow(1127.0, 1.5)) < 1e-9);
    assert_true(p.delta == 0.6 && p.beta == 2.0 && p.f_form == VMR_FFORM_EXP);
    assert_int_equal(vmr_model_params_check(&p), VMR_OK);
    /* kappa T^1.5 at T = 2e-4 is the paper's 0.107 */
    assert_true(fabs(p.kappa * pow(T_PAPER, 1.5) - 0.107) < 1e-3);

    assert_int_equal(vmr_model_params_set(&p, "delta", "1.25"), VMR_OK);
    assert_true(p.delta == 1.25);
    assert_int_equal(vmr_model_params_set(&p, "pstar", "3.96"), VMR_OK);
    assert_true(p.pstar == 3.96);
    assert_int_equal(vmr_model_params_set(&p, "pstar", "none"), VMR_OK);
    assert_true(isnan(p.pstar));
    assert_int_equal(vmr_model_params_set(&p, "f_form", "tanh"), VMR_OK);
    assert_int_equal(p.f_form, VMR_FFORM_TANH);
    assert_int_equal(vmr_model_params_set(&p, "bogus", "1"), VMR_ERR_NOTFOUND);
    assert_non_null(strstr(vmr_error_detail(), "bogus"));
    assert_int_equal(vmr_model_params_set(&p, "delta", "abc"), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "model.delta"));
    assert_int_equal(vmr_model_params_set(&p, "delta", "nan"), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_params_set(&p, "delta", "-1"), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_params_set(&p, "delta", "1e999"), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_params_set(&p, "beta", "0"), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_params_set(&p, "f_form", "cubic"), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_params_set(&p, "A", "none"), VMR_ERR_INVALID);
    assert_true(p.delta == 1.25); /* a rejected value leaves the old one */

    /* get/set round trip of every key is exact */
    vmr_model_params q;
    vmr_model_params_default(&q);
    p.sigma_star = 0.0123456789012345;
    char buf[64];
    for (size_t i = 0; vmr_model_param_key(i); i++) {
        const char *k = vmr_model_param_key(i);
        assert_int_equal(vmr_model_params_get(&p, k, buf, sizeof buf), VMR_OK);
        assert_int_equal(vmr_model_params_set(&q, k, buf), VMR_OK);
    }
    assert_memory_equal(&p, &q, offsetof(vmr_model_params, f_form));
    assert_int_equal(p.f_form, q.f_form);
    assert_int_equal(vmr_model_param_key(15) == NULL, 1);
}

static void test_forms_derivatives(void **state)
{
    (void)state;
    const double xs[] = {1e-6, 0.01, 0.3, 1.0, 2.5, 6.0};
    for (int form = 0; form < VMR_FFORM_COUNT; form++) {
        double F0, d0;
        assert_int_equal(vmr_model_fform_eval(form, 0.0, &F0, &d0), VMR_OK);
        assert_true(F0 == 0.0);
        for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
            double x = xs[i], F, dF, Fp, Fm, h = 1e-6 * (x > 1 ? x : 1);
            assert_int_equal(vmr_model_fform_eval(form, x, &F, &dF), VMR_OK);
            assert_int_equal(vmr_model_fform_eval(form, x + h, &Fp, NULL), VMR_OK);
            assert_int_equal(vmr_model_fform_eval(form, x > h ? x - h : 0, &Fm, NULL), VMR_OK);
            double fd = (Fp - Fm) / (x > h ? 2 * h : h + x);
            assert_true(F > 0 && F <= 1);
            assert_true(vmr_test_reldiff(dF, fd, 1e-8) < 1e-6);
        }
        double F;
        assert_int_equal(vmr_model_fform_eval(form, 1e6, &F, NULL), VMR_OK);
        assert_true(F > 0.999);
        assert_non_null(vmr_model_fform_name(form));
    }
    /* df/dsigma of f(sigma) at (p0, T) against a difference quotient */
    vmr_model_params p;
    vmr_model_params_default(&p);
    for (int form = 0; form < VMR_FFORM_COUNT; form++) {
        p.f_form = form;
        double s = 0.003, f, df, fp, fm, h = 1e-7;
        assert_int_equal(vmr_model_f(&p, 3.9, T_PAPER, s, &f, &df), VMR_OK);
        vmr_model_f(&p, 3.9, T_PAPER, s + h, &fp, NULL);
        vmr_model_f(&p, 3.9, T_PAPER, s - h, &fm, NULL);
        assert_true(vmr_test_reldiff(df, (fp - fm) / (2 * h), 1e-12) < 1e-5);
    }
    int form;
    assert_int_equal(vmr_model_fform_parse("erf", &form), VMR_OK);
    assert_int_equal(form, VMR_FFORM_ERF);
    assert_int_equal(vmr_model_fform_parse("nope", &form), VMR_ERR_NOTFOUND);
}

static void test_limits(void **state)
{
    (void)state;
    /* the interpolation itself */
    assert_true(vmr_test_reldiff(vmr_model_interpolate(0.0, 0.02, 0.3, 2.0), 0.02, 0) < 1e-14);
    assert_true(vmr_test_reldiff(vmr_model_interpolate(1.0, 0.02, 0.3, 2.0), 0.3, 0) < 1e-14);
    assert_true(vmr_test_reldiff(vmr_model_interpolate(0.0, 0.02, 0.3, 0.7), 0.02, 0) < 1e-14);
    assert_true(vmr_test_reldiff(vmr_model_interpolate(1.0, 0.02, 0.3, 0.7), 0.3, 0) < 1e-14);

    vmr_model_params p;
    vmr_model_params_default(&p);
    double sig[30];
    vmr_model_point pt[30];
    vmr_model_log_grid(1e-5, 1.0, 30, sig);
    /* p0 >= p0*(T): f = 0, the flow curve is the liquid branch */
    double p0 = 4.08;
    assert_true(p0 > vmr_model_pstar(&p, T_PAPER));
    assert_true(isinf(vmr_model_sigma_star(&p, p0, T_PAPER)));
    assert_int_equal(vmr_model_flowcurve_stress(&p, p0, T_PAPER, sig, 30, pt), VMR_OK);
    for (int i = 0; i < 30; i++) {
        assert_true(pt[i].f == 0.0);
        double g = sig[i] * pow(p0 - p.p0m, p.alpha) / p.A;
        assert_true(vmr_test_reldiff(pt[i].gdot, g, 0) < 1e-12);
        assert_true(vmr_test_reldiff(vmr_model_sigma_liquid(&p, p0, pt[i].gdot), sig[i], 0) < 1e-12);
    }
    /* p0 <= p0m: f = 1, the solid branch, no flow below the yield stress */
    p0 = 3.75;
    double sy = vmr_model_yield_stress(&p, p0, T_PAPER);
    assert_true(sy > 0.1);
    assert_true(vmr_model_sigma_star(&p, p0, T_PAPER) == 0.0);
    assert_int_equal(vmr_model_flowcurve_stress(&p, p0, T_PAPER, sig, 30, pt), VMR_OK);
    for (int i = 0; i < 30; i++) {
        assert_true(pt[i].f == 1.0);
        if (sig[i] <= sy) {
            assert_true(pt[i].gdot == 0.0);
        } else {
            double g = pow((sig[i] - sy) / p.B, 1.0 / p.n);
            assert_true(vmr_test_reldiff(pt[i].gdot, g, 0) < 1e-12);
            assert_true(vmr_test_reldiff(vmr_model_sigma_solid(&p, p0, T_PAPER, pt[i].gdot),
                                         sig[i], 0) < 1e-12);
        }
    }
    /* the yield stress is clipped at 0 above p0* */
    assert_true(vmr_model_yield_stress(&p, 4.2, T_PAPER) == 0.0);
    /* a fixed pstar overrides p0*(T) */
    p.pstar = 3.96;
    assert_true(vmr_model_pstar(&p, 1e-3) == 3.96);
    /* bad inputs */
    assert_int_equal(vmr_model_gdot(&p, 3.9, -1.0, 0.01, pt), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_gdot(&p, 3.9, T_PAPER, -0.01, pt), VMR_ERR_INVALID);
    assert_int_equal(vmr_model_gdot(&p, NAN, T_PAPER, 0.01, pt), VMR_ERR_INVALID);
    p.delta = -1;
    assert_int_equal(vmr_model_gdot(&p, 3.9, T_PAPER, 0.01, pt), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "model.delta"));
}

/* A parameter set and the (p0, T) where the residual and slope checks use it. */
typedef struct model_case {
    vmr_model_params p;
    double p0, T;
} model_case;

enum { MAX_CASES = 8 };

/* Fill mc with the cases the residual and slope checks run over; returns how many. */
static int model_cases(model_case *mc)
{
    int k = 0;
    vmr_model_params_default(&mc[k].p);
    mc[k].p0 = 3.90, mc[k++].T = T_PAPER;
    fig4a(&mc[k].p);
    mc[k].p0 = 3.88, mc[k++].T = T_PAPER;
    vmr_model_params_default(&mc[k].p);
    mc[k].p0 = 3.85, mc[k++].T = 1e-3; /* CST */
    vmr_model_params_default(&mc[k].p);
    mc[k].p.f_form = VMR_FFORM_TANH;
    mc[k].p0 = 3.9, mc[k++].T = T_PAPER;
    vmr_model_params_default(&mc[k].p);
    mc[k].p.f_form = VMR_FFORM_HILL;
    mc[k].p.beta = 1.0;
    mc[k].p0 = 3.9, mc[k++].T = T_PAPER;
    vmr_model_params_default(&mc[k].p);
    mc[k].p.f_form = VMR_FFORM_ERF;
    mc[k].p.beta = 3.0;
    mc[k].p0 = 3.86, mc[k++].T = 5e-5;
    vmr_model_params_default(&mc[k].p);
    mc[k].p0 = 3.83, mc[k++].T = T_PAPER; /* deep S: gdot far below the liquid branch */
    return k;
}

static void test_residuals(void **state)
{
    (void)state;
    model_case mc[MAX_CASES];
    int nset = model_cases(mc);
    enum { N = 400 };
    static double sig[N];
    static vmr_model_point pt[N];
    vmr_model_log_grid(1e-6, 3.0, N, sig);
    for (int k = 0; k < nset; k++) {
        const model_case *c = &mc[k];
        assert_int_equal(vmr_model_flowcurve_stress(&c->p, c->p0, c->T, sig, N, pt), VMR_OK);
        int checked = 0;
        for (int i = 0; i < N; i++) {
            assert_true(pt[i].sigma == sig[i] || vmr_test_reldiff(pt[i].sigma, sig[i], 0) < 1e-15);
            assert_true(isfinite(pt[i].log_gdot));
            assert_true(fabs(vmr_model_residual(&c->p, c->p0, c->T, sig[i], pt[i].gdot)) <
                            1e-10 ||
                        pt[i].gdot < 1e-300);
            if (pt[i].gdot > 1e-290) {
                double r = independent_residual(&c->p, c->p0, c->T, &pt[i]);
                if (!isnan(r)) {
                    assert_true(fabs(r) < 1e-10);
                    checked++;
                }
            }
        }
        assert_true(checked > N / 3);
    }
}

/* The reported d ln gdot / d ln sigma against a difference quotient. */
static void test_slopes(void **state)
{
    (void)state;
    model_case mc[MAX_CASES];
    int nset = model_cases(mc);
    enum { N = 120 };
    double sig[N];
    vmr_model_log_grid(1e-5, 1.0, N, sig);
    for (int k = 0; k < nset; k++) {
        const model_case *c = &mc[k];
        for (int i = 0; i < N; i++) {
            double h = 1e-5, s[3] = {sig[i] * exp(-h), sig[i], sig[i] * exp(h)};
            vmr_model_point q[3];
            assert_int_equal(vmr_model_flowcurve_stress(&c->p, c->p0, c->T, s, 3, q), VMR_OK);
            double fd = (q[2].log_gdot - q[0].log_gdot) / (2 * h);
            assert_true(fabs(q[1].dlog - fd) < 1e-4 * (1 + fabs(fd)));
        }
    }
}

static int nonmonotonic(const vmr_model_params *p, double p0, double T)
{
    enum { N = 600 };
    static double sig[N];
    static vmr_model_point pt[N];
    vmr_model_log_grid(1e-5, 1.0, N, sig);
    assert_int_equal(vmr_model_flowcurve_stress(p, p0, T, sig, N, pt), VMR_OK);
    for (int i = 1; i < N; i++)
        if (pt[i].log_gdot < pt[i - 1].log_gdot)
            return 1;
    return 0;
}

static void test_paper_fig4a(void **state)
{
    (void)state;
    vmr_model_params p;
    fig4a(&p);
    vmr_model_class_info ci;
    /* S-shaped at 3.85 and 3.90 ... */
    const double s_shaped[] = {3.85, 3.90};
    for (int k = 0; k < 2; k++) {
        assert_true(nonmonotonic(&p, s_shaped[k], T_PAPER));
        assert_int_equal(vmr_model_classify(&p, s_shaped[k], T_PAPER, &ci), VMR_OK);
        assert_int_equal(ci.cls, VMR_MODEL_DST);
        assert_true(isinf(ci.G_max));
        assert_int_equal(ci.n_turn, 2);
        assert_true(ci.gdot_turn[0] > ci.gdot_turn[1]); /* the curve turns back */
    }
    /* ... and no longer at 3.97 */
    assert_false(nonmonotonic(&p, 3.97, T_PAPER));
    assert_int_equal(vmr_model_classify(&p, 3.97, T_PAPER, &ci), VMR_OK);
    assert_int_not_equal(ci.cls, VMR_MODEL_DST);
    /* "DST disappears around p0 = 3.95": the turning stresses merge near there */
    double pc, sc;
    assert_int_equal(vmr_model_dst_end(&p, T_PAPER, 3.83, 3.99, &pc, &sc), VMR_OK);
    assert_true(pc > 3.93 && pc < 3.96);
    assert_true(sc > 0.001 && sc < 0.1);
    /* just above p0_c the curve still thickens (CST, "still a jump in sigma") */
    assert_int_equal(vmr_model_classify(&p, pc + 0.003, T_PAPER, &ci), VMR_OK);
    assert_int_equal(ci.cls, VMR_MODEL_CST);
    assert_true(ci.G_max > 2.0 && isfinite(ci.G_max));
    assert_int_equal(vmr_model_classify(&p, pc - 0.003, T_PAPER, &ci), VMR_OK);
    assert_int_equal(ci.cls, VMR_MODEL_DST);
}

static void test_dst_condition(void **state)
{
    (void)state;
    vmr_model_params sets[3];
    fig4a(&sets[0]);
    vmr_model_params_default(&sets[1]);
    vmr_model_params_default(&sets[2]);
    sets[2].f_form = VMR_FFORM_TANH;
    sets[2].beta = 1.5;
    const double p0s[3] = {3.90, 3.88, 3.86};
    for (int k = 0; k < 3; k++) {
        const vmr_model_params *p = &sets[k];
        vmr_model_class_info ci;
        assert_int_equal(vmr_model_classify(p, p0s[k], T_PAPER, &ci), VMR_OK);
        assert_int_equal(ci.n_turn, 2);
        for (size_t t = 0; t < ci.n_turn; t++) {
            double s = ci.sigma_turn[t], g = ci.gdot_turn[t];
            /* the constitutive equation ... */
            assert_true(fabs(vmr_model_residual(p, p0s[k], T_PAPER, s, g)) < 1e-10);
            vmr_model_point q = {s, g, log(g), s / g, 0, 0};
            double r = independent_residual(p, p0s[k], T_PAPER, &q);
            assert_true(isnan(r) || fabs(r) < 1e-10);
            /* ... and the DST condition, relative to its first term */
            double ib = 1.0 / p->beta;
            double cond = vmr_model_dst_condition(p, p0s[k], T_PAPER, s, g);
            assert_true(fabs(cond / (ib * pow(s, -ib - 1.0))) < 1e-8);
        }
    }
}

static void test_classification(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    vmr_model_class_info ci;
    /* Newtonian above p0*(T) */
    assert_int_equal(vmr_model_classify(&p, 4.0, T_PAPER, &ci), VMR_OK);
    assert_int_equal(ci.cls, VMR_MODEL_NEWTONIAN);
    assert_true(ci.G_max == 1.0);
    /* a CST curve: G_max agrees with the largest slope on a fine grid */
    assert_int_equal(vmr_model_classify(&p, 3.85, 1e-3, &ci), VMR_OK);
    assert_int_equal(ci.cls, VMR_MODEL_CST);
    assert_true(ci.G_max > 1.5 && isfinite(ci.G_max));
    enum { N = 4000 };
    static double sig[N];
    static vmr_model_point pt[N];
    vmr_model_log_grid(1e-6, 1.0, N, sig);
    assert_int_equal(vmr_model_flowcurve_stress(&p, 3.85, 1e-3, sig, N, pt), VMR_OK);
    double gmax = 0;
    for (int i = 1; i < N; i++) {
        double g = (log(sig[i]) - log(sig[i - 1])) / (pt[i].log_gdot - pt[i - 1].log_gdot);
        if (g > gmax)
            gmax = g;
    }
    assert_true(vmr_test_reldiff(gmax, ci.G_max, 0) < 1e-3);
    /* the yield-stress solid below p0m does not thicken */
    assert_int_equal(vmr_model_classify(&p, 3.78, T_PAPER, &ci), VMR_OK);
    assert_int_equal(ci.cls, VMR_MODEL_NEWTONIAN);
    assert_true(ci.G_max < 1.0);
    /* T = 0: sigma* = 0, every cell solid-like: no shear thickening */
    assert_int_equal(vmr_model_classify(&p, 3.9, 0.0, &ci), VMR_OK);
    assert_int_not_equal(ci.cls, VMR_MODEL_DST);
    assert_int_not_equal(ci.cls, VMR_MODEL_CST);
    /* DST does not hinge on the value of beta */
    const double betas[] = {1.0, 1.5, 2.0, 3.0};
    for (int k = 0; k < 4; k++) {
        vmr_model_params q = p;
        q.beta = betas[k];
        assert_int_equal(vmr_model_classify(&q, 3.88, T_PAPER, &ci), VMR_OK);
        assert_int_equal(ci.cls, VMR_MODEL_DST);
    }
    assert_string_equal(vmr_model_class_name(VMR_MODEL_DST), "DST");
    assert_string_equal(vmr_model_class_name(VMR_MODEL_CST), "CST");
    assert_string_equal(vmr_model_class_name(VMR_MODEL_NEWTONIAN), "Newtonian");
}

static void test_ratecurve(void **state)
{
    (void)state;
    vmr_model_params p;
    fig4a(&p);
    enum { N = 80 };
    double g[N];
    vmr_model_log_grid(1e-5, 1e-1, N, g);
    vmr_model_ratecurve *rc = NULL;
    assert_int_equal(vmr_model_flowcurve_rate(&p, 3.90, T_PAPER, g, N, &rc), VMR_OK);
    assert_non_null(rc);
    assert_int_equal(rc->n_turn, 2);
    double g_up = rc->gdot_turn[0], g_down = rc->gdot_turn[1];
    assert_true(g_up > g_down);
    int three = 0;
    for (size_t i = 0; i < rc->n; i++) {
        assert_true(rc->nsol[i] >= 1);
        for (size_t k = 0; k < rc->nsol[i]; k++) {
            double s = rc->sigma[i * rc->max_sol + k];
            assert_true(fabs(vmr_model_residual(&p, 3.90, T_PAPER, s, g[i])) < 1e-10);
            if (k > 0)
                assert_true(s > rc->sigma[i * rc->max_sol + k - 1]);
        }
        if (g[i] > g_down && g[i] < g_up) {
            assert_int_equal(rc->nsol[i], 3);
            assert_int_equal(rc->stable[i * rc->max_sol + 1], 0); /* middle branch unstable */
            three++;
            /* hysteresis: the up-ramp is still liquid, the down-ramp still solid */
            assert_true(rc->sigma_up[i] == rc->sigma[i * rc->max_sol + 0]);
            assert_true(rc->sigma_down[i] == rc->sigma[i * rc->max_sol + 2]);
        } else {
            assert_true(rc->sigma_up[i] == rc->sigma_down[i]);
        }
        assert_true(rc->sigma_up[i] <= rc->sigma_down[i]);
    }
    assert_true(three > 3);
    /* the up-ramp jumps right after g_up */
    for (size_t i = 1; i < rc->n; i++)
        if (g[i - 1] < g_up && g[i] > g_up)
            assert_true(rc->sigma_up[i] / rc->sigma_up[i - 1] > 3.0);
    vmr_model_ratecurve_free(&rc);
    assert_null(rc);
    /* bad rates */
    double bad[2] = {1e-3, 1e-4};
    assert_int_equal(vmr_model_flowcurve_rate(&p, 3.9, T_PAPER, bad, 2, &rc), VMR_ERR_INVALID);
    /* a monotonic curve has one solution everywhere */
    vmr_model_params_default(&p);
    assert_int_equal(vmr_model_flowcurve_rate(&p, 3.85, 1e-3, g, N, &rc), VMR_OK);
    for (size_t i = 0; i < rc->n; i++)
        assert_int_equal(rc->nsol[i], 1);
    vmr_model_ratecurve_free(&rc);
}

static void test_dst_region(void **state)
{
    (void)state;
    vmr_model_params p;
    fig4a(&p);
    double pc;
    assert_int_equal(vmr_model_dst_end(&p, T_PAPER, 3.83, 3.99, &pc, NULL), VMR_OK);
    double prev = INFINITY;
    const double p0s[] = {3.84, 3.88, 3.92, 3.94};
    for (size_t k = 0; k < 4; k++) {
        vmr_model_dst d;
        assert_int_equal(vmr_model_dst_at(&p, p0s[k], T_PAPER, &d), VMR_OK);
        assert_int_equal(d.dst, 1);
        assert_true(d.sigma_lo < d.sigma_hi);
        assert_true(d.gdot_lo > d.gdot_hi);
        /* the landing points are on the other branches at the same rates */
        assert_true(fabs(vmr_model_residual(&p, p0s[k], T_PAPER, d.sigma_up_to, d.gdot_lo)) <
                    1e-10);
        assert_true(fabs(vmr_model_residual(&p, p0s[k], T_PAPER, d.sigma_down_to, d.gdot_hi)) <
                    1e-10);
        assert_true(d.sigma_up_to > d.sigma_hi && d.sigma_down_to < d.sigma_lo);
        assert_true(d.delta_sigma > 0 && d.delta_sigma < prev); /* shrinks towards p0_c */
        prev = d.delta_sigma;
    }
    /* Delta sigma vanishes at p0_c */
    vmr_model_dst d;
    assert_int_equal(vmr_model_dst_at(&p, pc - 2e-5, T_PAPER, &d), VMR_OK);
    assert_int_equal(d.dst, 1);
    assert_true(d.delta_sigma < 0.1 * prev);
    assert_true(d.sigma_hi / d.sigma_lo < 1.2);
    assert_int_equal(vmr_model_dst_at(&p, pc + 2e-5, T_PAPER, &d), VMR_OK);
    assert_int_equal(d.dst, 0);
    assert_true(d.delta_sigma == 0.0 && isnan(d.sigma_lo));
    /* no DST change where there is none */
    assert_int_equal(vmr_model_dst_end(&p, T_PAPER, 3.96, 4.0, &pc, NULL), VMR_ERR_NOTFOUND);
}

static void test_tc(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    double Tc;
    assert_int_equal(vmr_model_Tc(&p, &Tc), VMR_OK);
    assert_true(fabs(Tc - 0.03) < 1e-3);
    assert_true(fabs(vmr_model_pstar(&p, Tc) - p.p0m) < 1e-12);
    /* above Tc nothing thickens */
    vmr_model_class_info ci;
    for (double p0 = 3.80; p0 < 4.1; p0 += 0.02) {
        assert_int_equal(vmr_model_classify(&p, p0, 1.2 * Tc, &ci), VMR_OK);
        assert_int_equal(ci.cls, VMR_MODEL_NEWTONIAN);
    }
    p.pstar = 3.96;
    assert_int_equal(vmr_model_Tc(&p, &Tc), VMR_ERR_NOTFOUND);
}

static void test_phase(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    vmr_model_phase_spec spec;
    vmr_model_phase_spec_default(&spec);
    assert_int_equal((int)spec.nT, 200);
    assert_int_equal((int)spec.np0, 200);
    vmr_model_phase *ph = NULL;
    /* its speed is measured by bench/model_bench.sh, not here */
    assert_int_equal(vmr_model_phase_diagram(&p, &spec, &ph), VMR_OK);
    assert_true(fabs(ph->Tc - 0.03) < 1e-3);
    int ndst = 0, ncst = 0;
    for (size_t i = 0; i < ph->nT; i++) {
        double T = ph->T[i], ps = vmr_model_pstar(&p, T);
        for (size_t j = 0; j < ph->np0; j++) {
            int c = ph->cls[i * ph->np0 + j];
            double p0 = ph->p0[j];
            ndst += c == VMR_MODEL_DST;
            ncst += c == VMR_MODEL_CST;
            if (p0 <= p.p0m || p0 >= ps || T > ph->Tc)
                assert_int_equal(c, VMR_MODEL_NEWTONIAN);
            if (c == VMR_MODEL_DST)
                assert_true(isinf(ph->G_max[i * ph->np0 + j]));
        }
        if (!isnan(ph->p0_dst[i])) {
            assert_true(ph->p0_dst[i] > p.p0m);
            assert_true(ph->p0_dst[i] <= ps + 1e-9);
            assert_true(isnan(ph->p0_cst[i]) || ph->p0_dst[i] <= ph->p0_cst[i] + 1e-9);
        }
        if (!isnan(ph->p0_cst[i]))
            assert_true(fabs(ph->p0_cst[i] - ps) < 0.01);
    }
    assert_true(ndst > 1000 && ncst > 100);
    /* one grid point agrees with a direct classification */
    vmr_model_class_info ci;
    size_t i = 120, j = 90;
    assert_int_equal(vmr_model_classify(&p, ph->p0[j], ph->T[i], &ci), VMR_OK);
    assert_int_equal(ci.cls, ph->cls[i * ph->np0 + j]);
    if (isfinite(ci.G_max))
        assert_true(vmr_test_reldiff(ci.G_max, ph->G_max[i * ph->np0 + j], 0) < 1e-6);
    vmr_model_phase_free(&ph);
    assert_null(ph);
    spec.T_min = -1;
    assert_int_equal(vmr_model_phase_diagram(&p, &spec, &ph), VMR_ERR_INVALID);
}

static void test_files(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("model");
    assert_non_null(dir);
    char path[1024];
    vmr_model_params p;
    vmr_model_params_default(&p);
    double sig[50];
    vmr_model_point pt[50];
    vmr_model_log_grid(1e-4, 0.5, 50, sig);
    assert_int_equal(vmr_model_flowcurve_stress(&p, 3.9, T_PAPER, sig, 50, pt), VMR_OK);
    snprintf(path, sizeof path, "%s/fc.csv", dir);
    assert_int_equal(vmr_model_flowcurve_write_csv(path, 3.9, T_PAPER, pt, 50), VMR_OK);
    vmr_table *t = NULL;
    assert_int_equal(vmr_table_read(path, &t), VMR_OK);
    assert_int_equal((int)vmr_table_rows(t), 50);
    const char *cols[] = {"sigma", "gdot", "eta", "f", "p0", "T"};
    for (int k = 0; k < 6; k++)
        assert_true(vmr_table_column(t, cols[k]) >= 0);
    int cs = vmr_table_column(t, "sigma"), cg = vmr_table_column(t, "gdot");
    double prev = 0;
    for (size_t i = 0; i < 50; i++) {
        double s, g;
        assert_int_equal(vmr_table_number(t, i, cs, 0, &s), VMR_OK);
        assert_int_equal(vmr_table_number(t, i, cg, 0, &g), VMR_OK);
        assert_true(s > prev);
        prev = s;
        assert_true(vmr_test_reldiff(g, pt[i].gdot, 0) < 1e-11);
    }
    vmr_table_free(&t);
    /* parameter file: every key written, values exact */
    snprintf(path, sizeof path, "%s/params.ini", dir);
    p.delta = 0.612345678901234;
    p.pstar = 3.955;
    assert_int_equal(vmr_model_params_write(&p, path), VMR_OK);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char line[256];
    int in_model = 0, nkeys = 0;
    vmr_model_params q;
    vmr_model_params_default(&q);
    while (fgets(line, sizeof line, fp)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '[') {
            in_model = strcmp(line, "[model]") == 0;
            continue;
        }
        char *eq = strstr(line, " = ");
        if (!in_model || !eq)
            continue;
        *eq = '\0';
        assert_int_equal(vmr_model_params_set(&q, line, eq + 3), VMR_OK);
        nkeys++;
    }
    fclose(fp);
    assert_int_equal(nkeys, 15);
    assert_true(q.delta == p.delta && q.pstar == p.pstar && isnan(q.sigma_star));
    /* no temporary file is left behind */
    assert_int_equal(vmr_test_system("ls %s | grep -q tmp", dir), 1);
    /* table errors name the file, line and column */
    snprintf(path, sizeof path, "%s/bad.csv", dir);
    fp = fopen(path, "w");
    fputs("sigma,gdot\n0.1,0.2\n0.3\n", fp);
    fclose(fp);
    assert_int_equal(vmr_table_read(path, &t), VMR_ERR_FORMAT);
    assert_non_null(strstr(vmr_error_detail(), "bad.csv:3"));
    fp = fopen(path, "w");
    fputs("# comment\nsigma,gdot,extra\n0.1,zz,1\n", fp);
    fclose(fp);
    assert_int_equal(vmr_table_read(path, &t), VMR_OK);
    double v;
    assert_int_equal(vmr_table_number(t, 0, vmr_table_column(t, "gdot"), 0, &v),
                     VMR_ERR_FORMAT);
    assert_non_null(strstr(vmr_error_detail(), "bad.csv:3"));
    assert_non_null(strstr(vmr_error_detail(), "'gdot'"));
    assert_int_equal(vmr_table_column(t, "missing"), -1);
    vmr_table_free(&t);
    snprintf(path, sizeof path, "%s/none.csv", dir);
    assert_int_equal(vmr_table_read(path, &t), VMR_ERR_IO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params),         cmocka_unit_test(test_forms_derivatives),
        cmocka_unit_test(test_limits),         cmocka_unit_test(test_residuals),
        cmocka_unit_test(test_slopes),         cmocka_unit_test(test_paper_fig4a),
        cmocka_unit_test(test_dst_condition),  cmocka_unit_test(test_classification),
        cmocka_unit_test(test_ratecurve),      cmocka_unit_test(test_dst_region),
        cmocka_unit_test(test_tc),             cmocka_unit_test(test_phase),
        cmocka_unit_test(test_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
