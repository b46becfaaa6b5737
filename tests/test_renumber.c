/* dynamics.renumber_every (src/sim.c, src/mesh.c): renumbering vertices and
 * edges keeps the tissue (positions permuted, the same cells, energy and
 * topology) and is a fixed point once done; runs with it resume and run on
 * threads to the same bits, for the passive and the AOUP model. */
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "core.h"
#include "parallel.h"

static vmr_sim *sheared(int N, long renumber_every, int aoup)
{
    vmr_sim *s = vmr_test_sim(N, 3.9, 5);
    long it;
    vmr_sim_minimize(s, 1e-8, 20000, &it);
    vmr_params p = *vmr_sim_params(s);
    p.T = 2e-3;
    p.rate = 0.05;
    p.renumber_every = renumber_every;
    if (aoup) {
        p.active_model = VMR_ACTIVE_AOUP;
        p.active_T = 1e-3;
        p.active_tau = 2.0;
    }
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    return s;
}

/* Mean distance in memory between a cell and the vertices it reaches, in
 * vertex numbers (two vertices per cell): what the renumbering makes small. */
static double spread(const vmr_mesh *m)
{
    double sum = 0.0;
    long n = 0;
    for (int c = 0; c < m->nc; c++)
        for (int k = 0; k < m->cn[c]; k++) {
            int v = vmr_he_start(m, m->che[c * VMR_MS + k]);
            sum += abs(v - 2 * c);
            n++;
        }
    return sum / (double)n;
}

static void test_renumber_keeps_the_tissue(void **state)
{
    (void)state;
    vmr_sim *s = sheared(400, 0, 0);
    assert_int_equal(vmr_sim_run(s, 1500), 0); /* T1s scramble the numbers */
    assert_true(vmr_sim_t1_count(s) > 20);
    vmr_mesh *m = &s->m;
    int nv = m->nv, ne = m->ne;
    double *x0 = malloc(nv * sizeof *x0), *y0 = malloc(nv * sizeof *y0);
    memcpy(x0, m->x, nv * sizeof *x0);
    memcpy(y0, m->y, nv * sizeof *y0);
    double e0 = vmr_sim_energy(s);
    double area0[400], perim0[400];
    memcpy(area0, m->area, sizeof area0);
    memcpy(perim0, m->perim, sizeof perim0);
    double before = spread(m);
    int *vmap = malloc(nv * sizeof *vmap);
    assert_int_equal(vmr_mesh_renumber_map(m, vmap), 0);
    assert_int_equal(vmr_mesh_order_all(m), 0);
    s->geom_fresh = 0;
    assert_int_equal(vmr_mesh_check(m), 0);
    assert_int_equal(m->ne, ne);
    /* a permutation, carrying the positions */
    char *seen = calloc(nv, 1);
    for (int v = 0; v < nv; v++) {
        assert_true(vmap[v] >= 0 && vmap[v] < nv && !seen[vmap[v]]);
        seen[vmap[v]] = 1;
        assert_true(m->x[vmap[v]] == x0[v] && m->y[vmap[v]] == y0[v]);
    }
    /* the cells' geometry and the energy (a sum over cells) keep their bits */
    assert_true(vmr_sim_energy(s) == e0);
    assert_memory_equal(m->area, area0, sizeof area0);
    assert_memory_equal(m->perim, perim0, sizeof perim0);
    assert_true(spread(m) < before);
    /* done once, it is a fixed point */
    assert_int_equal(vmr_mesh_renumber_map(m, vmap), 0);
    for (int v = 0; v < nv; v++)
        assert_int_equal(vmap[v], v);
    free(seen);
    free(vmap);
    free(x0);
    free(y0);
    vmr_sim_free(&s);
}

/* The AOUP force of a vertex (state) follows the vertex to its new number. */
static void test_active_state_follows(void **state)
{
    (void)state;
    vmr_sim *s = sheared(400, 0, 1);
    assert_int_equal(vmr_sim_run(s, 1500), 0);
    int nv = s->m.nv;
    assert_non_null(s->act.ex);
    double *ex0 = malloc(2 * nv * sizeof *ex0);
    memcpy(ex0, s->act.ex, 2 * nv * sizeof *ex0);
    int *vmap = malloc(nv * sizeof *vmap), moved = 0;
    assert_int_equal(vmr_mesh_renumber_map(&s->m, vmap), 0);
    assert_int_equal(vmr_mesh_order_all(&s->m), 0);
    assert_int_equal(vmr_active_renumber(s, vmap), 0);
    for (int v = 0; v < nv; v++) {
        moved += vmap[v] != v;
        assert_true(s->act.ex[vmap[v]] == ex0[v] && s->act.ey[vmap[v]] == ex0[nv + v]);
    }
    assert_true(moved > 0);
    assert_int_equal(s->act.cache_step, -1);
    free(vmap);
    free(ex0);
    vmr_sim_free(&s);
}

/* The renumbering keeps the positions' arrays in place: the pointers a
 * caller holds (vmr_sim_x, vmr_sim_y; the Python extension's zero-copy "live
 * views" of them) stay valid across the steps that renumber and show the
 * new order. */
static void test_arrays_stay_in_place(void **state)
{
    (void)state;
    vmr_sim *s = sheared(100, 10, 0);
    const double *x = vmr_sim_x(s), *y = vmr_sim_y(s);
    double x0 = x[7], y0 = y[7];
    assert_int_equal(vmr_sim_run(s, 25), 0); /* renumbered at steps 0, 10 and 20 */
    /* the public views (vmr_sim_x, vmr_sim_y) stay where they were and show
     * the current positions; the scratch of vmr_sim_geometry may move
     * (include/vmrheo/force.h) */
    assert_ptr_equal(vmr_sim_x(s), x);
    assert_ptr_equal(vmr_sim_y(s), y);
    assert_true(x[7] != x0 || y[7] != y0);
    assert_int_equal(vmr_mesh_check(&s->m), 0);
    vmr_sim_free(&s);
}

static void assert_same(vmr_sim *a, vmr_sim *b)
{
    int nv = vmr_sim_nverts(a);
    assert_int_equal(nv, vmr_sim_nverts(b));
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), nv * sizeof(double));
    assert_int_equal(vmr_sim_t1_count(a), vmr_sim_t1_count(b));
}

/* 600 steps renumbered every 100: in one go, split through a saved state at
 * step 250, and on 2 threads give the same bits; without renumbering the run
 * is another realisation (the noise follows the numbers). */
static void resume_and_threads(int aoup)
{
    vmr_par_min_vertices = 0;
    vmr_par_tune = 0;
    vmr_sim *s0 = sheared(400, 100, aoup), *a, *b, *c, *plain;
    assert_int_equal(vmr_sim_copy(s0, &a), 0);
    assert_int_equal(vmr_sim_run(a, 600), 0);
    assert_int_equal(vmr_mesh_check(&a->m), 0);
    assert_int_equal(vmr_sim_copy(s0, &b), 0);
    assert_int_equal(vmr_sim_run(b, 250), 0);
    vmr_sim *saved = b;
    b = vmr_test_reload(saved);
    assert_non_null(b);
    vmr_sim_free(&saved);
    assert_int_equal(vmr_sim_params(b)->renumber_every, 100); /* the state keeps it */
    assert_int_equal(vmr_sim_run(b, 350), 0);
    assert_same(a, b);
    assert_int_equal(vmr_sim_copy(s0, &c), 0);
    vmr_sim_set_threads(c, 2);
    assert_int_equal(vmr_sim_run(c, 600), 0);
    assert_same(a, c);
    assert_int_equal(vmr_sim_copy(s0, &plain), 0);
    vmr_params p = *vmr_sim_params(plain);
    p.renumber_every = 0;
    assert_int_equal(vmr_sim_set_params(plain, &p), 0);
    assert_int_equal(vmr_sim_run(plain, 600), 0);
    assert_true(memcmp(vmr_sim_x(a), vmr_sim_x(plain), vmr_sim_nverts(a) * sizeof(double)) != 0);
    vmr_sim_free(&s0);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&c);
    vmr_sim_free(&plain);
    vmr_par_min_vertices = VMR_PAR_MIN_VERTICES;
    vmr_par_tune = 1;
}

static void test_resume_and_threads(void **state)
{
    (void)state;
    resume_and_threads(0);
}

static void test_resume_and_threads_aoup(void **state)
{
    (void)state;
    resume_and_threads(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_renumber_keeps_the_tissue),
        cmocka_unit_test(test_active_state_follows),
        cmocka_unit_test(test_arrays_stay_in_place),
        cmocka_unit_test(test_resume_and_threads),
        cmocka_unit_test(test_resume_and_threads_aoup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
