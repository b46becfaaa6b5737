/* Energy minimisation at T = 0 with T1s enabled: FIRE (Bitzek et al. 2006)
 * or FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 2020). Used by the
 * preparation protocol after the quench to T = 0.
 *
 * T1 cycles. Above the rigidity transition an edge whose two topologies both
 * shrink it (the minimum is a fourfold vertex) flips, its new edge shrinks
 * below the threshold again, flips back, and so on: measured on N = 400,
 * p0 = 3.88, seed 1, five edges flipped 1e3-1e4 times each in 3e5 iterations
 * and every flip restarted the inertia, so FIRE never converged. An edge
 * therefore flips at most t1_max_per_edge times per round; a converged state
 * in which such a frozen edge is still below the threshold starts another
 * round with fresh counts (at most t1_rounds), so that the final state is,
 * where possible, one that the production run's T1 stage leaves alone.
 *
 * Fourfold vertices. A frozen edge whose minimum is a fourfold vertex
 * shrinks to zero length: the tension of the edge pulls its two vertices
 * together with a force that does not vanish as the length does (a cone of
 * the energy), FIRE oscillates about the tip with an ever smaller dt, and the
 * length reaches exactly 0 (NaN forces; measured: N = 400, p0 = 3.88, seed 1,
 * edge length 4e-15 at iteration 1581). Such an edge, once shorter than
 * FOURFOLD_LEN x the T1 threshold, is held at its vector: its two vertices
 * move as one (the mean of their forces, equal velocities), the pair is one
 * fourfold vertex and converges when the sum of its two forces is below
 * ftol; the edge's tension is then the constraint force. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core.h"

#define FOURFOLD_LEN 0.5

void vmr_minimize_opts_default(vmr_minimize_opts *o)
{
    memset(o, 0, sizeof *o);
    o->algorithm = VMR_MIN_FIRE;
    o->ftol = 1e-8;
    o->max_iter = 1000000;
    o->t1_max_per_edge = 10;
    o->t1_rounds = 3;
}

/* Edge vector length squared (the fourfold-vertex collapse test). */
static double edge_len2(const vmr_mesh *m, int e)
{
    double dx, dy;
    vmr_box_edge_vector(m, e, &dx, &dy);
    return dx * dx + dy * dy;
}

/* Groups of vertices joined by collapsed edges (fourfold vertices; a vertex
 * on two collapsed edges joins three). Small lists, rebuilt after a change. */
typedef struct {
    int n, cap;
    int *edge;        /* collapsed edges */
    int *root;        /* per vertex: union-find parent, -1 outside every group */
    int *vert, nvert; /* vertices in groups */
} fourfold;

static int ff_find(int *root, int v)
{
    while (root[v] != v)
        v = root[v] = root[root[v]];
    return v;
}

static void ff_rebuild(fourfold *g, const vmr_mesh *m)
{
    for (int i = 0; i < g->nvert; i++)
        g->root[g->vert[i]] = -1;
    g->nvert = 0;
    for (int i = 0; i < g->n; i++) {
        int a = m->ea[g->edge[i]], b = m->eb[g->edge[i]];
        if (g->root[a] < 0) {
            g->root[a] = a;
            g->vert[g->nvert++] = a;
        }
        if (g->root[b] < 0) {
            g->root[b] = b;
            g->vert[g->nvert++] = b;
        }
        int ra = ff_find(g->root, a), rb = ff_find(g->root, b);
        if (ra != rb)
            g->root[ra] = rb;
    }
}

/* Replace the values (ax, ay) of grouped vertices by their group's mean;
 * returns the largest |sum over a group|^2. For the forces that sum is the
 * convergence test of a fourfold vertex; for the velocities the mean makes
 * the pair move as one. */
static double ff_mean(fourfold *g, double *ax, double *ay, double *sx, double *sy, int *cnt)
{
    double max2 = 0;
    for (int i = 0; i < g->nvert; i++) {
        int v = g->vert[i];
        sx[v] = sy[v] = 0.0;
        cnt[v] = 0;
    }
    for (int i = 0; i < g->nvert; i++) {
        int v = g->vert[i], r = ff_find(g->root, v);
        sx[r] += ax[v];
        sy[r] += ay[v];
        cnt[r]++;
    }
    for (int i = 0; i < g->nvert; i++) {
        int v = g->vert[i], r = ff_find(g->root, v);
        double s2 = sx[r] * sx[r] + sy[r] * sy[r];
        max2 = s2 > max2 ? s2 : max2;
    }
    /* the members first, the roots last: a root's sums are read by its members */
    for (int i = 0; i < g->nvert; i++) {
        int v = g->vert[i], r = ff_find(g->root, v);
        if (v != r) {
            ax[v] = sx[r] / cnt[r];
            ay[v] = sy[r] / cnt[r];
        }
    }
    for (int i = 0; i < g->nvert; i++) {
        int r = g->vert[i];
        if (ff_find(g->root, r) == r) {
            ax[r] = sx[r] / cnt[r];
            ay[r] = sy[r] / cnt[r];
        }
    }
    return max2;
}

int vmr_sim_minimize_opts(vmr_sim *s, const vmr_minimize_opts *o, vmr_minimize_stats *stats)
{
    vmr_minimize_stats dummy;
    vmr_minimize_stats *S = stats ? stats : &dummy;
    memset(S, 0, sizeof *S);
    S->max_force = NAN;
    if (!o || !(o->ftol > 0) || o->max_iter < 0 || o->t1_max_per_edge < 0 ||
        (o->algorithm != VMR_MIN_FIRE && o->algorithm != VMR_MIN_FIRE2))
        return vmr_fail(VMR_ERR_INVALID, "minimisation options out of range");
    vmr_mesh *m = &s->m;
    const int nv = m->nv;
    int st = VMR_ERR_NOCONV;
    long it = 0, t1 = 0;
    double fmax = NAN;
    double *vx = calloc((size_t)nv, sizeof *vx), *vy = calloc((size_t)nv, sizeof *vy);
    int *count = calloc((size_t)m->ne, sizeof *count), *frozen = malloc((size_t)m->ne * sizeof *frozen);
    char *collapsed = calloc((size_t)m->ne, 1);
    fourfold g = {0};
    g.edge = malloc((size_t)m->ne * sizeof *g.edge);
    g.root = malloc((size_t)nv * sizeof *g.root);
    g.vert = malloc((size_t)nv * sizeof *g.vert);
    double *sx = malloc((size_t)nv * sizeof *sx), *sy = malloc((size_t)nv * sizeof *sy);
    int *cnt = malloc((size_t)nv * sizeof *cnt);
    int nfrozen = 0;
    const int ok = vx && vy && count && frozen && collapsed && g.edge && g.root && g.vert && sx && sy && cnt;
    if (ok)
        for (int v = 0; v < nv; v++)
            g.root[v] = -1;
    if (!ok) {
        st = vmr_fail(VMR_ERR_NOMEM, "FIRE velocities");
        goto done;
    }
    const int fire2 = o->algorithm == VMR_MIN_FIRE2;
    /* FIRE (2006): the parameters of Bitzek et al.; FIRE 2.0: those of
     * Guenole et al. (alpha0 = 0.25, N_delay = 20, dt_min = 0.02 dt0) with
     * the same dt0 and dt_max = 10 dt0 as FIRE. */
    const double dt0 = 0.02, dtmax = 0.2, finc = 1.1, fdec = 0.5, fa = 0.99;
    const double a0 = fire2 ? 0.25 : 0.1, dtmin = 0.02 * dt0;
    const int nmin = fire2 ? 20 : 5;
    double dt = dt0, alpha = a0;
    int npos = 0;
    int rounds = 1;
    /* the T1 driver (src/t1.c) with the per-edge budget, comparing l^2 < thr^2
     * as the minimiser always has (not the step's sqrt(l^2) < thr) */
    vmr_t1_opts t1o;
    vmr_t1_opts_init(&t1o, &s->p, VMR_T1_LENGTH2);
    t1o.count = count;
    t1o.budget = o->t1_max_per_edge;
    t1o.frozen = frozen;
    t1o.nfrozen = &nfrozen;
    const double l4 = FOURFOLD_LEN * s->p.t1_threshold;
    s->min_iter = 0;
    s->min_fmax = NAN;
    for (it = 0; it < o->max_iter; it++) {
        if (s->stop_fn && s->stop_fn(s->stop_user)) {
            st = vmr_fail(VMR_ERR_INTERRUPTED, "stopped at iteration %ld", it);
            break;
        }
        s->passive_only = 1; /* the minimiser minimises the energy: no active forces */
        vmr_sim_compute_forces(s);
        s->passive_only = 0;
        double fmax2 = 0, P = 0, vv = 0, ff = 0, gmax2 = 0;
        if (g.n > 0)
            gmax2 = ff_mean(&g, m->fx, m->fy, sx, sy, cnt);
        for (int v = 0; v < nv; v++) {
            double f2 = m->fx[v] * m->fx[v] + m->fy[v] * m->fy[v];
            fmax2 = f2 > fmax2 ? f2 : fmax2;
            P += m->fx[v] * vx[v] + m->fy[v] * vy[v];
            vv += vx[v] * vx[v] + vy[v] * vy[v];
            ff += f2;
        }
        /* a fourfold vertex: the sum of its forces (vertices outside groups
         * keep theirs, grouped ones now carry the mean) */
        if (g.n > 0) {
            fmax2 = 0;
            for (int v = 0; v < nv; v++)
                if (g.root[v] < 0) {
                    double f2 = m->fx[v] * m->fx[v] + m->fy[v] * m->fy[v];
                    fmax2 = f2 > fmax2 ? f2 : fmax2;
                }
            fmax2 = gmax2 > fmax2 ? gmax2 : fmax2;
        }
        fmax = sqrt(fmax2);
        s->min_iter = it; /* as the statistics count: iterations before this evaluation */
        s->min_fmax = fmax;
        if (!isfinite(fmax2) || !isfinite(ff)) { /* ff: a NaN force never wins the max */
            st = vmr_fail(VMR_ERR_NUMERIC, "FIRE: non-finite forces at iteration %ld", it);
            break;
        }
        if (fmax < o->ftol) {
            /* a frozen edge below the threshold: another round, if allowed */
            int frozen_short = 0;
            for (int e = 0; e < m->ne && o->t1_max_per_edge > 0; e++)
                if (count[e] >= o->t1_max_per_edge && vmr_t1_edge_short(m, e, &t1o))
                    frozen_short++;
            if (frozen_short == 0 || rounds >= o->t1_rounds) {
                st = VMR_OK;
                break;
            }
            rounds++;
            memset(count, 0, (size_t)m->ne * sizeof *count);
            memset(collapsed, 0, (size_t)m->ne);
            nfrozen = 0;
            g.n = 0;
            ff_rebuild(&g, m);
        }
        if (!fire2) {
            if (P > 0) {
                double mix = ff > 0 ? alpha * sqrt(vv / ff) : 0.0;
                for (int v = 0; v < nv; v++) {
                    vx[v] = (1 - alpha) * vx[v] + mix * m->fx[v];
                    vy[v] = (1 - alpha) * vy[v] + mix * m->fy[v];
                }
                if (++npos > nmin) {
                    dt = dt * finc < dtmax ? dt * finc : dtmax;
                    alpha *= fa;
                }
            } else {
                for (int v = 0; v < nv; v++)
                    vx[v] = vy[v] = 0.0;
                dt *= fdec;
                alpha = a0;
                npos = 0;
            }
            for (int v = 0; v < nv; v++) {
                vx[v] += dt * m->fx[v];
                vy[v] += dt * m->fy[v];
                m->x[v] += dt * vx[v];
                m->y[v] += dt * vy[v];
            }
        } else {
            /* FIRE 2.0, Algorithm 2 of Guenole et al. with semi-implicit Euler */
            if (P > 0) {
                if (++npos > nmin) {
                    dt = dt * finc < dtmax ? dt * finc : dtmax;
                    alpha *= fa;
                }
            } else {
                npos = 0;
                if (it >= nmin) { /* the initial delay */
                    if (dt * fdec >= dtmin)
                        dt *= fdec;
                    alpha = a0;
                }
                /* back off half a step: the last move went uphill */
                for (int v = 0; v < nv; v++) {
                    m->x[v] -= 0.5 * dt * vx[v];
                    m->y[v] -= 0.5 * dt * vy[v];
                    vx[v] = vy[v] = 0.0;
                }
            }
            vv = 0;
            for (int v = 0; v < nv; v++) {
                vx[v] += dt * m->fx[v];
                vy[v] += dt * m->fy[v];
                vv += vx[v] * vx[v] + vy[v] * vy[v];
            }
            double mix = ff > 0 ? alpha * sqrt(vv / ff) : 0.0;
            for (int v = 0; v < nv; v++) {
                vx[v] = (1 - alpha) * vx[v] + mix * m->fx[v];
                vy[v] = (1 - alpha) * vy[v] + mix * m->fy[v];
                m->x[v] += dt * vx[v];
                m->y[v] += dt * vy[v];
            }
        }
        s->geom_fresh = 0;
        vmr_box_wrap_all(m);
        /* only the budget's refusals are counted here (stats.t1_refused), not
         * the topology's: the minimiser has always reported those alone */
        vmr_t1_result t1r;
        int flips = vmr_t1_sweep(s, &t1o, &t1r);
        S->t1_refused += t1r.refused_budget;
        if (flips > 0) {
            /* restart the inertia: the flipped vertices jumped */
            t1 += flips;
            for (int v = 0; v < nv; v++)
                vx[v] = vy[v] = 0.0;
            npos = 0;
            if (fire2)
                alpha = a0;
        }
        /* frozen edges collapsing into fourfold vertices */
        int changed = flips > 0 && g.n > 0; /* a flip may have moved a collapsed edge's ends */
        for (int i = 0; i < nfrozen; i++) {
            int e = frozen[i];
            if (!collapsed[e] && edge_len2(m, e) < l4 * l4) {
                collapsed[e] = 1;
                g.edge[g.n++] = e;
                changed = 1;
            }
        }
        if (changed) {
            ff_rebuild(&g, m);
            (void)ff_mean(&g, vx, vy, sx, sy, cnt);
        }
    }
    s->t1_count += t1;
    s->prep_status = st == VMR_OK ? VMR_PREP_CONVERGED : VMR_PREP_UNCONVERGED;
    if (st == VMR_ERR_NOCONV)
        vmr_fail(VMR_ERR_NOCONV, "FIRE did not reach max|F| < %g in %ld iterations", o->ftol, o->max_iter);
    S->iterations = it;
    S->t1_events = t1;
    S->rounds = rounds;
    S->max_force = fmax;
    S->converged = st == VMR_OK;
    for (int e = 0; e < m->ne; e++)
        if (vmr_t1_edge_short(m, e, &t1o))
            S->short_edges++;
    S->fourfold = g.n;
done:
    free(vx);
    free(vy);
    free(count);
    free(frozen);
    free(collapsed);
    free(g.edge);
    free(g.root);
    free(g.vert);
    free(sx);
    free(sy);
    free(cnt);
    return st;
}

int vmr_sim_prep_status(const vmr_sim *s)
{
    return s->prep_status;
}

int vmr_sim_minimize(vmr_sim *s, double ftol, long maxit, long *iters)
{
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    o.ftol = ftol;
    o.max_iter = maxit;
    vmr_minimize_stats st;
    int r = vmr_sim_minimize_opts(s, &o, &st);
    if (iters)
        *iters = st.iterations;
    return r;
}
