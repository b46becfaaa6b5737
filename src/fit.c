/* Fits of the model constants to simulation data (docs/model.md, "Fits").
 *
 * Nonlinear fits use gsl_multifit_nlinear (trust region, Levenberg-Marquardt)
 * and linear ones gsl_fit_*. Standard errors come from the covariance
 * (J^T W J)^-1, scaled by chi2/dof when the data carry no errors and by
 * max(1, chi2/dof) when they do, so that underestimated data errors do not
 * give overconfident parameters.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "gsl_quiet.h"
#include "internal.h"

/* Weights 1/err^2; no errors (NULL, or all zero/NaN) means unit weights. */
static int make_weights(const double *err, const double *scale, size_t n, double *w,
                        int *weighted, const char *what)
{
    *weighted = 0;
    if (err) {
        for (size_t i = 0; i < n; i++)
            if (isfinite(err[i]) && err[i] != 0.0)
                *weighted = 1;
    }
    for (size_t i = 0; i < n; i++) {
        if (!*weighted) {
            w[i] = 1.0;
            continue;
        }
        double e = err[i];
        if (scale)
            e /= fabs(scale[i]);
        if (!(isfinite(e) && e > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: error of point %zu must be > 0 (got %g)", what,
                            i, err[i]);
        w[i] = 1.0 / (e * e);
    }
    return VMR_OK;
}

/* The weights of make_weights followed by extra scratch arrays of n doubles,
 * in one allocation that the caller frees (*buf is NULL on failure). */
static int alloc_weights(const char *what, const double *err, const double *scale, size_t n,
                         size_t extra, double **buf, int *weighted)
{
    *buf = malloc((1 + extra) * n * sizeof **buf);
    if (!*buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    int rc = make_weights(err, scale, n, *buf, weighted, what);
    if (rc) {
        free(*buf);
        *buf = NULL;
    }
    return rc;
}

static double cov_scale(int weighted, double chi2, int dof)
{
    if (dof <= 0)
        return weighted ? 1.0 : NAN;
    double r = chi2 / dof;
    if (weighted)
        return r > 1.0 ? r : 1.0;
    return r;
}

static int check_array(const double *a, size_t n, const char *what, const char *name)
{
    if (!a)
        return vmr_fail(VMR_ERR_INVALID, "%s: %s is NULL", what, name);
    for (size_t i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return vmr_fail(VMR_ERR_INVALID, "%s: %s[%zu] is not finite", what, name, i);
    return VMR_OK;
}

static void result_init(vmr_fit_result *r, int npar)
{
    memset(r, 0, sizeof *r);
    r->npar = npar;
    for (int i = 0; i < VMR_FIT_MAX_PAR; i++)
        r->par[i] = r->err[i] = NAN;
}

/* An input array of a fit, with its name for the messages. */
typedef struct fit_input {
    const double *a;
    const char *name;
} fit_input;

/* What every fit does first: clear out for npar parameters, check that each
 * input is a finite array and, when nmin > 0, that there are nmin points. */
static int fit_begin(const char *what, vmr_fit_result *out, int npar, const fit_input *in,
                     size_t nin, size_t n, size_t nmin)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, npar);
    for (size_t k = 0; k < nin; k++) {
        int rc = check_array(in[k].a, n, what, in[k].name);
        if (rc)
            return rc;
    }
    if (n < nmin)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least %zu points (got %zu)", what, nmin,
                        n);
    return VMR_OK;
}

/* Store the errors and statistics of a solution (the caller sets out->par).
 * cov is the unscaled (J^T W J)^-1 of the np fitted parameters, row-major.
 * Reported parameter a is fitted parameter idx[a] times the factor jac[a],
 * so its covariance follows to first order; idx[a] < 0 marks a parameter
 * held fixed. idx or jac NULL: the identity. */
static void result_store(vmr_fit_result *out, const double *cov, size_t np, const int *idx,
                         const double *jac, double chi2, size_t n, int weighted)
{
    int dof = (int)n - (int)np;
    double sc = cov_scale(weighted, chi2, dof);
    for (int a = 0; a < out->npar; a++) {
        int ia = idx ? idx[a] : a;
        out->fixed[a] = ia < 0;
        for (int b = 0; b < out->npar; b++) {
            int ib = idx ? idx[b] : b;
            double ja = jac ? jac[a] : 1.0, jb = jac ? jac[b] : 1.0;
            out->cov[a][b] =
                ia < 0 || ib < 0 ? 0.0 : cov[(size_t)ia * np + (size_t)ib] * sc * ja * jb;
        }
        out->err[a] = sqrt(out->cov[a][a]);
    }
    out->chi2 = chi2;
    out->dof = dof;
    out->npoints = (int)n;
    out->weighted = weighted;
}

/* Weighted least squares of y = c0 + c1 x; returns chi2 (covariance unused). */
static double wline(const double *x, const double *y, const double *w, size_t n, double *c0,
                    double *c1)
{
    double c00, c01, c11, chi2;
    gsl_fit_wlinear(x, 1, w, 1, y, 1, n, c0, c1, &c00, &c01, &c11, &chi2);
    return chi2;
}

/* ------------------------------------------------------------------ */
/* Nonlinear least squares driver                                      */
/* ------------------------------------------------------------------ */

typedef int (*nls_f)(const gsl_vector *x, void *data, gsl_vector *f);
typedef int (*nls_df)(const gsl_vector *x, void *data, gsl_matrix *J);

/* Minimise |f(x)|^2 from x (updated in place); cov receives the unscaled
 * (J^T J)^-1 (p x p, row-major). The residuals already carry the weights. */
static int nls_solve(nls_f f, nls_df df, void *data, size_t n, size_t p, double *x, double *cov,
                   double *chi2, const char *what)
{
    if (n < p)
        return vmr_fail(VMR_ERR_INVALID, "%s: %zu points for %zu parameters", what, n, p);
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, p);
    gsl_matrix *C = gsl_matrix_alloc(p, p);
    if (!w || !C) {
        if (w)
            gsl_multifit_nlinear_free(w);
        if (C)
            gsl_matrix_free(C);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    }
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = f;
    fdf.df = df; /* NULL: forward finite differences */
    fdf.n = n;
    fdf.p = p;
    fdf.params = data;
    gsl_vector_view xv = gsl_vector_view_array(x, p);
    int rc = VMR_OK;
    int st = gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
    int info = 0;
    if (st == GSL_SUCCESS)
        st = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
    if (st != GSL_SUCCESS && st != GSL_ENOPROG) {
        rc = vmr_fail(VMR_ERR_NOCONV, "%s: least squares did not converge (%s)", what,
                      gsl_strerror(st));
    } else {
        gsl_vector *res = gsl_multifit_nlinear_residual(w);
        gsl_vector *pos = gsl_multifit_nlinear_position(w);
        double c2;
        gsl_blas_ddot(res, res, &c2);
        *chi2 = c2;
        for (size_t i = 0; i < p; i++)
            x[i] = gsl_vector_get(pos, i);
        gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, C);
        for (size_t i = 0; i < p; i++)
            for (size_t j = 0; j < p; j++)
                cov[i * p + j] = gsl_matrix_get(C, i, j);
        if (!isfinite(c2))
            rc = vmr_fail(VMR_ERR_NOCONV, "%s: the fit produced non-finite residuals", what);
    }
    gsl_matrix_free(C);
    gsl_multifit_nlinear_free(w);
    return rc;
}

/* nls_solve with GSL's abort handler off, allocations included. */
static int nls_run(nls_f f, nls_df df, void *data, size_t n, size_t p, double *x, double *cov,
                   double *chi2, const char *what)
{
    vmr_gsl_quiet_begin();
    int rc = nls_solve(f, df, data, n, p, x, cov, chi2, what);
    vmr_gsl_quiet_end();
    return rc;
}

/* ------------------------------------------------------------------ */
/* Three-parameter models y(x), linear in two parameters for fixed t   */
/* ------------------------------------------------------------------ */

/* Data of a weighted fit of y(x). */
typedef struct xy_data {
    const double *x, *y, *w;
    size_t n;
} xy_data;

/* y = c0 + c1 basis(x; t) for fixed t; accept tells usable coefficients and
 * start maps (c0, c1, t) to the model's own parameters. */
typedef struct xy_model {
    double (*basis)(double x, double t);
    int (*accept)(double c0, double c1);
    void (*start)(double c0, double c1, double t, double *par);
    nls_f f;
    nls_df df;
} xy_model;

/* Start from the weighted straight line of least chi2 over the trial values
 * t[0..nt-1] (par keeps its defaults when no line is accepted), then minimise.
 * X is scratch of n doubles; cov and chi2 as for nls_run; *kbest receives the
 * index of the least-chi2 trial value of any line, accepted or not (-1: none). */
static int fit_xy_model(const xy_model *m, const double *x, const double *y, const double *w,
                        size_t n, const double *t, int nt, double *X, double *par, double *cov,
                        double *chi2, int *kbest, const char *what)
{
    double best = INFINITY, best_any = INFINITY;
    *kbest = -1;
    for (int k = 0; k < nt; k++) {
        for (size_t i = 0; i < n; i++)
            X[i] = m->basis(x[i], t[k]);
        double c0, c1, c2 = wline(X, y, w, n, &c0, &c1);
        if (isfinite(c2) && c2 < best_any) {
            best_any = c2;
            *kbest = k;
        }
        if (isfinite(c2) && c2 < best && m->accept(c0, c1)) {
            best = c2;
            m->start(c0, c1, t[k], par);
        }
    }
    xy_data d = {x, y, w, n};
    return nls_run(m->f, m->df, &d, n, 3, par, cov, chi2, what);
}

/* ------------------------------------------------------------------ */
/* Herschel-Bulkley                                                    */
/* ------------------------------------------------------------------ */

static int hb_f(const gsl_vector *x, void *vp, gsl_vector *f)
{
    const xy_data *d = vp;
    double sy = gsl_vector_get(x, 0), B = gsl_vector_get(x, 1), nn = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, sqrt(d->w[i]) * (sy + B * pow(d->x[i], nn) - d->y[i]));
    return GSL_SUCCESS;
}

static int hb_df(const gsl_vector *x, void *vp, gsl_matrix *J)
{
    const xy_data *d = vp;
    double B = gsl_vector_get(x, 1), nn = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++) {
        double sw = sqrt(d->w[i]), gn = pow(d->x[i], nn);
        gsl_matrix_set(J, i, 0, sw);
        gsl_matrix_set(J, i, 1, sw * gn);
        gsl_matrix_set(J, i, 2, sw * B * gn * log(d->x[i]));
    }
    return GSL_SUCCESS;
}

static double hb_basis(double g, double n)
{
    return pow(g, n);
}

/* A start line must have B > 0 (a shear-thinning solid branch). */
static int hb_accept(double sigma_y, double B)
{
    return B > 0;
}

static void hb_start(double sigma_y, double B, double n, double *par)
{
    par[0] = sigma_y;
    par[1] = B;
    par[2] = n;
}

static const xy_model hb_model = {hb_basis, hb_accept, hb_start, hb_f, hb_df};

int vmr_fit_herschel_bulkley(const double *gdot, const double *sigma, const double *err,
                             size_t n, vmr_fit_result *out)
{
    const char *what = "Herschel-Bulkley fit";
    const fit_input in[] = {{gdot, "gdot"}, {sigma, "sigma"}};
    int rc = fit_begin(what, out, 3, in, 2, n, 4);
    if (rc)
        return rc;
    for (size_t i = 0; i < n; i++)
        if (!(gdot[i] > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: gdot[%zu] must be > 0 (got %g)", what, i,
                            gdot[i]);
    double *w;
    int weighted;
    rc = alloc_weights(what, err, NULL, n, 1, &w, &weighted);
    if (rc)
        return rc;
    /* Start: for fixed n the model is linear in (sigma_y, B); scan n. */
    double tn[60], x[3] = {0, 1, 0.5}, cov[9], chi2 = NAN;
    for (int k = 0; k < 60; k++)
        tn[k] = 0.025 * (k + 1);
    int kbest;
    rc = fit_xy_model(&hb_model, gdot, sigma, w, n, tn, 60, w + n, x, cov, &chi2, &kbest, what);
    if (rc == VMR_ERR_NOCONV) {
        /* the usual cause: the least chi2 lies at n -> 0 (sigma_y -> -inf, B -> inf: a
         * logarithmic rise, no yield stress), which the profile over the trial n shows */
        if (kbest == 0)
            rc = vmr_fail(VMR_ERR_NOCONV,
                          "%s: no Herschel-Bulkley minimum: the best fit runs to n -> 0 with sigma_y "
                          "-> -infinity (the %zu points rise like log(gdot)); use points of the solid "
                          "branch over a wider range of rates",
                          what, n);
    }
    free(w);
    if (rc)
        return rc;
    memcpy(out->par, x, sizeof x);
    result_store(out, cov, 3, NULL, NULL, chi2, n, weighted);
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Linear fits                                                         */
/* ------------------------------------------------------------------ */

int vmr_fit_line(const double *x, const double *y, const double *err, size_t n,
                 vmr_fit_result *out)
{
    const char *what = "line fit";
    const fit_input in[] = {{x, "x"}, {y, "y"}};
    int rc = fit_begin(what, out, 2, in, 2, n, 3);
    if (rc)
        return rc;
    double *w;
    int weighted;
    rc = alloc_weights(what, err, NULL, n, 0, &w, &weighted);
    if (rc)
        return rc;
    double c0, c1, cov[4], chi2;
    vmr_gsl_quiet_begin();
    int st = gsl_fit_wlinear(x, 1, w, 1, y, 1, n, &c0, &c1, &cov[0], &cov[1], &cov[3], &chi2);
    vmr_gsl_quiet_end();
    free(w);
    if (st != GSL_SUCCESS || !isfinite(c1))
        return vmr_fail(VMR_ERR_INVALID, "%s: degenerate data (all x equal?)", what);
    cov[2] = cov[1];
    out->par[VMR_LINE_INTERCEPT] = c0;
    out->par[VMR_LINE_SLOPE] = c1;
    result_store(out, cov, 2, NULL, NULL, chi2, n, weighted);
    return VMR_OK;
}

int vmr_fit_yield_line(const double *p0, const double *sigma_y, const double *err, size_t n,
                       double fix_C, vmr_fit_result *out)
{
    const char *what = "yield-stress line fit";
    const fit_input in[] = {{p0, "p0"}, {sigma_y, "sigma_y"}};
    int rc = fit_begin(what, out, 2, in, 2, n, 0);
    if (rc)
        return rc;
    if (isfinite(fix_C)) {
        /* p0* = p0 + sigma_y / C at every point: a weighted mean (gsl_fit_wmul on x = 1). */
        if (!(fix_C > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: fixed C must be > 0 (got %g)", what, fix_C);
        if (n < 2)
            return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
        double *w;
        int weighted;
        rc = alloc_weights(what, err, NULL, n, 2, &w, &weighted);
        if (rc)
            return rc;
        double *one = w + n, *y = w + 2 * n;
        for (size_t i = 0; i < n; i++) {
            one[i] = 1.0;
            y[i] = p0[i] + sigma_y[i] / fix_C;
            w[i] *= fix_C * fix_C; /* error of y is err / C */
        }
        double c1, c11, chi2;
        gsl_fit_wmul(one, 1, w, 1, y, 1, n, &c1, &c11, &chi2);
        free(w);
        static const int idx[2] = {-1, 0}; /* C fixed, p0* fitted */
        out->par[VMR_YIELD_C] = fix_C;
        out->par[VMR_YIELD_PSTAR] = c1;
        result_store(out, &c11, 1, idx, NULL, chi2, n, weighted);
        return VMR_OK;
    }
    vmr_fit_result line;
    rc = vmr_fit_line(p0, sigma_y, err, n, &line);
    if (rc)
        return vmr_fail(rc, "%s: %s", what, vmr_error_detail());
    double c0 = line.par[0], c1 = line.par[1];
    if (!(c1 < 0))
        return vmr_fail(VMR_ERR_INVALID,
                        "%s: sigma_y does not decrease with p0 (slope %g), no p0* exists", what,
                        c1);
    /* sigma_y = c0 + c1 p0 with C = -c1, p0* = -c0 / c1; first-order propagation. */
    double C = -c1, ps = -c0 / c1;
    double g0[2] = {0.0, -1.0};           /* dC/d(c0, c1) */
    double g1[2] = {-1.0 / c1, c0 / (c1 * c1)}; /* dp0*/
    double V[2][2] = {{line.cov[0][0], line.cov[0][1]}, {line.cov[1][0], line.cov[1][1]}};
    double *g[2] = {g0, g1};
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            double s = 0;
            for (int i = 0; i < 2; i++)
                for (int j = 0; j < 2; j++)
                    s += g[a][i] * V[i][j] * g[b][j];
            out->cov[a][b] = s;
        }
    out->par[VMR_YIELD_C] = C;
    out->par[VMR_YIELD_PSTAR] = ps;
    out->err[0] = sqrt(out->cov[0][0]);
    out->err[1] = sqrt(out->cov[1][1]);
    out->chi2 = line.chi2;
    out->dof = line.dof;
    out->npoints = line.npoints;
    out->weighted = line.weighted;
    return VMR_OK;
}

int vmr_fit_kappa(const double *p0, const double *T, const double *sigma_star,
                  const double *err, size_t n, double p0m, vmr_fit_result *out)
{
    const char *what = "kappa fit";
    const fit_input in[] = {{p0, "p0"}, {T, "T"}, {sigma_star, "sigma_star"}};
    int rc = fit_begin(what, out, 1, in, 3, n, 0);
    if (rc)
        return rc;
    if (!isfinite(p0m))
        return vmr_fail(VMR_ERR_INVALID, "%s: p0m must be finite", what);
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
    double *w;
    int weighted;
    rc = alloc_weights(what, err, NULL, n, 1, &w, &weighted);
    if (rc)
        return rc;
    double *X = w + n;
    for (size_t i = 0; i < n && rc == VMR_OK; i++) {
        if (!(p0[i] > p0m) || !(T[i] > 0))
            rc = vmr_fail(VMR_ERR_INVALID, "%s: point %zu needs p0 > p0m and T > 0 (p0 = %g, T = %g)",
                          what, i, p0[i], T[i]);
        else
            X[i] = pow(T[i] * (p0[i] - p0m), 1.5);
    }
    if (rc == VMR_OK) {
        double c1, c11, chi2;
        gsl_fit_wmul(X, 1, w, 1, sigma_star, 1, n, &c1, &c11, &chi2);
        out->par[0] = c1;
        result_store(out, &c11, 1, NULL, NULL, chi2, n, weighted);
    }
    free(w);
    return rc;
}

/* ------------------------------------------------------------------ */
/* p0*(T)                                                              */
/* ------------------------------------------------------------------ */

/* Parameters (c, a, ln b): b spans decades and is only positive. */
static int ps_f(const gsl_vector *x, void *vp, gsl_vector *f)
{
    const xy_data *d = vp;
    double c = gsl_vector_get(x, 0), a = gsl_vector_get(x, 1), b = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, sqrt(d->w[i]) * (c * (1.0 - a * log1p(b * d->x[i])) - d->y[i]));
    return GSL_SUCCESS;
}

static int ps_df(const gsl_vector *x, void *vp, gsl_matrix *J)
{
    const xy_data *d = vp;
    double c = gsl_vector_get(x, 0), a = gsl_vector_get(x, 1), b = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++) {
        double sw = sqrt(d->w[i]), L = log1p(b * d->x[i]), bt = b * d->x[i];
        gsl_matrix_set(J, i, 0, sw * (1.0 - a * L));
        gsl_matrix_set(J, i, 1, -sw * c * L);
        gsl_matrix_set(J, i, 2, -sw * c * a * bt / (1.0 + bt));
    }
    return GSL_SUCCESS;
}

static double ps_basis(double T, double lnb)
{
    return log1p(exp(lnb) * T);
}

/* c0 = c = 0 would leave a = -c1 / c0 undefined. */
static int ps_accept(double c0, double c1)
{
    return c0 != 0;
}

/* p0* = c0 + c1 ln(1 + b T) = c [1 - a ln(1 + b T)] */
static void ps_start(double c0, double c1, double lnb, double *par)
{
    par[0] = c0;
    par[1] = -c1 / c0;
    par[2] = lnb;
}

static const xy_model ps_model = {ps_basis, ps_accept, ps_start, ps_f, ps_df};

int vmr_fit_pstar_T(const double *T, const double *pstar, const double *err, size_t n,
                    vmr_fit_result *out)
{
    const char *what = "p0*(T) fit";
    const fit_input in[] = {{T, "T"}, {pstar, "pstar"}};
    int rc = fit_begin(what, out, 3, in, 2, n, 0);
    if (rc)
        return rc;
    if (n < 4)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 4 temperatures (got %zu)", what, n);
    /* T = 0 is a valid point (p0*(0) = c); the scan of b needs the positive ones */
    double tmin = INFINITY, tmax = 0;
    size_t npos = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(T[i] >= 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: T[%zu] must be >= 0 (got %g)", what, i, T[i]);
        if (T[i] == 0)
            continue;
        npos++;
        if (T[i] < tmin)
            tmin = T[i];
        if (T[i] > tmax)
            tmax = T[i];
    }
    if (npos < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 temperatures above 0 (got %zu)", what,
                        npos);
    double *w;
    int weighted;
    rc = alloc_weights(what, err, NULL, n, 1, &w, &weighted);
    if (rc)
        return rc;
    /* Start: for fixed b the model is linear in ln(1 + b T); scan ln b. */
    double tb[121], x[3] = {pstar[0], 0.0, -log(tmax)}, cov[9], chi2 = NAN;
    double lb0 = -log(tmax) - 4.6, lb1 = -log(tmin) + 4.6;
    for (int k = 0; k <= 120; k++)
        tb[k] = lb0 + (lb1 - lb0) * k / 120.0;
    int kbest;
    rc = fit_xy_model(&ps_model, T, pstar, w, n, tb, 121, w + n, x, cov, &chi2, &kbest, what);
    free(w);
    if (rc)
        return rc;
    double b = exp(x[2]);
    const double jac[3] = {1.0, 1.0, b}; /* d(c, a, b) / d(c, a, ln b) */
    out->par[VMR_PSTART_C] = x[0];
    out->par[VMR_PSTART_A] = x[1];
    out->par[VMR_PSTART_B] = b;
    result_store(out, cov, 3, NULL, jac, chi2, n, weighted);
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Power laws in the distance from p0m: liquid viscosity, tau(p0)     */
/* ------------------------------------------------------------------ */

/* ln y = ln K - alpha ln(p0 - p0m); free parameters among (ln K, alpha, q)
 * with p0m = p0_min - exp(q), which keeps every point above p0m. */
typedef struct pl_data {
    const double *x, *ly, *w;
    size_t n;
    double xmin;
    int free_alpha, free_x0;
    double alpha, x0; /* values when fixed */
} pl_data;

static void pl_unpack(const pl_data *d, const gsl_vector *v, double *lnK, double *alpha,
                      double *x0, double *eq)
{
    size_t k = 0;
    *lnK = gsl_vector_get(v, k++);
    *alpha = d->free_alpha ? gsl_vector_get(v, k++) : d->alpha;
    if (d->free_x0) {
        *eq = exp(gsl_vector_get(v, k++));
        *x0 = d->xmin - *eq;
    } else {
        *eq = 0;
        *x0 = d->x0;
    }
}

static int pl_f(const gsl_vector *v, void *vp, gsl_vector *f)
{
    const pl_data *d = vp;
    double lnK, alpha, x0, eq;
    pl_unpack(d, v, &lnK, &alpha, &x0, &eq);
    for (size_t i = 0; i < d->n; i++) {
        double dist = d->x[i] - x0;
        double m = dist > 0 ? lnK - alpha * log(dist) : INFINITY;
        gsl_vector_set(f, i, sqrt(d->w[i]) * (m - d->ly[i]));
    }
    return GSL_SUCCESS;
}

static int pl_df(const gsl_vector *v, void *vp, gsl_matrix *J)
{
    const pl_data *d = vp;
    double lnK, alpha, x0, eq;
    pl_unpack(d, v, &lnK, &alpha, &x0, &eq);
    for (size_t i = 0; i < d->n; i++) {
        double sw = sqrt(d->w[i]), dist = d->x[i] - x0;
        size_t k = 0;
        gsl_matrix_set(J, i, k++, sw);
        if (d->free_alpha)
            gsl_matrix_set(J, i, k++, -sw * log(dist));
        if (d->free_x0)
            gsl_matrix_set(J, i, k++, -sw * alpha * eq / dist); /* d/dq of -alpha ln(x - xmin + e^q) */
    }
    return GSL_SUCCESS;
}

/* Fit of ln y = ln K - alpha ln(x - x0) with the weights w; xl is scratch of
 * n doubles. */
static int fit_powerlaw(const double *x, const double *ly, const double *w, int weighted,
                        size_t n, double fix_alpha, double fix_x0, double *xl, const char *what,
                        vmr_fit_result *out)
{
    pl_data d = {.x = x,
                 .ly = ly,
                 .w = w,
                 .n = n,
                 .xmin = INFINITY,
                 .free_alpha = !isfinite(fix_alpha),
                 .free_x0 = !isfinite(fix_x0),
                 .alpha = fix_alpha,
                 .x0 = fix_x0};
    size_t distinct = 0;
    for (size_t i = 0; i < n; i++) {
        int seen = 0;
        for (size_t j = 0; j < i; j++)
            seen |= x[j] == x[i];
        distinct += !seen;
        if (x[i] < d.xmin)
            d.xmin = x[i];
    }
    size_t np = 1 + (size_t)d.free_alpha + (size_t)d.free_x0;
    if (distinct < np)
        return vmr_fail(VMR_ERR_INVALID,
                        "%s: %zu distinct p0 values cannot fix %zu parameters (fix alpha or p0m?)",
                        what, distinct, np);
    if (!d.free_x0 && !(d.xmin > fix_x0))
        return vmr_fail(VMR_ERR_INVALID, "%s: every p0 must exceed the fixed p0m = %g", what,
                        fix_x0);
    /* Start: for a fixed p0m, ln y is linear in ln(p0 - p0m); scan p0m. */
    double best = INFINITY, v0[3] = {0, 0, 0};
    int K = d.free_x0 ? 80 : 0;
    for (int k = 0; k <= K; k++) {
        double eq = d.free_x0 ? exp(log(1e-5) + (log(2.0) - log(1e-5)) * k / 80.0) : 0.0;
        double x0 = d.free_x0 ? d.xmin - eq : fix_x0;
        for (size_t i = 0; i < n; i++)
            xl[i] = log(x[i] - x0);
        double lnK, alpha, chi2 = 0.0;
        if (d.free_alpha) {
            double c0, c1;
            chi2 = wline(xl, ly, w, n, &c0, &c1);
            lnK = c0;
            alpha = -c1;
        } else {
            double sw = 0, s = 0;
            for (size_t i = 0; i < n; i++) {
                sw += w[i];
                s += w[i] * (ly[i] + fix_alpha * xl[i]);
            }
            lnK = s / sw;
            alpha = fix_alpha;
            for (size_t i = 0; i < n; i++) {
                double r = lnK - alpha * xl[i] - ly[i];
                chi2 += w[i] * r * r;
            }
        }
        if (isfinite(chi2) && chi2 < best) {
            best = chi2;
            size_t j = 0;
            v0[j++] = lnK;
            if (d.free_alpha)
                v0[j++] = alpha;
            if (d.free_x0)
                v0[j++] = log(eq);
        }
    }
    double cov[9], chi2 = NAN;
    int rc = VMR_OK;
    if (np == 1) {
        /* alpha and p0m fixed: ln K is a weighted mean, the problem is
         * linear and the scan above gave its exact solution; an iterative
         * solver started at the optimum may never meet its step tests */
        double sw = 0;
        for (size_t i = 0; i < n; i++)
            sw += w[i];
        cov[0] = 1.0 / sw;
        chi2 = best;
    } else {
        rc = nls_run(pl_f, pl_df, &d, n, np, v0, cov, &chi2, what);
    }
    if (rc)
        return rc;
    gsl_vector_view vv = gsl_vector_view_array(v0, np);
    double lnK, alpha, x0, eq;
    pl_unpack(&d, &vv.vector, &lnK, &alpha, &x0, &eq);
    /* Map (ln K, alpha, q) to (K, alpha, p0m): jacobian diag(K, 1, -e^q). */
    double K0 = exp(lnK);
    const int idx[3] = {0, d.free_alpha ? 1 : -1, d.free_x0 ? 1 + d.free_alpha : -1};
    const double jac[3] = {K0, 1.0, -eq};
    out->par[0] = K0;
    out->par[1] = alpha;
    out->par[2] = x0;
    result_store(out, cov, np, idx, jac, chi2, n, weighted);
    return VMR_OK;
}

/* Power law in p0 of y = num / den (den NULL: y = num), fitted in ln y; the
 * errors err are those of num, relative errors of ln y. */
static int fit_log_powerlaw(const double *p0, const double *num, const double *den,
                            const double *err, size_t n, double fix_alpha, double fix_p0m,
                            const char *what, vmr_fit_result *out)
{
    double *w;
    int weighted;
    int rc = alloc_weights(what, err, num, n, 2, &w, &weighted);
    if (rc)
        return rc;
    double *ly = w + n;
    for (size_t i = 0; i < n; i++)
        ly[i] = den ? log(num[i] / den[i]) : log(num[i]);
    rc = fit_powerlaw(p0, ly, w, weighted, n, fix_alpha, fix_p0m, w + 2 * n, what, out);
    free(w);
    return rc;
}

int vmr_fit_liquid(const double *p0, const double *gdot, const double *sigma,
                   const double *err, size_t n, double fix_alpha, double fix_p0m,
                   vmr_fit_result *out)
{
    const char *what = "liquid-branch fit";
    const fit_input in[] = {{p0, "p0"}, {gdot, "gdot"}, {sigma, "sigma"}};
    int rc = fit_begin(what, out, 3, in, 3, n, 2);
    for (size_t i = 0; i < n && rc == VMR_OK; i++)
        if (!(gdot[i] > 0 && sigma[i] > 0))
            rc = vmr_fail(VMR_ERR_INVALID, "%s: point %zu needs gdot > 0 and sigma > 0", what, i);
    if (rc)
        return rc;
    return fit_log_powerlaw(p0, sigma, gdot, err, n, fix_alpha, fix_p0m, what, out);
}

int vmr_fit_tau(const double *p0, const double *tau, const double *err, size_t n,
                double fix_alpha, double fix_p0m, vmr_fit_result *out)
{
    const char *what = "tau(p0) fit";
    const fit_input in[] = {{p0, "p0"}, {tau, "tau"}};
    int rc = fit_begin(what, out, 3, in, 2, n, 2);
    for (size_t i = 0; i < n && rc == VMR_OK; i++)
        if (!(tau[i] > 0))
            rc = vmr_fail(VMR_ERR_INVALID, "%s: tau[%zu] must be > 0 (got %g)", what, i, tau[i]);
    if (rc)
        return rc;
    return fit_log_powerlaw(p0, tau, NULL, err, n, fix_alpha, fix_p0m, what, out);
}

int vmr_fit_jump_rate(const double *gdot, const double *sigma, size_t n, double *gdot_c,
                      double *jump)
{
    const char *what = "jump rate";
    int rc = check_array(gdot, n, what, "gdot");
    if (rc == VMR_OK)
        rc = check_array(sigma, n, what, "sigma");
    if (rc)
        return rc;
    if (!gdot_c)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points", what);
    /* several seeds give several points at one rate: their mean stress stands
     * for the rate */
    double best = -INFINITY, gp = 0, sp = 0, g0 = 0, g1 = 0, s0 = 0, s1 = 0;
    size_t nrates = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        double sum = 0;
        for (; j < n && gdot[j] == gdot[i]; j++) {
            if (!(gdot[j] > 0 && sigma[j] > 0))
                return vmr_fail(VMR_ERR_INVALID, "%s: needs positive rates and stresses (point %zu)",
                                what, j);
            sum += sigma[j];
        }
        if (j < n && !(gdot[j] > gdot[i]))
            return vmr_fail(VMR_ERR_INVALID, "%s: needs non-decreasing rates (point %zu)", what, j);
        double g = gdot[i], sg = sum / (double)(j - i);
        if (nrates > 0) {
            double rise = log(sg / g) - log(sp / gp);
            if (rise > best) {
                best = rise;
                g0 = gp;
                g1 = g;
                s0 = sp;
                s1 = sg;
            }
        }
        gp = g;
        sp = sg;
        nrates++;
        i = j;
    }
    if (nrates < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 different rates", what);
    *gdot_c = sqrt(g0 * g1);
    if (jump)
        *jump = s1 - s0;
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Classification of a measured flow curve                            */
/* ------------------------------------------------------------------ */

void vmr_fit_class_opts_default(vmr_fit_class_opts *o)
{
    o->dst_slope = 2.0;
    o->newtonian_tol = 0.2;
}

static int class_of(double G, const vmr_fit_class_opts *o)
{
    if (G >= o->dst_slope)
        return VMR_MODEL_DST;
    if (G > 1.0 + o->newtonian_tol)
        return VMR_MODEL_CST;
    return VMR_MODEL_NEWTONIAN;
}

/* G from the local slope s of the response against the control in log-log:
 * s itself under rate control, 1/s under stress control (infinite when the
 * rate does not grow with the stress). */
static double slope_to_G(double s, int stress_control)
{
    if (!stress_control)
        return s;
    return s > 0 ? 1.0 / s : INFINITY;
}

int vmr_fit_classify(const double *x, const double *y, const double *err, size_t n, int stress_control,
                     const vmr_fit_class_opts *opts, vmr_fit_class *out)
{
    const char *what = "classification";
    int rc = check_array(x, n, what, "x");
    if (rc == VMR_OK)
        rc = check_array(y, n, what, "y");
    if (rc)
        return rc;
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    vmr_fit_class_opts def;
    vmr_fit_class_opts_default(&def);
    const vmr_fit_class_opts *o = opts ? opts : &def;
    if (!(o->dst_slope > 1.0 + o->newtonian_tol) || !(o->newtonian_tol >= 0) || !isfinite(o->dst_slope))
        return vmr_fail(VMR_ERR_INVALID, "%s: needs newtonian_tol >= 0 and dst_slope > 1 + newtonian_tol", what);
    memset(out, 0, sizeof *out);
    out->G_max = -INFINITY;
    out->G_lo = out->G_hi = NAN;
    double xp = 0, lyp = 0, rep = 0; /* previous point: x, ln of mean y, relative error */
    size_t np = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        double sum = 0, sum2 = 0, e2 = 0;
        int have_err = err != NULL;
        for (; j < n && x[j] == x[i]; j++) {
            if (!(x[j] > 0 && y[j] > 0))
                return vmr_fail(VMR_ERR_INVALID, "%s: needs positive values (point %zu)", what, j);
            sum += y[j];
            sum2 += y[j] * y[j];
            if (err && isfinite(err[j]) && err[j] >= 0)
                e2 += err[j] * err[j];
            else
                have_err = 0;
        }
        if (j < n && !(x[j] > x[i]))
            return vmr_fail(VMR_ERR_INVALID, "%s: needs non-decreasing control values (point %zu)", what, j);
        double k = (double)(j - i), mean = sum / k;
        double se = have_err ? sqrt(e2) / k : NAN;
        if (j - i > 1) { /* spread of the seeds */
            double var = (sum2 - k * mean * mean) / (k - 1.0);
            double sd = sqrt(var > 0 ? var : 0) / sqrt(k);
            se = isnan(se) || sd > se ? sd : se;
        }
        double ly = log(mean), re = se / mean;
        if (np > 0) {
            double dx = log(x[i] / xp), s = (ly - lyp) / dx, ds = sqrt(re * re + rep * rep) / dx;
            double G = slope_to_G(s, stress_control);
            if (G > out->G_max) {
                out->G_max = G;
                out->from = xp;
                out->to = x[i];
                /* two errors of the slope each way; under stress control G falls as s rises */
                double ga = slope_to_G(s - 2.0 * ds, stress_control), gb = slope_to_G(s + 2.0 * ds, stress_control);
                out->G_lo = isnan(ds) ? NAN : fmin(ga, gb);
                out->G_hi = isnan(ds) ? NAN : fmax(ga, gb);
            }
        }
        xp = x[i];
        lyp = ly;
        rep = re;
        np++;
        i = j;
    }
    out->npoints = np;
    if (np < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 different control values", what);
    out->cls = class_of(out->G_max, o);
    out->uncertain = !isnan(out->G_lo) && class_of(out->G_lo, o) != class_of(out->G_hi, o);
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* sigma* and delta from stress-controlled curves                     */
/* ------------------------------------------------------------------ */

typedef struct fs_data {
    const vmr_model_params *base;
    const vmr_fit_curve *c;
    size_t nc, n;
    const double *w; /* [n] */
    int free_delta;
    double delta;
    int err;
} fs_data;

/* Parameters: ln sigma*_k for every curve, then ln delta when free. */
static int fs_f(const gsl_vector *x, void *vp, gsl_vector *f)
{
    fs_data *d = vp;
    vmr_model_params p = *d->base;
    p.delta = d->free_delta ? exp(gsl_vector_get(x, d->nc)) : d->delta;
    size_t r = 0;
    for (size_t k = 0; k < d->nc; k++) {
        p.sigma_star = exp(gsl_vector_get(x, k));
        for (size_t i = 0; i < d->c[k].n; i++, r++) {
            vmr_model_point pt;
            double res;
            if (vmr_model_gdot(&p, d->c[k].p0, d->c[k].T, d->c[k].sigma[i], &pt) != VMR_OK) {
                d->err = 1;
                res = 1e6; /* keeps the trust region away */
            } else {
                double lm = pt.log_gdot;
                if (!isfinite(lm))
                    lm = -745.0;
                res = lm - log(d->c[k].gdot[i]);
            }
            gsl_vector_set(f, r, sqrt(d->w[r]) * res);
        }
    }
    return GSL_SUCCESS;
}

void vmr_fit_fstar_result_free(vmr_fit_fstar_result *r)
{
    if (!r)
        return;
    free(r->sigma_star);
    free(r->sigma_star_err);
    r->sigma_star = r->sigma_star_err = NULL;
    r->ncurves = 0;
}

int vmr_fit_fstar(const vmr_model_params *base, const vmr_fit_curve *curves, size_t ncurves,
                  double fix_delta, vmr_fit_fstar_result *out)
{
    const char *what = "sigma*/delta fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    memset(out, 0, sizeof *out);
    out->delta = out->delta_err = NAN;
    int rc = vmr_model_params_check(base);
    if (rc)
        return rc;
    if (ncurves == 0 || !curves)
        return vmr_fail(VMR_ERR_INVALID, "%s: no curves", what);
    if (isfinite(fix_delta) && !(fix_delta > 0))
        return vmr_fail(VMR_ERR_INVALID, "%s: fixed delta must be > 0 (got %g)", what, fix_delta);
    size_t n = 0;
    for (size_t k = 0; k < ncurves; k++) {
        const vmr_fit_curve *c = &curves[k];
        if (!c->sigma || !c->gdot || c->n < 2)
            return vmr_fail(VMR_ERR_INVALID, "%s: curve %zu needs at least 2 points", what, k);
        if (!isfinite(c->p0) || !(isfinite(c->T) && c->T >= 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: curve %zu has a bad p0 or T", what, k);
        double ps = vmr_model_pstar(base, c->T);
        if (!(c->p0 > base->p0m && c->p0 < ps))
            return vmr_fail(VMR_ERR_INVALID,
                            "%s: curve %zu at p0 = %g lies outside (p0m, p0*) = (%g, %g), where "
                            "sigma* has no effect",
                            what, k, c->p0, base->p0m, ps);
        for (size_t i = 0; i < c->n; i++)
            if (!(c->sigma[i] > 0 && c->gdot[i] > 0 && isfinite(c->sigma[i]) &&
                  isfinite(c->gdot[i])))
                return vmr_fail(VMR_ERR_INVALID,
                                "%s: curve %zu point %zu needs finite sigma > 0 and gdot > 0",
                                what, k, i);
        n += c->n;
    }
    size_t np = ncurves + (isfinite(fix_delta) ? 0 : 1);
    if (n <= np)
        return vmr_fail(VMR_ERR_INVALID, "%s: %zu points for %zu parameters", what, n, np);
    double *w = malloc(n * sizeof *w);
    double *errs = malloc(n * sizeof *errs);
    double *x = malloc(np * sizeof *x);
    double *cov = malloc(np * np * sizeof *cov);
    double *scale = malloc(n * sizeof *scale);
    if (!w || !errs || !x || !cov || !scale) {
        rc = vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
        goto out;
    }
    /* gdot errors become relative errors of ln gdot. */
    int any_err = 0;
    for (size_t k = 0, r = 0; k < ncurves; k++)
        for (size_t i = 0; i < curves[k].n; i++, r++) {
            errs[r] = curves[k].gdot_err ? curves[k].gdot_err[i] : NAN;
            scale[r] = curves[k].gdot[i];
            any_err |= isfinite(errs[r]) && errs[r] != 0;
        }
    int weighted;
    rc = make_weights(any_err ? errs : NULL, scale, n, w, &weighted, what);
    if (rc)
        goto out;
    fs_data d = {base, curves, ncurves, n, w, !isfinite(fix_delta),
                 isfinite(fix_delta) ? fix_delta : base->delta, 0};
    /* Start: each sigma* on its own, scanned in log over the curve's stresses. */
    {
        vmr_model_params p = *base;
        p.delta = d.delta;
        for (size_t k = 0, r0 = 0; k < ncurves; k++) {
            const vmr_fit_curve *c = &curves[k];
            double smin = INFINITY, smax = 0;
            for (size_t i = 0; i < c->n; i++) {
                if (c->sigma[i] < smin)
                    smin = c->sigma[i];
                if (c->sigma[i] > smax)
                    smax = c->sigma[i];
            }
            double best = INFINITY, bx = log(sqrt(smin * smax));
            for (int j = 0; j <= 40; j++) {
                double ls = log(smin) - 2.0 + (log(smax) - log(smin) + 4.0) * j / 40.0;
                p.sigma_star = exp(ls);
                double s2 = 0;
                for (size_t i = 0; i < c->n; i++) {
                    vmr_model_point pt;
                    if (vmr_model_gdot(&p, c->p0, c->T, c->sigma[i], &pt) != VMR_OK) {
                        s2 = INFINITY;
                        break;
                    }
                    double rr = (isfinite(pt.log_gdot) ? pt.log_gdot : -745.0) - log(c->gdot[i]);
                    s2 += w[r0 + i] * rr * rr;
                }
                if (s2 < best) {
                    best = s2;
                    bx = ls;
                }
            }
            x[k] = bx;
            r0 += c->n;
        }
        if (d.free_delta)
            x[ncurves] = log(d.delta);
    }
    double chi2 = NAN;
    rc = nls_run(fs_f, NULL, &d, n, np, x, cov, &chi2, what);
    if (rc)
        goto out;
    if (d.err) {
        rc = vmr_fail(VMR_ERR_NOCONV, "%s: the model could not be solved at some trial values",
                      what);
        goto out;
    }
    int dof = (int)n - (int)np;
    double sc = cov_scale(weighted, chi2, dof);
    out->ncurves = ncurves;
    out->sigma_star = malloc(ncurves * sizeof(double));
    out->sigma_star_err = malloc(ncurves * sizeof(double));
    if (!out->sigma_star || !out->sigma_star_err) {
        vmr_fit_fstar_result_free(out);
        rc = vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
        goto out;
    }
    for (size_t k = 0; k < ncurves; k++) {
        out->sigma_star[k] = exp(x[k]);
        out->sigma_star_err[k] = out->sigma_star[k] * sqrt(cov[k * np + k] * sc);
    }
    if (d.free_delta) {
        out->delta = exp(x[ncurves]);
        out->delta_err = out->delta * sqrt(cov[ncurves * np + ncurves] * sc);
    } else {
        out->delta = fix_delta;
        out->delta_err = 0.0;
    }
    out->chi2 = chi2;
    out->dof = dof;
    out->npoints = (int)n;
    out->weighted = weighted;
out:
    free(w);
    free(errs);
    free(x);
    free(cov);
    free(scale);
    return rc;
}
