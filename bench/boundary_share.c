#define _GNU_SOURCE
/* What two threads on one tissue pay for the data at the boundary between
 * their halves. Two passes in the step's pattern, on a real tissue's cell
 * -> edge lists: a write pass over the edges (each thread its half), then a
 * read pass over the cells that gathers six edge values per cell (each
 * thread its half of the cells), a barrier after each; once on one thread,
 * then on two pinned threads:
 *   mode real    the tissue's own lists: the gathers of a cell next to the
 *                other half read edges the other thread has just written;
 *   mode local   the same lists with every such edge replaced by one of the
 *                thread's own half: the same scattered pattern, nothing
 *                shared;
 *   mode packed  the real lists after renumbering the edges so that, in each
 *                half, those the other half reads come last: the same data
 *                shared, in as few cache lines as they fill.
 * The difference between the two is the cost of moving the boundary's cache
 * lines between the two CPUs, which decides whether the threaded step pays
 * at a given size (docs/performance.md, "Both cores on one tissue"). Not a
 * test.
 *
 * usage: vmr_boundary_share STATE [ROUNDS=4000] [CPU_A=0] [CPU_B=1]
 */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <vmrheo/force.h>
#include <vmrheo/vmrheo.h>
#include "bench_util.h"

static double *a, *b;
static int *idx;
static int ne, nc, rounds = 4000, cpus[2] = {0, 1};
static _Atomic int arrived;

static int pin(int cpu)
{
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

/* a sense-free counting barrier: the k-th barrier waits for 2k arrivals */
static void barrier(int threads, long *k)
{
    long target = ++*k * threads;
    atomic_fetch_add(&arrived, 1);
    while (atomic_load(&arrived) < target)
        __builtin_ia32_pause();
}

typedef struct {
    int t, threads;
    double tw, tr; /* seconds in the write and the read passes */
} part;

static void *run(void *arg)
{
    part *p = arg;
    int T = p->threads;
    if (T > 1 && pin(cpus[p->t]) != 0)
        fprintf(stderr, "cannot run on CPU %d\n", cpus[p->t]);
    long elo = (long)ne * p->t / T, ehi = (long)ne * (p->t + 1) / T;
    long clo = (long)nc * p->t / T, chi = (long)nc * (p->t + 1) / T;
    long k = 0;
    p->tw = p->tr = 0.0;
    for (int r = 0; r < rounds; r++) {
        double t0 = bench_now();
        for (long e = elo; e < ehi; e++)
            a[e] = a[e] * 0.999 + 1.0;
        if (T > 1)
            barrier(T, &k);
        double t1 = bench_now();
        for (long c = clo; c < chi; c++) {
            double s = 0.0;
            for (int q = 0; q < 6; q++)
                s += a[idx[6 * c + q]];
            b[c] = s;
        }
        if (T > 1)
            barrier(T, &k);
        double t2 = bench_now();
        p->tw += t1 - t0;
        p->tr += t2 - t1;
    }
    return NULL;
}

static void measure(const char *mode, int threads)
{
    part parts[2] = {{0, threads, 0, 0}, {1, threads, 0, 0}};
    pthread_t th;
    atomic_store(&arrived, 0);
    if (threads > 1 && pthread_create(&th, NULL, run, &parts[1]) != 0) {
        fprintf(stderr, "cannot start a thread\n");
        exit(1);
    }
    run(&parts[0]);
    if (threads > 1)
        pthread_join(th, NULL);
    printf("%-6s threads %d: write pass %.2f us, read pass %.2f us\n", mode, threads, 1e6 * parts[0].tw / rounds,
           1e6 * parts[0].tr / rounds);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: vmr_boundary_share STATE [ROUNDS=4000] [CPU_A=0] [CPU_B=1]\n");
        return 2;
    }
    if (argc > 2)
        rounds = atoi(argv[2]);
    if (argc > 3)
        cpus[0] = atoi(argv[3]);
    if (argc > 4)
        cpus[1] = atoi(argv[4]);
    vmr_sim *s;
    if (vmr_sim_load(argv[1], &s) != VMR_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], vmr_error_detail());
        return 2;
    }
    vmr_geometry g;
    vmr_sim_geometry(s, &g);
    ne = g.ne;
    nc = g.nc;
    a = malloc((size_t)ne * sizeof *a);
    b = malloc((size_t)nc * sizeof *b);
    idx = malloc((size_t)6 * nc * sizeof *idx);
    int *local = malloc((size_t)6 * nc * sizeof *local), *packed = malloc((size_t)6 * nc * sizeof *packed);
    int *shared = calloc((size_t)ne, sizeof *shared), *perm = malloc((size_t)ne * sizeof *perm);
    if (!a || !b || !idx || !local || !packed || !shared || !perm)
        return 1;
    long foreign = 0;
    for (int c = 0; c < nc; c++) {
        int half = c >= nc / 2, elo = half ? ne / 2 : 0, ehi = half ? ne : ne / 2;
        for (int q = 0; q < 6; q++) {
            int e = g.cse[c * VMR_MAX_SIDES + q % g.cn[c]];
            idx[6 * c + q] = e;
            int out = e < elo || e >= ehi;
            foreign += out;
            local[6 * c + q] = out ? elo + e % (ehi - elo) : e;
            shared[e] |= out;
        }
    }
    /* each half's edges, those the other half reads last */
    for (int h = 0; h < 2; h++) {
        int elo = h ? ne / 2 : 0, ehi = h ? ne : ne / 2, k = elo;
        for (int pass = 0; pass < 2; pass++)
            for (int e = elo; e < ehi; e++)
                if (shared[e] == pass)
                    perm[e] = k++;
    }
    for (long i = 0; i < 6L * nc; i++)
        packed[i] = perm[idx[i]];
    for (int e = 0; e < ne; e++)
        a[e] = 1.0;
    printf("%s: %d cells, %d edges; %ld of %ld gathers (%.1f %%) read the other half's edges\n", argv[1], nc, ne,
           foreign, 6L * nc, 100.0 * (double)foreign / (6.0 * nc));
    for (int rep = 0; rep < 2; rep++) {
        measure("real", 1);
        measure("real", 2);
        int *t = idx;
        idx = local;
        measure("local", 2);
        idx = packed;
        measure("packed", 2);
        idx = t;
    }
    vmr_sim_free(&s);
    return 0;
}
