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

/* Points whose costs differ 300x (the rates of a flow curve): with one
 * worker and time proportional to cost, elapsed + ETA is the whole
 * sweep's time at every point, running the cheap or the dear ones first.
 * Counting points instead gives an ETA off by up to the cost ratio. */
static void test_eta_weighted(void **state)
{
    (void)state;
    enum { N = 6 };
    const double rate[N] = {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2};
    for (int order = 0; order < 2; order++) {
        double cost[N], total = 0;
        for (int i = 0; i < N; i++) {
            cost[i] = 1.0 / rate[order ? N - 1 - i : i];
            total += cost[i];
        }
        int st[N];
        unsigned char fin[N];
        for (int i = 0; i < N; i++) {
            st[i] = 0;
            fin[i] = 0;
        }
        assert_true(vmr_cli_sweep_eta(cost, st, fin, N, 0.0) < 0);
        double elapsed = 0, worst_unweighted = 0;
        for (int k = 0; k < N; k++) {
            st[k] = 1;
            if (k > 0) {
                double eta = vmr_cli_sweep_eta(cost, st, fin, N, elapsed);
                assert_true(fabs(elapsed + eta - total) <= 1e-12 * total);
                double unweighted = elapsed / k * (N - k);
                double r = (elapsed + unweighted) / total;
                worst_unweighted = fmax(worst_unweighted, fmax(r, 1 / r));
            }
            elapsed += cost[k];
            st[k] = 2;
            fin[k] = 1;
        }
        assert_true(vmr_cli_sweep_eta(cost, st, fin, N, elapsed) == 0.0);
        assert_true(worst_unweighted > 3); /* what the ETA did before */
    }
}

/* Points done by an earlier invocation took no time of this one: they count
 * neither as work done nor as work left; failed points are not left. */
static void test_eta_resumed(void **state)
{
    (void)state;
    double cost[4] = {100, 100, 10, 10};
    int st[4] = {2, 3, 2, 0};
    unsigned char fin[4] = {0, 0, 1, 0};
    assert_true(fabs(vmr_cli_sweep_eta(cost, st, fin, 4, 5.0) - 5.0) < 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cpu_max),
        cmocka_unit_test(test_cgroup_tree),
        cmocka_unit_test(test_eta_weighted),
        cmocka_unit_test(test_eta_resumed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
