/* The line-tension force term "line_tension": a uniform tension Lambda on
 * every edge, H = Lambda sum_e l_e (Farhadifar et al., Curr. Biol. 17, 2095
 * (2007); docs/physics.md "Line tension"). Its parameter is
 * force_param[LINE_TENSION_SLOT] (configuration key tissue.line_tension);
 * the term is on by default when it is nonzero. Edge lengths are measured
 * across the Lees-Edwards images, so the term is well defined under shear.
 *
 *   F_v = Lambda sum_k E_k / l_k   (E_k the outgoing edge vectors of v)
 *   virial: tension T_e = dH/dl_e = Lambda on every edge, no pressure
 *   cell c: sigma_c = 1/(2 A_c) sum_{e in c} t l_e (x) l_e / l_e, t = Lambda
 *           (virial convention: the whole edge tension) or Lambda / 2 (paper
 *           convention: the cell's own share), so that sum_c A_c sigma_c is
 *           the virial, or half of it, as for the area-perimeter term.
 */
#include <math.h>
#include "core.h"

#define LINE_TENSION_SLOT 0

static double lambda(const vmr_sim *s) { return s->p.force_param[LINE_TENSION_SLOT]; }

static void line_tension_forces(vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const double L = lambda(s);
    for (int v = 0; v < m->nv; v++) {
        double fx = 0.0, fy = 0.0;
        for (int k = 0; k < 3; k++) {
            int e = m->vhe[3 * v + k];
            double w = m->vhs[3 * v + k] * m->eil[e];
            fx += w * m->ex[e];
            fy += w * m->ey[e];
        }
        m->fx[v] += L * fx;
        m->fy[v] += L * fy;
    }
}

static double line_tension_energy(vmr_sim *s)
{
    double sum = 0.0;
    for (int e = 0; e < s->m.ne; e++)
        sum += s->m.el[e];
    return lambda(s) * sum;
}

static void line_tension_virial(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p)
{
    (void)vir_p; /* no pressure */
    const vmr_mesh *m = &s->m;
    double txx = 0.0, txy = 0.0, tyy = 0.0;
    for (int e = 0; e < m->ne; e++) {
        double w = m->eil[e];
        txy += w * m->ex[e] * m->ey[e];
        if (!shear_only) {
            txx += w * m->ex[e] * m->ex[e];
            tyy += w * m->ey[e] * m->ey[e];
        }
    }
    const double L = lambda(s);
    vir_t[0] += L * txx;
    vir_t[1] += L * txy;
    vir_t[2] += L * tyy;
}

static void line_tension_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    const vmr_mesh *m = &s->m;
    const double t = convention == VMR_STRESS_VIRIAL ? lambda(s) : 0.5 * lambda(s);
    for (int c = 0; c < m->nc; c++) {
        const int *se = m->cse + c * VMR_MS;
        double sxx = 0.0, sxy = 0.0, syy = 0.0;
        for (int k = 0; k < m->cn[c]; k++) {
            int e = se[k];
            double w = m->eil[e];
            sxx += w * m->ex[e] * m->ex[e];
            sxy += w * m->ex[e] * m->ey[e];
            syy += w * m->ey[e] * m->ey[e];
        }
        double f = 0.5 * t / m->area[c];
        sigma[3 * c + 0] += f * sxx;
        sigma[3 * c + 1] += f * sxy;
        sigma[3 * c + 2] += f * syy;
    }
}

static int line_tension_check(const vmr_params *p)
{
    double L = p->force_param[LINE_TENSION_SLOT];
    if (!isfinite(L))
        return vmr_fail(VMR_ERR_INVALID, "tissue.line_tension must be finite (got %g)", L);
    return VMR_OK;
}

static int line_tension_on(const vmr_params *p) { return p->force_param[LINE_TENSION_SLOT] != 0.0; }

VMR_INTERNAL const vmr_force_term vmr_force_line_tension = {
    "line_tension", line_tension_forces, line_tension_energy, line_tension_virial,
    line_tension_cell_stress, line_tension_check, line_tension_on};
