/* Flow curves of the constitutive model: grids and plot windows, the scan
 * of a curve for its slopes, turning points and class, and the rate-
 * controlled solutions with their ramp branches. */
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
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>

#include "gsl_quiet.h"
#include "internal.h"
#include "model_internal.h"

int vmr_model_log_grid(double lo, double hi, size_t n, double *out)
{
    if (!(lo > 0 && hi > 0) || !isfinite(lo) || !isfinite(hi))
        return vmr_fail(VMR_ERR_INVALID, "log grid needs finite positive ends (got %g, %g)", lo,
                        hi);
    if (n == 0 || !out)
        return vmr_fail(VMR_ERR_INVALID, "log grid needs at least one point");
    double a = log(lo), b = log(hi);
    for (size_t i = 0; i < n; i++)
        out[i] = n == 1 ? lo : exp(a + (b - a) * (double)i / (double)(n - 1));
    if (n > 1)
        out[n - 1] = hi;
    return VMR_OK;
}

int vmr_model_gdot_window(const vmr_model_point *pts, size_t ncurve, size_t npts,
                          double decades, double *gmin, double *gmax)
{
    if (!pts || !gmin || !gmax || ncurve == 0 || npts == 0 || !(decades >= 0))
        return vmr_fail(VMR_ERR_INVALID, "gdot window: no curves");
    /* In log10 gdot through log_gdot, since gdot itself can underflow. */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < ncurve; k++) {
        const vmr_model_point *c = pts + k * npts;
        double smin = INFINITY, start = NAN;
        for (size_t i = 0; i < npts; i++) {
            double lg = c[i].log_gdot / log(10.0);
            if (!(c[i].gdot > 0) || !isfinite(lg))
                continue;
            if (c[i].sigma < smin) {
                smin = c[i].sigma;
                start = lg;
            }
            if (lg > hi)
                hi = lg;
        }
        if (isfinite(start) && start < lo)
            lo = start;
    }
    if (!isfinite(lo) || !isfinite(hi))
        return vmr_fail(VMR_ERR_INVALID, "gdot window: no curve flows");
    lo -= decades;
    hi += 0.1 * decades;
    if (!(hi > lo))
        hi = lo + 1.0;
    *gmin = pow(10.0, lo);
    *gmax = pow(10.0, hi);
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Scanning a curve: slopes, turning points, classification            */
/* ------------------------------------------------------------------ */

#define SCAN_STEP 0.4   /* grid spacing in ln x, x = (sigma/sigma*)^delta */
#define SCAN_MAX 2000
#define F_LOW 1e-4      /* the scan starts where f = F_LOW ... */
#define Q_HIGH 1e-9     /* ... and ends where 1 - f = Q_HIGH (or above 4 sigma_y) */

/* Scan range in ln sigma for a MIX state. */
static void scan_range(const mstate *st, double *lo, double *hi)
{
    const vmr_model_params *p = st->p;
    double xa = vmr_mform_inverse(p->f_form, F_LOW, 1.0 - F_LOW);
    double xb = vmr_mform_inverse(p->f_form, 1.0 - Q_HIGH, Q_HIGH);
    *lo = st->lnsstar + log(xa) / p->delta;
    *hi = st->lnsstar + log(xb) / p->delta;
    if (st->sy > 0) {
        double ly = log(4.0 * st->sy);
        if (ly > *hi)
            *hi = ly;
    }
}

int vmr_model_stress_window(const vmr_model_params *p, double p0, double T, double *lo,
                            double *hi)
{
    mstate st;
    int rc = vmr_mstate_init(&st, p, p0, T);
    if (rc)
        return rc;
    double a, b;
    if (st.mode == MODE_MIX) {
        scan_range(&st, &a, &b);
    } else if (st.mode == MODE_SOLID && st.sy > 0) {
        a = log(st.sy) - log(10.0);
        b = log(st.sy) + log(100.0);
    } else {
        a = log(1e-5);
        b = 0.0;
    }
    *lo = exp(a);
    *hi = exp(b);
    return VMR_OK;
}

typedef struct hfun {
    mstate *st;
    int err;
    double lns, u, H; /* last point, to predict the next one */
} hfun;

/* H(ln sigma) for the minimiser and root finder; errors are remembered. */
static double h_of_lns(double lns, void *vp)
{
    hfun *w = vp;
    mpoint pt;
    double guess = isfinite(w->u) ? w->u + w->H * (lns - w->lns) : NAN;
    if (vmr_mstate_solve_guess(w->st, lns, guess, &pt) != VMR_OK) {
        w->err = 1;
        return NAN;
    }
    w->lns = lns;
    w->u = pt.u;
    w->H = pt.H;
    return pt.H;
}

/* Minimum of H in [a, b] around the grid minimum m. */
static int refine_min(mstate *st, double a, double m, double b, double hm, double *at,
                      double *val)
{
    hfun w = {st, 0, NAN, NAN, NAN};
    gsl_function F = {h_of_lns, &w};
    double ha = h_of_lns(a, &w), hb = h_of_lns(b, &w);
    *at = m;
    *val = hm;
    if (w.err)
        return VMR_ERR_NOCONV;
    if (!(hm < ha && hm < hb))
        return VMR_OK;
    gsl_min_fminimizer *mz = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!mz)
        return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the minimiser");
    int rc = VMR_OK;
    if (gsl_min_fminimizer_set_with_values(mz, &F, m, hm, a, ha, b, hb) == GSL_SUCCESS) {
        for (int it = 0; it < 100; it++) {
            if (gsl_min_fminimizer_iterate(mz) != GSL_SUCCESS || w.err)
                break;
            double lo = gsl_min_fminimizer_x_lower(mz), hi = gsl_min_fminimizer_x_upper(mz);
            if (gsl_min_test_interval(lo, hi, 1e-7, 0.0) == GSL_SUCCESS)
                break;
        }
        if (!w.err) {
            *at = gsl_min_fminimizer_x_minimum(mz);
            *val = gsl_min_fminimizer_f_minimum(mz);
        }
    }
    if (w.err)
        rc = vmr_fail(VMR_ERR_NOCONV, "model: no convergence while minimising the slope");
    gsl_min_fminimizer_free(mz);
    return rc;
}

/* Root of H (a turning point) in [a, b] where H changes sign. */
static int refine_root(mstate *st, double a, double b, double *root)
{
    hfun w = {st, 0, NAN, NAN, NAN};
    gsl_function F = {h_of_lns, &w};
    int rc = vmr_model_brent(&F, a, b, 200, 1e-13, &w.err, root);
    if (rc == VMR_ERR_NOTFOUND)
        return vmr_fail(VMR_ERR_NOCONV, "model: turning point not bracketed");
    if (rc == VMR_ERR_NOCONV)
        return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for a turning point");
    return rc;
}

static int add_turn(vmr_model_class_info *ci, double lns)
{
    if (ci->n_turn >= VMR_MODEL_MAX_TURN)
        return 0;
    ci->sigma_turn[ci->n_turn++] = lns; /* ln sigma for now */
    return 1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int vmr_mstate_classify(mstate *st, const scan_opts *opt, vmr_model_class_info *ci)
{
    memset(ci, 0, sizeof *ci);
    ci->sigma_at = NAN;
    const vmr_model_params *p = st->p;
    if (st->mode == MODE_LIQUID) {
        ci->cls = VMR_MODEL_NEWTONIAN;
        ci->G_max = 1.0;
        ci->H_min = 1.0;
        return VMR_OK;
    }
    if (st->mode == MODE_SOLID) {
        /* sigma = sigma_s: the slope n gdot^n B / sigma_s only approaches n. */
        ci->cls = VMR_MODEL_NEWTONIAN;
        ci->G_max = p->n;
        ci->H_min = 1.0 / p->n;
        return VMR_OK;
    }
    double a, b;
    scan_range(st, &a, &b);
    double step = SCAN_STEP / p->delta;
    size_t K = (size_t)ceil((b - a) / step) + 1;
    if (K > SCAN_MAX)
        K = SCAN_MAX;
    if (K < 8)
        K = 8;
    double *ls = malloc(2 * K * sizeof *ls);
    if (!ls)
        return vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
    double *H = ls + K;
    int rc = VMR_OK;
    size_t imin = 0, k_done = K;
    double u_prev = NAN, h_prev = NAN;
    for (size_t i = 0; i < K; i++) {
        mpoint pt;
        ls[i] = a + (b - a) * (double)i / (double)(K - 1);
        double guess = i > 0 ? u_prev + h_prev * (ls[i] - ls[i - 1]) : NAN;
        rc = vmr_mstate_solve_guess(st, ls[i], guess, &pt);
        if (rc)
            goto out;
        u_prev = pt.u;
        h_prev = pt.H;
        H[i] = pt.H;
        if (H[i] < H[imin])
            imin = i;
        if (opt->early_exit && H[i] < 0) {
            k_done = i + 1;
            break;
        }
    }
    if (opt->early_exit && H[imin] < 0) {
        ci->cls = VMR_MODEL_DST;
        ci->G_max = INFINITY;
        ci->H_min = H[imin];
        ci->sigma_at = exp(ls[imin]);
        goto out;
    }
    /* Global minimum of the slope, refined between the grid neighbours. */
    double at = ls[imin], hmin = H[imin];
    if (imin > 0 && imin + 1 < k_done) {
        rc = refine_min(st, ls[imin - 1], ls[imin], ls[imin + 1], H[imin], &at, &hmin);
        if (rc)
            goto out;
    }
    ci->H_min = hmin;
    ci->sigma_at = exp(at);
    if (opt->find_turns) {
        for (size_t i = 1; i < K; i++) {
            if ((H[i - 1] < 0) != (H[i] < 0)) {
                double r;
                rc = refine_root(st, ls[i - 1], ls[i], &r);
                if (rc)
                    goto out;
                add_turn(ci, r);
            } else if (H[i - 1] > 0 && i + 1 < K && H[i] > 0 && H[i] < H[i - 1] &&
                       H[i] <= H[i + 1]) {
                /* A dip between grid points may still cross zero. */
                double m, hm;
                rc = refine_min(st, ls[i - 1], ls[i], ls[i + 1], H[i], &m, &hm);
                if (rc)
                    goto out;
                if (hm < 0) {
                    double r1, r2;
                    rc = refine_root(st, ls[i - 1], m, &r1);
                    if (rc == VMR_OK)
                        rc = refine_root(st, m, ls[i + 1], &r2);
                    if (rc)
                        goto out;
                    add_turn(ci, r1);
                    add_turn(ci, r2);
                    if (hm < ci->H_min) {
                        ci->H_min = hm;
                        ci->sigma_at = exp(m);
                    }
                }
            }
        }
        qsort(ci->sigma_turn, ci->n_turn, sizeof(double), cmp_double);
        for (size_t k = 0; k < ci->n_turn; k++) {
            mpoint pt;
            rc = vmr_mstate_solve(st, ci->sigma_turn[k], &pt);
            if (rc)
                goto out;
            ci->sigma_turn[k] = exp(pt.lns);
            ci->gdot_turn[k] = exp(pt.u);
        }
    }
    if (ci->H_min <= 0 || ci->n_turn > 0) {
        ci->cls = VMR_MODEL_DST;
        ci->G_max = INFINITY;
    } else {
        double g = 1.0 / ci->H_min;
        ci->G_max = g > 1.0 ? g : 1.0; /* the liquid limit sigma -> 0 has slope 1 */
        ci->cls = ci->G_max > 1.0 + VMR_MODEL_CST_TOL ? VMR_MODEL_CST : VMR_MODEL_NEWTONIAN;
    }
out:
    free(ls);
    return rc;
}

/* The public computations at one (p0, T): check the inputs (who names the
 * caller), run fn on the state with GSL's abort handler off, free the solvers. */
int vmr_mstate_run(const vmr_model_params *p, double p0, double T, void *out, const char *who,
                  int (*fn)(mstate *st, void *out))
{
    mstate st;
    int rc = vmr_mstate_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", who);
    vmr_gsl_quiet_begin();
    rc = fn(&st, out);
    vmr_gsl_quiet_end();
    vmr_mstate_free(&st);
    return rc;
}

/* Full classification, with every turning point. */
int vmr_mstate_classify_full(mstate *st, void *ci)
{
    scan_opts opt = {1, 0};
    return vmr_mstate_classify(st, &opt, ci);
}

int vmr_model_classify(const vmr_model_params *p, double p0, double T, vmr_model_class_info *out)
{
    return vmr_mstate_run(p, p0, T, out, "vmr_model_classify", vmr_mstate_classify_full);
}

/* ------------------------------------------------------------------ */
/* Rate control                                                        */
/* ------------------------------------------------------------------ */

typedef struct gfun {
    mstate *st;
    double target; /* ln gdot */
    int err;
} gfun;

static double g_of_lns(double lns, void *vp)
{
    gfun *w = vp;
    mpoint pt;
    if (vmr_mstate_solve(w->st, lns, &pt) != VMR_OK) {
        w->err = 1;
        return NAN;
    }
    return pt.u - w->target;
}

/* Stress on the monotonic piece [a, b] (ln sigma; either end may be infinite)
 * where ln gdot = target; NaN if the piece does not reach it. */
int vmr_mpiece_solve(mstate *st, double a, double b, double ua, double ub, double target,
                       double *lns_out)
{
    *lns_out = NAN;
    int inc = ub > ua;
    double lo = inc ? ua : ub, hi = inc ? ub : ua;
    if (!(target >= lo && target <= hi))
        return VMR_OK;
    gfun w = {st, target, 0};
    int open_a = isinf(a), open_b = isinf(b);
    if (open_a && open_b) {
        /* the whole curve: start around the stress of the liquid branch */
        double mid = target + (isfinite(st->lneta) ? st->lneta : 0.0);
        a = mid - 1.0;
        b = mid + 1.0;
    } else if (open_a) {
        a = b - 1.0;
    } else if (open_b) {
        b = a + 1.0;
    }
    /* Move open ends outward until the target is passed. */
    double stepsz = 1.0;
    for (int it = 0; open_a && it < 200; it++) {
        double g = g_of_lns(a, &w);
        if (w.err)
            return VMR_ERR_NOCONV;
        if ((inc && g <= 0) || (!inc && g >= 0))
            break;
        stepsz *= 2;
        a -= stepsz;
    }
    stepsz = 1.0;
    for (int it = 0; open_b && it < 200; it++) {
        double g = g_of_lns(b, &w);
        if (w.err)
            return VMR_ERR_NOCONV;
        if ((inc && g >= 0) || (!inc && g <= 0))
            break;
        stepsz *= 2;
        b += stepsz;
    }
    double ga = g_of_lns(a, &w), gb = g_of_lns(b, &w);
    if (w.err)
        return vmr_fail(VMR_ERR_NOCONV, "model: rate solve failed");
    if (ga == 0) {
        *lns_out = a;
        return VMR_OK;
    }
    if (gb == 0) {
        *lns_out = b;
        return VMR_OK;
    }
    if ((ga < 0) == (gb < 0))
        return VMR_OK;
    gsl_function F = {g_of_lns, &w};
    double r;
    int rc = vmr_model_brent(&F, a, b, 200, 1e-14, &w.err, &r);
    if (rc == VMR_ERR_NOMEM)
        return rc;
    if (rc)
        return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for sigma at gdot = %g",
                        exp(target));
    *lns_out = r;
    return VMR_OK;
}

int vmr_mpieces_make(mstate *st, const vmr_model_class_info *ci, pieces *pc)
{
    memset(pc, 0, sizeof *pc);
    pc->n = ci->n_turn + 1;
    for (size_t j = 0; j < pc->n; j++) {
        pc->a[j] = j == 0 ? -INFINITY : log(ci->sigma_turn[j - 1]);
        pc->b[j] = j + 1 == pc->n ? INFINITY : log(ci->sigma_turn[j]);
        pc->ua[j] = j == 0 ? -INFINITY : log(ci->gdot_turn[j - 1]);
        pc->ub[j] = j + 1 == pc->n ? INFINITY : log(ci->gdot_turn[j]);
        pc->inc[j] = (j % 2) == 0;
        if (!pc->inc[j]) {
            /* decreasing pieces run from +inf-like to -inf-like only at open ends */
            if (j == 0)
                pc->ua[j] = INFINITY;
            if (j + 1 == pc->n)
                pc->ub[j] = -INFINITY;
        }
    }
    if (st->mode == MODE_SOLID && st->sy > 0) {
        /* no flow below the yield stress: the curve starts at sigma_y */
        pc->a[0] = log(st->sy);
    }
    return VMR_OK;
}

/* All stresses at ln gdot = target, increasing, with stability flags. */
static int rate_solutions(mstate *st, const pieces *pc, double target, double *sig, int *stab,
                          size_t *piece, size_t *ns)
{
    *ns = 0;
    if (st->mode != MODE_MIX) {
        double g = exp(target);
        sig[0] = st->mode == MODE_LIQUID ? exp(st->lneta + target)
                                         : st->sy + st->p->B * pow(g, st->p->n);
        stab[0] = 1;
        piece[0] = 0;
        *ns = 1;
        return VMR_OK;
    }
    for (size_t j = 0; j < pc->n; j++) {
        double r;
        int rc = vmr_mpiece_solve(st, pc->a[j], pc->b[j], pc->ua[j], pc->ub[j], target, &r);
        if (rc)
            return rc;
        if (isnan(r))
            continue;
        sig[*ns] = exp(r);
        stab[*ns] = pc->inc[j];
        piece[*ns] = j;
        (*ns)++;
    }
    return VMR_OK;
}

/* Stress followed by a rate ramp (up: increasing rates) through the
 * solutions of r, piece[] naming the piece of each: stay on the current
 * stable piece while it exists, otherwise jump to the nearest stable
 * solution in the direction of the ramp, else to the outermost one. */
static void rate_ramp(const vmr_model_ratecurve *r, const size_t *piece, int up, double *out)
{
    const size_t none = (size_t)-1, m = r->max_sol;
    size_t cur = none;
    double last = 0.0;
    for (size_t step = 0; step < r->n; step++) {
        size_t i = up ? step : r->n - 1 - step, ns = r->nsol[i], pick = none;
        const double *sig = r->sigma + i * m;
        const int *stb = r->stable + i * m;
        const size_t *pcs = piece + i * m;
        for (size_t k = 0; k < ns; k++)
            if (stb[k] && pcs[k] == cur)
                pick = k;
        /* Solutions are in increasing stress: scan them in the ramp's direction. */
        for (size_t j = 0; j < ns && pick == none; j++) {
            size_t k = up ? j : ns - 1 - j;
            if (stb[k] && (cur == none || (up ? sig[k] >= last : sig[k] <= last)))
                pick = k;
        }
        for (size_t j = 0; j < ns && pick == none; j++) {
            size_t k = up ? ns - 1 - j : j;
            if (stb[k])
                pick = k;
        }
        out[i] = pick == none ? NAN : sig[pick];
        if (pick != none) {
            cur = pcs[pick];
            last = sig[pick];
        }
    }
}

void vmr_model_ratecurve_free(vmr_model_ratecurve **rc)
{
    if (!rc || !*rc)
        return;
    vmr_model_ratecurve *r = *rc;
    free(r->gdot);
    free(r->nsol);
    free(r->sigma);
    free(r->stable);
    free(r->sigma_up);
    free(r->sigma_down);
    free(r);
    *rc = NULL;
}

int vmr_model_flowcurve_rate(const vmr_model_params *p, double p0, double T,
                             const double *gdot, size_t n, vmr_model_ratecurve **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_rate: NULL output");
    *out = NULL;
    mstate st;
    int rc = vmr_mstate_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (n == 0 || !gdot)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_rate: no rates");
    for (size_t i = 0; i < n; i++) {
        if (!(gdot[i] > 0) || !isfinite(gdot[i]))
            return vmr_fail(VMR_ERR_INVALID, "gdot[%zu] must be finite and > 0 (got %g)", i,
                            gdot[i]);
        if (i > 0 && !(gdot[i] > gdot[i - 1]))
            return vmr_fail(VMR_ERR_INVALID, "rates must increase (gdot[%zu] = %g)", i, gdot[i]);
    }
    vmr_model_ratecurve *r = calloc(1, sizeof *r);
    if (!r)
        return vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
    vmr_gsl_quiet_begin();
    vmr_model_class_info ci;
    pieces pc;
    size_t *piece_up = NULL;
    rc = vmr_mstate_classify_full(&st, &ci);
    if (rc)
        goto done;
    vmr_mpieces_make(&st, &ci, &pc);
    r->n = n;
    r->max_sol = pc.n;
    r->n_turn = ci.n_turn;
    memcpy(r->sigma_turn, ci.sigma_turn, sizeof ci.sigma_turn);
    memcpy(r->gdot_turn, ci.gdot_turn, sizeof ci.gdot_turn);
    r->gdot = malloc(n * sizeof *r->gdot);
    r->nsol = calloc(n, sizeof *r->nsol);
    r->sigma = malloc(n * pc.n * sizeof *r->sigma);
    r->stable = calloc(n * pc.n, sizeof *r->stable);
    r->sigma_up = malloc(n * sizeof *r->sigma_up);
    r->sigma_down = malloc(n * sizeof *r->sigma_down);
    piece_up = malloc(n * pc.n * sizeof *piece_up);
    if (!r->gdot || !r->nsol || !r->sigma || !r->stable || !r->sigma_up || !r->sigma_down ||
        !piece_up) {
        rc = vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        r->gdot[i] = gdot[i];
        double *sig = r->sigma + i * pc.n;
        for (size_t k = 0; k < pc.n; k++)
            sig[k] = NAN;
        rc = rate_solutions(&st, &pc, log(gdot[i]), sig, r->stable + i * pc.n,
                            piece_up + i * pc.n, &r->nsol[i]);
        if (rc)
            goto done;
    }
    rate_ramp(r, piece_up, 1, r->sigma_up);
    rate_ramp(r, piece_up, 0, r->sigma_down);
done:
    free(piece_up);
    vmr_gsl_quiet_end();
    vmr_mstate_free(&st);
    if (rc)
        vmr_model_ratecurve_free(&r);
    *out = r;
    return rc;
}
