#define _GNU_SOURCE
/* The round trip of a cache line between two CPUs: one thread on each,
 * handing a flag back and forth. It says how far apart the host has put the
 * VM's two vCPUs (a few tens of ns: one core complex sharing an L3; hundreds:
 * far apart), which decides what two threads on one tissue gain
 * (docs/performance.md, "Both cores on one tissue"). Not a test.
 *
 * usage: vmr_core_latency [CPU_A=0] [CPU_B=1] [ROUNDS=200000]
 */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static _Atomic int flag;
static int rounds = 200000, cpu_b = 1;

static int pin(int cpu)
{
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

static void *pong(void *arg)
{
    (void)arg;
    if (pin(cpu_b) != 0)
        fprintf(stderr, "cannot run on CPU %d\n", cpu_b);
    for (int i = 0; i < rounds; i++) {
        while (atomic_load_explicit(&flag, memory_order_acquire) != 1)
            ;
        atomic_store_explicit(&flag, 0, memory_order_release);
    }
    return NULL;
}

int main(int argc, char **argv)
{
    int cpu_a = argc > 1 ? atoi(argv[1]) : 0;
    cpu_b = argc > 2 ? atoi(argv[2]) : 1;
    rounds = argc > 3 ? atoi(argv[3]) : 200000;
    if (pin(cpu_a) != 0) {
        fprintf(stderr, "cannot run on CPU %d\n", cpu_a);
        return 1;
    }
    pthread_t t;
    if (pthread_create(&t, NULL, pong, NULL) != 0)
        return 1;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int i = 0; i < rounds; i++) {
        atomic_store_explicit(&flag, 1, memory_order_release);
        while (atomic_load_explicit(&flag, memory_order_acquire) != 0)
            ;
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    pthread_join(t, NULL);
    double ns = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / rounds;
    printf("CPU %d <-> CPU %d: round trip %.0f ns\n", cpu_a, cpu_b, ns);
    return 0;
}
