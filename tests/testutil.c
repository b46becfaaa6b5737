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

int vmr_test_has_bytes(const unsigned char *b, size_t len, const char *s)
{
    size_t k = strlen(s);
    for (size_t i = 0; i + k <= len; i++)
        if (memcmp(b + i, s, k) == 0)
            return 1;
    return 0;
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

vmr_sim *vmr_test_reload(vmr_sim *s)
{
    unsigned char *buf;
    size_t len;
    vmr_sim *r = NULL;
    if (vmr_sim_serialize(s, &buf, &len) != 0)
        return NULL;
    if (vmr_sim_deserialize(buf, len, &r) != 0)
        r = NULL;
    free(buf);
    return r;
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

/* max_v |F_v - F_fd| / max_v |F_v| with central differences of the energy
 * (step h), the test every force term must pass. */
double vmr_test_force_fd_error(vmr_sim *s, double h)
{
    int nv = vmr_sim_nverts(s);
    double *fx = malloc(nv * sizeof *fx), *fy = malloc(nv * sizeof *fy);
    vmr_sim_forces(s, fx, fy);
    double fmax = 0, err = 0;
    for (int v = 0; v < nv; v++) {
        double x0 = vmr_sim_x(s)[v], y0 = vmr_sim_y(s)[v], g[2];
        for (int d = 0; d < 2; d++) {
            double dx = d == 0 ? h : 0, dy = d == 1 ? h : 0;
            vmr_sim_move_vertex(s, v, x0 + dx, y0 + dy);
            double ep = vmr_sim_energy(s);
            vmr_sim_move_vertex(s, v, x0 - dx, y0 - dy);
            double em = vmr_sim_energy(s);
            vmr_sim_move_vertex(s, v, x0, y0);
            g[d] = -(ep - em) / (2 * h);
        }
        fmax = fmax > hypot(fx[v], fy[v]) ? fmax : hypot(fx[v], fy[v]);
        double e = hypot(fx[v] - g[0], fy[v] - g[1]);
        err = e > err ? e : err;
    }
    free(fx);
    free(fy);
    return fmax > 0 ? err / fmax : err;
}
