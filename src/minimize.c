/* FIRE energy minimisation (Bitzek et al. 2006) with T1s enabled.
 * Used by the preparation protocol after the quench to T = 0. */
#include <math.h>
#include <stdlib.h>
#include "core.h"

int vmr_sim_minimize(vmr_sim *s, double ftol, long maxit, long *iters)
{
    vmr_mesh *m = &s->m;
    const int nv = m->nv;
    double *vx = calloc((size_t)nv, sizeof *vx), *vy = calloc((size_t)nv, sizeof *vy);
    if (!vx || !vy) {
        free(vx);
        free(vy);
        return vmr_fail(VMR_ERR_NOMEM, "FIRE velocities");
    }
    const double dt0 = 0.02, dtmax = 0.2, finc = 1.1, fdec = 0.5, a0 = 0.1, fa = 0.99;
    const int nmin = 5;
    double dt = dt0, alpha = a0;
    int npos = 0;
    long it = 0;
    int st = VMR_ERR_NOCONV;
    const double new_len = s->p.t1_new_length * s->p.t1_threshold;
    for (it = 0; it < maxit; it++) {
        if (s->stop_fn && s->stop_fn(s->stop_user)) {
            st = vmr_fail(VMR_ERR_INTERRUPTED, "stopped at iteration %ld", it);
            break;
        }
        vmr_sim_compute_forces(s);
        double fmax2 = 0, P = 0, vv = 0, ff = 0;
        for (int v = 0; v < nv; v++) {
            double f2 = m->fx[v] * m->fx[v] + m->fy[v] * m->fy[v];
            fmax2 = f2 > fmax2 ? f2 : fmax2;
            P += m->fx[v] * vx[v] + m->fy[v] * vy[v];
            vv += vx[v] * vx[v] + vy[v] * vy[v];
            ff += f2;
        }
        /* the sum, not the maximum: a NaN force fails every comparison, so
         * the maximum skips it and a NaN state would read as converged */
        if (!isfinite(ff) || !isfinite(fmax2)) {
            st = vmr_fail(VMR_ERR_NUMERIC, "FIRE: non-finite forces at iteration %ld", it);
            break;
        }
        if (sqrt(fmax2) < ftol) {
            st = VMR_OK;
            break;
        }
        if (P > 0) {
            double mix = ff > 0 ? alpha * sqrt(vv / ff) : 0.0;
            for (int v = 0; v < nv; v++) {
                vx[v] = (1 - alpha) * vx[v] + mix * m->fx[v];
                vy[v] = (1 - alpha) * vy[v] + mix * m->fy[v];
            }
            if (++npos > nmin) {
                dt = dt * finc < dtmax ? dt * finc : dtmax;
                alpha *= fa;
            }
        } else {
            for (int v = 0; v < nv; v++)
                vx[v] = vy[v] = 0.0;
            dt *= fdec;
            alpha = a0;
            npos = 0;
        }
        for (int v = 0; v < nv; v++) {
            vx[v] += dt * m->fx[v];
            vy[v] += dt * m->fy[v];
            m->x[v] += dt * vx[v];
            m->y[v] += dt * vy[v];
        }
        s->geom_fresh = 0;
        vmr_box_wrap_all(m);
        int flips = vmr_mesh_t1_sweep(m, s->p.t1_threshold, new_len);
        if (flips > 0) {
            /* restart the inertia: the flipped vertices jumped */
            s->t1_count += flips;
            for (int v = 0; v < nv; v++)
                vx[v] = vy[v] = 0.0;
            npos = 0;
        }
    }
    if (st == VMR_ERR_NOCONV)
        vmr_fail(VMR_ERR_NOCONV, "FIRE did not reach max|F| < %g in %ld iterations", ftol, maxit);
    if (iters)
        *iters = it;
    free(vx);
    free(vy);
    return st;
}
