/* The steady-state estimator (docs/steady.md): blocking error of the mean
 * against the exact value for AR(1) series, coverage of mean +- 2 err, the
 * transient cut, the drift test and its false-positive rate, too-short
 * series, hand-computed blocking levels and argument checks. All random
 * series come from gsl_rng_mt19937 with fixed seeds, so every run sees the
 * same numbers; the tolerances below are chosen so that they would also
 * hold for almost every other seed (reasons given at each check). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "vmrheo/steady.h"

static gsl_rng *rng;

static int setup(void **state)
{
    (void)state;
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rng)
        return -1;
    gsl_rng_set(rng, 20240917UL);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    gsl_rng_free(rng);
    return 0;
}

/* Stationary AR(1): x_0 ~ N(0, s^2 / (1 - phi^2)), x_{i+1} = phi x_i + eps_i,
 * eps_i ~ N(0, s^2). */
static void ar1(double *x, int n, double phi, double s)
{
    x[0] = gsl_ran_gaussian(rng, s / sqrt(1.0 - phi * phi));
    for (int i = 1; i < n; i++)
        x[i] = phi * x[i - 1] + gsl_ran_gaussian(rng, s);
}

/* Exact standard deviation of the mean of n samples of the stationary AR(1):
 * var = s_x^2 / n [1 + 2 sum_{t=1}^{n-1} (1 - t/n) phi^t]
 *     = s_x^2 / n [(1 + phi) / (1 - phi) - 2 phi (1 - phi^n) / (n (1 - phi)^2)]. */
static double ar1_mean_sd(int n, double phi, double s)
{
    double sx2 = s * s / (1.0 - phi * phi), dn = (double)n;
    double v = sx2 / dn *
               ((1.0 + phi) / (1.0 - phi) - 2.0 * phi * (1.0 - pow(phi, dn)) / (dn * (1.0 - phi) * (1.0 - phi)));
    return sqrt(v);
}

static double *xalloc(int n)
{
    double *p = malloc((size_t)n * sizeof *p);
    assert_non_null(p);
    return p;
}

/* Strain i * ds for i = 0 .. n-1 (a rate-controlled run). */
static double *strain_ramp(int n, double ds)
{
    double *g = xalloc(n);
    for (int i = 0; i < n; i++)
        g[i] = ds * (double)i;
    return g;
}

/* Blocking error within +-25% of the exact error for phi = 0, 0.9, 0.99.
 * n = 2^17: for phi = 0.99 (integrated correlation time ~100 samples) the
 * chosen level has of order 100-200 blocks, so the estimate's own relative
 * uncertainty 1/sqrt(2 (n_k - 1)) is 5-7%, and the truncation bias of the
 * level (about -50 / block size for this phi) is a few per cent; 25% is
 * thus more than 3 of those uncertainties. The naive error (block size 1)
 * is off by a factor sqrt((1 - phi) / (1 + phi)) = 0.23 for phi = 0.9, so
 * the same check rejects it. */
static void test_block_error_ar1(void **state)
{
    (void)state;
    enum { N = 1 << 17 };
    const double phis[3] = {0.0, 0.9, 0.99};
    double *x = xalloc(N);
    for (int p = 0; p < 3; p++) {
        double phi = phis[p];
        ar1(x, N, phi, 1.0);
        double mean, err;
        int nb, bs;
        assert_int_equal(vmr_steady_block_error(x, N, 8, &mean, &err, &nb, &bs), VMR_OK);
        double exact = ar1_mean_sd(N, phi, 1.0);
        double naive = gsl_stats_sd(x, 1, N) / sqrt((double)N);
        printf("  phi=%.2f mean=%.3g err=%.4g exact=%.4g ratio=%.3f naive ratio=%.3f blocks=%d size=%d\n",
               phi, mean, err, exact, err / exact, naive / exact, nb, bs);
        assert_true(fabs(err / exact - 1.0) < 0.25);
        assert_true(nb >= 8 && bs >= 1 && (long)nb * bs <= N);
        assert_int_equal(nb, N / bs); /* the number of blocks at that level */
        assert_true(fabs(mean) < 4.0 * exact);
        if (phi >= 0.9)
            assert_true(fabs(naive / exact - 1.0) > 0.25); /* the test is meaningful */
        if (phi == 0.0)
            assert_true(bs <= 8); /* no correlation: level 0 in ~85% of seeds, > 8 in < 1% */
    }
    free(x);
}

/* Coverage of |mean - 0| < 2 err over 200 independent AR(1) replicas
 * (phi = 0.9, n = 8192): nominally 95.4% for an exact Gaussian error; the
 * estimated error is itself uncertain (t-like tails with n_k - 1 degrees of
 * freedom) and slightly low at the chosen level, which lowers it by a few
 * per cent, and the binomial spread of 200 replicas is 1.5%. So [0.88, 0.99]
 * is about 3 sigma either side. The naive error would give about 35%. */
static void test_coverage(void **state)
{
    (void)state;
    enum { N = 8192, R = 200 };
    double *x = xalloc(N);
    int hit = 0, hit_naive = 0;
    for (int q = 0; q < R; q++) {
        ar1(x, N, 0.9, 1.0);
        double mean, err;
        int nb, bs;
        assert_int_equal(vmr_steady_block_error(x, N, 8, &mean, &err, &nb, &bs), VMR_OK);
        hit += fabs(mean) < 2.0 * err;
        hit_naive += fabs(mean) < 2.0 * gsl_stats_sd(x, 1, N) / sqrt((double)N);
    }
    double c = (double)hit / R, cn = (double)hit_naive / R;
    printf("  coverage %.3f (naive error %.3f)\n", c, cn);
    assert_true(c >= 0.88 && c <= 0.99);
    assert_true(cn < 0.88);
    free(x);
}

/* Exponential relaxation 1 + A exp(-strain / 0.1) to the plateau 1 plus
 * correlated noise; strain steps of 1/2048 (exact in binary) put the first
 * sample with strain >= 1 at index 2048. At strain 1 the relaxation is
 * A e^-10 = 5e-5, far below the error (~8e-4), so the kept mean is within
 * 3 err of the plateau (a 3-sigma check); without the cut the relaxation
 * shifts the mean by A 0.1 * 2048 / n = 0.011, more than 3 err of the cut
 * series, so the check can fail. (Blocking the uncut series sees the
 * relaxation as a long correlation and inflates its own error instead.) */
static void test_transient_cut(void **state)
{
    (void)state;
    enum { N0 = 2048, N = N0 + 16384 };
    const double plateau = 1.0, A = 1.0;
    double *g = strain_ramp(N, 1.0 / 2048.0), *x = xalloc(N);
    ar1(x, N, 0.5, 0.05);
    for (int i = 0; i < N; i++)
        x[i] += plateau + A * exp(-g[i] / 0.1);
    vmr_steady_result r;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    printf("  cut: first=%d n_used=%d mean=%.6f +- %.2g drift=%.2f blocks=%d size=%d steady=%d\n",
           r.first_used, r.n_used, r.mean, r.err, r.drift, r.n_blocks, r.block_size, r.steady);
    assert_int_equal(r.first_used, N0);
    assert_int_equal(r.n_used, N - N0);
    assert_true(isfinite(r.err) && r.err > 0);
    assert_true(fabs(r.mean - plateau) < 3.0 * r.err);
    assert_int_equal(r.steady, 1);
    assert_int_equal(r.reason, VMR_STEADY_OK);
    assert_int_equal(r.plateau, 1);

    /* No cut: the relaxation biases the mean. */
    vmr_steady_opts o;
    vmr_steady_opts_default(&o);
    o.transient_strain = 0.0;
    vmr_steady_result r0;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r0), VMR_OK);
    printf("  no cut: mean=%.6f +- %.2g steady=%d plateau=%d\n", r0.mean, r0.err, r0.steady,
           r0.plateau);
    assert_int_equal(r0.first_used, 0);
    assert_true(fabs(r0.mean - plateau) > 3.0 * r.err);

    /* The minimum drop fraction wins when it removes more. */
    o.min_drop_fraction = 0.5;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r0), VMR_OK);
    assert_int_equal(r0.first_used, N / 2);
    o.transient_strain = 1.0;
    o.min_drop_fraction = 0.1; /* 1843.2 -> 1844 < 2048: the strain decides */
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r0), VMR_OK);
    assert_int_equal(r0.first_used, N0);
    o.transient_strain = 0.0;
    o.min_drop_fraction = 0.07; /* 0.07 * 100 is 7.000000000000001 in binary */
    assert_int_equal(vmr_steady_estimate(g, x, 100, &o, &r0), VMR_OK);
    assert_int_equal(r0.first_used, 7);

    /* Shearing in the negative direction: the cut uses |strain|. */
    for (int i = 0; i < N; i++)
        g[i] = -g[i];
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r0), VMR_OK);
    assert_int_equal(r0.first_used, N0);
    assert_true(r0.mean == r.mean);
    free(g);
    free(x);
}

/* A ramp is flagged as drift; stationary series rarely are. */
static void test_drift(void **state)
{
    (void)state;
    enum { N = 16384 };
    double *g = strain_ramp(N, 1e-3), *x = xalloc(N);
    vmr_steady_opts o;
    vmr_steady_opts_default(&o);
    o.transient_strain = 0.0;
    vmr_steady_result r;

    /* A ramp of total height 1 under phi = 0.5 noise of standard deviation
     * 1.15 (hardly visible by eye): the halves differ by 0.5. Were the series
     * stationary their combined error would be 2 err = 0.031 (drift 16);
     * the ramp itself inflates the block-mean errors, most at the largest
     * eligible block size (8 blocks of 2048), where the expected drift is
     * still 0.5 / sqrt((1/12 (1/2)^2 + 4/2048) / 2) = 4.7 > 3. */
    ar1(x, N, 0.5, 1.0);
    for (int i = 0; i < N; i++)
        x[i] += (double)i / N;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_OK);
    printf("  weak ramp: drift=%.2f blocks=%d size=%d reason=%s\n", r.drift, r.n_blocks,
           r.block_size, vmr_steady_reason(r.reason));
    assert_int_equal(r.reason, VMR_STEADY_DRIFT);
    assert_int_equal(r.steady, 0);
    assert_true(r.drift >= 3.0); /* increasing: positive */
    assert_true(isfinite(r.mean) && isfinite(r.err));

    /* A ramp that dominates the noise (decreasing). Blocking then finds no
     * plateau and stops at the last eligible level, 8 blocks; each half's 4
     * block means are equally spaced over half the ramp height H, which
     * gives |drift| = 4 sqrt(6/5) = 4.38 exactly for a pure ramp
     * (docs/steady.md); the noise (1e-3 of the height) changes that by far
     * less than the 1% allowed. */
    ar1(x, N, 0.5, 1e-3);
    for (int i = 0; i < N; i++)
        x[i] += 2.0 - (double)i / N;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_OK);
    printf("  strong ramp: drift=%.2f blocks=%d plateau=%d\n", r.drift, r.n_blocks, r.plateau);
    assert_int_equal(r.reason, VMR_STEADY_DRIFT);
    assert_true(r.drift <= -3.0);
    assert_int_equal(r.plateau, 0);
    assert_int_equal(r.n_blocks, 8);
    assert_true(vmr_test_reldiff(-r.drift, 4.0 * sqrt(1.2), 1.0) < 0.01);

    /* A step between the halves with no noise at all: infinite drift. */
    for (int i = 0; i < N; i++)
        x[i] = i < N / 2 ? 1.0 : 2.0;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_OK);
    assert_int_equal(r.reason, VMR_STEADY_DRIFT);
    assert_true(isinf(r.drift) && r.drift > 0);
    /* A constant series is steady with zero error and zero drift. */
    for (int i = 0; i < N; i++)
        x[i] = 0.25;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_OK);
    assert_int_equal(r.steady, 1);
    assert_true(r.drift == 0.0 && r.err == 0.0 && r.mean == 0.25);

    /* False positives: 100 stationary replicas (phi = 0.9, 4096 samples).
     * |drift| is roughly t-distributed with n_blocks - 2 >= 6 degrees of
     * freedom, so P(|drift| >= 3) is between 0.3% (many blocks) and 2.4%
     * (8 blocks); for this phi and n it is 0.6% (5000 replicas, other
     * seed): 0.6 expected, 5 or fewer required (P(> 5) ~ 1e-4). */
    int flagged = 0;
    for (int q = 0; q < 100; q++) {
        ar1(x, 4096, 0.9, 1.0);
        assert_int_equal(vmr_steady_estimate(g, x, 4096, &o, &r), VMR_OK);
        assert_int_not_equal(r.reason, VMR_STEADY_TOO_SHORT);
        flagged += r.reason == VMR_STEADY_DRIFT;
    }
    printf("  stationary replicas flagged as drift: %d / 100\n", flagged);
    assert_true(flagged <= 5);
    free(g);
    free(x);
}

/* Too short: the transient never ends, too few samples remain, or none. */
static void test_too_short(void **state)
{
    (void)state;
    enum { N = 1000 };
    double *g = xalloc(N), *x = xalloc(N);
    for (int i = 0; i < N; i++) {
        g[i] = 1e-6 * (double)i; /* a stress-controlled sample that barely flows */
        x[i] = gsl_ran_gaussian(rng, 1.0);
    }
    vmr_steady_result r;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    assert_int_equal(r.steady, 0);
    assert_int_equal(r.reason, VMR_STEADY_TOO_SHORT);
    assert_int_equal(r.first_used, N);
    assert_int_equal(r.n_used, 0);
    assert_true(isnan(r.mean) && isnan(r.err) && isnan(r.drift));
    assert_int_equal(r.n_blocks, 0);

    /* Strain 1 reached with 7 samples left (< 8 blocks): too short. */
    for (int i = 0; i < N; i++)
        g[i] = (double)(i + 7) / N;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    assert_int_equal(r.first_used, N - 7);
    assert_int_equal(r.n_used, 7);
    assert_int_equal(r.reason, VMR_STEADY_TOO_SHORT);
    assert_true(fabs(r.mean - gsl_stats_mean(x + N - 7, 1, 7)) < 1e-15);
    /* With 8 left it is long enough: one level, 8 blocks of one sample. */
    for (int i = 0; i < N; i++)
        g[i] = (double)(i + 8) / N;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    assert_int_equal(r.n_used, 8);
    assert_int_not_equal(r.reason, VMR_STEADY_TOO_SHORT);
    assert_int_equal(r.n_blocks, 8);
    assert_int_equal(r.block_size, 1);
    assert_int_equal(r.plateau, 0);

    /* An empty series and a series dropped whole by the fraction. */
    assert_int_equal(vmr_steady_estimate(g, x, 0, NULL, &r), VMR_OK);
    assert_int_equal(r.reason, VMR_STEADY_TOO_SHORT);
    vmr_steady_opts o;
    vmr_steady_opts_default(&o);
    o.min_drop_fraction = 1.0;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_OK);
    assert_int_equal(r.reason, VMR_STEADY_TOO_SHORT);
    assert_int_equal(r.first_used, N);

    /* The reason strings: static, distinct, non-empty. */
    const char *s0 = vmr_steady_reason(VMR_STEADY_OK), *s1 = vmr_steady_reason(VMR_STEADY_TOO_SHORT),
               *s2 = vmr_steady_reason(VMR_STEADY_DRIFT), *s3 = vmr_steady_reason(99);
    assert_true(s0[0] && s1[0] && s2[0] && s3[0]);
    assert_true(strcmp(s0, s1) && strcmp(s1, s2) && strcmp(s0, s2) && strcmp(s2, s3));
    free(g);
    free(x);
}

/* Blocking levels worked by hand (docs/steady.md). */
static void test_block_levels(void **state)
{
    (void)state;
    double mean, err;
    int nb, bs;
    /* 1..8: level 0 SE = sqrt(6 / 8), dSE = SE / sqrt(14); level 1 (1.5, 3.5,
     * 5.5, 7.5) SE = sqrt((20/3) / 4) exceeds it by more than dSE; level 2
     * has 2 < 4 blocks, so level 1, the last eligible one, is chosen. */
    const double ramp[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    assert_int_equal(vmr_steady_block_error(ramp, 8, 4, &mean, &err, &nb, &bs), VMR_OK);
    assert_true(fabs(mean - 4.5) < 1e-15);
    assert_true(vmr_test_reldiff(err, sqrt(5.0 / 3.0), 1e-300) < 1e-14);
    assert_int_equal(nb, 4);
    assert_int_equal(bs, 2);
    /* Alternating +-1: level 1 is all zeros, no growth, level 0 is chosen
     * with SE = sqrt((8/7) / 8). */
    const double alt[8] = {1, -1, 1, -1, 1, -1, 1, -1};
    assert_int_equal(vmr_steady_block_error(alt, 8, 4, &mean, &err, &nb, &bs), VMR_OK);
    assert_true(mean == 0.0);
    assert_true(vmr_test_reldiff(err, sqrt(1.0 / 7.0), 1e-300) < 1e-14);
    assert_int_equal(nb, 8);
    assert_int_equal(bs, 1);
    /* 11 samples, min_blocks 4: level 1 has 5 blocks from the first 10. */
    const double odd[11] = {0, 0, 10, 10, 0, 0, 10, 10, 0, 0, 10};
    assert_int_equal(vmr_steady_block_error(odd, 11, 4, &mean, &err, &nb, &bs), VMR_OK);
    assert_true(fabs(mean - 50.0 / 11.0) < 1e-14);
    assert_int_equal(nb, 5);
    assert_int_equal(bs, 2);
    /* level 1 = (0, 10, 0, 10, 0): variance 30, SE = sqrt(30 / 5) */
    assert_true(vmr_test_reldiff(err, sqrt(6.0), 1e-300) < 1e-14);
}

/* The early-stop rule of docs/steady.md "Stopping on precision" on a
 * synthetic stress with two time scales, as at N = 100: white noise (sd 1,
 * the thermal part) plus a slow AR(1) (the plastic part, which dominates the
 * variance of the mean by about 9 to 1), mean 1. R independent series of at
 * most nmax samples are checked at the rows of vmr_segment_run (every
 * max(10, n / 50) rows) and end at the first check that passes;
 * z = (stopped mean - 1) / reported error, whose rms is about 1 for honest
 * errors (below 1 for a conservative bound). The old rule (the plain
 * blocking error with >= 32 blocks at a plateau) takes the white-noise
 * plateau of the first levels for the error and stops far too early. */
static int stop_old(const double *g, const double *x, int n, const vmr_steady_opts *o, double e, double *m,
                    double *err)
{
    vmr_steady_result q;
    assert_int_equal(vmr_steady_estimate(g, x, n, o, &q), VMR_OK);
    *m = q.mean;
    *err = q.err;
    return q.steady && q.plateau && q.n_blocks >= 4 * o->min_blocks && q.err <= e * fabs(q.mean);
}

static int stop_new(const double *g, const double *x, int n, const vmr_steady_opts *o, double e, double *m,
                    double *err)
{
    vmr_steady_result q;
    double b;
    int rising;
    assert_int_equal(vmr_steady_bound(g, x, n, o, 2.0, &q, &b, &rising), VMR_OK);
    *m = q.mean;
    *err = b;
    return q.steady && q.plateau && !rising && isfinite(b) && b <= e * fabs(q.mean);
}

/* rms z of the stopped series of the old (z[0]) and new (z[1]) rule */
static void stop_experiment(double phi, double sa, double e, int nmax, int R, double z[2])
{
    double *x = xalloc(nmax), *g = strain_ramp(nmax, 1.0 / 1024);
    vmr_steady_opts o;
    vmr_steady_opts_default(&o);
    o.transient_strain = 0.0;
    double z2[2] = {0, 0};
    int stopped[2] = {0, 0};
    long rows[2] = {0, 0};
    for (int q = 0; q < R; q++) {
        ar1(x, nmax, phi, sa);
        for (int i = 0; i < nmax; i++)
            x[i] += 1.0 + gsl_ran_gaussian(rng, 1.0);
        for (int rule = 0; rule < 2; rule++) {
            double m = NAN, err = NAN;
            int n = nmax;
            for (int k = 2; k < nmax; k++) {
                if (k % (k / 50 > 10 ? k / 50 : 10) != 0)
                    continue;
                if (rule ? stop_new(g, x, k, &o, e, &m, &err) : stop_old(g, x, k, &o, e, &m, &err)) {
                    n = k;
                    break;
                }
            }
            rows[rule] += n;
            if (n < nmax) {
                stopped[rule]++;
                z2[rule] += (m - 1.0) * (m - 1.0) / (err * err);
            }
        }
    }
    z[0] = sqrt(z2[0] / stopped[0]);
    z[1] = sqrt(z2[1] / stopped[1]);
    /* the variance of the mean: 1 / n (white) + about sa^2 / (1 - phi)^2 / n (AR) */
    double honest = (1.0 + sa * sa / ((1.0 - phi) * (1.0 - phi))) / (e * e);
    printf("  phi %.2f, target %.2f: old rule %d/%d stopped, mean length %.0f, z rms %.2f; new rule %d/%d stopped, "
           "mean length %.0f, z rms %.2f (honest length about %.0f, %.0f correlation times)\n",
           phi, e, stopped[0], R, (double)rows[0] / R, z[0], stopped[1], R, (double)rows[1] / R, z[1], honest,
           honest * (1.0 - phi) / (1.0 + phi));
    assert_true(stopped[0] >= R / 2 && stopped[1] >= R / 2);
    free(x);
    free(g);
}

/* Two regimes, both stopping near 20-35 integrated correlation times
 * (printed): a long correlation (phi = 0.99, 200 samples) and a shorter one
 * (phi = 0.96, 50 samples). Measured (this seed): new rule z rms 1.19 and
 * 1.32, old rule 2.87 and 2.13; with other draws the second gave 1.47 and
 * 2.40, so the new rule is honest to 20-50 % here, not exactly (docs/steady.md
 * "Stopping on precision" says so). R = 100 and 200: the rms of honest z has
 * a sampling spread of about 0.1. Asserted: the new rule's z rms in
 * [0.5, 1.3] (long correlation) and at most 1.7 and 0.5 below the old one's
 * (short), the old rule's above 1.5 in both (so the check can fail). */
static void test_stop_rule_two_scales(void **state)
{
    (void)state;
    double z[2];
    stop_experiment(0.99, 0.03, 0.05, 32768, 100, z);
    assert_true(z[1] >= 0.5 && z[1] <= 1.3);
    assert_true(z[0] > 1.5);
    stop_experiment(0.96, 0.12, 0.10, 16384, 200, z);
    assert_true(z[1] <= 1.7 && z[1] < z[0] - 0.5);
    assert_true(z[0] > 1.5);
    /* the bound is at least the plain error (its levels include the chosen
     * one), NaN below 4 x min_blocks samples; bad confidence refused */
    enum { N = 4096 };
    double *x = xalloc(N), *g = strain_ramp(N, 1.0 / 1024);
    ar1(x, N, 0.9, 1.0);
    vmr_steady_opts o;
    vmr_steady_opts_default(&o);
    vmr_steady_result q;
    double b;
    int rising;
    assert_int_equal(vmr_steady_bound(g, x, N, &o, 0.0, &q, &b, &rising), VMR_OK);
    assert_true(q.n_used > 0 && b >= q.err);
    assert_int_equal(vmr_steady_bound(g, x, q.first_used + 31, &o, 2.0, &q, &b, &rising), VMR_OK);
    assert_true(isnan(b));
    assert_int_equal(vmr_steady_bound(g, x, N, &o, -1.0, &q, &b, &rising), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_bound(g, x, N, &o, NAN, &q, &b, &rising), VMR_ERR_INVALID);
    free(x);
    free(g);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    enum { N = 64 };
    double g[N], x[N];
    for (int i = 0; i < N; i++) {
        g[i] = 0.1 * i;
        x[i] = gsl_ran_gaussian(rng, 1.0);
    }
    vmr_steady_result r;
    vmr_steady_opts o;
    double mean, err;
    int nb, bs;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    assert_int_equal(vmr_steady_estimate(NULL, x, N, NULL, &r), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_estimate(g, NULL, N, NULL, &r), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, NULL), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_estimate(g, x, -1, NULL, &r), VMR_ERR_INVALID);
    x[5] = NAN;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "x[5]"));
    assert_int_equal(vmr_steady_block_error(x, N, 8, &mean, &err, &nb, &bs), VMR_ERR_INVALID);
    x[5] = 0.0;
    g[3] = INFINITY;
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "strain[3]"));
    g[3] = 0.3;

    vmr_steady_opts_default(&o);
    o.min_blocks = 3;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_ERR_INVALID);
    vmr_steady_opts_default(&o);
    o.drift_threshold = 0.0;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_ERR_INVALID);
    vmr_steady_opts_default(&o);
    o.min_drop_fraction = 1.5;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_ERR_INVALID);
    o.min_drop_fraction = -0.1;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_ERR_INVALID);
    vmr_steady_opts_default(&o);
    o.transient_strain = NAN;
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r), VMR_ERR_INVALID);

    assert_int_equal(vmr_steady_block_error(NULL, N, 8, &mean, &err, &nb, &bs), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, N, 8, NULL, &err, &nb, &bs), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, N, 8, &mean, &err, &nb, NULL), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, 7, 8, &mean, &err, &nb, &bs), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, -1, 8, &mean, &err, &nb, &bs), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, N, 2, &mean, &err, &nb, &bs), VMR_ERR_INVALID);
    assert_int_equal(vmr_steady_block_error(x, N, 8, &mean, &err, &nb, &bs), VMR_OK);

    /* NULL options mean the defaults. */
    vmr_steady_result r1;
    vmr_steady_opts_default(&o);
    assert_int_equal(vmr_steady_estimate(g, x, N, &o, &r1), VMR_OK);
    assert_int_equal(vmr_steady_estimate(g, x, N, NULL, &r), VMR_OK);
    assert_true(r.mean == r1.mean && r.err == r1.err && r.first_used == r1.first_used &&
                r.reason == r1.reason);
    assert_true(o.transient_strain == 1.0 && o.min_drop_fraction == 0.0 && o.min_blocks == 8 &&
                o.drift_threshold == 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_block_error_ar1), cmocka_unit_test(test_coverage),
        cmocka_unit_test(test_transient_cut),   cmocka_unit_test(test_drift),
        cmocka_unit_test(test_too_short),       cmocka_unit_test(test_block_levels),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_stop_rule_two_scales),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
