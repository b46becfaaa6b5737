/* vmrheo sweep: the Cartesian product of p0, T, seeds and control values,
 * each point a steady-state run (or another protocol: sweep.protocol), on a local pool of worker processes or on
 * MPI ranks with dynamic load balancing; rerunning skips what is done. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "cli.h"
#include "vmrheo/io.h"
#include "outdir.h"
#include "point.h"
#include "vmrheo/flowcurve.h"
#include "vmrheo/oscillate.h"
#include "vmrheo/rheometer.h"
#include "pool.h"
#include "runcommon.h"
#ifdef VMR_HAVE_MPI
#include <mpi.h>
#endif

typedef vmr_sweep_point sweep_point;

enum { ST_PENDING = VMR_POINT_PENDING, ST_RUNNING = VMR_POINT_RUNNING, ST_DONE = VMR_POINT_DONE,
       ST_FAILED = VMR_POINT_FAILED };
static const char *state_names[] = {"pending", "running", "done", "failed"};

/* The value of sweep.key of each point (NULL: no such axis), by index. */
static double *key_of;

/* What a point runs (sweep.protocol). A protocol plugs in with its row in
 * protocols[] below: the values when sweep.values is empty, the check of a
 * point before any work, its cost for the ETA, the runner (in the worker),
 * whether a point is done, and the table. */
typedef struct sweep_protocol {
    const char *name;
    int (*values)(const vmr_cli_config *c, double *v, int max);
    int (*check)(const vmr_cli_config *c, const vmr_params *p, double value);
    double (*cost)(const vmr_cli_config *c, const vmr_sweep_point *pt);
    int (*run)(const run_opts *o, const vmr_sweep_point *pt, const char *meta, const char *tag);
    int (*done)(const char *out, int index);
    int (*table)(const run_opts *o, int n, int *state, const char *csv);
} sweep_protocol;
static const sweep_protocol *proto;

static int make_points(const vmr_cli_config *c, sweep_point **out)
{
    vmr_cli_list p0 = c->sw_p0, T = c->sw_T, seeds = c->sw_seeds, vals = c->sw_values;
    if (p0.n == 0) {
        p0.n = 1;
        p0.v[0] = c->p.p0;
    }
    if (T.n == 0) {
        T.n = 1;
        T.v[0] = c->p.T;
    }
    if (seeds.n == 0) {
        seeds.n = 1;
        seeds.v[0] = (double)c->p.seed;
    }
    if (vals.n == 0)
        vals.n = proto->values(c, vals.v, VMR_CLI_MAXLIST);
    /* sweep.key, outermost: without it one pass, the points as before */
    int nkey = c->sw_key[0] ? c->sw_key_values.n : 1;
    int n = nkey * p0.n * T.n * seeds.n * vals.n;
    sweep_point *pts = calloc((size_t)n, sizeof *pts);
    if (!pts)
        return -1;
    free(key_of);
    key_of = NULL;
    if (c->sw_key[0] && !(key_of = calloc((size_t)n, sizeof *key_of))) {
        free(pts);
        return -1;
    }
    int k = 0;
    for (int q = 0; q < nkey; q++)
        for (int a = 0; a < p0.n; a++)
            for (int b = 0; b < T.n; b++)
                for (int s = 0; s < seeds.n; s++)
                    for (int v = 0; v < vals.n; v++, k++) {
                        pts[k].index = k;
                        pts[k].p0 = p0.v[a];
                        pts[k].T = T.v[b];
                        pts[k].seed = (uint64_t)seeds.v[s];
                        pts[k].value = vals.v[v];
                        if (key_of)
                            key_of[k] = c->sw_key_values.v[q];
                    }
    *out = pts;
    return n;
}

/* ---- sweep.protocol = steady: a steady-state point (vmr_sweep_point_run) ---- */

/* the flow curve's values, increasing */
static int steady_values(const vmr_cli_config *c, double *v, int max)
{
    vmr_flowcurve_opts fo;
    vmr_flowcurve_opts_default(&fo);
    fo.values = c->fc_values.n > 0 ? c->fc_values.v : NULL;
    fo.n_values = c->fc_values.n;
    fo.min = c->fc_min;
    fo.max = c->fc_max;
    fo.points = c->fc_points;
    fo.ramp = VMR_FLOWCURVE_UP;
    return vmr_flowcurve_values(&fo, v, NULL, max);
}

static int steady_check(const vmr_cli_config *c, const vmr_params *p, double value)
{
    return vmr_cli_point_check(p, c->fc_control, value, "sweep");
}

/* A point's expected length in steps, for the ETA: flowcurve.point_steps,
 * or point_strain / (rate dt) under rate control when that comes first,
 * as the segment stops at whichever is reached first. */
static double point_cost(const vmr_cli_config *c, const sweep_point *pt)
{
    double steps = c->fc_point_steps > 0 ? (double)c->fc_point_steps : INFINITY;
    /* a rate-controlled point stops at point_strain = |rate| t (a negative
     * rate shears the other way, at the same cost) */
    if (c->fc_control == 0 && c->fc_point_strain > 0 && pt->value != 0)
        steps = fmin(steps, ceil(c->fc_point_strain / (fabs(pt->value) * c->p.dt)));
    return isfinite(steps) && steps > 0 ? steps : 1.0;
}

static char *point_dir(const char *out, int index)
{
    char sub[32];
    snprintf(sub, sizeof sub, "points/pt%04d", index);
    return vmr_cli_path(out, sub);
}

static int steady_done(const char *out, int index) { return vmr_sweep_point_done(out, index, NULL); }

static int begin_point(int index, const char *pdir, vmr_point_opts *po, void *user)
{
    return vmr_cli_point_begin(index, pdir, po, user);
}

static void end_point(int index, const char *pdir, int status, const vmr_point_result *r, void *user)
{
    vmr_cli_point_end(index, pdir, status, r, user);
}

/* the sweep options of a point: everything but the protocol's own */
static void sweep_opts_of(const run_opts *o, const char *tag, vmr_sweep_opts *so)
{
    memset(so, 0, sizeof *so);
    so->params = o->cfg.p;
    vmr_cli_prepare_opts(&o->cfg, &so->prepare);
    so->allow_unconverged = o->cfg.prep_allow_unconverged;
    so->prepared_tag = tag;
}

static int steady_run(const run_opts *o, const sweep_point *pt, const char *meta, const char *tag)
{
    vmr_sweep_opts so;
    sweep_opts_of(o, tag, &so);
    vmr_cli_point_opts(o, pt->value, meta, &so.point);
    vmr_cli_point_ctx pc;
    memset(&pc, 0, sizeof pc);
    pc.o = o;
    so.hooks.begin = begin_point;
    so.hooks.end = end_point;
    so.hooks.user = &pc;
    vmr_point_result r;
    int st = vmr_sweep_point_run(o->out, pt, &so, &r);
    return vmr_cli_segment_status(st, r.refused);
}

/* sweep.csv from every finished point, in point order. */
static int steady_table(const run_opts *o, int n, int *state, const char *csv)
{
    vmr_point_result *res = calloc((size_t)(n > 0 ? n : 1), sizeof *res);
    double *kv = calloc((size_t)(n > 0 ? n : 1), sizeof *kv);
    int *idx = calloc((size_t)(n > 0 ? n : 1), sizeof *idx);
    if (!res || !kv || !idx) {
        free(res);
        free(kv);
        free(idx);
        return VMR_ERR_NOMEM;
    }
    int k = 0;
    for (int i = 0; i < n; i++)
        if (vmr_sweep_point_done(o->out, i, &res[k])) {
            state[i] = ST_DONE;
            kv[k] = key_of ? key_of[i] : 0;
            idx[k] = i; /* the point's index, whatever points before it failed */
            k++;
        }
    /* a sweep over a key: its column, named by the key, at the end */
    int st = vmr_points_csv_points(csv, res, idx, k, key_of ? o->cfg.sw_key : NULL, key_of ? kv : NULL);
    free(res);
    free(kv);
    free(idx);
    return st;
}

/* ---- sweep.protocol = oscillate: an oscillation point (vmrheo/oscillate.h) ---- */

static void osc_opts_of(const run_opts *o, const char *meta, vmr_oscillate_opts *oo)
{
    const vmr_cli_config *c = &o->cfg;
    vmr_oscillate_opts_default(oo);
    oo->control = c->os_control;
    oo->omega = c->p.osc_frequency;
    oo->amplitude = c->p.osc_amplitude;
    oo->cycles = c->os_cycles;
    oo->transient_cycles = c->os_transient;
    oo->samples_per_cycle = c->os_samples;
    oo->nmax = c->os_harmonics;
    oo->segment = vmr_cli_segment_opts(o, meta);
}

/* the amplitude shear.amplitude */
static int osc_values(const vmr_cli_config *c, double *v, int max)
{
    if (max < 1)
        return 0;
    v[0] = c->p.osc_amplitude;
    return 1;
}

static int osc_check(const vmr_cli_config *c, const vmr_params *p, double value)
{
    run_opts o;
    memset(&o, 0, sizeof o);
    o.cfg = *c;
    o.cfg.p = *p;
    vmr_oscillate_opts oo;
    osc_opts_of(&o, NULL, &oo);
    oo.amplitude = value;
    if (vmr_oscillate_check(p, &oo) != 0) {
        vmr_cli_error("sweep: %s; no point was run", vmr_error_detail());
        return VMR_EXIT_USAGE;
    }
    return VMR_EXIT_OK;
}

static double osc_cost(const vmr_cli_config *c, const sweep_point *pt)
{
    (void)pt;
    double w = c->p.osc_frequency > 0 ? c->p.osc_frequency : 1.0;
    return ceil((c->os_transient + c->os_cycles) * 6.283185307179586 / (w * c->p.dt));
}

static int osc_run(const run_opts *o, const sweep_point *pt, const char *meta, const char *tag)
{
    vmr_sweep_opts so;
    sweep_opts_of(o, tag, &so);
    vmr_oscillate_opts oo;
    osc_opts_of(o, meta, &oo);
    vmr_cli_segment_callbacks(&oo.segment, 0, NULL);
    vmr_oscillate_result r;
    int st = vmr_oscillate_sweep_point_run(o->out, pt, &so, &oo, &r);
    return vmr_cli_segment_status(st, r.refused);
}

static int osc_done(const char *out, int index) { return vmr_oscillate_sweep_point_done(out, index, NULL); }

static int osc_table(const run_opts *o, int n, int *state, const char *csv)
{
    vmr_oscillate_result *res = calloc((size_t)(n > 0 ? n : 1), sizeof *res);
    double *kv = calloc((size_t)(n > 0 ? n : 1), sizeof *kv);
    int *idx = calloc((size_t)(n > 0 ? n : 1), sizeof *idx);
    if (!res || !kv || !idx) {
        free(res);
        free(kv);
        free(idx);
        return VMR_ERR_NOMEM;
    }
    int k = 0;
    for (int i = 0; i < n; i++)
        if (vmr_oscillate_sweep_point_done(o->out, i, &res[k])) {
            state[i] = ST_DONE;
            kv[k] = key_of ? key_of[i] : 0;
            idx[k] = i; /* the point column: the point's index, also when failed points are left out */
            k++;
        }
    int st = vmr_oscillate_csv_points(csv, res, idx, k, key_of ? o->cfg.sw_key : NULL, key_of ? kv : NULL);
    free(res);
    free(kv);
    free(idx);
    return st;
}

/* ---- sweep.protocol = startup | creep | step_strain: the rheometer's
 * transient tests (vmrheo/rheometer.h), options from [startup], [creep],
 * [step_strain] as for `vmrheo startup` etc. ---- */

/* the rheometer options of a point: its segment like `vmrheo startup`'s
 * (each phase sets its own length) */
static vmr_segment_opts rheo_segment(const run_opts *o, const char *meta)
{
    vmr_segment_opts seg = vmr_cli_segment_opts(o, meta);
    seg.steps = 0;
    seg.strain = 0;
    vmr_cli_segment_callbacks(&seg, 0, NULL);
    return seg;
}

static void startup_opts_of(const run_opts *o, const char *meta, vmr_startup_opts *so)
{
    vmr_segment_opts seg = rheo_segment(o, meta);
    vmr_cli_startup_opts(&o->cfg, &seg, so);
}

static void creep_opts_of(const run_opts *o, const char *meta, vmr_creep_opts *co)
{
    vmr_segment_opts seg = rheo_segment(o, meta);
    vmr_cli_creep_opts(&o->cfg, &seg, co);
}

static void step_opts_of(const run_opts *o, const char *meta, vmr_step_strain_opts *so)
{
    vmr_segment_opts seg = rheo_segment(o, meta);
    vmr_cli_step_strain_opts(&o->cfg, &seg, so);
}

/* a list, or the one fallback value */
static int list_or(const vmr_cli_list *l, double fallback, double *v, int max)
{
    int n = l->n > 0 ? l->n : 1;
    if (n > max)
        n = max;
    for (int i = 0; i < n; i++)
        v[i] = l->n > 0 ? l->v[i] : fallback;
    return n;
}

static int startup_values(const vmr_cli_config *c, double *v, int max) { return list_or(&c->su_rates, c->p.rate, v, max); }
static int creep_values(const vmr_cli_config *c, double *v, int max) { return list_or(&c->cr_stress, c->p.stress, v, max); }
static int step_values(const vmr_cli_config *c, double *v, int max)
{
    vmr_cli_list none = {0};
    return list_or(&none, c->ss_gamma0, v, max);
}

static int startup_check(const vmr_cli_config *c, const vmr_params *p, double value)
{
    if (!(value != 0 && isfinite(value))) {
        vmr_cli_error("sweep: a start-up rate (sweep.values, or startup.rates / shear.rate) of %g: it must be "
                      "nonzero; no point was run", value);
        return VMR_EXIT_USAGE;
    }
    if (c->su_window % 2 == 0) {
        vmr_cli_error("startup.peak_window = %d must be odd (a centred moving average)", c->su_window);
        return VMR_EXIT_USAGE;
    }
    int r = vmr_cli_point_check(p, VMR_SHEAR_RATE, value, "sweep");
    return r ? r : vmr_cli_startup_length_check(c, p, value, "sweep");
}

static int creep_check(const vmr_cli_config *c, const vmr_params *p, double value)
{
    if (!(value != 0 && isfinite(value))) {
        vmr_cli_error("sweep: a creep stress (sweep.values, or creep.stress / shear.stress) of %g: it must be "
                      "nonzero (a creep at sigma0 = 0 has no compliance); no point was run", value);
        return VMR_EXIT_USAGE;
    }
    vmr_params q = *p;
    if (c->cr_B > 0)
        q.B = c->cr_B;
    int r = vmr_cli_point_check(&q, VMR_SHEAR_STRESS, value, "sweep");
    return r ? r : vmr_cli_creep_length_check(c, p, "sweep");
}

static int step_check(const vmr_cli_config *c, const vmr_params *p, double value)
{
    if (!(value != 0 && fabs(value) <= 1)) {
        vmr_cli_error("sweep: a step strain gamma0 (sweep.values, or step_strain.gamma0) of %g: it must be nonzero "
                      "and at most 1 in magnitude; no point was run", value);
        return VMR_EXIT_USAGE;
    }
    return vmr_cli_step_strain_length_check(c, p, "sweep");
}

static double startup_cost(const vmr_cli_config *c, const sweep_point *pt)
{
    double s = pt->value != 0 ? ceil(c->su_strain / (fabs(pt->value) * c->p.dt)) : 1.0;
    return isfinite(s) && s > 0 ? s : 1.0;
}

static double creep_cost(const vmr_cli_config *c, const sweep_point *pt)
{
    (void)pt;
    double s = ceil((c->cr_time + c->cr_recovery) / c->p.dt);
    return isfinite(s) && s > 0 ? s : 1.0;
}

static double step_cost(const vmr_cli_config *c, const sweep_point *pt)
{
    (void)pt;
    double s = ceil(c->ss_time / c->p.dt);
    return isfinite(s) && s > 0 ? s : 1.0;
}

static int startup_run(const run_opts *o, const sweep_point *pt, const char *meta, const char *tag)
{
    vmr_sweep_opts so;
    sweep_opts_of(o, tag, &so);
    vmr_startup_opts uo;
    startup_opts_of(o, meta, &uo);
    vmr_startup_result r;
    int st = vmr_startup_sweep_point_run(o->out, pt, &so, &uo, &r);
    return vmr_cli_segment_status(st, r.refused);
}

static int creep_run(const run_opts *o, const sweep_point *pt, const char *meta, const char *tag)
{
    vmr_sweep_opts so;
    sweep_opts_of(o, tag, &so);
    vmr_creep_opts co;
    creep_opts_of(o, meta, &co);
    vmr_creep_result r;
    int st = vmr_creep_sweep_point_run(o->out, pt, &so, &co, &r);
    return vmr_cli_segment_status(st, r.refused);
}

static int step_run(const run_opts *o, const sweep_point *pt, const char *meta, const char *tag)
{
    vmr_sweep_opts so;
    sweep_opts_of(o, tag, &so);
    vmr_step_strain_opts ro;
    step_opts_of(o, meta, &ro);
    vmr_step_strain_result r;
    int st = vmr_step_strain_sweep_point_run(o->out, pt, &so, &ro, &r);
    return vmr_cli_segment_status(st, r.refused);
}

static int startup_done(const char *out, int index) { return vmr_startup_sweep_point_done(out, index, NULL, NULL); }
static int creep_done(const char *out, int index) { return vmr_creep_sweep_point_done(out, index, NULL, NULL); }
static int step_done(const char *out, int index) { return vmr_step_strain_sweep_point_done(out, index, NULL, NULL); }

/* the table of a rheometer protocol: the done points in order, with their
 * sweep.key value when there is a key */
#define RHEO_TABLE(fn, type, done, csvw)                                                                           \
    static int fn(const run_opts *o, int n, int *state, const char *csv)                                           \
    {                                                                                                              \
        size_t m = (size_t)(n > 0 ? n : 1);                                                                        \
        type *res = calloc(m, sizeof *res);                                                                        \
        vmr_sweep_point *pp = calloc(m, sizeof *pp);                                                               \
        double *kv = calloc(m, sizeof *kv);                                                                        \
        int st = res && pp && kv ? VMR_OK : VMR_ERR_NOMEM, k = 0;                                                  \
        for (int i = 0; !st && i < n; i++)                                                                         \
            if (done(o->out, i, &pp[k], &res[k])) {                                                                \
                state[i] = ST_DONE;                                                                                \
                kv[k] = key_of ? key_of[i] : 0;                                                                    \
                k++;                                                                                               \
            }                                                                                                      \
        if (!st)                                                                                                   \
            st = csvw(csv, pp, res, k, key_of ? o->cfg.sw_key : NULL, key_of ? kv : NULL);                         \
        free(res);                                                                                                 \
        free(pp);                                                                                                  \
        free(kv);                                                                                                  \
        return st;                                                                                                 \
    }
RHEO_TABLE(startup_table, vmr_startup_result, vmr_startup_sweep_point_done, vmr_startup_sweep_csv)
RHEO_TABLE(creep_table, vmr_creep_result, vmr_creep_sweep_point_done, vmr_creep_sweep_csv)
RHEO_TABLE(step_table, vmr_step_strain_result, vmr_step_strain_sweep_point_done, vmr_step_strain_sweep_csv)

static const sweep_protocol protocols[] = {
    [VMR_SWEEP_STEADY] = {"steady", steady_values, steady_check, point_cost, steady_run, steady_done, steady_table},
    [VMR_SWEEP_OSCILLATE] = {"oscillate", osc_values, osc_check, osc_cost, osc_run, osc_done, osc_table},
    [VMR_SWEEP_STARTUP] = {"startup", startup_values, startup_check, startup_cost, startup_run, startup_done,
                           startup_table},
    [VMR_SWEEP_CREEP] = {"creep", creep_values, creep_check, creep_cost, creep_run, creep_done, creep_table},
    [VMR_SWEEP_STEP_STRAIN] = {"step_strain", step_values, step_check, step_cost, step_run, step_done, step_table},
};

static int point_done(const char *out, int index) { return proto->done(out, index); }

/* Run one point in this process (the protocol's runner); returns an exit status. */
static int run_point(const run_opts *base, const sweep_point *pt)
{
    run_opts o = *base;
    char tag[160] = "";
    if (key_of) {
        char err[512], v[40];
        if (vmr_cli_sweep_key_apply(&o.cfg, key_of[pt->index], err, sizeof err) != 0) {
            vmr_cli_error("%s", err);
            return VMR_EXIT_USAGE;
        }
        vmr_cli_fmt_double(key_of[pt->index], v, sizeof v);
        snprintf(tag, sizeof tag, "%s_%s", o.cfg.sw_key, v);
    }
    o.cfg.p.p0 = pt->p0;
    o.cfg.p.T = pt->T;
    o.cfg.p.seed = pt->seed;
    o.quiet = 1;
    /* the meta text of the point's checkpoints: the configuration with the
     * point's p0, T and seed */
    char *meta = vmr_cli_config_text(&o.cfg);
    int rc = proto->run(&o, pt, meta, tag);
    free(meta);
    return rc;
}

/* The configuration that defines the points, for the rerun check: all of
 * it except sweep.workers, which only says how many run at once. */
static char *points_config_text(const vmr_cli_config *c)
{
    vmr_cli_config k = *c;
    k.sw_workers = 0;
    return vmr_cli_config_text(&k);
}

/* set once the pool size is known; written into every manifest */
static int manifest_workers, manifest_affinity, manifest_quota, manifest_mpi;

static int write_manifest(const run_opts *o, const sweep_point *pts, const int *state, int n)
{
    cJSON *root = vmr_cli_json_header(o, "sweep");
    char *ct = points_config_text(&o->cfg);
    if (ct)
        cJSON_AddStringToObject(root, "config_text", ct);
    free(ct);
    if (manifest_workers > 0) {
        cJSON *w = cJSON_AddObjectToObject(root, "workers");
        cJSON_AddNumberToObject(w, "count", manifest_workers);
        cJSON_AddStringToObject(w, "kind", manifest_mpi ? "mpi_ranks" : "local_processes");
        if (!manifest_mpi) {
            cJSON_AddNumberToObject(w, "cpus_affinity", manifest_affinity);
            if (manifest_quota > 0)
                cJSON_AddNumberToObject(w, "cpus_cgroup_quota", manifest_quota);
            else
                cJSON_AddNullToObject(w, "cpus_cgroup_quota");
        }
    }
    cJSON *arr = cJSON_AddArrayToObject(root, "points");
    int counts[4] = {0};
    for (int i = 0; i < n; i++) {
        cJSON *p = cJSON_CreateObject();
        char d[32], seed[32];
        snprintf(d, sizeof d, "points/pt%04d", i);
        snprintf(seed, sizeof seed, "%llu", (unsigned long long)pts[i].seed);
        cJSON_AddNumberToObject(p, "index", i);
        cJSON_AddNumberToObject(p, "p0", pts[i].p0);
        cJSON_AddNumberToObject(p, "T", pts[i].T);
        cJSON_AddStringToObject(p, "seed", seed);
        cJSON_AddNumberToObject(p, "value", pts[i].value);
        if (key_of)
            cJSON_AddNumberToObject(p, o->cfg.sw_key, key_of[i]);
        cJSON_AddStringToObject(p, "dir", d);
        cJSON_AddStringToObject(p, "state", state_names[state[i]]);
        cJSON_AddItemToArray(arr, p);
        counts[state[i]]++;
    }
    cJSON *sum = cJSON_AddObjectToObject(root, "summary");
    for (int k = 0; k < 4; k++)
        cJSON_AddNumberToObject(sum, state_names[k], counts[k]);
    char *path = vmr_cli_path(o->out, "manifest.json");
    int st = vmr_cli_write_json(path, root);
    free(path);
    cJSON_Delete(root);
    return st;
}

/* sweep.csv from every finished point, in point order (the protocol's table). */
static int merge(const run_opts *o, int n, int *state)
{
    /* a point whose result.json is there but cannot be read is damaged, not
     * pending: the table must not leave it out without saying so */
    for (int i = 0; i < n; i++) {
        char *d = point_dir(o->out, i), *p = d ? vmr_cli_path(d, "result.json") : NULL;
        int damaged = p && vmr_cli_file_exists(p) && !point_done(o->out, i);
        if (damaged)
            vmr_cli_lib_error(p, VMR_ERR_FORMAT);
        free(d);
        free(p);
        if (damaged)
            return VMR_EXIT_FAIL;
    }
    char *csv = vmr_cli_path(o->out, "sweep.csv");
    int st = csv ? proto->table(o, n, state, csv) : VMR_ERR_NOMEM;
    if (st)
        vmr_cli_lib_error("writing sweep.csv", st);
    free(csv);
    return st ? VMR_EXIT_FAIL : VMR_EXIT_OK;
}

static void summary(int n, const int *state, vmr_cli_eta_point *ep, int workers, int tty)
{
    int c[4] = {0};
    for (int i = 0; i < n; i++) {
        c[state[i]]++;
        ep[i].state = state[i];
    }
    /* weighted by each point's expected steps: points of one sweep differ
     * in cost by the ratio of their rates */
    double eta = vmr_cli_sweep_eta(ep, n, workers, vmr_cli_now());
    char e[32] = "--:--:--";
    if (eta >= 0) {
        long t = (long)(eta + 0.5);
        snprintf(e, sizeof e, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    }
    fprintf(stderr, "%ssweep: %d/%d done, %d running, %d failed, %d pending | ETA %s%s", tty ? "\r" : "",
            c[ST_DONE], n, c[ST_RUNNING], c[ST_FAILED], c[ST_PENDING], e, tty ? "   " : "\n");
}

/* The local pool: each pending point in a forked worker (cli/forkpool.c),
 * the manifest after every start and end, the summary line with its ETA. */
typedef struct local_ctx {
    const run_opts *o;
    const sweep_point *pts;
    const int *state;
    int n, workers, tty;
    vmr_cli_eta_point *ep;
    double last;
} local_ctx;

static int local_run(int i, void *user)
{
    const local_ctx *x = user;
    return run_point(x->o, &x->pts[i]);
}

static void local_event(int i, int code, void *user)
{
    local_ctx *x = user;
    if (code < 0) {
        x->ep[i].start = vmr_cli_now();
    } else if (code == 0) {
        x->ep[i].finished_now = 1;
        x->ep[i].end = vmr_cli_now();
    }
    write_manifest(x->o, x->pts, x->state, x->n);
    if (code >= 0 && !x->o->quiet) {
        int running = 0;
        for (int k = 0; k < x->n; k++)
            running += x->state[k] == ST_RUNNING;
        if (!x->tty || vmr_cli_now() - x->last > 0.2 || running == 0) {
            summary(x->n, x->state, x->ep, x->workers, x->tty);
            x->last = vmr_cli_now();
        }
    }
}

static int local_pool(const run_opts *o, const sweep_point *pts, int *state, int n, int workers)
{
    vmr_cli_eta_point *ep = calloc((size_t)(n > 0 ? n : 1), sizeof *ep);
    if (!ep) {
        vmr_cli_error("out of memory");
        return VMR_EXIT_FAIL;
    }
    for (int i = 0; i < n; i++)
        ep[i].steps = proto->cost(&o->cfg, &pts[i]);
    local_ctx x = {o, pts, state, n, workers, !o->quiet && isatty(2), ep, 0};
    /* an interrupted point is pending again: the next invocation resumes it */
    vmr_cli_fork_pool(n, state, workers, ST_PENDING, &vmr_cli_stop_signal, local_run, local_event, &x);
    if (x.tty)
        fputc('\n', stderr);
    free(ep);
    return vmr_cli_stop_signal ? VMR_EXIT_INTERRUPTED : VMR_EXIT_OK;
}

#ifdef VMR_HAVE_MPI
/* The manifest as a rank sees it after finishing a point: of the points
 * handed out so far (the first `taken` of pending), those with a result are
 * done and the others running, except the one this rank just failed. Any
 * rank may write it (atomically, so readers see one whole version); at most
 * every 2 s per rank, since it looks at every taken point. Rank 0 writes the
 * authoritative one at the end. */
static void mpi_live_manifest(const run_opts *o, const sweep_point *pts, const int *state, int n,
                              const int *pending, long taken, int failed, double *last)
{
    double now = vmr_cli_now();
    if (now - *last < 2.0)
        return;
    *last = now;
    int *st = malloc((size_t)(n > 0 ? n : 1) * sizeof *st);
    if (!st)
        return;
    memcpy(st, state, (size_t)n * sizeof *st);
    for (long j = 0; j < taken; j++) {
        int i = pending[j];
        char *d = point_dir(o->out, i), *p = d ? vmr_cli_path(d, "result.json") : NULL;
        st[i] = i == failed ? ST_FAILED : p && vmr_cli_file_exists(p) ? ST_DONE : ST_RUNNING;
        free(d);
        free(p);
    }
    write_manifest(o, pts, st, n);
    free(st);
}

/* Ranks take points from a shared counter on rank 0 (MPI_Fetch_and_op): the
 * next free point goes to whichever rank is free, whatever points cost. */
static int mpi_sweep(const run_opts *o, const sweep_point *pts, int *state, int n, int rank, int size)
{
    int *pending = malloc((size_t)(n > 0 ? n : 1) * sizeof *pending), np = 0;
    if (rank == 0)
        for (int i = 0; i < n; i++)
            if (state[i] == ST_PENDING)
                pending[np++] = i;
    MPI_Bcast(&np, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Bcast(pending, np, MPI_INT, 0, MPI_COMM_WORLD);
    long *base = NULL;
    MPI_Win win;
    MPI_Win_allocate(rank == 0 ? (MPI_Aint)sizeof(long) : 0, sizeof(long), MPI_INFO_NULL, MPI_COMM_WORLD, &base,
                     &win);
    if (rank == 0) {
        MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, win);
        *base = 0;
        MPI_Win_unlock(0, win);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    int interrupted = 0, mine = 0;
    double last_manifest = 0.0;
    for (;;) {
        long one = 1, k = 0;
        MPI_Win_lock(MPI_LOCK_SHARED, 0, 0, win);
        MPI_Fetch_and_op(&one, &k, MPI_LONG, 0, 0, MPI_SUM, win);
        MPI_Win_unlock(0, win);
        if (k >= np || vmr_cli_stop_signal)
            break;
        int rc = run_point(o, &pts[pending[k]]);
        mine++;
        if (!o->quiet)
            vmr_cli_note("sweep: rank %d finished point %d (%s)", rank, pending[k],
                    rc == 0 ? "done" : rc == VMR_EXIT_INTERRUPTED ? "interrupted" : "failed");
        if (rc == VMR_EXIT_INTERRUPTED) {
            interrupted = 1;
            break;
        }
        mpi_live_manifest(o, pts, state, n, pending, k + 1, rc == 0 ? -1 : pending[k], &last_manifest);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    int any = 0;
    MPI_Allreduce(&interrupted, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Win_free(&win);
    /* failed points are those without a result: rank 0 reads the results */
    if (rank == 0)
        for (int i = 0; i < np; i++)
            state[pending[i]] = point_done(o->out, pending[i]) ? ST_DONE : any ? ST_PENDING : ST_FAILED;
    free(pending);
    (void)size;
    return any ? VMR_EXIT_INTERRUPTED : VMR_EXIT_OK;
}
#endif

static void sweep_help(void)
{
    printf("usage: vmrheo sweep CONFIG [options]\n"
           "       mpirun -np K vmrheo sweep CONFIG [options]\n"
           "\n"
           "Run every combination of [sweep] p0, T, seeds and values (rates, or stresses with\n"
           "flowcurve.control = stress) as a steady-state point, each in DIR/points/ptNNNN;\n"
           "sweep.key with sweep.key_values adds an axis over any numeric key (e.g. active.v0),\n"
           "recorded in sweep.csv as a column named by the key. sweep.protocol = oscillate runs\n"
           "oscillation points instead ([oscillate]; sweep.values are then the amplitudes);\n"
           "startup, creep and step_strain run the rheometer's tests ([startup], [creep],\n"
           "[step_strain]; sweep.values the shear rates, the stresses sigma0, the strains gamma0).\n"
           "manifest.json records each point's state; sweep.csv merges the results. Running the\n"
           "same command again skips the points that are done and retries the failed ones;\n"
           "--force starts the sweep over.\n"
           "Under mpirun the points are spread over the ranks with dynamic load balancing.\n"
           "\n"
           "options:\n"
           "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
           "  --out DIR                output directory (default: vmrheo_out)\n"
           "  --workers K              local worker processes (default sweep.workers, 0 = usable CPUs)\n"
           "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
           "  --quiet                  no progress lines\n"
           "  --help                   this text\n");
}

int vmr_cli_sweep(int argc, char **argv)
{
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, VMR_CLI_OPT_WORKERS, sweep_help);
    if (r >= 0)
        return r;
    vmr_cli_install_log(o.quiet);
    int workers_opt = o.workers;
    const vmr_cli_config *c = &o.cfg;
    proto = &protocols[c->sw_protocol >= 0 && c->sw_protocol < (int)(sizeof protocols / sizeof protocols[0])
                           ? c->sw_protocol
                           : VMR_SWEEP_STEADY];
    if (proto == &protocols[VMR_SWEEP_STEADY] && c->fc_control == VMR_SHEAR_STRESS && c->fc_point_steps <= 0) {
        vmr_cli_error("flowcurve.point_steps must be set under stress control");
        return VMR_EXIT_USAGE;
    }
    /* every point's parameters, before any work: a point refused by
     * vmr_params_check (e.g. shear.rate dt > 1) would fail only when run */
    {
        sweep_point *chk = NULL;
        int nchk = make_points(c, &chk);
        r = nchk < 0 ? VMR_EXIT_FAIL : VMR_EXIT_OK;
        for (int i = 0; i < nchk && r == VMR_EXIT_OK; i++) {
            vmr_params p = c->p;
            vmr_cli_config *kc = NULL;
            if (key_of) {
                /* the point's configuration with its value of sweep.key (checked by the configuration) */
                kc = malloc(sizeof *kc);
                char err[512];
                if (!kc) {
                    r = VMR_EXIT_FAIL;
                    break;
                }
                *kc = *c;
                if (vmr_cli_sweep_key_apply(kc, key_of[i], err, sizeof err) != 0) {
                    vmr_cli_error("%s", err);
                    r = VMR_EXIT_USAGE;
                }
                p = kc->p;
                if (r) {
                    free(kc);
                    break;
                }
            }
            p.p0 = chk[i].p0;
            p.T = chk[i].T;
            r = proto->check(kc ? kc : c, &p, chk[i].value);
            free(kc);
        }
        free(chk);
        if (r) {
                        return r;
        }
    }
    int rank = 0, size = 1;
#ifdef VMR_HAVE_MPI
    int use_mpi = getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_RANK") || getenv("PMIX_RANK");
    if (use_mpi) {
        MPI_Init(NULL, NULL);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
    }
#endif
    /* rank 0 (or the pool's parent) holds the lock on DIR for the whole
     * sweep; workers and other ranks write only in their points/ptNNNN and
     * prepared/ under it, so they take no lock. Rerunning continues: DIR
     * may hold the sweep's own outputs, with the same configuration. */
    static const char *const own[] = {"manifest.json", "sweep.csv", "points", "prepared", NULL};
    if (rank == 0 && (r = vmr_cli_open_out(&o, VMR_OUTDIR_CONTINUE, own)) == 0) {
        char *mp = vmr_cli_path(o.out, "manifest.json"), *ct = points_config_text(c);
        unsigned char *buf = NULL;
        size_t len = 0;
        if (mp && ct && vmr_cli_file_exists(mp) && vmr_read_file(mp, &buf, &len) == 0) {
            cJSON *m = cJSON_ParseWithLength((const char *)buf, len);
            const cJSON *t = m ? cJSON_GetObjectItemCaseSensitive(m, "config_text") : NULL;
            /* a manifest of an earlier version has no config_text: nothing to compare */
            if (!m || (t && (!cJSON_IsString(t) || strcmp(t->valuestring, ct) != 0))) {
                vmr_cli_error("%s holds a sweep with another configuration%s; nothing was changed. Choose "
                              "another --out, or --force to delete it and start over",
                              o.out, m ? "" : " (unreadable manifest.json)");
                r = VMR_EXIT_USAGE;
            }
            cJSON_Delete(m);
        }
        free(buf);
        free(mp);
        free(ct);
    }
    if (rank == 0 && r != 0) {
        #ifdef VMR_HAVE_MPI
        if (use_mpi)
            MPI_Abort(MPI_COMM_WORLD, r);
#endif
        return r;
    }
#ifdef VMR_HAVE_MPI
    /* the other ranks read DIR only after rank 0 has locked it (and, with
     * --force, cleared it) */
    if (use_mpi)
        MPI_Barrier(MPI_COMM_WORLD);
#endif
    sweep_point *pts = NULL;
    int n = make_points(c, &pts);
    int *state = calloc((size_t)(n > 0 ? n : 1), sizeof *state);
    for (int i = 0; i < n; i++)
        state[i] = point_done(o.out, i) ? ST_DONE : ST_PENDING;
    if (rank == 0) {
        char *pd = vmr_cli_path(o.out, "prepared");
        vmr_cli_mkdirs(pd);
        /* before any worker starts: temporaries of an earlier, killed sweep */
        vmr_segment_remove_stale_temps(o.out);
        if (pd)
            vmr_segment_remove_stale_temps(pd);
        free(pd);
        write_manifest(&o, pts, state, n);
    }
    vmr_cli_install_signals();
    double t0 = vmr_cli_now();
    int rc, workers = size;
#ifdef VMR_HAVE_MPI
    if (use_mpi) {
        manifest_workers = size;
        manifest_mpi = 1;
        rc = mpi_sweep(&o, pts, state, n, rank, size);
    } else
#endif
    {
        workers = workers_opt >= 0 ? workers_opt : c->sw_workers;
        /* not the machine's CPUs but those this process may use: under
         * taskset, a cpuset, or a SLURM allocation of 4 CPUs on a 64-core
         * node, the affinity mask and the cgroup's CPU quota say how many */
        int usable = vmr_cli_usable_cpus(&manifest_affinity, &manifest_quota);
        if (workers <= 0)
            workers = usable;
        manifest_workers = workers;
        if (!o.quiet) {
            char q[32] = "none";
            if (manifest_quota > 0)
                snprintf(q, sizeof q, "%d CPUs", manifest_quota);
            vmr_cli_note("sweep: %d points, %d local worker%s (usable CPUs: %d in the affinity mask, cgroup quota %s)",
                    n, workers, workers == 1 ? "" : "s", manifest_affinity, q);
        }
        rc = local_pool(&o, pts, state, n, workers);
    }
    if (rank == 0) {
        int mrc = merge(&o, n, state);
        write_manifest(&o, pts, state, n);
        int failed = 0, done = 0;
        for (int i = 0; i < n; i++) {
            failed += state[i] == ST_FAILED;
            done += state[i] == ST_DONE;
        }
        if (!o.quiet)
            vmr_cli_note("sweep: %d of %d points done, %d failed, in %.1f s on %d %s; table %s/sweep.csv",
                    done, n, failed, vmr_cli_now() - t0, workers, size > 1 ? "MPI ranks" : "local workers", o.out);
        if (rc == VMR_EXIT_OK && (failed || mrc))
            rc = VMR_EXIT_FAIL;
        if (rc == VMR_EXIT_INTERRUPTED)
            vmr_cli_note("sweep interrupted; run the same command again to continue");
    }
#ifdef VMR_HAVE_MPI
    if (use_mpi) {
        MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
        MPI_Finalize();
    }
#endif
    free(pts);
    free(state);
    free(key_of);
    key_of = NULL;
    return rc;
}
