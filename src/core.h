/* The simulation object and the hot-path data layout (internal).
 *
 * Topology is stored as edges plus per-cell half-edge lists. An edge e joins
 * vertices ea[e] -> eb[e]; its true vector is
 *   (x[eb]-x[ea] + esx*Lx + esy*off,  y[eb]-y[ea] + esy*Ly)
 * where (esx, esy) count the periodic images crossed and off is the
 * Lees-Edwards offset. Integer image counts make every edge vector exact
 * without a minimum-image search in the hot loop. A cell lists its sides
 * counter-clockwise as half-edge codes h = 2e (traversed ea->eb, the cell is
 * ecl[e], on the left) or 2e+1 (traversed eb->ea, the cell is ecr[e]).
 */
#ifndef VMRHEO_CORE_H
#define VMRHEO_CORE_H

#include <string.h>
#include "vmrheo/sim.h"
#include "vmrheo/force.h"
#include "internal.h"

#define VMR_MS VMR_MAX_SIDES
/* Vertices per flag of the move's wrap record: the noise's alignment, so
 * that each group lies in one range of the threaded step. */
#define VMR_WRAP_GROUP 64
/* Sides of a cell in the compact copy of its side list (kse, kss). */
#define VMR_CELL_SLOTS 8
/* The compact lists hold the cells in groups of VMR_CELL_LANES side by
 * side: slot k of cell c at vmr_cell_slot(c, k), so that slot k of a
 * group's cells is one vector of the 4-lane cell loop (src/geometry.c); the
 * lists are allocated for nc rounded up to whole groups. */
#define VMR_CELL_LANES 4
static inline int vmr_cell_slot(int c, int k)
{
    return (c / VMR_CELL_LANES) * (VMR_CELL_LANES * VMR_CELL_SLOTS) + k * VMR_CELL_LANES + c % VMR_CELL_LANES;
}
#define VMR_CELL_GROUPED(nc) (((nc) + VMR_CELL_LANES - 1) / VMR_CELL_LANES * VMR_CELL_LANES * VMR_CELL_SLOTS)
/* Most box lengths a coordinate or the shear offset may lie from the box: the
 * wrap converts multiples of the box to int, so beyond this a value is left
 * as it is for the invariant check to report. */
#define VMR_BOX_MAX_IMAGES 1e9
/* Largest periodic image count an edge may hold: the box arithmetic adds to
 * them in 64 bits and refuses a result beyond this, so no int overflows. */
#define VMR_BOX_MAX_COUNT 1000000000L
/* Largest strain per step |gdot| dt: refused in the parameters (rate
 * control), a blow-up during a run (stress control). */
#define VMR_MAX_STEP_STRAIN 1.0

typedef struct vmr_mesh {
    int nv, ne, nc;
    double Lx, Ly, off;          /* box and Lees-Edwards offset in [0, Lx) */
    double *x, *y;               /* vertex positions, inside the box */
    double *fx, *fy;             /* forces from the last force evaluation */
    int *ea, *eb, *esx, *esy;    /* edge endpoints and image counts */
    int *ecl, *ecr;              /* cell left / right of ea -> eb */
    int *ve;                     /* 3 incident edges per vertex */
    int *vh;                     /* 3 outgoing half-edges per vertex, counter-clockwise */
    int *vc;                     /* vc[3v+k]: the cell between vh[3v+k] and vh[3v+k+1] */
    int *cn;                     /* number of sides per cell */
    int *che;                    /* VMR_MS half-edge codes per cell */
    /* che and vh decoded into edge index and sign (+1 or -1), so the hot
     * loops multiply instead of unpacking codes; derived, kept in step by
     * vmr_mesh_order_vertex and vmr_mesh_cell_sides, checked by vmr_mesh_check */
    int *cse, *vhe;
    double *css, *vhs;
    /* the first VMR_CELL_SLOTS sides of each cell decoded again, without the
     * padding to VMR_MS (kept with cse, css by vmr_mesh_cell_sides), in
     * groups of VMR_CELL_LANES cells (vmr_cell_slot), empty slots edge 0 and
     * sign 0: the geometry loop reads these, a cell with more sides the padded lists.
     * A large tissue's padded lists do not fit in the caches, and their
     * empty slots cost memory traffic (docs/performance.md) */
    int *kse;
    double *kss;
    int *species;                /* species of each cell */
    double *A0, *P0;             /* per-cell targets */
    /* scratch filled by the geometry pass */
    double *ex, *ey, *el, *eil;
    double *area, *perim, *aA, *aP;
} vmr_mesh;

struct vmr_sim;

/* An integrator moves the vertices from the forces in m.fx/fy. */
typedef struct vmr_integrator {
    const char *name;
    int (*step)(struct vmr_sim *s);
} vmr_integrator;

/* The state of the active models (src/active.c, docs/physics.md "Active
 * tissues"), allocated only when active.model is not none. */
typedef struct vmr_active {
    int model;                    /* the model the arrays below belong to (VMR_ACTIVE_*) */
    double *theta;                /* ABP: polarity angle of each cell (state, saved) */
    double *ex, *ey;              /* AOUP: active force eta of each vertex at the step's start (state, saved) */
    double *nx, *ny;              /* ABP scratch: cos, sin theta of each cell */
    /* AOUP: the draws of step cache_step (-1: none) and the force they give over it */
    double *g1x, *g1y, *fx, *fy;
    long cache_step;
    /* the memory behind theta and ex, ey (vmr_sim_polarity,
     * vmr_sim_active_eta: public views, the Python extension's zero-copy
     * polarity), kept when the model changes so that a view taken before
     * stays readable; freed with the simulation (vmr_active_free) */
    double *theta_buf, *eta_buf;
} vmr_active;

struct vmr_sim {
    vmr_params p;
    vmr_mesh m;
    long step;
    double time, strain, gdot;
    long t1_count;
    long t1_refused;                    /* T1 attempts refused (an edge below the threshold whose flip
                                         * would leave a cell with < 3 or > VMR_MAX_SIDES sides) */
    uint32_t noise_stream;              /* Philox stream of the thermal noise */
    double vir_p;                       /* sum_c aA_c A_c (on demand) */
    double vir_t[3];                    /* sum_e T_e l l / |l| : xx, xy, yy (on demand) */
    int needs_wrap;                     /* a vertex left the box in the last move */
    /* which groups of VMR_WRAP_GROUP vertices had a vertex leave the box in
     * the last move, so that the wrap scans only those (read within the step) */
    unsigned char *wrap_group;
    double sum_area;
    int geom_fresh;                     /* scratch geometry matches the positions */
    int short_edge;                     /* the last full geometry pass saw an edge below the T1 threshold */
    const vmr_integrator *integrator;
    const vmr_force_term *terms[VMR_MAX_FORCE_TERMS]; /* active terms, summed in this order */
    int nterms;
    double *gx, *gy;                    /* noise of the ABP polarities, one per cell (the thermal noise lives on the move's stack) */
    int (*stop_fn)(void *user);         /* polled by vmr_sim_run and FIRE: nonzero stops them */
    void *stop_user;
    int prep_status;                    /* VMR_PREP_*: how the last minimisation ended */
    long min_iter;                      /* the running minimisation's iteration and its last */
    double min_fmax;                    /* max |F| (for progress reports; NaN before the first) */
    vmr_active act;                     /* active models (src/active.c) */
    int passive_only;                   /* forces stage skips the active term (the minimiser) */
    int forces_assign;                  /* the first term writes fx, fy (not zeroed) instead of adding */
    /* threads of the step (src/parallel.h; <= 1: serial), a run-time choice that
     * never changes the results: not a parameter, not saved */
    int threads;
    int pool_failed;                    /* the workers could not be started: run the parts serially */
    struct vmr_pool *pool;              /* started at the first parallel loop, NULL before */
    /* the step's choice between the threads and one thread (src/parallel.c,
     * vmr_par_tune_*): 1 while one thread measured faster; the probe's clock */
    int par_off;
    long tune_n;
    double tune_sum[2], tune_t0;
};

/* mesh.c */
VMR_INTERNAL int vmr_mesh_alloc(vmr_mesh *m, int nv, int ne, int nc);
VMR_INTERNAL void vmr_mesh_release(vmr_mesh *m);
VMR_INTERNAL int vmr_mesh_copy(vmr_mesh *dst, const vmr_mesh *src);
VMR_INTERNAL int vmr_mesh_check(const vmr_mesh *m);
VMR_INTERNAL int vmr_mesh_check_links(const vmr_mesh *m);
VMR_INTERNAL void vmr_mesh_set_targets(vmr_mesh *m, const vmr_params *p);
VMR_INTERNAL int vmr_mesh_order_vertex(vmr_mesh *m, int v);
VMR_INTERNAL void vmr_mesh_cell_sides(vmr_mesh *m, int c);
VMR_INTERNAL int vmr_mesh_order_all(vmr_mesh *m);
VMR_INTERNAL int vmr_mesh_renumber(vmr_mesh *m);
/* the same, and vmap[old] = new vertex number (vmap of nv ints, or NULL);
 * the cells keep their numbers; the decoded records are left to
 * vmr_mesh_order_all */
VMR_INTERNAL int vmr_mesh_renumber_map(vmr_mesh *m, int *vmap);

static inline int vmr_he_start(const vmr_mesh *m, int h)
{
    return (h & 1) ? m->eb[h >> 1] : m->ea[h >> 1];
}
static inline int vmr_he_end(const vmr_mesh *m, int h)
{
    return (h & 1) ? m->ea[h >> 1] : m->eb[h >> 1];
}

/* box.c (the edge vector itself is vmr_box_edge_vector, below) */
/* The int image counts never overflow: every change is summed in 64 bits
 * and refused (-1, nothing changed) beyond VMR_BOX_MAX_COUNT; wrap_all
 * returns 1 + the first vertex it could not wrap, or 0. */
VMR_INTERNAL int vmr_box_set_shift(vmr_mesh *m, int e, double dx, double dy);
VMR_INTERNAL int vmr_box_move_image(vmr_mesh *m, int v, int ix, int iy);
VMR_INTERNAL int vmr_box_wrap_vertex(vmr_mesh *m, int v);
VMR_INTERNAL int vmr_box_wrap_all(vmr_mesh *m);
/* vertices [lo, hi) only, in order; returns 1 + the first it could not wrap, or 0 */
VMR_INTERNAL int vmr_box_wrap_range(vmr_mesh *m, int lo, int hi);
VMR_INTERNAL int vmr_box_add_offset(vmr_mesh *m, double doff);

/* geometry.c: the geometry pass */
VMR_INTERNAL void vmr_energy_geometry(struct vmr_sim *s);
VMR_INTERNAL void vmr_energy_geometry_local(struct vmr_sim *s, const int *edges, int ne, const int *cells, int nc);
/* the vectors and lengths of the given edges only (the T1 sweep, after each flip) */
VMR_INTERNAL void vmr_energy_geometry_edges(struct vmr_sim *s, const int *edges, int ne);

/* forces.c: the force-term registry (the built-in terms are in
 * force_NAME.c), the active list and the sums over it */
VMR_INTERNAL void vmr_sim_compute_forces(struct vmr_sim *s);
VMR_INTERNAL void vmr_sim_virial(struct vmr_sim *s, int shear_only);
VMR_INTERNAL double vmr_sim_terms_energy(struct vmr_sim *s);
/* the default list: every registered term whose enabled hook says so */
VMR_INTERNAL void vmr_force_default_terms(struct vmr_sim *s);
/* after new parameters: terms with an enabled hook follow it, the others stay */
VMR_INTERNAL void vmr_force_update_terms(struct vmr_sim *s);
/* every registered term's parameter check */
VMR_INTERNAL int vmr_force_params_check(const vmr_params *p);

/* cpu.c: SIMD level of the hot kernels (VMR_SIMD may lower it). */
enum { VMR_SIMD_GENERIC = 0, VMR_SIMD_AVX2 = 1, VMR_SIMD_AVX512 = 2 };
VMR_INTERNAL int vmr_cpu_simd_level(void);
VMR_INTERNAL const char *vmr_cpu_simd_name(int level);

#if defined(__GNUC__) && defined(__x86_64__) && !defined(VMR_NO_SIMD)
#define VMR_HAVE_SIMD 1
/* A kernel NAME##_body (VMR_ALWAYS_INLINE) compiled at each SIMD level, and
 * NAME calling the one this CPU runs. Loops over contiguous arrays
 * vectorise; gather loops stay scalar but gain from the VEX encoding (the
 * edge vectors, the cells and the vertex forces have their own 4-lane
 * kernels at AVX2 and above, src/geometry.c, src/force_area_perimeter.c). The
 * body must use only + - * / sqrt and no reordered sums, so that every
 * level gives the same bits (tests/cli_simd.sh). */
/* Each kernel starts on a 64-byte boundary, so that where its loops fall
 * against the front end's fetch blocks depends on its own code only: the
 * cell loop ran 25 % slower (5 % of the step) when unrelated code elsewhere
 * shifted it (docs/performance.md, "Kernels aligned"). */
#define VMR_KERNEL_ALIGN __attribute__((aligned(64)))
#define VMR_SIMD_KERNEL(RET, NAME, PARAMS, ARGS)                                              \
    VMR_KERNEL_ALIGN static RET NAME##_generic PARAMS { return NAME##_body ARGS; }            \
    VMR_KERNEL_ALIGN __attribute__((target("avx2"))) static RET NAME##_avx2 PARAMS            \
    {                                                                                         \
        return NAME##_body ARGS;                                                              \
    }                                                                                         \
    VMR_KERNEL_ALIGN __attribute__((target("avx512f"))) static RET NAME##_avx512 PARAMS       \
    {                                                                                         \
        return NAME##_body ARGS;                                                              \
    }                                                                                         \
    static RET NAME PARAMS                                                                    \
    {                                                                                         \
        switch (vmr_cpu_simd_level()) {                                                       \
        case VMR_SIMD_AVX512:                                                                 \
            return NAME##_avx512 ARGS;                                                        \
        case VMR_SIMD_AVX2:                                                                   \
            return NAME##_avx2 ARGS;                                                          \
        default:                                                                              \
            return NAME##_generic ARGS;                                                       \
        }                                                                                     \
    }
#define VMR_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define VMR_KERNEL_ALIGN
#define VMR_SIMD_KERNEL(RET, NAME, PARAMS, ARGS)                                              \
    static RET NAME PARAMS { return NAME##_body ARGS; }
#define VMR_ALWAYS_INLINE static inline
#endif

/* The bits of a double and back, and mask ? a : b without a branch, bit for
 * bit: the branch-free pieces of the vectorised kernels (rng.c, active.c). */
static inline uint64_t vmr_bits_of(double d)
{
    uint64_t b;
    memcpy(&b, &d, sizeof b);
    return b;
}

static inline double vmr_double_of(uint64_t b)
{
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

static inline double vmr_blend(uint64_t mask, double a, double b)
{
    return vmr_double_of((vmr_bits_of(a) & mask) | (vmr_bits_of(b) & ~mask));
}

/* sin and cos of r, |r| <= pi/4, by their Taylor polynomials (to r^15 and
 * r^16) with + - * only: the same bits on every machine and SIMD level, and
 * vectorisable (the Box-Muller transform of rng.c, the polarities of
 * active.c; each turns the result by its quarter turns itself). */
VMR_ALWAYS_INLINE void vmr_sincos_octant(double r, double *s, double *c)
{
    double t2 = r * r;
    double sn = -1.0 / 1307674368000.0;
    sn = sn * t2 + 1.0 / 6227020800.0;
    sn = sn * t2 - 1.0 / 39916800.0;
    sn = sn * t2 + 1.0 / 362880.0;
    sn = sn * t2 - 1.0 / 5040.0;
    sn = sn * t2 + 1.0 / 120.0;
    sn = sn * t2 - 1.0 / 6.0;
    *s = r + r * t2 * sn;
    double cs = 1.0 / 20922789888000.0;
    cs = cs * t2 - 1.0 / 87178291200.0;
    cs = cs * t2 + 1.0 / 479001600.0;
    cs = cs * t2 - 1.0 / 3628800.0;
    cs = cs * t2 + 1.0 / 40320.0;
    cs = cs * t2 - 1.0 / 720.0;
    cs = cs * t2 + 1.0 / 24.0;
    cs = cs * t2 - 0.5;
    *c = 1.0 + t2 * cs;
}

/* The vector of an edge a -> b with image counts (sx, sy) across the
 * Lees-Edwards box: (x[b] - x[a] + sx Lx + sy off, y[b] - y[a] + sy Ly).
 * This is the only place the expression is written: the geometry pass, its
 * SIMD kernel, the T1 stage and every other edge vector use it, so that they
 * all give the same bits (the order of the operations is part of the
 * reproducibility contract; do not reorder). */
VMR_ALWAYS_INLINE void vmr_edge_vector_of(const double *restrict x, const double *restrict y, int a, int b, int sx,
                                          int sy, double Lx, double Ly, double off, double *dx, double *dy)
{
    double syd = (double)sy;
    *dx = x[b] - x[a] + (double)sx * Lx + syd * off;
    *dy = y[b] - y[a] + syd * Ly;
}

/* The vector of edge e of m. */
VMR_ALWAYS_INLINE void vmr_box_edge_vector(const vmr_mesh *m, int e, double *dx, double *dy)
{
    vmr_edge_vector_of(m->x, m->y, m->ea[e], m->eb[e], m->esx[e], m->esy[e], m->Lx, m->Ly, m->off, dx, dy);
}

/* rng.c */
VMR_INTERNAL void vmr_rng_gauss_pairs(uint64_t seed, uint32_t stream, uint64_t step, int n,
                                      double *gx, double *gy);
/* vertices [lo, hi) of vmr_rng_gauss_pairs into gx[0..hi-lo), lo a multiple of VMR_RNG_GAUSS_ALIGN (the step's blocks) */
#define VMR_RNG_GAUSS_ALIGN 64
VMR_INTERNAL void vmr_rng_gauss_pairs_range(int version, uint64_t seed, uint32_t stream, uint64_t step, int lo,
                                           int hi, double *gx, double *gy);
VMR_INTERNAL void vmr_rng_words(uint64_t seed, uint32_t stream, uint64_t step, uint32_t i, uint32_t out[4]);
VMR_INTERNAL int vmr_rng_words_batch(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n,
                                     uint32_t *w0, uint32_t *w1, uint32_t *w2);
VMR_INTERNAL int vmr_rng_gauss_pairs_variant(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n,
                                             double *gx, double *gy);
VMR_INTERNAL double vmr_rng_uniform(uint64_t seed, uint32_t stream, uint64_t counter);
VMR_INTERNAL double vmr_rng_log(double u);
/* noise version 2 (docs/physics.md "Thermal noise"): version 1 is
 * vmr_rng_gauss_pairs; _v picks by version, the rest are for the tests */
VMR_INTERNAL void vmr_rng_gauss_pairs_v(int version, uint64_t seed, uint32_t stream, uint64_t step, int n,
                                        double *gx, double *gy);
VMR_INTERNAL int vmr_rng_gauss2_variant(int variant, uint64_t seed, uint32_t stream, uint64_t step, int n,
                                        double *gx, double *gy);
VMR_INTERNAL void vmr_rng_gauss2_one(uint64_t seed, uint32_t stream, uint64_t step, uint32_t i, double *gx,
                                     double *gy);
VMR_INTERNAL float vmr_rng_logf(float u);
/* the public stream ids (vmrheo/stream.h) under their internal names */
enum { VMR_STREAM_NOISE = VMR_STREAM_RUN, VMR_STREAM_INIT = VMR_STREAM_TESSELLATION };

/* params.c: stiffness estimate lambda (overdamped Euler stable for
 * dt lambda / xi < 2); vmr_params_blowup_cause is in internal.h */
VMR_INTERNAL double vmr_params_stiffness(const vmr_params *p);

/* integrator.c */
VMR_INTERNAL extern const vmr_integrator vmr_integrator_euler_maruyama;
/* the registered integrator of that name, or NULL */
VMR_INTERNAL const vmr_integrator *vmr_integrator_find(const char *name);

/* shear.c */
VMR_INTERNAL int vmr_shear_advance(struct vmr_sim *s);
VMR_INTERNAL double vmr_shear_osc_strain(const struct vmr_sim *s, long step);
VMR_INTERNAL void vmr_shear_osc_set_rate(struct vmr_sim *s);
VMR_INTERNAL double vmr_shear_sigma_xy(struct vmr_sim *s, int convention);

/* t1.c: the neighbour exchange of one edge, and the one driver that sweeps
 * the edges for it, called by the step pipeline (vmr_mesh_t1_apply) and by
 * the minimiser (with a per-edge budget). */
VMR_INTERNAL int vmr_mesh_t1_flip(vmr_mesh *m, int e, double new_len, int touched_edges[5], int touched_cells[4]);
/* How an edge's length is compared with the threshold: the step pipeline
 * has always compared sqrt(l^2) < thr, the minimiser l^2 < thr^2; they
 * differ for a few l^2 just below thr^2 (t1.c, is_short), so each keeps its own. */
enum { VMR_T1_LENGTH = 0, VMR_T1_LENGTH2 = 1 };
typedef struct vmr_t1_opts {
    double threshold;  /* flip edges shorter than this */
    double new_length; /* length of the edge after its flip */
    int compare;       /* VMR_T1_LENGTH or VMR_T1_LENGTH2 */
    /* per-edge budget (NULL count: none): an edge that has flipped budget times
     * (budget > 0) is not flipped again but counted in refused_budget; count[e]
     * is incremented on each flip, and an edge reaching the budget is appended
     * to frozen[(*nfrozen)++] (frozen may be NULL) */
    int *count;
    int budget;
    int *frozen, *nfrozen;
} vmr_t1_opts;
typedef struct vmr_t1_result {
    int flips;
    long refused_topology; /* short edges whose flip the topology refused */
    long refused_budget;   /* short edges skipped for the budget */
} vmr_t1_result;
/* threshold and new length from p, the given comparison, no budget */
VMR_INTERNAL void vmr_t1_opts_init(vmr_t1_opts *o, const vmr_params *p, int compare);
/* whether edge e of m is below the threshold, in o's comparison */
VMR_INTERNAL int vmr_t1_edge_short(const vmr_mesh *m, int e, const vmr_t1_opts *o);
/* flip every short edge in edge order (r may be NULL); returns the flips */
VMR_INTERNAL int vmr_t1_sweep(struct vmr_sim *s, const vmr_t1_opts *o, vmr_t1_result *r);
/* the step's topology stage: vmr_t1_sweep by length, no budget, the counts added to s */
VMR_INTERNAL int vmr_mesh_t1_apply(struct vmr_sim *s);

/* hexagonal.c: the regular hexagonal lattice of p (tissue.initial = hexagonal) */
VMR_INTERNAL int vmr_hexagonal_create(const vmr_params *p, vmr_sim **out);
/* voronoi.c */
VMR_INTERNAL int vmr_voronoi_build(vmr_mesh *m, int n, const double *px, const double *py,
                                   double Lx, double Ly);

/* stress.c */
VMR_INTERNAL void vmr_stress_tissue(struct vmr_sim *s, int convention, double sigma[3]);

/* sim.c */
VMR_INTERNAL int vmr_sim_alloc_buffers(struct vmr_sim *s);

/* active.c: the active models. sync: allocate (and initialise from the
 * seed) or free the state to match s->p.active_model, keeping a state of
 * the same model; advance: the state-update stage of the step (polarities
 * and AOUP forces from step k to k + 1), after the integrator; copy: deep
 * copy of the arrays; release: free them. The force term is
 * vmr_force_active (registered in forces.c). */
VMR_INTERNAL int vmr_active_sync(struct vmr_sim *s);
VMR_INTERNAL void vmr_active_advance(struct vmr_sim *s);
VMR_INTERNAL int vmr_active_copy(struct vmr_sim *dst, const struct vmr_sim *src);
VMR_INTERNAL void vmr_active_release(struct vmr_sim *s);
/* vmr_active_release and the memory behind the public views: at vmr_sim_free. */
VMR_INTERNAL void vmr_active_free(struct vmr_sim *s);
/* the swim stress of active.stress = swim (xx, xy, yy), zero otherwise */
VMR_INTERNAL void vmr_active_swim_stress(struct vmr_sim *s, double sw[3]);
/* allocate the arrays of s->p.active_model without initialising them (the state file fills them) */
VMR_INTERNAL int vmr_active_alloc(struct vmr_sim *s);
/* the extra white-noise temperature the integrator adds to dynamics.T: T_a of AOUP with tau_p = 0 */
VMR_INTERNAL int vmr_active_white(const vmr_params *p);
/* after the vertices were renumbered (vmap[old] = new): the per-vertex state follows them */
VMR_INTERNAL int vmr_active_renumber(struct vmr_sim *s, const int *vmap);

#endif
