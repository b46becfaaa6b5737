/* The preparation protocol through its public API (vmrheo/prepare.h): the
 * options do what they claim, a stop request stops it, and the noise
 * streams keep their values. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/prepare.h"

static void small_params(vmr_params *p)
{
    vmr_params_default(p);
    p->N = 36;
    p->seed = 7;
}

static void small_opts(vmr_prepare_opts *o)
{
    vmr_prepare_opts_default(o);
    o->time_hot = 2.0;
}

/* The stream ids are part of every recorded result: they must not move. */
static void test_stream_values(void **state)
{
    (void)state;
    assert_int_equal(VMR_STREAM_RUN, 1);
    assert_int_equal(VMR_STREAM_TESSELLATION, 2);
    assert_int_equal(VMR_STREAM_PREPARE, 3);
    assert_int_equal(VMR_STREAM_POINT_BASE, 16);
}

/* A converged preparation: force balance, clock at zero, the run's stream,
 * the run's parameters, the hot run's length as asked. */
static void test_prepare_converges(void **state)
{
    (void)state;
    vmr_params p;
    small_params(&p);
    p.T = 3e-3;
    vmr_prepare_opts o;
    small_opts(&o);
    vmr_sim *s = NULL;
    vmr_prepare_stats st;
    assert_int_equal(vmr_prepare(&p, &o, &s, &st), 0);
    assert_non_null(s);
    assert_int_equal(st.converged, 1);
    assert_string_equal(st.noconv_detail, "");
    assert_int_equal(st.hot_steps, (long)llround(o.time_hot / p.dt));
    assert_true(st.max_force < o.minimize.ftol);
    assert_true(st.fire_iterations > 0);
    assert_int_equal(vmr_sim_prep_status(s), VMR_PREP_CONVERGED);
    assert_int_equal(vmr_sim_step_count(s), 0);
    assert_true(vmr_sim_time(s) == 0.0 && vmr_sim_strain(s) == 0.0);
    assert_int_equal(vmr_sim_noise_stream(s), VMR_STREAM_RUN);
    /* the production parameters, not the hot run's */
    assert_true(vmr_sim_params(s)->T == p.T);
    assert_true(fabs(vmr_sim_energy(s) - st.energy) <= 1e-12 * fabs(st.energy));
    vmr_sim_free(&s);
}

/* The options change what they claim: a hot run of another temperature or
 * length gives another tissue, no hot run gives none, an iteration limit
 * too small leaves the tissue unconverged (returned, marked, explained),
 * and FIRE 2.0 takes another path than FIRE. */
static void test_options_matter(void **state)
{
    (void)state;
    vmr_params p;
    small_params(&p);
    vmr_prepare_opts o;
    small_opts(&o);
    vmr_sim *a = NULL, *b = NULL;
    vmr_prepare_stats sa, sb;
    assert_int_equal(vmr_prepare(&p, &o, &a, &sa), 0);

    o.T_hot = 0.3;
    assert_int_equal(vmr_prepare(&p, &o, &b, &sb), 0);
    assert_true(sa.energy != sb.energy);
    vmr_sim_free(&b);

    small_opts(&o);
    o.time_hot = 0;
    assert_int_equal(vmr_prepare(&p, &o, &b, &sb), 0);
    assert_int_equal(sb.hot_steps, 0);
    assert_true(sa.energy != sb.energy);
    vmr_sim_free(&b);

    small_opts(&o);
    o.minimize.algorithm = VMR_MIN_FIRE2;
    assert_int_equal(vmr_prepare(&p, &o, &b, &sb), 0);
    assert_int_equal(sb.converged, 1);
    assert_true(sb.fire_iterations != sa.fire_iterations);
    vmr_sim_free(&b);

    small_opts(&o);
    o.minimize.max_iter = 3;
    assert_int_equal(vmr_prepare(&p, &o, &b, &sb), 0);
    assert_int_equal(sb.converged, 0);
    assert_true(sb.fire_iterations <= 3 * o.minimize.t1_rounds);
    assert_true(strlen(sb.noconv_detail) > 0);
    assert_true(sb.max_force >= o.minimize.ftol);
    assert_int_equal(vmr_sim_prep_status(b), VMR_PREP_UNCONVERGED);
    vmr_sim_free(&b);
    vmr_sim_free(&a);
}

static int polls;
static int stop_after_100(void *user)
{
    (void)user;
    return ++polls > 100;
}

/* A stop request ends the preparation in its hot run: no simulation. */
static void test_stop(void **state)
{
    (void)state;
    vmr_params p;
    small_params(&p);
    vmr_prepare_opts o;
    small_opts(&o);
    o.time_hot = 1e4;
    o.stop = stop_after_100;
    polls = 0;
    vmr_sim *s = NULL;
    vmr_prepare_stats st;
    assert_int_equal(vmr_prepare(&p, &o, &s, &st), VMR_ERR_INTERRUPTED);
    assert_null(s);
    assert_string_equal(st.phase, "hot run");
    assert_true(polls > 100 && polls < 200);
}

/* a and b serialize to the same bytes (the whole state); both are freed */
static void assert_same_then_free(vmr_sim **a, vmr_sim **b)
{
    unsigned char *ba, *bb;
    size_t la, lb;
    assert_int_equal(vmr_sim_serialize(*a, &ba, &la), 0);
    assert_int_equal(vmr_sim_serialize(*b, &bb, &lb), 0);
    assert_int_equal(la, lb);
    assert_memory_equal(ba, bb, la);
    free(ba);
    free(bb);
    vmr_sim_free(a);
    vmr_sim_free(b);
}

/* The same parameters and options give the same tissue, bit for bit. */
static void test_reproducible(void **state)
{
    (void)state;
    vmr_params p;
    small_params(&p);
    vmr_prepare_opts o;
    small_opts(&o);
    vmr_sim *a = NULL, *b = NULL;
    assert_int_equal(vmr_prepare(&p, &o, &a, NULL), 0);
    assert_int_equal(vmr_prepare(&p, &o, &b, NULL), 0);
    assert_same_then_free(&a, &b);
}

/* The progress callback: hot-run reports count its steps up to its length
 * with an ETA, then FIRE reports count iterations with max |F|; the last
 * report is the end of the minimisation; and reporting changes no bit. */
typedef struct {
    int n_hot, n_fire, bad;
    long last_done;
    const char *last_phase;
    double last_force, last_wall;
} progress_log;

static void on_progress(const vmr_prepare_progress *pr, void *user)
{
    progress_log *g = user;
    int hot = strcmp(pr->phase, "hot run") == 0;
    if (hot) {
        g->n_hot++;
        if (g->n_fire > 0 || pr->done > pr->total || pr->done < g->last_done || !isnan(pr->max_force))
            g->bad++;
    } else {
        if (strcmp(pr->phase, "FIRE minimisation") != 0)
            g->bad++;
        if (g->n_fire > 0 && pr->done < g->last_done)
            g->bad++;
        g->n_fire++;
    }
    if (pr->wall < g->last_wall)
        g->bad++;
    g->last_done = pr->done;
    g->last_phase = pr->phase;
    g->last_force = pr->max_force;
    g->last_wall = pr->wall;
}

static void test_progress(void **state)
{
    (void)state;
    vmr_params p;
    small_params(&p);
    vmr_prepare_opts o;
    small_opts(&o);
    vmr_sim *a = NULL, *b = NULL;
    vmr_prepare_stats sa, sb;
    assert_int_equal(vmr_prepare(&p, &o, &a, &sa), 0);
    progress_log g = {0, 0, 0, 0, NULL, 0.0, 0.0};
    o.progress = on_progress;
    o.progress_user = &g;
    o.progress_every = 0.0; /* every 16th poll */
    assert_int_equal(vmr_prepare(&p, &o, &b, &sb), 0);
    assert_int_equal(g.bad, 0);
    assert_true(g.n_hot >= (int)(sa.hot_steps / 16) - 1);
    assert_true(g.n_fire >= 2);
    assert_string_equal(g.last_phase, "FIRE minimisation");
    assert_int_equal(g.last_done, sb.fire_iterations);
    assert_true(g.last_force == sb.max_force && g.last_force < o.minimize.ftol);
    assert_true(g.last_wall <= sb.wall + 1e-9 && sb.hot_wall <= sb.wall && sb.hot_wall > 0.0);
    assert_same_then_free(&a, &b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stream_values), cmocka_unit_test(test_prepare_converges),
        cmocka_unit_test(test_options_matter), cmocka_unit_test(test_stop), cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_progress),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
