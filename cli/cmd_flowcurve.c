/* vmrheo flowcurve: steady-state flow curve under rate or stress control,
 * ramped up and/or down, each point continuing from the previous one or
 * starting afresh; resumable by running the same command again. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "pool.h"
#include "segment.h"
#include "vmrheo/io.h"
#include "vmrheo/flowcurve.h"
#include "point.h"
#include "outdir.h"
#include "runcommon.h"

static int write_manifest(const char *path, const run_opts *o, const char *cfgtext, const double *vals,
                          const enum vmr_point_direction *dir, const int *status, int n)
{
    cJSON *root = vmr_cli_json_header(o, "flowcurve");
    cJSON_AddStringToObject(root, "config_text", cfgtext);
    cJSON *pts = cJSON_AddArrayToObject(root, "points");
    static const char *names[] = {"pending", "running", "done", "failed"};
    for (int i = 0; i < n; i++) {
        cJSON *p = cJSON_CreateObject();
        char d[32];
        snprintf(d, sizeof d, "points/p%03d", i);
        cJSON_AddNumberToObject(p, "index", i);
        cJSON_AddStringToObject(p, "direction", vmr_point_direction_name(dir[i]));
        cJSON_AddNumberToObject(p, "value", vals[i]);
        cJSON_AddStringToObject(p, "dir", d);
        cJSON_AddStringToObject(p, "state", names[status[i]]);
        cJSON_AddItemToArray(pts, p);
    }
    int st = vmr_cli_write_json(path, root);
    cJSON_Delete(root);
    return st;
}

static void flowcurve_help(void)
{
    printf("usage: vmrheo flowcurve [CONFIG] [options]\n"
           "\n"
           "Steady-state flow curve: shear at each value of [flowcurve] (rates, or stresses\n"
           "with flowcurve.control = stress), average after the transient, and write\n"
           "flowcurve.csv with flowcurve_sigma.{png,svg} and flowcurve_eta.{png,svg} into DIR.\n"
           "Running the same command again continues an interrupted flow curve; --force\n"
           "starts it over.\n"
           "\n"
           "options:\n"
           "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
           "  --out DIR                output directory (default: vmrheo_out)\n"
           "  --from STATE             start from a saved state (skips the preparation)\n"
           "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
           "  --quiet                  no progress line\n"
           "  --help                   this text\n");
}

/* The manifest is brought up to date before each point runs. */
typedef struct manifest_ctx {
    const char *path;
    const run_opts *o;
    const char *cfgtext;
    const double *vals;
    const enum vmr_point_direction *dirs;
    const int *status;
    int n;
} manifest_ctx;

static void manifest_now(void *user)
{
    const manifest_ctx *m = user;
    write_manifest(m->path, m->o, m->cfgtext, m->vals, m->dirs, m->status, m->n);
}

/* After each point that ran: its line on stderr. */
typedef struct point_report {
    vmr_cli_point_ctx pc;
    const run_opts *o;
} point_report;

static void point_done(int i, const char *pdir, int status, const vmr_point_result *r, void *user)
{
    point_report *pr = user;
    vmr_cli_point_end(i, pdir, status, r, &pr->pc);
    if (status == VMR_OK && !pr->o->quiet)
        vmr_cli_note("point %d/%d (%s %g): sigma = %.5g +- %.2g, gdot = %.5g +- %.2g%s%s", i + 1, pr->pc.n,
                     vmr_point_direction_name(pr->pc.dirs[i]), pr->pc.vals[i], r->sigma, r->sigma_err, r->gdot,
                     r->gdot_err, r->steady ? "" : " (not steady)",
                     vmr_point_precise(r) ? "" : " (imprecise: precise=0, see docs/formats.md)");
}

static int point_begin(int i, const char *pdir, vmr_point_opts *po, void *user)
{
    point_report *pr = user;
    return vmr_cli_point_begin(i, pdir, po, &pr->pc);
}

/* The points of a curve whose points start from the prepared state, run by
 * up to `workers` processes at once (cli/forkpool.c; each runs one point:
 * vmr_flowcurve_opts.only, the point's own noise stream, so the results are
 * those of one process). The parent keeps the manifest; afterwards
 * vmr_flowcurve_run reads the finished points back. */
typedef struct pool_ctx {
    const run_opts *o;
    const vmr_sim *base;
    const vmr_flowcurve_opts *fo;
    point_report *pr;
    manifest_ctx *mc;
    int n;
} pool_ctx;

static int pool_run(int i, void *user)
{
    const pool_ctx *x = user;
    vmr_flowcurve_opts f1 = *x->fo;
    f1.only = i;
    x->pr->pc.on_begin = NULL; /* the parent writes the manifest */
    x->pr->pc.show_progress = 0;
    vmr_point_result *res = calloc((size_t)x->n, sizeof *res);
    int *s1 = calloc((size_t)x->n, sizeof *s1);
    int r = res && s1 ? vmr_flowcurve_run(x->base, x->o->out, &f1, res, s1, x->n) : VMR_ERR_NOMEM;
    int refused = res ? res[i].refused : 0;
    if (r != VMR_OK && r != VMR_ERR_INTERRUPTED)
        vmr_cli_lib_error("flow curve point", r);
    return vmr_cli_segment_status(r, refused);
}

static void pool_event(int i, int code, void *user)
{
    (void)i;
    (void)code;
    manifest_now(((pool_ctx *)user)->mc);
}

static int point_pool(const run_opts *o, const vmr_sim *base, const vmr_flowcurve_opts *fo, point_report *pr,
                      manifest_ctx *mc, int *status, int n, int workers)
{
    /* which points are done already (an earlier invocation) */
    for (int i = 0; i < n; i++) {
        char sub[48];
        snprintf(sub, sizeof sub, "points/p%03d/result.json", i);
        char *p = vmr_cli_path(o->out, sub);
        vmr_point_result r;
        status[i] = p && vmr_cli_file_exists(p) && vmr_point_read(p, &r) == 0 ? VMR_POINT_DONE : VMR_POINT_PENDING;
        free(p);
    }
    if (!o->quiet)
        vmr_cli_note("flow curve: %d points from the prepared state, %d worker processes", n, workers);
    pool_ctx x = {o, base, fo, pr, mc, n};
    /* an interrupted point stays "running": its checkpoint is resumed */
    int failed = vmr_cli_fork_pool(n, status, workers, VMR_POINT_RUNNING, &vmr_cli_stop_signal, pool_run,
                                   pool_event, &x);
    if (vmr_cli_stop_signal) {
        vmr_cli_note("interrupted; run the same command again to continue");
        return VMR_EXIT_INTERRUPTED;
    }
    if (failed != 0) {
        vmr_cli_error("%s of the flow curve failed (flowcurve.json says which); run the same command again to "
                      "retry", failed < 0 ? "a worker could not start or a point" : "points");
        return VMR_EXIT_FAIL;
    }
    return VMR_EXIT_OK;
}

int vmr_cli_flowcurve(int argc, char **argv)
{
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, VMR_CLI_OPT_FROM, flowcurve_help);
    if (r >= 0)
        return r;
    vmr_cli_install_log(o.quiet);
    const vmr_cli_config *c = &o.cfg;
    if (c->fc_control == VMR_SHEAR_STRESS && c->fc_point_steps <= 0) {
        vmr_cli_error("flowcurve.point_steps must be set under stress control (the strain of a point is "
                      "not known in advance)");
        return VMR_EXIT_USAGE;
    }
    if (c->fc_point_steps <= 0 && c->fc_point_strain <= 0) {
        vmr_cli_error("flowcurve.point_strain and flowcurve.point_steps are both 0: set one");
        return VMR_EXIT_USAGE;
    }
    /* the configuration that defines the curve, for the rerun check: all of it
     * but flowcurve.workers, which only says how many points run at once */
    vmr_cli_config kc = *c;
    kc.fc_workers = 0;
    char *cfgtext = vmr_cli_config_text(&kc);
    vmr_flowcurve_opts fo;
    vmr_cli_flowcurve_opts(&o, cfgtext, &fo);
    double vals[2 * VMR_CLI_MAXLIST];
    enum vmr_point_direction dirs[2 * VMR_CLI_MAXLIST];
    int n = vmr_flowcurve_values(&fo, vals, dirs, 2 * VMR_CLI_MAXLIST);
    for (int i = 0; i < n; i++)
        if (!(vals[i] > 0)) {
            vmr_cli_error("flowcurve.values must be positive (got %g)", vals[i]);
            free(cfgtext);
            return VMR_EXIT_USAGE;
        }
    /* every point's parameters, before any work (e.g. shear.rate dt <= 1) */
    for (int i = 0; i < n; i++)
        if ((r = vmr_cli_point_check(&c->p, c->fc_control, vals[i], "flowcurve")) != 0) {
            free(cfgtext);
            return r;
        }
    /* the state is read after the directory is opened: --force must not delete it first */
    if (o.force && o.from && vmr_cli_outdir_holds(o.out, o.from)) {
        vmr_cli_error("--from %s is among the outputs that --force deletes from %s; copy it elsewhere first",
                      o.from, o.out);
        free(cfgtext);
        return VMR_EXIT_USAGE;
    }
    /* running the command again continues: DIR may hold its own outputs */
    static const char *const own[] = {"flowcurve.json", "flowcurve.csv", "flowcurve_sigma.png", "flowcurve_sigma.svg",
                                      "flowcurve_eta.png", "flowcurve_eta.svg", "prepared.state", "points", NULL};
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_CONTINUE, own)) != 0) {
        free(cfgtext);
        return r;
    }
    char *man = vmr_cli_path(o.out, "flowcurve.json");
    int same = vmr_cli_same_config(man, cfgtext, NULL);
    if (same < 0) {
        vmr_cli_error("%s holds a flow curve with another configuration; nothing was changed. Choose "
                      "another --out, or --force to delete it and start over", o.out);
        free(cfgtext);
        free(man);
        return VMR_EXIT_USAGE;
    }
    int *status = calloc((size_t)(n > 0 ? n : 1), sizeof *status);
    vmr_point_result *res = calloc((size_t)(n > 0 ? n : 1), sizeof *res);
    char *prep = vmr_cli_path(o.out, "prepared.state");
    vmr_sim *base = NULL;
    int rc = VMR_EXIT_OK;
    vmr_cli_install_signals();
    /* the starting state: from an earlier invocation, --from, or prepared now */
    if ((rc = vmr_cli_starting_state(&o, prep, &base, NULL, NULL, NULL)) != 0)
        goto out;
    manifest_ctx mc = {man, &o, cfgtext, vals, dirs, status, n};
    point_report pr;
    memset(&pr, 0, sizeof pr);
    pr.o = &o;
    pr.pc.o = &o;
    pr.pc.n = n;
    pr.pc.vals = vals;
    pr.pc.dirs = dirs;
    pr.pc.show_progress = vmr_cli_show_progress(&o);
    pr.pc.on_begin = manifest_now;
    pr.pc.on_begin_user = &mc;
    fo.hooks.begin = point_begin;
    fo.hooks.end = point_done;
    fo.hooks.user = &pr;
    int workers = c->fc_workers > 0 ? c->fc_workers : vmr_cli_usable_cpus(NULL, NULL);
    if (fo.start == VMR_FLOWCURVE_FROM_PREPARED && workers > 1 && n > 1) {
        if ((rc = point_pool(&o, base, &fo, &pr, &mc, status, n, workers)) != VMR_EXIT_OK)
            goto out;
    }
    int st = vmr_flowcurve_run(base, o.out, &fo, res, status, n);
    int refused = 0;
    for (int i = 0; i < n; i++)
        refused |= res[i].refused;
    rc = vmr_cli_segment_status(st, refused);
    write_manifest(man, &o, cfgtext, vals, dirs, status, n);
    if (rc == VMR_EXIT_OK) {
        char *csv = vmr_cli_path(o.out, "flowcurve.csv"), *pb = vmr_cli_path(o.out, "flowcurve");
        st = vmr_points_csv(csv, res, n);
        if (st)
            vmr_cli_lib_error("writing flowcurve.csv", st);
        char title[128];
        snprintf(title, sizeof title, "p#d0#u = %g, T = %g, N = %d", c->p.p0, c->p.T, c->p.N);
        if (!st && (st = vmr_cli_points_plot(pb, res, n, title)) != 0)
            vmr_cli_lib_error("plotting the flow curve", st);
        if (st)
            rc = VMR_EXIT_FAIL;
        else if (!o.quiet)
            vmr_cli_note("flow curve of %d points written to %s/flowcurve.csv (plots: flowcurve_sigma.png, "
                         "flowcurve_eta.png)", n, o.out);
        free(csv);
        free(pb);
    } else if (rc == VMR_EXIT_INTERRUPTED) {
        vmr_cli_note("interrupted; run the same command again to continue");
    }
out:
    vmr_sim_free(&base);
    free(status);
    free(res);
    free(prep);
    free(man);
    free(cfgtext);
    return rc;
}
