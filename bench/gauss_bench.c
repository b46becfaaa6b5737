#define _POSIX_C_SOURCE 200809L
/* The thermal noise's cost per Gaussian against GSL's generators: vmrheo's
 * noise versions 1 and 2 (counter-based Philox4x32-10 and a vectorised
 * Box-Muller, at the CPU's SIMD level or VMR_SIMD's) and, for reference,
 * GSL's ziggurat and Box-Muller (polar) on its taus2 and mt19937 generators
 * (sequential, not counter-based: they could not key a vertex's noise by
 * (seed, stream, step, vertex)). Blocks of 512 vertices, the step's shape.
 * docs/performance.md, "Noise version 2". Not a test.
 *
 * usage: vmr_gauss_bench [ROUNDS=20000]
 */
#include <stdio.h>
#include <stdlib.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include "bench_util.h"
#include "core.h"

#define NB 512

int main(int argc, char **argv)
{
    int rounds = argc > 1 ? atoi(argv[1]) : 20000;
    static double gx[NB], gy[NB];
    double acc = 0.0, per = 1e9 / (2.0 * NB * rounds);
    printf("simd %s, %d rounds of %d pairs\n", vmr_simd(), rounds, NB);
    for (int v = 1; v <= 2; v++) {
        double t0 = bench_now();
        for (int r = 0; r < rounds; r++) {
            vmr_rng_gauss_pairs_v(v, 7, 1, (uint64_t)r, NB, gx, gy);
            acc += gx[r % NB];
        }
        printf("vmrheo noise version %d: %.2f ns per Gaussian\n", v, per * (bench_now() - t0));
    }
    const gsl_rng_type *types[] = {gsl_rng_taus2, gsl_rng_mt19937};
    for (int k = 0; k < 2; k++) {
        gsl_rng *g = gsl_rng_alloc(types[k]);
        double ns[2];
        for (int f = 0; f < 2; f++) {
            double (*draw)(const gsl_rng *, double) = f ? gsl_ran_gaussian : gsl_ran_gaussian_ziggurat;
            double t0 = bench_now();
            for (int r = 0; r < rounds; r++) {
                for (int i = 0; i < NB; i++) {
                    gx[i] = draw(g, 1.0);
                    gy[i] = draw(g, 1.0);
                }
                acc += gx[r % NB];
            }
            ns[f] = per * (bench_now() - t0);
        }
        printf("GSL %s: ziggurat %.2f ns, Box-Muller (polar) %.2f ns per Gaussian\n", gsl_rng_name(g), ns[0], ns[1]);
        gsl_rng_free(g);
    }
    return acc == 12345.0; /* keeps the draws from being optimised away */
}
