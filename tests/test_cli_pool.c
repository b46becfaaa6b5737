/* The sweep's pool size rule and ETA (cli/pool.c, compiled in here: the
 * CLI's sources are not in the library). */
#include "../cli/pool.c"
#include <math.h>
#include <stdio.h>
#include <sys/stat.h>
#include "testutil.h"

static void test_cpu_max(void **state)
{
    (void)state;
    assert_int_equal(vmr_cli_cpu_max_cpus("max 100000\n"), 0);
    assert_int_equal(vmr_cli_cpu_max_cpus("400000 100000\n"), 4);
    assert_int_equal(vmr_cli_cpu_max_cpus("150000 100000"), 2); /* 1.5 CPUs: two workers share them */
    assert_int_equal(vmr_cli_cpu_max_cpus("50000 100000"), 1);
    assert_int_equal(vmr_cli_cpu_max_cpus("200000"), 2);
    assert_int_equal(vmr_cli_cpu_max_cpus("garbage"), 0);
    assert_int_equal(vmr_cli_cpu_max_cpus(""), 0);
    assert_int_equal(vmr_cli_cpu_max_cpus(NULL), 0);
    assert_int_equal(vmr_cli_cfs_cpus("-1\n", "100000\n"), 0);
    assert_int_equal(vmr_cli_cfs_cpus("800000\n", "100000\n"), 8);
    assert_int_equal(vmr_cli_cfs_cpus("x", "100000"), 0);
    assert_int_equal(vmr_cli_cfs_cpus(NULL, "100000"), 0);
}

static void write_file(const char *root, const char *rel, const char *name, const char *text)
{
    assert_int_equal(vmr_test_system("mkdir -p '%s/%s'", root, rel), 0);
    char p[4096];
    snprintf(p, sizeof p, "%s/%s/%s", root, rel, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* A fake cgroup file system: the tightest quota on the way from the
 * process's cgroup to the root counts, in v2 and in v1 (cpu,cpuacct). */
static void test_cgroup_tree(void **state)
{
    (void)state;
    const char *root = vmr_test_tmpdir("cgroup");
    assert_non_null(root);
    assert_int_equal(vmr_cli_cgroup_cpus(root, "0::/\n"), 0);
    write_file(root, ".", "cpu.max", "max 100000\n");
    write_file(root, "job", "cpu.max", "400000 100000\n");
    write_file(root, "job/step", "cpu.max", "max 100000\n");
    assert_int_equal(vmr_cli_cgroup_cpus(root, "0::/job/step\n"), 4);
    assert_int_equal(vmr_cli_cgroup_cpus(root, "0::/job/step"), 4);
    assert_int_equal(vmr_cli_cgroup_cpus(root, "0::/other\n"), 0);
    write_file(root, "cpu,cpuacct/slurm/uid", "cpu.cfs_quota_us", "-1\n");
    write_file(root, "cpu,cpuacct/slurm/uid", "cpu.cfs_period_us", "100000\n");
    write_file(root, "cpu,cpuacct/slurm", "cpu.cfs_quota_us", "300000\n");
    write_file(root, "cpu,cpuacct/slurm", "cpu.cfs_period_us", "100000\n");
    assert_int_equal(vmr_cli_cgroup_cpus(root, "4:memory:/slurm/uid\n3:cpu,cpuacct:/slurm/uid\n"), 3);
    /* a controller list without cpu is not read */
    assert_int_equal(vmr_cli_cgroup_cpus(root, "2:cpuacct:/slurm/uid\n"), 0);
    assert_int_equal(vmr_cli_cgroup_cpus(root, "3:cpu,cpuacct:/slurm/uid\n0::/job/step\n"), 3);
    /* this machine: at least one CPU, and no more than the affinity mask */
    int aff = 0, q = 0, n = vmr_cli_usable_cpus(&aff, &q);
    assert_true(n >= 1 && n <= aff);
    assert_true(q == 0 || n <= q);
    assert_int_equal(vmr_test_system("rm -rf '%s'", root), 0);
}

/* One worker runs N points in order; point i takes a + b * steps_i
 * seconds. At the end of each point ETA is asked with the next point just
 * started. Returns the worst ratio of (elapsed + ETA) to the true total
 * from the second point on, and in *first that after the first point. */
static double one_worker(const double *steps, int n, double a, double b, int unweighted, double *first)
{
    vmr_cli_eta_point p[16];
    double total = 0;
    for (int i = 0; i < n; i++) {
        p[i] = (vmr_cli_eta_point){steps[i], 0, 0, 0, 0};
        total += a + b * steps[i];
    }
    double now = 0, worst = 1;
    p[0].state = 1;
    p[0].start = 0;
    assert_true(vmr_cli_sweep_eta(p, n, 1, 0.0) < 0);
    for (int k = 0; k < n; k++) {
        now += a + b * steps[k];
        p[k].state = 2;
        p[k].finished_now = 1;
        p[k].end = now;
        if (k + 1 < n) {
            p[k + 1].state = 1;
            p[k + 1].start = now;
        }
        double eta = unweighted ? now / (k + 1) * (n - k - 1) : vmr_cli_sweep_eta(p, n, 1, now);
        double r = (now + eta) / total;
        r = r > 1 ? r : 1 / r;
        if (k == 0)
            *first = r;
        else if (r > worst)
            worst = r;
    }
    return worst;
}

/* Points whose lengths differ 300x (the rates of a flow curve, dearest
 * first or last), with and without a per-point overhead: once two step
 * counts have been seen the ETA is exact; without overhead it is from the
 * first point on. Counting points (what the ETA did before) is off by more
 * than 3x. */
static void test_eta_weighted(void **state)
{
    (void)state;
    enum { N = 6 };
    const double up[N] = {50000, 16667, 5000, 1667, 500, 167};
    double down[N];
    for (int i = 0; i < N; i++)
        down[i] = up[N - 1 - i];
    const double *orders[2] = {up, down};
    for (int o = 0; o < 2; o++) {
        double first;
        assert_true(one_worker(orders[o], N, 0.0, 1e-4, 0, &first) < 1 + 1e-12);
        assert_true(first < 1 + 1e-12);
        assert_true(one_worker(orders[o], N, 0.5, 1e-4, 0, &first) < 1 + 1e-12);
        double bad = one_worker(orders[o], N, 0.0, 1e-4, 1, &first);
        assert_true(fmax(bad, first) > 3);
    }
}

/* Several workers: the work left is shared, but never less than the
 * longest remaining point; points done by an earlier invocation took no
 * time of this one and failed points are not left to do. */
static void test_eta_pool(void **state)
{
    (void)state;
    vmr_cli_eta_point p[5] = {
        {1000, 2, 1, 0.0, 1.0},   /* finished now: 1 s for 1000 steps */
        {1000, 2, 0, 0.0, 0.0},   /* done earlier: ignored */
        {4000, 3, 0, 0.0, 0.0},   /* failed: not left */
        {3000, 1, 0, 0.5, 0.0},   /* running since 0.5: 3 s, 2.5 s left at now = 1 */
        {1000, 0, 0, 0.0, 0.0},   /* pending: 1 s */
    };
    assert_true(fabs(vmr_cli_sweep_eta(p, 5, 1, 1.0) - 3.5) < 1e-12);
    assert_true(fabs(vmr_cli_sweep_eta(p, 5, 2, 1.0) - 2.5) < 1e-12); /* the running point's 2.5 s */
    p[3].start = -5.0; /* running longer than expected: nothing negative is left */
    assert_true(fabs(vmr_cli_sweep_eta(p, 5, 1, 1.0) - 1.0) < 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cpu_max),
        cmocka_unit_test(test_cgroup_tree),
        cmocka_unit_test(test_eta_weighted),
        cmocka_unit_test(test_eta_pool),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
