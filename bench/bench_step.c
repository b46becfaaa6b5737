#define _POSIX_C_SOURCE 200809L
/* Benchmark of the step pipeline: vertex-steps per second.
 *
 * usage: vmr_bench [--reps R] [--steps S] [--warmup W] [--T T] [--rate G] [--threads K]
 *                  [--state FILE] [--noise V] [--renumber K] [--par-min V] [--no-tune] [N ...]
 * For each N: build a tissue (p0 = 3.9), minimise it (FIRE, as the
 * preparation does), shear it W steps (default 2000) under the run's conditions, then
 * time S steps R times and print the median. One thread unless --threads K
 * (vmr_sim_set_threads; 0: every CPU it may use); T1s on. --state FILE: the
 * minimised tissue is read from FILE if it exists, else written there (one N
 * only; saves the minimisation of large tissues across runs). --noise V: the
 * thermal noise's generator (dynamics.noise; default: the state's, or 2 for
 * a new tissue), so that old states time today's noise. --renumber K:
 * dynamics.renumber_every = K (vertices and edges renumbered every K steps). --par-min V:
 * the size threshold of the threads in vertices (default 2048, src/parallel.h),
 * to measure where threads stop losing; --no-tune: the threads on every step
 * (without it the step times a few steps each way per 512 and keeps the
 * faster, src/parallel.h). Not a test:
 * numbers go to docs/performance.md.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "bench_util.h"
#include "vmrheo/sim.h"

/* the threads' size threshold and tuner (src/parallel.h), internal: this tool links the static library */
extern int vmr_par_min_vertices, vmr_par_tune;

int main(int argc, char **argv)
{
    int reps = 5, threads = 1, noise = 0;
    const char *state = NULL;
    long steps = 0, warmup = 2000, renumber = -1;
    double T = 2e-4, rate = 1e-3;
    int Ns[16], nN = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--reps") && i + 1 < argc)
            reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
            steps = atol(argv[++i]);
        else if (!strcmp(argv[i], "--warmup") && i + 1 < argc)
            warmup = atol(argv[++i]);
        else if (!strcmp(argv[i], "--T") && i + 1 < argc)
            T = atof(argv[++i]);
        else if (!strcmp(argv[i], "--rate") && i + 1 < argc)
            rate = atof(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--state") && i + 1 < argc)
            state = argv[++i];
        else if (!strcmp(argv[i], "--noise") && i + 1 < argc)
            noise = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--renumber") && i + 1 < argc)
            renumber = atol(argv[++i]);
        else if (!strcmp(argv[i], "--par-min") && i + 1 < argc)
            vmr_par_min_vertices = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--no-tune"))
            vmr_par_tune = 0;
        else if (nN < 16)
            Ns[nN++] = atoi(argv[i]);
    }
    if (nN == 0) {
        int d[] = {100, 400, 1600, 6400};
        memcpy(Ns, d, sizeof d);
        nN = 4;
    }
    printf("# N vertices steps reps median_vertex_steps_per_s min max t1_per_step\n");
    for (int k = 0; k < nN; k++) {
        vmr_params p;
        vmr_params_default(&p);
        p.N = Ns[k];
        p.p0 = 3.9;
        p.T = T;
        p.rate = rate;
        p.seed = 7;
        vmr_sim *s;
        FILE *fs = state ? fopen(state, "rb") : NULL;
        int st, loaded = fs != NULL;
        if (fs)
            fclose(fs);
        st = loaded ? vmr_sim_load(state, &s) : vmr_sim_create(&p, &s);
        if (st) {
            fprintf(stderr, "create: %s\n", vmr_error_detail());
            return 1;
        }
        if (noise > 0 || renumber >= 0) {
            vmr_params q = *vmr_sim_params(s);
            if (noise > 0)
                q.noise = noise;
            if (renumber >= 0)
                q.renumber_every = renumber;
            if (vmr_sim_set_params(s, &q)) {
                fprintf(stderr, "noise: %s\n", vmr_error_detail());
                return 1;
            }
        }
        if (vmr_sim_set_threads(s, threads)) {
            fprintf(stderr, "threads: %s\n", vmr_error_detail());
            return 1;
        }
        if (!loaded) {
            long it;
            vmr_sim_minimize(s, 1e-8, 200000, &it);
            if (state && vmr_sim_save(s, state)) {
                fprintf(stderr, "save: %s\n", vmr_error_detail());
                return 1;
            }
        }
        vmr_sim_run(s, warmup);
        int nv = vmr_sim_nverts(s);
        long S = steps > 0 ? steps : (long)(4e7 / nv);
        double *r = malloc(reps * sizeof *r);
        long t1a = vmr_sim_t1_count(s);
        for (int i = 0; i < reps; i++) {
            double t0 = bench_now();
            st = vmr_sim_run(s, S);
            double t1 = bench_now();
            if (st) {
                fprintf(stderr, "run: %s\n", vmr_error_detail());
                return 1;
            }
            r[i] = (double)nv * S / (t1 - t0);
        }
        double t1rate = (double)(vmr_sim_t1_count(s) - t1a) / (double)(S * reps);
        qsort(r, reps, sizeof *r, bench_cmp_double);
        printf("%d %d %ld %d %.4g %.4g %.4g %.3g\n", p.N, nv, S, reps, r[reps / 2], r[0], r[reps - 1], t1rate);
        fflush(stdout);
        free(r);
        vmr_sim_free(&s);
    }
    return 0;
}
