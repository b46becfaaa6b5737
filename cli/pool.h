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

/* One point of a sweep as the ETA sees it. */
typedef struct {
    double steps;      /* expected steps (flowcurve.point_steps or point_strain / (rate dt)) */
    int state;         /* 0 pending, 1 running, 2 done, 3 failed */
    int finished_now;  /* done by this invocation: start and end are its wall times */
    double start, end; /* wall clock at its start (running or finished_now) and end */
} vmr_cli_eta_point;

/* Sweep ETA in seconds at wall time `now`, or -1 before any point of this
 * invocation has finished. The wall time of a point is modelled as
 * a + b * steps, fitted (least squares, a, b >= 0; a = 0 while only one
 * step count has been seen) to the points finished in this invocation, so
 * that points of different lengths weigh what they cost and a per-point
 * overhead (preparation, plots) is not mistaken for steps. The work left is
 * the model's time of every pending point plus what is left of each running
 * one's, spread over `workers`, and at least the longest single piece. */
double vmr_cli_sweep_eta(const vmr_cli_eta_point *pts, int n, int workers, double now);

/* Run the jobs i in [0, n) whose state is VMR_POINT_PENDING (enum
 * vmr_point_state) in forked worker processes, at most `workers` at once
 * (cli/forkpool.c): the child exits with run(i, user); exit 0 marks the job
 * VMR_POINT_DONE, 130 (interrupted) interrupted_state, anything else
 * VMR_POINT_FAILED. event(i, code, user), if not NULL, runs in the parent
 * after each start (code -1) and each end (the exit code). No job starts once
 * *stop is set, and then the running ones get SIGTERM (they checkpoint and
 * exit 130). Returns the number of failed jobs, or -1 when a worker could not
 * be started (the others were waited for). */
#include <signal.h>
int vmr_cli_fork_pool(int n, int *state, int workers, int interrupted_state, volatile sig_atomic_t *stop,
                      int (*run)(int i, void *user), void (*event)(int i, int code, void *user), void *user);
#endif
