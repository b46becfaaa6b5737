#define _DEFAULT_SOURCE
/* Flow curves from the CLI: Newtonian slope, stress control reaching its
 * target, ramps, and continuing an interrupted flow curve. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "testutil.h"
#include "vmrheo/fit.h"
#include "vmrheo/table.h"

static double col(vmr_table *t, size_t row, const char *name)
{
    int c = vmr_table_column(t, name);
    assert_true(c >= 0);
    double v = NAN;
    assert_int_equal(vmr_table_number(t, row, c, 1, &v), 0);
    return v;
}

/* The thresholds below hold over seeds 1-40 under both noise versions
 * (docs/validation.md, "Unit-test thresholds under noise version 2"). */
static const char *FLUID =
    "--quiet --set tissue.N=100 --set tissue.p0=4.2 --set dynamics.T=2e-2 --set prepare.time_hot=20 "
    "--set flowcurve.transient_strain=0.5";

/* A fluid (p0 = 4.2 > p0*, T = 2e-2, low rates): log sigma against log gdot
 * has slope 1. Weighted fit with the block errors. The fit's error (0.05-0.18)
 * leaves out that the three points share one prepared tissue: over seeds
 * 1-40 the slope was 0.756-1.369 (mean 0.943, sd 0.113; noise 1) and
 * 0.768-1.181 (0.953, 0.085; noise 2), |slope - 1| up to 4.0 of its errors,
 * so we require |slope - 1| < 0.5 (a shear-thinning slope of ~0.3 fails, a
 * yield stress, slope -> 0, too) and the error below 0.25. The steady
 * detector (drift of 3 errors) flagged one of the three points in 2 of 40
 * tissues under each version: at most one may drift. */
static void test_newtonian_slope(void **state)
{
    char *d = vmr_test_tmpdir("fc_newton");
    assert_int_equal(vmr_test_system("%s flowcurve %s --set flowcurve.min=2e-3 --set flowcurve.max=2e-2 "
                                     "--set flowcurve.points=3 --set flowcurve.point_strain=4 "
                                     "--set flowcurve.start=prepared --out %s",
                                     VMR_CLI, FLUID, d),
                     0);
    char p[600];
    snprintf(p, sizeof p, "%s/flowcurve.csv", d);
    vmr_table *t;
    assert_int_equal(vmr_table_read(p, &t), 0);
    size_t n = vmr_table_rows(t);
    assert_int_equal(n, 3);
    double x[3], y[3], e[3];
    int drifting = 0;
    for (size_t i = 0; i < n; i++) {
        double s = col(t, i, "sigma"), se = col(t, i, "sigma_err"), g = col(t, i, "gdot");
        drifting += col(t, i, "steady") != 1;
        assert_true(s > 0 && se > 0);
        x[i] = log(g);
        y[i] = log(s);
        e[i] = se / s;
    }
    vmr_fit_result f;
    assert_int_equal(vmr_fit_line(x, y, e, n, &f), 0);
    /* vmr_fit_line: y = par[0] + par[1] x */
    print_message("slope %.3f +- %.3f\n", f.par[VMR_LINE_SLOPE], f.err[VMR_LINE_SLOPE]);
    assert_true(drifting <= 1);
    assert_true(f.err[VMR_LINE_SLOPE] < 0.25);
    assert_true(fabs(f.par[VMR_LINE_SLOPE] - 1.0) < 0.5);
    vmr_table_free(&t);
}

/* Under stress control the time-averaged stress equals the target: the
 * feedback integrates sigma0 - sigma, so the time average over the run can
 * differ from sigma0 only by (gdot_end - gdot_start) / (B t). The measured
 * sigma is the mean of the recorded rows after the transient, which scatters
 * about that by its sampling error: over seeds 1-20 (sigma - target) /
 * sigma_err was -1.17..1.86 (noise 1) and -1.42..1.09 (noise 2), sd 0.7; we
 * allow 3. sigma_err / target was 0.034-0.046 (bound 0.2). */
static void test_stress_control_target(void **state)
{
    char *d = vmr_test_tmpdir("fc_stress");
    const double target = 0.005;
    assert_int_equal(vmr_test_system("%s flowcurve %s --set flowcurve.control=stress --set flowcurve.values=%g "
                                     "--set flowcurve.point_steps=150000 --set flowcurve.point_strain=0 "
                                     "--set shear.rate=1e-3 --out %s",
                                     VMR_CLI, FLUID, target, d),
                     0);
    char p[600];
    snprintf(p, sizeof p, "%s/flowcurve.csv", d);
    vmr_table *t;
    assert_int_equal(vmr_table_read(p, &t), 0);
    assert_int_equal(vmr_table_rows(t), 1);
    double s = col(t, 0, "sigma"), se = col(t, 0, "sigma_err"), g = col(t, 0, "gdot");
    print_message("sigma %.6g +- %.2g (target %g), gdot %.4g +- %.2g\n", s, se, target, g, col(t, 0, "gdot_err"));
    assert_true(col(t, 0, "steady") == 1);
    assert_true(fabs(s - target) <= 3 * se);
    assert_true(se < 0.2 * target);
    assert_true(g > 0 && col(t, 0, "gdot_err") > 0);
    vmr_table_free(&t);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = calloc(1, n + 1);
    if (fread(b, 1, n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    return b;
}

/* A ramp up and down, continuing from point to point, interrupted by
 * SIGTERM and continued by running the command again, gives the same table
 * as the uninterrupted flow curve. */
static void test_ramp_and_continue(void **state)
{
    char *a = vmr_test_tmpdir("fc_ramp_a"), *b = vmr_test_tmpdir("fc_ramp_b");
    char args[1024];
    snprintf(args, sizeof args,
             "flowcurve --quiet --set tissue.N=64 --set prepare.time_hot=5 --set flowcurve.min=1e-2 "
             "--set flowcurve.max=1e-1 --set flowcurve.points=3 --set flowcurve.ramp=updown "
             "--set flowcurve.point_strain=1.5 --set flowcurve.transient_strain=0.5 --set run.checkpoint_every=2000");
    assert_int_equal(vmr_test_system("%s %s --out %s", VMR_CLI, args, a), 0);
    char p[600], q[600];
    snprintf(p, sizeof p, "%s/flowcurve.csv", a);
    vmr_table *t;
    assert_int_equal(vmr_table_read(p, &t), 0);
    assert_int_equal(vmr_table_rows(t), 5);
    int dc = vmr_table_column(t, "direction");
    assert_string_equal(vmr_table_text(t, 0, dc), "up");
    assert_string_equal(vmr_table_text(t, 3, dc), "down");
    assert_true(col(t, 2, "gdot") > col(t, 3, "gdot"));
    vmr_table_free(&t);
    /* interrupted run: SIGTERM once the second point has started (its
     * directory exists). The signal stops whichever point runs then, with a
     * checkpoint; waiting for the second point's checkpoint instead raced
     * with its end (a few ms of life) on a loaded machine. */
    pid_t pid = fork();
    if (pid == 0) {
        char cmd[2048];
        snprintf(cmd, sizeof cmd, "exec %s %s --out %s", VMR_CLI, args, b);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    snprintf(q, sizeof q, "%s/points/p001", b);
    for (int i = 0; i < 6000 && access(q, F_OK) != 0; i++)
        usleep(5000);
    kill(pid, SIGTERM);
    int wst;
    waitpid(pid, &wst, 0);
    assert_true(WIFEXITED(wst));
    assert_int_equal(WEXITSTATUS(wst), 130);
    snprintf(q, sizeof q, "%s/flowcurve.csv", b);
    assert_int_not_equal(access(q, F_OK), 0);
    assert_int_equal(vmr_test_system("%s %s --out %s", VMR_CLI, args, b), 0);
    char *ta = slurp(p), *tb = slurp(q);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_string_equal(ta, tb);
    free(ta);
    free(tb);
    /* a different configuration in the same directory is refused */
    assert_int_equal(vmr_test_system("%s %s --set tissue.p0=3.8 --out %s 2>/dev/null", VMR_CLI, args, b), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_newtonian_slope),
        cmocka_unit_test(test_stress_control_target),
        cmocka_unit_test(test_ramp_and_continue),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
