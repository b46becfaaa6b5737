/* The simulation object and the step pipeline. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "param_table.h"
#include "parallel.h"

int vmr_sim_alloc_buffers(struct vmr_sim *s)
{
    int nv = s->m.nv, nc = s->m.nc;
    s->gx = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *s->gx);
    s->gy = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *s->gy);
    s->wrap_group = calloc((size_t)nv / VMR_WRAP_GROUP + 1, 1);
    if (!s->gx || !s->gy || !s->wrap_group)
        return vmr_fail(VMR_ERR_NOMEM, "buffers for %d vertices", nv);
    s->integrator = &vmr_integrator_euler_maruyama;
    return VMR_OK;
}

static int sim_from_mesh(const vmr_params *p, vmr_sim **out)
{
    vmr_sim *s = *out;
    vmr_mesh_set_targets(&s->m, p);
    vmr_force_default_terms(s);
    int st = vmr_sim_alloc_buffers(s);
    if (!st)
        st = vmr_params_apply_names(s, 1); /* dynamics.integrator, tissue.forces */
    s->noise_stream = VMR_STREAM_NOISE;
    s->act.cache_step = -1;
    if (!st)
        st = vmr_active_sync(s); /* the active state, drawn from the seed (active.model) */
    if (st) {
        vmr_sim_free(out);
        return st;
    }
    s->gdot = p->rate;
    s->noise_stream = VMR_STREAM_NOISE;
    return VMR_OK;
}

static int create_points(const vmr_params *p, int n, const double *x, const double *y, double Lx, double Ly,
                         const int *species, vmr_sim **out)
{
    *out = NULL;
    vmr_clear_error();
    int st = vmr_params_check(p);
    if (st)
        return st;
    if (!(Lx > 0 && Ly > 0))
        return vmr_fail(VMR_ERR_INVALID, "box sides must be positive");
    vmr_sim *s = calloc(1, sizeof *s);
    if (!s)
        return vmr_fail(VMR_ERR_NOMEM, "simulation object");
    s->p = *p;
    s->p.N = n;
    st = vmr_voronoi_build(&s->m, n, x, y, Lx, Ly);
    if (st) {
        free(s);
        return st;
    }
    for (int c = 0; c < n; c++)
        s->m.species[c] = species ? species[c] : c % p->n_species;
    *out = s;
    return sim_from_mesh(&s->p, out);
}

int vmr_sim_create_from_points(const vmr_params *p, int n, const double *x, const double *y,
                               double Lx, double Ly, vmr_sim **out)
{
    return create_points(p, n, x, y, Lx, Ly, NULL, out);
}

/* Morton (Z-order) key of a point on a 2^16 x 2^16 grid over the box. */
static uint32_t morton(double x, double y, double L)
{
    uint32_t ix = (uint32_t)fmin(65535.0, fmax(0.0, x / L * 65536.0));
    uint32_t iy = (uint32_t)fmin(65535.0, fmax(0.0, y / L * 65536.0));
    uint32_t k = 0;
    for (int b = 0; b < 16; b++)
        k |= ((ix >> b) & 1u) << (2 * b) | ((iy >> b) & 1u) << (2 * b + 1);
    return k;
}

typedef struct {
    uint32_t key;
    int i;
} keyed;

static int keyed_cmp(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->i - y->i;
}

int vmr_sim_create(const vmr_params *p, vmr_sim **out)
{
    *out = NULL;
    int st = vmr_params_check(p);
    if (st)
        return st;
    if (p->initial == VMR_INITIAL_HEXAGONAL)
        return vmr_hexagonal_create(p, out);
    int n = p->N;
    double area = 0.0;
    for (int c = 0; c < n; c++)
        area += p->A0[c % p->n_species];
    double L = sqrt(area);
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return vmr_fail(VMR_ERR_NOMEM, "initial points");
    }
    keyed *order = malloc((size_t)n * sizeof *order);
    double *sx = malloc((size_t)n * sizeof *sx), *sy = malloc((size_t)n * sizeof *sy);
    int *sp = malloc((size_t)n * sizeof *sp);
    if (!order || !sx || !sy || !sp) {
        st = vmr_fail(VMR_ERR_NOMEM, "initial points");
        goto done;
    }
    for (int i = 0; i < n; i++) {
        x[i] = L * vmr_rng_uniform(p->seed, VMR_STREAM_INIT, 2 * (uint64_t)i);
        y[i] = L * vmr_rng_uniform(p->seed, VMR_STREAM_INIT, 2 * (uint64_t)i + 1);
        order[i].key = morton(x[i], y[i], L);
        order[i].i = i;
    }
    /* cells numbered along a Z-order curve for memory locality; the species
     * follow the draw index, which is independent of position */
    qsort(order, (size_t)n, sizeof *order, keyed_cmp);
    for (int c = 0; c < n; c++) {
        sx[c] = x[order[c].i];
        sy[c] = y[order[c].i];
        sp[c] = order[c].i % p->n_species;
    }
    st = create_points(p, n, sx, sy, L, L, sp, out);
done:
    free(order);
    free(sx);
    free(sy);
    free(sp);
    free(x);
    free(y);
    return st;
}

void vmr_sim_free(vmr_sim **sp)
{
    if (!sp || !*sp)
        return;
    vmr_sim *s = *sp;
    vmr_mesh_release(&s->m);
    vmr_active_free(s);
    vmr_pool_free(s->pool);
    free(s->gx);
    free(s->gy);
    free(s->wrap_group);
    free(s);
    *sp = NULL;
}

int vmr_sim_copy(const vmr_sim *src, vmr_sim **out)
{
    *out = NULL;
    vmr_sim *s = calloc(1, sizeof *s);
    if (!s)
        return vmr_fail(VMR_ERR_NOMEM, "simulation copy");
    *s = *src;
    s->gx = s->gy = NULL;
    s->wrap_group = NULL;
    s->pool = NULL; /* the copy starts its own workers (same thread count) when it needs them */
    s->pool_failed = 0;
    s->par_off = 0;
    s->tune_n = 0;
    s->stop_fn = NULL; /* a callback belongs to the caller of the original */
    s->stop_user = NULL;
    int st = vmr_mesh_copy(&s->m, &src->m);
    if (st) {
        free(s);
        return st;
    }
    *out = s;
    st = vmr_active_copy(s, src);
    if (st) {
        vmr_mesh_release(&s->m);
        free(s);
        *out = NULL;
        return st;
    }
    st = vmr_sim_alloc_buffers(s);
    s->integrator = src->integrator;
    if (st)
        vmr_sim_free(out);
    return st;
}

int vmr_sim_set_params(vmr_sim *s, const vmr_params *p)
{
    int st = vmr_params_check(p);
    if (st)
        return st;
    int N = s->p.N;
    s->p = *p;
    s->p.N = N;
    vmr_mesh_set_targets(&s->m, &s->p);
    st = vmr_params_apply_names(s, 0);
    if (st)
        return st;
    st = vmr_active_sync(s); /* a new model starts from the seed; the same model keeps its state */
    if (st)
        return st;
    if (s->p.shear_mode == VMR_SHEAR_RATE)
        s->gdot = p->rate;
    return VMR_OK;
}

const vmr_params *vmr_sim_params(const vmr_sim *s) { return &s->p; }

/* The Lees-Edwards wrap after the move: the groups of vertices where one
 * left the box, in vertex order (the vertices and the order of wrapping
 * every vertex). */
static int wrap(struct vmr_sim *s)
{
    int nv = s->m.nv, bad = 0;
    for (int g = 0; g * VMR_WRAP_GROUP < nv; g++) {
        if (!s->wrap_group[g])
            continue;
        int lo = g * VMR_WRAP_GROUP, hi = lo + VMR_WRAP_GROUP < nv ? lo + VMR_WRAP_GROUP : nv;
        int b = vmr_box_wrap_range(&s->m, lo, hi);
        if (b && !bad)
            bad = b;
    }
    return bad;
}

/* The whole step, in order: forces -> integrate -> shear clock and feedback
 * -> Lees-Edwards wrap -> geometry -> topology (T1). A blow-up (a force
 * displacement beyond a cell size or not finite, a strain per step beyond
 * VMR_MAX_STEP_STRAIN, a vertex or offset the box cannot reduce) returns
 * VMR_ERR_BLOWUP at once with the step, the quantity and the likely cause;
 * the state is then not to be used (the step is not counted). */
static int sim_step(vmr_sim *s);

int vmr_sim_step(vmr_sim *s)
{
    vmr_par_tune_begin(s); /* threads or one thread for this step: the same bits */
    int st = sim_step(s);
    vmr_par_tune_end(s);
    return st;
}

/* dynamics.renumber_every: vertices and edges in the order the cells reach
 * them (vmr_mesh_renumber_map), the per-vertex active state with them; the
 * cells, the geometry and the energy are unchanged, the scratch is
 * recomputed. Deterministic in the state, so a resumed run renumbers at the
 * same steps to the same numbers (and an already ordered mesh is left as it
 * is). */
static int sim_renumber(vmr_sim *s)
{
    int *vmap = malloc((size_t)s->m.nv * sizeof *vmap);
    if (!vmap)
        return vmr_fail(VMR_ERR_NOMEM, "renumbering %d vertices", s->m.nv);
    int st = vmr_mesh_renumber_map(&s->m, vmap);
    if (!st)
        st = vmr_mesh_order_all(&s->m);
    if (!st)
        st = vmr_active_renumber(s, vmap);
    free(vmap);
    s->geom_fresh = 0;
    return st;
}

static int sim_step(vmr_sim *s)
{
    if (s->p.renumber_every > 0 && s->step % s->p.renumber_every == 0) {
        int rs = sim_renumber(s);
        if (rs)
            return rs;
    }
    vmr_sim_compute_forces(s);
    if (s->p.shear_mode == VMR_SHEAR_OSCILLATORY) /* the rate of this step, from the step count */
        vmr_shear_osc_set_rate(s);
    int st = s->integrator->step(s);
    if (st)
        return st;
    if (s->act.model) /* the active state from step k to k + 1 (src/active.c) */
        vmr_active_advance(s);
    st = vmr_shear_advance(s);
    if (st)
        return st;
    int bad = s->needs_wrap ? wrap(s) : 0;
    if (bad) {
        char cause[512];
        vmr_params_blowup_cause(&s->p, cause, sizeof cause);
        return vmr_fail(VMR_ERR_BLOWUP,
                        "numerical blow-up at step %ld (time %g): vertex %d at (%g, %g) cannot be brought back "
                        "into the box. Likely cause: %s", s->step + 1, s->time + s->p.dt, bad - 1,
                        s->m.x[bad - 1], s->m.y[bad - 1], cause);
    }
    /* geometry of the new positions: the T1 stage reads it, and the next
     * force evaluation reuses it (updated locally after flips) */
    vmr_energy_geometry(s);
    vmr_mesh_t1_apply(s);
    s->step++;
    s->time += s->p.dt;
    return VMR_OK;
}

int vmr_sim_run(vmr_sim *s, long n)
{
    for (long i = 0; i < n; i++) {
        if (s->stop_fn && s->stop_fn(s->stop_user))
            return vmr_fail(VMR_ERR_INTERRUPTED, "stopped at step %ld of %ld", i, n);
        int st = vmr_sim_step(s);
        if (st)
            return st;
    }
    return VMR_OK;
}

double vmr_sim_energy(vmr_sim *s)
{
    vmr_sim_compute_forces(s);
    return vmr_sim_terms_energy(s);
}

void vmr_sim_forces(vmr_sim *s, double *fx, double *fy)
{
    vmr_sim_compute_forces(s);
    memcpy(fx, s->m.fx, (size_t)s->m.nv * sizeof *fx);
    memcpy(fy, s->m.fy, (size_t)s->m.nv * sizeof *fy);
}

double vmr_sim_max_force(vmr_sim *s)
{
    vmr_sim_compute_forces(s);
    double mx = 0.0;
    for (int v = 0; v < s->m.nv; v++) {
        double f2 = s->m.fx[v] * s->m.fx[v] + s->m.fy[v] * s->m.fy[v];
        if (!(f2 <= mx)) /* NaN too: a NaN force must not read as zero */
            mx = f2;
        if (isnan(mx))
            break;
    }
    return sqrt(mx);
}

double vmr_sim_passive_max_force(struct vmr_sim *s)
{
    s->passive_only = 1;
    double f = vmr_sim_max_force(s);
    s->passive_only = 0;
    return f;
}

void vmr_sim_affine_shear(vmr_sim *s, double dg)
{
    vmr_mesh *m = &s->m;
    s->geom_fresh = 0;
    for (int v = 0; v < m->nv; v++)
        m->x[v] += dg * m->y[v];
    vmr_box_add_offset(m, dg * m->Ly);
    vmr_box_wrap_all(m);
}

void vmr_sim_affine_stretch(vmr_sim *s, double ex, double ey)
{
    vmr_mesh *m = &s->m;
    s->geom_fresh = 0;
    for (int v = 0; v < m->nv; v++) {
        m->x[v] *= 1.0 + ex;
        m->y[v] *= 1.0 + ey;
    }
    m->Lx *= 1.0 + ex;
    m->Ly *= 1.0 + ey;
    m->off *= 1.0 + ex;
}

int vmr_sim_check(vmr_sim *s)
{
    int st = vmr_mesh_check(&s->m);
    if (st)
        return st;
    /* an edge longer than half the box cannot belong to a sane tissue */
    for (int e = 0; e < s->m.ne; e++) {
        double dx, dy;
        vmr_box_edge_vector(&s->m, e, &dx, &dy);
        double l = sqrt(dx * dx + dy * dy), lim = 0.5 * fmin(s->m.Lx, s->m.Ly);
        if (!(l < lim))
            return vmr_fail(VMR_ERR_NUMERIC, "edge %d (vertices %d-%d) has length %g (limit %g)", e, s->m.ea[e],
                            s->m.eb[e], l, lim);
    }
    vmr_energy_geometry(s); /* recomputed: the check must not trust the cache */
    const vmr_mesh *m = &s->m;
    for (int c = 0; c < m->nc; c++)
        if (!(m->area[c] > 0.0))
            return vmr_fail(VMR_ERR_NUMERIC, "cell %d has area %g", c, m->area[c]);
    double box = m->Lx * m->Ly;
    if (fabs(s->sum_area - box) > 1e-9 * box)
        return vmr_fail(VMR_ERR_NUMERIC, "cell areas sum to %.15g, box area is %.15g", s->sum_area, box);
    return VMR_OK;
}

/* Orientation of c relative to the line a -> b: >0 left, <0 right, 0 on it. */
static double orient(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* Segments pq and rs cross at a point inside both (touching does not count). */
static int segments_cross(const double *p, const double *q, const double *r, const double *t)
{
    double d1 = orient(p, q, r), d2 = orient(p, q, t), d3 = orient(r, t, p), d4 = orient(r, t, q);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

int vmr_sim_self_intersecting(vmr_sim *s, int *first)
{
    double px[VMR_MS + 1], py[VMR_MS + 1];
    int count = 0;
    if (first)
        *first = -1;
    for (int c = 0; c < s->m.nc; c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MS);
        int hit = 0;
        /* sides i and j, j >= i + 2, and not the last with the first: no shared vertex */
        for (int i = 0; i < n && !hit; i++)
            for (int j = i + 2; j < n && !hit; j++) {
                if (i == 0 && j == n - 1)
                    continue;
                const double a[2] = {px[i], py[i]}, b[2] = {px[(i + 1) % n], py[(i + 1) % n]};
                const double d[2] = {px[j], py[j]}, e[2] = {px[(j + 1) % n], py[(j + 1) % n]};
                hit = segments_cross(a, b, d, e);
            }
        if (hit && count++ == 0 && first)
            *first = c;
    }
    return count;
}

int vmr_sim_ncells(const vmr_sim *s) { return s->m.nc; }
int vmr_sim_nverts(const vmr_sim *s) { return s->m.nv; }
int vmr_sim_nedges(const vmr_sim *s) { return s->m.ne; }
const double *vmr_sim_x(const vmr_sim *s) { return s->m.x; }
const double *vmr_sim_y(const vmr_sim *s) { return s->m.y; }

void vmr_sim_move_vertex(vmr_sim *s, int v, double x, double y)
{
    s->m.x[v] = x;
    s->m.y[v] = y;
    s->geom_fresh = 0;
    vmr_box_wrap_vertex(&s->m, v);
}

void vmr_sim_box(const vmr_sim *s, double *Lx, double *Ly, double *offset)
{
    if (Lx)
        *Lx = s->m.Lx;
    if (Ly)
        *Ly = s->m.Ly;
    if (offset)
        *offset = s->m.off;
}

long vmr_sim_step_count(const vmr_sim *s) { return s->step; }
double vmr_sim_time(const vmr_sim *s) { return s->time; }
double vmr_sim_strain(const vmr_sim *s) { return s->strain; }
double vmr_sim_shear_rate(const vmr_sim *s) { return s->gdot; }
long vmr_sim_t1_count(const vmr_sim *s) { return s->t1_count; }
long vmr_sim_t1_refused(const vmr_sim *s) { return s->t1_refused; }
int vmr_sim_cell_species(const vmr_sim *s, int c) { return s->m.species[c]; }
double vmr_sim_cell_A0(const vmr_sim *s, int c) { return s->m.A0[c]; }
const char *vmr_sim_integrator_name(const vmr_sim *s) { return s->integrator->name; }

int vmr_sim_set_noise_stream(vmr_sim *s, uint32_t stream)
{
    if (stream == VMR_STREAM_INIT)
        return vmr_fail(VMR_ERR_INVALID, "noise stream %u is reserved for the tessellation", stream);
    if (stream & (uint32_t)VMR_STREAM_ACTIVE_MASK)
        return vmr_fail(VMR_ERR_INVALID, "noise stream %u is beyond 2^28 (the bits of the active streams)", stream);
    s->noise_stream = stream;
    s->act.cache_step = -1;
    return VMR_OK;
}

uint32_t vmr_sim_noise_stream(const vmr_sim *s) { return s->noise_stream; }

void vmr_sim_reset_clock(vmr_sim *s)
{
    s->step = 0;
    s->time = 0.0;
    s->strain = 0.0;
    s->t1_count = 0;
    s->t1_refused = 0;
    /* the rate a row at step 0 shows: under shear.mode = oscillatory that of
     * the step before it, (gamma(0) - gamma(-dt)) / dt, as every later row
     * shows the step that led to it (shear.rate is no rate of that mode); each
     * step sets its own rate, so only that row sees this */
    s->gdot = s->p.shear_mode == VMR_SHEAR_OSCILLATORY
                  ? (vmr_shear_osc_strain(s, 0) - vmr_shear_osc_strain(s, -1)) / s->p.dt
                  : s->p.rate;
    s->act.cache_step = -1;
}

/* n as a thread count: 0 is every usable CPU, at most VMR_MAX_THREADS */
static int thread_count(int n)
{
    if (n == 0)
        n = vmr_par_cpus();
    return n > VMR_MAX_THREADS ? VMR_MAX_THREADS : n;
}

int vmr_sim_set_threads(vmr_sim *s, int n)
{
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "thread count %d is negative (0: every CPU this process may use)", n);
    s->threads = thread_count(n);
    return VMR_OK;
}

int vmr_sim_threads(const vmr_sim *s) { return vmr_par_threads(s); }

int vmr_set_default_threads(int n)
{
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "thread count %d is negative (0: every CPU this process may use)", n);
    vmr_par_default_threads = thread_count(n);
    return VMR_OK;
}

int vmr_default_threads(void) { return vmr_par_default_threads; }

void vmr_sim_set_stop_callback(vmr_sim *s, int (*fn)(void *user), void *user)
{
    s->stop_fn = fn;
    s->stop_user = user;
}

int vmr_sim_cell_polygon(vmr_sim *s, int c, double *px, double *py, int max)
{
    const vmr_mesh *m = &s->m;
    const int *h = m->che + c * VMR_MS;
    int n = m->cn[c];
    double rx = m->x[vmr_he_start(m, h[0])], ry = m->y[vmr_he_start(m, h[0])];
    for (int k = 0; k < n; k++) {
        if (k < max) {
            px[k] = rx;
            py[k] = ry;
        }
        double dx, dy;
        vmr_box_edge_vector(m, h[k] >> 1, &dx, &dy);
        double sg = (h[k] & 1) ? -1.0 : 1.0;
        rx += sg * dx;
        ry += sg * dy;
    }
    return n;
}

double vmr_sim_cell_area(vmr_sim *s, int c)
{
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    return s->m.area[c];
}

double vmr_sim_cell_perimeter(vmr_sim *s, int c)
{
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    return s->m.perim[c];
}

void vmr_sim_observe(vmr_sim *s, vmr_observables *o)
{
    vmr_sim_compute_forces(s);
    double sig[3];
    vmr_stress_tissue(s, s->p.stress_convention, sig);
    o->sigma_xx = sig[0];
    o->sigma_xy = sig[1];
    o->sigma_yy = sig[2];
    o->energy = vmr_sim_terms_energy(s);
    double ps = 0.0;
    for (int c = 0; c < s->m.nc; c++)
        ps += s->m.perim[c] / sqrt(s->m.A0[c]);
    o->mean_shape_index = ps / s->m.nc;
    o->total_area = s->sum_area;
    o->mean_area = s->sum_area / s->m.nc;
}
