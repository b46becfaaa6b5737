/* Steady-state estimator for the time series of a sheared run
 * (docs/steady.md).
 *
 * Blocking: level 0 is the kept series; level k+1 averages neighbouring
 * pairs of level k (an odd last block is dropped). At level k with n_k
 * blocks, SE_k = sqrt(s_k^2 / n_k) (s_k^2 the sample variance of the block
 * means, denominator n_k - 1) and its own uncertainty is
 * dSE_k = SE_k / sqrt(2 (n_k - 1)). Levels with n_k >= min_blocks are
 * eligible; the chosen level is the first eligible k whose successor does
 * not exceed it by more than dSE_k, else the last eligible level.
 *
 * Drift: the kept series is split into halves; each half's mean is compared
 * with a two-sample test whose errors come from the block means of the
 * chosen block size within each half.
 */
#include "vmrheo/steady.h"

#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_statistics_double.h>

#include "internal.h"

/* A series of int length has fewer than 32 blocking levels. */
#define STEADY_MAX_LEVELS 40

void vmr_steady_opts_default(vmr_steady_opts *o)
{
    if (!o)
        return;
    o->transient_strain = 1.0;
    o->min_drop_fraction = 0.0;
    o->min_blocks = 8;
    o->drift_threshold = 3.0;
}

const char *vmr_steady_reason(int reason)
{
    switch (reason) {
    case VMR_STEADY_OK:
        return "steady";
    case VMR_STEADY_TOO_SHORT:
        return "too short: the transient never ended or too few samples remain";
    case VMR_STEADY_DRIFT:
        return "drift: the two halves have significantly different means";
    default:
        return "unknown reason";
    }
}

static int check_series(const double *a, int n, const char *what, const char *name)
{
    if (!a)
        return vmr_fail(VMR_ERR_INVALID, "%s: %s is NULL", what, name);
    for (int i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return vmr_fail(VMR_ERR_INVALID, "%s: %s[%d] is not finite", what, name, i);
    return VMR_OK;
}

/* Naive standard error of the mean of m values (m >= 2). */
static double naive_se(const double *v, int m)
{
    return sqrt(gsl_stats_variance(v, 1, (size_t)m) / (double)m);
}

/* Blocking analysis of x[0 .. n-1], n >= min_blocks >= 4; scratch holds at
 * least n / 2 doubles. Outputs the chosen level's error, block count and
 * block size, and whether a higher level confirmed it. */
static int blocking(const double *x, int n, int min_blocks, double *scratch, double *err,
                    int *n_blocks, int *block_size, int *plateau)
{
    double se[STEADY_MAX_LEVELS];
    int nk[STEADY_MAX_LEVELS];
    int L = 0;
    const double *cur = x;
    int m = n;
    while (m >= min_blocks && L < STEADY_MAX_LEVELS) {
        se[L] = naive_se(cur, m);
        nk[L] = m;
        if (!isfinite(se[L]))
            return vmr_fail(VMR_ERR_NUMERIC, "steady blocking: non-finite error at level %d", L);
        L++;
        int h = m / 2;
        if (h < min_blocks)
            break;
        /* Halves before summing so that finite inputs cannot overflow. */
        for (int i = 0; i < h; i++)
            scratch[i] = 0.5 * cur[2 * i] + 0.5 * cur[2 * i + 1];
        cur = scratch;
        m = h;
    }
    int k = L - 1;
    for (int j = 0; j + 1 < L; j++) {
        double dse = se[j] / sqrt(2.0 * (double)(nk[j] - 1));
        if (se[j + 1] <= se[j] + dse) {
            k = j;
            break;
        }
    }
    *err = se[k];
    *n_blocks = nk[k];
    *block_size = 1 << k;
    *plateau = k < L - 1;
    return VMR_OK;
}

/* Mean of the half h[0 .. len-1] and its error from the means of its
 * len / B consecutive blocks of B samples (at least 2 blocks). */
static void half_stats(const double *h, int len, int B, double *scratch, double *mean, double *se)
{
    int nb = len / B;
    for (int j = 0; j < nb; j++)
        scratch[j] = gsl_stats_mean(h + (size_t)j * (size_t)B, 1, (size_t)B);
    *mean = gsl_stats_mean(h, 1, (size_t)len);
    *se = naive_se(scratch, nb);
}

int vmr_steady_block_error(const double *x, int n, int min_blocks, double *mean, double *err,
                           int *n_blocks, int *block_size)
{
    const char *what = "vmr_steady_block_error";
    if (!mean || !err || !n_blocks || !block_size)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "%s: n = %d is negative", what, n);
    if (min_blocks < 4)
        return vmr_fail(VMR_ERR_INVALID, "%s: min_blocks = %d must be >= 4", what, min_blocks);
    if (n < min_blocks)
        return vmr_fail(VMR_ERR_INVALID, "%s: n = %d is below min_blocks = %d", what, n,
                        min_blocks);
    int rc = check_series(x, n, what, "x");
    if (rc)
        return rc;
    double *scratch = malloc((size_t)(n / 2) * sizeof *scratch);
    if (!scratch)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory (%d samples)", what, n);
    int plateau;
    double e;
    int nb, bs;
    rc = blocking(x, n, min_blocks, scratch, &e, &nb, &bs, &plateau);
    free(scratch);
    if (rc)
        return rc;
    *mean = gsl_stats_mean(x, 1, (size_t)n);
    *err = e;
    *n_blocks = nb;
    *block_size = bs;
    return VMR_OK;
}

/* Number of samples that min_drop_fraction f removes from n: f n rounded up,
 * with a relative tolerance so that e.g. 0.07 * 100 (7.000000000000001) counts as 7. */
static int drop_count(double f, int n)
{
    double c = f * (double)n;
    double k = ceil(c * (1.0 - 1e-12));
    if (k < 0)
        k = 0;
    return k > (double)n ? n : (int)k;
}

int vmr_steady_estimate(const double *strain, const double *x, int n, const vmr_steady_opts *o,
                        vmr_steady_result *r)
{
    const char *what = "vmr_steady_estimate";
    if (!r)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL result", what);
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "%s: n = %d is negative", what, n);
    vmr_steady_opts def;
    if (!o) {
        vmr_steady_opts_default(&def);
        o = &def;
    }
    if (!isfinite(o->transient_strain))
        return vmr_fail(VMR_ERR_INVALID, "%s: transient_strain is not finite", what);
    if (!(o->min_drop_fraction >= 0.0 && o->min_drop_fraction <= 1.0))
        return vmr_fail(VMR_ERR_INVALID, "%s: min_drop_fraction = %g must be in [0, 1]", what,
                        o->min_drop_fraction);
    if (o->min_blocks < 4)
        return vmr_fail(VMR_ERR_INVALID, "%s: min_blocks = %d must be >= 4", what, o->min_blocks);
    if (!(isfinite(o->drift_threshold) && o->drift_threshold > 0.0))
        return vmr_fail(VMR_ERR_INVALID, "%s: drift_threshold = %g must be finite and > 0", what,
                        o->drift_threshold);
    int rc = check_series(strain, n, what, "strain");
    if (!rc)
        rc = check_series(x, n, what, "x");
    if (rc)
        return rc;

    /* Transient cut: the first sample whose |strain| reaches transient_strain
     * and at least the fraction min_drop_fraction of all samples. */
    int first = n;
    for (int i = 0; i < n; i++)
        if (fabs(strain[i]) >= o->transient_strain) {
            first = i;
            break;
        }
    int fdrop = drop_count(o->min_drop_fraction, n);
    if (first < fdrop)
        first = fdrop;
    int m = n - first;
    const double *y = x + first;

    r->first_used = first;
    r->n_used = m;
    r->mean = m > 0 ? gsl_stats_mean(y, 1, (size_t)m) : NAN;
    r->err = NAN;
    r->n_blocks = 0;
    r->block_size = 0;
    r->plateau = 0;
    r->drift = NAN;
    r->steady = 0;
    r->reason = VMR_STEADY_TOO_SHORT;
    if (m < o->min_blocks)
        return VMR_OK;

    /* m / 2 + 1 covers the blocking levels and the block means of a half. */
    double *scratch = malloc((size_t)(m / 2 + 1) * sizeof *scratch);
    if (!scratch)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory (%d samples)", what, m);
    double err;
    int nb, bs, plateau;
    rc = blocking(y, m, o->min_blocks, scratch, &err, &nb, &bs, &plateau);
    if (rc) {
        free(scratch);
        return rc;
    }
    /* Drift: halves [0, h) and [h, m); m >= 4 bs, so each half holds at
     * least 2 blocks of bs samples. */
    int h = m / 2;
    double mu1, mu2, e1, e2;
    half_stats(y, h, bs, scratch, &mu1, &e1);
    half_stats(y + h, m - h, bs, scratch, &mu2, &e2);
    free(scratch);
    double comb = hypot(e1, e2), diff = mu2 - mu1, drift;
    if (comb > 0.0)
        drift = diff / comb;
    else
        drift = diff == 0.0 ? 0.0 : copysign(INFINITY, diff);

    r->err = err;
    r->n_blocks = nb;
    r->block_size = bs;
    r->plateau = plateau;
    r->drift = drift;
    if (fabs(drift) < o->drift_threshold) {
        r->steady = 1;
        r->reason = VMR_STEADY_OK;
    } else {
        r->reason = VMR_STEADY_DRIFT;
    }
    return VMR_OK;
}

int vmr_steady_bound(const double *strain, const double *x, int n, const vmr_steady_opts *o, double confidence,
                     vmr_steady_result *r, double *bound, int *rising)
{
    const char *what = "vmr_steady_bound";
    if (!bound || !rising)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", what);
    if (!(isfinite(confidence) && confidence >= 0.0))
        return vmr_fail(VMR_ERR_INVALID, "%s: confidence = %g must be finite and >= 0", what, confidence);
    *bound = NAN;
    *rising = 0;
    int rc = vmr_steady_estimate(strain, x, n, o, r);
    if (rc)
        return rc;
    vmr_steady_opts def;
    if (!o) {
        vmr_steady_opts_default(&def);
        o = &def;
    }
    int m = r->n_used;
    if (m < 4 * o->min_blocks)
        return VMR_OK;
    double *cur = malloc((size_t)(m / 2 + 1) * sizeof *cur);
    if (!cur)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory (%d samples)", what, m);
    /* the levels of blocking() (pairs averaged, an odd last block dropped) */
    const double *y = x + r->first_used;
    double best = -INFINITY, prev = NAN, prev_d = NAN, last = NAN;
    int L = 0;
    while (m >= o->min_blocks && L < STEADY_MAX_LEVELS) {
        const double *v = L == 0 ? y : cur;
        double se = naive_se(v, m), d = se / sqrt(2.0 * (double)(m - 1));
        if (!isfinite(se)) {
            free(cur);
            return vmr_fail(VMR_ERR_NUMERIC, "%s: non-finite error at level %d", what, L);
        }
        double u = se * (1.0 + confidence / sqrt(2.0 * (double)(m - 1)));
        if (u > best)
            best = u;
        if (L > 0) {
            prev = last;
            *rising = se > prev + prev_d;
        }
        last = se;
        prev_d = d;
        L++;
        int h = m / 2;
        if (h < o->min_blocks)
            break;
        for (int i = 0; i < h; i++)
            cur[i] = 0.5 * v[2 * i] + 0.5 * v[2 * i + 1];
        m = h;
    }
    free(cur);
    *bound = best;
    return VMR_OK;
}
