/* Shear protocol: Lees-Edwards offset and strain, rate or stress control. */
#include "core.h"

/* Tissue shear stress sigma_xy from the virial sums of the last force
 * evaluation. The paper's per-cell tensor uses each cell's own tension, so
 * its area-weighted mean carries half the tension part of the virial. */
double vmr_shear_sigma_xy(struct vmr_sim *s, int convention)
{
    vmr_sim_virial(s, 1);
    double f = convention == VMR_STRESS_PAPER ? 0.5 : 1.0;
    return f * s->vir_t[1] / s->sum_area;
}

/* Advance the clock by dt. Under stress control the rate obeys
 * d gdot/dt = B (sigma0 - sigma(t)) with sigma from this step's forces. */
void vmr_shear_advance(struct vmr_sim *s)
{
    const double dt = s->p.dt;
    vmr_box_add_offset(&s->m, s->gdot * s->m.Ly * dt);
    s->strain += s->gdot * dt;
    if (s->p.shear_mode == VMR_SHEAR_STRESS) {
        double sig = vmr_shear_sigma_xy(s, s->p.stress_convention);
        s->gdot += dt * s->p.B * (s->p.stress - sig);
    }
}
