/* Shear protocol: Lees-Edwards offset and strain, rate or stress control. */
#include <math.h>
#include "core.h"

/* Tissue shear stress sigma_xy from the virial sums of the last force
 * evaluation. The paper's per-cell tensor uses each cell's own tension, so
 * its area-weighted mean carries half the tension part of the virial. */
double vmr_shear_sigma_xy(struct vmr_sim *s, int convention)
{
    vmr_sim_virial(s, 1);
    double f = convention == VMR_STRESS_PAPER ? 0.5 : 1.0;
    double sig = f * s->vir_t[1] / s->sum_area;
    if (s->p.active_stress == VMR_ACTIVE_STRESS_SWIM) {
        double sw[3];
        vmr_active_swim_stress(s, sw);
        sig += sw[1];
    }
    return sig;
}

/* Oscillatory shear: the imposed strain gamma0 sin(omega t_k) at step k,
 * t_k = k dt from the clock's step count (no accumulated phase: a resumed
 * run computes the same bits). */
double vmr_shear_osc_strain(const struct vmr_sim *s, long step)
{
    return s->p.osc_amplitude * sin(s->p.osc_frequency * ((double)step * s->p.dt));
}

/* The rate of step k -> k + 1 under shear.mode = oscillatory: the mean rate
 * (gamma(t_{k+1}) - gamma(t_k)) / dt over the step, so that the strain and the
 * Lees-Edwards offset follow gamma0 sin(omega t) at every step (to rounding);
 * it is gamma0 omega cos(omega (t_k + dt/2)) times sinc(omega dt / 2). Set
 * before the integrator moves the vertices. */
void vmr_shear_osc_set_rate(struct vmr_sim *s)
{
    s->gdot = (vmr_shear_osc_strain(s, s->step + 1) - vmr_shear_osc_strain(s, s->step)) / s->p.dt;
}

/* Advance the clock by dt. Under stress control the rate obeys
 * d gdot/dt = B (sigma0 - sigma(t)) with sigma from this step's forces.
 * A rate that shears the tissue by more than VMR_MAX_STEP_STRAIN in a step
 * (or is not finite) is a blow-up of the feedback: VMR_ERR_BLOWUP, which also
 * keeps the Lees-Edwards offset and the image counts in range (src/box.c). */
int vmr_shear_advance(struct vmr_sim *s)
{
    const double dt = s->p.dt;
    char cause[512];
    if (vmr_box_add_offset(&s->m, s->gdot * s->m.Ly * dt) != 0) {
        vmr_params_blowup_cause(&s->p, cause, sizeof cause);
        return vmr_fail(VMR_ERR_BLOWUP,
                        "numerical blow-up at step %ld (time %g): the Lees-Edwards offset cannot move by %g "
                        "(shear rate %g). Likely cause: %s", s->step + 1, s->time + dt, s->gdot * s->m.Ly * dt,
                        s->gdot, cause);
    }
    s->strain += s->gdot * dt;
    if (s->p.shear_mode == VMR_SHEAR_STRESS || s->p.shear_mode == VMR_SHEAR_OSC_STRESS) {
        double sig = vmr_shear_sigma_xy(s, s->p.stress_convention);
        /* oscillatory_stress: the target sigma0 sin(omega t_k) of this step's forces */
        double target = s->p.shear_mode == VMR_SHEAR_STRESS
                            ? s->p.stress
                            : s->p.osc_amplitude * sin(s->p.osc_frequency * ((double)s->step * dt));
        s->gdot += dt * s->p.B * (target - sig);
        if (!(fabs(s->gdot) * dt <= VMR_MAX_STEP_STRAIN)) {
            vmr_params_blowup_cause(&s->p, cause, sizeof cause);
            return vmr_fail(VMR_ERR_BLOWUP,
                            "numerical blow-up at step %ld (time %g): the shear rate is %g (sigma_xy = %g), a "
                            "strain of %g per step (at most %g). Likely cause: %s", s->step + 1, s->time + dt,
                            s->gdot, sig, fabs(s->gdot) * dt, VMR_MAX_STEP_STRAIN, cause);
        }
    }
    return VMR_OK;
}
