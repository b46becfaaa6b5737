/* T1 transitions: detection of short edges and the neighbour exchange.
 *
 * Edge a->b with cell C1 on its left and C2 on its right; C3 touches a only,
 * C4 touches b only. In C1: p -> a -> b -> s, in C2: r -> b -> a -> q,
 * in C3: q -> a -> p, in C4: s -> b -> r. After the flip a sits on the C1
 * side joined to p and s, b on the C2 side joined to r and q, and the edge
 * a-b separates C4 (left) from C3 (right):
 *   C1: p -> a -> s      C2: r -> b -> q
 *   C3: q -> b -> a -> p C4: s -> a -> b -> r
 * The edge is turned by 90 degrees about its midpoint and given the length
 * t1_new_length * t1_threshold, longer than the threshold so that it does
 * not flip straight back.
 */
#include <math.h>
#include "core.h"

static int find_he(const vmr_mesh *m, int c, int h)
{
    const int *l = m->che + c * VMR_MS;
    for (int k = 0; k < m->cn[c]; k++)
        if (l[k] == h)
            return k;
    return -1;
}

static void he_vector(const vmr_mesh *m, int h, double *dx, double *dy)
{
    vmr_box_edge_vector(m, h >> 1, dx, dy);
    if (h & 1) {
        *dx = -*dx;
        *dy = -*dy;
    }
}

static void cell_remove(vmr_mesh *m, int c, int k)
{
    int *l = m->che + c * VMR_MS;
    for (int i = k; i < m->cn[c] - 1; i++)
        l[i] = l[i + 1];
    m->cn[c]--;
}

static void cell_insert_after(vmr_mesh *m, int c, int k, int h)
{
    int *l = m->che + c * VMR_MS;
    for (int i = m->cn[c]; i > k + 1; i--)
        l[i] = l[i - 1];
    l[k + 1] = h;
    m->cn[c]++;
}

static void replace_endpoint(vmr_mesh *m, int e, int from, int to)
{
    if (m->ea[e] == from)
        m->ea[e] = to;
    else
        m->eb[e] = to;
}

static void replace_incident(vmr_mesh *m, int v, int from, int to)
{
    for (int k = 0; k < 3; k++)
        if (m->ve[3 * v + k] == from)
            m->ve[3 * v + k] = to;
}

/* Image counts of edge e, one end of which is vertex v at (vx, vy) and the
 * other at (ox, oy), both in the same frame. */
static void set_shift_from(vmr_mesh *m, int e, int v, double vx, double vy, double ox, double oy)
{
    if (m->ea[e] == v)
        vmr_box_set_shift(m, e, ox - vx, oy - vy);
    else
        vmr_box_set_shift(m, e, vx - ox, vy - oy);
}

/* Rotate edge e; returns 0 when done, 1 when refused (a cell would drop
 * below 3 sides or exceed VMR_MAX_SIDES, or the four cells are not distinct). */
int vmr_mesh_t1_flip(vmr_mesh *m, int e, double new_len, int touched_edges[5], int touched_cells[4])
{
    const int a = m->ea[e], b = m->eb[e];
    const int C1 = m->ecl[e], C2 = m->ecr[e];
    if (m->cn[C1] <= 3 || m->cn[C2] <= 3)
        return 1;
    int k1 = find_he(m, C1, 2 * e), k2 = find_he(m, C2, 2 * e + 1);
    if (k1 < 0 || k2 < 0)
        return 1;
    const int *l1 = m->che + C1 * VMR_MS, *l2 = m->che + C2 * VMR_MS;
    const int n1 = m->cn[C1], n2 = m->cn[C2];
    const int hpa = l1[(k1 + n1 - 1) % n1], hbs = l1[(k1 + 1) % n1];
    const int hrb = l2[(k2 + n2 - 1) % n2], haq = l2[(k2 + 1) % n2];
    const int epa = hpa >> 1, ebs = hbs >> 1, erb = hrb >> 1, eaq = haq >> 1;
    const int C3 = (haq & 1) ? m->ecl[eaq] : m->ecr[eaq];
    const int C4 = (hbs & 1) ? m->ecl[ebs] : m->ecr[ebs];
    if (C3 == C4 || C3 == C1 || C3 == C2 || C4 == C1 || C4 == C2)
        return 1;
    if (m->cn[C3] >= VMR_MS || m->cn[C4] >= VMR_MS)
        return 1;
    int k3 = find_he(m, C3, haq ^ 1), k4 = find_he(m, C4, hbs ^ 1);
    if (k3 < 0 || k4 < 0)
        return 1;

    /* true positions in the frame of a's stored position */
    double bx, by, px, py, qx, qy, sx, sy, rx, ry, t0, t1;
    vmr_box_edge_vector(m, e, &bx, &by);
    he_vector(m, hpa, &t0, &t1);
    px = -t0;
    py = -t1;
    he_vector(m, haq, &qx, &qy);
    he_vector(m, hbs, &t0, &t1);
    sx = bx + t0;
    sy = by + t1;
    he_vector(m, hrb, &t0, &t1);
    rx = bx - t0;
    ry = by - t1;
    double len = sqrt(bx * bx + by * by);
    double ux = len > 0 ? bx / len : 1.0, uy = len > 0 ? by / len : 0.0;
    double h = 0.5 * new_len, mx = 0.5 * bx, my = 0.5 * by;
    double nax = mx - h * uy, nay = my + h * ux; /* towards C1 (left of a->b) */
    double nbx = mx + h * uy, nby = my - h * ux;

    /* topology */
    replace_endpoint(m, ebs, b, a);
    replace_endpoint(m, eaq, a, b);
    replace_incident(m, a, eaq, ebs);
    replace_incident(m, b, ebs, eaq);
    cell_remove(m, C1, k1);
    cell_remove(m, C2, k2);
    cell_insert_after(m, C3, k3, 2 * e + 1);
    cell_insert_after(m, C4, k4, 2 * e);
    m->ecl[e] = C4;
    m->ecr[e] = C3;

    /* geometry: move a and b, then re-derive the image counts of their edges */
    const double xa = m->x[a], ya = m->y[a];
    m->x[a] = xa + nax;
    m->y[a] = ya + nay;
    m->x[b] = xa + nbx;
    m->y[b] = ya + nby;
    vmr_box_set_shift(m, e, nbx - nax, nby - nay);
    set_shift_from(m, epa, a, nax, nay, px, py);
    set_shift_from(m, ebs, a, nax, nay, sx, sy); /* a-s, was b-s */
    set_shift_from(m, erb, b, nbx, nby, rx, ry);
    set_shift_from(m, eaq, b, nbx, nby, qx, qy); /* b-q, was a-q */
    vmr_box_wrap_vertex(m, a);
    vmr_box_wrap_vertex(m, b);
    vmr_mesh_order_vertex(m, a);
    vmr_mesh_order_vertex(m, b);
    const int cells[4] = {C1, C2, C3, C4};
    for (int i = 0; i < 4; i++)
        vmr_mesh_cell_sides(m, cells[i]);
    if (touched_edges) {
        const int te[5] = {e, epa, ebs, erb, eaq};
        for (int i = 0; i < 5; i++)
            touched_edges[i] = te[i];
    }
    if (touched_cells) {
        const int tc[4] = {C1, C2, C3, C4};
        for (int i = 0; i < 4; i++)
            touched_cells[i] = tc[i];
    }
    return 0;
}

/* Whether edge e (vector dx, dy) is below the threshold, in the
 * comparison the options name. The two are not the same predicate: for an
 * l2 just below fl(thr * thr), sqrt(l2) can round up to thr itself (sqrt
 * halves the relative spacing, so several l2 share one root), and then only
 * the squared comparison flips the edge (tests/test_t1.c builds such an
 * edge). Each caller keeps the one it has always used, so that its outputs
 * keep their bits. */
static int is_short(double dx, double dy, const vmr_t1_opts *o, double thr2)
{
    double l2 = dx * dx + dy * dy;
    return o->compare == VMR_T1_LENGTH2 ? l2 < thr2 : sqrt(l2) < o->threshold;
}

int vmr_t1_edge_short(const vmr_mesh *m, int e, const vmr_t1_opts *o)
{
    double dx, dy;
    vmr_box_edge_vector(m, e, &dx, &dy);
    return is_short(dx, dy, o, o->threshold * o->threshold);
}

void vmr_t1_opts_init(vmr_t1_opts *o, const vmr_params *p, int compare)
{
    *o = (vmr_t1_opts){0};
    o->threshold = p->t1_threshold;
    o->new_length = p->t1_new_length * p->t1_threshold;
    o->compare = compare;
}

/* The one T1 driver. Edges are tried in edge order, each against the
 * positions as they are when its turn comes (a flip moves two vertices, and
 * later edges see that). When the geometry is fresh, VMR_T1_LENGTH reads
 * the lengths of the geometry pass (the same bits as recomputing them:
 * el = sqrt(ex*ex + ey*ey) of the same edge vector), recomputes at once the
 * five edges each flip moved (so the lengths stay exact for the rest of the
 * sweep), and skips the scan when that pass saw no short edge. A geometry
 * that was fresh is kept fresh: the edges and cells the flips touched are
 * recomputed (a full pass after many flips); a stale one stays stale. */
int vmr_t1_sweep(struct vmr_sim *s, const vmr_t1_opts *o, vmr_t1_result *r)
{
    enum { MAXLOCAL = 32 };
    vmr_mesh *m = &s->m;
    vmr_t1_result res = {0, 0, 0};
    const int fresh = s->geom_fresh;
    const int cached = fresh && o->compare == VMR_T1_LENGTH;
    if (cached && !s->short_edge) {
        if (r)
            *r = res;
        return 0;
    }
    const double thr = o->threshold, thr2 = thr * thr, new_len = o->new_length;
    const double *el = m->el;
    int te[5 * MAXLOCAL], tc[4 * MAXLOCAL];
    int done = 0;
    for (int e = 0; e < m->ne; e++) {
        int below;
        if (cached) { /* el is exact: the flips below update their edges' geometry at once */
            if ((e & 7) == 0 && e + 8 <= m->ne) {
                /* eight edges at a time (vectorised): a block without a short
                 * edge has no flip, so nothing in it changes while it is skipped */
                int any = 0;
                for (int k = 0; k < 8; k++)
                    any |= el[e + k] < thr;
                if (!any) {
                    e += 7;
                    continue;
                }
            }
            below = el[e] < thr;
        } else {
            double dx, dy;
            vmr_box_edge_vector(m, e, &dx, &dy);
            below = is_short(dx, dy, o, thr2);
        }
        if (!below)
            continue;
        if (o->count && o->budget > 0 && o->count[e] >= o->budget) {
            res.refused_budget++;
            continue;
        }
        int k = done < MAXLOCAL ? done : MAXLOCAL - 1;
        if (vmr_mesh_t1_flip(m, e, new_len, te + 5 * k, tc + 4 * k) == 0) {
            /* the flip moved two vertices: their five edges' vectors and
             * lengths, the same bits as recomputing them from the positions,
             * so that the scan reads the rest from el */
            if (cached)
                vmr_energy_geometry_edges(s, te + 5 * k, 5);
            done++;
            if (o->count && ++o->count[e] == o->budget && o->frozen)
                o->frozen[(*o->nfrozen)++] = e;
        } else {
            res.refused_topology++;
        }
    }
    if (fresh && done > 0 && done < MAXLOCAL)
        vmr_energy_geometry_local(s, te, 5 * done, tc, 4 * done);
    else if (fresh && done > 0)
        vmr_energy_geometry(s);
    res.flips = done;
    if (r)
        *r = res;
    return done;
}

/* Topology stage of the step pipeline: the driver on the geometry of the
 * current positions (the step's geometry stage; computed here if stale),
 * comparing lengths, every flip the topology allows, no budget. Refused
 * flips are counted, so that a run can show it had none (run.json, time
 * series). */
int vmr_mesh_t1_apply(struct vmr_sim *s)
{
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    vmr_t1_opts o;
    vmr_t1_opts_init(&o, &s->p, VMR_T1_LENGTH);
    vmr_t1_result r;
    vmr_t1_sweep(s, &o, &r);
    s->t1_count += r.flips;
    s->t1_refused += r.refused_topology;
    return r.flips;
}
