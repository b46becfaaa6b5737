/* Parameters: the paper's defaults and the sanity checks. */
#include <math.h>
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
    REQUIRE(p->stress_convention == VMR_STRESS_PAPER || p->stress_convention == VMR_STRESS_VIRIAL,
            "stress.convention must be paper or virial");
    return VMR_OK;
}
