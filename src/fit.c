/* Fits of the model constants to simulation data (docs/model.md, "Fits").
 *
 * Nonlinear fits use gsl_multifit_nlinear (trust region, Levenberg-Marquardt)
 * and linear ones gsl_fit_*. Standard errors come from the covariance
 * (J^T W J)^-1, scaled by chi2/dof when the data carry no errors and by
 * max(1, chi2/dof) when they do, so that underestimated data errors do not
 * give overconfident parameters.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "internal.h"

#define GSL_QUIET_BEGIN gsl_error_handler_t *gsl_old_handler_ = gsl_set_error_handler_off()
#define GSL_QUIET_END gsl_set_error_handler(gsl_old_handler_)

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

/* ------------------------------------------------------------------ */
/* Nonlinear least squares driver                                      */
/* ------------------------------------------------------------------ */

typedef int (*nls_f)(const gsl_vector *x, void *data, gsl_vector *f);
typedef int (*nls_df)(const gsl_vector *x, void *data, gsl_matrix *J);

/* Minimise |f(x)|^2 from x (updated in place); cov receives the unscaled
 * (J^T J)^-1 (p x p, row-major). The residuals already carry the weights. */
static int nls_run(nls_f f, nls_df df, void *data, size_t n, size_t p, double *x, double *cov,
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

/* ------------------------------------------------------------------ */
/* Herschel-Bulkley                                                    */
/* ------------------------------------------------------------------ */

typedef struct hb_data {
    const double *g, *s, *w;
    size_t n;
} hb_data;

static int hb_f(const gsl_vector *x, void *vp, gsl_vector *f)
{
    const hb_data *d = vp;
    double sy = gsl_vector_get(x, 0), B = gsl_vector_get(x, 1), nn = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, sqrt(d->w[i]) * (sy + B * pow(d->g[i], nn) - d->s[i]));
    return GSL_SUCCESS;
}

static int hb_df(const gsl_vector *x, void *vp, gsl_matrix *J)
{
    const hb_data *d = vp;
    double B = gsl_vector_get(x, 1), nn = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++) {
        double sw = sqrt(d->w[i]), gn = pow(d->g[i], nn);
        gsl_matrix_set(J, i, 0, sw);
        gsl_matrix_set(J, i, 1, sw * gn);
        gsl_matrix_set(J, i, 2, sw * B * gn * log(d->g[i]));
    }
    return GSL_SUCCESS;
}

/* Weighted least squares of y = c0 + c1 x (no scaling of the covariance). */
static void wline(const double *x, const double *y, const double *w, size_t n, double *c0,
                  double *c1, double *cov00, double *cov01, double *cov11, double *chi2)
{
    gsl_fit_wlinear(x, 1, w, 1, y, 1, n, c0, c1, cov00, cov01, cov11, chi2);
}

int vmr_fit_herschel_bulkley(const double *gdot, const double *sigma, const double *err,
                             size_t n, vmr_fit_result *out)
{
    const char *what = "Herschel-Bulkley fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 3);
    int rc = check_array(gdot, n, what, "gdot");
    if (rc == VMR_OK)
        rc = check_array(sigma, n, what, "sigma");
    if (rc)
        return rc;
    if (n < 4)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 4 points (got %zu)", what, n);
    for (size_t i = 0; i < n; i++)
        if (!(gdot[i] > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: gdot[%zu] must be > 0 (got %g)", what, i,
                            gdot[i]);
    double *w = malloc(3 * n * sizeof *w);
    if (!w)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    double *xg = w + n, *ys = w + 2 * n;
    int weighted;
    rc = make_weights(err, NULL, n, w, &weighted, what);
    if (rc) {
        free(w);
        return rc;
    }
    /* Start: for fixed n the model is linear in (sigma_y, B); scan n. */
    double best = INFINITY, x[3] = {0, 1, 0.5};
    for (int k = 1; k <= 60; k++) {
        double nn = 0.025 * k;
        for (size_t i = 0; i < n; i++) {
            xg[i] = pow(gdot[i], nn);
            ys[i] = sigma[i];
        }
        double c0, c1, a, b, c, chi2;
        wline(xg, ys, w, n, &c0, &c1, &a, &b, &c, &chi2);
        if (isfinite(chi2) && chi2 < best && c1 > 0) {
            best = chi2;
            x[0] = c0;
            x[1] = c1;
            x[2] = nn;
        }
    }
    hb_data d = {gdot, sigma, w, n};
    double cov[9], chi2 = NAN;
    GSL_QUIET_BEGIN;
    rc = nls_run(hb_f, hb_df, &d, n, 3, x, cov, &chi2, what);
    GSL_QUIET_END;
    free(w);
    if (rc)
        return rc;
    int dof = (int)n - 3;
    double sc = cov_scale(weighted, chi2, dof);
    for (int i = 0; i < 3; i++) {
        out->par[i] = x[i];
        for (int j = 0; j < 3; j++)
            out->cov[i][j] = cov[i * 3 + j] * sc;
        out->err[i] = sqrt(out->cov[i][i]);
    }
    out->chi2 = chi2;
    out->dof = dof;
    out->npoints = (int)n;
    out->weighted = weighted;
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Linear fits                                                         */
/* ------------------------------------------------------------------ */

int vmr_fit_line(const double *x, const double *y, const double *err, size_t n,
                 vmr_fit_result *out)
{
    const char *what = "line fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 2);
    int rc = check_array(x, n, what, "x");
    if (rc == VMR_OK)
        rc = check_array(y, n, what, "y");
    if (rc)
        return rc;
    if (n < 3)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 3 points (got %zu)", what, n);
    double *w = malloc(n * sizeof *w);
    if (!w)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    int weighted;
    rc = make_weights(err, NULL, n, w, &weighted, what);
    if (rc == VMR_OK) {
        double c0, c1, c00, c01, c11, chi2;
        GSL_QUIET_BEGIN;
        int st = gsl_fit_wlinear(x, 1, w, 1, y, 1, n, &c0, &c1, &c00, &c01, &c11, &chi2);
        GSL_QUIET_END;
        if (st != GSL_SUCCESS || !isfinite(c1)) {
            rc = vmr_fail(VMR_ERR_INVALID, "%s: degenerate data (all x equal?)", what);
        } else {
            int dof = (int)n - 2;
            double sc = cov_scale(weighted, chi2, dof);
            out->par[VMR_LINE_INTERCEPT] = c0;
            out->par[VMR_LINE_SLOPE] = c1;
            out->cov[0][0] = c00 * sc;
            out->cov[0][1] = out->cov[1][0] = c01 * sc;
            out->cov[1][1] = c11 * sc;
            out->err[0] = sqrt(out->cov[0][0]);
            out->err[1] = sqrt(out->cov[1][1]);
            out->chi2 = chi2;
            out->dof = dof;
            out->npoints = (int)n;
            out->weighted = weighted;
        }
    }
    free(w);
    return rc;
}

int vmr_fit_yield_line(const double *p0, const double *sigma_y, const double *err, size_t n,
                       double fix_C, vmr_fit_result *out)
{
    const char *what = "yield-stress line fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 2);
    int rc = check_array(p0, n, what, "p0");
    if (rc == VMR_OK)
        rc = check_array(sigma_y, n, what, "sigma_y");
    if (rc)
        return rc;
    if (isfinite(fix_C)) {
        /* p0* = p0 + sigma_y / C at every point: a weighted mean (gsl_fit_wmul on x = 1). */
        if (!(fix_C > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: fixed C must be > 0 (got %g)", what, fix_C);
        if (n < 2)
            return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
        double *buf = malloc(3 * n * sizeof *buf);
        if (!buf)
            return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
        double *w = buf, *one = buf + n, *y = buf + 2 * n;
        int weighted;
        rc = make_weights(err, NULL, n, w, &weighted, what);
        if (rc == VMR_OK) {
            for (size_t i = 0; i < n; i++) {
                one[i] = 1.0;
                y[i] = p0[i] + sigma_y[i] / fix_C;
                w[i] *= fix_C * fix_C; /* error of y is err / C */
            }
            double c1, c11, chi2;
            gsl_fit_wmul(one, 1, w, 1, y, 1, n, &c1, &c11, &chi2);
            int dof = (int)n - 1;
            double sc = cov_scale(weighted, chi2, dof);
            out->par[VMR_YIELD_C] = fix_C;
            out->err[VMR_YIELD_C] = 0.0;
            out->fixed[VMR_YIELD_C] = 1;
            out->par[VMR_YIELD_PSTAR] = c1;
            out->cov[1][1] = c11 * sc;
            out->err[VMR_YIELD_PSTAR] = sqrt(out->cov[1][1]);
            out->chi2 = chi2;
            out->dof = dof;
            out->npoints = (int)n;
            out->weighted = weighted;
        }
        free(buf);
        return rc;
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
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 1);
    int rc = check_array(p0, n, what, "p0");
    if (rc == VMR_OK)
        rc = check_array(T, n, what, "T");
    if (rc == VMR_OK)
        rc = check_array(sigma_star, n, what, "sigma_star");
    if (rc)
        return rc;
    if (!isfinite(p0m))
        return vmr_fail(VMR_ERR_INVALID, "%s: p0m must be finite", what);
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
    double *buf = malloc(2 * n * sizeof *buf);
    if (!buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    double *w = buf, *X = buf + n;
    int weighted;
    rc = make_weights(err, NULL, n, w, &weighted, what);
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
        int dof = (int)n - 1;
        double sc = cov_scale(weighted, chi2, dof);
        out->par[0] = c1;
        out->cov[0][0] = c11 * sc;
        out->err[0] = sqrt(out->cov[0][0]);
        out->chi2 = chi2;
        out->dof = dof;
        out->npoints = (int)n;
        out->weighted = weighted;
    }
    free(buf);
    return rc;
}

/* ------------------------------------------------------------------ */
/* p0*(T)                                                              */
/* ------------------------------------------------------------------ */

typedef struct ps_data {
    const double *T, *y, *w;
    size_t n;
} ps_data;

/* Parameters (c, a, ln b): b spans decades and is only positive. */
static int ps_f(const gsl_vector *x, void *vp, gsl_vector *f)
{
    const ps_data *d = vp;
    double c = gsl_vector_get(x, 0), a = gsl_vector_get(x, 1), b = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, sqrt(d->w[i]) * (c * (1.0 - a * log1p(b * d->T[i])) - d->y[i]));
    return GSL_SUCCESS;
}

static int ps_df(const gsl_vector *x, void *vp, gsl_matrix *J)
{
    const ps_data *d = vp;
    double c = gsl_vector_get(x, 0), a = gsl_vector_get(x, 1), b = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++) {
        double sw = sqrt(d->w[i]), L = log1p(b * d->T[i]), bt = b * d->T[i];
        gsl_matrix_set(J, i, 0, sw * (1.0 - a * L));
        gsl_matrix_set(J, i, 1, -sw * c * L);
        gsl_matrix_set(J, i, 2, -sw * c * a * bt / (1.0 + bt));
    }
    return GSL_SUCCESS;
}

int vmr_fit_pstar_T(const double *T, const double *pstar, const double *err, size_t n,
                    vmr_fit_result *out)
{
    const char *what = "p0*(T) fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 3);
    int rc = check_array(T, n, what, "T");
    if (rc == VMR_OK)
        rc = check_array(pstar, n, what, "pstar");
    if (rc)
        return rc;
    if (n < 4)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 4 temperatures (got %zu)", what, n);
    double tmin = INFINITY, tmax = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(T[i] > 0))
            return vmr_fail(VMR_ERR_INVALID, "%s: T[%zu] must be > 0 (got %g)", what, i, T[i]);
        if (T[i] < tmin)
            tmin = T[i];
        if (T[i] > tmax)
            tmax = T[i];
    }
    double *buf = malloc(2 * n * sizeof *buf);
    if (!buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    double *w = buf, *L = buf + n;
    int weighted;
    rc = make_weights(err, NULL, n, w, &weighted, what);
    if (rc) {
        free(buf);
        return rc;
    }
    /* Start: for fixed b the model is linear in ln(1 + b T); scan ln b. */
    double best = INFINITY, x[3] = {pstar[0], 0.0, -log(tmax)};
    double lb0 = -log(tmax) - 4.6, lb1 = -log(tmin) + 4.6;
    for (int k = 0; k <= 120; k++) {
        double lb = lb0 + (lb1 - lb0) * k / 120.0;
        for (size_t i = 0; i < n; i++)
            L[i] = log1p(exp(lb) * T[i]);
        double c0, c1, a, b, cc, chi2;
        wline(L, pstar, w, n, &c0, &c1, &a, &b, &cc, &chi2);
        if (isfinite(chi2) && chi2 < best && c0 != 0) {
            best = chi2;
            x[0] = c0;
            x[1] = -c1 / c0;
            x[2] = lb;
        }
    }
    ps_data d = {T, pstar, w, n};
    double cov[9], chi2 = NAN;
    GSL_QUIET_BEGIN;
    rc = nls_run(ps_f, ps_df, &d, n, 3, x, cov, &chi2, what);
    GSL_QUIET_END;
    free(buf);
    if (rc)
        return rc;
    int dof = (int)n - 3;
    double sc = cov_scale(weighted, chi2, dof);
    double b = exp(x[2]);
    double jac[3] = {1.0, 1.0, b}; /* d(c, a, b) / d(c, a, ln b) */
    out->par[VMR_PSTART_C] = x[0];
    out->par[VMR_PSTART_A] = x[1];
    out->par[VMR_PSTART_B] = b;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            out->cov[i][j] = cov[i * 3 + j] * sc * jac[i] * jac[j];
        out->err[i] = sqrt(out->cov[i][i]);
    }
    out->chi2 = chi2;
    out->dof = dof;
    out->npoints = (int)n;
    out->weighted = weighted;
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

static int fit_powerlaw(const double *x, const double *ly, const double *w, int weighted,
                        size_t n, double fix_alpha, double fix_x0, const char *what,
                        vmr_fit_result *out)
{
    result_init(out, 3);
    pl_data d;
    memset(&d, 0, sizeof d);
    d.x = x;
    d.ly = ly;
    d.w = w;
    d.n = n;
    d.xmin = INFINITY;
    size_t distinct = 0;
    for (size_t i = 0; i < n; i++) {
        int seen = 0;
        for (size_t j = 0; j < i; j++)
            seen |= x[j] == x[i];
        distinct += !seen;
        if (x[i] < d.xmin)
            d.xmin = x[i];
    }
    d.free_alpha = !isfinite(fix_alpha);
    d.free_x0 = !isfinite(fix_x0);
    d.alpha = fix_alpha;
    d.x0 = fix_x0;
    size_t np = 1 + (size_t)d.free_alpha + (size_t)d.free_x0;
    if (distinct < np)
        return vmr_fail(VMR_ERR_INVALID,
                        "%s: %zu distinct p0 values cannot fix %zu parameters (fix alpha or p0m?)",
                        what, distinct, np);
    if (!d.free_x0 && !(d.xmin > fix_x0))
        return vmr_fail(VMR_ERR_INVALID, "%s: every p0 must exceed the fixed p0m = %g", what,
                        fix_x0);
    double *xl = malloc(n * sizeof *xl);
    if (!xl)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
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
            double c0, c1, a, b, c;
            wline(xl, ly, w, n, &c0, &c1, &a, &b, &c, &chi2);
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
    free(xl);
    double cov[9], chi2 = NAN;
    GSL_QUIET_BEGIN;
    int rc = nls_run(pl_f, pl_df, &d, n, np, v0, cov, &chi2, what);
    GSL_QUIET_END;
    if (rc)
        return rc;
    int dof = (int)n - (int)np;
    double sc = cov_scale(weighted, chi2, dof);
    gsl_vector_view vv = gsl_vector_view_array(v0, np);
    double lnK, alpha, x0, eq;
    pl_unpack(&d, &vv.vector, &lnK, &alpha, &x0, &eq);
    /* Map (ln K, alpha, q) to (K, alpha, p0m): jacobian diag(K, 1, -e^q). */
    double K0 = exp(lnK);
    int idx[3] = {0, d.free_alpha ? 1 : -1, d.free_x0 ? 1 + d.free_alpha : -1};
    double jac[3] = {K0, 1.0, -eq};
    out->par[0] = K0;
    out->par[1] = alpha;
    out->par[2] = x0;
    out->fixed[1] = !d.free_alpha;
    out->fixed[2] = !d.free_x0;
    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            if (idx[a] < 0 || idx[b] < 0)
                out->cov[a][b] = 0.0;
            else
                out->cov[a][b] = cov[idx[a] * (int)np + idx[b]] * sc * jac[a] * jac[b];
        }
        out->err[a] = sqrt(out->cov[a][a]);
    }
    out->chi2 = chi2;
    out->dof = dof;
    out->npoints = (int)n;
    out->weighted = weighted;
    return VMR_OK;
}

int vmr_fit_liquid(const double *p0, const double *gdot, const double *sigma,
                   const double *err, size_t n, double fix_alpha, double fix_p0m,
                   vmr_fit_result *out)
{
    const char *what = "liquid-branch fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 3);
    int rc = check_array(p0, n, what, "p0");
    if (rc == VMR_OK)
        rc = check_array(gdot, n, what, "gdot");
    if (rc == VMR_OK)
        rc = check_array(sigma, n, what, "sigma");
    if (rc)
        return rc;
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
    double *buf = malloc(2 * n * sizeof *buf);
    if (!buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    double *w = buf, *ly = buf + n;
    int weighted;
    for (size_t i = 0; i < n && rc == VMR_OK; i++) {
        if (!(gdot[i] > 0 && sigma[i] > 0))
            rc = vmr_fail(VMR_ERR_INVALID, "%s: point %zu needs gdot > 0 and sigma > 0", what, i);
        else
            ly[i] = log(sigma[i] / gdot[i]);
    }
    /* An error on sigma is a relative error on ln(sigma / gdot). */
    if (rc == VMR_OK)
        rc = make_weights(err, sigma, n, w, &weighted, what);
    if (rc == VMR_OK)
        rc = fit_powerlaw(p0, ly, w, weighted, n, fix_alpha, fix_p0m, what, out);
    free(buf);
    return rc;
}

int vmr_fit_tau(const double *p0, const double *tau, const double *err, size_t n,
                double fix_alpha, double fix_p0m, vmr_fit_result *out)
{
    const char *what = "tau(p0) fit";
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    result_init(out, 3);
    int rc = check_array(p0, n, what, "p0");
    if (rc == VMR_OK)
        rc = check_array(tau, n, what, "tau");
    if (rc)
        return rc;
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "%s: needs at least 2 points (got %zu)", what, n);
    double *buf = malloc(2 * n * sizeof *buf);
    if (!buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", what);
    double *w = buf, *ly = buf + n;
    int weighted;
    for (size_t i = 0; i < n && rc == VMR_OK; i++) {
        if (!(tau[i] > 0))
            rc = vmr_fail(VMR_ERR_INVALID, "%s: tau[%zu] must be > 0 (got %g)", what, i, tau[i]);
        else
            ly[i] = log(tau[i]);
    }
    if (rc == VMR_OK)
        rc = make_weights(err, tau, n, w, &weighted, what);
    if (rc == VMR_OK)
        rc = fit_powerlaw(p0, ly, w, weighted, n, fix_alpha, fix_p0m, what, out);
    free(buf);
    return rc;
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
    double best = -INFINITY;
    size_t k = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        if (!(gdot[i] > 0 && sigma[i] > 0 && gdot[i + 1] > gdot[i] && sigma[i + 1] > 0))
            return vmr_fail(VMR_ERR_INVALID,
                            "%s: needs increasing positive rates and positive stresses (point %zu)",
                            what, i + 1);
        double rise = log(sigma[i + 1] / gdot[i + 1]) - log(sigma[i] / gdot[i]);
        if (rise > best) {
            best = rise;
            k = i;
        }
    }
    *gdot_c = sqrt(gdot[k] * gdot[k + 1]);
    if (jump)
        *jump = sigma[k + 1] - sigma[k];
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
    GSL_QUIET_BEGIN;
    rc = nls_run(fs_f, NULL, &d, n, np, x, cov, &chi2, what);
    GSL_QUIET_END;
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
