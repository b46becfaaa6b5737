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
#include <stdlib.h>

/* EXPERIMENT (issue 16): the vertex loop with 4 (AVX2) or 8 (AVX-512)
 * vertices in SIMD lanes. Each lane does the operations of vertex_force in
 * its order (the same bits); the stride-3 records are deinterleaved with
 * shuffles, the edge and cell values gathered (hardware gathers, or "soft":
 * scalar loads assembled into vectors). VMR_VF chooses (experiment only):
 * 0 scalar, 1 hardware gathers, 2 soft gathers. */
static int vf_variant(void)
{
    static _Atomic int cached = -1;
    int v = cached;
    if (v < 0) {
        const char *e = getenv("VMR_VF");
        v = e ? atoi(e) : 1;
        cached = v;
    }
    return v;
}

/* one group of W lanes: indices ek, ck (int vectors), signs sk; gathered
 * values from the caller's loader G(base, idx) */
#define VF_LANES(VD, ADD, SUB, MUL, SET1, G, EI0, EI1, EI2, CI0, CI1, CI2, S0, S1, S2, GX, GY)       \
    do {                                                                                          \
        VD a0 = G(aA, CI0), a1 = G(aA, CI1), a2 = G(aA, CI2);                                     \
        VD p0 = G(aP, CI0), p1 = G(aP, CI1), p2 = G(aP, CI2);                                     \
        VD t0 = MUL(ADD(p2, p0), G(eil, EI0)), t1 = MUL(ADD(p0, p1), G(eil, EI1));                \
        VD t2 = MUL(ADD(p1, p2), G(eil, EI2));                                                    \
        const VD half = SET1(0.5);                                                                \
        VD d0 = MUL(S0, MUL(half, SUB(a0, a2))), d1 = MUL(S1, MUL(half, SUB(a1, a0)));            \
        VD d2 = MUL(S2, MUL(half, SUB(a2, a1)));                                                  \
        VD w0 = MUL(S0, t0), w1 = MUL(S1, t1), w2 = MUL(S2, t2);                                  \
        VD x0 = G(ex, EI0), x1 = G(ex, EI1), x2 = G(ex, EI2);                                     \
        VD y0 = G(ey, EI0), y1 = G(ey, EI1), y2 = G(ey, EI2);                                     \
        GX = SUB(ADD(ADD(MUL(w0, x0), MUL(w1, x1)), MUL(w2, x2)),                                 \
                 ADD(ADD(MUL(d0, y0), MUL(d1, y1)), MUL(d2, y2)));                                \
        GY = ADD(ADD(ADD(MUL(w0, y0), MUL(w1, y1)), MUL(w2, y2)),                                 \
                 ADD(ADD(MUL(d0, x0), MUL(d1, x1)), MUL(d2, x2)));                                \
    } while (0)

#define VF_G256(base, idx) _mm256_i32gather_pd((base), (idx), 8)
#define VF_G512(base, idx) _mm512_i32gather_pd((idx), (base), 8)

/* 4 records of 3 ints at p: their k-th ints */
__attribute__((target("avx2"))) static inline void vf_split3_epi32_avx2(const int *p, __m128i *r0, __m128i *r1,
                                                                         __m128i *r2)
{
    __m256i lo = _mm256_loadu_si256((const __m256i *)(const void *)p);       /* 0..7 */
    __m128i hi = _mm_loadu_si128((const __m128i *)(const void *)(p + 8));    /* 8..11 */
    __m128i q0 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(lo, _mm256_setr_epi32(0, 3, 6, 0, 0, 0, 0, 0)));
    __m128i q1 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(lo, _mm256_setr_epi32(1, 4, 7, 0, 0, 0, 0, 0)));
    __m128i q2 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(lo, _mm256_setr_epi32(2, 5, 0, 0, 0, 0, 0, 0)));
    *r0 = _mm_blend_epi32(q0, _mm_shuffle_epi32(hi, _MM_SHUFFLE(1, 0, 0, 0)), 0x8);
    *r1 = _mm_blend_epi32(q1, _mm_shuffle_epi32(hi, _MM_SHUFFLE(2, 0, 0, 0)), 0x8);
    *r2 = _mm_blend_epi32(q2, _mm_shuffle_epi32(hi, _MM_SHUFFLE(3, 0, 0, 0)), 0xc);
}

/* 4 records of 3 doubles at p: their k-th doubles */
__attribute__((target("avx2"))) static inline void vf_split3_pd_avx2(const double *p, __m256d *s0, __m256d *s1,
                                                                      __m256d *s2)
{
    __m256d r0 = _mm256_loadu_pd(p), r1 = _mm256_loadu_pd(p + 4), r2 = _mm256_loadu_pd(p + 8);
    /* r0 = a0 b0 c0 a1, r1 = b1 c1 a2 b2, r2 = c2 a3 b3 c3 */
    __m256d A = _mm256_blend_pd(_mm256_blend_pd(r0, r1, 0x4), r2, 0x2); /* a0 a3 a2 a1 */
    __m256d B = _mm256_blend_pd(_mm256_blend_pd(r1, r0, 0x2), r2, 0x4); /* b1 b0 b3 b2 */
    __m256d C = _mm256_blend_pd(_mm256_blend_pd(r2, r1, 0x2), r0, 0x4); /* c2 c1 c0 c3 */
    *s0 = _mm256_permute4x64_pd(A, _MM_SHUFFLE(1, 2, 3, 0));
    *s1 = _mm256_permute_pd(B, 0x5);
    *s2 = _mm256_permute4x64_pd(C, _MM_SHUFFLE(3, 0, 1, 2));
}

__attribute__((target("avx2"))) static int vertex_forces_avx2_hw(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        __m128i e0, e1, e2, c0, c1, c2;
        __m256d s0, s1, s2, gx, gy;
        vf_split3_epi32_avx2(vhe + 3 * v, &e0, &e1, &e2);
        vf_split3_epi32_avx2(vc + 3 * v, &c0, &c1, &c2);
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        VF_LANES(__m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_set1_pd, VF_G256, e0, e1, e2, c0, c1,
                 c2, s0, s1, s2, gx, gy);
        if (assign) {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_set1_pd(0.0), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_set1_pd(0.0), gy));
        } else {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_loadu_pd(fx + v), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_loadu_pd(fy + v), gy));
        }
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* soft gathers: the lanes' values loaded one by one */
#define VF_S256(base, idx)                                                                         \
    _mm256_setr_pd((base)[_mm_extract_epi32((idx), 0)], (base)[_mm_extract_epi32((idx), 1)],       \
                   (base)[_mm_extract_epi32((idx), 2)], (base)[_mm_extract_epi32((idx), 3)])
#define VF_SI(base, I) _mm256_setr_pd((base)[I[0]], (base)[I[1]], (base)[I[2]], (base)[I[3]])

__attribute__((target("avx2"))) static int vertex_forces_avx2_soft(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        int E0[4] = {E[0], E[3], E[6], E[9]}, E1[4] = {E[1], E[4], E[7], E[10]}, E2[4] = {E[2], E[5], E[8], E[11]};
        int C0[4] = {C[0], C[3], C[6], C[9]}, C1[4] = {C[1], C[4], C[7], C[10]}, C2[4] = {C[2], C[5], C[8], C[11]};
        __m256d s0, s1, s2, gx, gy;
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        VF_LANES(__m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_set1_pd, VF_SI, E0, E1, E2, C0, C1,
                 C2, s0, s1, s2, gx, gy);
        if (assign) {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_set1_pd(0.0), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_set1_pd(0.0), gy));
        } else {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_loadu_pd(fx + v), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_loadu_pd(fy + v), gy));
        }
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* 8 records of 3 ints at p: their k-th ints */
__attribute__((target("avx512f"))) static inline __m256i vf_pick3_epi32_512(__m512i lo, __m512i hi, int k)
{
    __m512i idx = _mm512_setr_epi32(k, k + 3, k + 6, k + 9, k + 12, k + 15, k + 18, k + 21, 0, 0, 0, 0, 0, 0, 0, 0);
    return _mm512_castsi512_si256(_mm512_permutex2var_epi32(lo, idx, hi));
}

/* 8 records of 3 doubles: their k-th doubles (r0 r1 r2: the 24 doubles) */
__attribute__((target("avx512f"))) static inline __m512d vf_pick3_pd_512(__m512d r0, __m512d r1, __m512d r2, int k)
{
    /* lanes whose source lies in r0 r1 (index < 16) first, then r2 */
    __m512i i1 = _mm512_setr_epi64(k, k + 3, k + 6, k + 9, k + 12, (k + 15) & 15, (k + 18) & 15, (k + 21) & 15);
    __m512d t = _mm512_permutex2var_pd(r0, i1, r1);
    __m512i i2 = _mm512_setr_epi64(0, 1, 2, 3, 4, k + 15 < 16 ? 5 : 8 + k + 15 - 16, 8 + k + 18 - 16,
                                   8 + k + 21 - 16);
    return _mm512_permutex2var_pd(t, i2, r2);
}

/* soft gathers, written so that each index is loaded where it is used and
 * dies at once (fewer registers live than VF_LANES's order) */
#define VF_Q(base, P, k) _mm256_setr_pd((base)[P[k]], (base)[P[(k) + 3]], (base)[P[(k) + 6]], (base)[P[(k) + 9]])
__attribute__((target("avx2"))) static int vertex_forces_avx2_soft2(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    const __m256d half = _mm256_set1_pd(0.5);
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        __m256d s0, s1, s2;
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        __m256d a0 = VF_Q(aA, C, 0), p0 = VF_Q(aP, C, 0);
        __m256d a1 = VF_Q(aA, C, 1), p1 = VF_Q(aP, C, 1);
        __m256d a2 = VF_Q(aA, C, 2), p2 = VF_Q(aP, C, 2);
        __m256d t0 = _mm256_mul_pd(_mm256_add_pd(p2, p0), VF_Q(eil, E, 0));
        __m256d t1 = _mm256_mul_pd(_mm256_add_pd(p0, p1), VF_Q(eil, E, 1));
        __m256d t2 = _mm256_mul_pd(_mm256_add_pd(p1, p2), VF_Q(eil, E, 2));
        __m256d d0 = _mm256_mul_pd(s0, _mm256_mul_pd(half, _mm256_sub_pd(a0, a2)));
        __m256d d1 = _mm256_mul_pd(s1, _mm256_mul_pd(half, _mm256_sub_pd(a1, a0)));
        __m256d d2 = _mm256_mul_pd(s2, _mm256_mul_pd(half, _mm256_sub_pd(a2, a1)));
        __m256d w0 = _mm256_mul_pd(s0, t0), w1 = _mm256_mul_pd(s1, t1), w2 = _mm256_mul_pd(s2, t2);
        __m256d x = VF_Q(ex, E, 0), y = VF_Q(ey, E, 0);
        __m256d wx = _mm256_mul_pd(w0, x), dy = _mm256_mul_pd(d0, y);
        __m256d wy = _mm256_mul_pd(w0, y), dx = _mm256_mul_pd(d0, x);
        x = VF_Q(ex, E, 1), y = VF_Q(ey, E, 1);
        wx = _mm256_add_pd(wx, _mm256_mul_pd(w1, x)), dy = _mm256_add_pd(dy, _mm256_mul_pd(d1, y));
        wy = _mm256_add_pd(wy, _mm256_mul_pd(w1, y)), dx = _mm256_add_pd(dx, _mm256_mul_pd(d1, x));
        x = VF_Q(ex, E, 2), y = VF_Q(ey, E, 2);
        wx = _mm256_add_pd(wx, _mm256_mul_pd(w2, x)), dy = _mm256_add_pd(dy, _mm256_mul_pd(d2, y));
        wy = _mm256_add_pd(wy, _mm256_mul_pd(w2, y)), dx = _mm256_add_pd(dx, _mm256_mul_pd(d2, x));
        __m256d gx = _mm256_sub_pd(wx, dy), gy = _mm256_add_pd(wy, dx);
        if (assign) {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_set1_pd(0.0), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_set1_pd(0.0), gy));
        } else {
            _mm256_storeu_pd(fx + v, _mm256_add_pd(_mm256_loadu_pd(fx + v), gx));
            _mm256_storeu_pd(fy + v, _mm256_add_pd(_mm256_loadu_pd(fy + v), gy));
        }
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* soft gathers in the order that keeps fewest values live: the cells'
 * values first (d_k and the tension sums), then edge by edge its three
 * values, used at once; each lane's operations are vertex_force's */
#define VF_SOFT3(VD, ADD, SUB, MUL, SET1, Q, LD, ST)                                               \
    do {                                                                                          \
        const VD half = SET1(0.5);                                                                \
        VD a0 = Q(aA, C, 0), p0 = Q(aP, C, 0);                                                    \
        VD a1 = Q(aA, C, 1), p1 = Q(aP, C, 1);                                                    \
        VD a2 = Q(aA, C, 2), p2 = Q(aP, C, 2);                                                    \
        VD d0 = MUL(s0, MUL(half, SUB(a0, a2))), d1 = MUL(s1, MUL(half, SUB(a1, a0)));            \
        VD d2 = MUL(s2, MUL(half, SUB(a2, a1)));                                                  \
        VD q0 = ADD(p2, p0), q1 = ADD(p0, p1), q2 = ADD(p1, p2);                                  \
        VD l = Q(eil, E, 0), x = Q(ex, E, 0), y = Q(ey, E, 0);                                    \
        VD w = MUL(s0, MUL(q0, l));                                                               \
        VD wx = MUL(w, x), dy = MUL(d0, y), wy = MUL(w, y), dx = MUL(d0, x);                      \
        l = Q(eil, E, 1), x = Q(ex, E, 1), y = Q(ey, E, 1);                                       \
        w = MUL(s1, MUL(q1, l));                                                                  \
        wx = ADD(wx, MUL(w, x)), dy = ADD(dy, MUL(d1, y)), wy = ADD(wy, MUL(w, y));               \
        dx = ADD(dx, MUL(d1, x));                                                                 \
        l = Q(eil, E, 2), x = Q(ex, E, 2), y = Q(ey, E, 2);                                       \
        w = MUL(s2, MUL(q2, l));                                                                  \
        wx = ADD(wx, MUL(w, x)), dy = ADD(dy, MUL(d2, y)), wy = ADD(wy, MUL(w, y));               \
        dx = ADD(dx, MUL(d2, x));                                                                 \
        VD gx = SUB(wx, dy), gy = ADD(wy, dx);                                                    \
        if (assign) {                                                                             \
            ST(fx + v, ADD(SET1(0.0), gx));                                                       \
            ST(fy + v, ADD(SET1(0.0), gy));                                                       \
        } else {                                                                                  \
            ST(fx + v, ADD(LD(fx + v), gx));                                                      \
            ST(fy + v, ADD(LD(fy + v), gy));                                                      \
        }                                                                                         \
    } while (0)

__attribute__((target("avx2"))) static int vertex_forces_avx2_soft3(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        __m256d s0, s1, s2;
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        VF_SOFT3(__m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_set1_pd, VF_Q, _mm256_loadu_pd,
                 _mm256_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* the same with 8 lanes (AVX-512): two soft-gathered halves */
#define VF_Q8(base, P, k)                                                                          \
    _mm512_insertf64x4(_mm512_castpd256_pd512(VF_Q(base, P, k)), VF_Q(base, (P + 12), k), 1)
__attribute__((target("avx512f"))) static int vertex_forces_avx512_soft2(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    const __m512d half = _mm512_set1_pd(0.5);
    int v = lo;
    for (; v + 8 <= hi; v += 8) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        const double *S = vhs + 3 * v;
        __m512d r0 = _mm512_loadu_pd(S), r1 = _mm512_loadu_pd(S + 8), r2 = _mm512_loadu_pd(S + 16);
        __m512d s0 = vf_pick3_pd_512(r0, r1, r2, 0), s1 = vf_pick3_pd_512(r0, r1, r2, 1);
        __m512d s2 = vf_pick3_pd_512(r0, r1, r2, 2);
        __m512d a0 = VF_Q8(aA, C, 0), p0 = VF_Q8(aP, C, 0);
        __m512d a1 = VF_Q8(aA, C, 1), p1 = VF_Q8(aP, C, 1);
        __m512d a2 = VF_Q8(aA, C, 2), p2 = VF_Q8(aP, C, 2);
        __m512d t0 = _mm512_mul_pd(_mm512_add_pd(p2, p0), VF_Q8(eil, E, 0));
        __m512d t1 = _mm512_mul_pd(_mm512_add_pd(p0, p1), VF_Q8(eil, E, 1));
        __m512d t2 = _mm512_mul_pd(_mm512_add_pd(p1, p2), VF_Q8(eil, E, 2));
        __m512d d0 = _mm512_mul_pd(s0, _mm512_mul_pd(half, _mm512_sub_pd(a0, a2)));
        __m512d d1 = _mm512_mul_pd(s1, _mm512_mul_pd(half, _mm512_sub_pd(a1, a0)));
        __m512d d2 = _mm512_mul_pd(s2, _mm512_mul_pd(half, _mm512_sub_pd(a2, a1)));
        __m512d w0 = _mm512_mul_pd(s0, t0), w1 = _mm512_mul_pd(s1, t1), w2 = _mm512_mul_pd(s2, t2);
        __m512d x = VF_Q8(ex, E, 0), y = VF_Q8(ey, E, 0);
        __m512d wx = _mm512_mul_pd(w0, x), dy = _mm512_mul_pd(d0, y);
        __m512d wy = _mm512_mul_pd(w0, y), dx = _mm512_mul_pd(d0, x);
        x = VF_Q8(ex, E, 1), y = VF_Q8(ey, E, 1);
        wx = _mm512_add_pd(wx, _mm512_mul_pd(w1, x)), dy = _mm512_add_pd(dy, _mm512_mul_pd(d1, y));
        wy = _mm512_add_pd(wy, _mm512_mul_pd(w1, y)), dx = _mm512_add_pd(dx, _mm512_mul_pd(d1, x));
        x = VF_Q8(ex, E, 2), y = VF_Q8(ey, E, 2);
        wx = _mm512_add_pd(wx, _mm512_mul_pd(w2, x)), dy = _mm512_add_pd(dy, _mm512_mul_pd(d2, y));
        wy = _mm512_add_pd(wy, _mm512_mul_pd(w2, y)), dx = _mm512_add_pd(dx, _mm512_mul_pd(d2, x));
        __m512d gx = _mm512_sub_pd(wx, dy), gy = _mm512_add_pd(wy, dx);
        if (assign) {
            _mm512_storeu_pd(fx + v, _mm512_add_pd(_mm512_set1_pd(0.0), gx));
            _mm512_storeu_pd(fy + v, _mm512_add_pd(_mm512_set1_pd(0.0), gy));
        } else {
            _mm512_storeu_pd(fx + v, _mm512_add_pd(_mm512_loadu_pd(fx + v), gx));
            _mm512_storeu_pd(fy + v, _mm512_add_pd(_mm512_loadu_pd(fy + v), gy));
        }
    }
    return vertex_forces_body(m, v, hi, assign);
}

__attribute__((target("avx512f"))) static int vertex_forces_avx512_hw(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 8 <= hi; v += 8) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        __m512i el = _mm512_loadu_si512(E), eh = _mm512_castsi256_si512(_mm256_loadu_si256((const __m256i *)(const void *)(E + 16)));
        __m512i cl = _mm512_loadu_si512(C), ch = _mm512_castsi256_si512(_mm256_loadu_si256((const __m256i *)(const void *)(C + 16)));
        __m256i e0 = vf_pick3_epi32_512(el, eh, 0), e1 = vf_pick3_epi32_512(el, eh, 1), e2 = vf_pick3_epi32_512(el, eh, 2);
        __m256i c0 = vf_pick3_epi32_512(cl, ch, 0), c1 = vf_pick3_epi32_512(cl, ch, 1), c2 = vf_pick3_epi32_512(cl, ch, 2);
        const double *S = vhs + 3 * v;
        __m512d r0 = _mm512_loadu_pd(S), r1 = _mm512_loadu_pd(S + 8), r2 = _mm512_loadu_pd(S + 16);
        __m512d s0 = vf_pick3_pd_512(r0, r1, r2, 0), s1 = vf_pick3_pd_512(r0, r1, r2, 1);
        __m512d s2 = vf_pick3_pd_512(r0, r1, r2, 2), gx, gy;
        VF_LANES(__m512d, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_set1_pd, VF_G512, e0, e1, e2, c0, c1,
                 c2, s0, s1, s2, gx, gy);
        if (assign) {
            _mm512_storeu_pd(fx + v, _mm512_add_pd(_mm512_set1_pd(0.0), gx));
            _mm512_storeu_pd(fy + v, _mm512_add_pd(_mm512_set1_pd(0.0), gy));
        } else {
            _mm512_storeu_pd(fx + v, _mm512_add_pd(_mm512_loadu_pd(fx + v), gx));
            _mm512_storeu_pd(fy + v, _mm512_add_pd(_mm512_loadu_pd(fy + v), gy));
        }
    }
    return vertex_forces_body(m, v, hi, assign);
}

#define VF_H256(base, P, k) _mm256_i32gather_pd((base), P##k, 8)
#define VF_H512(base, P, k) _mm512_i32gather_pd(P##k, (base), 8)
__attribute__((target("avx2"))) static int vertex_forces_avx2_hw3(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        __m128i E0, E1, E2, C0, C1, C2;
        __m256d s0, s1, s2;
        vf_split3_epi32_avx2(vhe + 3 * v, &E0, &E1, &E2);
        vf_split3_epi32_avx2(vc + 3 * v, &C0, &C1, &C2);
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        VF_SOFT3(__m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_set1_pd, VF_H256, _mm256_loadu_pd,
                 _mm256_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

__attribute__((target("avx512f"))) static int vertex_forces_avx512_hw3(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 8 <= hi; v += 8) {
        const int *Ep = vhe + 3 * v, *Cp = vc + 3 * v;
        __m512i el = _mm512_loadu_si512(Ep), eh = _mm512_castsi256_si512(_mm256_loadu_si256((const __m256i *)(const void *)(Ep + 16)));
        __m512i cl = _mm512_loadu_si512(Cp), ch = _mm512_castsi256_si512(_mm256_loadu_si256((const __m256i *)(const void *)(Cp + 16)));
        __m256i E0 = vf_pick3_epi32_512(el, eh, 0), E1 = vf_pick3_epi32_512(el, eh, 1), E2 = vf_pick3_epi32_512(el, eh, 2);
        __m256i C0 = vf_pick3_epi32_512(cl, ch, 0), C1 = vf_pick3_epi32_512(cl, ch, 1), C2 = vf_pick3_epi32_512(cl, ch, 2);
        const double *S = vhs + 3 * v;
        __m512d r0 = _mm512_loadu_pd(S), r1 = _mm512_loadu_pd(S + 8), r2 = _mm512_loadu_pd(S + 16);
        __m512d s0 = vf_pick3_pd_512(r0, r1, r2, 0), s1 = vf_pick3_pd_512(r0, r1, r2, 1);
        __m512d s2 = vf_pick3_pd_512(r0, r1, r2, 2);
        VF_SOFT3(__m512d, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_set1_pd, VF_H512, _mm512_loadu_pd,
                 _mm512_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

__attribute__((target("avx512f"))) static int vertex_forces_avx512_soft3(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 8 <= hi; v += 8) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        const double *S = vhs + 3 * v;
        __m512d r0 = _mm512_loadu_pd(S), r1 = _mm512_loadu_pd(S + 8), r2 = _mm512_loadu_pd(S + 16);
        __m512d s0 = vf_pick3_pd_512(r0, r1, r2, 0), s1 = vf_pick3_pd_512(r0, r1, r2, 1);
        __m512d s2 = vf_pick3_pd_512(r0, r1, r2, 2);
        VF_SOFT3(__m512d, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_set1_pd, VF_Q8, _mm512_loadu_pd,
                 _mm512_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* broadcasts and blends instead of insert shuffles */
#define VF_QB(base, P, k)                                                                          \
    _mm256_blend_pd(_mm256_blend_pd(_mm256_castpd128_pd256(_mm_load_sd((base) + P[k])),             \
                                    _mm256_broadcast_sd((base) + P[(k) + 3]), 0x2),                \
                    _mm256_blend_pd(_mm256_broadcast_sd((base) + P[(k) + 6]),                      \
                                    _mm256_broadcast_sd((base) + P[(k) + 9]), 0x8), 0xc)
__attribute__((target("avx2"))) static int vertex_forces_avx2_soft3b(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 4 <= hi; v += 4) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        __m256d s0, s1, s2;
        vf_split3_pd_avx2(vhs + 3 * v, &s0, &s1, &s2);
        VF_SOFT3(__m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_set1_pd, VF_QB, _mm256_loadu_pd,
                 _mm256_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

/* two lanes (SSE2 registers, VEX encoded): no insert across halves */
#define VF_Q2(base, P, k) _mm_setr_pd((base)[P[k]], (base)[P[(k) + 3]])
__attribute__((target("avx2"))) static int vertex_forces_avx2_soft3s(vmr_mesh *m, int lo, int hi, int assign)
{
    const int *restrict vhe = m->vhe, *restrict vc = m->vc;
    const double *restrict vhs = m->vhs;
    const double *restrict ex = m->ex, *restrict ey = m->ey, *restrict eil = m->eil;
    const double *restrict aA = m->aA, *restrict aP = m->aP;
    double *restrict fx = m->fx, *restrict fy = m->fy;
    int v = lo;
    for (; v + 2 <= hi; v += 2) {
        const int *E = vhe + 3 * v, *C = vc + 3 * v;
        const double *S = vhs + 3 * v;
        __m128d s0 = _mm_setr_pd(S[0], S[3]), s1 = _mm_setr_pd(S[1], S[4]), s2 = _mm_setr_pd(S[2], S[5]);
        VF_SOFT3(__m128d, _mm_add_pd, _mm_sub_pd, _mm_mul_pd, _mm_set1_pd, VF_Q2, _mm_loadu_pd, _mm_storeu_pd);
    }
    return vertex_forces_body(m, v, hi, assign);
}

static int vertex_forces_generic(vmr_mesh *m, int lo, int hi, int assign)
{
    return vertex_forces_body(m, lo, hi, assign);
}
__attribute__((target("avx2"))) static int vertex_forces_avx2(vmr_mesh *m, int lo, int hi, int assign)
{
    return vertex_forces_body(m, lo, hi, assign);
}
__attribute__((target("avx512f"))) static int vertex_forces_avx512(vmr_mesh *m, int lo, int hi, int assign)
{
    return vertex_forces_body(m, lo, hi, assign);
}

static int vertex_forces(vmr_mesh *m, int lo, int hi, int assign)
{
    int var = vf_variant();
    switch (vmr_cpu_simd_level()) {
    case VMR_SIMD_AVX512:
        return var == 1 ? vertex_forces_avx512_hw(m, lo, hi, assign) : var == 2 ? vertex_forces_avx2_soft(m, lo, hi, assign)
               : var == 3 ? vertex_forces_avx2_hw(m, lo, hi, assign) : var == 4 ? vertex_forces_avx2_soft2(m, lo, hi, assign)
               : var == 5 ? vertex_forces_avx512_soft2(m, lo, hi, assign) : var == 6 ? vertex_forces_avx2_soft3(m, lo, hi, assign)
               : var == 7 ? vertex_forces_avx2_hw3(m, lo, hi, assign) : var == 8 ? vertex_forces_avx512_hw3(m, lo, hi, assign)
               : var == 9 ? vertex_forces_avx512_soft3(m, lo, hi, assign) : var == 10 ? vertex_forces_avx2_soft3b(m, lo, hi, assign)
               : var == 11 ? vertex_forces_avx2_soft3s(m, lo, hi, assign) : vertex_forces_avx512(m, lo, hi, assign);
    case VMR_SIMD_AVX2:
        return var == 1 ? vertex_forces_avx2_hw(m, lo, hi, assign) : var == 2 ? vertex_forces_avx2_soft(m, lo, hi, assign)
               : var == 4 ? vertex_forces_avx2_soft2(m, lo, hi, assign) : var == 6 ? vertex_forces_avx2_soft3(m, lo, hi, assign)
               : var == 7 ? vertex_forces_avx2_hw3(m, lo, hi, assign) : var == 10 ? vertex_forces_avx2_soft3b(m, lo, hi, assign)
               : var == 11 ? vertex_forces_avx2_soft3s(m, lo, hi, assign) : vertex_forces_avx2(m, lo, hi, assign);
    default:
        return vertex_forces_generic(m, lo, hi, assign);
    }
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
