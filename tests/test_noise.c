/* Thermal noise version 2 (src/rng.c, docs/physics.md "Thermal noise"):
 * the SIMD variants and the block layout bit for bit, then the statistics
 * of 2e7 draws against the unit Gaussian: moments, tails, the CDF, the
 * angle, and the correlations that the layout could introduce (x with y,
 * the two vertices of one Philox call, consecutive steps). Every tolerance
 * is 5 standard errors of the estimate under the null hypothesis, stated
 * next to it; a failing draw of a correct generator happens about once in
 * 1e6 runs per check. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "core.h"

static const double PI = 3.14159265358979323846;
#define NV 2000   /* vertices per step: 31 full blocks of 64 and a partial one */
#define NSTEP 5000 /* 1e7 pairs, 2e7 draws */

/* Every variant the CPU has gives the generic variant's bits, for lengths
 * that end inside the first or the second half of a block, and each
 * vertex's pair is the one computed alone from Random123 (vmr_rng_gauss2_one):
 * the numbers do not depend on the number of vertices or the SIMD width. */
static void test_v2_variants_and_layout(void **state)
{
    (void)state;
    static const int ns[] = {1, 7, 31, 32, 33, 63, 64, 65, 100, 200, 333, 1000};
    static const uint64_t seeds[] = {0, 7, 0xdeadbeefcafef00dULL};
    static const uint64_t steps[] = {0, 123456, (1ULL << 40) + 5};
    double *ax = malloc(1000 * sizeof *ax), *ay = malloc(1000 * sizeof *ay);
    double *bx = malloc(1000 * sizeof *bx), *by = malloc(1000 * sizeof *by);
    int tested = 0;
    for (size_t a = 0; a < 3; a++)
        for (size_t b = 0; b < 3; b++)
            for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
                int n = ns[k];
                assert_int_equal(vmr_rng_gauss2_variant(0, seeds[a], 3, steps[b], n, ax, ay), 0);
                for (int i = 0; i < n; i++) {
                    double x, y;
                    vmr_rng_gauss2_one(seeds[a], 3, steps[b], (uint32_t)i, &x, &y);
                    assert_memory_equal(&x, ax + i, sizeof x);
                    assert_memory_equal(&y, ay + i, sizeof y);
                }
                for (int var = 1; var < 3; var++) {
                    if (vmr_rng_gauss2_variant(var, seeds[a], 3, steps[b], n, bx, by) != 0)
                        continue; /* this CPU lacks the variant */
                    tested++;
                    assert_memory_equal(ax, bx, (size_t)n * sizeof *ax);
                    assert_memory_equal(ay, by, (size_t)n * sizeof *ay);
                }
                /* the dispatched version 2 is one of them; version 1 is the original */
                vmr_rng_gauss_pairs_v(2, seeds[a], 3, steps[b], n, bx, by);
                assert_memory_equal(ax, bx, (size_t)n * sizeof *ax);
                vmr_rng_gauss_pairs_v(1, seeds[a], 3, steps[b], n, bx, by);
                vmr_rng_gauss_pairs(seeds[a], 3, steps[b], n, ax, ay);
                assert_memory_equal(ax, bx, (size_t)n * sizeof *ax);
                assert_memory_equal(ay, by, (size_t)n * sizeof *ay);
            }
    print_message("version 2: %d SIMD variant cases identical to the generic one and to the one-vertex reference "
                  "(this CPU: %s)\n", tested, vmr_simd());
    free(ax);
    free(ay);
    free(bx);
    free(by);
}

/* the binary32 log of the radius against libm: relative error of ln u */
static void test_v2_logf(void **state)
{
    (void)state;
    double worst = 0;
    for (uint32_t k = 0; k < (1u << 31) - 4096; k += 4099) {
        float v = (float)(int32_t)k + 0.5f; /* the kernel's v, u = v 2^-31 */
        double u = (double)v * 0x1p-31;
        double ref = log(u), got = vmr_rng_logf((float)u);
        double err = ref == 0 ? fabs(got) : fabs(got - ref) / fabs(ref);
        worst = err > worst ? err : worst;
    }
    print_message("binary32 log: worst relative error %.3g (binary32 epsilon 1.19e-7)\n", worst);
    assert_true(worst < 4e-7);
}

static double phi(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

static void test_v2_statistics(void **state)
{
    (void)state;
    double *gx = malloc(NV * sizeof *gx), *gy = malloc(NV * sizeof *gy);
    double *px = malloc(NV * sizeof *px), *py = malloc(NV * sizeof *py);
    double m[7] = {0}, n = 0, cxy = 0, nxy = 0, cpair = 0, cpair2 = 0, npair = 0, cstep = 0, nstep = 0;
    double tail[6] = {0}, gmax = 0, crr = 0, cra = 0;
    enum { NB = 100, NA = 64 };
    double bins[NB] = {0}, abins[NA] = {0};
    for (int t = 0; t < NSTEP; t++) {
        vmr_rng_gauss_pairs_v(2, 20261221, 1, (uint64_t)t, NV, gx, gy);
        for (int i = 0; i < NV; i++) {
            double g[2] = {gx[i], gy[i]};
            for (int k = 0; k < 2; k++) {
                double x = g[k], p = 1;
                for (int j = 1; j <= 6; j++) {
                    p *= x;
                    m[j] += p;
                }
                n++;
                double ax = fabs(x);
                gmax = ax > gmax ? ax : gmax;
                for (int j = 2; j <= 5; j++)
                    tail[j] += ax > j;
                int b = (int)(phi(x) * NB);
                bins[b < NB ? b : NB - 1]++;
            }
            double th = atan2(gy[i], gx[i]) + PI; /* [0, 2 pi] */
            int a = (int)(th / (2 * PI) * NA);
            abins[a < NA ? a : NA - 1]++;
            cxy += gx[i] * gy[i];
            nxy++;
            /* the two vertices of one Philox call: lanes l and l + 32 of a block */
            if (i % 64 < 32 && i + 32 < NV) {
                cpair += gx[i] * gx[i + 32] + gy[i] * gy[i + 32] + gx[i] * gy[i + 32] + gy[i] * gx[i + 32];
                cpair2 += (gx[i] * gx[i] - 1) * (gx[i + 32] * gx[i + 32] - 1) +
                          (gy[i] * gy[i] - 1) * (gy[i + 32] * gy[i + 32] - 1);
                /* the radius of one against the radius and the anisotropy of the other */
                double ri = gx[i] * gx[i] + gy[i] * gy[i], rj = gx[i + 32] * gx[i + 32] + gy[i + 32] * gy[i + 32];
                crr += (ri - 2) * (rj - 2);
                cra += (rj - 2) * (gx[i] * gx[i] - gy[i] * gy[i]) + (ri - 2) * (gx[i + 32] * gx[i + 32] - gy[i + 32] * gy[i + 32]);
                npair++;
            }
            if (t > 0) {
                cstep += gx[i] * px[i] + gy[i] * py[i];
                nstep += 2;
            }
        }
        memcpy(px, gx, NV * sizeof *gx);
        memcpy(py, gy, NV * sizeof *gy);
    }
    /* moments: Var(g^k) = E g^2k - (E g^k)^2: 1, 2, 15, 96, 945, 10170 */
    static const double mom[7] = {0, 0, 1, 0, 3, 0, 15}, var[7] = {0, 1, 2, 15, 96, 945, 10170};
    for (int j = 1; j <= 6; j++) {
        double est = m[j] / n, se = sqrt(var[j] / n);
        print_message("E g^%d = %.5f (exact %g, %.2f standard errors)\n", j, est, mom[j], (est - mom[j]) / se);
        assert_true(fabs(est - mom[j]) < 5 * se);
    }
    /* tails: counts are Poisson (binomial) about n P(|g| > k) = n erfc(k / sqrt 2) */
    for (int j = 2; j <= 5; j++) {
        double ex = n * erfc(j / sqrt(2.0)), se = sqrt(ex);
        print_message("|g| > %d: %.0f draws, expected %.1f (%.2f standard errors)\n", j, tail[j], ex,
                      (tail[j] - ex) / se);
        assert_true(fabs(tail[j] - ex) < 5 * se);
    }
    /* the truncation: no draw beyond sqrt(64 ln 2) = 6.660 */
    print_message("largest |g| %.4f (bound %.4f)\n", gmax, sqrt(64 * log(2.0)));
    assert_true(gmax <= sqrt(64 * log(2.0)) * (1 + 1e-6));
    /* the CDF: chi-square of 100 equiprobable bins of Phi(g), 99 degrees of
     * freedom (mean 99, sd sqrt(198) = 14.1): below 99 + 5 sd */
    double chi = 0, e = n / NB;
    for (int b = 0; b < NB; b++)
        chi += (bins[b] - e) * (bins[b] - e) / e;
    print_message("CDF chi-square %.1f for 99 degrees of freedom (limit %.1f)\n", chi, 99 + 5 * sqrt(198.0));
    assert_true(chi < 99 + 5 * sqrt(198.0));
    /* the angle of (gx, gy): 64 equal bins, chi-square for 63 degrees of freedom */
    double achi = 0, ea = nxy / NA;
    for (int a = 0; a < NA; a++)
        achi += (abins[a] - ea) * (abins[a] - ea) / ea;
    print_message("angle chi-square %.1f for 63 degrees of freedom (limit %.1f)\n", achi, 63 + 5 * sqrt(126.0));
    assert_true(achi < 63 + 5 * sqrt(126.0));
    /* correlations: each product of independent unit Gaussians has variance 1
     * (of (g^2 - 1)(g'^2 - 1): 4); sums of k products: variance k */
    double rxy = cxy / nxy, rpair = cpair / npair, rpair2 = cpair2 / npair, rstep = cstep / nstep;
    print_message("corr x-y %.2e (%.2f se), same call %.2e (%.2f se), squares same call %.2e (%.2f se), "
                  "consecutive steps %.2e (%.2f se)\n",
                  rxy, rxy * sqrt(nxy), rpair, rpair * sqrt(npair / 4), rpair2, rpair2 * sqrt(npair / 8),
                  rstep, rstep * sqrt(nstep));
    assert_true(fabs(rxy) < 5 / sqrt(nxy));
    assert_true(fabs(rpair) < 5 * sqrt(4 / npair));
    assert_true(fabs(rpair2) < 5 * sqrt(8 / npair));
    assert_true(fabs(rstep) < 5 / sqrt(nstep));
    /* |g|^2 is exponential of mean 2 and variance 4; gx^2 - gy^2 has variance 4 */
    double rrr = crr / npair, rra = cra / npair;
    print_message("same call: radius^2-radius^2 %.2e (%.2f se), radius^2-anisotropy %.2e (%.2f se)\n", rrr,
                  rrr * sqrt(npair / 16), rra, rra * sqrt(npair / 32));
    assert_true(fabs(rrr) < 5 * sqrt(16 / npair));
    assert_true(fabs(rra) < 5 * sqrt(32 / npair));
    free(gx);
    free(gy);
    free(px);
    free(py);
}

/* The state keeps the version: 2 as the record "noise", 1 by its absence
 * (the bytes of a file from before the key); a sim run on from either
 * continues with its own noise. */
static void test_state_keeps_version(void **state)
{
    (void)state;
    for (int ver = 1; ver <= 2; ver++) {
        vmr_params p;
        vmr_params_default(&p);
        assert_int_equal(p.noise, 2);
        p.N = 16;
        p.T = 1e-3;
        p.noise = ver;
        vmr_sim *s, *r;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        assert_int_equal(vmr_sim_run(s, 50), 0);
        unsigned char *b;
        size_t len;
        assert_int_equal(vmr_sim_serialize(s, &b, &len), 0);
        /* record names are 16 bytes, zero padded */
        char rec[16] = "noise";
        int found = 0;
        for (size_t i = 0; i + 16 <= len; i++)
            found |= memcmp(b + i, rec, 16) == 0;
        assert_int_equal(found, ver == 2);
        assert_true(vmr_test_has_bytes(b, len, "noise_stream"));
        assert_int_equal(vmr_sim_deserialize(b, len, &r), 0);
        assert_int_equal(vmr_sim_params(r)->noise, ver);
        /* both continue alike, bit for bit */
        assert_int_equal(vmr_sim_run(s, 30), 0);
        assert_int_equal(vmr_sim_run(r, 30), 0);
        unsigned char *b1, *b2;
        size_t l1, l2;
        assert_int_equal(vmr_sim_serialize(s, &b1, &l1), 0);
        assert_int_equal(vmr_sim_serialize(r, &b2, &l2), 0);
        assert_int_equal(l1, l2);
        assert_memory_equal(b1, b2, l1);
        free(b);
        free(b1);
        free(b2);
        vmr_sim_free(&s);
        vmr_sim_free(&r);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_v2_variants_and_layout),
        cmocka_unit_test(test_v2_logf),
        cmocka_unit_test(test_v2_statistics),
        cmocka_unit_test(test_state_keeps_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
