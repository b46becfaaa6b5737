/* Helpers of the benchmark programs (not a test, not the library). */
#ifndef VMRHEO_BENCH_UTIL_H
#define VMRHEO_BENCH_UTIL_H
#include <time.h>

/* Monotonic wall clock in seconds. */
static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* qsort comparison of doubles, ascending. */
static inline int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
#endif
