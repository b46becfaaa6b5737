/* The fit pipelines of vmrheo/fit.h: the paper's procedures that obtain the
 * model constants from measured flow curves and relaxation times
 * (docs/model.md, "Fits"). Each step selects the points, runs the single
 * fits of src/fit.c, combines them, and writes what it obtains into the
 * parameters as it goes, so that a failure keeps what the stages before it
 * set (vmr_fit_all_run relies on this: a skipped step keeps its partial
 * constants, as `vmrheo fit all` always did).
 *
 * The arithmetic (the order of every sum and product) is that of the former
 * cli/cmd_fit.c, so that `vmrheo fit` writes the same numbers bit for bit.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Copy the current error detail into a result's text. */
static void keep_detail(char *dst)
{
    const char *d = vmr_error_detail();
    snprintf(dst, VMR_FIT_DETAIL_LEN, "%s", d ? d : "");
}

/* alpha and p0m of the model from a power-law fit (errors of the free ones). */
static void set_alpha_p0m(vmr_model_params *p, vmr_model_params *err, const vmr_fit_result *r)
{
    p->alpha = r->par[1];
    p->p0m = r->par[2];
    if (!r->fixed[1])
        err->alpha = r->err[1];
    if (!r->fixed[2])
        err->p0m = r->err[2];
}

/* ------------------------------------------------------------------ */
/* The solid branch                                                    */
/* ------------------------------------------------------------------ */

void vmr_fit_hb_opts_default(vmr_fit_hb_opts *o)
{
    o->control = VMR_FIT_ANY;
    o->include_unsteady = 0;
    o->automatic = 0;
    o->gdot_min = o->gdot_max = NAN;
    o->sigma_y_min = 0.0;
    o->fix_C = NAN;
}

int vmr_fit_solid_start(const double *x, const double *y, size_t n, int *use, size_t *start)
{
    if (!use || !start || (n > 0 && (!x || !y)))
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_solid_start: NULL argument");
    *use = 0;
    *start = 0;
    if (n < 4)
        return VMR_OK;
    double gc, jump;
    int ok = vmr_fit_jump_rate(x, y, n, &gc, &jump) == VMR_OK;
    double eta0 = y[0] / x[0], eta1 = y[n - 1] / x[n - 1];
    size_t k = 0;
    if (ok) {
        while (k < n && x[k] < gc)
            k++;
        double rise = log((y[k < n ? k : n - 1] / x[k < n ? k : n - 1]) /
                          (y[k ? k - 1 : 0] / x[k ? k - 1 : 0]));
        if (rise > log(3.0) && n - k >= 4) {
            *start = k;
            *use = 1;
        }
    }
    if (!*use && eta0 > 3.0 * eta1) {
        *start = 0;
        *use = 1;
    }
    return VMR_OK;
}

/* HB fit of every curve (first stage of vmr_fit_hb_run). */
static int hb_curves(const vmr_fit_data *d, const vmr_fit_hb_opts *o, vmr_fit_hb_result *out)
{
    const vmr_fit_groups *G = &out->groups;
    size_t nd = d->n;
    out->curve = calloc(G->n ? G->n : 1, sizeof *out->curve);
    double *gx = malloc(3 * (nd ? nd : 1) * sizeof *gx);
    if (!out->curve || !gx) {
        free(gx);
        return vmr_fail(VMR_ERR_NOMEM, "hb: out of memory");
    }
    double *sy = gx + nd, *se = gx + 2 * nd;
    out->ncurves = G->n;
    for (size_t k = 0; k < G->n; k++) {
        const vmr_fit_group *g = &G->g[k];
        vmr_fit_hb_curve *c = &out->curve[k];
        c->p0 = g->p0;
        c->T = g->T;
        size_t start = 0;
        int use = 1;
        if (o->automatic) {
            for (size_t i = 0; i < g->n; i++) {
                gx[i] = d->row[g->idx[i]].gdot;
                sy[i] = d->row[g->idx[i]].sigma;
            }
            vmr_fit_solid_start(gx, sy, g->n, &use, &start);
        }
        if (!use) {
            c->status = VMR_FIT_LIQUID;
            continue;
        }
        size_t m = 0;
        for (size_t i = start; i < g->n; i++) {
            const vmr_fit_row *r = &d->row[g->idx[i]];
            if (!isnan(o->gdot_min) && r->gdot < o->gdot_min)
                continue;
            if (!isnan(o->gdot_max) && r->gdot > o->gdot_max)
                continue;
            gx[m] = r->gdot;
            sy[m] = r->sigma;
            se[m] = r->sigma_err;
            m++;
        }
        c->npoints = m;
        if (m < 4) {
            c->status = VMR_FIT_TOO_FEW;
            continue;
        }
        int rc = vmr_fit_herschel_bulkley(gx, sy, vmr_fit_errors_or_null(se, m), m, &c->fit);
        if (rc) {
            /* one curve that does not follow HB must not cost the others their fits */
            c->status = VMR_FIT_NO_FIT;
            keep_detail(c->detail);
            continue;
        }
        c->status = VMR_FIT_USED;
        c->first = start;
    }
    free(gx);
    return VMR_OK;
}

int vmr_fit_hb_pool(const vmr_fit_hb_curve *c, size_t n, int *set, double *B, double *B_err,
                    double *nexp, double *n_err)
{
    if (!set || !B || !B_err || !nexp || !n_err || (n > 0 && !c))
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_hb_pool: NULL argument");
    *set = 0;
    double sb = 0, wb = 0, sn = 0, wn = 0;
    size_t nok = 0;
    for (size_t k = 0; k < n; k++) {
        if (c[k].status != VMR_FIT_USED)
            continue;
        nok++;
        const vmr_fit_result *h = &c[k].fit;
        double w1 = 1.0 / (h->err[1] * h->err[1]), w2 = 1.0 / (h->err[2] * h->err[2]);
        if (isfinite(w1) && isfinite(w2)) {
            sb += w1 * h->par[1];
            wb += w1;
            sn += w2 * h->par[2];
            wn += w2;
        }
    }
    if (nok == 0)
        return vmr_fail(VMR_ERR_INVALID, "hb: no curve could be fitted");
    if (wb > 0) {
        *B = sb / wb;
        *B_err = 1.0 / sqrt(wb);
        *nexp = sn / wn;
        *n_err = 1.0 / sqrt(wn);
        *set = 1;
    }
    return VMR_OK;
}

int vmr_fit_yield_lines_common_C(const vmr_fit_hb_curve *c, size_t ng, double sigma_y_min,
                                 double fix_C, vmr_fit_hb_result *out)
{
    if (!out || (ng > 0 && !c))
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_yield_lines_common_C: NULL argument");
    free(out->temp);
    free(out->line);
    out->temp = NULL;
    out->line = NULL;
    out->ntemps = out->nlines = 0;
    out->C_set = 0;
    out->C = out->C_err = NAN;
    /* the temperatures of the fitted curves, in the order of the curves */
    double *buf = malloc((4 * (ng ? ng : 1)) * sizeof *buf);
    out->temp = calloc(ng ? ng : 1, sizeof *out->temp);
    out->line = calloc(ng ? ng : 1, sizeof *out->line);
    if (!buf || !out->temp || !out->line) {
        free(buf);
        return vmr_fail(VMR_ERR_NOMEM, "yield lines: out of memory");
    }
    size_t nt = 0;
    for (size_t k = 0; k < ng; k++) {
        if (c[k].status != VMR_FIT_USED)
            continue;
        size_t j;
        for (j = 0; j < nt; j++)
            if (out->temp[j].T == c[k].T)
                break;
        if (j == nt) {
            out->temp[nt].T = c[k].T;
            out->temp[nt].first_status = VMR_FIT_TOO_FEW;
            out->temp[nt].status = VMR_FIT_TOO_FEW;
            nt++;
        }
    }
    out->ntemps = nt;
    double *yp = buf, *ys = buf + ng, *ye = buf + 2 * ng;
    vmr_fit_yield_line_fit *L = out->line;
    size_t nline = 0;
    for (int pass = 0; pass < 2; pass++) {
        /* Pass 0 fits C and p0* per T; with several T, pass 1 refits p0* with
         * the common C (as in the paper, where C varies only slightly with T). */
        double fixC = pass == 0 ? fix_C : out->C;
        if (pass == 1 && (nline < 2 || isfinite(fix_C)))
            break;
        nline = 0;
        for (size_t j = 0; j < nt; j++) {
            vmr_fit_yield_temp *tj = &out->temp[j];
            size_t m = 0;
            for (size_t k = 0; k < ng; k++) {
                if (c[k].status != VMR_FIT_USED || c[k].T != tj->T ||
                    !(c[k].fit.par[0] > sigma_y_min))
                    continue;
                yp[m] = c[k].p0;
                ys[m] = c[k].fit.par[0];
                ye[m] = c[k].fit.err[0];
                m++;
            }
            if (pass == 0)
                tj->ncurves = m;
            if (m < (isfinite(fixC) ? 1u : 3u)) {
                tj->status = VMR_FIT_TOO_FEW;
                if (pass == 0)
                    tj->first_status = VMR_FIT_TOO_FEW;
                continue;
            }
            vmr_fit_result yl;
            int rc = vmr_fit_yield_line(yp, ys, ye, m, fixC, &yl);
            if (rc) {
                tj->status = VMR_FIT_NO_FIT;
                if (pass == 0)
                    tj->first_status = VMR_FIT_NO_FIT;
                keep_detail(tj->detail);
                continue;
            }
            tj->status = VMR_FIT_USED;
            if (pass == 0)
                tj->first_status = VMR_FIT_USED;
            L[nline].T = tj->T;
            L[nline].C = yl.par[0];
            L[nline].C_err = yl.err[0];
            L[nline].pstar = yl.par[1];
            L[nline].pstar_err = yl.err[1];
            nline++;
        }
        if (pass == 0 && nline > 0 && !isfinite(fix_C)) {
            double s = 0, w = 0;
            for (size_t j = 0; j < nline; j++) {
                double wj = 1.0 / (L[j].C_err * L[j].C_err);
                if (!isfinite(wj))
                    wj = 1.0;
                s += wj * L[j].C;
                w += wj;
            }
            out->C = s / w;
            out->C_err = 1.0 / sqrt(w);
            out->C_set = 1;
        } else if (pass == 0 && isfinite(fix_C)) {
            out->C = fix_C;
            out->C_set = 2;
        }
    }
    out->nlines = nline;
    free(buf);
    return VMR_OK;
}

int vmr_fit_hb_run(const vmr_fit_data *d, const vmr_fit_hb_opts *o, vmr_model_params *p,
                   vmr_model_params *err, vmr_fit_hb_result *out)
{
    if (!d || !o || !p || !err || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_hb_run: NULL argument");
    memset(out, 0, sizeof *out);
    out->C = out->C_err = NAN;
    int rc = vmr_fit_group_rows(d, o->control, o->include_unsteady, &out->groups);
    if (rc)
        return rc;
    if (out->groups.n == 0)
        return vmr_fail(VMR_ERR_INVALID, "hb: no usable rows");
    if ((rc = hb_curves(d, o, out)) != VMR_OK)
        return rc;
    out->stage = VMR_FIT_HB_CURVES;
    /* B and n are global constants: inverse-variance means over the curves. */
    rc = vmr_fit_hb_pool(out->curve, out->ncurves, &out->pooled, &out->B, &out->B_err, &out->n,
                         &out->n_err);
    if (rc)
        return rc;
    if (out->pooled) {
        p->B = out->B;
        err->B = out->B_err;
        p->n = out->n;
        err->n = out->n_err;
    }
    out->stage = VMR_FIT_HB_POOLED;
    if ((rc = vmr_fit_yield_lines_common_C(out->curve, out->ncurves, o->sigma_y_min, o->fix_C,
                                           out)) != VMR_OK)
        return rc;
    if (out->C_set == 1) {
        p->C = out->C;
        err->C = out->C_err;
    } else if (out->C_set == 2) {
        p->C = out->C;
    }
    out->stage = VMR_FIT_HB_LINES;
    const vmr_fit_yield_line_fit *L = out->line;
    size_t nline = out->nlines;
    if (nline >= 4) {
        double *tT = malloc(3 * nline * sizeof *tT);
        if (!tT)
            return vmr_fail(VMR_ERR_NOMEM, "p0*(T) fit: out of memory");
        double *tP = tT + nline, *tPe = tT + 2 * nline;
        for (size_t j = 0; j < nline; j++) {
            tT[j] = L[j].T;
            tP[j] = L[j].pstar;
            tPe[j] = L[j].pstar_err;
        }
        rc = vmr_fit_pstar_run(tT, tP, tPe, nline, p, err, &out->pstar_fit);
        free(tT);
        if (rc)
            return rc;
        out->pstar_mode = VMR_FIT_PSTAR_T;
    } else if (nline == 1) {
        p->pstar = L[0].pstar;
        err->pstar = L[0].pstar_err;
        if (!isfinite(o->fix_C)) {
            p->C = L[0].C;
            err->C = L[0].C_err;
        }
        out->pstar_mode = VMR_FIT_PSTAR_FIXED;
    } else if (nline > 1) {
        out->pstar_mode = VMR_FIT_PSTAR_KEPT;
    } else {
        out->pstar_mode = VMR_FIT_PSTAR_NONE;
    }
    out->stage = VMR_FIT_HB_PSTAR;
    return VMR_OK;
}

void vmr_fit_hb_result_free(vmr_fit_hb_result *r)
{
    if (!r)
        return;
    free(r->curve);
    free(r->temp);
    free(r->line);
    vmr_fit_groups_free(&r->groups);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ */
/* p0*(T)                                                              */
/* ------------------------------------------------------------------ */

int vmr_fit_pstar_run(const double *T, const double *pstar, const double *perr, size_t n,
                      vmr_model_params *p, vmr_model_params *err, vmr_fit_result *out)
{
    if (!p || !err || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_pstar_run: NULL argument");
    int rc = vmr_fit_pstar_T(T, pstar, perr, n, out);
    if (rc)
        return rc;
    p->c = out->par[VMR_PSTAR_T_C];
    p->a = out->par[VMR_PSTAR_T_A];
    p->b = out->par[VMR_PSTAR_T_B];
    p->pstar = NAN;
    err->c = out->err[VMR_PSTAR_T_C];
    err->a = out->err[VMR_PSTAR_T_A];
    err->b = out->err[VMR_PSTAR_T_B];
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* The liquid branch                                                   */
/* ------------------------------------------------------------------ */

void vmr_fit_liquid_opts_default(vmr_fit_liquid_opts *o)
{
    o->control = VMR_FIT_RATE;
    o->include_unsteady = 0;
    o->gdot_max = NAN;
    o->eta_tol = 0.25;
    o->fix_alpha = o->fix_p0m = NAN;
}

int vmr_fit_liquid_run(const vmr_fit_data *d, const vmr_fit_liquid_opts *o, vmr_model_params *p,
                       vmr_model_params *err, vmr_fit_liquid_result *out)
{
    if (!d || !o || !p || !err || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_liquid_run: NULL argument");
    memset(out, 0, sizeof *out);
    if (!(o->eta_tol > 0))
        return vmr_fail(VMR_ERR_INVALID, "liquid: eta_tol must be > 0");
    vmr_fit_groups G;
    int rc = vmr_fit_group_rows(d, o->control, o->include_unsteady, &G);
    if (rc)
        return rc;
    size_t nd = d->n;
    double *xp = malloc(4 * (nd ? nd : 1) * sizeof *xp);
    out->curve = calloc(G.n ? G.n : 1, sizeof *out->curve);
    if (!xp || !out->curve) {
        free(xp);
        vmr_fit_groups_free(&G);
        return vmr_fail(VMR_ERR_NOMEM, "liquid: out of memory");
    }
    double *xg = xp + nd, *xs = xp + 2 * nd, *xe = xp + 3 * nd;
    out->p0 = xp;
    out->gdot = xg;
    out->sigma = xs;
    out->sigma_err = xe;
    out->ncurves = G.n;
    size_t m = 0;
    int any_err = 0; /* over every row taken, those of skipped curves too */
    double tol = log(1.0 + o->eta_tol);
    for (size_t k = 0; k < G.n; k++) {
        const vmr_fit_group *g = &G.g[k];
        size_t m0 = m;
        double eta0 = NAN;
        for (size_t i = 0; i < g->n; i++) {
            const vmr_fit_row *r = &d->row[g->idx[i]];
            if (!isnan(o->gdot_max)) {
                if (r->gdot > o->gdot_max)
                    break;
            } else {
                /* the liquid branch: leading points of constant viscosity */
                double eta = r->sigma / r->gdot;
                if (isnan(eta0))
                    eta0 = eta;
                else if (fabs(log(eta / eta0)) > tol)
                    break;
            }
            xp[m] = r->p0;
            xg[m] = r->gdot;
            xs[m] = r->sigma;
            xe[m] = r->sigma_err;
            any_err |= isfinite(r->sigma_err) && r->sigma_err > 0;
            m++;
        }
        vmr_fit_liquid_curve *c = &out->curve[k];
        c->p0 = g->p0;
        c->T = g->T;
        c->npoints = m - m0;
        if (isnan(o->gdot_max) && m - m0 < 3) {
            c->status = VMR_FIT_TOO_FEW;
            m = m0;
        } else {
            c->status = VMR_FIT_USED;
        }
    }
    vmr_fit_groups_free(&G);
    out->npoints = m;
    out->weighted = any_err;
    out->stage = 1;
    if (m < 2)
        return vmr_fail(VMR_ERR_INVALID, "liquid: not enough liquid-branch points (%zu)", m);
    rc = vmr_fit_liquid(xp, xg, xs, any_err ? xe : NULL, m, o->fix_alpha, o->fix_p0m, &out->fit);
    if (rc)
        return rc;
    p->A = out->fit.par[VMR_LIQ_A];
    err->A = out->fit.err[VMR_LIQ_A];
    set_alpha_p0m(p, err, &out->fit);
    out->stage = 2;
    return VMR_OK;
}

void vmr_fit_liquid_result_free(vmr_fit_liquid_result *r)
{
    if (!r)
        return;
    free(r->p0); /* one block with gdot, sigma and sigma_err */
    free(r->curve);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ */
/* sigma*, delta and kappa                                             */
/* ------------------------------------------------------------------ */

void vmr_fit_fstar_opts_default(vmr_fit_fstar_opts *o)
{
    o->control = VMR_FIT_STRESS;
    o->include_unsteady = 0;
    o->fix_delta = NAN;
}

int vmr_fit_fstar_run(const vmr_fit_data *d, const vmr_fit_fstar_opts *o, vmr_model_params *p,
                      vmr_model_params *err, vmr_fit_fstar_run_result *out)
{
    if (!d || !o || !p || !err || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_fstar_run: NULL argument");
    memset(out, 0, sizeof *out);
    vmr_fit_groups G;
    int rc = vmr_fit_group_rows(d, o->control, o->include_unsteady, &G);
    if (rc)
        return rc;
    size_t ng = G.n;
    out->group = calloc(ng ? ng : 1, sizeof *out->group);
    out->curve = calloc(ng ? ng : 1, sizeof *out->curve);
    double *buf = out->buf = malloc(3 * (d->n + 1) * sizeof *buf);
    if (!out->group || !out->curve || !buf) {
        vmr_fit_groups_free(&G);
        return vmr_fail(VMR_ERR_NOMEM, "fstar: out of memory");
    }
    out->ngroups = ng;
    size_t nc = 0, off = 0;
    for (size_t k = 0; k < ng; k++) {
        const vmr_fit_group *g = &G.g[k];
        double ps = vmr_model_pstar(p, g->T);
        out->group[k].p0 = g->p0;
        out->group[k].T = g->T;
        out->group[k].pstar = ps;
        if (!(g->p0 > p->p0m && g->p0 < ps) || g->n < 3) {
            out->group[k].status = VMR_FIT_OUTSIDE;
            continue;
        }
        out->group[k].status = VMR_FIT_USED;
        double *s = buf + off, *gg = buf + (d->n + 1) + off, *ge = buf + 2 * (d->n + 1) + off;
        for (size_t i = 0; i < g->n; i++) {
            const vmr_fit_row *r = &d->row[g->idx[i]];
            s[i] = r->sigma;
            gg[i] = r->gdot;
            ge[i] = r->gdot_err;
        }
        out->curve[nc++] =
            (vmr_fit_curve){g->p0, g->T, g->n, s, gg, vmr_fit_errors_or_null(ge, g->n)};
        off += g->n;
    }
    vmr_fit_groups_free(&G);
    out->ncurves = nc;
    out->stage = VMR_FIT_FSTAR_CURVES;
    if (nc == 0)
        return vmr_fail(VMR_ERR_INVALID, "fstar: no stress-controlled curve inside (p0m, p0*)");
    vmr_model_params base = *p;
    base.sigma_star = NAN;
    rc = vmr_fit_fstar(&base, out->curve, nc, o->fix_delta, &out->fit);
    if (rc)
        return rc;
    p->delta = out->fit.delta;
    if (isnan(o->fix_delta))
        err->delta = out->fit.delta_err;
    out->stage = VMR_FIT_FSTAR_DELTA;
    if (nc >= 2) {
        double *kp = malloc(2 * nc * sizeof *kp);
        if (!kp)
            return vmr_fail(VMR_ERR_NOMEM, "kappa fit: out of memory");
        double *kT = kp + nc;
        for (size_t k = 0; k < nc; k++) {
            kp[k] = out->curve[k].p0;
            kT[k] = out->curve[k].T;
        }
        rc = vmr_fit_kappa(kp, kT, out->fit.sigma_star, out->fit.sigma_star_err, nc, p->p0m,
                           &out->kappa);
        free(kp);
        if (rc)
            return rc;
        p->kappa = out->kappa.par[0];
        err->kappa = out->kappa.err[0];
        out->sigma_star_mode = VMR_FIT_SIGMA_STAR_KAPPA;
    } else {
        p->sigma_star = out->fit.sigma_star[0];
        err->sigma_star = out->fit.sigma_star_err[0];
        out->sigma_star_mode = VMR_FIT_SIGMA_STAR_CONSTANT;
    }
    out->stage = VMR_FIT_FSTAR_KAPPA;
    return VMR_OK;
}

void vmr_fit_fstar_run_result_free(vmr_fit_fstar_run_result *r)
{
    if (!r)
        return;
    free(r->group);
    free(r->curve);
    free(r->buf);
    vmr_fit_fstar_result_free(&r->fit);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ */
/* Relaxation times                                                    */
/* ------------------------------------------------------------------ */

void vmr_fit_tau_opts_default(vmr_fit_tau_opts *o)
{
    o->fix_alpha = o->fix_p0m = NAN;
    o->set_model = 0;
    o->include_unsteady = 0;
}

int vmr_fit_tau_run(const double *p0, const double *T, const double *tau, const double *tau_err,
                    size_t n, const vmr_fit_data *flow, const vmr_fit_tau_opts *o,
                    vmr_model_params *p, vmr_model_params *err, vmr_fit_tau_result *out)
{
    if (!o || !p || !err || !out || (n > 0 && (!p0 || !T || !tau)))
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_tau_run: NULL argument");
    memset(out, 0, sizeof *out);
    if (n == 0)
        return vmr_fail(VMR_ERR_INVALID, "tau: no row with a relaxation time to fit");
    /* the errors of the rows, NaN where unknown (a copy: tau_err may be NULL) */
    double *te = malloc(4 * n * sizeof *te);
    out->gdot_c = malloc(n * sizeof *out->gdot_c);
    if (!te || !out->gdot_c) {
        free(te);
        return vmr_fail(VMR_ERR_NOMEM, "tau: out of memory");
    }
    double *mx = te + n, *my = te + 2 * n, *me = te + 3 * n;
    out->n = n;
    for (size_t i = 0; i < n; i++) {
        te[i] = tau_err ? tau_err[i] : NAN;
        out->gdot_c[i] = NAN;
    }
    int rc = vmr_fit_tau(p0, tau, vmr_fit_errors_or_null(te, n), n, o->fix_alpha, o->fix_p0m,
                         &out->fit);
    if (rc)
        goto done;
    if (o->set_model)
        set_alpha_p0m(p, err, &out->fit);
    out->stage = VMR_FIT_TAU_POWERLAW;
    /* gdot_c of the rate-controlled curve at each p0 (and T when known). */
    size_t nm = 0;
    if (flow && flow->n > 0) {
        vmr_fit_groups G;
        if ((rc = vmr_fit_group_rows(flow, VMR_FIT_RATE, o->include_unsteady, &G)) != VMR_OK)
            goto done;
        double *gx = malloc(2 * flow->n * sizeof *gx), *sy = gx ? gx + flow->n : NULL;
        for (size_t i = 0; i < n && gx; i++) {
            for (size_t k = 0; k < G.n; k++) {
                const vmr_fit_group *g = &G.g[k];
                if (g->p0 != p0[i] || (T[i] >= 0 && g->T != T[i]) || g->n < 2)
                    continue;
                for (size_t j = 0; j < g->n; j++) {
                    gx[j] = flow->row[g->idx[j]].gdot;
                    sy[j] = flow->row[g->idx[j]].sigma;
                }
                double gcv;
                if (vmr_fit_jump_rate(gx, sy, g->n, &gcv, NULL) == VMR_OK) {
                    out->gdot_c[i] = gcv;
                    mx[nm] = 1.0 / gcv;
                    my[nm] = tau[i];
                    me[nm] = te[i];
                    nm++;
                }
                break;
            }
        }
        free(gx);
        vmr_fit_groups_free(&G);
        out->matched = 1;
        out->nmatch = nm;
        if (nm >= 3) {
            rc = vmr_fit_line(mx, my, vmr_fit_errors_or_null(me, nm), nm, &out->line);
            if (rc)
                goto done;
            out->has_line = 1;
        }
    }
    out->stage = VMR_FIT_TAU_LINE;
done:
    free(te);
    return rc;
}

void vmr_fit_tau_result_free(vmr_fit_tau_result *r)
{
    if (!r)
        return;
    free(r->gdot_c);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ */
/* Classification of measured curves                                   */
/* ------------------------------------------------------------------ */

void vmr_fit_classify_opts_default(vmr_fit_classify_opts *o)
{
    o->control = VMR_FIT_ANY;
    o->include_unsteady = 0;
    vmr_fit_class_opts_default(&o->cls);
}

int vmr_fit_classify_run(const vmr_fit_data *d, const vmr_fit_classify_opts *o,
                         vmr_fit_classify_result *out)
{
    if (!d || !o || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_classify_run: NULL argument");
    memset(out, 0, sizeof *out);
    const vmr_fit_class_opts *co = &o->cls;
    int has_ctrl = 0;
    for (size_t i = 0; i < d->n; i++)
        has_ctrl |= d->row[i].control != VMR_FIT_ANY;
    int controls[2], nctl = 0;
    if (o->control != VMR_FIT_ANY)
        controls[nctl++] = o->control;
    else {
        controls[nctl++] = VMR_FIT_RATE;
        if (has_ctrl) /* rows without a control column are rate-controlled */
            controls[nctl++] = VMR_FIT_STRESS;
    }
    size_t cap = 0;
    int rc = VMR_OK;
    for (int k = 0; k < nctl && rc == VMR_OK; k++) {
        const int ctl = controls[k], stress = ctl == VMR_FIT_STRESS;
        vmr_fit_groups G;
        if ((rc = vmr_fit_group_rows(d, ctl, o->include_unsteady, &G)) != VMR_OK)
            break;
        if (out->n + G.n > cap) {
            size_t nc = out->n + G.n;
            vmr_fit_classified *ncv = realloc(out->curve, (nc ? nc : 1) * sizeof *ncv);
            if (!ncv) {
                vmr_fit_groups_free(&G);
                rc = vmr_fail(VMR_ERR_NOMEM, "classification: out of memory");
                break;
            }
            out->curve = ncv;
            cap = nc;
        }
        for (size_t q = 0; q < G.n && rc == VMR_OK; q++) {
            size_t n = G.g[q].n;
            double *x = malloc(3 * (n ? n : 1) * sizeof *x);
            if (!x) {
                rc = vmr_fail(VMR_ERR_NOMEM, "classification: out of memory");
                break;
            }
            double *y = x + n, *e = y + n;
            for (size_t i = 0; i < n; i++) {
                const vmr_fit_row *r = &d->row[G.g[q].idx[i]];
                x[i] = stress ? r->sigma : r->gdot;
                y[i] = stress ? r->gdot : r->sigma;
                e[i] = stress ? r->gdot_err : r->sigma_err;
            }
            vmr_fit_classified *c = &out->curve[out->n];
            memset(c, 0, sizeof *c);
            c->p0 = G.g[q].p0;
            c->T = G.g[q].T;
            c->control = ctl;
            int st = vmr_fit_classify(x, y, vmr_fit_errors_or_null(e, n), n, stress, co, &c->c);
            free(x);
            if (st == VMR_ERR_INVALID && n > 0 && co->dst_slope > 1.0 + co->newtonian_tol) {
                c->status = VMR_FIT_TOO_FEW;
                keep_detail(c->detail);
                out->n++;
                continue;
            }
            if (st) {
                rc = st;
                break;
            }
            c->status = VMR_FIT_USED;
            out->n++;
            out->nused++;
        }
        vmr_fit_groups_free(&G);
    }
    if (rc == VMR_OK && out->nused == 0)
        rc = vmr_fail(VMR_ERR_INVALID,
                      "no curve with at least 2 usable points (steady, gdot > 0, sigma > 0)");
    return rc;
}

void vmr_fit_classify_result_free(vmr_fit_classify_result *r)
{
    if (!r)
        return;
    free(r->curve);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ */
/* All steps                                                           */
/* ------------------------------------------------------------------ */

static const char *const step_names[VMR_FIT_STEP_COUNT] = {"liquid", "hb", "fstar", "tau"};

const char *vmr_fit_step_name(int step)
{
    return step >= 0 && step < VMR_FIT_STEP_COUNT ? step_names[step] : NULL;
}

void vmr_fit_all_opts_default(vmr_fit_all_opts *o)
{
    vmr_fit_liquid_opts_default(&o->liquid);
    vmr_fit_hb_opts_default(&o->hb);
    vmr_fit_fstar_opts_default(&o->fstar);
    vmr_fit_tau_opts_default(&o->tau);
}

int vmr_fit_status_skippable(int status)
{
    return status == VMR_ERR_INVALID || status == VMR_ERR_NOTFOUND || status == VMR_ERR_FORMAT;
}

int vmr_fit_all_run(const vmr_fit_data *d, const vmr_fit_relax_data *relax,
                    const vmr_fit_all_opts *o, vmr_model_params *p, vmr_model_params *err,
                    vmr_fit_all_result *out)
{
    if (!d || !o || !p || !err || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_all_run: NULL argument");
    memset(out, 0, sizeof *out);
    for (int k = 0; k < VMR_FIT_STEP_COUNT; k++)
        out->status[k] = -1;
    /* the liquid branch, then the solid one, on the rate-controlled rows */
    vmr_fit_liquid_opts lo = o->liquid;
    lo.control = VMR_FIT_RATE;
    vmr_fit_hb_opts ho = o->hb;
    ho.control = VMR_FIT_RATE;
    ho.automatic = 1;
    vmr_fit_fstar_opts fo = o->fstar;
    fo.control = VMR_FIT_STRESS;
    for (int step = 0; step < VMR_FIT_STEP_COUNT; step++) {
        int rc;
        switch (step) {
        case VMR_FIT_STEP_LIQUID: rc = vmr_fit_liquid_run(d, &lo, p, err, &out->liquid); break;
        case VMR_FIT_STEP_HB: rc = vmr_fit_hb_run(d, &ho, p, err, &out->hb); break;
        case VMR_FIT_STEP_FSTAR: rc = vmr_fit_fstar_run(d, &fo, p, err, &out->fstar); break;
        default:
            if (!relax)
                continue;
            rc = vmr_fit_tau_run(relax->p0, relax->T, relax->tau, relax->tau_err, relax->n, d,
                                 &o->tau, p, err, &out->tau);
            break;
        }
        out->status[step] = rc;
        if (rc != VMR_OK)
            keep_detail(out->detail[step]);
        if (rc == VMR_OK)
            out->fitted++;
        else if (!vmr_fit_status_skippable(rc))
            return rc;
    }
    if (out->fitted == 0)
        return vmr_fail(VMR_ERR_INVALID, "no step could be fitted");
    return VMR_OK;
}

void vmr_fit_all_result_free(vmr_fit_all_result *r)
{
    if (!r)
        return;
    vmr_fit_liquid_result_free(&r->liquid);
    vmr_fit_hb_result_free(&r->hb);
    vmr_fit_fstar_run_result_free(&r->fstar);
    vmr_fit_tau_result_free(&r->tau);
    memset(r, 0, sizeof *r);
}
