/* Random numbers: batched Philox against Random123, the fast transform
 * against libm, and the statistics of the Gaussians. */
#include <math.h>
#include <stdlib.h>
#include "testutil.h"
#include "core.h"

static void test_philox_matches_random123(void **state)
{
    const int n = 1000;
    uint32_t *w0 = malloc(n * 4), *w1 = malloc(n * 4), *w2 = malloc(n * 4);
    const uint64_t seeds[] = {0, 1, 0xdeadbeefcafef00dULL};
    const uint64_t steps[] = {0, 12345, (1ULL << 40) + 7};
    int tested = 0;
    for (int var = 0; var < 3; var++)
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            if (vmr_rng_words_batch(var, seeds[a], 1, steps[b], n, w0, w1, w2) != 0)
                continue; /* this CPU lacks the variant */
            tested++;
            for (int i = 0; i < n; i++) {
                uint32_t ref[4];
                vmr_rng_words(seeds[a], 1, steps[b], (uint32_t)i, ref);
                assert_int_equal(w0[i], ref[0]);
                assert_int_equal(w1[i], ref[1]);
                assert_int_equal(w2[i], ref[2]);
            }
        }
    print_message("%d variant/seed/step combinations checked; this CPU uses %s\n", tested, vmr_simd());
    assert_true(tested >= 9);
    free(w0);
    free(w1);
    free(w2);
}

/* Every SIMD variant gives bitwise the same Gaussians as the portable one. */
static void test_variants_identical(void **state)
{
    const int n = 333;
    double ax[333], ay[333], bx[333], by[333];
    vmr_rng_gauss_pairs_variant(0, 77, 1, 123456, n, ax, ay);
    int tested = 0;
    for (int var = 1; var < 3; var++) {
        if (vmr_rng_gauss_pairs_variant(var, 77, 1, 123456, n, bx, by) != 0)
            continue;
        tested++;
        assert_memory_equal(ax, bx, sizeof ax);
        assert_memory_equal(ay, by, sizeof ay);
    }
    print_message("%d SIMD variants identical to the portable one\n", tested);
}

static void test_fast_log(void **state)
{
    double worst = 0;
    for (int i = 1; i <= 200000; i++) {
        double u = (double)i / 200000.0;
        u = u * u * u; /* crowd towards 0 */
        double ref = log(u), got = vmr_rng_log(u);
        double err = ref == 0 ? fabs(got) : fabs(got - ref) / fabs(ref);
        worst = err > worst ? err : worst;
    }
    /* near 1, where log is tiny, the relative error matters most */
    for (int i = 1; i < 100000; i++) {
        double u = 1.0 - i * 0x1p-52;
        double err = fabs(vmr_rng_log(u) - log(u)) / fabs(log(u));
        worst = err > worst ? err : worst;
    }
    print_message("fast log: worst relative error %.3g\n", worst);
    assert_true(worst < 1e-13);
}

/* 2e6 Gaussians: mean, variance, kurtosis and x-y correlation within 5
 * standard errors (var of the sample variance 2/n, of the 4th moment 96/n). */
static void test_gaussian_moments(void **state)
{
    const int n = 4000, steps = 250;
    double *gx = malloc(n * sizeof *gx), *gy = malloc(n * sizeof *gy);
    double s1 = 0, s2 = 0, s4 = 0, sxy = 0, m = 0;
    for (int t = 0; t < steps; t++) {
        vmr_rng_gauss_pairs(99, 1, (uint64_t)t, n, gx, gy);
        for (int i = 0; i < n; i++) {
            double g[2] = {gx[i], gy[i]};
            for (int k = 0; k < 2; k++) {
                s1 += g[k];
                s2 += g[k] * g[k];
                s4 += g[k] * g[k] * g[k] * g[k];
                m++;
            }
            sxy += gx[i] * gy[i];
        }
    }
    double mean = s1 / m, var = s2 / m, m4 = s4 / m, cxy = sxy / (m / 2);
    print_message("mean %.2e var %.5f m4 %.4f corr %.2e over %.0f samples\n", mean, var, m4, cxy, m);
    assert_true(fabs(mean) < 5 / sqrt(m));
    assert_true(fabs(var - 1) < 5 * sqrt(2 / m));
    assert_true(fabs(m4 - 3) < 5 * sqrt(96 / m));
    assert_true(fabs(cxy) < 5 / sqrt(m / 2));
    /* different steps give different numbers, the same step the same */
    double a[4], b[4], c[4], d[4];
    vmr_rng_gauss_pairs(99, 1, 5, 4, a, b);
    vmr_rng_gauss_pairs(99, 1, 5, 4, c, d);
    for (int i = 0; i < 4; i++)
        assert_true(a[i] == c[i] && b[i] == d[i]);
    vmr_rng_gauss_pairs(99, 1, 6, 4, c, d);
    assert_true(a[0] != c[0]);
    free(gx);
    free(gy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_philox_matches_random123),
        cmocka_unit_test(test_variants_identical),
        cmocka_unit_test(test_fast_log),
        cmocka_unit_test(test_gaussian_moments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
