/* Parameters: the paper's defaults and the sanity checks. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "core.h"

void vmr_params_default(vmr_params *p)
{
    memset(p, 0, sizeof *p);
    p->N = 100;
    p->p0 = 3.9;
    p->KA = 1.0;
    p->KP = 1.0;
    p->n_species = 2;
    p->A0[0] = 0.8;
    p->A0[1] = 1.2;
    p->seed = 1;
    p->T = 2e-4;
    p->dt = 0.01;
    p->xi = 1.0;
    p->t1_threshold = 0.04;
    p->t1_new_length = 1.5;
    p->shear_mode = VMR_SHEAR_RATE;
    p->rate = 1e-3;
    p->stress = 0.01;
    p->B = 1.0;
    p->stress_convention = VMR_STRESS_PAPER;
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
    double noise = sqrt(2.0 * p->T * p->dt / p->xi) / sqrt(amin);
    if (r > 0.8)
        snprintf(buf, n, "dynamics.dt = %g is too large for tissue.KA = %g, tissue.KP = %g and dynamics.xi = %g "
                 "(dt (5 KA max(A0) + 16 KP) / xi = %.3g; overdamped Euler is stable below about 2 near "
                 "equilibrium, less in a hot or freshly tessellated tissue)", p->dt, p->KA, p->KP, p->xi, r);
    else if (noise > 0.3)
        snprintf(buf, n, "dynamics.T = %g is too high for dynamics.dt = %g (the noise moves a vertex by %.3g "
                 "cell sizes per step)", p->T, p->dt, noise);
    else if (p->shear_mode == VMR_SHEAR_RATE && fabs(p->rate) * p->dt > 0.05)
        snprintf(buf, n, "shear.rate = %g is too high for dynamics.dt = %g (a strain of %.3g per step)", p->rate,
                 p->dt, fabs(p->rate) * p->dt);
    else if (p->shear_mode == VMR_SHEAR_STRESS && p->B * p->dt * p->xi > 10.0)
        snprintf(buf, n, "the stress feedback is unstable: shear.B = %g is too large for dynamics.dt = %g and "
                 "dynamics.xi = %g (B dt xi = %.3g; it diverges from about 100)", p->B, p->dt, p->xi,
                 p->B * p->dt * p->xi);
    else if (p->shear_mode == VMR_SHEAR_STRESS)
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
    REQUIRE(p->N >= 4 && p->N <= 50000000, "tissue.N must be between 4 and 5e7 (got %d)", p->N);
    REQUIRE(isfinite(p->p0) && p->p0 > 0, "tissue.p0 must be a positive number (got %g)", p->p0);
    REQUIRE(isfinite(p->KA) && p->KA >= 0, "tissue.KA must be >= 0 (got %g)", p->KA);
    REQUIRE(isfinite(p->KP) && p->KP >= 0, "tissue.KP must be >= 0 (got %g)", p->KP);
    REQUIRE(p->n_species >= 1 && p->n_species <= VMR_MAX_SPECIES,
            "tissue.A0 must list 1 to %d areas (got %d)", VMR_MAX_SPECIES, p->n_species);
    for (int i = 0; i < p->n_species; i++)
        REQUIRE(isfinite(p->A0[i]) && p->A0[i] > 0, "tissue.A0 entries must be > 0 (entry %d is %g)",
                i + 1, p->A0[i]);
    REQUIRE(isfinite(p->T) && p->T >= 0, "dynamics.T must be >= 0 (got %g)", p->T);
    REQUIRE(isfinite(p->dt) && p->dt > 0, "dynamics.dt must be > 0 (got %g)", p->dt);
    REQUIRE(isfinite(p->xi) && p->xi > 0, "dynamics.xi must be > 0 (got %g)", p->xi);
    REQUIRE(isfinite(p->t1_threshold) && p->t1_threshold >= 0,
            "t1.threshold must be >= 0 (got %g)", p->t1_threshold);
    double amin = p->A0[0];
    for (int i = 1; i < p->n_species; i++)
        amin = p->A0[i] < amin ? p->A0[i] : amin;
    /* a regular hexagon of area A0 has sides 0.62 sqrt(A0) */
    REQUIRE(p->t1_threshold < 0.3 * sqrt(amin),
            "t1.threshold = %g is not small against typical edges (~%.3g)", p->t1_threshold,
            0.62 * sqrt(amin));
    REQUIRE(isfinite(p->t1_new_length) && p->t1_new_length > 1.0 && p->t1_new_length < 20.0,
            "t1.new_length must be in (1, 20) thresholds (got %g)", p->t1_new_length);
    REQUIRE(p->shear_mode == VMR_SHEAR_RATE || p->shear_mode == VMR_SHEAR_STRESS,
            "shear.mode must be rate or stress");
    REQUIRE(isfinite(p->rate), "shear.rate must be finite");
    REQUIRE(isfinite(p->stress), "shear.stress must be finite");
    REQUIRE(isfinite(p->B) && p->B >= 0, "shear.B must be >= 0 (got %g)", p->B);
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
    REQUIRE(p->shear_mode != VMR_SHEAR_STRESS || p->B * p->dt * p->xi <= 1000.0,
            "shear.B = %g is unstable with dynamics.dt = %g and dynamics.xi = %g: B dt xi = %g (the stress "
            "feedback diverges from about 100); use shear.B <= %.3g", p->B, p->dt, p->xi, p->B * p->dt * p->xi,
            10.0 / (p->dt * p->xi));
    REQUIRE(p->stress_convention == VMR_STRESS_PAPER || p->stress_convention == VMR_STRESS_VIRIAL,
            "stress.convention must be paper or virial");
    return vmr_force_params_check(p);
}
