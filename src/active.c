/* Active tissues (docs/physics.md "Active tissues"): the force term
 * "active" and the state-update stage of its polarities and forces.
 *
 * ABP (self-propelled cells): each cell c has a polarity angle theta_c,
 * d theta_c = sqrt(2 Dr) dW - align (gdot/2) dt (optional co-rotation with
 * the imposed flow), n_c = (cos, sin) theta_c; vertex i is pushed
 * with the force xi v_i, v_i = (v0/3) sum of n_c over its three cells
 * (active.distribution = cells, cellGPU's convention) or
 * v0 sum_c w_ci n_c, w_ci = l_ci / (12 L_Ti) (length: Hertaeg et al. as
 * read from their text). The integrator then moves the vertex by
 * (F + xi v_i) dt / xi.
 *
 * AOUP (persistent active noise): each vertex has a force eta_i,
 * tau_p d eta = -eta dt + sqrt(2 xi T_a) dW per component. The step adds
 * the mean of eta over the step, drawn exactly with eta at the step's end
 * from their joint Gaussian law, so that a free vertex follows the
 * continuous process exactly at every dt and tau_p -> 0 is the thermal
 * noise of temperature T_a. tau_p = 0 itself is that thermal noise: the
 * integrator adds T_a to dynamics.T and this term adds nothing.
 *
 * The term is not conservative: no energy, no virial, no cell stress (the
 * passive stress convention of docs/physics.md). The forces are a function
 * of the state and of counter-based draws keyed by (seed, stream, step,
 * element), so they may be evaluated any number of times in a step, and a
 * resumed run draws the same numbers.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "param_table.h"

static uint32_t stream_of(const struct vmr_sim *s, uint32_t id) { return id | s->noise_stream; }


/* cos and sin of n angles with + - * only (no libm), so that every SIMD
 * level and every machine gives the same bits: th = k pi/2 + r, k the
 * nearest integer (the 1.5 2^52 trick, |th| < 2^50), r by Cody-Waite with
 * pi/2 in two parts (fdlibm's pio2_1, pio2_1t), then the Taylor polynomials
 * of Box-Muller's transform (src/rng.c) on |r| <= pi/4 (error below 1e-16)
 * and the quadrant k mod 4 from the low bits of k. Absolute error below
 * 2e-16 + 1e-21 |th| against the exact values. */
VMR_ALWAYS_INLINE int polarity_sincos_body(int n, const double *restrict th, double *restrict cs_out,
                                           double *restrict sn_out)
{
    const double two_over_pi = 6.36619772367581382433e-01, big = 6755399441055744.0; /* 1.5 2^52 */
    const double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
    for (int l = 0; l < n; l++) {
        double kb = th[l] * two_over_pi + big;
        double k = kb - big;
        uint64_t q = vmr_bits_of(kb) & 3u;
        double r = (th[l] - k * pio2_1) - k * pio2_1t;
        double sn, cs;
        vmr_sincos_octant(r, &sn, &cs);
        /* turn (cos, sin) of r by q quarter turns: cos changes sign in quadrants 1 and 2, sin in 2 and 3 */
        uint64_t odd = (uint64_t)0 - (q & 1u);
        double cq = vmr_blend(odd, sn, cs), sq = vmr_blend(odd, cs, sn);
        uint64_t negc = ((q + 1u) >> 1 & 1u) << 63, negs = (q >> 1) << 63;
        cs_out[l] = vmr_double_of(vmr_bits_of(cq) ^ negc);
        sn_out[l] = vmr_double_of(vmr_bits_of(sq) ^ negs);
    }
    return 0;
}
VMR_SIMD_KERNEL(int, polarity_sincos, (int n, const double *restrict th, double *restrict c, double *restrict s),
                (n, th, c, s))

int vmr_active_white(const vmr_params *p) { return p->active_model == VMR_ACTIVE_AOUP && p->active_tau == 0.0; }

/* The model's arrays, but not the memory behind the public views (theta,
 * ex, ey), which stays for the simulation's life: a view a caller took
 * before the model changed keeps pointing at memory it may read. */
void vmr_active_release(struct vmr_sim *s)
{
    vmr_active *a = &s->act;
    double *tb = a->theta_buf, *eb = a->eta_buf;
    free(a->nx);
    free(a->ny);
    free(a->g1x);
    free(a->g1y);
    free(a->fx);
    free(a->fy);
    memset(a, 0, sizeof *a);
    a->theta_buf = tb;
    a->eta_buf = eb;
    a->cache_step = -1;
}

void vmr_active_free(struct vmr_sim *s)
{
    vmr_active_release(s);
    free(s->act.theta_buf);
    free(s->act.eta_buf);
    s->act.theta_buf = s->act.eta_buf = NULL;
}

int vmr_active_renumber(struct vmr_sim *s, const int *vmap)
{
    vmr_active *a = &s->act;
    a->cache_step = -1; /* the cached draws belong to the old numbers: drawn again (their keys are the new ones) */
    if (a->model != VMR_ACTIVE_AOUP || !a->ex)
        return VMR_OK;
    int nv = s->m.nv;
    double *t = malloc(2 * (size_t)nv * sizeof *t);
    if (!t)
        return vmr_fail(VMR_ERR_NOMEM, "renumbering the active state of %d vertices", nv);
    for (int v = 0; v < nv; v++) {
        t[vmap[v]] = a->ex[v];
        t[nv + vmap[v]] = a->ey[v];
    }
    memcpy(a->ex, t, 2 * (size_t)nv * sizeof *t); /* ey is the second half of the same block */
    free(t);
    return VMR_OK;
}

int vmr_active_alloc(struct vmr_sim *s)
{
    vmr_active_release(s);
    vmr_active *a = &s->act;
    size_t nc = (size_t)s->m.nc, nv = (size_t)s->m.nv;
    a->model = s->p.active_model;
    int bad = 0;
    if (a->model == VMR_ACTIVE_ABP) {
        if (!a->theta_buf)
            a->theta_buf = calloc(nc, sizeof *a->theta_buf);
        else
            memset(a->theta_buf, 0, nc * sizeof *a->theta_buf);
        a->theta = a->theta_buf;
        a->nx = calloc(nc, sizeof *a->nx);
        a->ny = calloc(nc, sizeof *a->ny);
        bad = !a->theta || !a->nx || !a->ny;
    } else if (a->model == VMR_ACTIVE_AOUP) {
        if (!a->eta_buf)
            a->eta_buf = calloc(2 * nv, sizeof *a->eta_buf);
        else
            memset(a->eta_buf, 0, 2 * nv * sizeof *a->eta_buf);
        a->ex = a->eta_buf;
        a->ey = a->ex ? a->ex + nv : NULL;
        a->g1x = calloc(nv, sizeof *a->g1x);
        a->g1y = calloc(nv, sizeof *a->g1y);
        a->fx = calloc(nv, sizeof *a->fx);
        a->fy = calloc(nv, sizeof *a->fy);
        bad = !a->ex || !a->ey || !a->g1x || !a->g1y || !a->fx || !a->fy;
    }
    if (bad) {
        vmr_active_release(s);
        return vmr_fail(VMR_ERR_NOMEM, "active state of %d cells", s->m.nc);
    }
    return VMR_OK;
}

/* Initial state from (seed, VMR_STREAM_ACTIVE_INIT | noise stream, step):
 * uniform polarities in [0, 2 pi), AOUP forces from their stationary law
 * (variance xi T_a / tau_p per component; zero when tau_p = 0, where eta is
 * not used). */
static void active_init(struct vmr_sim *s)
{
    vmr_active *a = &s->act;
    uint32_t st = stream_of(s, VMR_STREAM_ACTIVE_INIT);
    if (a->model == VMR_ACTIVE_ABP) {
        for (int c = 0; c < s->m.nc; c++)
            a->theta[c] = 6.283185307179586 * vmr_rng_uniform(s->p.seed, st, ((uint64_t)s->step << 32) | (uint32_t)c);
    } else if (a->model == VMR_ACTIVE_AOUP) {
        int nv = s->m.nv;
        if (s->p.active_tau > 0.0 && s->p.active_T > 0.0) {
            vmr_rng_gauss_pairs(s->p.seed, st, (uint64_t)s->step, nv, a->ex, a->ey);
            double sd = sqrt(s->p.xi * s->p.active_T / s->p.active_tau);
            for (int v = 0; v < nv; v++) {
                a->ex[v] *= sd;
                a->ey[v] *= sd;
            }
        } else {
            memset(a->ex, 0, (size_t)nv * sizeof *a->ex);
            memset(a->ey, 0, (size_t)nv * sizeof *a->ey);
        }
    }
    a->cache_step = -1;
}

int vmr_active_sync(struct vmr_sim *s)
{
    if (s->p.active_model == VMR_ACTIVE_NONE) {
        vmr_active_release(s);
        return VMR_OK;
    }
    if (s->act.model != s->p.active_model) {
        int st = vmr_active_alloc(s);
        if (st)
            return st;
        active_init(s);
    }
    s->act.cache_step = -1; /* the parameters may have changed */
    return VMR_OK;
}

int vmr_active_copy(struct vmr_sim *dst, const struct vmr_sim *src)
{
    memset(&dst->act, 0, sizeof dst->act);
    dst->act.cache_step = -1;
    if (src->act.model == VMR_ACTIVE_NONE)
        return VMR_OK;
    vmr_params keep = dst->p;
    dst->p.active_model = src->act.model;
    int st = vmr_active_alloc(dst);
    dst->p = keep;
    if (st)
        return st;
    size_t nc = (size_t)src->m.nc, nv = (size_t)src->m.nv;
    if (src->act.theta)
        memcpy(dst->act.theta, src->act.theta, nc * sizeof *dst->act.theta);
    if (src->act.ex) {
        memcpy(dst->act.ex, src->act.ex, 2 * nv * sizeof *dst->act.ex);
    }
    return VMR_OK;
}

/* g(x) = (variance of the step integral of eta given eta at both ends) /
 * (xi T_a tau_p) at x = dt / tau_p: 2x - 2q - q^2 - q^3 / (2 - q), q = 1 - e^-x;
 * below x = 0.1 its series (the closed form cancels there). */
static double aoup_g(double x, double q)
{
    if (x < 0.1) {
        double x2 = x * x;
        return x * x2 * (1.0 / 6.0 + x2 * (-1.0 / 60.0 + x2 * (17.0 / 10080.0 - x2 * (31.0 / 181440.0))));
    }
    double g = 2.0 * x - 2.0 * q - q * q - q * q * q / (2.0 - q);
    return g > 0.0 ? g : 0.0;
}

/* The AOUP draws of the current step and the mean force over it:
 * eta(t + dt) = a eta + s1 N1 and (1/dt) int eta = (tau q eta + c N1 + s2 N2) / dt,
 * a = e^-x, q = 1 - a, x = dt / tau, s1^2 = xi T_a (1 - a^2) / tau,
 * c = sqrt(xi T_a tau) q^(3/2) / sqrt(2 - q), s2^2 = xi T_a tau g(x). */
static void aoup_cache(struct vmr_sim *s)
{
    vmr_active *a = &s->act;
    if (a->cache_step == s->step)
        return;
    const int nv = s->m.nv;
    const double dt = s->p.dt, tau = s->p.active_tau, xT = s->p.xi * s->p.active_T;
    const double x = dt / tau, q = -expm1(-x);
    const double c = sqrt(xT * tau) * q * sqrt(q / (2.0 - q)), s2 = sqrt(xT * tau * aoup_g(x, q));
    const double m = tau * q / dt, cd = c / dt, s2d = s2 / dt;
    vmr_rng_gauss_pairs(s->p.seed, stream_of(s, VMR_STREAM_ACTIVE_NOISE), (uint64_t)s->step, nv, a->g1x, a->g1y);
    vmr_rng_gauss_pairs(s->p.seed, stream_of(s, VMR_STREAM_ACTIVE_NOISE2), (uint64_t)s->step, nv, a->fx, a->fy);
    for (int v = 0; v < nv; v++) {
        a->fx[v] = m * a->ex[v] + cd * a->g1x[v] + s2d * a->fx[v];
        a->fy[v] = m * a->ey[v] + cd * a->g1y[v] + s2d * a->fy[v];
    }
    a->cache_step = s->step;
}

void vmr_active_advance(struct vmr_sim *s)
{
    vmr_active *a = &s->act;
    if (a->model == VMR_ACTIVE_ABP) {
        if (s->p.active_Dr > 0.0) {
            /* Euler-Maruyama, exact for a free angle; theta is not reduced mod 2 pi */
            const double amp = sqrt(2.0 * s->p.active_Dr * s->p.dt);
            vmr_rng_gauss_pairs(s->p.seed, stream_of(s, VMR_STREAM_POLARITY), (uint64_t)s->step, s->m.nc, s->gx,
                                s->gy);
            for (int c = 0; c < s->m.nc; c++)
                a->theta[c] += amp * s->gx[c];
        }
        if (s->p.active_align != 0.0) {
            /* co-rotation with the imposed flow x' = gdot y: its rotation rate is -gdot/2 */
            const double rot = -s->p.active_align * 0.5 * s->gdot * s->p.dt;
            for (int c = 0; c < s->m.nc; c++)
                a->theta[c] += rot;
        }
    } else if (a->model == VMR_ACTIVE_AOUP && !vmr_active_white(&s->p)) {
        aoup_cache(s);
        const double x = s->p.dt / s->p.active_tau, q = -expm1(-x), e = exp(-x);
        const double s1 = sqrt(s->p.xi * s->p.active_T / s->p.active_tau * q * (2.0 - q));
        for (int v = 0; v < s->m.nv; v++) {
            a->ex[v] = e * a->ex[v] + s1 * a->g1x[v];
            a->ey[v] = e * a->ey[v] + s1 * a->g1y[v];
        }
        a->cache_step = -1;
    }
}

/* ---------------------------------------------------------------- the force term */

/* The self-propulsion force xi v_i of vertex v (ABP), from the cosines and
 * sines of the polarities (a->nx, a->ny, filled by polarity_sincos): the
 * length-weighted distribution and the cells one. */
static inline void abp_force_length(const vmr_sim *s, int v, double *fx, double *fy)
{
    const vmr_mesh *m = &s->m;
    const double *nx = s->act.nx, *ny = s->act.ny;
    const int *vc = m->vc + 3 * v, *ve = m->vhe + 3 * v;
    const double k = s->p.xi * s->p.active_v0 / 12.0;
    double l0 = m->el[ve[0]], l1 = m->el[ve[1]], l2 = m->el[ve[2]];
    double LT = l0 + l1 + l2;
    /* cell vc[k] lies between the half-edges k and k + 1 */
    double w0 = (l0 + l1) / LT, w1 = (l1 + l2) / LT, w2 = (l2 + l0) / LT;
    *fx = k * (w0 * nx[vc[0]] + w1 * nx[vc[1]] + w2 * nx[vc[2]]);
    *fy = k * (w0 * ny[vc[0]] + w1 * ny[vc[1]] + w2 * ny[vc[2]]);
}

static inline void abp_force_cells(const vmr_sim *s, int v, double *fx, double *fy)
{
    const double *nx = s->act.nx, *ny = s->act.ny;
    const int *vc = s->m.vc + 3 * v;
    const double k = s->p.xi * s->p.active_v0 / 3.0;
    *fx = k * (nx[vc[0]] + nx[vc[1]] + nx[vc[2]]);
    *fy = k * (ny[vc[0]] + ny[vc[1]] + ny[vc[2]]);
}

/* add the self-propulsion of every vertex to (fx, fy): the step's hot loop,
 * one loop per distribution */
static void abp_add_forces(vmr_sim *s, double *restrict fxs, double *restrict fys)
{
    const int nv = s->m.nv;
    double fx, fy;
    if (s->p.active_distribution == VMR_ACTIVE_LENGTH) {
        for (int v = 0; v < nv; v++) {
            abp_force_length(s, v, &fx, &fy);
            fxs[v] += fx;
            fys[v] += fy;
        }
    } else {
        for (int v = 0; v < nv; v++) {
            abp_force_cells(s, v, &fx, &fy);
            fxs[v] += fx;
            fys[v] += fy;
        }
    }
}

static void active_forces(vmr_sim *s)
{
    vmr_active *a = &s->act;
    vmr_mesh *m = &s->m;
    if (s->passive_only || a->model == VMR_ACTIVE_NONE)
        return;
    if (a->model == VMR_ACTIVE_ABP) {
        polarity_sincos(m->nc, a->theta, a->nx, a->ny);
        abp_add_forces(s, m->fx, m->fy);
    } else if (a->model == VMR_ACTIVE_AOUP && !vmr_active_white(&s->p)) {
        aoup_cache(s);
        for (int v = 0; v < m->nv; v++) {
            m->fx[v] += a->fx[v];
            m->fy[v] += a->fy[v];
        }
    }
}

/* The swim stress (active.stress = swim; docs/physics.md "Stress of an
 * active tissue"): sigma_ab = -(1/A) sum_i l_ia f_ib, f_i the vertex's active
 * force now and l_i the displacement it is expected to have caused, as for a
 * free vertex: ABP l_i = f_i / (xi Dr), AOUP l_i = tau_p eta_i / xi (eta at
 * the step's start); for white noise (tau_p = 0) its mean, -(N_v T_a / A) I.
 * sw[] = xx, xy, yy; zero for active.stress = passive or model none. */
void vmr_active_swim_stress(vmr_sim *s, double sw[3])
{
    vmr_active *a = &s->act;
    const vmr_mesh *m = &s->m;
    sw[0] = sw[1] = sw[2] = 0.0;
    if (s->p.active_stress != VMR_ACTIVE_STRESS_SWIM || a->model == VMR_ACTIVE_NONE)
        return;
    double xx = 0.0, xy = 0.0, yy = 0.0, c = 0.0;
    if (a->model == VMR_ACTIVE_ABP) {
        if (!(s->p.active_Dr > 0.0))
            return; /* refused by vmr_params_check */
        polarity_sincos(m->nc, a->theta, a->nx, a->ny);
        for (int v = 0; v < m->nv; v++) {
            double fx, fy;
            if (s->p.active_distribution == VMR_ACTIVE_LENGTH)
                abp_force_length(s, v, &fx, &fy);
            else
                abp_force_cells(s, v, &fx, &fy);
            xx += fx * fx;
            xy += fx * fy;
            yy += fy * fy;
        }
        c = 1.0 / (s->p.xi * s->p.active_Dr);
    } else if (vmr_active_white(&s->p)) {
        xx = yy = m->nv * s->p.active_T;
        c = 1.0;
    } else {
        for (int v = 0; v < m->nv; v++) {
            xx += a->ex[v] * a->ex[v];
            xy += a->ex[v] * a->ey[v];
            yy += a->ey[v] * a->ey[v];
        }
        c = s->p.active_tau / s->p.xi;
    }
    double f = -c / s->sum_area;
    sw[0] = f * xx;
    sw[1] = f * xy;
    sw[2] = f * yy;
}

/* not conservative: no energy; no virial and no cell stress (the swim
 * stress of active.stress = swim is added to the tissue's stress by
 * src/stress.c, outside the virial sums: it is not a tension) */
static double active_energy(vmr_sim *s)
{
    (void)s;
    return 0.0;
}

static void active_virial(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p)
{
    (void)s;
    (void)shear_only;
    (void)vir_t;
    (void)vir_p;
}

static void active_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    (void)s;
    (void)convention;
    (void)sigma;
}

/* a chosen tissue.forces list must name the term for the model to act */
static int active_check(const vmr_params *p)
{
    if (p->active_model == VMR_ACTIVE_NONE || !p->forces[0])
        return VMR_OK;
    const char *f = p->forces;
    size_t n = strlen("active");
    for (const char *h = strstr(f, "active"); h; h = strstr(h + 1, "active"))
        if ((h == f || h[-1] == ',' || h[-1] == ' ') && (h[n] == '\0' || h[n] == ',' || h[n] == ' '))
            return VMR_OK;
    return vmr_fail(VMR_ERR_INVALID, "active.model = %s needs the force term 'active' in tissue.forces (got '%s')",
                    p->active_model == VMR_ACTIVE_ABP ? "abp" : "aoup", f);
}

static int active_enabled(const vmr_params *p) { return p->active_model != VMR_ACTIVE_NONE; }

VMR_INTERNAL const vmr_force_term vmr_force_active;
const vmr_force_term vmr_force_active = {"active", active_forces, active_energy, active_virial,
                                         active_cell_stress, active_check, active_enabled};

const double *vmr_sim_polarity(const vmr_sim *s) { return s->act.model == VMR_ACTIVE_ABP ? s->act.theta : NULL; }

const double *vmr_sim_active_eta(const vmr_sim *s) { return s->act.model == VMR_ACTIVE_AOUP ? s->act.ex : NULL; }
