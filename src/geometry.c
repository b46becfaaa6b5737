/* The geometry pass: edge vectors, lengths, cell areas and perimeters of
 * the current positions, which every force term reads (src/forces.c calls
 * it when the positions moved; the T1 stage calls it after the move and
 * updates it locally after flips). */
#include <math.h>
#include "core.h"
#include "parallel.h"

/* One edge's vector, length and inverse length. The full pass and the local
 * update after a T1 share it, so both give the same bits. */
static inline void edge_geometry(vmr_mesh *restrict m, int e)
{
    double dx, dy;
    vmr_box_edge_vector(m, e, &dx, &dy);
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
    int n = m->cn[c];
    /* the compact side list (src/core.h), the padded one for a cell of more sides */
    const int *restrict se = n <= VMR_CELL_SLOTS ? m->kse + c * VMR_CELL_SLOTS : m->cse + c * VMR_MS;
    const double *restrict ss = n <= VMR_CELL_SLOTS ? m->kss + c * VMR_CELL_SLOTS : m->css + c * VMR_MS;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
    for (int k = 0; k < n; k++) {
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

/* Edge vectors across the Lees-Edwards images (vmr_edge_vector_of, as
 * edge_geometry) without the lengths, which edge_lengths computes on
 * contiguous arrays at the CPU's SIMD width. The gathers keep the compiler
 * from vectorising this loop (AVX2 and AVX-512 hardware gathers measured no
 * faster), but the AVX2 encoding of the scalar code is still quicker. */
VMR_ALWAYS_INLINE int edge_vectors_body(vmr_mesh *m, int lo, int hi)
{
    const double Lx = m->Lx, Ly = m->Ly, off = m->off;
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb, *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey;
    for (int e = lo; e < hi; e++)
        vmr_edge_vector_of(x, y, ea[e], eb[e], esx[e], esy[e], Lx, Ly, off, &ex[e], &ey[e]);
    return 0;
}
VMR_SIMD_KERNEL(int, edge_vectors, (vmr_mesh * m, int lo, int hi), (m, lo, hi))

VMR_ALWAYS_INLINE int cells_body(vmr_mesh *m, int lo, int hi)
{
    for (int c = lo; c < hi; c++)
        cell_geometry(m, c);
    return 0;
}
VMR_SIMD_KERNEL(int, cells, (vmr_mesh * m, int lo, int hi), (m, lo, hi))

/* The edge part of the pass on edges [lo, hi): vectors, then lengths. */
typedef struct {
    struct vmr_sim *s;
    vmr_par_flag any[VMR_PAR_MAX_CHUNKS];
} edges_job;

/* Edges per block: the lengths read the vectors while they are still in the
 * L1 cache (a large tissue's vectors do not fit in any cache, and a second
 * sweep over them costs a pass over memory). */
#define EDGE_BLOCK 512

static void edges_part(void *ctx, int part, int lo, int hi)
{
    edges_job *j = ctx;
    vmr_mesh *m = &j->s->m;
    long any = 0;
    for (int b = lo; b < hi; b += EDGE_BLOCK) {
        int e = b + EDGE_BLOCK < hi ? b + EDGE_BLOCK : hi;
        edge_vectors(m, b, e);
        any |= edge_lengths(e - b, m->ex + b, m->ey + b, m->el + b, m->eil + b, j->s->p.t1_threshold);
    }
    j->any[part].v = any;
}

static void cells_part(void *ctx, int part, int lo, int hi)
{
    (void)part;
    cells(ctx, lo, hi);
}

/* Geometry pass: edge vectors, lengths (noting whether an edge is below the
 * T1 threshold), then cell areas and perimeters; each loop over fixed
 * ranges of edges or cells on the step's threads (src/parallel.h), the
 * area sum serial in cell order. */
void vmr_energy_geometry(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    edges_job j;
    j.s = s;
    int parts = vmr_par_parts(s);
    for (int k = 0; k < parts; k++)
        j.any[k].v = 0;
    vmr_par_for(s, m->ne, 8, edges_part, &j);
    long any = 0;
    for (int k = 0; k < parts; k++)
        any |= j.any[k].v;
    s->short_edge = any != 0;
    vmr_par_for(s, m->nc, 8, cells_part, m);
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

/* The edges a T1 moved, at once (the sweep reads the lengths of the edges
 * after it; the area sum and the cells wait for vmr_energy_geometry_local). */
void vmr_energy_geometry_edges(struct vmr_sim *s, const int *edges, int ne)
{
    for (int i = 0; i < ne; i++)
        edge_geometry(&s->m, edges[i]);
}
