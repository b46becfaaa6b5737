/* Parameters: the paper's defaults and the checks, driven by the parameter
 * table (src/param_table.c), the combinations of keys that the table cannot
 * check, and applying the names (integrator, force terms) to a simulation. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "param_table.h"

void vmr_params_default(vmr_params *p)
{
    int n;
    const vmr_param *t = vmr_params_table(&n);
    memset(p, 0, sizeof *p);
    vmr_param_table_defaults(t, n, p);
}

/* Largest relaxation rate of the area-perimeter forces times the friction,
 * lambda in F ~ -lambda dr: overdamped Euler is stable for dt lambda / xi < 2.
 * Fit to the measured stability limit of prepared tissues (p0 = 3.9,
 * A0 = 0.8/1.2; KA, KP from 1 to 100; docs/physics.md "Stability of the
 * time step"): lambda = 5 KA max(A0) + 16 KP. */
double vmr_params_stiffness(const vmr_params *p)
{
    double amax = p->A0[0];
    for (int i = 1; i < p->n_species && i < VMR_MAX_SPECIES; i++)
        amax = p->A0[i] > amax ? p->A0[i] : amax;
    return 5.0 * p->KA * amax + 16.0 * p->KP;
}

void vmr_params_blowup_cause(const vmr_params *p, char *buf, size_t n)
{
    double r = p->dt * vmr_params_stiffness(p) / p->xi;
    double amin = p->A0[0];
    for (int i = 1; i < p->n_species && i < VMR_MAX_SPECIES; i++)
        amin = p->A0[i] < amin ? p->A0[i] : amin;
    double Tn = p->T + (vmr_active_white(p) ? p->active_T : 0.0); /* AOUP at tau_p = 0 adds its T_a */
    double noise = sqrt(2.0 * Tn * p->dt / p->xi) / sqrt(amin);
    if (r > 0.8)
        snprintf(buf, n, "dynamics.dt = %g is too large for tissue.KA = %g, tissue.KP = %g and dynamics.xi = %g "
                 "(dt (5 KA max(A0) + 16 KP) / xi = %.3g; overdamped Euler is stable below about 2 near "
                 "equilibrium, less in a hot or freshly tessellated tissue)", p->dt, p->KA, p->KP, p->xi, r);
    else if (noise > 0.3)
        snprintf(buf, n, "dynamics.T = %g%s is too high for dynamics.dt = %g (the noise moves a vertex by %.3g "
                 "cell sizes per step)", p->T, vmr_active_white(p) ? " (plus active.T at active.tau = 0)" : "", p->dt,
                 noise);
    else if (p->active_model == VMR_ACTIVE_ABP && p->active_v0 * p->dt / sqrt(amin) > 0.1)
        snprintf(buf, n, "active.v0 = %g is too high for dynamics.dt = %g (the self-propulsion moves a vertex by "
                 "%.3g cell sizes per step)", p->active_v0, p->dt, p->active_v0 * p->dt / sqrt(amin));
    else if (p->active_model == VMR_ACTIVE_AOUP && p->active_tau > 0 &&
             sqrt(p->active_T / (p->xi * p->active_tau)) * p->dt / sqrt(amin) > 0.1)
        snprintf(buf, n, "active.T = %g with active.tau = %g is too strong for dynamics.dt = %g (the active force "
                 "moves a vertex by %.3g cell sizes per step)", p->active_T, p->active_tau, p->dt,
                 sqrt(p->active_T / (p->xi * p->active_tau)) * p->dt / sqrt(amin));
    else if (p->shear_mode == VMR_SHEAR_RATE && fabs(p->rate) * p->dt > 0.05)
        snprintf(buf, n, "shear.rate = %g is too high for dynamics.dt = %g (a strain of %.3g per step)", p->rate,
                 p->dt, fabs(p->rate) * p->dt);
    else if (p->shear_mode == VMR_SHEAR_OSCILLATORY && p->osc_amplitude * p->osc_frequency * p->dt > 0.05)
        snprintf(buf, n, "shear.amplitude = %g at shear.frequency = %g is too fast for dynamics.dt = %g (a strain of "
                 "up to %.3g per step)", p->osc_amplitude, p->osc_frequency, p->dt,
                 p->osc_amplitude * p->osc_frequency * p->dt);
    else if ((p->shear_mode == VMR_SHEAR_STRESS || p->shear_mode == VMR_SHEAR_OSC_STRESS) &&
             p->B * p->dt * p->xi > 10.0)
        snprintf(buf, n, "the stress feedback is unstable: shear.B = %g is too large for dynamics.dt = %g and "
                 "dynamics.xi = %g (B dt xi = %.3g; it diverges from about 100)", p->B, p->dt, p->xi,
                 p->B * p->dt * p->xi);
    else if (p->shear_mode == VMR_SHEAR_STRESS || p->shear_mode == VMR_SHEAR_OSC_STRESS)
        snprintf(buf, n, "the stress feedback is unstable: shear.B = %g is too large for dynamics.dt = %g "
                 "(or shear.stress = %g too large for the tissue)", p->B, p->dt, p->stress);
    else
        snprintf(buf, n, "the forces are too stiff for the time step: dynamics.dt = %g, tissue.KA = %g, "
                 "tissue.KP = %g, tissue.p0 = %g, dynamics.xi = %g, dynamics.T = %g", p->dt, p->KA, p->KP, p->p0,
                 p->xi, p->T);
}

#define REQUIRE(cond, ...)                                                                         \
    do {                                                                                           \
        if (!(cond))                                                                               \
            return vmr_fail(VMR_ERR_INVALID, __VA_ARGS__);                                         \
    } while (0)

int vmr_params_check(const vmr_params *p)
{
    /* every key against its range (and the registries, for the names) */
    int n;
    const vmr_param *t = vmr_params_table(&n);
    for (int i = 0; i < n; i++) {
        int st = vmr_param_check(t + i, p);
        if (st)
            return st;
    }
    /* the combinations */
    double amin = p->A0[0];
    for (int i = 1; i < p->n_species; i++)
        amin = p->A0[i] < amin ? p->A0[i] : amin;
    /* a regular hexagon of area A0 has sides 0.62 sqrt(A0) */
    REQUIRE(p->t1_threshold < 0.3 * sqrt(amin),
            "t1.threshold = %g is not small against typical edges (~%.3g)", p->t1_threshold,
            0.62 * sqrt(amin));
    /* combinations that are unstable for certain (docs/physics.md "Stability
     * of the time step"), at twice the measured limit so that nothing that
     * might run is refused; closer to the limit the in-run guard of
     * vmr_sim_step stops the blow-up at once */
    double lam = vmr_params_stiffness(p);
    REQUIRE(p->dt * lam / p->xi <= 4.0,
            "dynamics.dt = %g is unstable for tissue.KA = %g, tissue.KP = %g, dynamics.xi = %g: "
            "dt (5 KA max(A0) + 16 KP) / xi = %.3g, overdamped Euler needs about 2 or less; "
            "use dynamics.dt <= %.3g", p->dt, p->KA, p->KP, p->xi, p->dt * lam / p->xi, p->xi / lam);
    /* the box arithmetic (src/box.c) and the affine flow assume a small
     * strain per step; beyond 1 per step nothing of the tissue is left */
    REQUIRE(fabs(p->rate) * p->dt <= VMR_MAX_STEP_STRAIN,
            "shear.rate = %g with dynamics.dt = %g shears the tissue by %g per step (at most %g); lower "
            "shear.rate or dynamics.dt", p->rate, p->dt, fabs(p->rate) * p->dt, VMR_MAX_STEP_STRAIN);
    /* the stress feedback d gdot/dt = B (sigma0 - sigma) against the
     * tissue's viscous response sigma ~ eta gdot, eta ~ xi: explicit steps of
     * it are stable for B dt eta < 2; measured unstable from B dt xi ~ 100
     * (docs/physics.md), refused from ten times that */
    REQUIRE(p->shear_mode != VMR_SHEAR_OSCILLATORY ||
                p->osc_amplitude * p->osc_frequency * p->dt <= VMR_MAX_STEP_STRAIN,
            "shear.amplitude = %g at shear.frequency = %g with dynamics.dt = %g shears the tissue by up to %g per "
            "step (at most %g); lower shear.amplitude, shear.frequency or dynamics.dt", p->osc_amplitude,
            p->osc_frequency, p->dt, p->osc_amplitude * p->osc_frequency * p->dt, VMR_MAX_STEP_STRAIN);
    REQUIRE((p->shear_mode != VMR_SHEAR_STRESS && p->shear_mode != VMR_SHEAR_OSC_STRESS) ||
                p->B * p->dt * p->xi <= 1000.0,
            "shear.B = %g is unstable with dynamics.dt = %g and dynamics.xi = %g: B dt xi = %g (the stress "
            "feedback diverges from about 100); use shear.B <= %.3g", p->B, p->dt, p->xi, p->B * p->dt * p->xi,
            10.0 / (p->dt * p->xi));
    /* the swim stress of self-propelled cells uses the persistence 1/Dr */
    REQUIRE(p->active_stress != VMR_ACTIVE_STRESS_SWIM || p->active_model != VMR_ACTIVE_ABP || p->active_Dr > 0.0,
            "active.stress = swim with active.model = abp needs active.Dr > 0 (the swim stress is v0^2/Dr-like; "
            "got active.Dr = %g)", p->active_Dr);
    /* the hexagonal lattice must tile N cells (vmr_hexagonal_lattice names the keys) */
    if (p->initial == VMR_INITIAL_HEXAGONAL) {
        int st = vmr_hexagonal_lattice(p, NULL, NULL, NULL, NULL);
        if (st)
            return st;
    }
    return vmr_force_params_check(p);
}

int vmr_params_apply_names(struct vmr_sim *s, int fresh)
{
    int st = VMR_OK;
    if (s->p.integrator[0])
        st = vmr_sim_set_integrator(s, s->p.integrator);
    else
        snprintf(s->p.integrator, sizeof s->p.integrator, "%s", s->integrator->name); /* was empty */
    if (st)
        return st;
    if (s->p.forces[0])
        return vmr_sim_set_force_terms(s, s->p.forces);
    if (fresh)
        vmr_force_default_terms(s);
    else
        vmr_force_update_terms(s);
    return VMR_OK;
}
