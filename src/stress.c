/* Stress tensors: per cell (the paper's formula) and the area-weighted mean.
 *
 * sigma_i = -Pi_i I + 1/(2 A_i) sum_{e in i} T_e l_e (x) l_e / |l_e|,
 * Pi_i = -2 KA (A_i - A0_i). In the PAPER convention T_e = 2 KP (P_i - P0_i),
 * the cell's own tension; in the VIRIAL convention T_e adds the tensions of
 * both cells sharing e, and the mean equals (1/A_box) dH/d(strain). The two
 * differ only in the tension part, by exactly a factor 2 in the mean.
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
}

void vmr_sim_stress(vmr_sim *s, int convention, double sigma[3])
{
    vmr_sim_compute_forces(s);
    vmr_stress_tissue(s, convention, sigma);
}

void vmr_sim_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    vmr_sim_compute_forces(s);
    const vmr_mesh *m = &s->m;
    for (int c = 0; c < m->nc; c++) {
        const int *h = m->che + c * VMR_MS;
        double sxx = 0, sxy = 0, syy = 0;
        for (int k = 0; k < m->cn[c]; k++) {
            int e = h[k] >> 1;
            double t = m->aP[c];
            if (convention == VMR_STRESS_VIRIAL)
                t = m->aP[m->ecl[e]] + m->aP[m->ecr[e]];
            double w = t / m->el[e];
            sxx += w * m->ex[e] * m->ex[e];
            sxy += w * m->ex[e] * m->ey[e];
            syy += w * m->ey[e] * m->ey[e];
        }
        double ia = 0.5 / m->area[c];
        sigma[3 * c + 0] = m->aA[c] + ia * sxx;
        sigma[3 * c + 1] = ia * sxy;
        sigma[3 * c + 2] = m->aA[c] + ia * syy;
    }
}
