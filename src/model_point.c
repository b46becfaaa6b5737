/* The point solver of the constitutive model: the state of one (p0, T) and
 * the shear rate at one stress, with the public functions that need only
 * that (f, residual, DST condition, stress-controlled curve).
 *
 * Everything is solved in logarithms: along the unstable part of an S-shaped
 * curve the shear rate is exp(beta ln(1 - f)) times the liquid one and
 * underflows long before the equations become ill-posed. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "gsl_quiet.h"
#include "internal.h"
#include "model_internal.h"

/* ------------------------------------------------------------------ */
/* State of one (p0, T) point                                          */
/* ------------------------------------------------------------------ */

int vmr_mstate_init(mstate *st, const vmr_model_params *p, double p0, double T)
{
    memset(st, 0, sizeof *st);
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!isfinite(p0))
        return vmr_fail(VMR_ERR_INVALID, "p0 must be finite (got %g)", p0);
    if (!(isfinite(T) && T >= 0))
        return vmr_fail(VMR_ERR_INVALID, "T must be finite and >= 0 (got %g)", T);
    st->p = p;
    st->p0 = p0;
    st->T = T;
    st->beta = p->beta;
    st->ib = 1.0 / p->beta;
    st->sy = vmr_model_yield_stress(p, p0, T);
    double d = p0 - p->p0m;
    st->lneta = d > 0 ? log(p->A) - p->alpha * log(d) : INFINITY;
    double ss = vmr_model_sigma_star(p, p0, T);
    if (ss == 0.0)
        st->mode = MODE_SOLID;
    else if (isinf(ss))
        st->mode = MODE_LIQUID;
    else
        st->mode = MODE_MIX;
    st->lnsstar = log(ss);
    st->tol = 1e-14;
    return VMR_OK;
}

static int state_solver(mstate *st)
{
    if (!st->rs) {
        st->rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        if (!st->rs)
            return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the root solver");
    }
    return VMR_OK;
}

void vmr_mstate_free(mstate *st)
{
    if (st->rs)
        gsl_root_fsolver_free(st->rs);
    if (st->rn)
        gsl_root_fdfsolver_free(st->rn);
    st->rs = NULL;
    st->rn = NULL;
}

static void form_at(const mstate *st, double lns, form_val *fv)
{
    double e = st->p->delta * (lns - st->lnsstar);
    double x = e > 700.0 ? INFINITY : exp(e);
    vmr_mform_eval(st->p->f_form, x, fv);
}

static double logaddexp(double a, double b)
{
    if (a == -INFINITY)
        return b;
    if (b == -INFINITY)
        return a;
    return a > b ? a + log1p(exp(b - a)) : b + log1p(exp(a - b));
}

/* ln(L + S), L + S = sigma^(1/beta) [(1-f) sl^(-1/beta) + f ss^(-1/beta)]:
 * zero on the flow curve, decreasing in u = ln gdot. */
typedef struct ufun {
    const mstate *st;
    double lns;
    const form_val *fv;
    double cL;             /* ln L = cL - u / beta */
    double cS;             /* ln S = cS - ln(ss) / beta */
    double last_u, last_r; /* Brent's root is always its latest evaluation */
} ufun;

static void ufun_init(ufun *w, const mstate *st, double lns, const form_val *fv)
{
    w->st = st;
    w->lns = lns;
    w->fv = fv;
    w->cL = fv->l1f + (lns - st->lneta) * st->ib;
    w->cS = fv->f > 0 ? log(fv->f) + lns * st->ib : -INFINITY;
    w->last_u = w->last_r = NAN;
}

static double u_residual(double u, void *vp)
{
    ufun *w = vp;
    const mstate *st = w->st;
    double lnL = w->cL - u * st->ib;
    double ss = st->sy + st->p->B * exp(st->p->n * u);
    double lnS = w->cS - log(ss) * st->ib;
    w->last_u = u;
    w->last_r = logaddexp(lnL, lnS);
    return w->last_r;
}

static void u_residual_fdf(double u, void *vp, double *f, double *df)
{
    ufun *w = vp;
    const mstate *st = w->st;
    double lnL = w->cL - u * st->ib;
    double ey = st->p->B * exp(st->p->n * u);
    double ss = st->sy + ey;
    double lnS = w->cS - log(ss) * st->ib;
    double r = logaddexp(lnL, lnS);
    double wl = exp(lnL - r), ws = exp(lnS - r);
    w->last_u = u;
    w->last_r = r;
    *f = r;
    *df = -st->ib * (wl + ws * st->p->n * ey / ss);
}

static double u_residual_df(double u, void *vp)
{
    double f, df;
    u_residual_fdf(u, vp, &f, &df);
    return df;
}

/* Newton from a predicted root; 0 when it did not settle inside [lo, hi]. */
static int newton_u(mstate *st, ufun *w, double guess, double lo, double hi, double *root)
{
    if (!st->rn) {
        st->rn = gsl_root_fdfsolver_alloc(gsl_root_fdfsolver_newton);
        if (!st->rn)
            return 0;
    }
    gsl_function_fdf F = {u_residual, u_residual_df, u_residual_fdf, w};
    if (gsl_root_fdfsolver_set(st->rn, &F, guess) != GSL_SUCCESS)
        return 0;
    double x0 = guess;
    for (int it = 0; it < 8; it++) {
        if (gsl_root_fdfsolver_iterate(st->rn) != GSL_SUCCESS)
            return 0;
        double x1 = gsl_root_fdfsolver_root(st->rn);
        if (fabs(w->last_r) <= st->tol && w->last_u == x0) {
            *root = x0;
            return 1;
        }
        if (!(x1 >= lo && x1 <= hi))
            return 0;
        if (fabs(x1 - x0) <= 1e-9 * (1.0 + fabs(x0))) {
            *root = x1;
            return 1;
        }
        x0 = x1;
    }
    return 0;
}

/* d ln gdot / d ln sigma at a solved point (docs/model.md, "slopes"). */
static double point_slope(const mstate *st, const mpoint *pt)
{
    const vmr_model_params *p = st->p;
    if (st->mode == MODE_LIQUID)
        return 1.0;
    if (st->mode == MODE_SOLID || pt->fv.l1f == -INFINITY) {
        if (pt->u == -INFINITY)
            return 0.0;
        double ey = p->B * exp(p->n * pt->u);
        return (st->sy + ey) / (p->n * ey);
    }
    if (pt->fv.f == 0.0)
        return 1.0;
    double u = pt->u;
    double lnL = pt->fv.l1f + (pt->lns - st->lneta - u) * st->ib;
    double ey = p->B * exp(p->n * u);
    double ss = st->sy + ey;
    double lnS = log(pt->fv.f) + (pt->lns - log(ss)) * st->ib;
    double m = lnL > lnS ? lnL : lnS;
    double L = exp(lnL - m), S = exp(lnS - m);
    double norm = L + S;
    L /= norm;
    S /= norm;
    double ms = p->n * ey / ss;
    double D = 1.0 + st->beta * p->delta * (pt->fv.g0 * S - pt->fv.g1 * L);
    double N = L + S * ms;
    if (!(N > 0))
        return D > 0 ? INFINITY : -INFINITY;
    return D / N;
}

/* Solve the constitutive equation for u = ln gdot at ln sigma = lns;
 * u_guess (NaN for none) is a predicted root from a neighbouring point. */
int vmr_mstate_solve_guess(mstate *st, double lns, double u_guess, mpoint *pt)
{
    const vmr_model_params *p = st->p;
    pt->lns = lns;
    double sigma = exp(lns);
    double u_l = lns - st->lneta;
    if (st->mode == MODE_LIQUID) {
        memset(&pt->fv, 0, sizeof pt->fv);
        pt->u = u_l;
        pt->H = 1.0;
        return VMR_OK;
    }
    if (st->mode == MODE_SOLID) {
        memset(&pt->fv, 0, sizeof pt->fv);
        pt->fv.f = 1.0;
        pt->fv.l1f = -INFINITY;
    } else {
        form_at(st, lns, &pt->fv);
    }
    if (pt->fv.f == 0.0) {
        pt->u = u_l;
        pt->H = 1.0;
        return VMR_OK;
    }
    double u_s = sigma > st->sy ? log((sigma - st->sy) / p->B) / p->n : -INFINITY;
    if (pt->fv.l1f == -INFINITY) {
        pt->u = u_s;
        pt->H = point_slope(st, pt);
        return VMR_OK;
    }
    /* Bracket: at u_lo the liquid term alone equals 1; at u_hi both branch
     * stresses exceed sigma (sigma is a weighted power mean of the two). */
    double u_lo = u_l + st->beta * pt->fv.l1f;
    double u_hi = u_s > u_l ? u_s : u_l;
    ufun w;
    ufun_init(&w, st, lns, &pt->fv);
    gsl_function F = {u_residual, &w};
    if (isfinite(u_guess) && u_lo < u_hi) {
        double g = u_guess < u_lo ? u_lo : (u_guess > u_hi ? u_hi : u_guess);
        double root;
        if (newton_u(st, &w, g, u_lo, u_hi, &root)) {
            pt->u = root;
            pt->H = point_slope(st, pt);
            return VMR_OK;
        }
    }
    double r_lo = u_residual(u_lo, &w), r_hi = u_residual(u_hi, &w);
    if (!(r_lo > 0)) {
        pt->u = u_lo;
    } else if (!(r_hi < 0)) {
        pt->u = u_hi;
    } else {
        int rc = state_solver(st);
        if (rc)
            return rc;
        gsl_root_fsolver_set(st->rs, &F, u_lo, u_hi);
        int status = GSL_CONTINUE;
        double root = 0.5 * (u_lo + u_hi);
        for (int it = 0; it < 200 && status == GSL_CONTINUE; it++) {
            if (gsl_root_fsolver_iterate(st->rs) != GSL_SUCCESS)
                break;
            root = gsl_root_fsolver_root(st->rs);
            double lo = gsl_root_fsolver_x_lower(st->rs), hi = gsl_root_fsolver_x_upper(st->rs);
            double res = root == w.last_u ? w.last_r : u_residual(root, &w);
            if (fabs(res) <= st->tol ||
                gsl_root_test_interval(lo, hi, 0.0, 4 * DBL_EPSILON) == GSL_SUCCESS)
                status = GSL_SUCCESS;
        }
        if (status != GSL_SUCCESS)
            return vmr_fail(VMR_ERR_NOCONV,
                            "model: no convergence for gdot at sigma = %g (p0 = %g, T = %g)",
                            sigma, st->p0, st->T);
        pt->u = root;
    }
    pt->H = point_slope(st, pt);
    return VMR_OK;
}

int vmr_mstate_solve(mstate *st, double lns, mpoint *pt)
{
    return vmr_mstate_solve_guess(st, lns, NAN, pt);
}

static void point_out(const mpoint *pt, vmr_model_point *o)
{
    o->sigma = exp(pt->lns);
    o->log_gdot = pt->u;
    o->gdot = exp(pt->u);
    o->eta = o->gdot > 0 ? o->sigma / o->gdot : INFINITY;
    o->f = pt->fv.f;
    o->dlog = pt->H;
}

/* Brent's method on [a, b] until the bracket is narrower than epsabs, for
 * at most maxit iterations and while *err (set by F on a failed evaluation)
 * stays 0. The root is stored whenever [a, b] brackets one. Returns VMR_OK,
 * VMR_ERR_NOTFOUND when [a, b] is no bracket, VMR_ERR_NOCONV otherwise;
 * only an allocation failure sets a detail message: the callers word theirs. */
int vmr_model_brent(gsl_function *F, double a, double b, int maxit, double epsabs,
                       const int *err, double *root)
{
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the root solver");
    int rc = VMR_ERR_NOTFOUND;
    if (gsl_root_fsolver_set(s, F, a, b) == GSL_SUCCESS) {
        int status = GSL_CONTINUE;
        for (int it = 0; it < maxit && status == GSL_CONTINUE && !*err; it++) {
            if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS)
                break;
            status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                            gsl_root_fsolver_x_upper(s), epsabs, 0.0);
        }
        *root = gsl_root_fsolver_root(s);
        rc = *err || status != GSL_SUCCESS ? VMR_ERR_NOCONV : VMR_OK;
    }
    gsl_root_fsolver_free(s);
    return rc;
}

int vmr_model_f(const vmr_model_params *p, double p0, double T, double sigma, double *f,
                double *dfdsigma)
{
    mstate st;
    int rc = vmr_mstate_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (!(sigma >= 0) || !isfinite(sigma))
        return vmr_fail(VMR_ERR_INVALID, "sigma must be finite and >= 0 (got %g)", sigma);
    double fv = 0.0, df = 0.0;
    if (st.mode == MODE_SOLID) {
        fv = sigma > 0 ? 1.0 : 0.0;
    } else if (st.mode == MODE_MIX && sigma > 0) {
        form_val v;
        form_at(&st, log(sigma), &v);
        fv = v.f;
        /* d f / d sigma = delta x F'(x) / sigma */
        double x = exp(p->delta * (log(sigma) - st.lnsstar));
        df = isfinite(x) ? p->delta * x * v.dF / sigma : 0.0;
    }
    if (f)
        *f = fv;
    if (dfdsigma)
        *dfdsigma = df;
    return VMR_OK;
}

double vmr_model_residual(const vmr_model_params *p, double p0, double T, double sigma,
                          double gdot)
{
    mstate st;
    if (vmr_mstate_init(&st, p, p0, T) != VMR_OK || !(sigma > 0) || !(gdot >= 0))
        return NAN;
    double f, lns = log(sigma), u = log(gdot);
    double lnsl = st.lneta + u;
    double lnss = log(st.sy + p->B * pow(gdot, p->n));
    if (st.mode == MODE_LIQUID)
        f = 0.0;
    else if (st.mode == MODE_SOLID)
        f = 1.0;
    else
        vmr_model_f(p, p0, T, sigma, &f, NULL);
    form_val v;
    if (st.mode == MODE_MIX)
        form_at(&st, lns, &v);
    else
        v.l1f = f == 1.0 ? -INFINITY : 0.0;
    double lnL = v.l1f + (lns - lnsl) * st.ib;
    double lnS = f > 0 ? log(f) + (lns - lnss) * st.ib : -INFINITY;
    /* g / sigma = (L + S)^(-beta) */
    return expm1(-st.beta * logaddexp(lnL, lnS));
}

double vmr_model_dst_condition(const vmr_model_params *p, double p0, double T, double sigma,
                               double gdot)
{
    double f = 0.0, df = 0.0;
    if (vmr_model_f(p, p0, T, sigma, &f, &df) != VMR_OK)
        return NAN;
    double ib = 1.0 / p->beta;
    double sl = vmr_model_sigma_liquid(p, p0, gdot);
    double ss = vmr_model_sigma_solid(p, p0, T, gdot);
    return ib * pow(sigma, -ib - 1.0) + df * (pow(ss, -ib) - pow(sl, -ib));
}

int vmr_model_gdot(const vmr_model_params *p, double p0, double T, double sigma,
                   vmr_model_point *out)
{
    return vmr_model_flowcurve_stress(p, p0, T, &sigma, 1, out);
}

int vmr_model_flowcurve_stress(const vmr_model_params *p, double p0, double T,
                               const double *sigma, size_t n, vmr_model_point *out)
{
    mstate st;
    int rc = vmr_mstate_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (n > 0 && (!sigma || !out))
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_stress: NULL array");
    vmr_gsl_quiet_begin();
    for (size_t i = 0; i < n && rc == VMR_OK; i++) {
        if (!(sigma[i] > 0) || !isfinite(sigma[i])) {
            rc = vmr_fail(VMR_ERR_INVALID, "sigma[%zu] must be finite and > 0 (got %g)", i,
                          sigma[i]);
            break;
        }
        mpoint pt;
        rc = vmr_mstate_solve(&st, log(sigma[i]), &pt);
        if (rc == VMR_OK)
            point_out(&pt, &out[i]);
    }
    vmr_gsl_quiet_end();
    vmr_mstate_free(&st);
    return rc;
}
