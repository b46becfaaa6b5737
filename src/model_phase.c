/* The DST region, its end, Tc and the (T, p0) phase diagram of the
 * constitutive model. */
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

/* ------------------------------------------------------------------ */
/* DST region in the (p0, sigma) plane                                 */
/* ------------------------------------------------------------------ */

static int dst_state(mstate *st, void *out)
{
    vmr_model_dst *d = out;
    vmr_model_class_info ci;
    d->p0 = st->p0;
    d->T = st->T;
    d->dst = 0;
    d->sigma_lo = d->sigma_hi = d->gdot_lo = d->gdot_hi = NAN;
    d->sigma_up_to = d->sigma_down_to = NAN;
    d->delta_sigma = d->delta_sigma_down = 0.0;
    int rc = vmr_mstate_classify_full(st, &ci);
    if (rc)
        return rc;
    if (ci.n_turn < 2)
        return VMR_OK;
    pieces pc;
    vmr_mpieces_make(st, &ci, &pc);
    d->dst = 1;
    d->sigma_lo = ci.sigma_turn[0];
    d->sigma_hi = ci.sigma_turn[1];
    d->gdot_lo = ci.gdot_turn[0];
    d->gdot_hi = ci.gdot_turn[1];
    /* Up-ramp: from the end of the liquid branch to the first stable piece above. */
    for (size_t j = 2; j < pc.n; j += 2) {
        double r;
        rc = vmr_mpiece_solve(st, pc.a[j], pc.b[j], pc.ua[j], pc.ub[j], log(d->gdot_lo), &r);
        if (rc)
            return rc;
        if (!isnan(r)) {
            d->sigma_up_to = exp(r);
            break;
        }
    }
    /* Down-ramp: from the start of the solid branch down to the liquid branch. */
    {
        double r;
        rc = vmr_mpiece_solve(st, pc.a[0], pc.b[0], pc.ua[0], pc.ub[0], log(d->gdot_hi), &r);
        if (rc)
            return rc;
        d->sigma_down_to = exp(r);
    }
    d->delta_sigma = d->sigma_up_to - d->sigma_lo;
    d->delta_sigma_down = d->sigma_hi - d->sigma_down_to;
    return VMR_OK;
}

int vmr_model_dst_at(const vmr_model_params *p, double p0, double T, vmr_model_dst *out)
{
    return vmr_mstate_run(p, p0, T, out, "vmr_model_dst_at", dst_state);
}

/* Minimum slope H_min(p0): negative with DST, positive without. */
typedef struct pfun {
    const vmr_model_params *p;
    double T;
    int err;
    double sigma_at;
} pfun;

/* Scan-only classification at p0 for the boundary searches, with the looser
 * inner tolerance they can afford; *mode receives the state's mode (may be
 * NULL). Returns 0, or 1 after setting w->err. */
static int classify_at(pfun *w, double p0, int early_exit, vmr_model_class_info *ci, int *mode)
{
    mstate st;
    scan_opts opt = {0, early_exit};
    if (vmr_mstate_init(&st, w->p, p0, w->T) != VMR_OK) {
        w->err = 1;
        return 1;
    }
    if (mode)
        *mode = st.mode;
    st.tol = 1e-12;
    int rc = vmr_mstate_classify(&st, &opt, ci);
    vmr_mstate_free(&st);
    if (rc)
        w->err = 1;
    return rc != VMR_OK;
}

static double hmin_of_p0(double p0, void *vp)
{
    pfun *w = vp;
    vmr_model_class_info ci;
    int mode;
    if (classify_at(w, p0, 0, &ci, &mode))
        return NAN;
    /* Without a mixture the sign is known: always solid-like or always liquid. */
    if (mode != MODE_MIX)
        return mode == MODE_SOLID ? -1.0 : 1.0;
    w->sigma_at = ci.sigma_at;
    return ci.H_min;
}

/* Continuous version for the root finder: the scan-only classification
 * stops early on DST, so use the refined minimum everywhere. */
static int dst_end_bracketed(const vmr_model_params *p, double T, double lo, double hi,
                             double *p0_c, double *sigma_c)
{
    pfun w = {p, T, 0, NAN};
    gsl_function F = {hmin_of_p0, &w};
    double flo = hmin_of_p0(lo, &w), fhi = hmin_of_p0(hi, &w);
    if (w.err)
        return vmr_fail(VMR_ERR_NOCONV, "model: DST boundary: evaluation failed");
    if (!((flo <= 0) && (fhi > 0)))
        return vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change between p0 = %g and %g",
                        lo, hi);
    if (flo == 0) {
        *p0_c = lo;
    } else {
        int rc = vmr_model_brent(&F, lo, hi, 100, 1e-10, &w.err, p0_c);
        if (rc == VMR_ERR_NOMEM)
            return rc;
        if (rc)
            return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for the DST-CST boundary");
    }
    if (sigma_c) {
        hmin_of_p0(*p0_c, &w);
        *sigma_c = w.sigma_at;
    }
    return VMR_OK;
}

int vmr_model_dst_end(const vmr_model_params *p, double T, double p0_lo, double p0_hi,
                      double *p0_c, double *sigma_c)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!(isfinite(p0_lo) && isfinite(p0_hi) && p0_lo < p0_hi))
        return vmr_fail(VMR_ERR_INVALID, "DST boundary: need p0_lo < p0_hi (got %g, %g)", p0_lo,
                        p0_hi);
    if (!(isfinite(T) && T >= 0))
        return vmr_fail(VMR_ERR_INVALID, "T must be finite and >= 0 (got %g)", T);
    if (!p0_c)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_dst_end: NULL output");
    /* Only (p0m, p0*) can hold DST; search for the first change on a grid. */
    double lo = p0_lo > p->p0m ? p0_lo : p->p0m + 1e-9;
    double ps = vmr_model_pstar(p, T);
    double hi = p0_hi < ps ? p0_hi : ps - 1e-9;
    if (!(lo < hi))
        return vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change in [%g, %g]", p0_lo, p0_hi);
    vmr_gsl_quiet_begin();
    pfun w = {p, T, 0, NAN};
    const int K = 64;
    double prev_p = lo, prev = hmin_of_p0(lo, &w);
    rc = VMR_ERR_NOTFOUND;
    for (int k = 1; k <= K && !w.err; k++) {
        double x = lo + (hi - lo) * k / K;
        double v = hmin_of_p0(x, &w);
        if (prev <= 0 && v > 0) {
            rc = dst_end_bracketed(p, T, prev_p, x, p0_c, sigma_c);
            break;
        }
        prev = v;
        prev_p = x;
    }
    if (w.err)
        rc = vmr_fail(VMR_ERR_NOCONV, "model: DST boundary: evaluation failed");
    else if (rc == VMR_ERR_NOTFOUND)
        rc = vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change in [%g, %g] at T = %g", p0_lo,
                      p0_hi, T);
    vmr_gsl_quiet_end();
    return rc;
}

/* ------------------------------------------------------------------ */
/* Phase diagram in the (T, p0) plane                                  */
/* ------------------------------------------------------------------ */

int vmr_model_Tc(const vmr_model_params *p, double *Tc)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    *Tc = NAN;
    if (!isnan(p->pstar))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0* is fixed (pstar = %g), not a function of T",
                        p->pstar);
    if (!(p->c > p->p0m))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0*(0) = c = %g is not above p0m = %g", p->c,
                        p->p0m);
    if (!(p->a > 0 && p->b > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0*(T) does not decrease (a = %g, b = %g)", p->a,
                        p->b);
    /* c [1 - a ln(1 + b T)] = p0m has the closed-form solution below. */
    *Tc = expm1((1.0 - p->p0m / p->c) / p->a) / p->b;
    if (!isfinite(*Tc))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c overflows");
    return VMR_OK;
}

void vmr_model_phase_spec_default(vmr_model_phase_spec *spec)
{
    spec->T_min = 1e-6;
    spec->T_max = 1e-1;
    spec->nT = 200;
    spec->p0_min = 3.75;
    spec->p0_max = 4.10;
    spec->np0 = 200;
}

void vmr_model_phase_free(vmr_model_phase **ph)
{
    if (!ph || !*ph)
        return;
    vmr_model_phase *x = *ph;
    free(x->T);
    free(x->p0);
    free(x->G_max);
    free(x->cls);
    free(x->p0_dst);
    free(x->p0_cst);
    free(x);
    *ph = NULL;
}

/* Indicator for the CST-Newtonian boundary: G_max - (1 + tol). */
static double gexcess_of_p0(double p0, void *vp)
{
    pfun *w = vp;
    vmr_model_class_info ci;
    if (classify_at(w, p0, 1, &ci, NULL))
        return NAN;
    if (ci.cls == VMR_MODEL_DST)
        return 1.0;
    return ci.G_max - (1.0 + VMR_MODEL_CST_TOL);
}

static int cst_end_bracketed(const vmr_model_params *p, double T, double lo, double hi,
                             double *p0_c)
{
    pfun w = {p, T, 0, NAN};
    gsl_function F = {gexcess_of_p0, &w};
    double flo = gexcess_of_p0(lo, &w), fhi = gexcess_of_p0(hi, &w);
    if (w.err || !(flo > 0 && fhi <= 0))
        return VMR_ERR_NOTFOUND;
    int rc = vmr_model_brent(&F, lo, hi, 100, 1e-8, &w.err, p0_c);
    return rc == VMR_ERR_NOTFOUND ? VMR_ERR_NOCONV : rc;
}

int vmr_model_phase_diagram(const vmr_model_params *p, const vmr_model_phase_spec *spec,
                            vmr_model_phase **out)
{
    if (!out || !spec)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_diagram: NULL argument");
    *out = NULL;
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!(spec->T_min > 0 && spec->T_max >= spec->T_min && isfinite(spec->T_max)))
        return vmr_fail(VMR_ERR_INVALID, "phase: need 0 < T_min <= T_max (got %g, %g)",
                        spec->T_min, spec->T_max);
    if (!(isfinite(spec->p0_min) && isfinite(spec->p0_max) && spec->p0_max >= spec->p0_min))
        return vmr_fail(VMR_ERR_INVALID, "phase: need p0_min <= p0_max (got %g, %g)",
                        spec->p0_min, spec->p0_max);
    if (spec->nT < 1 || spec->np0 < 1 || spec->nT > 100000 || spec->np0 > 100000)
        return vmr_fail(VMR_ERR_INVALID, "phase: grid sizes must be in 1..100000 (got %zu, %zu)",
                        spec->nT, spec->np0);
    size_t nT = spec->nT, np = spec->np0;
    vmr_model_phase *ph = calloc(1, sizeof *ph);
    if (!ph)
        return vmr_fail(VMR_ERR_NOMEM, "phase: out of memory");
    ph->nT = nT;
    ph->np0 = np;
    ph->T = malloc(nT * sizeof *ph->T);
    ph->p0 = malloc(np * sizeof *ph->p0);
    ph->G_max = malloc(nT * np * sizeof *ph->G_max);
    ph->cls = malloc(nT * np * sizeof *ph->cls);
    ph->p0_dst = malloc(nT * sizeof *ph->p0_dst);
    ph->p0_cst = malloc(nT * sizeof *ph->p0_cst);
    if (!ph->T || !ph->p0 || !ph->G_max || !ph->cls || !ph->p0_dst || !ph->p0_cst) {
        vmr_model_phase_free(&ph);
        return vmr_fail(VMR_ERR_NOMEM, "phase: out of memory");
    }
    vmr_model_log_grid(spec->T_min, spec->T_max, nT, ph->T);
    for (size_t j = 0; j < np; j++)
        ph->p0[j] = np == 1 ? spec->p0_min
                            : spec->p0_min + (spec->p0_max - spec->p0_min) * (double)j /
                                                 (double)(np - 1);
    if (vmr_model_Tc(p, &ph->Tc) != VMR_OK)
        ph->Tc = NAN;
    vmr_gsl_quiet_begin();
    scan_opts opt = {0, 1};
    mstate st;
    memset(&st, 0, sizeof st);
    for (size_t i = 0; i < nT && rc == VMR_OK; i++) {
        double T = ph->T[i];
        ph->p0_dst[i] = ph->p0_cst[i] = NAN;
        for (size_t j = 0; j < np; j++) {
            vmr_model_class_info ci;
            gsl_root_fsolver *keep = st.rs;
            gsl_root_fdfsolver *keepn = st.rn;
            rc = vmr_mstate_init(&st, p, ph->p0[j], T);
            st.rs = keep;
            st.rn = keepn;
            if (rc)
                break;
            st.tol = 1e-11;
            rc = vmr_mstate_classify(&st, &opt, &ci);
            if (rc)
                break;
            ph->G_max[i * np + j] = ci.G_max;
            ph->cls[i * np + j] = ci.cls;
        }
        if (rc)
            break;
        /* Boundaries: first DST -> non-DST and first CST -> Newtonian change
         * above p0m, refined between the grid points. */
        int found_dst = 0, found_cst = 0;
        for (size_t j = 1; j < np; j++) {
            int c0 = ph->cls[i * np + j - 1], c1 = ph->cls[i * np + j];
            if (ph->p0[j] <= p->p0m)
                continue;
            if (!found_dst && c0 == VMR_MODEL_DST && c1 != VMR_MODEL_DST) {
                double pc;
                double lo = ph->p0[j - 1] > p->p0m ? ph->p0[j - 1] : p->p0m + 1e-12;
                int r2 = dst_end_bracketed(p, T, lo, ph->p0[j], &pc, NULL);
                if (r2 == VMR_OK)
                    ph->p0_dst[i] = pc;
                else if (r2 == VMR_ERR_NOTFOUND)
                    ph->p0_dst[i] = 0.5 * (ph->p0[j - 1] + ph->p0[j]);
                found_dst = 1;
            }
            if (!found_cst && c0 != VMR_MODEL_NEWTONIAN && c1 == VMR_MODEL_NEWTONIAN) {
                double pc = NAN;
                double ps = vmr_model_pstar(p, T);
                if (ps > ph->p0[j - 1] && ps <= ph->p0[j] &&
                    gexcess_of_p0(ps, &(pfun){p, T, 0, NAN}) <= 0 &&
                    gexcess_of_p0(ph->p0[j - 1], &(pfun){p, T, 0, NAN}) > 0) {
                    /* f drops to 0 at p0*: the boundary sits exactly there */
                    pc = ps;
                    ph->p0_cst[i] = pc;
                } else if (cst_end_bracketed(p, T, ph->p0[j - 1], ph->p0[j], &pc) == VMR_OK) {
                    ph->p0_cst[i] = pc;
                } else {
                    ph->p0_cst[i] = 0.5 * (ph->p0[j - 1] + ph->p0[j]);
                }
                found_cst = 1;
            }
        }
        vmr_clear_error();
    }
    vmr_mstate_free(&st);
    vmr_gsl_quiet_end();
    if (rc) {
        vmr_model_phase_free(&ph);
        return rc;
    }
    *out = ph;
    return VMR_OK;
}
