/* The tissue stress: the area-weighted mean of the cell stresses, from the
 * virial sums of every active force term (src/forces.c; per-cell stresses
 * are summed there from each term's add_cell_stress). For area-perimeter,
 * sigma_i = -Pi_i I + 1/(2 A_i) sum_{e in i} T_e l_e (x) l_e / |l_e|,
 * Pi_i = -2 KA (A_i - A0_i). In the PAPER convention T_e = 2 KP (P_i - P0_i),
 * the cell's own tension; in the VIRIAL convention T_e adds the tensions of
 * both cells sharing e, and the mean equals (1/A_box) dH/d(strain). The two
 * differ only in the tension part, by exactly a factor 2 in the mean.
 * With active.stress = swim the swim stress of the active forces is added,
 * the same in both conventions (src/active.c).
 */
#include "core.h"

void vmr_stress_tissue(struct vmr_sim *s, int convention, double sigma[3])
{
    vmr_sim_virial(s, 0);
    double f = convention == VMR_STRESS_PAPER ? 0.5 : 1.0;
    double ia = 1.0 / s->sum_area;
    sigma[0] = (s->vir_p + f * s->vir_t[0]) * ia;
    sigma[1] = f * s->vir_t[1] * ia;
    sigma[2] = (s->vir_p + f * s->vir_t[2]) * ia;
    if (s->p.active_stress == VMR_ACTIVE_STRESS_SWIM) {
        double sw[3];
        vmr_active_swim_stress(s, sw);
        sigma[0] += sw[0];
        sigma[1] += sw[1];
        sigma[2] += sw[2];
    }
}

void vmr_sim_stress(vmr_sim *s, int convention, double sigma[3])
{
    vmr_sim_compute_forces(s);
    vmr_stress_tissue(s, convention, sigma);
}
