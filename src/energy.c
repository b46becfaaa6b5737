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
 * that straddles the box edge needs no unwrapping) and perimeter. The sides
 * come decoded (edge, sign): multiplying by +-1 is exact, and cheaper than
 * unpacking the half-edge code. (A fixed-length loop over padded side lists,
 * and eight cells in AVX-512 lanes with gathers, measured no faster.) */
VMR_ALWAYS_INLINE void cell_geometry(vmr_mesh *restrict m, int c)
{
    const int *restrict se = m->cse + c * VMR_MS;
    const double *restrict ss = m->css + c * VMR_MS;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
    for (int k = 0; k < m->cn[c]; k++) {
        int e = se[k];
        double dx = ss[k] * ex[e], dy = ss[k] * ey[e];
        a2 += rx * dy - ry * dx;
        rx += dx;
        ry += dy;
        p += el[e];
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

/* Lengths and inverse lengths from the edge vectors; returns whether an
 * edge is shorter than thr, so that the T1 stage can skip its scan. */
VMR_ALWAYS_INLINE long edge_lengths_body(int ne, const double *restrict ex, const double *restrict ey,
                                         double *restrict el, double *restrict eil, double thr)
{
    long any = 0; /* 64-bit like the doubles, so the test vectorises */
    for (int e = 0; e < ne; e++) {
        double l = sqrt(ex[e] * ex[e] + ey[e] * ey[e]);
        el[e] = l;
        eil[e] = 1.0 / l;
        any |= (long)(l < thr);
    }
    return any;
}
VMR_SIMD_KERNEL(long, edge_lengths,
                (int ne, const double *restrict ex, const double *restrict ey, double *restrict el,
                 double *restrict eil, double thr),
                (ne, ex, ey, el, eil, thr))

/* Edge vectors across the Lees-Edwards images: the arithmetic of
 * edge_geometry without the lengths, which edge_lengths computes on
 * contiguous arrays at the CPU's SIMD width. The gathers keep the compiler
 * from vectorising this loop (AVX2 and AVX-512 hardware gathers measured no
 * faster), but the AVX2 encoding of the scalar code is still quicker. */
VMR_ALWAYS_INLINE int edge_vectors_body(vmr_mesh *m)
{
    const int ne = m->ne;
    const double Lx = m->Lx, Ly = m->Ly, off = m->off;
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb, *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey;
    for (int e = 0; e < ne; e++) {
        double sy = (double)esy[e];
        ex[e] = x[eb[e]] - x[ea[e]] + (double)esx[e] * Lx + sy * off;
        ey[e] = y[eb[e]] - y[ea[e]] + sy * Ly;
    }
    return 0;
}
VMR_SIMD_KERNEL(int, edge_vectors, (vmr_mesh * m), (m))

VMR_ALWAYS_INLINE int cells_body(vmr_mesh *m)
{
    for (int c = 0; c < m->nc; c++)
        cell_geometry(m, c);
    return 0;
}
VMR_SIMD_KERNEL(int, cells, (vmr_mesh * m), (m))

/* Geometry pass: edge vectors, lengths (noting whether an edge is below the
 * T1 threshold), then cell areas and perimeters. */
void vmr_energy_geometry(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    edge_vectors(m);
    s->short_edge = edge_lengths(m->ne, m->ex, m->ey, m->el, m->eil, s->p.t1_threshold) != 0;
    cells(m);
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
VMR_ALWAYS_INLINE int vertex_forces_body(vmr_mesh *m)
{
    const int nv = m->nv;
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey;
    const double *restrict ew = m->ew, *restrict aA = m->aA;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    for (int v = 0; v < nv; v++) {
        int e0 = vhe[3 * v], e1 = vhe[3 * v + 1], e2 = vhe[3 * v + 2];
        double s0 = vhs[3 * v], s1 = vhs[3 * v + 1], s2 = vhs[3 * v + 2];
        double a0 = aA[vc[3 * v]], a1 = aA[vc[3 * v + 1]], a2 = aA[vc[3 * v + 2]];
        double d0 = s0 * (0.5 * (a0 - a2)), d1 = s1 * (0.5 * (a1 - a0)), d2 = s2 * (0.5 * (a2 - a1));
        double w0 = s0 * ew[e0], w1 = s1 * ew[e1], w2 = s2 * ew[e2];
        double x0 = ex[e0], x1 = ex[e1], x2 = ex[e2], y0 = ey[e0], y1 = ey[e1], y2 = ey[e2];
        fx[v] += (w0 * x0 + w1 * x1 + w2 * x2) - (d0 * y0 + d1 * y1 + d2 * y2);
        fy[v] += (w0 * y0 + w1 * y1 + w2 * y2) + (d0 * x0 + d1 * x1 + d2 * x2);
    }
    return 0;
}
VMR_SIMD_KERNEL(int, vertex_forces, (vmr_mesh * m), (m))

/* H = sum_c KA (A_c - A0_c)^2 + KP (P_c - P0_c)^2.
 * Forces are gathered vertex by vertex (no scattered writes, so the loop
 * vectorises): with E_k the outgoing edge vectors of v in counter-clockwise
 * order, u_k their unit vectors, T_k the edge tensions (aP of both cells) and
 * c_k the cell between E_k and E_{k+1},
 *   F = sum_k (T_k / l_k) E_k + (1/2) sum_k (aA_{c_k} - aA_{c_{k-1}}) (-E_k.y, E_k.x). */
/* The per-cell prefactors 2 KA (A - A0) and 2 KP (P - P0), contiguous. */
VMR_ALWAYS_INLINE int cell_prefactors_body(int nc, const double *restrict area, const double *restrict perim,
                                           const double *restrict A0, const double *restrict P0, double KA,
                                           double KP, double *restrict aA, double *restrict aP)
{
    for (int c = 0; c < nc; c++) {
        aA[c] = 2.0 * KA * (area[c] - A0[c]);
        aP[c] = 2.0 * KP * (perim[c] - P0[c]);
    }
    return 0;
}
VMR_SIMD_KERNEL(int, cell_prefactors,
                (int nc, const double *restrict area, const double *restrict perim, const double *restrict A0,
                 const double *restrict P0, double KA, double KP, double *restrict aA, double *restrict aP),
                (nc, area, perim, A0, P0, KA, KP, aA, aP))

/* Edge tension over length, (aP(left) + aP(right)) / l. */
VMR_ALWAYS_INLINE int edge_tensions_body(vmr_mesh *m)
{
    const int ne = m->ne;
    const int *restrict ecl = m->ecl, *restrict ecr = m->ecr;
    const double *restrict aP = m->aP, *restrict eil = m->eil;
    double *restrict ew = m->ew;
    for (int e = 0; e < ne; e++)
        ew[e] = (aP[ecl[e]] + aP[ecr[e]]) * eil[e];
    return 0;
}
VMR_SIMD_KERNEL(int, edge_tensions, (vmr_mesh * m), (m))

static void area_perimeter_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    cell_prefactors(m->nc, m->area, m->perim, m->A0, m->P0, s->p.KA, s->p.KP, m->aA, m->aP);
    edge_tensions(m);
    vertex_forces(m);
}

/* H from the geometry of the last force evaluation. On demand only: an
 * ordered sum does not vectorise, and the dynamics never needs H. */
static double area_perimeter_energy(struct vmr_sim *s)
{
    const vmr_mesh *m = &s->m;
    const double KA = s->p.KA, KP = s->p.KP;
    double energy = 0.0;
    for (int c = 0; c < m->nc; c++) {
        double da = m->area[c] - m->A0[c], dp = m->perim[c] - m->P0[c];
        energy += KA * da * da + KP * dp * dp;
    }
    return energy;
}

/* Virial sums from the last force evaluation, on demand (a stress was asked
 * for): the tension part sum_e T_e l_e l_e^T / |l_e| and, unless shear_only,
 * the pressure part sum_c aA_c A_c. */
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
        double virp = 0.0;
        for (int c = 0; c < m->nc; c++)
            virp += m->aA[c] * m->area[c];
        s->vir_p += virp;
    }
    s->vir_t[0] += txx;
    s->vir_t[1] += txy;
    s->vir_t[2] += tyy;
}

const vmr_force_term vmr_force_area_perimeter = {"area_perimeter", area_perimeter_forces,
                                                  area_perimeter_energy, area_perimeter_virial};

/* Virial sums of every term, from the last force evaluation (vir_p only
 * when the whole tensor is asked for). */
void vmr_sim_virial(struct vmr_sim *s, int shear_only)
{
    s->vir_t[0] = s->vir_t[1] = s->vir_t[2] = 0.0;
    s->vir_p = 0.0;
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_virial(s, shear_only);
}

/* Energy of every term, from the last force evaluation. */
double vmr_sim_terms_energy(struct vmr_sim *s)
{
    double e = 0.0;
    for (int i = 0; i < s->nterms; i++)
        e += s->terms[i]->energy(s);
    return e;
}

/* Forces stage of the pipeline: geometry, then every registered term. */
void vmr_sim_compute_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    memset(m->fx, 0, (size_t)m->nv * sizeof *m->fx);
    memset(m->fy, 0, (size_t)m->nv * sizeof *m->fy);
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_forces(s);
}
