/* The size of the local worker pool of `vmrheo sweep` and its ETA. Pure
 * functions of their arguments apart from vmr_cli_usable_cpus, so that
 * tests/test_cli_pool.c can check them without running a sweep. */
#ifndef VMR_CLI_POOL_H
#define VMR_CLI_POOL_H

/* CPUs allowed by a cgroup v2 cpu.max text ("max 100000" or "QUOTA PERIOD"):
 * ceil(QUOTA / PERIOD), at least 1, or 0 for no limit or an unreadable text. */
int vmr_cli_cpu_max_cpus(const char *text);
/* The same for cgroup v1 cpu.cfs_quota_us and cpu.cfs_period_us (quota -1:
 * no limit). */
int vmr_cli_cfs_cpus(const char *quota, const char *period);
/* The tightest CPU quota of the cgroups of a process, given the text of its
 * /proc/self/cgroup and the cgroup file system's root (/sys/fs/cgroup): each
 * cgroup from the process's own up to the root of its hierarchy (v2:
 * cpu.max in ROOT or ROOT/unified; v1: the cpu controller's mount
 * ROOT/cpu, ROOT/cpu,cpuacct or ROOT/cpuacct,cpu). 0: no limit found. */
int vmr_cli_cgroup_cpus(const char *root, const char *proc_cgroup);
/* CPUs this process may use: the CPUs of its affinity mask (taskset,
 * SLURM's task/affinity, cpusets) and at most its cgroup's CPU quota (a
 * container's or a SLURM job's --cpus limit); at least 1. The numbers that
 * led to it go into affinity and quota (0: no quota). */
int vmr_cli_usable_cpus(int *affinity, int *quota);

/* Sweep ETA in seconds, or -1 when no point has finished yet: the time so
 * far per unit of cost of the points finished in this invocation
 * (finished_now[i] != 0) times the cost of the points still to run
 * (state pending 0 or running 1). cost[i] is point i's expected steps, so
 * that points of different lengths weigh what they cost. */
double vmr_cli_sweep_eta(const double *cost, const int *state, const unsigned char *finished_now, int n,
                         double elapsed);
#endif
