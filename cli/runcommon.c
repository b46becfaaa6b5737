/* What the commands that prepare and shear tissues share (cli/runcommon.h):
 * their options, the configuration onto the library's option structs, the
 * preparation and --from, run.json's header. */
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



void vmr_cli_run_help(FILE *f, const char *cmd)
{
    fprintf(f,
            "usage: vmrheo %s [CONFIG] [options]\n"
            "\n"
            "%s\n"
            "\n"
            "options:\n"
            "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
            "  --out DIR                output directory (default: vmrheo_out)\n"
            "%s"
            "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
            "  --quiet                  no progress line\n"
            "  --help                   this text\n"
            "\n"
            "Without CONFIG the embedded defaults apply ('vmrheo config --defaults' prints them).\n",
            cmd,
            strcmp(cmd, "run") == 0
                ? "Prepare a disordered tissue (or load one with --from) and shear it. Writes\n"
                  "timeseries.csv, prepared.state, final.state and run.json into DIR."
                : "Prepare a disordered tissue: periodic Voronoi tessellation, hot run at\n"
                  "prepare.T_hot, quench to T = 0 and FIRE minimisation. Writes prepared.state and\n"
                  "prepare.json into DIR.",
            strcmp(cmd, "run") == 0
                ? "  --from STATE             start from a saved state (skips the preparation)\n"
                  "  --resume DIR             continue the run in DIR from its last checkpoint\n"
                : "");
}

/* Apply CONFIG and the --set overrides over o->cfg, then validate. */
int vmr_cli_opts_resolve(run_opts *o)
{
    char err[1024];
    if (o->config_path && vmr_cli_config_load(&o->cfg, o->config_path, err, sizeof err) != 0) {
        vmr_cli_error("%s", err);
        return VMR_EXIT_USAGE;
    }
    for (int i = 0; i < o->nsets; i++)
        if (vmr_cli_config_override(&o->cfg, o->sets[i], err, sizeof err) != 0) {
            vmr_cli_error("%s", err);
            return VMR_EXIT_USAGE;
        }
    if (vmr_cli_config_validate(&o->cfg, err, sizeof err) != 0 ||
        (o->argc > 0 && strcmp(o->argv[0], "run") == 0 &&
         vmr_cli_config_validate_run_length(&o->cfg, err, sizeof err) != 0)) {
        vmr_cli_error("%s", err);
        return VMR_EXIT_USAGE;
    }
    vmr_set_default_threads(o->cfg.threads); /* run.threads: every tissue of the command */
    return -1;
}

/* Parse [CONFIG] and options; returns -1 on success, else an exit status.
 * With --resume the configuration is resolved later, over the checkpoint's. */
int vmr_cli_opts_parse(int argc, char **argv, run_opts *o, int allow, void (*help)(void))
{
    enum { O_SET = 256, O_OUT, O_FROM, O_RESUME, O_FORCE, O_WORKERS };
    static const struct option longopts[] = {
        {"set", required_argument, NULL, O_SET},       {"out", required_argument, NULL, O_OUT},
        {"from", required_argument, NULL, O_FROM},     {"resume", required_argument, NULL, O_RESUME},
        {"workers", required_argument, NULL, O_WORKERS}, {"force", no_argument, NULL, O_FORCE},
        {"quiet", no_argument, NULL, 'q'},             {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    memset(o, 0, sizeof *o);
    vmr_cli_config_default(&o->cfg);
    o->out = "vmrheo_out";
    o->workers = -1;
    o->argc = argc;
    o->argv = argv;
    const char *cmd = argv[0];
    /* "-": operands come back in order (code 1) and argv is not permuted
     * (the lock of the output directory records the command line); ":" a
     * missing value is reported here, not by getopt */
    optind = 0;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, "-:qh", longopts, NULL)) != -1) {
        const char *given = argv[optind - 1];
        switch (c) {
        case 'h':
            if (help)
                help();
            else
                vmr_cli_run_help(stdout, cmd);
            return VMR_EXIT_OK;
        case 'q':
            o->quiet = 1;
            break;
        case O_FORCE:
            o->force = 1;
            break;
        case O_SET:
            if (o->nsets == VMR_CLI_MAX_SETS) {
                vmr_cli_error("more than %d --set options", VMR_CLI_MAX_SETS);
                return VMR_EXIT_USAGE;
            }
            o->sets[o->nsets++] = optarg;
            break;
        case O_OUT:
            o->out = optarg;
            break;
        case O_FROM:
        case O_RESUME:
        case O_WORKERS: {
            int need = c == O_FROM ? VMR_CLI_OPT_FROM : c == O_RESUME ? VMR_CLI_OPT_RESUME : VMR_CLI_OPT_WORKERS;
            if (!(allow & need)) {
                if (strcmp(cmd, "flowcurve") == 0 && c == O_RESUME)
                    vmr_cli_error("flowcurve has no --resume: run the same command again to continue");
                else if (strcmp(cmd, "sweep") == 0 && c != O_WORKERS)
                    vmr_cli_error("unknown option '--%s' for 'sweep' (run the same command again to continue)",
                                  c == O_FROM ? "from" : "resume");
                else
                    vmr_cli_error("unknown option '%s' for '%s'", c == O_FROM ? "--from" : c == O_RESUME ? "--resume" : "--workers", cmd);
                return VMR_EXIT_USAGE;
            }
            if (c == O_FROM) {
                o->from = optarg;
            } else if (c == O_RESUME) {
                o->resume = optarg;
            } else {
                long w;
                if (vmr_cli_option_integer(cmd, "--workers", optarg, 0, 4096, &w))
                    return VMR_EXIT_USAGE;
                o->workers = (int)w;
            }
            break;
        }
        case 1:
            if (o->config_path) {
                vmr_cli_error("more than one config file given ('%s' and '%s')", o->config_path, optarg);
                return VMR_EXIT_USAGE;
            }
            o->config_path = optarg;
            break;
        case ':':
            if (optopt == O_WORKERS)
                vmr_cli_error("--workers needs a non-negative integer");
            else
                vmr_cli_error("%s needs a value", given);
            return VMR_EXIT_USAGE;
        default:
            vmr_cli_error("unknown option '%s' for '%s' (try 'vmrheo %s --help')", given, cmd, cmd);
            return VMR_EXIT_USAGE;
        }
    }
    /* operands after "--" */
    for (; optind < argc; optind++) {
        if (o->config_path) {
            vmr_cli_error("more than one config file given ('%s' and '%s')", o->config_path, argv[optind]);
            return VMR_EXIT_USAGE;
        }
        o->config_path = argv[optind];
    }
    if (o->from && o->resume) {
        vmr_cli_error("--from and --resume exclude each other");
        return VMR_EXIT_USAGE;
    }
    if (o->force && o->resume) {
        vmr_cli_error("--force and --resume exclude each other (--force deletes what --resume continues)");
        return VMR_EXIT_USAGE;
    }
    if (o->resume) {
        o->out = o->resume;
        return -1;
    }
    return vmr_cli_opts_resolve(o);
}

#define path_in vmr_cli_path


int vmr_cli_write_json(const char *path, cJSON *root)
{
    char *txt = vmr_json_print_exact(root, 1);
    if (!txt)
        return VMR_ERR_NOMEM;
    int st = vmr_write_text_line_atomic(path, txt);
    free(txt);
    return st;
}


/* The tissue keys on which a state given to --from and the configuration
 * differ (filled by vmr_cli_load_from, written into run.json). */
static cJSON *from_changes;

const cJSON *vmr_cli_from_changes(void) { return from_changes; }

cJSON *vmr_cli_json_header(const run_opts *o, const char *command)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "program", "vmrheo");
    cJSON_AddStringToObject(root, "version", vmr_version());
    cJSON_AddStringToObject(root, "simd", vmr_simd());
    cJSON_AddStringToObject(root, "command", command);
    cJSON_AddStringToObject(root, "config_file", o->config_path ? o->config_path : "(embedded defaults)");
    cJSON_AddItemToObject(root, "config", vmr_cli_config_json(&o->cfg)); /* typed, from the descriptors */
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)o->cfg.p.seed);
    cJSON_AddStringToObject(root, "seed", seed);
    cJSON_AddStringToObject(root, "stress_convention",
                            o->cfg.p.stress_convention == VMR_STRESS_VIRIAL ? "virial" : "paper");
    if (o->from && from_changes)
        cJSON_AddItemToObject(root, "from_changes", cJSON_Duplicate(from_changes, 1));
    return root;
}



int vmr_cli_sim_start(vmr_sim *s, const vmr_params *p)
{
    int st = vmr_prepare_start_run(s, p);
    if (st)
        vmr_cli_lib_error("parameters", st);
    return st;
}

static void a0_text(const vmr_params *p, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < p->n_species && used < n; i++) {
        char t[40];
        vmr_cli_fmt_double(p->A0[i], t, sizeof t);
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", t);
    }
}

/* --from STATE: the state brings the geometry (N, the mesh, the box) and the
 * configuration the physics: its tissue.p0, KA, KP and A0 are used even
 * where the state was made with other values (continuing a tissue at
 * another p0 is a legitimate protocol). That must not pass silently: each
 * differing key is named on stderr (state value -> configuration value) and
 * recorded in run.json under "from_changes". tissue.seed is not compared:
 * with --from it only keys the noise, and replicas differ in it on purpose. */
static void note_tissue_changes(const char *from, const vmr_params *st, const vmr_params *cf)
{
    cJSON_Delete(from_changes);
    from_changes = cJSON_CreateObject();
    struct {
        const char *key;
        double a, b;
    } num[] = {{"tissue.p0", st->p0, cf->p0}, {"tissue.KA", st->KA, cf->KA}, {"tissue.KP", st->KP, cf->KP}};
    char msg[2048] = "";
    size_t used = 0;
    for (size_t k = 0; k < sizeof num / sizeof num[0]; k++) {
        if (num[k].a == num[k].b)
            continue;
        cJSON *e = cJSON_AddObjectToObject(from_changes, num[k].key);
        cJSON_AddNumberToObject(e, "state", num[k].a);
        cJSON_AddNumberToObject(e, "config", num[k].b);
        char ta[40], tb[40];
        vmr_cli_fmt_double(num[k].a, ta, sizeof ta);
        vmr_cli_fmt_double(num[k].b, tb, sizeof tb);
        used += (size_t)snprintf(msg + used, sizeof msg - used, "%s%s = %s in the state, %s now",
                                 used ? "; " : "", num[k].key, ta, tb);
    }
    int a0_same = st->n_species == cf->n_species;
    for (int i = 0; a0_same && i < st->n_species; i++)
        a0_same = st->A0[i] == cf->A0[i];
    if (!a0_same && used < sizeof msg) {
        char ta[512], tb[512];
        a0_text(st, ta, sizeof ta);
        a0_text(cf, tb, sizeof tb);
        cJSON *e = cJSON_AddObjectToObject(from_changes, "tissue.A0");
        cJSON_AddStringToObject(e, "state", ta);
        cJSON_AddStringToObject(e, "config", tb);
        used += (size_t)snprintf(msg + used, sizeof msg - used, "%stissue.A0 = %s in the state, %s now",
                                 used ? "; " : "", ta, tb);
    }
    if (used)
        vmr_cli_warn("--from %s: the configuration changes the tissue: %s. The run uses the configuration's "
                     "values; set them to the state's to continue the same tissue", from, msg);
}

/* --from continues the saved state's clock: its step is the counter of the
 * thermal noise (Philox keyed by seed, stream, step), so restarting it at 0
 * would draw the first segment's random numbers again. The state keeps its
 * step, time, strain, T1 counters and noise stream; under stress control its
 * shear rate carries on (vmr_sim_set_params). A prepared state's clock is 0,
 * so a run from it is unchanged; a run of n steps continued by --from for n
 * more ends in the state of a run of 2n steps, bit for bit. The time series
 * of every segment counts step, time and strain from the segment's start. */
int vmr_cli_load_from(const run_opts *o, vmr_sim **out)
{
    vmr_sim *s = NULL;
    int st = vmr_sim_load(o->from, &s);
    if (st) {
        vmr_cli_lib_error("cannot use --from", st);
        return VMR_EXIT_USAGE;
    }
    if (vmr_sim_ncells(s) != o->cfg.p.N) {
        vmr_cli_error("tissue.N = %d does not match the %d cells of %s; set tissue.N = %d", o->cfg.p.N,
                      vmr_sim_ncells(s), o->from, vmr_sim_ncells(s));
        vmr_sim_free(&s);
        return VMR_EXIT_USAGE;
    }
    note_tissue_changes(o->from, vmr_sim_params(s), &o->cfg.p);
    st = vmr_sim_set_params(s, &o->cfg.p);
    if (st) {
        vmr_cli_lib_error("parameters", st);
        vmr_sim_free(&s);
        return VMR_EXIT_USAGE;
    }
    *out = s;
    return VMR_EXIT_OK;
}

/* vmr run and vmr prepare stop their preparation at SIGINT / SIGTERM (exit
 * 130 with a message, nothing saved); the other commands let it finish and
 * stop at the first step of the segment, with a checkpoint. */
int vmr_cli_prep_stops_on_signal = 0;

void vmr_cli_prepare_opts(const vmr_cli_config *c, vmr_prepare_opts *po)
{
    vmr_prepare_opts_default(po);
    po->T_hot = c->T_hot;
    po->time_hot = c->time_hot;
    po->minimize.algorithm = c->prep_minimizer;
    po->minimize.ftol = c->force_tol;
    po->minimize.max_iter = c->max_iter;
    po->minimize.t1_max_per_edge = c->prep_t1_max_per_edge;
    po->minimize.t1_rounds = c->prep_t1_rounds;
}

/* The preparation's progress line (a tty only, as the run's): the hot run's
 * steps and ETA, then FIRE's iterations and max |F| against the target. */
static void prep_progress(const vmr_prepare_progress *p, void *user)
{
    (void)user;
    if (strcmp(p->phase, "hot run") == 0) {
        long t = p->eta_seconds >= 0 ? (long)(p->eta_seconds + 0.5) : -1;
        if (t >= 0)
            fprintf(stderr, "\rpreparing: hot run step %ld/%ld | %.0f s | ETA %02ld:%02ld:%02ld   ", p->done,
                    p->total, p->wall, t / 3600, (t / 60) % 60, t % 60);
        else
            fprintf(stderr, "\rpreparing: hot run step %ld/%ld | %.0f s   ", p->done, p->total, p->wall);
    } else
        fprintf(stderr, "\rpreparing: FIRE iteration %ld | max |F| %.3g (target %.3g) | %.0f s   ", p->done,
                p->max_force, p->ftol, p->wall);
}

/* The preparation protocol (vmr_prepare, docs/physics.md): tessellation, hot
 * run at T_hot, instantaneous quench to T = 0, minimisation with T1s (the
 * [prepare] keys). A minimisation that does not converge still returns the
 * state, marked VMR_PREP_UNCONVERGED (vmr_cli_check_prepared decides). */
int vmr_cli_prepare_sim(const run_opts *o, vmr_sim **out, prep_info *pi)
{
    vmr_prepare_opts po;
    vmr_cli_prepare_opts(&o->cfg, &po);
    if (vmr_cli_prep_stops_on_signal)
        po.stop = vmr_cli_stop_requested;
    const int tty = !o->quiet && isatty(2);
    if (tty) {
        vmr_cli_note("preparing: %d cells, hot run of %ld steps at T = %g, then FIRE", o->cfg.p.N,
                     (long)llround(po.time_hot / o->cfg.p.dt), po.T_hot);
        po.progress = prep_progress;
        po.progress_every = o->cfg.progress_every > 0 ? o->cfg.progress_every : 1.0;
    }
    int st = vmr_prepare(&o->cfg.p, &po, out, pi);
    if (tty) {
        fputc('\n', stderr);
        if (st == VMR_OK)
            vmr_cli_note("prepared in %.1f s: hot run %.1f s, FIRE %ld iterations (max |F| %.3g)", pi->wall,
                         pi->hot_wall, pi->fire_iterations, pi->max_force);
    }
    if (st == VMR_ERR_INTERRUPTED) {
        vmr_cli_error("interrupted by signal %d during the preparation (%s: %s); nothing was saved, run the same "
                      "command again to start over", (int)vmr_cli_stop_signal, pi->phase, vmr_error_detail());
        return st;
    }
    if (st) {
        if (st == VMR_ERR_BLOWUP && strcmp(pi->phase, "FIRE minimisation") == 0)
            vmr_cli_error("%s", vmr_error_detail());
        else
            vmr_cli_lib_error(strcmp(pi->phase, "tessellation") == 0        ? "building the initial tessellation"
                              : strcmp(pi->phase, "FIRE minimisation") == 0 ? "minimisation"
                              : strcmp(pi->phase, "production start") == 0  ? "parameters"
                                                                            : pi->phase,
                              st);
        return st;
    }
    if (!pi->converged && !o->quiet)
        vmr_cli_warn("%s (max|F| = %.3g, %ld T1s during the minimisation); the prepared state is marked as not "
                     "converged", pi->noconv_detail, pi->max_force, pi->fire_t1_events);
    return VMR_OK;
}

int vmr_cli_check_prepared(const run_opts *o, const vmr_sim *s, const char *what)
{
    if (vmr_sim_prep_status(s) != VMR_PREP_UNCONVERGED)
        return VMR_EXIT_OK;
    if (o->cfg.prep_allow_unconverged) {
        if (!o->quiet)
            vmr_cli_warn("%s did not converge in its minimisation; going on because prepare.allow_unconverged = "
                         "1 (flagged: prepared_converged = 0)", what);
        return VMR_EXIT_OK;
    }
    vmr_cli_error("%s did not converge in its minimisation (prepare.max_iter = %ld, prepare.force_tol = %g): "
                  "refusing to shear an unminimised tissue; raise prepare.max_iter, or set "
                  "prepare.allow_unconverged = 1 to go on with it flagged",
                  what, o->cfg.max_iter, o->cfg.force_tol);
    return VMR_EXIT_USAGE;
}

int vmr_cli_starting_state(const run_opts *o, const char *prep, vmr_sim **base, prep_info *pi, int *loaded,
                           int *fresh)
{
    if (loaded)
        *loaded = 0;
    if (fresh)
        *fresh = 0;
    if (vmr_cli_file_exists(prep)) {
        int st = vmr_sim_load(prep, base);
        if (st) {
            vmr_cli_lib_error("cannot continue", st);
            return VMR_EXIT_USAGE;
        }
        if (loaded)
            *loaded = 1;
    } else {
        if (o->from) {
            int rc = vmr_cli_load_from(o, base);
            if (rc != 0)
                return rc;
        } else {
            prep_info tmp;
            if (vmr_cli_prepare_sim(o, base, pi ? pi : &tmp) != 0)
                return VMR_EXIT_FAIL;
            if (fresh)
                *fresh = 1;
        }
        int st = vmr_sim_save(*base, prep);
        if (st) {
            vmr_cli_lib_error("saving the prepared state", st);
            return VMR_EXIT_FAIL;
        }
    }
    return vmr_cli_check_prepared(o, *base, "the starting state (prepared.state)");
}

void vmr_cli_add_prep_json(cJSON *root, const prep_info *pi)
{
    cJSON *p = cJSON_AddObjectToObject(root, "prepare");
    cJSON_AddNumberToObject(p, "hot_steps", (double)pi->hot_steps);
    cJSON_AddNumberToObject(p, "fire_iterations", (double)pi->fire_iterations);
    cJSON_AddBoolToObject(p, "converged", pi->converged);
    cJSON_AddNumberToObject(p, "max_force", pi->max_force);
    cJSON_AddNumberToObject(p, "energy", pi->energy);
    cJSON_AddNumberToObject(p, "t1_events", (double)pi->t1_events);
    cJSON_AddNumberToObject(p, "fire_t1_events", (double)pi->fire_t1_events);
    cJSON_AddNumberToObject(p, "fire_t1_refused", (double)pi->fire_t1_refused);
    cJSON_AddNumberToObject(p, "fire_rounds", pi->fire_rounds);
    cJSON_AddNumberToObject(p, "short_edges", pi->short_edges);
    cJSON_AddNumberToObject(p, "fourfold_vertices", pi->fourfold);
    cJSON_AddNumberToObject(p, "max_force_vertex", pi->max_force_vertex);
    cJSON_AddNumberToObject(p, "wall_seconds", pi->wall);
    cJSON_AddNumberToObject(p, "hot_wall_seconds", pi->hot_wall);
}

int vmr_cli_open_out(const run_opts *o, int mode, const char *const *own)
{
    return vmr_cli_outdir_open(o->out, mode, o->force, own, o->argc, o->argv);
}

vmr_segment_opts vmr_cli_segment_opts(const run_opts *o, const char *meta)
{
    vmr_segment_opts so;
    vmr_segment_opts_default(&so);
    so.steps = o->cfg.steps;
    so.strain = o->cfg.strain;
    so.output_every = o->cfg.output_every;
    so.checkpoint_steps = o->cfg.checkpoint_every;
    so.checkpoint_wall = o->cfg.checkpoint_wall;
    so.check_every = o->cfg.check_every;
    so.progress_every = o->cfg.progress_every;
    so.meta = meta;
    return so;
}

int vmr_cli_show_progress(const run_opts *o) { return !o->quiet && isatty(2); }

int vmr_cli_same_config(const char *path, const char *cfgtext, const char *command)
{
    if (!vmr_cli_file_exists(path))
        return 0;
    unsigned char *buf;
    size_t len;
    if (vmr_read_file(path, &buf, &len) != 0)
        return -1;
    cJSON *m = cJSON_ParseWithLength((const char *)buf, len);
    free(buf);
    const cJSON *c = m ? cJSON_GetObjectItemCaseSensitive(m, "config_text") : NULL;
    const cJSON *k = m ? cJSON_GetObjectItemCaseSensitive(m, "command") : NULL;
    int same = cJSON_IsString(c) && strcmp(c->valuestring, cfgtext) == 0 &&
               (!command || (cJSON_IsString(k) && strcmp(k->valuestring, command) == 0));
    cJSON_Delete(m);
    return same ? 1 : -1;
}

void vmr_cli_startup_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_startup_opts *so)
{
    vmr_startup_opts_default(so);
    so->strain = c->su_strain;
    so->linear_strain = c->su_linear;
    so->peak_window = c->su_window;
    so->late_fraction = c->su_late;
    so->segment = *seg;
}

void vmr_cli_creep_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_creep_opts *co)
{
    vmr_creep_opts_default(co);
    co->t_creep = c->cr_time;
    co->t_recovery = c->cr_recovery;
    co->B = c->cr_B;
    co->late_fraction = c->cr_late;
    co->flow_strain = c->cr_flow_strain;
    co->segment = *seg;
}

void vmr_cli_step_strain_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_step_strain_opts *so)
{
    vmr_step_strain_opts_default(so);
    so->gamma0 = c->ss_gamma0;
    so->t_relax = c->ss_time;
    so->late_fraction = c->ss_late;
    so->segment = *seg;
}

/* a phase of n steps (time / dt, strain / (|rate| dt)) as vmr_*_run counts
 * them (vmr_rheometer_phase_steps): 0 when it runs, -1 shorter than one
 * step, 1 more steps than the library takes */
static int phase_length(double n)
{
    long k = vmr_rheometer_phase_steps(n);
    return k < 0 ? 1 : k >= 1 ? 0 : -1;
}

static int length_refused(const char *cmd, const char *key, double v, const char *what, const vmr_params *p, int how)
{
    if (how < 0)
        vmr_cli_error("%s: %s = %g %s is shorter than one step (dynamics.dt = %g); no test was run", cmd, key, v,
                      what, p->dt);
    else
        vmr_cli_error("%s: %s = %g %s needs more than 4e15 steps of dynamics.dt = %g; no test was run", cmd, key, v,
                      what, p->dt);
    return VMR_EXIT_USAGE;
}

int vmr_cli_creep_length_check(const vmr_cli_config *c, const vmr_params *p, const char *cmd)
{
    int h = phase_length(c->cr_time / p->dt);
    if (h)
        return length_refused(cmd, "creep.time", c->cr_time, "(the creep)", p, h);
    /* 0 is no recovery; a positive time of no step would drop it silently */
    if (c->cr_recovery > 0 && (h = phase_length(c->cr_recovery / p->dt)) != 0)
        return length_refused(cmd, "creep.recovery_time", c->cr_recovery, "(the recovery; 0: none)", p, h);
    return VMR_EXIT_OK;
}

int vmr_cli_startup_length_check(const vmr_cli_config *c, const vmr_params *p, double rate, const char *cmd)
{
    char what[64];
    snprintf(what, sizeof what, "at the rate %g", rate);
    int h = phase_length(c->su_strain / (fabs(rate) * p->dt));
    return h ? length_refused(cmd, "startup.strain", c->su_strain, what, p, h) : VMR_EXIT_OK;
}

int vmr_cli_step_strain_length_check(const vmr_cli_config *c, const vmr_params *p, const char *cmd)
{
    int h = phase_length(c->ss_time / p->dt);
    return h ? length_refused(cmd, "step_strain.time", c->ss_time, "(the relaxation)", p, h) : VMR_EXIT_OK;
}

int vmr_cli_reversal_length_check(const vmr_cli_config *c, const vmr_params *p, double rate, const char *cmd)
{
    char what[64];
    snprintf(what, sizeof what, "at the rate %g", rate);
    int h = phase_length(c->rv_forward / (rate * p->dt));
    if (h)
        return length_refused(cmd, "reversal.strain_forward", c->rv_forward, what, p, h);
    if ((h = phase_length(c->rv_reverse / (rate * p->dt))) != 0)
        return length_refused(cmd, "reversal.strain_reverse", c->rv_reverse, what, p, h);
    return VMR_EXIT_OK;
}
