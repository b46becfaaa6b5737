/* The regular hexagonal tissue (tissue.initial = hexagonal) and its analytic
 * shear response (docs/protocols.md "Hexagonal reference"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core.h"

/* mean of the species' A0 (the area of every hexagon) */
static double mean_A0(const vmr_params *p)
{
    double a = 0.0;
    for (int i = 0; i < p->n_species; i++)
        a += p->A0[i];
    return a / p->n_species;
}

int vmr_hexagonal_lattice(const vmr_params *p, int *nxo, int *nyo, double *Lxo, double *Lyo)
{
    if (!p)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hexagonal_lattice: NULL parameters");
    int N = p->N, nx = 0, ny = 0;
    if (p->hex_nx > 0) {
        nx = p->hex_nx;
        if (N % nx != 0 || (N / nx) % 2 != 0 || N / nx < 2 || nx < 2)
            return vmr_fail(VMR_ERR_INVALID,
                            "tissue.hex_nx = %d does not divide tissue.N = %d into an even number (>= 2) of rows; "
                            "the hexagonal lattice needs N = hex_nx x ny with ny even",
                            nx, N);
        ny = N / nx;
    } else {
        /* the factorisation N = nx ny, ny even, nx >= 2, whose box
         * nx a x ny a sqrt(3)/2 is closest to square (the smaller ny on a tie) */
        double best = HUGE_VAL;
        for (int y = 2; y <= N / 2; y += 2) {
            if (N % y != 0)
                continue;
            int x = N / y;
            double d = fabs(log(x / (y * (sqrt(3.0) / 2.0))));
            if (d < best - 1e-12) {
                best = d;
                nx = x;
                ny = y;
            }
        }
        if (!ny)
            return vmr_fail(VMR_ERR_INVALID,
                            "tissue.initial = hexagonal needs tissue.N = nx x ny with ny even and nx >= 2; "
                            "N = %d has no such factorisation (take an even N, e.g. %d)",
                            N, N + 1);
    }
    double a = sqrt(2.0 * mean_A0(p) / sqrt(3.0));
    if (nxo)
        *nxo = nx;
    if (nyo)
        *nyo = ny;
    if (Lxo)
        *Lxo = nx * a;
    if (Lyo)
        *Lyo = ny * a * (sqrt(3.0) / 2.0);
    return VMR_OK;
}

int vmr_hexagonal_create(const vmr_params *p, vmr_sim **out)
{
    int nx, ny;
    double Lx, Ly;
    int st = vmr_hexagonal_lattice(p, &nx, &ny, &Lx, &Ly);
    if (st)
        return st;
    int n = nx * ny;
    double a = Lx / nx, h = Ly / ny;
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return vmr_fail(VMR_ERR_NOMEM, "hexagonal lattice of %d cells", n);
    }
    /* the centres sit a quarter spacing and half a row off the box edges, so
     * that no tessellation vertex lies on a box edge (vertices at y = (j + 1/6) h
     * and (j + 5/6) h, x at odd multiples of a/4) */
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            x[j * nx + i] = (i + 0.5 * (j % 2) + 0.25) * a;
            y[j * nx + i] = (j + 0.5) * h;
        }
    st = vmr_sim_create_from_points(p, n, x, y, Lx, Ly, out);
    free(x);
    free(y);
    return st;
}

#define P6 3.7224194364083982 /* sqrt(8 sqrt 3), the perimeter of the regular hexagon of unit area */

/* NAN when the reference does not apply to p */
static int reference_applies(const vmr_params *p)
{
    for (int i = 1; i < p->n_species; i++)
        if (p->A0[i] != p->A0[0])
            return 0;
    for (int k = 0; k < VMR_MAX_FORCE_PARAMS; k++)
        if (p->force_param[k] != 0.0)
            return 0;
    if (p->active_model != VMR_ACTIVE_NONE)
        return 0;
    return !p->forces[0] || strcmp(p->forces, "area_perimeter") == 0;
}

double vmr_hexagonal_shear_modulus(const vmr_params *p, int convention)
{
    if (!p || !reference_applies(p))
        return NAN;
    double G = p->p0 < P6 ? p->KP * P6 * (P6 - p->p0) / 2.0 : 0.0;
    return convention == VMR_STRESS_PAPER ? G / 2.0 : G;
}

double vmr_hexagonal_shear_stress(const vmr_params *p, int convention, double gamma)
{
    if (!p || !reference_applies(p))
        return NAN;
    double A0 = p->A0[0], rA = sqrt(A0);
    double r = sqrt(1.0 + gamma * gamma / 4.0);
    double P = P6 * rA * r, dP = P6 * rA * (gamma / 4.0) / r;
    double sig = 2.0 * p->KP * (P - p->p0 * rA) * dP / A0;
    return convention == VMR_STRESS_PAPER ? sig / 2.0 : sig;
}
