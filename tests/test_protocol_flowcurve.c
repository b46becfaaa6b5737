/* Flow curves and the sweep's point runner through their public API
 * (vmrheo/flowcurve.h): the ramps visit the values in order, a curve stopped
 * in its second point continues where it stopped and ends with the results
 * of an uninterrupted one, and sweep points share their prepared tissue. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "testutil.h"
#include "vmrheo/io.h"
#include "vmrheo/flowcurve.h"

static void test_values(void **state)
{
    (void)state;
    vmr_flowcurve_opts o;
    vmr_flowcurve_opts_default(&o);
    const double given[3] = {3e-2, 1e-2, 2e-2};
    o.values = given;
    o.n_values = 3;
    double v[8];
    enum vmr_point_direction d[8];
    o.ramp = VMR_FLOWCURVE_UPDOWN;
    assert_int_equal(vmr_flowcurve_values(&o, v, d, 8), 5);
    const double want[5] = {1e-2, 2e-2, 3e-2, 2e-2, 1e-2};
    for (int i = 0; i < 5; i++) {
        assert_true(v[i] == want[i]);
        assert_int_equal(d[i], i < 3 ? VMR_POINT_UP : VMR_POINT_DOWN);
    }
    o.ramp = VMR_FLOWCURVE_DOWN;
    assert_int_equal(vmr_flowcurve_values(&o, v, d, 8), 3);
    assert_true(v[0] == 3e-2 && v[2] == 1e-2 && d[0] == VMR_POINT_DOWN);
    /* log-spaced from min to max */
    o.values = NULL;
    o.n_values = 0;
    o.min = 1e-4;
    o.max = 1e-2;
    o.points = 3;
    o.ramp = VMR_FLOWCURVE_UP;
    assert_int_equal(vmr_flowcurve_values(&o, v, NULL, 8), 3);
    assert_true(fabs(v[1] - 1e-3) < 1e-15 && v[0] == 1e-4);
}

static vmr_sim *prepared(void)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 4.2;
    p.T = 2e-2;
    vmr_prepare_opts o;
    vmr_prepare_opts_default(&o);
    o.time_hot = 2.0;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, &o, &s, NULL), 0);
    return s;
}

/* The hooks record which points ran, in which order, at which values. */
typedef struct {
    int n, idx[16];
    double val[16];
    int stop_in;   /* stop inside this point (-1: never) */
    long polls;
} journal;


static int stop_cb(void *user)
{
    journal *j = user;
    return j->n > 0 && j->idx[j->n - 1] == j->stop_in && ++j->polls > 150;
}

static int begin(int i, const char *dir, vmr_point_opts *po, void *user)
{
    journal *j = user;
    j->idx[j->n] = i;
    j->val[j->n++] = po->value;
    po->segment.stop = stop_cb;
    po->segment.stop_user = j;
    (void)dir;
    return 0;
}

static void opts(vmr_flowcurve_opts *o, const double *vals, journal *j)
{
    vmr_flowcurve_opts_default(o);
    o->values = vals;
    o->n_values = 3;
    o->ramp = VMR_FLOWCURVE_UPDOWN;
    o->point.segment.steps = 400;
    o->point.segment.output_every = 10;
    o->point.segment.checkpoint_wall = 0;
    o->point.steady.transient_strain = 0;
    o->point.steady.min_blocks = 4;
    o->hooks.begin = begin;
    o->hooks.user = j;
}

static void test_updown_and_continue(void **state)
{
    (void)state;
    vmr_sim *base = prepared();
    const double vals[3] = {4e-2, 1e-2, 2e-2};
    vmr_point_result ra[5], rb[5];
    int sa[5], sb[5];
    journal ja = {0}, jb = {0};
    ja.stop_in = jb.stop_in = -1;
    vmr_flowcurve_opts o;

    char *da = vmr_test_tmpdir("fcl_a");
    opts(&o, vals, &ja);
    assert_int_equal(vmr_flowcurve_run(base, da, &o, ra, sa, 5), 0);
    const double order[5] = {1e-2, 2e-2, 4e-2, 2e-2, 1e-2};
    assert_int_equal(ja.n, 5);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(ja.idx[i], i);
        assert_true(ja.val[i] == order[i]);
        assert_int_equal(sa[i], VMR_POINT_DONE);
        assert_int_equal(ra[i].direction, i < 3 ? VMR_POINT_UP : VMR_POINT_DOWN);
        assert_true(ra[i].target == order[i] && ra[i].gdot == order[i]);
    }

    /* stopped inside point 1: point 0 done, point 1 left running with a checkpoint */
    char *db = vmr_test_tmpdir("fcl_b");
    opts(&o, vals, &jb);
    jb.stop_in = 1;
    assert_int_equal(vmr_flowcurve_run(base, db, &o, rb, sb, 5), VMR_ERR_INTERRUPTED);
    assert_int_equal(sb[0], VMR_POINT_DONE);
    assert_int_equal(sb[1], VMR_POINT_RUNNING);
    assert_int_equal(sb[2], VMR_POINT_PENDING);
    char p[700];
    snprintf(p, sizeof p, "%s/points/p001", db);
    assert_true(vmr_segment_has_checkpoint(p));
    snprintf(p, sizeof p, "%s/points/p000/result.json", db);
    assert_int_equal(access(p, F_OK), 0);

    /* continued: point 0 is not run again, point 1 resumes */
    journal jc = {0};
    jc.stop_in = -1;
    opts(&o, vals, &jc);
    assert_int_equal(vmr_flowcurve_run(base, db, &o, rb, sb, 5), 0);
    assert_int_equal(jc.n, 4);
    assert_int_equal(jc.idx[0], 1);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(sb[i], VMR_POINT_DONE);
        /* point 0 comes back from result.json, whose numbers cJSON prints
         * with 15 digits when they read back within an ulp or so */
        double tol = i == 0 ? 1e-14 * fabs(ra[i].sigma) : 0.0;
        assert_true(fabs(ra[i].sigma - rb[i].sigma) <= tol);
        assert_int_equal(ra[i].steps, rb[i].steps);
        assert_int_equal(ra[i].n_blocks, rb[i].n_blocks);
    }
    /* the last state is the uninterrupted curve's, bit for bit */
    unsigned char *x, *y;
    size_t lx, ly;
    char pa[700], pb[700];
    snprintf(pa, sizeof pa, "%s/points/p004/final.state", da);
    snprintf(pb, sizeof pb, "%s/points/p004/final.state", db);
    assert_int_equal(vmr_read_file(pa, &x, &lx), 0);
    assert_int_equal(vmr_read_file(pb, &y, &ly), 0);
    assert_int_equal(lx, ly);
    assert_memory_equal(x, y, lx);
    free(x);
    free(y);
    vmr_sim_free(&base);
}

/* From the prepared state, each point draws its own noise: two points at
 * the same value differ; continuing from point to point, they differ too
 * (other states). Both start from the same tissue. */
static void test_start_prepared(void **state)
{
    (void)state;
    vmr_sim *base = prepared();
    const double vals[2] = {1e-2, 1e-2};
    vmr_flowcurve_opts o;
    journal j = {0};
    j.stop_in = -1;
    opts(&o, vals, &j);
    o.n_values = 2;
    o.ramp = VMR_FLOWCURVE_UP;
    o.start = VMR_FLOWCURVE_FROM_PREPARED;
    vmr_point_result r[2];
    int st[2];
    char *d = vmr_test_tmpdir("fcl_prep");
    assert_int_equal(vmr_flowcurve_run(base, d, &o, r, st, 2), 0);
    assert_true(r[0].sigma != r[1].sigma);
    assert_int_equal(r[0].steps, r[1].steps);
    vmr_sim_free(&base);
}

/* Two sweep points of one (p0, seed): one prepared tissue, written once and
 * shared; the results are stored and found. */
static void test_sweep_points(void **state)
{
    (void)state;
    char *d = vmr_test_tmpdir("sweep_pts");
    vmr_sweep_opts o;
    memset(&o, 0, sizeof o);
    vmr_params_default(&o.params);
    o.params.N = 36;
    vmr_prepare_opts_default(&o.prepare);
    o.prepare.time_hot = 2.0;
    vmr_point_opts_default(&o.point);
    o.point.segment.steps = 300;
    o.point.segment.output_every = 10;
    o.point.steady.transient_strain = 0;
    o.point.steady.min_blocks = 4;
    vmr_sweep_point a = {0, 4.2, 2e-2, 1e-2, 5}, b = {1, 4.2, 2e-2, 2e-2, 5};
    vmr_point_result ra, rb, rr;
    assert_false(vmr_sweep_point_done(d, 0, NULL));
    assert_int_equal(vmr_sweep_point_run(d, &a, &o, &ra), 0);
    char p[700];
    snprintf(p, sizeof p, "%s/prepared/p0_4.2_seed_5.state", d);
    assert_int_equal(access(p, F_OK), 0);
    assert_int_equal(vmr_sweep_point_run(d, &b, &o, &rb), 0);
    assert_true(vmr_sweep_point_done(d, 1, &rr));
    assert_true(rr.sigma == rb.sigma && rr.p0 == 4.2 && rr.T == 2e-2 && rr.seed == 5);
    assert_true(ra.gdot == 1e-2 && rb.gdot == 2e-2);
    /* an unconverged tissue is refused unless allowed */
    char *e = vmr_test_tmpdir("sweep_noconv");
    o.prepare.minimize.max_iter = 3;
    assert_int_equal(vmr_sweep_point_run(e, &a, &o, &ra), VMR_ERR_NOCONV);
    assert_non_null(strstr(vmr_error_detail(), "did not converge"));
    o.allow_unconverged = 1;
    assert_int_equal(vmr_sweep_point_run(e, &a, &o, &ra), 0);
    assert_int_equal(ra.prep_converged, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values),
        cmocka_unit_test(test_updown_and_continue),
        cmocka_unit_test(test_start_prepared),
        cmocka_unit_test(test_sweep_points),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
