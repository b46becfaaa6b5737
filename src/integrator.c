/* Integrators: overdamped Euler-Maruyama with affine shear flow. The FIRE
 * minimiser lives in minimize.c. */
#include <math.h>
#include "core.h"

/* One Euler-Maruyama move of n vertices (amp = 0: no noise, gx, gy unread);
 * returns whether a vertex left [0, Lx) x [0, Ly). */
VMR_ALWAYS_INLINE long em_move_body(int n, double *restrict x, double *restrict y, const double *restrict fx,
                                    const double *restrict fy, const double *restrict gx,
                                    const double *restrict gy, double mob, double gdt, double amp, double Lx,
                                    double Ly)
{
    long out = 0; /* 64-bit like the doubles, so the test vectorises */
    if (amp > 0.0) {
        for (int v = 0; v < n; v++) {
            double yv = y[v];
            double xn = x[v] + mob * fx[v] + gdt * yv + amp * gx[v];
            double yn = yv + mob * fy[v] + amp * gy[v];
            x[v] = xn;
            y[v] = yn;
            out |= (long)(xn < 0.0) | (long)(xn >= Lx) | (long)(yn < 0.0) | (long)(yn >= Ly);
        }
    } else {
        for (int v = 0; v < n; v++) {
            double yv = y[v];
            double xn = x[v] + mob * fx[v] + gdt * yv;
            double yn = yv + mob * fy[v];
            x[v] = xn;
            y[v] = yn;
            out |= (long)(xn < 0.0) | (long)(xn >= Lx) | (long)(yn < 0.0) | (long)(yn >= Ly);
        }
    }
    return out;
}
VMR_SIMD_KERNEL(long, em_move,
                (int n, double *restrict x, double *restrict y, const double *restrict fx, const double *restrict fy,
                 const double *restrict gx, const double *restrict gy, double mob, double gdt, double amp,
                 double Lx, double Ly),
                (n, x, y, fx, fy, gx, gy, mob, gdt, amp, Lx, Ly))

/* xi (dr/dt - gdot y e_x) = F + f, <f f> = 2 xi T delta: D = T / xi.
 * Explicit Euler-Maruyama; y is the stored coordinate in [0, Ly), which with
 * the Lees-Edwards offset growing at gdot Ly is the consistent flow field. */
static int euler_maruyama_step(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const double dt = s->p.dt, mob = dt / s->p.xi, gdt = s->gdot * dt;
    double amp = 0.0;
    s->geom_fresh = 0;
    if (s->p.T > 0.0) {
        vmr_rng_gauss_pairs(s->p.seed, s->noise_stream, (uint64_t)s->step, m->nv, s->gx, s->gy);
        amp = sqrt(2.0 * s->p.T * dt / s->p.xi);
    }
    /* the wrap stage only scans the vertices when one has left the box */
    s->needs_wrap = em_move(m->nv, m->x, m->y, m->fx, m->fy, s->gx, s->gy, mob, gdt, amp, m->Lx, m->Ly) != 0;
    return VMR_OK;
}

const vmr_integrator vmr_integrator_euler_maruyama = {"euler_maruyama", euler_maruyama_step};
