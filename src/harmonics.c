/* Harmonic analysis of an oscillation: per-cycle least-squares harmonics,
 * G', G'', |G*|, tan delta, I3/I1, I5/I1 with errors over cycles
 * (vmrheo/oscillate.h, docs/protocols.md "Oscillatory shear"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_multifit.h>
#include "vmrheo/oscillate.h"
#include "gsl_quiet.h"
#include "protocol.h"

#define VMR_TWO_PI 6.283185307179586476925286766559

int vmr_harmonics_fit(const double *theta, const double *x, int n, int nmax, double *a, double *b)
{
    if (nmax < 1 || nmax > VMR_HARMONICS_MAX)
        return vmr_fail(VMR_ERR_INVALID, "harmonics: nmax = %d is out of 1..%d", nmax, VMR_HARMONICS_MAX);
    int p = 2 * nmax + 1;
    if (n < p)
        return vmr_fail(VMR_ERR_INVALID, "harmonics: %d samples cannot determine %d harmonics (at least %d)", n, nmax,
                        p);
    for (int i = 0; i < n; i++)
        if (!isfinite(theta[i]) || !isfinite(x[i]))
            return vmr_fail(VMR_ERR_INVALID, "harmonics: sample %d is not finite", i);
    gsl_matrix *X = gsl_matrix_alloc((size_t)n, (size_t)p);
    gsl_vector *y = gsl_vector_alloc((size_t)n);
    gsl_vector *c = gsl_vector_alloc((size_t)p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)n, (size_t)p);
    int st = VMR_OK;
    if (!X || !y || !c || !cov || !w) {
        st = vmr_fail(VMR_ERR_NOMEM, "harmonics: %d samples", n);
        goto out;
    }
    for (int i = 0; i < n; i++) {
        gsl_matrix_set(X, (size_t)i, 0, 1.0);
        for (int k = 1; k <= nmax; k++) {
            gsl_matrix_set(X, (size_t)i, (size_t)(2 * k - 1), sin(k * theta[i]));
            gsl_matrix_set(X, (size_t)i, (size_t)(2 * k), cos(k * theta[i]));
        }
        gsl_vector_set(y, (size_t)i, x[i]);
    }
    double chisq;
    size_t rank = 0;
    vmr_gsl_quiet_begin();
    /* SVD with a relative singular-value cut: a rank-deficient design (the
     * samples do not determine the harmonics) is refused below */
    int gs = gsl_multifit_linear_tsvd(X, y, 1e-12, c, cov, &chisq, &rank, w);
    vmr_gsl_quiet_end();
    if (gs || rank < (size_t)p) {
        st = vmr_fail(VMR_ERR_INVALID, "harmonics: the %d samples do not determine %d harmonics (rank %zu of %d)", n,
                      nmax, rank, p);
        goto out;
    }
    a[0] = 0.0;
    b[0] = gsl_vector_get(c, 0);
    for (int k = 1; k <= nmax; k++) {
        a[k] = gsl_vector_get(c, (size_t)(2 * k - 1));
        b[k] = gsl_vector_get(c, (size_t)(2 * k));
    }
out:
    gsl_multifit_linear_free(w);
    gsl_matrix_free(cov);
    gsl_vector_free(c);
    gsl_vector_free(y);
    gsl_matrix_free(X);
    return st;
}

void vmr_harmonics_opts_default(vmr_harmonics_opts *o)
{
    memset(o, 0, sizeof *o);
    o->transient_cycles = 2;
    o->nmax = 7;
}

void vmr_harmonics_result_free(vmr_harmonics_result *r)
{
    if (!r)
        return;
    free(r->cycle_G_storage);
    free(r->cycle_G_loss);
    r->cycle_G_storage = r->cycle_G_loss = NULL;
}

/* mean and standard error of v[0..n) */
static void mean_se(const double *v, int n, double *m, double *se)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += v[i];
    *m = s / n;
    if (n < 2) {
        *se = NAN;
        return;
    }
    double q = 0.0;
    for (int i = 0; i < n; i++)
        q += (v[i] - *m) * (v[i] - *m);
    *se = sqrt(q / (n - 1) / n);
}

int vmr_harmonics_analyze(const double *t, const double *gamma, const double *sigma, int n,
                          const vmr_harmonics_opts *o, vmr_harmonics_result *r)
{
    memset(r, 0, sizeof *r);
    if (!(o->omega > 0) || !isfinite(o->omega))
        return vmr_fail(VMR_ERR_INVALID, "harmonics: omega = %g must be positive", o->omega);
    if (o->transient_cycles < 0 || o->max_cycles < 0)
        return vmr_fail(VMR_ERR_INVALID, "harmonics: negative cycle counts");
    int nmax = o->nmax;
    if (nmax < 1 || nmax > VMR_HARMONICS_MAX)
        return vmr_fail(VMR_ERR_INVALID, "harmonics: nmax = %d is out of 1..%d", nmax, VMR_HARMONICS_MAX);
    if (n < 2)
        return vmr_fail(VMR_ERR_INVALID, "harmonics: %d samples", n);
    for (int i = 1; i < n; i++)
        if (!(t[i] > t[i - 1]))
            return vmr_fail(VMR_ERR_INVALID, "harmonics: the times are not increasing at sample %d", i);
    const double twopi = VMR_TWO_PI;
    double h = o->omega * (t[n - 1] - t[0]) / (n - 1); /* mean phase spacing */
    int last_cycle = (int)floor(o->omega * t[n - 1] / twopi);
    int cap = last_cycle + 1 > 0 ? last_cycle + 1 : 1;
    double *th = malloc((size_t)n * sizeof *th);
    double *Gp = malloc((size_t)cap * sizeof *Gp), *Gpp = malloc((size_t)cap * sizeof *Gpp);
    double *r3 = malloc((size_t)cap * sizeof *r3), *r5 = malloc((size_t)cap * sizeof *r5);
    double *ga = malloc((size_t)cap * sizeof *ga), *sa = malloc((size_t)cap * sizeof *sa);
    double *c0 = malloc((size_t)cap * sizeof *c0);
    /* the complex amplitudes z1, z3, z5 of sigma per cycle (re, im) */
    double *zs = malloc((size_t)cap * 6 * sizeof *zs);
    int st = VMR_OK, kept = 0;
    if (!th || !Gp || !Gpp || !r3 || !r5 || !ga || !sa || !c0 || !zs) {
        st = vmr_fail(VMR_ERR_NOMEM, "harmonics: %d samples", n);
        goto out;
    }
    for (int i = 0; i < n; i++)
        th[i] = o->omega * t[i];
    int i0 = 0;
    for (int k = 0; k <= last_cycle; k++) {
        double lo = twopi * k, hi = twopi * (k + 1);
        while (i0 < n && th[i0] < lo)
            i0++;
        int i1 = i0;
        while (i1 < n && th[i1] < hi)
            i1++;
        if (k < o->transient_cycles)
            continue;
        if (o->max_cycles > 0 && kept >= o->max_cycles)
            break;
        int m = i1 - i0;
        if (m < 2 * nmax + 2 || th[i0] - lo > 1.5 * h || hi - th[i1 - 1] > 1.5 * h)
            continue; /* not a whole cycle (the end of the record) or too few samples */
        double ag[VMR_HARMONICS_MAX + 1], bg[VMR_HARMONICS_MAX + 1], as[VMR_HARMONICS_MAX + 1],
            bs[VMR_HARMONICS_MAX + 1];
        st = vmr_harmonics_fit(th + i0, gamma + i0, m, nmax, ag, bg);
        if (!st)
            st = vmr_harmonics_fit(th + i0, sigma + i0, m, nmax, as, bs);
        if (st) {
            char pre[32];
            snprintf(pre, sizeof pre, "cycle %d", k);
            vmr_fail_prefix(st, pre);
            goto out;
        }
        double g2 = ag[1] * ag[1] + bg[1] * bg[1];
        if (!(g2 > 0)) {
            st = vmr_fail(VMR_ERR_INVALID, "harmonics: cycle %d has no first harmonic of the strain", k);
            goto out;
        }
        /* G* = z1(sigma) / z1(gamma), z = a + i b */
        Gp[kept] = (as[1] * ag[1] + bs[1] * bg[1]) / g2;
        Gpp[kept] = (bs[1] * ag[1] - as[1] * bg[1]) / g2;
        double i1s = hypot(as[1], bs[1]);
        zs[6 * kept + 0] = as[1];
        zs[6 * kept + 1] = bs[1];
        zs[6 * kept + 2] = nmax >= 3 ? as[3] : NAN;
        zs[6 * kept + 3] = nmax >= 3 ? bs[3] : NAN;
        zs[6 * kept + 4] = nmax >= 5 ? as[5] : NAN;
        zs[6 * kept + 5] = nmax >= 5 ? bs[5] : NAN;
        ga[kept] = sqrt(g2);
        sa[kept] = i1s;
        c0[kept] = bs[0];
        if (kept == 0) {
            r->first_cycle = k;
            r->min_samples = m;
        } else if (m < r->min_samples)
            r->min_samples = m;
        kept++;
    }
    if (kept == 0) {
        st = vmr_fail(VMR_ERR_INVALID,
                      "harmonics: no whole cycle after %d transient cycles (the record spans %.3g cycles with %d "
                      "samples; a cycle needs at least %d)",
                      o->transient_cycles, o->omega * t[n - 1] / twopi, n, 2 * nmax + 2);
        goto out;
    }
    r->cycles = kept;
    mean_se(Gp, kept, &r->G_storage, &r->G_storage_err);
    mean_se(Gpp, kept, &r->G_loss, &r->G_loss_err);
    /* I_n / I_1 from the means of the complex amplitudes over the cycles
     * (phase-coherent, as the Fourier transform of the whole record): the
     * noise in z_n averages out instead of adding to |z_n|; the error is the
     * standard error of the mean z_n over |mean z_1| */
    {
        double m[6], e[6];
        for (int q = 0; q < 6; q++) {
            for (int k = 0; k < kept; k++)
                r3[k] = zs[6 * k + q];
            mean_se(r3, kept, &m[q], &e[q]);
        }
        double i1 = hypot(m[0], m[1]);
        r->I3_I1 = hypot(m[2], m[3]) / i1;
        r->I3_I1_err = hypot(e[2], e[3]) / i1;
        r->I5_I1 = hypot(m[4], m[5]) / i1;
        r->I5_I1_err = hypot(e[4], e[5]) / i1;
    }
    mean_se(ga, kept, &r->gamma_amp, &r->gamma_amp_err);
    mean_se(sa, kept, &r->sigma_amp, &r->sigma_amp_err);
    double dummy;
    mean_se(c0, kept, &r->sigma_mean, &dummy);
    double Gs = hypot(r->G_storage, r->G_loss);
    r->G_star = Gs;
    r->G_star_err = hypot(r->G_storage * r->G_storage_err, r->G_loss * r->G_loss_err) / Gs;
    r->tan_delta = r->G_loss / r->G_storage;
    r->tan_delta_err = fabs(r->tan_delta) * hypot(r->G_storage_err / r->G_storage, r->G_loss_err / r->G_loss);
    if (r->G_loss == 0.0) /* hypot of an infinite ratio: the error of G''/G' is G''_err / |G'| */
        r->tan_delta_err = r->G_loss_err / fabs(r->G_storage);
    r->delta = atan2(r->G_loss, r->G_storage);
    r->cycle_G_storage = Gp;
    r->cycle_G_loss = Gpp;
    Gp = Gpp = NULL;
out:
    free(th);
    free(Gp);
    free(Gpp);
    free(r3);
    free(r5);
    free(ga);
    free(sa);
    free(c0);
    free(zs);
    return st;
}
