/* The checkpointed run segment through its public API (vmrheo/segment.h):
 * a segment stopped and resumed ends bit for bit where an uninterrupted one
 * ends (state, time series, observer sums), and a resume that cannot be
 * exact is refused. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/io.h"
#include "vmrheo/prepare.h"
#include "vmrheo/segment.h"

static vmr_sim *prepared(void)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.T = 5e-3;
    p.rate = 5e-3;
    vmr_prepare_opts o;
    vmr_prepare_opts_default(&o);
    o.time_hot = 2.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, &o, &s, NULL), 0);
    return s;
}

/* An observer with state: the sum of sigma_xy over the rows it saw. */
typedef struct {
    long rows;
    double sum;
} summer;

static int on_row(vmr_sim *s, double strain, void *user)
{
    summer *m = user;
    vmr_observables ob;
    vmr_sim_observe(s, &ob);
    m->rows++;
    m->sum += ob.sigma_xy;
    (void)strain;
    return 0;
}

static char *save(void *user)
{
    summer *m = user;
    char *t = malloc(64);
    snprintf(t, 64, "%ld %.17g", m->rows, m->sum);
    return t;
}

static int load(void *user, const char *text)
{
    summer *m = user;
    return sscanf(text, "%ld %lg", &m->rows, &m->sum) == 2 ? 0 : -1;
}

static long polls, stop_at;
static int stop_cb(void *user)
{
    (void)user;
    return ++polls > stop_at;
}

static unsigned char *slurp(const char *dir, const char *name, size_t *len)
{
    char p[700];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    unsigned char *b = NULL;
    if (vmr_read_file(p, &b, len) != 0)
        return NULL;
    return b;
}

static void files_equal(const char *a, const char *b, const char *name)
{
    size_t la, lb;
    unsigned char *x = slurp(a, name, &la), *y = slurp(b, name, &lb);
    assert_non_null(x);
    assert_non_null(y);
    assert_int_equal(la, lb);
    assert_memory_equal(x, y, la);
    free(x);
    free(y);
}

static void opts(vmr_segment_opts *o, const vmr_segment_hooks *h)
{
    vmr_segment_opts_default(o);
    o->steps = 3000;
    o->output_every = 50;
    o->checkpoint_steps = 500;
    o->checkpoint_wall = 0;
    o->check_every = 1000;
    o->meta = "my meta";
    o->hooks = h;
}

/* Stopped once at step ~1234 and resumed: the same final.state and
 * timeseries.csv bytes, the same series in the result and the same observer
 * sums as one uninterrupted segment. */
static void test_split_equals_straight(void **state)
{
    (void)state;
    vmr_sim *base = prepared();
    char *da = vmr_test_tmpdir("seg_a"), *db = vmr_test_tmpdir("seg_b");
    summer ma = {0, 0}, mb = {0, 0};
    vmr_segment_hooks ha = {on_row, save, load, &ma}, hb = {on_row, save, load, &mb};
    vmr_segment_opts o;
    vmr_segment_result ra, rb;

    vmr_sim *a = NULL;
    assert_int_equal(vmr_sim_copy(base, &a), 0);
    opts(&o, &ha);
    assert_int_equal(vmr_segment_run(&a, da, &o, 0, NULL, &ra), 0);
    assert_int_equal(ra.steps, 3000);
    assert_int_equal(ra.n, 3000 / 50 + 1);
    assert_int_equal(ma.rows, ra.n);
    assert_false(vmr_segment_has_checkpoint(da));

    vmr_sim *b = NULL;
    assert_int_equal(vmr_sim_copy(base, &b), 0);
    opts(&o, &hb);
    o.stop = stop_cb;
    polls = 0;
    stop_at = 1234;
    assert_int_equal(vmr_segment_run(&b, db, &o, 0, NULL, &rb), VMR_ERR_INTERRUPTED);
    assert_int_equal(rb.interrupted, 1);
    assert_int_equal(rb.steps, 1234);
    assert_true(vmr_segment_has_checkpoint(db));
    vmr_segment_result_free(&rb);
    vmr_sim_free(&b);
    /* the observer starts over empty: its sums come from the checkpoint */
    mb.rows = 0;
    mb.sum = 0;
    o.stop = NULL;
    char *meta = NULL;
    assert_int_equal(vmr_segment_run(&b, db, &o, 1, &meta, &rb), 0);
    assert_non_null(b);
    assert_string_equal(meta, "my meta");
    free(meta);
    assert_int_equal(rb.resumed, 1);
    assert_int_equal(rb.steps, 3000 - 1234);
    assert_false(vmr_segment_has_checkpoint(db));

    files_equal(da, db, "final.state");
    files_equal(da, db, "timeseries.csv");
    assert_int_equal(ra.n, rb.n);
    assert_memory_equal(ra.sigma, rb.sigma, (size_t)ra.n * sizeof *ra.sigma);
    assert_memory_equal(ra.strain, rb.strain, (size_t)ra.n * sizeof *ra.strain);
    assert_int_equal(ma.rows, mb.rows);
    assert_true(ma.sum == mb.sum);
    assert_int_equal(vmr_sim_step_count(a), vmr_sim_step_count(b));
    vmr_segment_result_free(&ra);
    vmr_segment_result_free(&rb);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&base);
}

/* A series changed after the checkpoint was taken is refused (the file is
 * left as it is), and so is a directory without a checkpoint. */
static void test_refused(void **state)
{
    (void)state;
    vmr_sim *s = prepared();
    char *d = vmr_test_tmpdir("seg_refuse");
    vmr_segment_opts o;
    opts(&o, NULL);
    o.stop = stop_cb;
    polls = 0;
    stop_at = 700;
    vmr_segment_result r;
    assert_int_equal(vmr_segment_run(&s, d, &o, 0, NULL, &r), VMR_ERR_INTERRUPTED);
    vmr_segment_result_free(&r);
    vmr_sim_free(&s);
    char p[700];
    snprintf(p, sizeof p, "%s/timeseries.csv.partial", d);
    FILE *f = fopen(p, "r+");
    assert_non_null(f);
    fseek(f, 200, SEEK_SET);
    int c = fgetc(f);
    fseek(f, 200, SEEK_SET);
    fputc(c == '1' ? '2' : '1', f);
    fclose(f);
    o.stop = NULL;
    assert_int_equal(vmr_segment_run(&s, d, &o, 1, NULL, &r), VMR_ERR_CHECKSUM);
    assert_int_equal(r.refused, 1);
    assert_null(s);
    assert_non_null(strstr(vmr_error_detail(), "CRC32"));
    assert_true(vmr_segment_has_checkpoint(d));
    vmr_segment_result_free(&r);

    char *e = vmr_test_tmpdir("seg_empty");
    assert_int_equal(vmr_segment_run(&s, e, &o, 1, NULL, &r), VMR_ERR_NOTFOUND);
    assert_int_equal(r.refused, 1);
    assert_non_null(strstr(vmr_error_detail(), "no valid checkpoint"));
    vmr_segment_result_free(&r);
}

static char logged[2048];
static int warnings;
static void on_log(int level, const char *msg, void *user)
{
    (void)user;
    if (level == VMR_LOG_WARN) {
        warnings++;
        snprintf(logged, sizeof logged, "%s", msg);
    }
}

/* A damaged newest checkpoint: the resume falls back to the previous one,
 * says so through the log handler, and still ends bit for bit where the
 * uninterrupted segment ends; keep_checkpoints keeps them at the end. */
static void test_fallback_to_previous(void **state)
{
    (void)state;
    vmr_sim *base = prepared();
    char *da = vmr_test_tmpdir("seg_fa"), *db = vmr_test_tmpdir("seg_fb");
    vmr_segment_opts o;
    vmr_segment_result r;
    vmr_sim *a = NULL, *b = NULL;
    assert_int_equal(vmr_sim_copy(base, &a), 0);
    opts(&o, NULL);
    assert_int_equal(vmr_segment_run(&a, da, &o, 0, NULL, &r), 0);
    vmr_segment_result_free(&r);
    assert_int_equal(vmr_sim_copy(base, &b), 0);
    o.stop = stop_cb;
    polls = 0;
    stop_at = 1234; /* checkpoints at 500, 1000 and the stop */
    assert_int_equal(vmr_segment_run(&b, db, &o, 0, NULL, &r), VMR_ERR_INTERRUPTED);
    vmr_segment_result_free(&r);
    vmr_sim_free(&b);
    char p[700];
    snprintf(p, sizeof p, "%s/checkpoint.state", db);
    FILE *f = fopen(p, "r+");
    assert_non_null(f);
    fseek(f, 300, SEEK_SET);
    int c = fgetc(f);
    fseek(f, 300, SEEK_SET);
    fputc(c ^ 0x55, f);
    fclose(f);
    o.stop = NULL;
    o.keep_checkpoints = 1;
    warnings = 0;
    vmr_set_log_handler(on_log, NULL);
    int st = vmr_segment_run(&b, db, &o, 1, NULL, &r);
    vmr_set_log_handler(NULL, NULL);
    assert_int_equal(st, 0);
    assert_int_equal(warnings, 1);
    assert_non_null(strstr(logged, "refusing checkpoint"));
    assert_int_equal(r.steps, 3000 - 1000);
    assert_true(vmr_segment_has_checkpoint(db));
    vmr_segment_remove_checkpoints(db);
    assert_false(vmr_segment_has_checkpoint(db));
    files_equal(da, db, "final.state");
    files_equal(da, db, "timeseries.csv");
    vmr_segment_result_free(&r);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&base);
}

/* A strain target stops the segment at that strain; progress is reported. */
static int progress_calls;
static void on_progress(const vmr_segment_progress *p, void *user)
{
    (void)user;
    assert_true(p->fraction >= 0 && p->fraction <= 1 + 1e-9);
    progress_calls++;
}

static void test_strain_target(void **state)
{
    (void)state;
    vmr_sim *s = prepared();
    char *d = vmr_test_tmpdir("seg_strain");
    vmr_segment_opts o;
    vmr_segment_opts_default(&o);
    o.strain = 0.05;
    o.output_every = 20;
    o.progress = on_progress;
    o.progress_every = 0;
    progress_calls = 0;
    vmr_segment_result r;
    assert_int_equal(vmr_segment_run(&s, d, &o, 0, NULL, &r), 0);
    double strain = vmr_sim_strain(s) - r.strain0;
    assert_true(strain >= 0.05 * (1 - 1e-9));
    assert_true(strain < 0.05 + 2 * vmr_sim_params(s)->rate * vmr_sim_params(s)->dt);
    assert_true(progress_calls > 0);
    vmr_segment_result_free(&r);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_equals_straight),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_fallback_to_previous),
        cmocka_unit_test(test_strain_target),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
