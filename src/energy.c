/* Geometry pass and the area-perimeter energy: forces and virial sums. */
#include <math.h>
#include <string.h>
#include "core.h"

/* Edge vectors, lengths and inverse lengths. (AVX2 and AVX-512 clones with
 * hardware gathers measured no faster than this; see docs/performance.md.) */
void vmr_energy_edges(vmr_mesh *m)
{
    const int ne = m->ne;
    const double Lx = m->Lx, Ly = m->Ly, off = m->off;
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb;
    const int *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double *restrict eil = m->eil;
    for (int e = 0; e < ne; e++) {
        double sy = (double)esy[e];
        double dx = x[eb[e]] - x[ea[e]] + (double)esx[e] * Lx + sy * off;
        double dy = y[eb[e]] - y[ea[e]] + sy * Ly;
        double l = sqrt(dx * dx + dy * dy);
        ex[e] = dx;
        ey[e] = dy;
        el[e] = l;
        eil[e] = 1.0 / l;
    }
}

/* Geometry pass: edges, then cell areas and perimeters. Areas come from the
 * running sum of the cell's own edge vectors, so a cell that straddles the
 * box edge needs no unwrapping. */
void vmr_energy_geometry(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const int nc = m->nc;
    vmr_energy_edges(m);
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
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

/* The gather loop of the area-perimeter forces: one pass over the vertices,
 * reading their three outgoing edges and three cells, writing only their own
 * force. */
void vmr_energy_vertex_forces(vmr_mesh *m)
{
    const int nv = m->nv;
    const int *restrict vh = m->vh, *restrict vc = m->vc;
    const double *restrict ex = m->ex, *restrict ey = m->ey;
    const double *restrict ew = m->ew, *restrict aA = m->aA;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    for (int v = 0; v < nv; v++) {
        int h0 = vh[3 * v], h1 = vh[3 * v + 1], h2 = vh[3 * v + 2];
        int e0 = h0 >> 1, e1 = h1 >> 1, e2 = h2 >> 1;
        double s0 = 1.0 - 2.0 * (double)(h0 & 1), s1 = 1.0 - 2.0 * (double)(h1 & 1);
        double s2 = 1.0 - 2.0 * (double)(h2 & 1);
        double a0 = aA[vc[3 * v]], a1 = aA[vc[3 * v + 1]], a2 = aA[vc[3 * v + 2]];
        double d0 = s0 * (0.5 * (a0 - a2)), d1 = s1 * (0.5 * (a1 - a0)), d2 = s2 * (0.5 * (a2 - a1));
        double w0 = s0 * ew[e0], w1 = s1 * ew[e1], w2 = s2 * ew[e2];
        double x0 = ex[e0], x1 = ex[e1], x2 = ex[e2], y0 = ey[e0], y1 = ey[e1], y2 = ey[e2];
        fx[v] += (w0 * x0 + w1 * x1 + w2 * x2) - (d0 * y0 + d1 * y1 + d2 * y2);
        fy[v] += (w0 * y0 + w1 * y1 + w2 * y2) + (d0 * x0 + d1 * x1 + d2 * x2);
    }
}

/* H = sum_c KA (A_c - A0_c)^2 + KP (P_c - P0_c)^2.
 * Forces are gathered vertex by vertex (no scattered writes, so the loop
 * vectorises): with E_k the outgoing edge vectors of v in counter-clockwise
 * order, u_k their unit vectors, T_k the edge tensions (aP of both cells) and
 * c_k the cell between E_k and E_{k+1},
 *   F = sum_k (T_k / l_k) E_k + (1/2) sum_k (aA_{c_k} - aA_{c_{k-1}}) (-E_k.y, E_k.x). */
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
    const int *restrict ecl = m->ecl, *restrict ecr = m->ecr;
    const double *restrict eil = m->eil;
    double *restrict ew = m->ew;
    for (int e = 0; e < ne; e++)
        ew[e] = (aP[ecl[e]] + aP[ecr[e]]) * eil[e];
    vmr_energy_vertex_forces(m);
    s->vir_p += virp;
    return energy;
}

/* Tension part of the virial, sum_e T_e l_e l_e^T / |l_e|, from the last
 * force evaluation. Computed only when a stress is asked for: the three
 * ordered sums would otherwise keep the edge loop above from vectorising. */
static void area_perimeter_virial(struct vmr_sim *s, int shear_only)
{
    const vmr_mesh *m = &s->m;
    const int ne = m->ne;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict ew = m->ew;
    double txx = 0.0, txy = 0.0, tyy = 0.0;
    if (shear_only) {
        for (int e = 0; e < ne; e++)
            txy += ew[e] * ex[e] * ey[e];
    } else {
        for (int e = 0; e < ne; e++) {
            double tx = ew[e] * ex[e], ty = ew[e] * ey[e];
            txx += tx * ex[e];
            txy += tx * ey[e];
            tyy += ty * ey[e];
        }
    }
    s->vir_t[0] += txx;
    s->vir_t[1] += txy;
    s->vir_t[2] += tyy;
}

const vmr_force_term vmr_force_area_perimeter = {"area_perimeter", area_perimeter_forces,
                                                  area_perimeter_virial};

/* Tension virial of every term, from the last force evaluation. */
void vmr_sim_virial(struct vmr_sim *s, int shear_only)
{
    s->vir_t[0] = s->vir_t[1] = s->vir_t[2] = 0.0;
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_virial(s, shear_only);
}

/* Forces stage of the pipeline: geometry, then every registered term. */
void vmr_sim_compute_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    memset(m->fx, 0, (size_t)m->nv * sizeof *m->fx);
    memset(m->fy, 0, (size_t)m->nv * sizeof *m->fy);
    s->vir_p = 0.0;
    double e = 0.0;
    for (int i = 0; i < s->nterms; i++)
        e += s->terms[i]->add_forces(s);
    s->energy = e;
}
