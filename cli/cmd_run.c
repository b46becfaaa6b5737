/* vmrheo run / prepare / config: preparation protocol, sheared run, outputs. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <getopt.h>
#include <unistd.h>
#include <cjson/cJSON.h>
#include "cli.h"
#include "config.h"
#include "segment.h"
#include "runcommon.h"
#include "observers.h"
#include "outdir.h"
#include "vmrheo/io.h"
#include "vmrheo/sim.h"

#define path_in vmr_cli_path



int vmr_cli_prepare(int argc, char **argv)
{
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, 0, NULL);
    if (r >= 0)
        return r;
    vmr_cli_install_log(o.quiet);
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_NEW, NULL)) != 0)
        return r;
    vmr_sim *s = NULL;
    prep_info pi;
    vmr_cli_install_signals();
    vmr_cli_prep_stops_on_signal = 1;
    if ((r = vmr_cli_prepare_sim(&o, &s, &pi)) != 0)
        return r == VMR_ERR_INTERRUPTED ? VMR_EXIT_INTERRUPTED : VMR_EXIT_FAIL;
    char *sp = path_in(o.out, "prepared.state"), *jp = path_in(o.out, "prepare.json");
    int st = vmr_sim_save(s, sp);
    if (st)
        vmr_cli_lib_error("saving the prepared state", st);
    cJSON *root = vmr_cli_json_header(&o, "prepare");
    vmr_cli_add_prep_json(root, &pi);
    if (!st && (st = vmr_cli_write_json(jp, root)) != 0)
        vmr_cli_lib_error("writing prepare.json", st);
    cJSON_Delete(root);
    if (!st && !o.quiet)
        vmr_cli_note("prepared state written to %s", sp);
    /* not converged: the state is kept for inspection, marked, and the
     * command fails unless the user allows it */
    int unconv = !st && !pi.converged && !o.cfg.prep_allow_unconverged;
    if (unconv)
        vmr_cli_error("the minimisation did not converge (max|F| = %.3g >= prepare.force_tol = %g after %ld "
                      "iterations); %s is marked as not converged and run, flowcurve and sweep refuse it unless "
                      "prepare.allow_unconverged = 1", pi.max_force, o.cfg.force_tol, pi.fire_iterations, sp);
    free(sp);
    free(jp);
    vmr_sim_free(&s);
    return st || unconv ? VMR_EXIT_FAIL : VMR_EXIT_OK;
}

/* A resumed run continues the checkpoint's physics: its state carries the
 * parameters it was run with, and a changed key would only be written into
 * run.json. Only the [run] keys (length, output, checkpoints, progress) may
 * change. Returns 0, or VMR_EXIT_USAGE after naming the first changed key. */
static int check_resume_overrides(const char *stored, const vmr_cli_config *now, const char *dir)
{
    vmr_cli_config sc;
    vmr_cli_config_default(&sc);
    char err[1024];
    if (vmr_cli_config_load_string(&sc, stored, "checkpoint config", err, sizeof err) != 0) {
        vmr_cli_error("%s", err);
        return VMR_EXIT_USAGE;
    }
    /* both texts list every key in the table's order, "[section]" then "key = value" lines */
    char *ta = vmr_cli_config_text(&sc), *tb = vmr_cli_config_text(now);
    int rc = 0;
    if (!ta || !tb) {
        vmr_cli_error("out of memory comparing configurations");
        rc = VMR_EXIT_FAIL;
    }
    const char *sec = "", *la = ta, *lb = tb;
    size_t secl = 0;
    while (!rc && la && lb && *la && *lb) {
        const char *ea = strchr(la, '\n'), *eb = strchr(lb, '\n');
        size_t na = ea ? (size_t)(ea - la) : strlen(la), nb = eb ? (size_t)(eb - lb) : strlen(lb);
        if (la[0] == '[') {
            sec = la + 1;
            secl = na > 2 ? na - 2 : 0;
        } else if ((na != nb || memcmp(la, lb, na) != 0) && !(secl == 3 && !strncmp(sec, "run", 3))) {
            const char *eqa = memchr(la, '=', na), *eqb = memchr(lb, '=', nb);
            int kl = eqa ? (int)(eqa - la) - 1 : (int)na;
            vmr_cli_error("--resume %s: %.*s.%.*s is %.*s in the checkpoint and %.*s now; a resumed run "
                          "keeps the checkpoint's parameters (only [run] keys may change). To continue "
                          "with other parameters start a new run: vmrheo run --from %s/checkpoint.state ...",
                          dir, (int)secl, sec, kl, la, eqa ? (int)(na - (size_t)(eqa - la) - 2) : 0,
                          eqa ? eqa + 2 : "", eqb ? (int)(nb - (size_t)(eqb - lb) - 2) : 0, eqb ? eqb + 2 : "",
                          dir);
            rc = VMR_EXIT_USAGE;
        }
        la = ea ? ea + 1 : la + na;
        lb = eb ? eb + 1 : lb + nb;
    }
    free(ta);
    free(tb);
    return rc;
}

/* The origin of a run for run.json: "from" (the state or null), with --from
 * "from_changes", and "prepare" when the run prepared its tissue. */
static void add_origin(cJSON *root, const run_opts *o, const prep_info *pi)
{
    if (o->from) {
        cJSON_AddStringToObject(root, "from", o->from);
        if (vmr_cli_from_changes())
            cJSON_AddItemToObject(root, "from_changes", cJSON_Duplicate(vmr_cli_from_changes(), 1));
    } else {
        cJSON_AddNullToObject(root, "from");
    }
    if (pi)
        vmr_cli_add_prep_json(root, pi);
}

int vmr_cli_run(int argc, char **argv)
{
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, VMR_CLI_OPT_FROM | VMR_CLI_OPT_RESUME, NULL);
    if (r >= 0)
        return r;
    vmr_cli_install_log(o.quiet);
    double wall0 = vmr_cli_now();
    vmr_sim *s = NULL;
    prep_info pi;
    int have_prep = 0;
    /* where the run came from (its --from state and tissue changes, its
     * preparation): stored with every checkpoint, so that the run.json of a
     * resumed run says the same as an uninterrupted one */
    char *origin_txt = NULL;
    if (o.resume) {
        /* the configuration stored in the checkpoint, then CONFIG and --set over it */
        char *stored = NULL;
        vmr_set_log_handler(NULL, NULL); /* the resume below says it again */
        int lst = vmr_segment_load_checkpoint(o.resume, &s, &stored, &origin_txt);
        vmr_cli_install_log(o.quiet);
        if (lst != 0) {
            char *fj = path_in(o.resume, "run.json");
            int done = fj && vmr_cli_file_exists(fj) && !vmr_segment_has_checkpoint(o.resume);
            free(fj);
            if (done)
                vmr_cli_error("%s has no checkpoint to resume (the run there is complete or never "
                              "checkpointed)", o.resume);
            else
                vmr_cli_error("%s", vmr_error_detail());
            return VMR_EXIT_USAGE;
        }
        /* a checkpoint from before dynamics.noise ran noise version 1 (its
         * state says so): its stored configuration says so too */
        if (stored && vmr_sim_params(s)->noise == 1 && !strstr(stored, "\nnoise = ")) {
            static const char add[] = "\n[dynamics]\nnoise = 1\n";
            char *t = realloc(stored, strlen(stored) + sizeof add);
            if (t) {
                stored = t;
                strcat(stored, add);
            }
        }
        vmr_sim_free(&s);
        /* the directory exists (it holds a checkpoint): refuse to continue
         * in it when nothing can be written there, before any work */
        if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_RESUME, NULL)) != 0) {
            free(stored);
            free(origin_txt);
            return r;
        }
        char err[1024];
        if (vmr_cli_config_load_string(&o.cfg, stored, "checkpoint config", err, sizeof err) != 0) {
            vmr_cli_error("%s", err);
            free(stored);
            free(origin_txt);
            return VMR_EXIT_USAGE;
        }
        if ((r = vmr_cli_opts_resolve(&o)) >= 0 || (r = check_resume_overrides(stored, &o.cfg, o.resume)) != 0) {
            free(stored);
            free(origin_txt);
            return r;
        }
        free(stored);
    } else if (o.from) {
        if ((r = vmr_cli_load_from(&o, &s)) != 0)
            return r;
        if ((r = vmr_cli_check_prepared(&o, s, o.from)) != 0) {
            vmr_sim_free(&s);
            return r;
        }
        if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_NEW, NULL)) != 0) {
            vmr_sim_free(&s);
            return r;
        }
    } else {
        if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_NEW, NULL)) != 0)
            return r;
        vmr_cli_install_signals();
        vmr_cli_prep_stops_on_signal = 1;
        r = vmr_cli_prepare_sim(&o, &s, &pi);
        vmr_cli_prep_stops_on_signal = 0;
        if (r != 0)
            return r == VMR_ERR_INTERRUPTED ? VMR_EXIT_INTERRUPTED : VMR_EXIT_FAIL;
        have_prep = 1;
        char *sp = path_in(o.out, "prepared.state");
        int st = vmr_sim_save(s, sp);
        free(sp);
        if (st) {
            vmr_cli_lib_error("saving the prepared state", st);
            vmr_sim_free(&s);
            return VMR_EXIT_FAIL;
        }
        if ((r = vmr_cli_check_prepared(&o, s, "the prepared state")) != 0) {
            vmr_sim_free(&s);
            return r;
        }
    }
    if (!o.resume) {
        cJSON *og = cJSON_CreateObject();
        add_origin(og, &o, have_prep ? &pi : NULL);
        origin_txt = cJSON_PrintUnformatted(og);
        cJSON_Delete(og);
    }
    char *meta = vmr_cli_config_text(&o.cfg);
    vmr_segment_opts so = vmr_cli_segment_opts(&o, meta);
    so.origin = origin_txt;
    vmr_cli_observers obs;
    if ((r = vmr_cli_observers_init(&obs, &o.cfg, o.out, o.cfg.ob_from_strain, 1)) != 0) {
        free(meta);
        free(origin_txt);
        vmr_sim_free(&s);
        return r;
    }
    so.classes = &obs.classes;
    so.hooks = &obs.hooks;
    vmr_segment_result res;
    vmr_cli_install_signals();
    /* the checkpoints stay until run.json is written, so that a run stopped
     * while writing its outputs still resumes */
    so.keep_checkpoints = 1;
    int rc = vmr_cli_segment_run(&s, o.out, &so, vmr_cli_show_progress(&o), NULL, o.resume != NULL, NULL, &res);
    free(meta);
    if (rc == VMR_EXIT_USAGE) {
        free(origin_txt);
        vmr_cli_observers_free(&obs);
        vmr_segment_result_free(&res);
        return rc;
    }
    if (rc == VMR_EXIT_OK && s) {
        char title[128];
        snprintf(title, sizeof title, "p#d0#u = %g, T = %g, #gg#u#(729)#d = %g", o.cfg.p.p0, o.cfg.p.T,
                 vmr_sim_shear_rate(s));
        if (vmr_cli_observers_write(&obs, title) != 0)
            rc = VMR_EXIT_FAIL;
    }
    vmr_cli_observers_free(&obs);
    cJSON *root = vmr_cli_json_header(&o, "run");
    cJSON *og = origin_txt ? cJSON_Parse(origin_txt) : NULL;
    free(origin_txt);
    if (og) {
        for (cJSON *it = og->child; it; it = it->next)
            if (!cJSON_GetObjectItemCaseSensitive(root, it->string))
                cJSON_AddItemToObject(root, it->string, cJSON_Duplicate(it, 1));
        cJSON_Delete(og);
    } else {
        /* a checkpoint of an earlier version: its origin is unknown */
        cJSON_AddNullToObject(root, "from");
    }
    cJSON_AddBoolToObject(root, "resumed", o.resume != NULL);
    cJSON_AddStringToObject(root, "status", rc == VMR_EXIT_OK            ? "completed"
                                            : rc == VMR_EXIT_INTERRUPTED ? "interrupted"
                                                                         : "failed");
    /* why a run failed: its first error message (null otherwise) */
    if (rc != VMR_EXIT_OK && rc != VMR_EXIT_INTERRUPTED && vmr_cli_first_error()[0])
        cJSON_AddStringToObject(root, "reason", vmr_cli_first_error());
    else
        cJSON_AddNullToObject(root, "reason");
    cJSON_AddNumberToObject(root, "wall_seconds", vmr_cli_now() - wall0);
    cJSON_AddNumberToObject(root, "dynamics_wall_seconds", res.wall_dyn);
    cJSON_AddNumberToObject(root, "steps", (double)res.steps);
    int nv = s ? vmr_sim_nverts(s) : 0;
    double sps = res.wall_dyn > 0 ? res.steps / res.wall_dyn : 0.0;
    cJSON_AddNumberToObject(root, "steps_per_second", sps);
    cJSON_AddNumberToObject(root, "vertex_steps_per_second", sps * nv);
    if (s) {
        cJSON *fin = cJSON_AddObjectToObject(root, "final");
        cJSON_AddNumberToObject(fin, "step", (double)(vmr_sim_step_count(s) - res.step0));
        cJSON_AddNumberToObject(fin, "time", vmr_sim_time(s) - res.time0);
        cJSON_AddNumberToObject(fin, "strain", vmr_sim_strain(s) - res.strain0);
        cJSON_AddNumberToObject(fin, "shear_rate", vmr_sim_shear_rate(s));
        cJSON_AddNumberToObject(fin, "t1_events", (double)(vmr_sim_t1_count(s) - res.t1_0));
        cJSON_AddNumberToObject(fin, "t1_refused", (double)(vmr_sim_t1_refused(s) - res.t1r_0));
        cJSON_AddNumberToObject(fin, "sigma_xy", res.last.sigma_xy);
    }
    cJSON *chk = cJSON_AddObjectToObject(root, "checks");
    cJSON_AddNumberToObject(chk, "every", (double)o.cfg.check_every);
    cJSON_AddNumberToObject(chk, "done", (double)res.checks);
    cJSON_AddNumberToObject(chk, "with_self_intersecting_cells", (double)res.bowtie_checks);
    cJSON_AddNumberToObject(chk, "self_intersecting_cells_max", (double)res.bowtie_max);
    if (res.bowtie_first_step >= 0)
        cJSON_AddNumberToObject(chk, "first_self_intersecting_step", (double)res.bowtie_first_step);
    else
        cJSON_AddNullToObject(chk, "first_self_intersecting_step");
    cJSON *outs = cJSON_AddObjectToObject(root, "outputs");
    cJSON_AddStringToObject(outs, "timeseries", "timeseries.csv");
    cJSON_AddStringToObject(outs, "final_state", "final.state");
    if (have_prep)
        cJSON_AddStringToObject(outs, "prepared_state", "prepared.state");
    char *jp = path_in(o.out, "run.json");
    int jst = vmr_cli_write_json(jp, root);
    if (jst) {
        vmr_cli_lib_error("writing run.json", jst);
        if (rc == VMR_EXIT_OK)
            rc = VMR_EXIT_FAIL;
    }
    cJSON_Delete(root);
    /* every output is written: the checkpoints are no longer needed */
    if (rc == VMR_EXIT_OK)
        vmr_segment_remove_checkpoints(o.out);
    if (rc == VMR_EXIT_OK && !o.quiet)
        vmr_cli_note("run finished: %ld steps, %.3g steps/s; outputs in %s/", res.steps, sps, o.out);
    if (res.bowtie_checks > 0 && !o.quiet)
        vmr_cli_note("%ld of %ld invariant checks saw self-intersecting cells (at most %d, first at step %ld); the "
                     "model allows them, see docs/physics.md (run.json: checks)",
                     res.bowtie_checks, res.checks, res.bowtie_max, res.bowtie_first_step);
    if (rc == VMR_EXIT_INTERRUPTED)
        vmr_cli_note("interrupted by signal %d; checkpoint written, continue with 'vmrheo run --resume %s'",
                     (int)vmr_cli_stop_signal, o.out);
    free(jp);
    vmr_segment_result_free(&res);
    vmr_sim_free(&s);
    return rc;
}

int vmr_cli_config_cmd(int argc, char **argv)
{
    enum { OPT_SET = 's', OPT_HELP = 'h', OPT_DEFAULTS = 256, OPT_DOC, OPT_DICT };
    static const struct option longopts[] = {{"defaults", no_argument, NULL, OPT_DEFAULTS},
                                             {"doc", no_argument, NULL, OPT_DOC},
                                             {"dict", no_argument, NULL, OPT_DICT},
                                             {"set", required_argument, NULL, OPT_SET},
                                             {"help", no_argument, NULL, OPT_HELP},
                                             {NULL, 0, NULL, 0}};
    int defaults = 0, doc = 0, dict = 0, nset = 0;
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    if (!sets)
        return VMR_EXIT_FAIL;
    vmr_cli_config c;
    vmr_cli_config_default(&c);
    char err[1024];
    int opt, rc = VMR_EXIT_OK;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (opt) {
        case OPT_DEFAULTS: defaults = 1; break;
        case OPT_DOC: doc = 1; break;
        case OPT_DICT: dict = 1; break;
        case OPT_SET: sets[nset++] = optarg; break;
        case OPT_HELP:
            printf("usage: vmrheo config --defaults | --doc | --dict | vmrheo config CONFIG [--set SECTION.KEY=VALUE]...\n"
                   "\n"
                   "Print a complete configuration: the embedded defaults (--defaults), or CONFIG\n"
                   "with overrides applied, every key resolved; or the reference of every key.\n"
                   "\n"
                   "options:\n"
                   "  --defaults               every key with its default and a comment\n"
                   "  --doc                    docs/config.md: every key as markdown, from the parameter tables\n"
                   "  --dict                   tests/fuzz/config.dict: the libFuzzer dictionary of the keys\n"
                   "  --set SECTION.KEY=VALUE  override one key (repeatable)\n"
                   "  --help                   this text\n");
            free(sets);
            return VMR_EXIT_OK;
        default:
            if (optopt == OPT_SET)
                vmr_cli_error("--set needs a value");
            else
                vmr_cli_error("unknown option '%s' for 'config'", argv[optind - 1]);
            free(sets);
            return VMR_EXIT_USAGE;
        }
    }
    const char *path = optind < argc ? argv[optind] : NULL;
    if (optind + 1 < argc) {
        vmr_cli_error("one CONFIG file (got '%s' too)", argv[optind + 1]);
        rc = VMR_EXIT_USAGE;
    } else if (doc || dict) {
        if (doc)
            vmr_cli_config_doc(stdout);
        else
            vmr_cli_config_dict(stdout);
    } else if (!defaults && !path) {
        vmr_cli_error("config: give --defaults or a CONFIG file");
        rc = VMR_EXIT_USAGE;
    } else if (path && vmr_cli_config_load(&c, path, err, sizeof err) != 0) {
        vmr_cli_error("%s", err);
        rc = VMR_EXIT_USAGE;
    } else {
        for (int i = 0; i < nset && rc == VMR_EXIT_OK; i++)
            if (vmr_cli_config_override(&c, sets[i], err, sizeof err) != 0) {
                vmr_cli_error("%s", err);
                rc = VMR_EXIT_USAGE;
            }
        if (rc == VMR_EXIT_OK)
            vmr_cli_config_print(&c, stdout, 1);
    }
    free(sets);
    return rc;
}

/* The embedded default job: prepare a tissue with the paper's defaults,
 * shear it to strain 1 at gdot = 1e-3, T = 2e-4 (DIR/run), then a
 * rate-controlled flow curve from the same prepared state (DIR/flowcurve). */
int vmr_cli_demo(int argc, char **argv)
{
    const char *out = "demo_out";
    int quiet = 0, force = 0;
    static const struct option longopts[] = {{"out", required_argument, NULL, 'o'},
                                             {"force", no_argument, NULL, 'f'},
                                             {"quiet", no_argument, NULL, 'q'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    optind = 0;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, "-:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            out = optarg;
            break;
        case 'q':
            quiet = 1;
            break;
        case 'f':
            force = 1;
            break;
        case 'h':
            printf("usage: vmrheo demo [--out DIR] [--force] [--quiet]\n"
                   "\n"
                   "Run the embedded default job: prepare a tissue of 100 cells (p0 = 3.9) and shear it\n"
                   "to strain 1 at gdot = 1e-3, T = 2e-4 (DIR/run), then a rate-controlled flow curve of\n"
                   "7 rates from 1e-4 to 1e-1 continuing from point to point (DIR/flowcurve).\n"
                   "\n"
                   "options:\n"
                   "  --out DIR   output directory (default: demo_out)\n"
                   "  --force     delete the outputs of an earlier demo in DIR first\n"
                   "  --quiet     no progress lines\n"
                   "  --help      this text\n");
            return VMR_EXIT_OK;
        case ':':
            vmr_cli_error("%s needs a value", argv[optind - 1]);
            return VMR_EXIT_USAGE;
        case 1:
            vmr_cli_error("unknown option '%s' for 'demo'", optarg);
            return VMR_EXIT_USAGE;
        default:
            vmr_cli_error("unknown option '%s' for 'demo'", argv[optind - 1]);
            return VMR_EXIT_USAGE;
        }
    }
    char *rdir = path_in(out, "run"), *fdir = path_in(out, "flowcurve"), *prep = path_in(rdir, "prepared.state");
    /* the commands' own rule applies to DIR/run and DIR/flowcurve: a second
     * demo into DIR is refused unless --force */
    char *a1[6] = {"run", "--out", rdir}, *a2[8] = {"flowcurve", "--from", prep, "--out", fdir};
    int n1 = 3, n2 = 5;
    if (force) {
        a1[n1++] = "--force";
        a2[n2++] = "--force";
    }
    if (quiet) {
        a1[n1++] = "--quiet";
        a2[n2++] = "--quiet";
    }
    int rc = vmr_cli_run(n1, a1);
    if (rc == VMR_EXIT_OK)
        rc = vmr_cli_flowcurve(n2, a2);
    if (rc == VMR_EXIT_OK)
        vmr_cli_note("finished: sheared run in %s/ (timeseries.csv, run.json), flow curve in %s/ "
                     "(flowcurve.csv, flowcurve_sigma.png, flowcurve_eta.png)", rdir, fdir);
    free(rdir);
    free(fdir);
    free(prep);
    return rc;
}
