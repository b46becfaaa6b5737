/* Geometry pass and the area-perimeter energy: forces and virial sums. */
#include <math.h>
#include <string.h>
#include "core.h"

/* One edge's vector, length and inverse length. The full pass and the local
 * update after a T1 share it, so both give the same bits. */
static inline void edge_geometry(vmr_mesh *restrict m, int e)
{
    double sy = (double)m->esy[e];
    double dx = m->x[m->eb[e]] - m->x[m->ea[e]] + (double)m->esx[e] * m->Lx + sy * m->off;
    double dy = m->y[m->eb[e]] - m->y[m->ea[e]] + sy * m->Ly;
    double l = sqrt(dx * dx + dy * dy);
    m->ex[e] = dx;
    m->ey[e] = dy;
    m->el[e] = l;
    m->eil[e] = 1.0 / l;
}

/* A cell's area (from the running sum of its own edge vectors, so a cell
 * that straddles the box edge needs no unwrapping) and perimeter. */
static inline void cell_geometry(vmr_mesh *restrict m, int c)
{
    const int *h = m->che + c * VMR_MS;
    double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
    for (int k = 0; k < m->cn[c]; k++) {
        int e = h[k] >> 1;
        double sg = (h[k] & 1) ? -1.0 : 1.0;
        double dx = sg * m->ex[e], dy = sg * m->ey[e];
        a2 += rx * dy - ry * dx;
        rx += dx;
        ry += dy;
        p += m->el[e];
    }
    m->area[c] = 0.5 * a2;
    m->perim[c] = p;
}

static void sum_areas(struct vmr_sim *s)
{
    double sum = 0.0;
    for (int c = 0; c < s->m.nc; c++)
        sum += s->m.area[c];
    s->sum_area = sum;
    s->geom_fresh = 1;
}

/* Edge vectors, lengths and inverse lengths. (AVX2 and AVX-512 clones with
 * hardware gathers measured no faster than this; see docs/performance.md.) */
void vmr_energy_edges(vmr_mesh *m)
{
    /* the arithmetic of edge_geometry, on restrict pointers so it vectorises */
    const int ne = m->ne;
    const double Lx = m->Lx, Ly = m->Ly, off = m->off;
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb, *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el, *restrict eil = m->eil;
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

/* Geometry pass: edges, then cell areas and perimeters. */
void vmr_energy_geometry(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    vmr_energy_edges(m);
    for (int c = 0; c < m->nc; c++)
        cell_geometry(m, c);
    sum_areas(s);
}

/* After T1s: recompute the given edges and cells only (the others did not
 * move), then the area sum in cell order as the full pass does. */
void vmr_energy_geometry_local(struct vmr_sim *s, const int *edges, int ne, const int *cells, int nc)
{
    vmr_mesh *m = &s->m;
    for (int i = 0; i < ne; i++)
        edge_geometry(m, edges[i]);
    for (int i = 0; i < nc; i++)
        cell_geometry(m, cells[i]);
    sum_areas(s);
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
