/* T1 transitions and topology invariants. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "core.h"

static void test_voronoi_counts(void **state)
{
    for (uint64_t seed = 1; seed <= 5; seed++) {
        vmr_sim *s = vmr_test_sim(50 + 37 * (int)seed, 3.9, seed);
        assert_non_null(s);
        int n = vmr_sim_ncells(s);
        assert_int_equal(vmr_sim_nverts(s), 2 * n);
        assert_int_equal(vmr_sim_nedges(s), 3 * n);
        assert_int_equal(vmr_sim_check(s), 0);
        vmr_sim_free(&s);
    }
}

static void test_single_flip(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 5);
    vmr_mesh *m = &s->m;
    double box = m->Lx * m->Ly;
    int flips = 0, refusals = 0;
    for (int e = 0; e < m->ne && flips < 40; e += 7) {
        int a = m->ea[e];
        int C1 = m->ecl[e], C2 = m->ecr[e];
        int n1 = m->cn[C1], n2 = m->cn[C2];
        double dx0, dy0;
        vmr_box_edge_vector(m, e, &dx0, &dy0);
        double mx0 = m->x[a] + 0.5 * dx0, my0 = m->y[a] + 0.5 * dy0;
        int r = vmr_mesh_t1_flip(m, e, 0.06, NULL, NULL);
        if (r) {
            refusals++;
            continue;
        }
        flips++;
        assert_int_equal(vmr_mesh_check(m), 0);
        assert_int_equal(m->cn[C1], n1 - 1);
        assert_int_equal(m->cn[C2], n2 - 1);
        /* the edge now separates two other cells, C3 and C4, each one side longer */
        assert_true(m->ecl[e] != C1 && m->ecl[e] != C2 && m->ecr[e] != C1 && m->ecr[e] != C2);
        double dx, dy;
        vmr_box_edge_vector(m, e, &dx, &dy);
        assert_true(fabs(hypot(dx, dy) - 0.06) < 1e-12);
        assert_true(fabs(dx * dx0 + dy * dy0) < 1e-12 * (1 + hypot(dx0, dy0))); /* perpendicular */
        /* same midpoint, modulo the periodic images */
        double mx = m->x[m->ea[e]] + 0.5 * dx, my = m->y[m->ea[e]] + 0.5 * dy;
        double ddx = mx - mx0, ddy = my - my0;
        double iy = nearbyint(ddy / m->Ly);
        ddy -= iy * m->Ly;
        ddx -= iy * m->off;
        ddx -= nearbyint(ddx / m->Lx) * m->Lx;
        assert_true(hypot(ddx, ddy) < 1e-12);
        vmr_energy_geometry(s);
        assert_true(fabs(s->sum_area - box) < 1e-10 * box);
    }
    print_message("%d flips, %d refused\n", flips, refusals);
    assert_true(flips >= 30);
    vmr_sim_free(&s);
}

static void test_triangle_refused(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 6);
    vmr_mesh *m = &s->m;
    /* shrink cells to triangles by flipping their edges until one has 3 sides */
    int tri = -1;
    for (int it = 0; it < 200 && tri < 0; it++)
        for (int c = 0; c < m->nc && tri < 0; c++) {
            if (m->cn[c] == 3) {
                tri = c;
                break;
            }
            if (m->cn[c] == 4) {
                int h = m->che[c * VMR_MS];
                vmr_mesh_t1_flip(m, h >> 1, 0.06, NULL, NULL);
            }
        }
    assert_true(tri >= 0);
    assert_int_equal(vmr_mesh_check(m), 0);
    for (int k = 0; k < 3; k++) {
        int e = m->che[tri * VMR_MS + k] >> 1;
        assert_int_equal(vmr_mesh_t1_flip(m, e, 0.06, NULL, NULL), 1);
    }
    assert_int_equal(m->cn[tri], 3);
    assert_int_equal(vmr_mesh_check(m), 0);
    vmr_sim_free(&s);
}

/* A refused T1 is counted (vmr_sim_t1_refused), saved with the state and
 * reset with the clock. */
static void test_refused_counted(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 6);
    vmr_mesh *m = &s->m;
    int tri = -1;
    for (int it = 0; it < 200 && tri < 0; it++)
        for (int c = 0; c < m->nc && tri < 0; c++) {
            if (m->cn[c] == 3)
                tri = c;
            else if (m->cn[c] == 4)
                vmr_mesh_t1_flip(m, m->che[c * VMR_MS] >> 1, 0.06, NULL, NULL);
        }
    assert_true(tri >= 0);
    assert_int_equal(vmr_sim_t1_refused(s), 0);
    /* shorten one side of the triangle below the threshold: its flip is refused */
    int e = m->che[tri * VMR_MS] >> 1;
    double dx, dy;
    vmr_box_edge_vector(m, e, &dx, &dy);
    vmr_sim_move_vertex(s, m->eb[e], m->x[m->eb[e]] - (1 - 1e-5) * dx, m->y[m->eb[e]] - (1 - 1e-5) * dy);
    /* a threshold just above that side: the only edge tried */
    s->p.t1_threshold = 1.5e-5 * hypot(dx, dy);
    long t1 = vmr_sim_t1_count(s);
    s->geom_fresh = 0;
    vmr_mesh_t1_apply(s);
    long refused = vmr_sim_t1_refused(s);
    print_message("%ld refused, %ld done\n", refused, vmr_sim_t1_count(s) - t1);
    assert_int_equal(refused, 1);
    assert_int_equal(vmr_sim_t1_count(s), t1);
    assert_int_equal(m->cn[tri], 3);
    unsigned char *buf;
    size_t len;
    assert_int_equal(vmr_sim_serialize(s, &buf, &len), 0);
    vmr_sim *r = NULL;
    assert_int_equal(vmr_sim_deserialize(buf, len, &r), 0);
    assert_int_equal(vmr_sim_t1_refused(r), refused);
    vmr_sim_reset_clock(r);
    assert_int_equal(vmr_sim_t1_refused(r), 0);
    free(buf);
    vmr_sim_free(&r);
    vmr_sim_free(&s);
}

/* Thousands of T1s in a sheared thermal run: invariants and the area sum. */
static void test_sheared_invariants(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 8);
    vmr_params p = *vmr_sim_params(s);
    p.T = 2e-4;
    p.rate = 0.05;
    vmr_sim_set_params(s, &p);
    double Lx, Ly;
    vmr_sim_box(s, &Lx, &Ly, NULL);
    for (int k = 0; k < 10; k++) {
        assert_int_equal(vmr_sim_run(s, 1000), 0);
        assert_int_equal(vmr_sim_check(s), 0);
        double sum = 0;
        for (int c = 0; c < vmr_sim_ncells(s); c++)
            sum += vmr_sim_cell_area(s, c);
        assert_true(fabs(sum - Lx * Ly) < 1e-10 * Lx * Ly);
    }
    long t1a = vmr_sim_t1_count(s);
    /* a hot run adds thousands more */
    p.T = 0.05;
    vmr_sim_set_params(s, &p);
    assert_int_equal(vmr_sim_run(s, 10000), 0);
    assert_int_equal(vmr_sim_check(s), 0);
    print_message("T1 events: %ld sheared (strain %.2f), %ld total\n", t1a, vmr_sim_strain(s), vmr_sim_t1_count(s));
    assert_true(t1a > 100);
    assert_true(vmr_sim_t1_count(s) > 2000);
    vmr_sim_free(&s);
}

/* The geometry the topology stage leaves behind after T1s (recomputed only
 * where the flips touched) equals a full recomputation bit for bit: a resumed
 * run, which recomputes everything, must see the same numbers. */
static void test_local_geometry_update(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 12);
    vmr_params p = *vmr_sim_params(s);
    p.T = 5e-3;
    p.rate = 0.05;
    vmr_sim_set_params(s, &p);
    vmr_mesh *m = &s->m;
    size_t ne = (size_t)m->ne, nc = (size_t)m->nc;
    double *ex = malloc(ne * sizeof *ex), *el = malloc(ne * sizeof *el), *ar = malloc(nc * sizeof *ar);
    double *pe = malloc(nc * sizeof *pe);
    int checked = 0;
    for (int k = 0; k < 3000 && checked < 50; k++) {
        long t1 = vmr_sim_t1_count(s);
        vmr_sim_step(s);
        if (vmr_sim_t1_count(s) == t1)
            continue;
        assert_true(s->geom_fresh);
        memcpy(ex, m->ex, ne * sizeof *ex);
        memcpy(el, m->el, ne * sizeof *el);
        memcpy(ar, m->area, nc * sizeof *ar);
        memcpy(pe, m->perim, nc * sizeof *pe);
        double sum = s->sum_area;
        vmr_energy_geometry(s);
        assert_memory_equal(ex, m->ex, ne * sizeof *ex);
        assert_memory_equal(el, m->el, ne * sizeof *el);
        assert_memory_equal(ar, m->area, nc * sizeof *ar);
        assert_memory_equal(pe, m->perim, nc * sizeof *pe);
        assert_true(sum == s->sum_area);
        checked++;
    }
    print_message("%d steps with T1s checked\n", checked);
    assert_true(checked >= 20);
    free(ex);
    free(el);
    free(ar);
    free(pe);
    vmr_sim_free(&s);
}

/* Self-intersecting ("bow-tie") cells: none in a minimised tissue; swapping
 * the positions of two consecutive corners of an interior cell makes its
 * sides p0-p2 and p1-p3 cross, and restoring them removes it again. */
static void test_self_intersecting(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 21);
    vmr_mesh *m = &s->m;
    int first = 7;
    assert_int_equal(vmr_sim_self_intersecting(s, &first), 0);
    assert_int_equal(first, -1);
    double px[VMR_MS], py[VMR_MS];
    int tried = 0;
    for (int c = 0; c < m->nc && tried < 5; c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MS);
        const int *h = m->che + c * VMR_MS;
        int v[VMR_MS], inside = 1;
        for (int k = 0; k < n; k++) {
            v[k] = vmr_he_start(m, h[k]);
            inside = inside && px[k] == m->x[v[k]] && py[k] == m->y[v[k]];
        }
        if (!inside) /* the cell straddles the box edge: stored and true positions differ */
            continue;
        tried++;
        vmr_sim_move_vertex(s, v[1], px[2], py[2]);
        vmr_sim_move_vertex(s, v[2], px[1], py[1]);
        int nb = vmr_sim_self_intersecting(s, &first);
        print_message("cell %d: %d bow-tie cells after the swap, first %d\n", c, nb, first);
        assert_true(nb >= 1);
        assert_true(first >= 0 && first <= c); /* c itself, or a neighbour of lower index */
        vmr_sim_move_vertex(s, v[1], px[1], py[1]);
        vmr_sim_move_vertex(s, v[2], px[2], py[2]);
        assert_int_equal(vmr_sim_self_intersecting(s, NULL), 0);
    }
    assert_int_equal(tried, 5);
    vmr_sim_free(&s);
}

/* The one T1 driver (vmr_t1_sweep) and its two comparisons. The shortest
 * edge is nudged by ulps until fl(sqrt(l2))^2 > l2; with the threshold
 * thr = sqrt(l2), sqrt(l2) < thr is false and l2 < thr * thr is true: the
 * step's and the minimiser's predicates differ on it, and each sweep flips
 * by its own. */
static int shortest_edge(vmr_mesh *m)
{
    int best = 0;
    double b2 = INFINITY;
    for (int e = 0; e < m->ne; e++) {
        double dx, dy;
        vmr_box_edge_vector(m, e, &dx, &dy);
        if (dx * dx + dy * dy < b2) {
            b2 = dx * dx + dy * dy;
            best = e;
        }
    }
    return best;
}

static vmr_sim *rounding_edge_sim(int *edge, double *thr)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 7);
    vmr_mesh *m = &s->m;
    int e = shortest_edge(m), b = m->eb[e], k;
    double l2 = 0, t = 0;
    for (k = 0; k < 200; k++) {
        double dx, dy;
        vmr_box_edge_vector(m, e, &dx, &dy);
        l2 = dx * dx + dy * dy;
        t = sqrt(l2);
        if (t * t > l2)
            break;
        vmr_sim_move_vertex(s, b, nextafter(m->x[b], INFINITY), m->y[b]);
    }
    print_message("edge %d after %d ulp nudges: l2 = %.17g, sqrt(l2)^2 = %.17g\n", e, k, l2, t * t);
    assert_true(k < 200);
    assert_int_equal(shortest_edge(m), e);
    s->p.t1_threshold = t;
    *edge = e;
    *thr = t;
    return s;
}

static void test_driver_comparisons(void **state)
{
    (void)state;
    int e;
    double thr;
    vmr_sim *s = rounding_edge_sim(&e, &thr);
    vmr_t1_opts len, len2;
    vmr_t1_opts_init(&len, &s->p, VMR_T1_LENGTH);
    vmr_t1_opts_init(&len2, &s->p, VMR_T1_LENGTH2);
    assert_true(len.threshold == thr && len.new_length == s->p.t1_new_length * thr);
    assert_false(vmr_t1_edge_short(&s->m, e, &len));
    assert_true(vmr_t1_edge_short(&s->m, e, &len2));
    vmr_sim *c;
    assert_int_equal(vmr_sim_copy(s, &c), 0);
    /* by length: nothing to flip, on stale and on fresh geometry (the cached lengths) */
    vmr_t1_result r;
    assert_false(s->geom_fresh);
    assert_int_equal(vmr_t1_sweep(s, &len, &r), 0);
    vmr_energy_geometry(s);
    assert_false(s->short_edge);
    assert_int_equal(vmr_t1_sweep(s, &len, &r), 0);
    assert_int_equal(r.flips + r.refused_topology + r.refused_budget, 0);
    /* by squared length: that edge alone, and the stale geometry stays stale */
    assert_int_equal(vmr_t1_sweep(c, &len2, &r), 1);
    assert_int_equal(r.flips, 1);
    assert_int_equal(r.refused_topology + r.refused_budget, 0);
    assert_false(c->geom_fresh);
    double dx, dy;
    vmr_box_edge_vector(&c->m, e, &dx, &dy);
    assert_true(fabs(hypot(dx, dy) - len2.new_length) < 1e-12);
    assert_int_equal(vmr_mesh_check(&c->m), 0);
    vmr_sim_free(&c);
    /* each caller keeps its comparison: the step's stage leaves the edge, the
     * minimiser counts it short (its final count, with no iteration) */
    vmr_sim *d;
    assert_int_equal(vmr_sim_copy(s, &d), 0);
    long t1 = vmr_sim_t1_count(d);
    assert_int_equal(vmr_mesh_t1_apply(d), 0);
    assert_int_equal(vmr_sim_t1_count(d), t1);
    vmr_minimize_opts mo;
    vmr_minimize_opts_default(&mo);
    mo.max_iter = 0;
    vmr_minimize_stats ms;
    assert_int_equal(vmr_sim_minimize_opts(d, &mo, &ms), VMR_ERR_NOCONV);
    assert_int_equal(ms.short_edges, 1);
    vmr_sim_free(&d);
    vmr_sim_free(&s);
}

/* The per-edge budget of the minimiser: an edge at its budget is skipped
 * and counted; a flip counts, and reaching the budget freezes the edge. */
static void test_driver_budget(void **state)
{
    (void)state;
    int e;
    double thr;
    vmr_sim *s = rounding_edge_sim(&e, &thr), *c;
    vmr_mesh *m = &s->m;
    int *count = calloc((size_t)m->ne, sizeof *count), *frozen = calloc((size_t)m->ne, sizeof *frozen);
    int nfrozen = 0;
    vmr_t1_opts o;
    vmr_t1_opts_init(&o, &s->p, VMR_T1_LENGTH2);
    o.count = count;
    o.frozen = frozen;
    o.nfrozen = &nfrozen;
    o.budget = 1;
    vmr_t1_result r;
    assert_int_equal(vmr_sim_copy(s, &c), 0);
    count[e] = 1; /* used up */
    assert_int_equal(vmr_t1_sweep(c, &o, &r), 0);
    assert_int_equal(r.refused_budget, 1);
    assert_int_equal(r.refused_topology, 0);
    assert_int_equal(count[e], 1);
    assert_int_equal(nfrozen, 0);
    vmr_sim_free(&c);
    assert_int_equal(vmr_sim_copy(s, &c), 0);
    count[e] = 0;
    assert_int_equal(vmr_t1_sweep(c, &o, &r), 1);
    assert_int_equal(r.refused_budget, 0);
    assert_int_equal(count[e], 1);
    assert_int_equal(nfrozen, 1);
    assert_int_equal(frozen[0], e);
    vmr_sim_free(&c);
    /* budget 0: no limit, counted but never frozen */
    count[e] = 5;
    nfrozen = 0;
    o.budget = 0;
    assert_int_equal(vmr_t1_sweep(s, &o, &r), 1);
    assert_int_equal(count[e], 6);
    assert_int_equal(nfrozen, 0);
    free(count);
    free(frozen);
    vmr_sim_free(&s);
}

/* The geometry pass's cell areas and perimeters (the 4-lane kernel at the
 * AVX2 level and above, src/geometry.c) are those of the scalar loop bit for
 * bit, in a tissue whose groups of four cells mix side counts, some cells
 * of more than VMR_CELL_SLOTS sides (the padded side lists) among them:
 * cells are grown one side at a time by flipping the edges that leave their
 * corners, then the geometry is compared with the loop written out here. */
static void test_cells_many_sides(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 8);
    vmr_mesh *m = &s->m;
    int grown = 0, big = 0;
    for (int c = 1; c < m->nc; c += 9) {
        int target = 7 + c % 5; /* 7 to 11 sides */
        for (int tries = 0; m->cn[c] < target && tries < 40; tries++) {
            int k = tries % m->cn[c], v = vmr_he_start(m, m->che[c * VMR_MS + k]), flipped = 0;
            for (int j = 0; j < 3 && !flipped; j++) {
                int e = m->ve[3 * v + j];
                if (m->ecl[e] != c && m->ecr[e] != c)
                    flipped = vmr_mesh_t1_flip(m, e, 0.05, NULL, NULL) == 0;
            }
        }
        grown += m->cn[c] >= target;
        big += m->cn[c] > VMR_CELL_SLOTS;
    }
    assert_int_equal(vmr_mesh_check(m), 0);
    int hist[VMR_MS + 1] = {0};
    for (int c = 0; c < m->nc; c++)
        hist[m->cn[c]]++;
    print_message("%d cells grown, %d of more than %d sides; %d of 4, %d of 9 sides\n", grown, big,
                  VMR_CELL_SLOTS, hist[4], hist[9]);
    assert_true(big >= 3);
    vmr_energy_geometry(s);
    for (int c = 0; c < m->nc; c++) {
        double rx = 0.0, ry = 0.0, a2 = 0.0, p = 0.0;
        for (int k = 0; k < m->cn[c]; k++) {
            int e = m->cse[c * VMR_MS + k];
            double sg = m->css[c * VMR_MS + k], dx = sg * m->ex[e], dy = sg * m->ey[e];
            a2 += rx * dy - ry * dx;
            rx += dx;
            ry += dy;
            p += m->el[e];
        }
        double a = 0.5 * a2;
        assert_memory_equal(&a, &m->area[c], sizeof a);
        assert_memory_equal(&p, &m->perim[c], sizeof p);
    }
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_voronoi_counts),
        cmocka_unit_test(test_single_flip),
        cmocka_unit_test(test_triangle_refused),
        cmocka_unit_test(test_refused_counted),
        cmocka_unit_test(test_sheared_invariants),
        cmocka_unit_test(test_local_geometry_update),
        cmocka_unit_test(test_cells_many_sides),
        cmocka_unit_test(test_self_intersecting),
        cmocka_unit_test(test_driver_comparisons),
        cmocka_unit_test(test_driver_budget),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
