/* Integrators: overdamped Euler-Maruyama with affine shear flow. The FIRE
 * minimiser lives in minimize.c. */
#include <math.h>
#include "core.h"

/* xi (dr/dt - gdot y e_x) = F + f, <f f> = 2 xi T delta: D = T / xi.
 * Explicit Euler-Maruyama; y is the stored coordinate in [0, Ly), which with
 * the Lees-Edwards offset growing at gdot Ly is the consistent flow field. */
static int euler_maruyama_step(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const int nv = m->nv;
    const double dt = s->p.dt, mob = dt / s->p.xi, gdt = s->gdot * dt;
    double *restrict x = m->x, *restrict y = m->y;
    const double *restrict fx = m->fx, *restrict fy = m->fy;
    const double Lx = m->Lx, Ly = m->Ly;
    int out = 0;
    s->geom_fresh = 0;
    if (s->p.T > 0.0) {
        vmr_rng_gauss_pairs(s->p.seed, s->noise_stream, (uint64_t)s->step, nv, s->gx, s->gy);
        const double amp = sqrt(2.0 * s->p.T * dt / s->p.xi);
        const double *restrict gx = s->gx, *restrict gy = s->gy;
        for (int v = 0; v < nv; v++) {
            double yv = y[v];
            double xn = x[v] + mob * fx[v] + gdt * yv + amp * gx[v];
            double yn = yv + mob * fy[v] + amp * gy[v];
            x[v] = xn;
            y[v] = yn;
            out |= (xn < 0.0) | (xn >= Lx) | (yn < 0.0) | (yn >= Ly);
        }
    } else {
        for (int v = 0; v < nv; v++) {
            double yv = y[v];
            double xn = x[v] + mob * fx[v] + gdt * yv;
            double yn = yv + mob * fy[v];
            x[v] = xn;
            y[v] = yn;
            out |= (xn < 0.0) | (xn >= Lx) | (yn < 0.0) | (yn >= Ly);
        }
    }
    /* the wrap stage only scans the vertices when one has left the box */
    s->needs_wrap = out != 0;
    return VMR_OK;
}

const vmr_integrator vmr_integrator_euler_maruyama = {"euler_maruyama", euler_maruyama_step};
