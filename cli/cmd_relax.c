/* vmrheo relax: overlap function Q(t), mean squared displacement and the
 * relaxation time tau (Q(tau) = 1/3) of unsheared tissues, with errors from
 * independent runs. The measurement is the library's protocol
 * (vmr_relax_table_run, vmrheo/relax.h); this file maps the configuration
 * onto it, prepares each tissue as `vmrheo prepare` does, and writes the
 * tables and the plots. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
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

/* [CONFIG] and the options; -1 when the command goes on, else its exit status. */
static int relax_parse(int argc, char **argv, run_opts *o)
{
    memset(o, 0, sizeof *o);
    vmr_cli_config_default(&o->cfg);
    o->out = "vmrheo_out";
    o->argc = argc;
    o->argv = argv;
    static const struct option longopts[] = {
        {"set", required_argument, NULL, 's'}, {"out", required_argument, NULL, 'o'},
        {"force", no_argument, NULL, 'f'},     {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},      {NULL, 0, NULL, 0},
    };
    const char **sets = calloc((size_t)argc, sizeof *sets);
    if (!sets) {
        vmr_cli_error("out of memory");
        return VMR_EXIT_FAIL;
    }
    int nsets = 0, rc = -1, c;
    opterr = 0;
    optind = 1;
    while (rc < 0 && (c = getopt_long(argc, argv, ":hq", longopts, NULL)) != -1) {
        switch (c) {
        case 'h': relax_help(); rc = VMR_EXIT_OK; break;
        case 'q': o->quiet = 1; break;
        case 'f': o->force = 1; break;
        case 'o': o->out = optarg; break;
        case 's': sets[nsets++] = optarg; break;
        case ':': vmr_cli_error("%s needs a value", argv[optind - 1]); rc = VMR_EXIT_USAGE; break;
        default:
            vmr_cli_error("unknown option '%s' for 'relax' (try 'vmrheo relax --help')", argv[optind - 1]);
            rc = VMR_EXIT_USAGE;
        }
    }
    if (rc < 0 && optind < argc)
        o->config_path = argv[optind++];
    if (rc < 0 && optind < argc) {
        vmr_cli_error("more than one config file given ('%s' and '%s')", o->config_path, argv[optind]);
        rc = VMR_EXIT_USAGE;
    }
    char err[1024];
    if (rc < 0 && o->config_path && vmr_cli_config_load(&o->cfg, o->config_path, err, sizeof err) != 0) {
        vmr_cli_error("%s", err);
        rc = VMR_EXIT_USAGE;
    }
    for (int i = 0; rc < 0 && i < nsets; i++)
        if (vmr_cli_config_override(&o->cfg, sets[i], err, sizeof err) != 0) {
            vmr_cli_error("%s", err);
            rc = VMR_EXIT_USAGE;
        }
    if (rc < 0 && vmr_cli_config_validate(&o->cfg, err, sizeof err) != 0) {
        vmr_cli_error("%s", err);
        rc = VMR_EXIT_USAGE;
    }
    if (rc < 0)
        vmr_set_default_threads(o->cfg.threads); /* run.threads */
    free(sets);
    return rc;
}

/* What the table's callbacks share. */
typedef struct relax_ctx {
    const run_opts *o;
    int rc; /* exit status of a failed preparation (its message printed) */
} relax_ctx;

/* The preparation of `vmrheo prepare` (hot run, quench, FIRE) at the run's
 * p0 and seed; an unconverged tissue is refused unless allowed. */
static int relax_prepare(const vmr_params *p, vmr_sim **out, void *user)
{
    relax_ctx *x = user;
    run_opts ro = *x->o;
    ro.cfg.p = *p;
    ro.quiet = 1;
    prep_info pi;
    int st = vmr_cli_prepare_sim(&ro, out, &pi);
    if (st) {
        x->rc = st == VMR_ERR_INTERRUPTED ? VMR_EXIT_INTERRUPTED : VMR_EXIT_FAIL;
        return st;
    }
    int rc = vmr_cli_check_prepared(&ro, *out, "a prepared tissue");
    if (rc) {
        vmr_sim_free(out);
        x->rc = rc;
        return VMR_ERR_NOCONV;
    }
    return VMR_OK;
}

static void relax_progress(int ip0, double p0, int run, int runs, const vmr_relax_row *row, void *user)
{
    const relax_ctx *x = user;
    if (x->o->quiet)
        return;
    if (!row)
        vmr_cli_note("p0 = %g, run %d/%d", p0, run + 1, runs);
    else
        vmr_cli_note("p0 = %g: tau = %.5g +- %.2g (%d of %d runs reached Q = 1/3)", p0, row->tau, row->tau_err,
                     row->runs_reached, runs);
}

static int relax_stop(void *user) { return vmr_cli_stop_signal != 0; }

/* overlap.{png,svg} and msd.{png,svg}: one curve per p0, from the first positive lag. */
static int relax_plots(const run_opts *o, const vmr_relax_table *tb)
{
    const vmr_cli_config *c = &o->cfg;
    const size_t n = (size_t)tb->nrows;
    vmr_plot_series *sq = calloc(n, sizeof *sq), *sm = calloc(n, sizeof *sm);
    char(*lab)[32] = calloc(n, sizeof *lab);
    char *b1 = vmr_cli_path(o->out, "overlap"), *b2 = vmr_cli_path(o->out, "msd");
    int st = sq && sm && lab && b1 && b2 ? VMR_OK : VMR_ERR_NOMEM;
    for (size_t a = 0; !st && a < n; a++) {
        const vmr_relax_row *w = &tb->rows[a];
        snprintf(lab[a], sizeof lab[a], "p#d0#u = %g", w->p0);
        /* lag 0 is off a log axis: start at the first positive time */
        vmr_plot_series x = {w->t + 1, w->Q + 1, NULL, (size_t)(w->n - 1), lab[a], VMR_PLOT_LINE | VMR_PLOT_POINTS,
                             0, 0, NULL};
        sq[a] = x;
        x.y = w->msd + 1;
        sm[a] = x;
    }
    if (!st) {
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
        st = vmr_plot_xy(&sp, sq, n, b1);
        if (!st) {
            sp.ylog = 1;
            sp.ymin = sp.ymax = NAN;
            sp.ylabel = "mean squared displacement";
            sp.legend = VMR_PLOT_LEGEND_TOP_LEFT;
            st = vmr_plot_xy(&sp, sm, n, b2);
        }
    }
    free(b1);
    free(b2);
    free(sq);
    free(sm);
    free(lab);
    return st;
}

int vmr_cli_relax(int argc, char **argv)
{
    run_opts o;
    int r = relax_parse(argc, argv, &o);
    if (r >= 0)
        return r;
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_NEW, NULL)) != 0)
        return r;
    const vmr_cli_config *c = &o.cfg;
    vmr_relax_opts ro;
    vmr_relax_opts_default(&ro);
    ro.equilibrate = c->rx_equilibrate;
    ro.time = c->rx_time;
    ro.sample_every = c->rx_sample_every;
    ro.max_samples = c->rx_samples;
    ro.cutoff = c->rx_cutoff;
    ro.centre = c->rx_centre;
    ro.nlags = c->rx_lags;
    ro.max_origins = c->rx_origins;
    ro.stop = relax_stop;
    relax_ctx x = {&o, VMR_EXIT_OK};
    vmr_cli_install_signals();
    vmr_relax_table tb;
    int st = vmr_relax_table_run(&c->p, c->rx_p0.v, c->rx_p0.n, c->rx_runs, &ro, relax_prepare, relax_progress, &x,
                                 &tb);
    if (st) {
        if (x.rc != VMR_EXIT_OK)
            return x.rc; /* the preparation said why */
        if (st == VMR_ERR_INTERRUPTED)
            return VMR_EXIT_INTERRUPTED;
        vmr_cli_lib_error("relaxation run", st);
        return VMR_EXIT_FAIL;
    }
    int rc = VMR_EXIT_OK;
    char *po = vmr_cli_path(o.out, "overlap.csv"), *pt = vmr_cli_path(o.out, "relax.csv");
    st = po && pt ? vmr_relax_table_write_csv(&tb, po, pt) : VMR_ERR_NOMEM;
    if (st) {
        vmr_cli_lib_error("writing the relaxation tables", st);
        rc = VMR_EXIT_FAIL;
    }
    free(po);
    free(pt);
    if (rc == VMR_EXIT_OK) {
        st = vmr_cli_optional_output(relax_plots(&o, &tb), "plots overlap and msd");
        if (st) {
            vmr_cli_lib_error("plotting", st);
            rc = VMR_EXIT_FAIL;
        } else if (!o.quiet)
            vmr_cli_note("tables relax.csv and overlap.csv, plots overlap.png and msd.png in %s/", o.out);
    }
    vmr_relax_table_free(&tb);
    return rc;
}
