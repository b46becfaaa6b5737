#define _POSIX_C_SOURCE 200809L
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

char *vmr_test_tmpdir(const char *tag)
{
    static char bufs[8][512];
    static int k;
    char *b = bufs[k++ % 8];
    snprintf(b, 512, "%s/testtmp/%s_%d_XXXXXX", VMR_BINARY_DIR, tag, (int)getpid());
    char cmd[600];
    snprintf(cmd, sizeof cmd, "mkdir -p %s/testtmp", VMR_BINARY_DIR);
    if (system(cmd) != 0)
        return NULL;
    return mkdtemp(b);
}

int vmr_test_system(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

double vmr_test_reldiff(double a, double b, double floor)
{
    double m = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (m < floor)
        m = floor;
    return fabs(a - b) / m;
}

vmr_sim *vmr_test_sim(int N, double p0, uint64_t seed)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = N;
    p.p0 = p0;
    p.seed = seed;
    vmr_sim *s = NULL;
    int st = vmr_sim_create(&p, &s);
    if (st)
        fprintf(stderr, "vmr_sim_create: %s\n", vmr_error_detail());
    return s;
}

vmr_sim *vmr_test_hex_tissue(double p0, int nx, int ny, double a)
{
    vmr_params p;
    vmr_params_default(&p);
    p.n_species = 1;
    p.A0[0] = 1.0;
    p.p0 = p0;
    p.N = nx * ny;
    double *x = malloc(nx * ny * sizeof *x), *y = malloc(nx * ny * sizeof *y);
    double dy = a * sqrt(3.0) / 2;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            x[j * nx + i] = (i + 0.5 * (j % 2) + 0.25) * a;
            y[j * nx + i] = (j + 0.5) * dy;
        }
    vmr_sim *s = NULL;
    if (vmr_sim_create_from_points(&p, nx * ny, x, y, nx * a, ny * dy, &s) != 0)
        fprintf(stderr, "hexagonal tissue: %s\n", vmr_error_detail());
    free(x);
    free(y);
    return s;
}
