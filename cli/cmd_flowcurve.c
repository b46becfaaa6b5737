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
#include "vmrheo/io.h"
#include "point.h"
#include "outdir.h"
#include "runcommon.h"

/* The control values in the order they are run, with their ramp direction. */
int vmr_cli_flowcurve_values(const vmr_cli_config *c, double *vals, char (*dir)[8], int max)
{
    double base[VMR_CLI_MAXLIST];
    int n = 0;
    if (c->fc_values.n > 0) {
        n = c->fc_values.n;
        memcpy(base, c->fc_values.v, (size_t)n * sizeof *base);
        /* sorted increasing, so that "up" means increasing */
        for (int i = 1; i < n; i++)
            for (int j = i; j > 0 && base[j] < base[j - 1]; j--) {
                double t = base[j];
                base[j] = base[j - 1];
                base[j - 1] = t;
            }
    } else {
        n = c->fc_points;
        for (int i = 0; i < n; i++)
            base[i] = n == 1 ? c->fc_min : c->fc_min * pow(c->fc_max / c->fc_min, (double)i / (n - 1));
    }
    int k = 0;
    if (c->fc_ramp == VMR_RAMP_UP || c->fc_ramp == VMR_RAMP_UPDOWN)
        for (int i = 0; i < n && k < max; i++) {
            vals[k] = base[i];
            snprintf(dir[k++], 8, "up");
        }
    if (c->fc_ramp == VMR_RAMP_DOWN)
        for (int i = n - 1; i >= 0 && k < max; i--) {
            vals[k] = base[i];
            snprintf(dir[k++], 8, "down");
        }
    if (c->fc_ramp == VMR_RAMP_UPDOWN)
        for (int i = n - 2; i >= 0 && k < max; i--) {
            vals[k] = base[i];
            snprintf(dir[k++], 8, "down");
        }
    return k;
}

static int check_manifest(const char *path, const char *cfgtext)
{
    unsigned char *buf;
    size_t len;
    if (!vmr_cli_file_exists(path))
        return 0;
    if (vmr_read_file(path, &buf, &len) != 0)
        return -1;
    cJSON *m = cJSON_ParseWithLength((const char *)buf, len);
    free(buf);
    const cJSON *c = m ? cJSON_GetObjectItemCaseSensitive(m, "config_text") : NULL;
    int same = cJSON_IsString(c) && strcmp(c->valuestring, cfgtext) == 0;
    cJSON_Delete(m);
    return same ? 1 : -1;
}

static int write_manifest(const char *path, const run_opts *o, const char *cfgtext, const double *vals,
                          char (*dir)[8], const int *status, int n)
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
        cJSON_AddStringToObject(p, "direction", dir[i]);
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

int vmr_cli_flowcurve(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            flowcurve_help();
            return VMR_EXIT_OK;
        } else if (strcmp(argv[i], "--resume") == 0) {
            vmr_cli_error("flowcurve has no --resume: run the same command again to continue");
            return VMR_EXIT_USAGE;
        }
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, 1);
    if (r >= 0)
        return r;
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
    double vals[2 * VMR_CLI_MAXLIST];
    char dirs[2 * VMR_CLI_MAXLIST][8];
    int n = vmr_cli_flowcurve_values(c, vals, dirs, 2 * VMR_CLI_MAXLIST);
    for (int i = 0; i < n; i++)
        if (!(vals[i] > 0)) {
            vmr_cli_error("flowcurve.values must be positive (got %g)", vals[i]);
            return VMR_EXIT_USAGE;
        }
    /* every point's parameters, before any work (e.g. shear.rate dt <= 1) */
    for (int i = 0; i < n; i++)
        if ((r = vmr_cli_point_check(&c->p, c->fc_control, vals[i], "flowcurve")) != 0)
            return r;
    /* the state is read after the directory is opened: --force must not delete it first */
    if (o.force && o.from && vmr_cli_outdir_holds(o.out, o.from)) {
        vmr_cli_error("--from %s is among the outputs that --force deletes from %s; copy it elsewhere first",
                      o.from, o.out);
        return VMR_EXIT_USAGE;
    }
    /* running the command again continues: DIR may hold its own outputs */
    static const char *const own[] = {"flowcurve.json", "flowcurve.csv", "flowcurve_sigma.png", "flowcurve_sigma.svg",
                                      "flowcurve_eta.png", "flowcurve_eta.svg", "prepared.state", "points", NULL};
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_CONTINUE, own)) != 0)
        return r;
    char *cfgtext = vmr_cli_config_text(c);
    char *man = vmr_cli_path(o.out, "flowcurve.json");
    int same = check_manifest(man, cfgtext);
    if (same < 0) {
        vmr_cli_error("%s holds a flow curve with another configuration; nothing was changed. Choose "
                      "another --out, or --force to delete it and start over", o.out);
        free(cfgtext);
        free(man);
        return VMR_EXIT_USAGE;
    }
    int *status = calloc((size_t)n, sizeof *status);
    vmr_point_result *res = calloc((size_t)n, sizeof *res);
    char *prep = vmr_cli_path(o.out, "prepared.state");
    vmr_sim *base = NULL, *cur = NULL;
    int rc = VMR_EXIT_OK;
    vmr_cli_install_signals();
    /* the starting state: from an earlier invocation, --from, or prepared now */
    if (vmr_cli_file_exists(prep)) {
        int st = vmr_sim_load(prep, &base);
        if (st) {
            vmr_cli_lib_error("cannot continue", st);
            rc = VMR_EXIT_USAGE;
            goto out;
        }
    } else {
        if (o.from) {
            if ((rc = vmr_cli_load_from(&o, &base)) != 0)
                goto out;
        } else {
            prep_info pi;
            if (vmr_cli_prepare_sim(&o, &base, &pi) != 0) {
                rc = VMR_EXIT_FAIL;
                goto out;
            }
        }
        int st = vmr_sim_save(base, prep);
        if (st) {
            vmr_cli_lib_error("saving the prepared state", st);
            rc = VMR_EXIT_FAIL;
            goto out;
        }
    }
    if ((rc = vmr_cli_check_prepared(&o, base, "the starting state (prepared.state)")) != 0)
        goto out;
    for (int i = 0; i < n; i++) {
        char sub[32];
        snprintf(sub, sizeof sub, "points/p%03d", i);
        char *pdir = vmr_cli_path(o.out, sub);
        char *pres = vmr_cli_path(pdir, "result.json"), *pfin = vmr_cli_path(pdir, "final.state");
        char *pck = vmr_cli_path(pdir, "checkpoint.state"), *pck2 = vmr_cli_path(pdir, "checkpoint.prev.state");
        int done = vmr_cli_file_exists(pres) && vmr_cli_point_read(pres, &res[i]) == 0;
        if (done) {
            status[i] = 2;
            if (c->fc_start == VMR_START_PREVIOUS) {
                vmr_sim_free(&cur);
                if (vmr_sim_load(pfin, &cur) != 0) {
                    vmr_cli_lib_error("cannot continue from the finished point", VMR_ERR_IO);
                    rc = VMR_EXIT_FAIL;
                }
            }
        } else {
            int resume = vmr_cli_file_exists(pck) || vmr_cli_file_exists(pck2);
            if (resume) {
                vmr_sim_free(&cur);
            } else if (c->fc_start == VMR_START_PREPARED || !cur) {
                vmr_sim_free(&cur);
                vmr_sim_copy(base, &cur);
                /* a --from state with a running clock (a run's final.state)
                 * keeps it: restarting its noise counter would replay the
                 * noise that run drew (docs/physics.md, "Continuing a run") */
                if (vmr_sim_step_count(cur) == 0)
                    vmr_sim_reset_clock(cur);
                /* independent points draw independent noise */
                if (c->fc_start == VMR_START_PREPARED || vmr_sim_step_count(cur) == 0)
                    vmr_sim_set_noise_stream(cur, c->fc_start == VMR_START_PREPARED ? 16u + (uint32_t)i : 1u);
            }
            status[i] = 1;
            write_manifest(man, &o, cfgtext, vals, dirs, status, n);
            char label[64];
            snprintf(label, sizeof label, "[point %d/%d %s %.3g]", i + 1, n, dirs[i], vals[i]);
            rc = vmr_cli_point_run(&cur, pdir, &o, c->fc_control, vals[i], resume, label, &res[i]);
            if (rc == VMR_EXIT_OK) {
                snprintf(res[i].direction, sizeof res[i].direction, "%s", dirs[i]);
                int st = vmr_cli_point_write(pres, &res[i]);
                if (st) {
                    vmr_cli_lib_error("writing a point result", st);
                    rc = VMR_EXIT_FAIL;
                }
            }
            status[i] = rc == VMR_EXIT_OK ? 2 : rc == VMR_EXIT_INTERRUPTED ? 1 : 3;
            if (rc == VMR_EXIT_OK && !o.quiet)
                fprintf(stderr, "point %d/%d (%s %g): sigma = %.5g +- %.2g, gdot = %.5g +- %.2g%s%s\n", i + 1, n,
                        dirs[i], vals[i], res[i].sigma, res[i].sigma_err, res[i].gdot, res[i].gdot_err,
                        res[i].steady ? "" : " (not steady)",
                        vmr_cli_point_precise(&res[i]) ? "" : " (imprecise: precise=0, see docs/formats.md)");
        }
        free(pdir);
        free(pres);
        free(pfin);
        free(pck);
        free(pck2);
        if (rc != VMR_EXIT_OK)
            break;
    }
    write_manifest(man, &o, cfgtext, vals, dirs, status, n);
    if (rc == VMR_EXIT_OK) {
        char *csv = vmr_cli_path(o.out, "flowcurve.csv"), *pb = vmr_cli_path(o.out, "flowcurve");
        int st = vmr_cli_points_csv(csv, res, n);
        if (st)
            vmr_cli_lib_error("writing flowcurve.csv", st);
        char title[128];
        snprintf(title, sizeof title, "p#d0#u = %g, T = %g, N = %d", c->p.p0, c->p.T, c->p.N);
        if (!st && (st = vmr_cli_points_plot(pb, res, n, title)) != 0)
            vmr_cli_lib_error("plotting the flow curve", st);
        if (st)
            rc = VMR_EXIT_FAIL;
        else if (!o.quiet)
            fprintf(stderr, "flow curve of %d points written to %s/flowcurve.csv (plots: flowcurve_sigma.png, "
                            "flowcurve_eta.png)\n", n, o.out);
        free(csv);
        free(pb);
    } else if (rc == VMR_EXIT_INTERRUPTED) {
        fprintf(stderr, "vmrheo: interrupted; run the same command again to continue\n");
    }
out:
    vmr_sim_free(&base);
    vmr_sim_free(&cur);
    free(status);
    free(res);
    free(prep);
    free(man);
    free(cfgtext);
    return rc;
}
