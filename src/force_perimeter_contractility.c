/* The perimeter-contractility force term "perimeter_contractility":
 * H = (Gamma / 2) sum_c P_c^2, the contractility of the cell cortex in the
 * energy of Farhadifar et al., Curr. Biol. 17, 2095 (2007) (with the line
 * tension, "line_tension", and the area term it makes up their energy;
 * docs/physics.md "Perimeter contractility"). Its parameter is
 * force_param[PERIMETER_CONTRACTILITY_SLOT] (Gamma >= 0); the term is on by
 * default when it is nonzero, off (and outputs unchanged) by default. It is
 * the second demonstration that a new term is one file plus its line in the
 * registry (src/forces.c) and its parameter key: everything else (the state
 * file, the checks, the generic tests of tests/test_forceterms.c) reaches
 * it through the registry.
 *
 *   edge tension T_e = dH/dl_e = Gamma (P_left + P_right)
 *   F_v = sum_k T_k E_k / l_k   (E_k the outgoing edge vectors of v)
 *   virial: sum_e T_e l_e (x) l_e / l_e, no pressure
 *   cell c: sigma_c = 1/(2 A_c) sum_{e in c} t_e l_e (x) l_e / l_e, with
 *           t_e = T_e (virial convention: the whole edge tension) or
 *           Gamma P_c (paper convention: the cell's own share), so that
 *           sum_c A_c sigma_c is the virial, or half of it.
 */
#include <math.h>
#include "core.h"

#define PERIMETER_CONTRACTILITY_SLOT 1

static double gamma_of(const vmr_sim *s) { return s->p.force_param[PERIMETER_CONTRACTILITY_SLOT]; }

/* T_e / l_e of edge e */
static double tension_over_length(const vmr_mesh *m, double G, int e)
{
    return G * (m->perim[m->ecl[e]] + m->perim[m->ecr[e]]) * m->eil[e];
}

static void contractility_forces(vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const double G = gamma_of(s);
    for (int v = 0; v < m->nv; v++) {
        double fx = 0.0, fy = 0.0;
        for (int k = 0; k < 3; k++) {
            int e = m->vhe[3 * v + k];
            double w = m->vhs[3 * v + k] * tension_over_length(m, G, e);
            fx += w * m->ex[e];
            fy += w * m->ey[e];
        }
        m->fx[v] += fx;
        m->fy[v] += fy;
    }
}

static double contractility_energy(vmr_sim *s)
{
    double sum = 0.0;
    for (int c = 0; c < s->m.nc; c++)
        sum += s->m.perim[c] * s->m.perim[c];
    return 0.5 * gamma_of(s) * sum;
}

static void contractility_virial(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p)
{
    (void)vir_p; /* no pressure */
    const vmr_mesh *m = &s->m;
    const double G = gamma_of(s);
    double txx = 0.0, txy = 0.0, tyy = 0.0;
    for (int e = 0; e < m->ne; e++) {
        double w = tension_over_length(m, G, e);
        txy += w * m->ex[e] * m->ey[e];
        if (!shear_only) {
            txx += w * m->ex[e] * m->ex[e];
            tyy += w * m->ey[e] * m->ey[e];
        }
    }
    vir_t[0] += txx;
    vir_t[1] += txy;
    vir_t[2] += tyy;
}

static void contractility_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    const vmr_mesh *m = &s->m;
    const double G = gamma_of(s);
    for (int c = 0; c < m->nc; c++) {
        const int *se = m->cse + c * VMR_MS;
        double sxx = 0.0, sxy = 0.0, syy = 0.0;
        for (int k = 0; k < m->cn[c]; k++) {
            int e = se[k];
            double w = convention == VMR_STRESS_VIRIAL ? tension_over_length(m, G, e) : G * m->perim[c] * m->eil[e];
            sxx += w * m->ex[e] * m->ex[e];
            sxy += w * m->ex[e] * m->ey[e];
            syy += w * m->ey[e] * m->ey[e];
        }
        double f = 0.5 / m->area[c];
        sigma[3 * c + 0] += f * sxx;
        sigma[3 * c + 1] += f * sxy;
        sigma[3 * c + 2] += f * syy;
    }
}

/* Gamma < 0 would make the energy unbounded below (cells stretch without end). */
static int contractility_check(const vmr_params *p)
{
    double G = p->force_param[PERIMETER_CONTRACTILITY_SLOT];
    if (!isfinite(G) || G < 0)
        return vmr_fail(VMR_ERR_INVALID, "tissue.perimeter_contractility must be finite and >= 0 (got %g)", G);
    return VMR_OK;
}

static int contractility_on(const vmr_params *p) { return p->force_param[PERIMETER_CONTRACTILITY_SLOT] != 0.0; }

VMR_INTERNAL const vmr_force_term vmr_force_perimeter_contractility = {
    "perimeter_contractility", contractility_forces, contractility_energy, contractility_virial,
    contractility_cell_stress, contractility_check, contractility_on};
