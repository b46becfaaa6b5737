/* vmrheo relax: overlap function Q(t), mean squared displacement and the
 * relaxation time tau (Q(tau) = 1/3) of unsheared tissues, with errors from
 * independent runs. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "vmrheo/io.h"
#include "outdir.h"
#include "runcommon.h"
#include "vmrheo/plot.h"
#include "vmrheo/relax.h"

static void relax_help(void)
{
    printf("usage: vmrheo relax [CONFIG] [options]\n"
           "\n"
           "Relaxation dynamics without shear: for each [relax] p0, relax.runs independent\n"
           "tissues (seeds tissue.seed, tissue.seed + 1, ...) are prepared, run relax.equilibrate\n"
           "at dynamics.T, then relax.time while their cell centres are recorded. Writes\n"
           "relax.csv (p0,T,tau,tau_err,...), overlap.csv (Q(t) and the MSD, mean and error\n"
           "over runs) and the plots overlap.{png,svg} and msd.{png,svg} into DIR.\n"
           "\n"
           "options:\n"
           "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
           "  --out DIR                output directory (default: vmrheo_out)\n"
           "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
           "  --quiet                  no progress lines\n"
           "  --help                   this text\n");
}

/* One run: Q(t) and MSD on the lag grid; returns an exit status. */
static int one_run(const run_opts *o, double p0, uint64_t seed, double *t, double *Q, double *msd, int *n)
{
    run_opts ro = *o;
    ro.cfg.p.p0 = p0;
    ro.cfg.p.seed = seed;
    ro.cfg.p.rate = 0.0;
    ro.cfg.p.shear_mode = VMR_SHEAR_RATE;
    ro.quiet = 1;
    vmr_sim *s = NULL;
    prep_info pi;
    if (vmr_cli_prepare_sim(&ro, &s, &pi) != 0)
        return VMR_EXIT_FAIL;
    int rc = vmr_cli_check_prepared(&ro, s, "a prepared tissue");
    if (rc) {
        vmr_sim_free(&s);
        return rc;
    }
    const vmr_cli_config *c = &ro.cfg;
    long eq = (long)llround(c->rx_equilibrate / c->p.dt), steps = (long)llround(c->rx_time / c->p.dt);
    long every = c->rx_sample_every;
    if (steps / every + 1 > c->rx_samples)
        every = (steps + c->rx_samples - 2) / (c->rx_samples - 1);
    int ns = (int)(steps / every) + 1;
    vmr_relax *r = NULL;
    int st = vmr_sim_run(s, eq);
    if (!st)
        st = vmr_relax_create(vmr_sim_ncells(s), ns, c->rx_centre, &r);
    double t0 = vmr_sim_time(s);
    for (int k = 0; !st && k < ns; k++) {
        if (k)
            st = vmr_sim_run(s, every);
        if (!st)
            st = vmr_relax_sample(r, s, vmr_sim_time(s) - t0);
        if (vmr_cli_stop_signal) {
            vmr_relax_free(&r);
            vmr_sim_free(&s);
            return VMR_EXIT_INTERRUPTED;
        }
    }
    if (!st)
        st = vmr_relax_compute(r, c->rx_cutoff, c->rx_lags, c->rx_origins, t, Q, msd, n);
    if (st)
        vmr_cli_lib_error("relaxation run", st);
    vmr_relax_free(&r);
    vmr_sim_free(&s);
    return st ? VMR_EXIT_FAIL : VMR_EXIT_OK;
}

int vmr_cli_relax(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            relax_help();
            return VMR_EXIT_OK;
        } else if (strcmp(argv[i], "--from") == 0 || strcmp(argv[i], "--resume") == 0) {
            vmr_cli_error("unknown option '%s' for 'relax'", argv[i]);
            return VMR_EXIT_USAGE;
        }
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, 0, NULL);
    if (r >= 0)
        return r;
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_NEW, NULL)) != 0)
        return r;
    const vmr_cli_config *c = &o.cfg;
    vmr_cli_list p0s = c->rx_p0;
    if (p0s.n == 0) {
        p0s.n = 1;
        p0s.v[0] = c->p.p0;
    }
    const int L = c->rx_lags, R = c->rx_runs;
    double *t = malloc((size_t)L * sizeof *t), *q = malloc((size_t)L * R * sizeof *q);
    double *m = malloc((size_t)L * R * sizeof *m), *tau = malloc((size_t)R * sizeof *tau);
    double *qm = malloc((size_t)L * p0s.n * sizeof *qm), *qe = malloc((size_t)L * p0s.n * sizeof *qe);
    double *mm = malloc((size_t)L * p0s.n * sizeof *mm), *me = malloc((size_t)L * p0s.n * sizeof *me);
    double *tt = malloc((size_t)L * p0s.n * sizeof *tt);
    int *nl = calloc((size_t)p0s.n, sizeof *nl);
    char *bo = NULL, *bt = NULL;
    size_t lo = 0, lt = 0;
    FILE *fo = open_memstream(&bo, &lo), *ft = open_memstream(&bt, &lt);
    int rc = VMR_EXIT_OK;
    fprintf(fo, "p0,T,t,Q,Q_err,msd,msd_err,runs\n");
    fprintf(ft, "p0,T,tau,tau_err,runs,runs_reached,cutoff,time\n");
    vmr_cli_install_signals();
    for (int a = 0; a < p0s.n && rc == VMR_EXIT_OK; a++) {
        int n = 0, reached = 0;
        for (int k = 0; k < R && rc == VMR_EXIT_OK; k++) {
            if (!o.quiet)
                fprintf(stderr, "relax: p0 = %g, run %d/%d\n", p0s.v[a], k + 1, R);
            int nk = 0;
            rc = one_run(&o, p0s.v[a], c->p.seed + (uint64_t)k, t, q + (size_t)k * L, m + (size_t)k * L, &nk);
            n = k == 0 ? nk : (nk < n ? nk : n);
            tau[k] = rc == VMR_EXIT_OK ? vmr_relax_tau(t, q + (size_t)k * L, nk, 1.0 / 3.0) : NAN;
        }
        if (rc != VMR_EXIT_OK)
            break;
        nl[a] = n;
        for (int j = 0; j < n; j++) {
            double s1 = 0, s2 = 0, u1 = 0, u2 = 0;
            for (int k = 0; k < R; k++) {
                double x = q[(size_t)k * L + j], y = m[(size_t)k * L + j];
                s1 += x;
                s2 += x * x;
                u1 += y;
                u2 += y * y;
            }
            double mq = s1 / R, mu = u1 / R;
            double eq = R > 1 ? sqrt(fmax(0, (s2 / R - mq * mq) * R / (R - 1)) / R) : NAN;
            double em = R > 1 ? sqrt(fmax(0, (u2 / R - mu * mu) * R / (R - 1)) / R) : NAN;
            size_t idx = (size_t)a * L + j;
            tt[idx] = t[j];
            qm[idx] = mq;
            qe[idx] = eq;
            mm[idx] = mu;
            me[idx] = em;
            fprintf(fo, "%.10g,%.10g,%.10g,%.10g,%.6g,%.10g,%.6g,%d\n", p0s.v[a], c->p.T, t[j], mq, eq, mu, em, R);
        }
        double ts = 0, ts2 = 0;
        for (int k = 0; k < R; k++)
            if (isfinite(tau[k])) {
                reached++;
                ts += tau[k];
                ts2 += tau[k] * tau[k];
            }
        double tm = reached ? ts / reached : NAN;
        double te = reached > 1 ? sqrt(fmax(0, (ts2 / reached - tm * tm) * reached / (reached - 1)) / reached) : NAN;
        fprintf(ft, "%.10g,%.10g,%.10g,%.6g,%d,%d,%.10g,%.10g\n", p0s.v[a], c->p.T, tm, te, R, reached, c->rx_cutoff,
                c->rx_time);
        if (!o.quiet)
            fprintf(stderr, "relax: p0 = %g: tau = %.5g +- %.2g (%d of %d runs reached Q = 1/3)\n", p0s.v[a], tm, te,
                    reached, R);
    }
    fclose(fo);
    fclose(ft);
    if (rc == VMR_EXIT_OK) {
        char *po = vmr_cli_path(o.out, "overlap.csv"), *pt = vmr_cli_path(o.out, "relax.csv");
        int st = vmr_write_file_atomic(po, bo, lo);
        if (!st)
            st = vmr_write_file_atomic(pt, bt, lt);
        if (st) {
            vmr_cli_lib_error("writing the relaxation tables", st);
            rc = VMR_EXIT_FAIL;
        }
        free(po);
        free(pt);
    }
    if (rc == VMR_EXIT_OK) {
        vmr_plot_series *sq = calloc((size_t)p0s.n, sizeof *sq), *sm = calloc((size_t)p0s.n, sizeof *sm);
        char(*lab)[32] = calloc((size_t)p0s.n, sizeof *lab);
        for (int a = 0; a < p0s.n; a++) {
            snprintf(lab[a], sizeof lab[a], "p#d0#u = %g", p0s.v[a]);
            /* lag 0 is off a log axis: start at the first positive time */
            vmr_plot_series x = {tt + (size_t)a * L + 1, qm + (size_t)a * L + 1, NULL, (size_t)(nl[a] - 1), lab[a],
                                 VMR_PLOT_LINE | VMR_PLOT_POINTS, 0, 0, NULL};
            sq[a] = x;
            x.y = mm + (size_t)a * L + 1;
            sm[a] = x;
        }
        vmr_plot_spec sp;
        vmr_plot_spec_default(&sp);
        sp.xlog = 1;
        sp.xlabel = "time t";
        sp.ylabel = "overlap Q(t)";
        sp.ymin = 0;
        sp.ymax = 1.05;
        sp.legend = VMR_PLOT_LEGEND_BOTTOM_LEFT;
        char title[96];
        snprintf(title, sizeof title, "T = %g, N = %d, cutoff a = %g", c->p.T, c->p.N, c->rx_cutoff);
        sp.title = title;
        char *b1 = vmr_cli_path(o.out, "overlap"), *b2 = vmr_cli_path(o.out, "msd");
        int st = vmr_plot_xy(&sp, sq, (size_t)p0s.n, b1);
        if (!st) {
            sp.ylog = 1;
            sp.ymin = sp.ymax = NAN;
            sp.ylabel = "mean squared displacement";
            sp.legend = VMR_PLOT_LEGEND_TOP_LEFT;
            st = vmr_plot_xy(&sp, sm, (size_t)p0s.n, b2);
        }
        if (st) {
            vmr_cli_lib_error("plotting", st);
            rc = VMR_EXIT_FAIL;
        } else if (!o.quiet)
            fprintf(stderr, "relax: tables relax.csv and overlap.csv, plots overlap.png and msd.png in %s/\n", o.out);
        free(b1);
        free(b2);
        free(sq);
        free(sm);
        free(lab);
    }
    free(bo);
    free(bt);
    free(t);
    free(q);
    free(m);
    free(tau);
    free(qm);
    free(qe);
    free(mm);
    free(me);
    free(tt);
    free(nl);
    return rc;
}
