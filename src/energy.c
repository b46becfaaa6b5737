/* Geometry pass and the area-perimeter energy: forces and virial sums. */
#include <math.h>
#include <string.h>
#include "core.h"

/* Edge vectors, lengths and unit vectors, then cell areas and perimeters.
 * Areas come from the running sum of the cell's own edge vectors, so a cell
 * that straddles the box edge needs no unwrapping. */
void vmr_energy_geometry(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const int ne = m->ne, nc = m->nc;
    const double Lx = m->Lx, Ly = m->Ly, off = m->off;
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb;
    const int *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double *restrict eux = m->eux, *restrict euy = m->euy;
    for (int e = 0; e < ne; e++) {
        double sy = (double)esy[e];
        double dx = x[eb[e]] - x[ea[e]] + (double)esx[e] * Lx + sy * off;
        double dy = y[eb[e]] - y[ea[e]] + sy * Ly;
        double l = sqrt(dx * dx + dy * dy);
        double il = 1.0 / l;
        ex[e] = dx;
        ey[e] = dy;
        el[e] = l;
        eux[e] = dx * il;
        euy[e] = dy * il;
    }
    const int *restrict cn = m->cn, *restrict che = m->che;
    double *restrict area = m->area, *restrict perim = m->perim;
    double sum = 0.0;
    for (int c = 0; c < nc; c++) {
        const int *h = che + c * VMR_MS;
        double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
        for (int k = 0; k < cn[c]; k++) {
            int e = h[k] >> 1;
            double sg = (h[k] & 1) ? -1.0 : 1.0;
            double dx = sg * ex[e], dy = sg * ey[e];
            a2 += rx * dy - ry * dx;
            rx += dx;
            ry += dy;
            p += el[e];
        }
        area[c] = 0.5 * a2;
        perim[c] = p;
        sum += area[c];
    }
    s->sum_area = sum;
    s->geom_fresh = 1;
}

/* H = sum_c KA (A_c - A0_c)^2 + KP (P_c - P0_c)^2.
 * Perimeter forces go edge by edge with the summed tension of both cells;
 * area forces go cell by cell: dA/dr_v = (1/2) J (d_out + d_in). */
static double area_perimeter_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const int ne = m->ne, nc = m->nc;
    const double KA = s->p.KA, KP = s->p.KP;
    const double *restrict area = m->area, *restrict perim = m->perim;
    const double *restrict A0 = m->A0, *restrict P0 = m->P0;
    double *restrict aA = m->aA, *restrict aP = m->aP;
    double energy = 0.0, virp = 0.0;
    for (int c = 0; c < nc; c++) {
        double da = area[c] - A0[c], dp = perim[c] - P0[c];
        energy += KA * da * da + KP * dp * dp;
        aA[c] = 2.0 * KA * da;
        aP[c] = 2.0 * KP * dp;
        virp += aA[c] * area[c];
    }
    double *restrict fx = m->fx, *restrict fy = m->fy;
    const int *restrict ea = m->ea, *restrict eb = m->eb;
    const int *restrict ecl = m->ecl, *restrict ecr = m->ecr;
    const double *restrict ex = m->ex, *restrict ey = m->ey;
    const double *restrict eux = m->eux, *restrict euy = m->euy;
    double txx = 0.0, txy = 0.0, tyy = 0.0;
    for (int e = 0; e < ne; e++) {
        double t = aP[ecl[e]] + aP[ecr[e]];
        double tx = t * eux[e], ty = t * euy[e];
        fx[ea[e]] += tx;
        fy[ea[e]] += ty;
        fx[eb[e]] -= tx;
        fy[eb[e]] -= ty;
        txx += tx * ex[e];
        txy += tx * ey[e];
        tyy += ty * ey[e];
    }
    const int *restrict cn = m->cn, *restrict che = m->che;
    for (int c = 0; c < nc; c++) {
        const int *h = che + c * VMR_MS;
        const int n = cn[c];
        const double ha = 0.5 * aA[c];
        int hp = h[n - 1];
        double sp = (hp & 1) ? -1.0 : 1.0;
        double pdx = sp * ex[hp >> 1], pdy = sp * ey[hp >> 1];
        for (int k = 0; k < n; k++) {
            int hk = h[k], e = hk >> 1;
            double sg = (hk & 1) ? -1.0 : 1.0;
            double dx = sg * ex[e], dy = sg * ey[e];
            int v = (hk & 1) ? eb[e] : ea[e];
            fx[v] -= ha * (dy + pdy);
            fy[v] += ha * (dx + pdx);
            pdx = dx;
            pdy = dy;
        }
    }
    s->vir_p += virp;
    s->vir_t[0] += txx;
    s->vir_t[1] += txy;
    s->vir_t[2] += tyy;
    return energy;
}

const vmr_force_term vmr_force_area_perimeter = {"area_perimeter", area_perimeter_forces};

/* Forces stage of the pipeline: geometry, then every registered term. */
void vmr_sim_compute_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    memset(m->fx, 0, (size_t)m->nv * sizeof *m->fx);
    memset(m->fy, 0, (size_t)m->nv * sizeof *m->fy);
    s->vir_p = 0.0;
    s->vir_t[0] = s->vir_t[1] = s->vir_t[2] = 0.0;
    double e = 0.0;
    for (int i = 0; i < s->nterms; i++)
        e += s->terms[i]->add_forces(s);
    s->energy = e;
}
