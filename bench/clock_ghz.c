#define _POSIX_C_SOURCE 200809L
/* The core's effective clock, for cycles per vertex-step without hardware
 * counters (the project's VM has none): a chain of dependent 64-bit adds
 * retires one add per cycle on every x86-64 core of the last decade, so
 * adds per second is the clock in Hz. Prints GHz (median of 7). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "bench_util.h"

int main(void)
{
    const long n = 400000000L; /* 8 adds per iteration */
    double g[7];
    for (int r = 0; r < 7; r++) {
        uint64_t a = (uint64_t)r;
        double t0 = bench_now();
        for (long i = 0; i < n; i++) {
            __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
                             "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
                             : "+r"(a));
        }
        double t = bench_now() - t0;
        g[r] = 8.0 * (double)n / t / 1e9;
        if (a == 1) /* keep a alive */
            puts("");
    }
    qsort(g, 7, sizeof g[0], bench_cmp_double);
    printf("%.3f GHz (median of 7; min %.3f max %.3f)\n", g[3], g[0], g[6]);
    return 0;
}
