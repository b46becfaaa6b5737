/* Counter-based random numbers (Random123 Philox4x32-10) and a fast,
 * vectorisable Box-Muller transform.
 *
 * One Philox call per vertex and step gives 128 random bits, keyed by the
 * seed and counted by (vertex, step, stream): no generator state exists, so
 * a run split into pieces, or resumed from a checkpoint, draws exactly the
 * same numbers.
 *
 * The noise is the most expensive part of a thermal step, so it is computed
 * in blocks of lanes laid out as arrays, which the compiler turns into SIMD
 * code (an AVX2 clone is selected at load time where the CPU has it). The
 * batched Philox rounds use Random123's own constants and are checked bit for
 * bit against Random123's philox4x32() in tests/test_rng.c. The transform
 * uses only integer bit operations and correctly rounded + - * / sqrt, so
 * every clone gives the same bits; log and sin/cos are branch-free
 * polynomials (relative error below 1e-13, checked against libm).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <Random123/philox.h>
#include "core.h"

static inline philox4x32_ctr_t vmr_philox(uint64_t seed, uint32_t i, uint64_t step, uint32_t stream)
{
    philox4x32_key_t k = {{(uint32_t)seed, (uint32_t)(seed >> 32)}};
    philox4x32_ctr_t c = {{i, (uint32_t)step, (uint32_t)(step >> 32), stream}};
    return philox4x32(c, k);
}

double vmr_rng_uniform(uint64_t seed, uint32_t stream, uint64_t counter)
{
    philox4x32_ctr_t r = vmr_philox(seed, (uint32_t)counter, counter >> 32, stream);
    uint64_t w = ((uint64_t)r.v[0] << 32 | r.v[1]) >> 11;
    return ((double)w + 0.5) * 0x1p-53;
}

/* log(u) for u in (0, 1]: u = m 2^e with m in [sqrt(1/2), sqrt(2)),
 * log m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.172, series to s^15.
 * The exponent is read as a double through the 2^52 trick: no int/float
 * conversion instructions, so the loop vectorises. */
static inline double vmr_fast_log(double u)
{
    uint64_t bits, eb, mb;
    memcpy(&bits, &u, sizeof bits);
    eb = (bits >> 52) | 0x4330000000000000ULL;
    mb = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
    double e, mm;
    memcpy(&e, &eb, sizeof e);
    memcpy(&mm, &mb, sizeof mm);
    e -= 4503599627370496.0 + 1023.0;
    uint64_t big = (uint64_t)0 - (uint64_t)(mm > 1.4142135623730951);
    mm = vmr_blend(big, 0.5 * mm, mm);
    e = vmr_blend(big, e + 1.0, e);
    double s = (mm - 1.0) / (mm + 1.0), z = s * s;
    double p = 1.0 / 15.0;
    p = p * z + 1.0 / 13.0;
    p = p * z + 1.0 / 11.0;
    p = p * z + 1.0 / 9.0;
    p = p * z + 1.0 / 7.0;
    p = p * z + 1.0 / 5.0;
    p = p * z + 1.0 / 3.0;
    p = p * z + 1.0;
    return e * 0.69314718055994530942 + 2.0 * s * p;
}

double vmr_rng_log(double u) { return vmr_fast_log(u); }

#define VMR_RNG_BLOCK 64

/* Philox4x32-10 on a block of lanes, counters (i0 + lane, c1, c2, c3),
 * all four words (o3 may be NULL: three): the portable version calls
 * Random123 lane by lane. */
static inline void philox_block4(int n, uint32_t i0, uint32_t c1, uint32_t c2, uint32_t c3, uint32_t k0,
                                 uint32_t k1, uint32_t *restrict o0, uint32_t *restrict o1,
                                 uint32_t *restrict o2, uint32_t *restrict o3)
{
    philox4x32_key_t k = {{k0, k1}};
    for (int l = 0; l < n; l++) {
        philox4x32_ctr_t c = {{i0 + (uint32_t)l, c1, c2, c3}};
        philox4x32_ctr_t r = philox4x32(c, k);
        o0[l] = r.v[0];
        o1[l] = r.v[1];
        o2[l] = r.v[2];
        if (o3)
            o3[l] = r.v[3];
    }
}

static inline void philox_block(int n, uint32_t i0, uint32_t c1, uint32_t c2, uint32_t c3, uint32_t k0,
                                uint32_t k1, uint32_t *restrict o0, uint32_t *restrict o1,
                                uint32_t *restrict o2)
{
    philox_block4(n, i0, c1, c2, c3, k0, k1, o0, o1, o2, NULL);
}

#ifdef VMR_HAVE_SIMD
#include <immintrin.h>
/* The same rounds with each 32-bit word in a 64-bit SIMD lane: one
 * pmuludq gives the 64-bit product, with no packing between rounds. A
 * lane's high half is never masked: pmuludq reads only the low halves, the
 * xors keep them independent of the high ones, and the stores narrow to
 * them, so the words are Random123's (tests/test_rng.c).
 * Autovectorised C emulates a 64x64 multiply here and is 3x slower. */
/* UN independent vectors per iteration hide the multiply latency: 2 with
 * the 16 AVX2 registers (4 spills), 4 with the 32 of AVX-512. */
/* O3P: the parameter of the fourth output (or nothing), O3S(l, v): its
 * store, TAIL: the portable call for the last lanes. */
/* UU vectors of W lanes per iteration, from lane l while UU W lanes remain */
#define VMR_PHILOX_LOOP(UU, VT, W, LOAD, SET1, MUL, SRL, XOR, STORE32, O3S)                         \
    for (; l + (UU) * W <= n; l += (UU) * W) {                                                    \
        enum { U = (UU) };                                                                        \
        VT a[U], b[U], c[U], d[U];                                                                \
        for (int u = 0; u < U; u++) {                                                             \
            long long idx[W];                                                                     \
            for (int j = 0; j < W; j++)                                                           \
                idx[j] = (long long)(uint32_t)(i0 + (uint32_t)(l + u * W + j));                   \
            a[u] = LOAD((const void *)idx);                                                       \
            b[u] = SET1((long long)c1);                                                           \
            c[u] = SET1((long long)c2);                                                           \
            d[u] = SET1((long long)c3);                                                           \
        }                                                                                         \
        for (int r = 0; r < 10; r++) {                                                            \
            const VT KA = KAV[r], KB = KBV[r];                                                    \
            for (int u = 0; u < U; u++) {                                                         \
                VT p0 = MUL(a[u], m0), p1 = MUL(c[u], m1);                                        \
                VT na = XOR(XOR(SRL(p1, 32), b[u]), KA);                                          \
                VT nc = XOR(XOR(SRL(p0, 32), d[u]), KB);                                          \
                b[u] = p1;                                                                        \
                d[u] = p0;                                                                        \
                a[u] = na;                                                                        \
                c[u] = nc;                                                                        \
            }                                                                                     \
        }                                                                                         \
        for (int u = 0; u < U; u++) {                                                             \
            STORE32(o0 + l + u * W, a[u]);                                                        \
            STORE32(o1 + l + u * W, b[u]);                                                        \
            STORE32(o2 + l + u * W, c[u]);                                                        \
            O3S(l + u * W, d[u]);                                                                 \
        }                                                                                         \
    }

/* O3P: the parameter of the fourth output (or nothing), O3S(l, v): its
 * store, TAIL: the portable call for the last lanes (fewer than W). */
#define VMR_PHILOX_SIMD(NAME, TGT, VT, W, UN, LOAD, SET1, MUL, SRL, XOR, STORE32, O3P, O3S, TAIL)    \
    VMR_KERNEL_ALIGN __attribute__((target(TGT))) static void NAME(int n, uint32_t i0, uint32_t c1, uint32_t c2,     \
                                                  uint32_t c3, uint32_t k0, uint32_t k1,          \
                                                  uint32_t *restrict o0, uint32_t *restrict o1,   \
                                                  uint32_t *restrict o2 O3P)                      \
    {                                                                                             \
        const VT m0 = SET1((long long)PHILOX_M4x32_0), m1 = SET1((long long)PHILOX_M4x32_1);      \
        VT KAV[10], KBV[10]; /* the round keys */                                                 \
        for (int r = 0; r < 10; r++) {                                                            \
            KAV[r] = SET1((long long)(uint32_t)(k0 + (uint32_t)r * PHILOX_W32_0));                \
            KBV[r] = SET1((long long)(uint32_t)(k1 + (uint32_t)r * PHILOX_W32_1));                \
        }                                                                                         \
        int l = 0;                                                                                \
        VMR_PHILOX_LOOP(UN, VT, W, LOAD, SET1, MUL, SRL, XOR, STORE32, O3S)                        \
        VMR_PHILOX_LOOP(1, VT, W, LOAD, SET1, MUL, SRL, XOR, STORE32, O3S)                         \
        if (l < n)                                                                                \
            TAIL;                                                                                 \
    }

/* narrow 64-bit lanes holding 32-bit words and store them */
#define VMR_STORE32_512(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), _mm512_cvtepi64_epi32(v))
#define VMR_STORE32_256(p, v)                                                                      \
    _mm_storeu_si128((__m128i *)(void *)(p),                                                       \
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(                           \
                         (v), _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7))))

#define VMR_COMMA ,
#define VMR_NO_O3S(l, v)
#define VMR_O3S_512(l, v) VMR_STORE32_512(o3 + (l), v)
#define VMR_O3S_256(l, v) VMR_STORE32_256(o3 + (l), v)
#define VMR_TAIL3 philox_block(n - l, i0 + (uint32_t)l, c1, c2, c3, k0, k1, o0 + l, o1 + l, o2 + l)
#define VMR_TAIL4 philox_block4(n - l, i0 + (uint32_t)l, c1, c2, c3, k0, k1, o0 + l, o1 + l, o2 + l, o3 + l)
VMR_PHILOX_SIMD(philox_block_avx512, "avx512f", __m512i, 8, 4, _mm512_loadu_si512, _mm512_set1_epi64,
                _mm512_mul_epu32, _mm512_srli_epi64, _mm512_xor_si512, VMR_STORE32_512,
                , VMR_NO_O3S, VMR_TAIL3)
VMR_PHILOX_SIMD(philox_block_avx2, "avx2", __m256i, 4, 2, _mm256_loadu_si256, _mm256_set1_epi64x,
                _mm256_mul_epu32, _mm256_srli_epi64, _mm256_xor_si256, VMR_STORE32_256,
                , VMR_NO_O3S, VMR_TAIL3)
VMR_PHILOX_SIMD(philox_block4_avx512, "avx512f", __m512i, 8, 4, _mm512_loadu_si512, _mm512_set1_epi64,
                _mm512_mul_epu32, _mm512_srli_epi64, _mm512_xor_si512, VMR_STORE32_512,
                VMR_COMMA uint32_t *restrict o3, VMR_O3S_512, VMR_TAIL4)
VMR_PHILOX_SIMD(philox_block4_avx2, "avx2", __m256i, 4, 2, _mm256_loadu_si256, _mm256_set1_epi64x,
                _mm256_mul_epu32, _mm256_srli_epi64, _mm256_xor_si256, VMR_STORE32_256,
                VMR_COMMA uint32_t *restrict o3, VMR_O3S_256, VMR_TAIL4)
#endif

/* Box-Muller on a block: (r0, r1) give u in (0, 1] with 52 random bits,
 * r2 gives the angle (2 bits of quadrant, 30 bits inside it). */
static inline void gauss_block(int n, const uint32_t *restrict r0, const uint32_t *restrict r1,
                               const uint32_t *restrict r2, double *restrict gx, double *restrict gy)
{
    const double hpi = 1.5707963267948966192;
    for (int l = 0; l < n; l++) {
        uint64_t mbits = 0x3ff0000000000000ULL | ((uint64_t)r0[l] << 20) | (r1[l] >> 12);
        double d;
        memcpy(&d, &mbits, sizeof d);
        double u = 2.0 - d; /* (0, 1] */
        double rad = sqrt(-2.0 * vmr_fast_log(u));
        uint32_t q = r2[l] >> 30;
        uint64_t fb = 0x3ff0000000000000ULL | ((uint64_t)(r2[l] & 0x3fffffffu) << 22);
        double f;
        memcpy(&f, &fb, sizeof f);
        double th = (f - 1.5) * hpi; /* [-pi/4, pi/4) */
        double sn, cs;
        vmr_sincos_octant(th, &sn, &cs);
        /* rotate (cos, sin) of th by q quarter turns */
        uint64_t odd = (uint64_t)0 - (uint64_t)(q & 1u);
        double cq = vmr_blend(odd, sn, cs), sq = vmr_blend(odd, cs, sn);
        /* cos changes sign in quadrants 1 and 2, sin in 2 and 3 */
        uint64_t negc = (uint64_t)(((q + 1u) >> 1) & 1u) << 63, negs = (uint64_t)(q >> 1) << 63;
        gx[l] = rad * vmr_double_of(vmr_bits_of(cq) ^ negc);
        gy[l] = rad * vmr_double_of(vmr_bits_of(sq) ^ negs);
    }
}

#define VMR_GAUSS_BODY(PHILOX)                                                                     \
    uint32_t r0[VMR_RNG_BLOCK], r1[VMR_RNG_BLOCK], r2[VMR_RNG_BLOCK];                              \
    for (int i0 = lo; i0 < n; i0 += VMR_RNG_BLOCK) {                                              \
        int nb = n - i0 < VMR_RNG_BLOCK ? n - i0 : VMR_RNG_BLOCK;                                 \
        PHILOX(nb, (uint32_t)i0, (uint32_t)step, (uint32_t)(step >> 32), stream, (uint32_t)seed,  \
               (uint32_t)(seed >> 32), r0, r1, r2);                                               \
        gauss_block(nb, r0, r1, r2, gx + (i0 - lo), gy + (i0 - lo));                              \
    }

static void gauss_pairs_generic(uint64_t seed, uint32_t stream, uint64_t step, int lo, int n, double *gx,
                                double *gy)
{
    VMR_GAUSS_BODY(philox_block)
}

#ifdef VMR_HAVE_SIMD
VMR_KERNEL_ALIGN __attribute__((target("avx512f"))) static void gauss_pairs_avx512(uint64_t seed, uint32_t stream,
                                                                   uint64_t step, int lo, int n,
                                                                   double *gx, double *gy)
{
    VMR_GAUSS_BODY(philox_block_avx512)
}

VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static void gauss_pairs_avx2(uint64_t seed, uint32_t stream, uint64_t step,
                                                              int lo, int n, double *gx, double *gy)
{
    VMR_GAUSS_BODY(philox_block_avx2)
}
#endif

typedef void (*gauss_fn)(uint64_t, uint32_t, uint64_t, int, int, double *, double *);

/* A generator's clones by SIMD level (VMR_SIMD_GENERIC, _AVX2, _AVX512;
 * NULL where not compiled). */
#ifdef VMR_HAVE_SIMD
#define VMR_CLONES(G, A2, A512) {G, A2, A512}
#else
#define VMR_CLONES(G, A2, A512) {G, NULL, NULL}
#endif

/* The clone of the CPU's SIMD level (cpu.c); every clone gives the same bits. */
static gauss_fn pick_clone(const gauss_fn clones[3])
{
    int lv = vmr_cpu_simd_level();
    return lv >= 0 && lv <= 2 && clones[lv] ? clones[lv] : clones[0];
}

/* Clone `variant` (0 generic, 1 avx2, 2 avx512f) on vertices [0, n), for the
 * tests that all give the same bits; -1 when the CPU or the build lacks it. */
static int run_clone(const gauss_fn clones[3], int variant, uint64_t seed, uint32_t stream, uint64_t step, int n,
                     double *gx, double *gy)
{
    if (variant < 0 || variant > 2 || !clones[variant])
        return -1;
#ifdef VMR_HAVE_SIMD
    __builtin_cpu_init();
    if ((variant == 1 && !__builtin_cpu_supports("avx2")) || (variant == 2 && !__builtin_cpu_supports("avx512f")))
        return -1;
#endif
    clones[variant](seed, stream, step, 0, n, gx, gy);
    return 0;
}

static const gauss_fn v1_clones[3] = VMR_CLONES(gauss_pairs_generic, gauss_pairs_avx2, gauss_pairs_avx512);
static gauss_fn pick_gauss(void) { return pick_clone(v1_clones); }

/* Fill gx, gy with n pairs of independent unit Gaussians for (step, stream). */
void vmr_rng_gauss_pairs(uint64_t seed, uint32_t stream, uint64_t step, int n, double *gx, double *gy)
{
    vmr_rng_gauss_pairs_range(1, seed, stream, step, 0, n, gx, gy);
}

/* The same numbers for vertices [lo, hi) only, vertex i in gx[i - lo], gy[i - lo]
 * (so a block of a large tissue fills a small buffer); lo a
 * multiple of VMR_RNG_GAUSS_ALIGN, so that the threads of one step
 * (src/parallel.h) draw their own ranges: the union of the ranges is
 * bitwise vmr_rng_gauss_pairs_v(version, ...) of all. */
static gauss_fn pick_gauss2(void);
void vmr_rng_gauss_pairs_range(int version, uint64_t seed, uint32_t stream, uint64_t step, int lo, int hi,
                               double *gx, double *gy)
{
    static _Atomic(gauss_fn) fn1, fn2;
    gauss_fn f = version == 2 ? fn2 : fn1;
    if (!f) {
        f = version == 2 ? pick_gauss2() : pick_gauss();
        if (version == 2)
            fn2 = f;
        else
            fn1 = f;
    }
    f(seed, stream, step, lo, hi, gx, gy);
}

/* Gaussians from a given variant (0 generic, 1 avx2, 2 avx512f), for the
 * test that all variants give the same bits; -1 when the CPU lacks it. */
int vmr_rng_gauss_pairs_variant(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n,
                                double *gx, double *gy)
{
    return run_clone(v1_clones, variant, seed, stream, step, n, gx, gy);
}

/* ---- noise version 2 (docs/physics.md "Thermal noise") ----
 *
 * One Philox call per two vertices, all four words used, and the Box-Muller
 * transform in binary32 lanes (8 per AVX2 register, 16 per AVX-512 one).
 * Vertex i lies in block b = i / 64 at lane l = i % 64; the call with
 * counter (32 b + l % 32, step, stream) gives words (w0, w1) to lane l < 32
 * and (w2, w3) to lane l + 32. A vertex's numbers depend on (seed, stream,
 * step, i) only, not on the number of vertices. The first word gives the
 * radius: k = w >> 1 (31 bits), u = (k + 1/2) 2^-31 in [2^-32, 1], so
 * sqrt(-2 ln u) <= sqrt(64 ln 2) = 6.660; the second the angle: 2 bits of
 * quadrant, 23 bits inside it. */
#define VMR_NOISE2_BLOCK 64
#define VMR_NOISE2_HALF (VMR_NOISE2_BLOCK / 2)

static inline uint32_t fbits(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

static inline float fof(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* -2 ln(v 2^-31) for v in [1/2, 2^31] in binary32: v 2^-31 = m 2^e with m
 * in [sqrt(1/2), sqrt(2)) (the exponent and mantissa split by one integer
 * subtraction of the bits of sqrt(1/2), 2^-31 folded into it), ln m =
 * 2 atanh(s), s = (m - 1)/(m + 1), |s| < 0.1716, series to s^9 (truncation
 * below 2e-9 relative); the factor -2 is folded into the coefficients
 * (powers of two: exact). */
static inline float vmr_m2logf_2m31(float v)
{
    int32_t k = (int32_t)(fbits(v) - (0x3f3504f3u + (31u << 23)));
    float e = (float)(k >> 23);
    float m = fof(((uint32_t)k & 0x007fffffu) + 0x3f3504f3u);
    float s = (m - 1.0f) / (m + 1.0f), z = s * s;
    float q = -4.0f / 9.0f;
    q = q * z - 4.0f / 7.0f;
    q = q * z - 4.0f / 5.0f;
    q = q * z - 4.0f / 3.0f;
    q = q * z - 4.0f;
    return e * -1.38629436f + s * q;
}

float vmr_rng_logf(float u) { return -0.5f * vmr_m2logf_2m31(u * 0x1p31f); }

/* n lanes of radius words R and angle words A to n Gaussian pairs.
 * R: v = (R >> 1) + 1/2, u = v 2^-31 in [2^-32, 1], radius sqrt(-2 ln u).
 * A: bit 31 the sign of x, bit 30 a swap of x and y, bits 29..7 the angle
 * th in (-pi/4, pi/4) on a grid symmetric about 0; (cos th, sin th) with
 * the sign and the swap covers the circle uniformly (docs/physics.md). */
static inline void gauss2_block(int n, const uint32_t *restrict R, const uint32_t *restrict A,
                                double *restrict gx, double *restrict gy)
{
    const float hpi = 1.57079632679489662f;
    for (int l = 0; l < n; l++) {
        float v = (float)(int32_t)(R[l] >> 1) + 0.5f;
        float rad = __builtin_sqrtf(vmr_m2logf_2m31(v));
        uint32_t w = A[l];
        float th = ((fof(0x3f800000u | ((w & 0x3fffffffu) >> 7)) - 1.5f) + 0x1p-24f) * hpi;
        /* sin and cos of th by their Taylor polynomials to th^9 and th^10
         * (truncation below 1e-9 and 1.2e-10) */
        float t2 = th * th;
        float sn = 1.0f / 362880.0f;
        sn = sn * t2 - 1.0f / 5040.0f;
        sn = sn * t2 + 1.0f / 120.0f;
        sn = sn * t2 - 1.0f / 6.0f;
        sn = th + th * t2 * sn;
        float cs = -1.0f / 3628800.0f;
        cs = cs * t2 + 1.0f / 40320.0f;
        cs = cs * t2 - 1.0f / 720.0f;
        cs = cs * t2 + 1.0f / 24.0f;
        cs = cs * t2 - 0.5f;
        cs = 1.0f + t2 * cs;
        uint32_t x0 = fbits(cs) ^ (w & 0x80000000u), y0 = fbits(sn);
        uint32_t sw = (uint32_t)((int32_t)(w << 1) >> 31);
        gx[l] = (double)(rad * fof((y0 & sw) | (x0 & ~sw)));
        gy[l] = (double)(rad * fof((x0 & sw) | (y0 & ~sw)));
    }
}

/* Blocks of 64 vertices: 32 Philox calls (words 0, 2 -> R, 1, 3 -> A), then
 * the transform; the last block computes the calls its vertices need. */
#define VMR_GAUSS2_BODY(PHILOX4)                                                                   \
    uint32_t R[VMR_NOISE2_BLOCK], A[VMR_NOISE2_BLOCK];                                              \
    for (int i0 = lo; i0 < n; i0 += VMR_NOISE2_BLOCK) {                                           \
        int nb = n - i0 < VMR_NOISE2_BLOCK ? n - i0 : VMR_NOISE2_BLOCK;                            \
        int nc = nb < VMR_NOISE2_HALF ? nb : VMR_NOISE2_HALF;                                      \
        PHILOX4(nc, (uint32_t)(i0 / 2), (uint32_t)step, (uint32_t)(step >> 32), stream, (uint32_t)seed, \
                (uint32_t)(seed >> 32), R, A, R + VMR_NOISE2_HALF, A + VMR_NOISE2_HALF);          \
        if (nb == VMR_NOISE2_BLOCK) {                                                             \
            gauss2_block(VMR_NOISE2_BLOCK, R, A, gx + (i0 - lo), gy + (i0 - lo));                     \
        } else {                                                                                  \
            gauss2_block(nc, R, A, gx + (i0 - lo), gy + (i0 - lo));                                   \
            if (nb > VMR_NOISE2_HALF)                                                             \
                gauss2_block(nb - VMR_NOISE2_HALF, R + VMR_NOISE2_HALF, A + VMR_NOISE2_HALF,       \
                             gx + (i0 - lo) + VMR_NOISE2_HALF, gy + (i0 - lo) + VMR_NOISE2_HALF);   \
        }                                                                                         \
    }

static void gauss2_generic(uint64_t seed, uint32_t stream, uint64_t step, int lo, int n, double *gx,
                           double *gy)
{
    VMR_GAUSS2_BODY(philox_block4)
}

#ifdef VMR_HAVE_SIMD
VMR_KERNEL_ALIGN __attribute__((target("avx512f"))) static void gauss2_avx512(uint64_t seed, uint32_t stream, uint64_t step,
                                                              int lo, int n, double *gx, double *gy)
{
    VMR_GAUSS2_BODY(philox_block4_avx512)
}

VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static void gauss2_avx2(uint64_t seed, uint32_t stream, uint64_t step, int lo,
                                                         int n, double *gx, double *gy)
{
    VMR_GAUSS2_BODY(philox_block4_avx2)
}
#endif

static const gauss_fn v2_clones[3] = VMR_CLONES(gauss2_generic, gauss2_avx2, gauss2_avx512);
static gauss_fn pick_gauss2(void) { return pick_clone(v2_clones); }

/* Gaussian pairs of noise version `version` (1 or 2; docs/physics.md). */
void vmr_rng_gauss_pairs_v(int version, uint64_t seed, uint32_t stream, uint64_t step, int n, double *gx,
                           double *gy)
{
    vmr_rng_gauss_pairs_range(version, seed, stream, step, 0, n, gx, gy);
}

/* Version 2 from a given variant (0 generic, 1 avx2, 2 avx512f); -1 when
 * the CPU lacks it. */
int vmr_rng_gauss2_variant(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n, double *gx,
                           double *gy)
{
    return run_clone(v2_clones, variant, seed, stream, step, n, gx, gy);
}

/* One vertex's version-2 pair computed alone from Random123's philox4x32()
 * and the scalar transform: the reference of the block layout. */
void vmr_rng_gauss2_one(uint64_t seed, uint32_t stream, uint64_t step, uint32_t i, double *gx, double *gy)
{
    uint32_t b = i / VMR_NOISE2_BLOCK, l = i % VMR_NOISE2_BLOCK;
    philox4x32_ctr_t r = vmr_philox(seed, b * VMR_NOISE2_HALF + l % VMR_NOISE2_HALF, step, stream);
    uint32_t w0 = r.v[l < VMR_NOISE2_HALF ? 0 : 2], w1 = r.v[l < VMR_NOISE2_HALF ? 1 : 3];
    gauss2_block(1, &w0, &w1, gx, gy);
}

/* Reference for the tests: the same words from Random123's philox4x32(). */
void vmr_rng_words(uint64_t seed, uint32_t stream, uint64_t step, uint32_t i, uint32_t out[4])
{
    philox4x32_ctr_t r = vmr_philox(seed, i, step, stream);
    memcpy(out, r.v, 4 * sizeof(uint32_t));
}

/* Batched words from a given variant (0 generic, 1 avx2, 2 avx512f), to be
 * compared with vmr_rng_words; returns -1 when the CPU lacks the variant. */
int vmr_rng_words_batch(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n, uint32_t *w0,
                        uint32_t *w1, uint32_t *w2)
{
    uint32_t c1 = (uint32_t)step, c2 = (uint32_t)(step >> 32), k0 = (uint32_t)seed, k1 = (uint32_t)(seed >> 32);
    if (variant == 0) {
        philox_block(n, 0, c1, c2, stream, k0, k1, w0, w1, w2);
        return 0;
    }
#ifdef VMR_HAVE_SIMD
    __builtin_cpu_init();
    if (variant == 1 && __builtin_cpu_supports("avx2")) {
        philox_block_avx2(n, 0, c1, c2, stream, k0, k1, w0, w1, w2);
        return 0;
    }
    if (variant == 2 && __builtin_cpu_supports("avx512f")) {
        philox_block_avx512(n, 0, c1, c2, stream, k0, k1, w0, w1, w2);
        return 0;
    }
#endif
    return -1;
}
