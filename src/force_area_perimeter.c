/* The area-perimeter force term "area_perimeter":
 * H = sum_c KA (A_c - A0_c)^2 + KP (P_c - P0_c)^2 (docs/physics.md).
 * Its forces are the hot loop of the dynamics (SIMD kernels, src/core.h). */
#include "core.h"
#include "parallel.h"

/* The gather loop of the area-perimeter forces: one pass over the vertices,
 * reading their three outgoing edges and three cells, writing only their own
 * force. assign: the force arrays were not zeroed (this is the first term,
 * vmr_sim_compute_forces), so each is written as 0.0 + F, the bits of adding
 * F to a zeroed array, without a pass over memory to zero them. */
VMR_ALWAYS_INLINE void vertex_force(const vmr_mesh *restrict m, int v, double *gx, double *gy)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    int e0 = vhe[3 * v], e1 = vhe[3 * v + 1], e2 = vhe[3 * v + 2];
    int c0 = vc[3 * v], c1 = vc[3 * v + 1], c2 = vc[3 * v + 2];
    double s0 = vhs[3 * v], s1 = vhs[3 * v + 1], s2 = vhs[3 * v + 2];
    double a0 = aA[c0], a1 = aA[c1], a2 = aA[c2];
    /* the tension over length of edge k, between cells c_{k-1} and c_k:
     * (aP(left) + aP(right)) / l, in either order the same sum */
    double t0 = (aP[c2] + aP[c0]) * eil[e0], t1 = (aP[c0] + aP[c1]) * eil[e1], t2 = (aP[c1] + aP[c2]) * eil[e2];
    double d0 = s0 * (0.5 * (a0 - a2)), d1 = s1 * (0.5 * (a1 - a0)), d2 = s2 * (0.5 * (a2 - a1));
    double w0 = s0 * t0, w1 = s1 * t1, w2 = s2 * t2;
    double x0 = ex[e0], x1 = ex[e1], x2 = ex[e2], y0 = ey[e0], y1 = ey[e1], y2 = ey[e2];
    *gx = (w0 * x0 + w1 * x1 + w2 * x2) - (d0 * y0 + d1 * y1 + d2 * y2);
    *gy = (w0 * y0 + w1 * y1 + w2 * y2) + (d0 * x0 + d1 * x1 + d2 * x2);
}

VMR_ALWAYS_INLINE int vertex_forces_body(vmr_mesh *m, int lo, int hi, int assign)
{
    double *restrict fx = m->fx, *restrict fy = m->fy;
    double gx, gy;
    if (assign) {
        for (int v = lo; v < hi; v++) {
            vertex_force(m, v, &gx, &gy);
            fx[v] = 0.0 + gx;
            fy[v] = 0.0 + gy;
        }
    } else {
        for (int v = lo; v < hi; v++) {
            vertex_force(m, v, &gx, &gy);
            fx[v] += gx;
            fy[v] += gy;
        }
    }
    return 0;
}
#ifdef VMR_HAVE_SIMD
#include <immintrin.h>

/* The same loop four vertices at a time in the lanes of AVX2 registers, run
 * at the AVX2 and AVX-512 levels (tests/cli_simd.sh: the bits of the scalar
 * loop). Each lane does vertex_force's operations in its order (no FMA, no
 * reassociation: only the schedule differs). The edge and cell values are
 * loaded one by one and assembled into vectors ("soft" gathers): the
 * hardware gathers (VGATHERDPD, 4 or 8 lanes) were measured slower than the
 * scalar loop on Zen 5 (docs/performance.md, "The vertex loop in SIMD
 * lanes"), and AMD's Zen gathers are microcoded. The stride-3 sign records are deinterleaved with blends. */

/* 4 records of 3 doubles at p: their first, second and third doubles */
__attribute__((target("avx2"))) static inline void split3_pd_x4(const double *p, __m256d *s0, __m256d *s1,
                                                                 __m256d *s2)
{
    /* r0 = a0 b0 c0 a1, r1 = b1 c1 a2 b2, r2 = c2 a3 b3 c3 */
    __m256d r0 = _mm256_loadu_pd(p), r1 = _mm256_loadu_pd(p + 4), r2 = _mm256_loadu_pd(p + 8);
    __m256d a = _mm256_blend_pd(_mm256_blend_pd(r0, r1, 0x4), r2, 0x2); /* a0 a3 a2 a1 */
    __m256d b = _mm256_blend_pd(_mm256_blend_pd(r1, r0, 0x2), r2, 0x4); /* b1 b0 b3 b2 */
    __m256d c = _mm256_blend_pd(_mm256_blend_pd(r2, r1, 0x2), r0, 0x4); /* c2 c1 c0 c3 */
    *s0 = _mm256_permute4x64_pd(a, _MM_SHUFFLE(1, 2, 3, 0));
    *s1 = _mm256_permute_pd(b, 0x5);
    *s2 = _mm256_permute4x64_pd(c, _MM_SHUFFLE(3, 0, 1, 2));
}

/* base[] at the k-th index of 4 records of 3 ints at P */
#define VF_LOAD4(base, P, k) _mm256_setr_pd((base)[(P)[k]], (base)[(P)[(k) + 3]], (base)[(P)[(k) + 6]], (base)[(P)[(k) + 9]])

VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static int vertex_forces_x4(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    const __m256d half = _mm256_set1_pd(0.5), zero = _mm256_set1_pd(0.0);
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        __m256d s0, s1, s2;
        split3_pd_x4(vhs + 3 * v, &s0, &s1, &s2);
        /* the cells' values first, then edge by edge its three values, used
         * at once: few registers live, each index loaded where it is used */
        __m256d a0 = VF_LOAD4(aA, C, 0), p0 = VF_LOAD4(aP, C, 0);
        __m256d a1 = VF_LOAD4(aA, C, 1), p1 = VF_LOAD4(aP, C, 1);
        __m256d a2 = VF_LOAD4(aA, C, 2), p2 = VF_LOAD4(aP, C, 2);
        /* d_k = s_k (0.5 (a_k - a_{k-1})), and the tension sums of t_k */
        __m256d d0 = _mm256_mul_pd(s0, _mm256_mul_pd(half, _mm256_sub_pd(a0, a2)));
        __m256d d1 = _mm256_mul_pd(s1, _mm256_mul_pd(half, _mm256_sub_pd(a1, a0)));
        __m256d d2 = _mm256_mul_pd(s2, _mm256_mul_pd(half, _mm256_sub_pd(a2, a1)));
        __m256d q0 = _mm256_add_pd(p2, p0), q1 = _mm256_add_pd(p0, p1), q2 = _mm256_add_pd(p1, p2);
        /* w_k = s_k t_k, t_k = q_k eil_k; the sums in vertex_force's order */
        __m256d l = VF_LOAD4(eil, E, 0), x = VF_LOAD4(ex, E, 0), y = VF_LOAD4(ey, E, 0);
        __m256d w = _mm256_mul_pd(s0, _mm256_mul_pd(q0, l));
        __m256d wx = _mm256_mul_pd(w, x), dy = _mm256_mul_pd(d0, y);
        __m256d wy = _mm256_mul_pd(w, y), dx = _mm256_mul_pd(d0, x);
        l = VF_LOAD4(eil, E, 1), x = VF_LOAD4(ex, E, 1), y = VF_LOAD4(ey, E, 1);
        w = _mm256_mul_pd(s1, _mm256_mul_pd(q1, l));
        wx = _mm256_add_pd(wx, _mm256_mul_pd(w, x)), dy = _mm256_add_pd(dy, _mm256_mul_pd(d1, y));
        wy = _mm256_add_pd(wy, _mm256_mul_pd(w, y)), dx = _mm256_add_pd(dx, _mm256_mul_pd(d1, x));
        l = VF_LOAD4(eil, E, 2), x = VF_LOAD4(ex, E, 2), y = VF_LOAD4(ey, E, 2);
        w = _mm256_mul_pd(s2, _mm256_mul_pd(q2, l));
        wx = _mm256_add_pd(wx, _mm256_mul_pd(w, x)), dy = _mm256_add_pd(dy, _mm256_mul_pd(d2, y));
        wy = _mm256_add_pd(wy, _mm256_mul_pd(w, y)), dx = _mm256_add_pd(dx, _mm256_mul_pd(d2, x));
        __m256d gx = _mm256_sub_pd(wx, dy), gy = _mm256_add_pd(wy, dx);
        __m256d bx = assign ? zero : _mm256_loadu_pd(fx + v), by = assign ? zero : _mm256_loadu_pd(fy + v);
        _mm256_storeu_pd(fx + v, _mm256_add_pd(bx, gx));
        _mm256_storeu_pd(fy + v, _mm256_add_pd(by, gy));
    }
    return vertex_forces_body(m, v, hi, assign); /* the last hi - v < 4 */
}
#undef VF_LOAD4

static int vertex_forces(vmr_mesh *m, int lo, int hi, int assign)
{
    if (vmr_cpu_simd_level() >= VMR_SIMD_AVX2)
        return vertex_forces_x4(m, lo, hi, assign);
    return vertex_forces_body(m, lo, hi, assign);
}
#else
VMR_SIMD_KERNEL(int, vertex_forces, (vmr_mesh * m, int lo, int hi, int assign), (m, lo, hi, assign))
#endif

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

/* Edge tension over length, (aP(left) + aP(right)) / l: computed where it
 * is used (the vertex loop, the virial), not stored, which saves a pass over
 * the edges and its array. */
VMR_ALWAYS_INLINE double edge_tension(const vmr_mesh *restrict m, int e)
{
    return (m->aP[m->ecl[e]] + m->aP[m->ecr[e]]) * m->eil[e];
}

/* The two loops over fixed ranges of cells and vertices on the
 * step's threads (src/parallel.h); each element's operations do not depend
 * on the ranges. */
static void prefactors_part(void *ctx, int part, int lo, int hi)
{
    (void)part;
    vmr_sim *s = ctx;
    vmr_mesh *m = &s->m;
    cell_prefactors(hi - lo, m->area + lo, m->perim + lo, m->A0 + lo, m->P0 + lo, s->p.KA, s->p.KP, m->aA + lo,
                    m->aP + lo);
}

static void vertices_part(void *ctx, int part, int lo, int hi)
{
    (void)part;
    vmr_sim *s = ctx;
    vertex_forces(&s->m, lo, hi, s->forces_assign);
}

static void area_perimeter_forces(vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    vmr_par_for(s, m->nc, 8, prefactors_part, s);
    vmr_par_for(s, m->nv, 8, vertices_part, s);
    s->forces_assign = 0;
}

/* H from the geometry of the last force evaluation. On demand only: an
 * ordered sum does not vectorise, and the dynamics never needs H. */
static double area_perimeter_energy(vmr_sim *s)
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
static void area_perimeter_virial(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p)
{
    const vmr_mesh *m = &s->m;
    const int ne = m->ne;
    const double *restrict ex = m->ex, *restrict ey = m->ey;
    double txx = 0.0, txy = 0.0, tyy = 0.0;
    if (shear_only) {
        for (int e = 0; e < ne; e++)
            txy += edge_tension(m, e) * ex[e] * ey[e];
    } else {
        for (int e = 0; e < ne; e++) {
            double w = edge_tension(m, e);
            double tx = w * ex[e], ty = w * ey[e];
            txx += tx * ex[e];
            txy += tx * ey[e];
            tyy += ty * ey[e];
        }
        double virp = 0.0;
        for (int c = 0; c < m->nc; c++)
            virp += m->aA[c] * m->area[c];
        *vir_p += virp;
    }
    vir_t[0] += txx;
    vir_t[1] += txy;
    vir_t[2] += tyy;
}

/* Per-cell stress (the paper's formula):
 * sigma_i = -Pi_i I + 1/(2 A_i) sum_{e in i} T_e l_e (x) l_e / |l_e|,
 * Pi_i = -2 KA (A_i - A0_i). In the PAPER convention T_e = 2 KP (P_i - P0_i),
 * the cell's own tension; in the VIRIAL convention T_e adds the tensions of
 * both cells sharing e. */
static void area_perimeter_cell_stress(vmr_sim *s, int convention, double *sigma)
{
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
        sigma[3 * c + 0] += m->aA[c] + ia * sxx;
        sigma[3 * c + 1] += ia * sxy;
        sigma[3 * c + 2] += m->aA[c] + ia * syy;
    }
}

static int area_perimeter_on(const vmr_params *p)
{
    (void)p;
    return 1;
}

VMR_INTERNAL const vmr_force_term vmr_force_area_perimeter = {
    "area_perimeter", area_perimeter_forces, area_perimeter_energy, area_perimeter_virial,
    area_perimeter_cell_stress, NULL, area_perimeter_on};
