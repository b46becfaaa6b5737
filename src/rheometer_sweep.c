/* The rheometer's transient tests as points of `vmrheo sweep`
 * (sweep.protocol = startup | creep | step_strain; vmrheo/rheometer.h):
 * the point runners, result.json of a point, and the sweep's table. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/rheometer.h"
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "protocol.h"

/* ---- the summary fields of each protocol: result.json keys and table columns ---- */

enum { F_DBL, F_LONG, F_INT };
typedef struct rfield {
    const char *name; /* key in result.json and column of the table */
    size_t off;
    int type;
    const char *fmt;  /* the column's format (that of the protocol's vmr_*_table_csv) */
} rfield;

#define D10(s, m, n) {n, offsetof(s, m), F_DBL, "%.10g"}
#define D6(s, m, n) {n, offsetof(s, m), F_DBL, "%.6g"}

static const rfield startup_fields[] = {
    D10(vmr_startup_result, rate, "rate"),
    D10(vmr_startup_result, sigma_start, "sigma_start"),
    D10(vmr_startup_result, modulus, "modulus"),
    D10(vmr_startup_result, peak_stress, "peak_stress"),
    D10(vmr_startup_result, peak_strain, "peak_strain"),
    D10(vmr_startup_result, steady_stress, "steady_stress"),
    D6(vmr_startup_result, steady_stress_err, "steady_stress_err"),
    D6(vmr_startup_result, overshoot, "overshoot"),
    {"steps", offsetof(vmr_startup_result, steps), F_LONG, "%ld"},
};

static const rfield creep_fields[] = {
    D10(vmr_creep_result, sigma0, "sigma0"),
    D10(vmr_creep_result, strain_creep, "strain_creep"),
    D10(vmr_creep_result, compliance, "compliance"),
    D10(vmr_creep_result, compliance_late, "compliance_late"),
    D10(vmr_creep_result, creep_rate, "creep_rate"),
    D6(vmr_creep_result, creep_rate_err, "creep_rate_err"),
    D10(vmr_creep_result, viscosity, "viscosity"),
    D6(vmr_creep_result, viscosity_err, "viscosity_err"),
    {"flows", offsetof(vmr_creep_result, flows), F_INT, "%d"},
    D10(vmr_creep_result, strain_end, "strain_end"),
    D10(vmr_creep_result, recovered_strain, "recovered_strain"),
    D6(vmr_creep_result, recovered_fraction, "recovered_fraction"),
    {"steps", offsetof(vmr_creep_result, steps), F_LONG, "%ld"},
};

static const rfield step_fields[] = {
    D10(vmr_step_strain_result, gamma0, "gamma0"),
    D10(vmr_step_strain_result, sigma_before, "sigma_before"),
    D10(vmr_step_strain_result, G0, "G0"),
    D10(vmr_step_strain_result, plateau, "G_plateau"),
    D6(vmr_step_strain_result, plateau_err, "G_plateau_err"),
    D6(vmr_step_strain_result, tau, "tau"),
    {"steps", offsetof(vmr_step_strain_result, steps), F_LONG, "%ld"},
};

typedef struct rproto {
    const char *name;    /* result.json "protocol" */
    const char *csvname; /* the series in the point's directory */
    const rfield *f;
    size_t nf;
    size_t size;         /* of the result struct */
} rproto;

#define NF(a) (sizeof a / sizeof a[0])
static const rproto P_STARTUP = {"startup", "startup.csv", startup_fields, NF(startup_fields),
                                 sizeof(vmr_startup_result)};
static const rproto P_CREEP = {"creep", "creep.csv", creep_fields, NF(creep_fields), sizeof(vmr_creep_result)};
static const rproto P_STEP = {"step_strain", "step_strain.csv", step_fields, NF(step_fields),
                              sizeof(vmr_step_strain_result)};

static char *point_dir(const char *dir, int index)
{
    char sub[32];
    snprintf(sub, sizeof sub, "points/pt%04d", index);
    return vmr_path_join(dir, sub);
}

static double field_get(const rfield *f, const void *r)
{
    const char *p = (const char *)r + f->off;
    return f->type == F_DBL ? *(const double *)p : f->type == F_LONG ? (double)*(const long *)p
                                                                     : (double)*(const int *)p;
}

/* a number written with the fewest digits (15 to 17) that read back to it
 * exactly (cJSON's own printing accepts 15 digits within an epsilon), null
 * for a non-finite one */
static void add_num(cJSON *o, const char *name, double v)
{
    if (!isfinite(v)) {
        cJSON_AddNullToObject(o, name);
        return;
    }
    char b[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(b, sizeof b, "%.*g", prec, v);
        if (strtod(b, NULL) == v)
            break;
    }
    cJSON_AddRawToObject(o, name, b);
}

/* result.json of a point: the protocol, the point, the summary, every
 * number read back bit for bit */
static int result_write(const char *path, const rproto *P, const vmr_sweep_point *pt, const void *r)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    cJSON_AddStringToObject(o, "protocol", P->name);
    cJSON_AddNumberToObject(o, "index", pt->index);
    add_num(o, "p0", pt->p0);
    add_num(o, "T", pt->T);
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)pt->seed);
    cJSON_AddStringToObject(o, "seed", seed);
    add_num(o, "value", pt->value);
    for (size_t i = 0; i < P->nf; i++)
        add_num(o, P->f[i].name, field_get(&P->f[i], r));
    int st = vmr_json_write(path, o);
    cJSON_Delete(o);
    return st;
}

static int result_read(const char *path, const rproto *P, vmr_sweep_point *pt, void *r)
{
    cJSON *o;
    int st = vmr_json_read(path, &o);
    if (st)
        return st;
    memset(r, 0, P->size);
    memset(pt, 0, sizeof *pt);
    const cJSON *pr = cJSON_GetObjectItemCaseSensitive(o, "protocol");
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(o, "seed");
    const cJSON *ix = cJSON_GetObjectItemCaseSensitive(o, "index");
    int ok = cJSON_IsString(pr) && strcmp(pr->valuestring, P->name) == 0 && cJSON_IsString(sd) &&
             cJSON_IsNumber(ix);
    if (ok) {
        pt->seed = strtoull(sd->valuestring, NULL, 10);
        pt->index = (int)ix->valuedouble;
    }
    static const char *const pk[3] = {"p0", "T", "value"};
    double *pv[3] = {&pt->p0, &pt->T, &pt->value};
    for (int k = 0; ok && k < 3; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, pk[k]);
        ok = cJSON_IsNumber(v) || cJSON_IsNull(v);
        *pv[k] = cJSON_IsNumber(v) ? v->valuedouble : NAN;
    }
    for (size_t i = 0; ok && i < P->nf; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, P->f[i].name);
        char *p = (char *)r + P->f[i].off;
        double x = cJSON_IsNumber(v) ? v->valuedouble : NAN;
        if (P->f[i].type == F_DBL) {
            ok = cJSON_IsNumber(v) || cJSON_IsNull(v);
            *(double *)p = x;
            continue;
        }
        /* a count or flag (steps, flows): a whole number in range, never null
         * (the writer has none; 0 would read as an arrested creep) */
        double lim = P->f[i].type == F_LONG ? 9007199254740992.0 : 2147483647.0;
        ok = cJSON_IsNumber(v) && x == floor(x) && fabs(x) <= lim;
        if (!ok)
            break;
        if (P->f[i].type == F_LONG)
            *(long *)p = (long)x;
        else
            *(int *)p = (int)x;
    }
    cJSON_Delete(o);
    return ok ? VMR_OK
              : vmr_fail(VMR_ERR_FORMAT, "%s: not a %s point result (a key is missing or mistyped)", path, P->name);
}

static int point_done(const char *dir, int index, const rproto *P, vmr_sweep_point *pt, void *r)
{
    char *d = point_dir(dir, index), *p = d ? vmr_path_join(d, "result.json") : NULL;
    vmr_sweep_point tp;
    void *tr = r ? NULL : malloc(P->size);
    int ok = p && (r || tr) && vmr_path_exists(p) && result_read(p, P, pt ? pt : &tp, r ? r : tr) == 0;
    free(tr);
    free(d);
    free(p);
    return ok;
}

static int sweep_csv(const char *path, const rproto *P, const vmr_sweep_point *pt, const void *r, int n,
                     const char *name, const double *value)
{
    if (name && !value)
        return vmr_fail(VMR_ERR_INVALID, "the %s sweep table: a column name without values", P->name);
    if (n > 0 && (!pt || !r))
        return vmr_fail(VMR_ERR_INVALID, "the %s sweep table: NULL argument", P->name);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    fputs("point", f);
    for (size_t k = 0; k < P->nf; k++)
        fprintf(f, ",%s", P->f[k].name);
    fputs(",p0,T,seed", f);
    if (name)
        fprintf(f, ",%s", name);
    fputc('\n', f);
    for (int i = 0; i < n; i++) {
        const char *x = (const char *)r + (size_t)i * P->size;
        fprintf(f, "%d", pt[i].index);
        for (size_t k = 0; k < P->nf; k++) {
            const char *q = x + P->f[k].off;
            fputc(',', f);
            if (P->f[k].type == F_DBL)
                fprintf(f, P->f[k].fmt, *(const double *)q);
            else if (P->f[k].type == F_LONG)
                fprintf(f, P->f[k].fmt, *(const long *)q);
            else
                fprintf(f, P->f[k].fmt, *(const int *)q);
        }
        fprintf(f, ",%.10g,%.10g,%llu", pt[i].p0, pt[i].T, (unsigned long long)pt[i].seed);
        if (name)
            fprintf(f, ",%.10g", value[i]);
        fputc('\n', f);
    }
    if (fclose(f) != 0) {
        free(buf);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    }
    int st = vmr_write_file_atomic(path, buf, len);
    free(buf);
    return st;
}

/* ---- the runners ---- */

/* The point's directory and its starting state (always the prepared tissue:
 * the protocols keep their checkpoints in subdirectories of pdir, and
 * vmr_*_run with resume = 1 continues them or starts from *s). */
static int point_begin(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so, const char *fn,
                       char **pdir, vmr_sim **s)
{
    *s = NULL;
    *pdir = NULL;
    if (!dir || !pt || !so)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL argument", fn);
    if (!(*pdir = point_dir(dir, pt->index)))
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    int resume = 0;
    int st = vmr_sweep_point_sim(*pdir, dir, pt, so, s, &resume);
    if (!st && !*s)
        st = vmr_fail(VMR_ERR_INVALID, "%s: no starting state for point %d", fn, pt->index);
    return st;
}

/* the series CSV and result.json of a finished point */
static int point_finish(const char *pdir, const rproto *P, const vmr_sweep_point *pt, const void *r,
                        int (*write_csv)(const char *, const void *))
{
    char *csv = vmr_path_join(pdir, P->csvname), *rp = vmr_path_join(pdir, "result.json");
    int st = csv && rp ? write_csv(csv, r) : vmr_fail(VMR_ERR_NOMEM, "out of memory");
    if (!st && (st = result_write(rp, P, pt, r)) != 0)
        st = vmr_fail_prefix(st, "writing a point result");
    free(csv);
    free(rp);
    return st;
}

static int startup_csv(const char *p, const void *r) { return vmr_startup_write_csv(p, r); }
static int creep_csv(const char *p, const void *r) { return vmr_creep_write_csv(p, r); }
static int step_csv(const char *p, const void *r) { return vmr_step_strain_write_csv(p, r); }

int vmr_startup_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                const vmr_startup_opts *o, vmr_startup_result *r)
{
    vmr_startup_result local;
    if (!r)
        r = &local;
    memset(r, 0, sizeof *r);
    if (!o)
        return vmr_fail(VMR_ERR_INVALID, "vmr_startup_sweep_point_run: NULL argument");
    char *pdir;
    vmr_sim *s;
    int st = point_begin(dir, pt, so, "vmr_startup_sweep_point_run", &pdir, &s);
    if (!st) {
        vmr_startup_opts po = *o;
        po.rate = pt->value;
        st = vmr_startup_run(s, pdir, &po, 1, r);
        if (!st)
            st = point_finish(pdir, &P_STARTUP, pt, r, startup_csv);
    }
    vmr_rheo_series_free(&r->series);
    vmr_sim_free(&s);
    free(pdir);
    return st;
}

int vmr_creep_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                              const vmr_creep_opts *o, vmr_creep_result *r)
{
    vmr_creep_result local;
    if (!r)
        r = &local;
    memset(r, 0, sizeof *r);
    if (!o)
        return vmr_fail(VMR_ERR_INVALID, "vmr_creep_sweep_point_run: NULL argument");
    char *pdir;
    vmr_sim *s;
    int st = point_begin(dir, pt, so, "vmr_creep_sweep_point_run", &pdir, &s);
    if (!st) {
        vmr_creep_opts po = *o;
        po.sigma0 = pt->value;
        st = vmr_creep_run(s, pdir, &po, 1, r);
        if (!st)
            st = point_finish(pdir, &P_CREEP, pt, r, creep_csv);
    }
    vmr_rheo_series_free(&r->series);
    vmr_sim_free(&s);
    free(pdir);
    return st;
}

int vmr_step_strain_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                    const vmr_step_strain_opts *o, vmr_step_strain_result *r)
{
    vmr_step_strain_result local;
    if (!r)
        r = &local;
    memset(r, 0, sizeof *r);
    if (!o)
        return vmr_fail(VMR_ERR_INVALID, "vmr_step_strain_sweep_point_run: NULL argument");
    char *pdir;
    vmr_sim *s;
    int st = point_begin(dir, pt, so, "vmr_step_strain_sweep_point_run", &pdir, &s);
    if (!st) {
        vmr_step_strain_opts po = *o;
        po.gamma0 = pt->value;
        st = vmr_step_strain_run(s, pdir, &po, 1, r);
        if (!st)
            st = point_finish(pdir, &P_STEP, pt, r, step_csv);
    }
    vmr_rheo_series_free(&r->series);
    vmr_sim_free(&s);
    free(pdir);
    return st;
}

/* ---- done, tables ---- */

int vmr_startup_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt, vmr_startup_result *r)
{
    return point_done(dir, index, &P_STARTUP, pt, r);
}

int vmr_creep_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt, vmr_creep_result *r)
{
    return point_done(dir, index, &P_CREEP, pt, r);
}

int vmr_step_strain_sweep_point_done(const char *dir, int index, vmr_sweep_point *pt, vmr_step_strain_result *r)
{
    return point_done(dir, index, &P_STEP, pt, r);
}

int vmr_startup_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_startup_result *r, int n,
                          const char *name, const double *value)
{
    return sweep_csv(path, &P_STARTUP, pt, r, n, name, value);
}

int vmr_creep_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_creep_result *r, int n,
                        const char *name, const double *value)
{
    return sweep_csv(path, &P_CREEP, pt, r, n, name, value);
}

int vmr_step_strain_sweep_csv(const char *path, const vmr_sweep_point *pt, const vmr_step_strain_result *r, int n,
                              const char *name, const double *value)
{
    return sweep_csv(path, &P_STEP, pt, r, n, name, value);
}
