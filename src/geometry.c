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
 * and eight cells in AVX-512 lanes with gathers, measured no faster; four
 * cells in AVX2 lanes without gathers, cells_x4 below, are faster.) */
VMR_ALWAYS_INLINE void cell_geometry(vmr_mesh *restrict m, int c)
{
    int n = m->cn[c], compact = n <= VMR_CELL_SLOTS;
    /* the compact side list (src/core.h: slots VMR_CELL_LANES apart), the
     * padded one for a cell of more sides */
    const int *restrict se = compact ? m->kse + vmr_cell_slot(c, 0) : m->cse + c * VMR_MS;
    const double *restrict ss = compact ? m->kss + vmr_cell_slot(c, 0) : m->css + c * VMR_MS;
    const int st = compact ? VMR_CELL_LANES : 1;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
    for (int k = 0; k < n; k++) {
        int e = se[k * st];
        double dx = ss[k * st] * ex[e], dy = ss[k * st] * ey[e];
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
 * faster); the portable level runs it, and the others edge_vectors_x4. */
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
#ifdef VMR_HAVE_SIMD
#include <immintrin.h>

/* The same four edges at a time in AVX2 lanes (AVX2 and AVX-512 levels):
 * the end points' coordinates loaded one by one into the lanes, the image
 * counts converted exactly, and each lane doing vmr_edge_vector_of's
 * operations in its order ((x_b - x_a) + sx Lx) + sy off, (y_b - y_a) + sy Ly. */
VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static int edge_vectors_x4(vmr_mesh *m, int lo, int hi)
{
    const double *restrict x = m->x, *restrict y = m->y;
    const int *restrict ea = m->ea, *restrict eb = m->eb, *restrict esx = m->esx, *restrict esy = m->esy;
    double *restrict ex = m->ex, *restrict ey = m->ey;
    const __m256d Lx = _mm256_set1_pd(m->Lx), Ly = _mm256_set1_pd(m->Ly), off = _mm256_set1_pd(m->off);
    int e = lo;
    for (; e + 4 <= hi; e += 4) {
        const int *A = ea + e, *B = eb + e;
        __m256d xa = _mm256_setr_pd(x[A[0]], x[A[1]], x[A[2]], x[A[3]]);
        __m256d xb = _mm256_setr_pd(x[B[0]], x[B[1]], x[B[2]], x[B[3]]);
        __m256d ya = _mm256_setr_pd(y[A[0]], y[A[1]], y[A[2]], y[A[3]]);
        __m256d yb = _mm256_setr_pd(y[B[0]], y[B[1]], y[B[2]], y[B[3]]);
        __m256d sx = _mm256_cvtepi32_pd(_mm_loadu_si128((const __m128i *)(const void *)(esx + e)));
        __m256d sy = _mm256_cvtepi32_pd(_mm_loadu_si128((const __m128i *)(const void *)(esy + e)));
        __m256d dx = _mm256_add_pd(_mm256_add_pd(_mm256_sub_pd(xb, xa), _mm256_mul_pd(sx, Lx)), _mm256_mul_pd(sy, off));
        __m256d dy = _mm256_add_pd(_mm256_sub_pd(yb, ya), _mm256_mul_pd(sy, Ly));
        _mm256_storeu_pd(ex + e, dx);
        _mm256_storeu_pd(ey + e, dy);
    }
    return edge_vectors_body(m, e, hi); /* the last hi - e < 4 */
}

static int edge_vectors(vmr_mesh *m, int lo, int hi)
{
    if (vmr_cpu_simd_level() >= VMR_SIMD_AVX2)
        return edge_vectors_x4(m, lo, hi);
    return edge_vectors_body(m, lo, hi);
}
#else
VMR_SIMD_KERNEL(int, edge_vectors, (vmr_mesh * m, int lo, int hi), (m, lo, hi))
#endif

VMR_ALWAYS_INLINE int cells_body(vmr_mesh *m, int lo, int hi)
{
    for (int c = lo; c < hi; c++)
        cell_geometry(m, c);
    return 0;
}
#ifdef VMR_HAVE_SIMD

/* The same loop four cells at a time in the lanes of AVX2 registers, run at
 * the AVX2 and AVX-512 levels (tests/cli_simd.sh: the bits of the scalar
 * loop, which the local update after T1s still calls). Each lane does
 * cell_geometry's operations in its order (no FMA, no reassociation); the
 * edge values are loaded one by one and assembled into vectors, as in
 * vertex_forces_x4 (src/force_area_perimeter.c). The four run to the longest
 * cell's count: a side beyond a lane's own count adds +0.0 to its area and
 * perimeter sums, which leaves them as they are because a sum that starts
 * at +0.0 is never -0.0 (x + y is -0.0 only if both are); its running
 * vector is no output. The compact lists hold each group's slot k side by
 * side (src/core.h), so its four signs are one load; the slots beyond a
 * cell's count hold edge 0 and sign 0 (vmr_mesh_cell_sides), which marks the
 * lane done and keeps every load in the arrays. A group with a cell of more
 * than VMR_CELL_SLOTS sides, and the cells before the first whole group and
 * after the last, take the scalar loop. Measured 1.03 of the step at AVX2
 * and N = 100 on Zen 5; a fixed 8 or 7 sides per group instead of the
 * longest cell's count was slower (docs/performance.md). */
VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static int cells_x4(vmr_mesh *m, int lo, int hi)
{
    enum { L = VMR_CELL_LANES };
    const int *restrict cn = m->cn, *restrict kse = m->kse;
    const double *restrict kss = m->kss;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict el = m->el;
    double *restrict area = m->area, *restrict perim = m->perim;
    const __m256d half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
    int c = lo;
    for (; c < hi && c % L; c++) /* up to the first whole group */
        cell_geometry(m, c);
    for (; c + L <= hi; c += L) {
        int n0 = cn[c], n1 = cn[c + 1], n2 = cn[c + 2], n3 = cn[c + 3];
        int n01 = n0 > n1 ? n0 : n1, n23 = n2 > n3 ? n2 : n3, n = n01 > n23 ? n01 : n23;
        if (n > VMR_CELL_SLOTS) {
            cells_body(m, c, c + L);
            continue;
        }
        const int *restrict se = kse + vmr_cell_slot(c, 0);
        const double *restrict ss = kss + vmr_cell_slot(c, 0);
        __m256d rx = zero, ry = zero, a2 = zero, p = zero;
        for (int k = 0; k < n; k++, se += L, ss += L) {
            /* the four signs at once; an empty slot's 0 marks a lane done */
            __m256d s = _mm256_loadu_pd(ss), live = _mm256_cmp_pd(s, zero, _CMP_NEQ_OQ);
            int e0 = se[0], e1 = se[1], e2 = se[2], e3 = se[3];
            __m256d dx = _mm256_mul_pd(s, _mm256_setr_pd(ex[e0], ex[e1], ex[e2], ex[e3]));
            __m256d dy = _mm256_mul_pd(s, _mm256_setr_pd(ey[e0], ey[e1], ey[e2], ey[e3]));
            __m256d t = _mm256_sub_pd(_mm256_mul_pd(rx, dy), _mm256_mul_pd(ry, dx));
            a2 = _mm256_add_pd(a2, _mm256_and_pd(live, t));
            rx = _mm256_add_pd(rx, dx);
            ry = _mm256_add_pd(ry, dy);
            p = _mm256_add_pd(p, _mm256_and_pd(live, _mm256_setr_pd(el[e0], el[e1], el[e2], el[e3])));
        }
        _mm256_storeu_pd(area + c, _mm256_mul_pd(half, a2));
        _mm256_storeu_pd(perim + c, p);
    }
    return cells_body(m, c, hi);
}

VMR_KERNEL_ALIGN static int cells_generic(vmr_mesh *m, int lo, int hi) { return cells_body(m, lo, hi); }

static int cells(vmr_mesh *m, int lo, int hi)
{
    if (vmr_cpu_simd_level() >= VMR_SIMD_AVX2)
        return cells_x4(m, lo, hi);
    return cells_generic(m, lo, hi);
}
#else
VMR_SIMD_KERNEL(int, cells, (vmr_mesh * m, int lo, int hi), (m, lo, hi))
#endif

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
