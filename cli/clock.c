/* The wall clock of progress lines, run.json's wall_seconds and the sweep's ETA. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>
#include "cli.h"

double vmr_cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
