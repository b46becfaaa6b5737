/* The relaxation measurement protocol (vmr_relax_measure, vmr_relax_table_run). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/relax.h"
#include "vmrheo/io.h"

static vmr_params small_params(double p0, double T, uint64_t seed)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = p0;
    p.T = T;
    p.rate = 0;
    p.seed = seed;
    return p;
}

static vmr_relax_opts short_opts(void)
{
    vmr_relax_opts o;
    vmr_relax_opts_default(&o);
    o.equilibrate = 5;
    o.time = 40;
    o.nlags = 12;
    o.max_origins = 8;
    return o;
}

static void test_opts(void **state)
{
    (void)state;
    vmr_relax_opts o;
    vmr_relax_opts_default(&o);
    /* the defaults of `vmrheo relax` (docs/config.md, [relax]) */
    assert_true(o.equilibrate == 100 && o.time == 1000 && o.sample_every == 10 && o.max_samples == 20000);
    assert_true(o.cutoff == 0.3 && o.centre == VMR_CENTRE_VERTICES && o.nlags == 40 && o.max_origins == 64);
    assert_true(o.tau_level == 1.0 / 3.0 && o.stop == NULL);
    assert_int_equal(vmr_relax_opts_check(&o), 0);
    vmr_relax_opts b = o;
    b.time = 0;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "time"));
    b = o;
    b.equilibrate = NAN;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "equilibrate"));
    b = o;
    b.cutoff = -1;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "cutoff"));
    b = o;
    b.centre = 7;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    b = o;
    b.max_samples = 1;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "max_samples"));
    b = o;
    b.tau_level = 1;
    assert_int_equal(vmr_relax_opts_check(&b), VMR_ERR_INVALID);
    /* a bad option is refused before the tissue is touched */
    vmr_params p = small_params(3.9, 0, 1);
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    b = o;
    b.nlags = 1;
    vmr_relax_curve c;
    assert_int_equal(vmr_relax_measure(s, &b, &c), VMR_ERR_INVALID);
    assert_int_equal(c.n, 0);
    assert_null(c.t);
    assert_int_equal(vmr_sim_step_count(s), 0);
    vmr_sim_free(&s);
}

/* At T = 0 a minimised tissue stays where it is: Q = 1 at every lag, no
 * displacement, tau not reached. */
static void test_cold_tissue_stays(void **state)
{
    (void)state;
    vmr_params p = small_params(3.7, 0, 3);
    vmr_sim *s = NULL;
    assert_int_equal(vmr_relax_prepare_default(&p, &s, NULL), 0);
    assert_int_equal(vmr_sim_step_count(s), 0);
    vmr_relax_opts o = short_opts();
    o.time = 20;
    vmr_relax_curve c;
    assert_int_equal(vmr_relax_measure(s, &o, &c), 0);
    assert_true(c.n >= 8);
    assert_true(c.t[0] == 0 && c.Q[0] == 1 && c.msd[0] == 0);
    for (int k = 1; k < c.n; k++) {
        assert_true(c.t[k] > c.t[k - 1]);
        assert_true(c.Q[k] == 1.0);
        assert_true(c.msd[k] < 1e-12);
    }
    assert_true(fabs(c.t[c.n - 1] - 20) < 1e-9);
    assert_true(isnan(c.tau));
    /* equilibrate + time were run */
    assert_true(fabs(vmr_sim_time(s) - 25) < 1e-9);
    assert_int_equal(c.samples, (int)(llround(20 / p.dt) / o.sample_every) + 1);
    vmr_relax_curve_free(&c);
    assert_null(c.Q);
    vmr_sim_free(&s);
}

/* A hot fluid tissue decorrelates: Q falls below 1/3 within the record, the
 * MSD grows, and tau is where Q crosses 1/3. */
static void test_hot_tissue_decorrelates(void **state)
{
    (void)state;
    vmr_params p = small_params(4.2, 2e-2, 7);
    vmr_sim *s = NULL;
    assert_int_equal(vmr_relax_prepare_default(&p, &s, NULL), 0);
    vmr_relax_opts o = short_opts();
    vmr_relax_curve c;
    assert_int_equal(vmr_relax_measure(s, &o, &c), 0);
    print_message("hot: Q(%g) = %g, msd = %g, tau = %g\n", c.t[c.n - 1], c.Q[c.n - 1], c.msd[c.n - 1], c.tau);
    assert_true(c.Q[c.n - 1] < 1.0 / 3.0);
    assert_true(c.msd[c.n - 1] > 10 * c.msd[1] && c.msd[1] > 0);
    assert_true(isfinite(c.tau) && c.tau > 0 && c.tau < o.time);
    assert_true(c.tau == vmr_relax_tau(c.t, c.Q, c.n, 1.0 / 3.0));
    vmr_relax_curve_free(&c);
    vmr_sim_free(&s);
}

/* vmr_relax_measure is the recorder driven by hand, bit for bit; widening
 * the sample spacing to max_samples keeps the record within bounds. */
static void test_measure_is_the_recorder(void **state)
{
    (void)state;
    vmr_params p = small_params(4.1, 2e-2, 11);
    vmr_sim *a = NULL, *b = NULL;
    assert_int_equal(vmr_relax_prepare_default(&p, &a, NULL), 0);
    assert_int_equal(vmr_sim_copy(a, &b), 0);
    vmr_relax_opts o = short_opts();
    o.max_samples = 50; /* 4000 steps / 10 would be 401 samples */
    vmr_relax_curve c;
    assert_int_equal(vmr_relax_measure(a, &o, &c), 0);
    long steps = llround(o.time / p.dt), every = (steps + o.max_samples - 2) / (o.max_samples - 1);
    int ns = (int)(steps / every) + 1;
    assert_true(ns <= o.max_samples);
    assert_int_equal(c.samples, ns);
    assert_int_equal(c.sample_every, every);
    assert_int_equal(vmr_sim_run(b, llround(o.equilibrate / p.dt)), 0);
    vmr_relax *r = NULL;
    assert_int_equal(vmr_relax_create(p.N, ns, o.centre, &r), 0);
    double t0 = vmr_sim_time(b);
    for (int k = 0; k < ns; k++) {
        if (k)
            assert_int_equal(vmr_sim_run(b, every), 0);
        assert_int_equal(vmr_relax_sample(r, b, vmr_sim_time(b) - t0), 0);
    }
    double t[12], Q[12], msd[12];
    int n = 0;
    assert_int_equal(vmr_relax_compute(r, o.cutoff, o.nlags, o.max_origins, t, Q, msd, &n), 0);
    assert_int_equal(n, c.n);
    assert_memory_equal(t, c.t, (size_t)n * sizeof *t);
    assert_memory_equal(Q, c.Q, (size_t)n * sizeof *Q);
    assert_memory_equal(msd, c.msd, (size_t)n * sizeof *msd);
    vmr_relax_free(&r);
    vmr_relax_curve_free(&c);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
}

typedef struct progress_log {
    int calls, rows;
    double last_tau;
} progress_log;

static void count_progress(int ip0, double p0, int run, int runs, const vmr_relax_row *row, void *user)
{
    progress_log *g = user;
    g->calls++;
    if (row) {
        assert_int_equal(run, runs);
        assert_true(row->p0 == p0);
        g->rows++;
        g->last_tau = row->tau;
    }
}

static int same_row(const vmr_relax_row *x, const vmr_relax_row *y)
{
    size_t n = (size_t)x->n * sizeof(double);
    return x->p0 == y->p0 && x->n == y->n && x->runs == y->runs && x->runs_reached == y->runs_reached &&
           !memcmp(&x->tau, &y->tau, sizeof x->tau) && !memcmp(&x->tau_err, &y->tau_err, sizeof x->tau) &&
           !memcmp(x->t, y->t, n) && !memcmp(x->Q, y->Q, n) && !memcmp(x->Q_err, y->Q_err, n) &&
           !memcmp(x->msd, y->msd, n) && !memcmp(x->msd_err, y->msd_err, n);
}

/* A table of two p0 is the two one-p0 tables; a row is the mean and standard
 * error of its runs, each run the protocol on the tissue of seed + k. */
static void test_table_rows(void **state)
{
    (void)state;
    vmr_params p = small_params(3.9, 2e-2, 5);
    vmr_relax_opts o = short_opts();
    const double p0s[2] = {4.1, 4.2};
    vmr_relax_table both, one[2];
    progress_log g = {0};
    assert_int_equal(vmr_relax_table_run(&p, p0s, 2, 2, &o, NULL, count_progress, &g, &both), 0);
    assert_int_equal(both.nrows, 2);
    assert_int_equal(g.calls, 2 * (2 + 1));
    assert_int_equal(g.rows, 2);
    assert_true(both.T == p.T && both.opts.time == o.time);
    for (int a = 0; a < 2; a++) {
        assert_int_equal(vmr_relax_table_run(&p, &p0s[a], 1, 2, &o, NULL, NULL, NULL, &one[a]), 0);
        assert_int_equal(one[a].nrows, 1);
        assert_true(same_row(&both.rows[a], &one[a].rows[0]));
    }
    /* row 1 by hand: the two runs at p0 = 4.2, seeds 5 and 6 */
    vmr_relax_curve c[2];
    for (int k = 0; k < 2; k++) {
        vmr_params q = p;
        q.p0 = 4.2;
        q.seed = p.seed + (uint64_t)k;
        vmr_sim *s = NULL;
        assert_int_equal(vmr_relax_prepare_default(&q, &s, NULL), 0);
        assert_int_equal(vmr_relax_measure(s, &o, &c[k]), 0);
        vmr_sim_free(&s);
    }
    const vmr_relax_row *w = &both.rows[1];
    assert_int_equal(w->n, c[0].n < c[1].n ? c[0].n : c[1].n);
    for (int j = 0; j < w->n; j++) {
        double m = (c[0].Q[j] + c[1].Q[j]) / 2, e = fabs(c[0].Q[j] - c[1].Q[j]) / 2;
        assert_true(fabs(w->Q[j] - m) < 1e-14);
        assert_true(fabs(w->Q_err[j] - e) < 1e-12);
        m = (c[0].msd[j] + c[1].msd[j]) / 2;
        assert_true(fabs(w->msd[j] - m) <= 1e-14 * m);
    }
    int reached = isfinite(c[0].tau) + isfinite(c[1].tau);
    assert_int_equal(w->runs_reached, reached);
    if (reached == 2)
        assert_true(fabs(w->tau - (c[0].tau + c[1].tau) / 2) < 1e-9 * w->tau);
    assert_true(memcmp(&g.last_tau, &w->tau, sizeof w->tau) == 0);
    vmr_relax_curve_free(&c[0]);
    vmr_relax_curve_free(&c[1]);

    /* the tables on disk: one line per lag and p0, one per p0 */
    char *dir = vmr_test_tmpdir("relax_protocol");
    char po[600], pt[600];
    snprintf(po, sizeof po, "%s/overlap.csv", dir);
    snprintf(pt, sizeof pt, "%s/relax.csv", dir);
    assert_int_equal(vmr_relax_table_write_csv(&both, po, pt), 0);
    unsigned char *data = NULL;
    size_t len = 0;
    assert_int_equal(vmr_read_file(pt, &data, &len), 0);
    int lines = 0;
    for (size_t i = 0; i < len; i++)
        lines += data[i] == '\n';
    assert_int_equal(lines, 1 + 2);
    const char *head = "p0,T,tau,tau_err,runs,runs_reached,cutoff,time\n4.1,0.02,";
    assert_true(len > strlen(head) && !memcmp(data, head, strlen(head)));
    free(data);
    assert_int_equal(vmr_read_file(po, &data, &len), 0);
    lines = 0;
    for (size_t i = 0; i < len; i++)
        lines += data[i] == '\n';
    assert_int_equal(lines, 1 + both.rows[0].n + both.rows[1].n);
    free(data);

    vmr_relax_table_free(&both);
    vmr_relax_table_free(&one[0]);
    vmr_relax_table_free(&one[1]);
    assert_int_equal(both.nrows, 0);
    assert_null(both.rows);
}

static int fail_second(const vmr_params *p, vmr_sim **out, void *user)
{
    int *n = user;
    if ((*n)++ == 1) {
        *out = NULL;
        return VMR_ERR_GEOMETRY;
    }
    return vmr_relax_prepare_default(p, out, NULL);
}

static int stop_now(void *user)
{
    int *n = user;
    return ++*n >= 3;
}

/* A failed preparation or a stop ends the table with that status and nothing in it. */
static void test_table_failures(void **state)
{
    (void)state;
    vmr_params p = small_params(4.2, 2e-2, 5);
    vmr_relax_opts o = short_opts();
    o.time = 5;
    vmr_relax_table t;
    int n = 0;
    assert_int_equal(vmr_relax_table_run(&p, NULL, 0, 3, &o, fail_second, NULL, &n, &t), VMR_ERR_GEOMETRY);
    assert_int_equal(n, 2);
    assert_int_equal(t.nrows, 0);
    assert_null(t.rows);
    int polls = 0;
    o.stop = stop_now;
    o.stop_user = &polls;
    assert_int_equal(vmr_relax_table_run(&p, NULL, 0, 2, &o, NULL, NULL, NULL, &t), VMR_ERR_INTERRUPTED);
    assert_int_equal(polls, 3);
    assert_int_equal(t.nrows, 0);
    o.stop = NULL;
    assert_int_equal(vmr_relax_table_run(&p, NULL, 0, 0, &o, NULL, NULL, NULL, &t), VMR_ERR_INVALID);
    /* no p0 list: the parameters' own p0 */
    assert_int_equal(vmr_relax_table_run(&p, NULL, 0, 1, &o, NULL, NULL, NULL, &t), 0);
    assert_int_equal(t.nrows, 1);
    assert_true(t.rows[0].p0 == 4.2 && t.rows[0].runs == 1 && isnan(t.rows[0].Q_err[1]));
    vmr_relax_table_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_opts),
        cmocka_unit_test(test_cold_tissue_stays),
        cmocka_unit_test(test_hot_tissue_decorrelates),
        cmocka_unit_test(test_measure_is_the_recorder),
        cmocka_unit_test(test_table_rows),
        cmocka_unit_test(test_table_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
