/* Oscillatory shear: one point (a segment of whole cycles, its harmonic
 * analysis, the Lissajous-Bowditch data, result.json) and the points table
 * (vmrheo/oscillate.h, docs/protocols.md "Oscillatory shear"). */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/oscillate.h"
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmrheo/table.h"
#include "vmrheo/flowcurve.h"
#include "vmrheo/stream.h"

#define VMR_TWO_PI 6.283185307179586476925286766559
#include "protocol.h"

void vmr_oscillate_opts_default(vmr_oscillate_opts *o)
{
    memset(o, 0, sizeof *o);
    o->control = VMR_SHEAR_OSCILLATORY;
    o->amplitude = 0.01;
    o->omega = 0.01;
    o->cycles = 8;
    o->transient_cycles = 2;
    o->samples_per_cycle = 64;
    o->nmax = 7;
    vmr_segment_opts_default(&o->segment);
}

static int stress_control(const vmr_oscillate_opts *o) { return o->control == VMR_SHEAR_OSC_STRESS; }

/* steps of one period, and of the point: the whole cycles, rounded up so
 * that the last sample closes the last cycle */
static double period_steps(const vmr_oscillate_opts *o, double dt) { return VMR_TWO_PI / (o->omega * dt); }

static long total_steps(const vmr_oscillate_opts *o, double dt)
{
    return (long)ceil((o->transient_cycles + o->cycles) * period_steps(o, dt) - 1e-9);
}

static long sample_every(const vmr_oscillate_opts *o, double dt)
{
    long k = (long)floor(period_steps(o, dt) / o->samples_per_cycle);
    return k < 1 ? 1 : k;
}

int vmr_oscillate_check(const vmr_params *base, const vmr_oscillate_opts *o)
{
    const char *amp = stress_control(o) ? "sigma0" : "gamma0";
    if (o->control != VMR_SHEAR_OSCILLATORY && o->control != VMR_SHEAR_OSC_STRESS)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: the control must be oscillatory or oscillatory_stress");
    if (!(o->amplitude > 0) || !isfinite(o->amplitude))
        return vmr_fail(VMR_ERR_INVALID, "oscillation: the amplitude %s = %g must be positive", amp, o->amplitude);
    if (!(o->omega > 0) || !isfinite(o->omega))
        return vmr_fail(VMR_ERR_INVALID, "oscillation: the frequency omega = %g must be positive", o->omega);
    if (o->cycles < 1 || o->transient_cycles < 0)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: %d cycles after %d transient ones (at least 1 after 0)",
                        o->cycles, o->transient_cycles);
    if (o->nmax < 1 || o->nmax > VMR_HARMONICS_MAX)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: the highest harmonic %d is out of 1..%d", o->nmax,
                        VMR_HARMONICS_MAX);
    if (o->samples_per_cycle < 2 * o->nmax + 2)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: %d samples per cycle cannot determine %d harmonics (at "
                        "least %d)", o->samples_per_cycle, o->nmax, 2 * o->nmax + 2);
    double ps = period_steps(o, base->dt);
    if (ps < 2 * o->nmax + 2)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: omega = %g is too fast for dynamics.dt = %g (%.3g steps per "
                        "cycle, at least %d)", o->omega, base->dt, ps, 2 * o->nmax + 2);
    if ((o->transient_cycles + o->cycles) * ps > 4e15)
        return vmr_fail(VMR_ERR_INVALID, "oscillation: omega = %g with dynamics.dt = %g needs %.3g steps", o->omega,
                        base->dt, (o->transient_cycles + o->cycles) * ps);
    vmr_params p = *base;
    p.shear_mode = o->control;
    p.osc_amplitude = o->amplitude;
    p.osc_frequency = o->omega;
    int st = vmr_params_check(&p);
    if (st) {
        char d[900];
        snprintf(d, sizeof d, "%s", vmr_error_detail());
        return vmr_fail(st, "the oscillation at %s = %g, omega = %g is refused: %s", amp, o->amplitude, o->omega, d);
    }
    return VMR_OK;
}

/* the series of the completed segment, as printed: t = step dt */
static int read_series(const char *dir, double dt, double **t, double **g, double **gd, double **sg, int *n)
{
    char *path = vmr_path_join(dir, "timeseries.csv");
    if (!path)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    vmr_table *tb = NULL;
    int st = vmr_table_read(path, &tb);
    free(path);
    if (st)
        return st;
    int cs = vmr_table_column(tb, "step"), cg = vmr_table_column(tb, "strain");
    int cr = vmr_table_column(tb, "shear_rate"), cx = vmr_table_column(tb, "sigma_xy");
    size_t m = vmr_table_rows(tb);
    *t = malloc((m + 1) * sizeof **t);
    *g = malloc((m + 1) * sizeof **g);
    *gd = malloc((m + 1) * sizeof **gd);
    *sg = malloc((m + 1) * sizeof **sg);
    if (!*t || !*g || !*gd || !*sg) {
        st = vmr_fail(VMR_ERR_NOMEM, "out of memory");
        goto out;
    }
    if (cs < 0 || cg < 0 || cr < 0 || cx < 0) {
        st = vmr_fail(VMR_ERR_FORMAT, "%s: a time series without step, strain, shear_rate or sigma_xy",
                      vmr_table_path(tb));
        goto out;
    }
    for (size_t i = 0; i < m; i++) {
        double step;
        if ((st = vmr_table_number(tb, i, cs, 0, &step)) || (st = vmr_table_number(tb, i, cg, 0, *g + i)) ||
            (st = vmr_table_number(tb, i, cr, 0, *gd + i)) || (st = vmr_table_number(tb, i, cx, 0, *sg + i)))
            goto out;
        (*t)[i] = step * dt;
    }
    *n = (int)m;
out:
    vmr_table_free(&tb);
    return st;
}

static int write_lissajous(const char *dir, const double *t, const double *g, const double *gd, const double *sg,
                           int n, double omega, const vmr_harmonics_result *h, int nmax)
{
    /* the kept cycles, and the linear response c0 + Im(G* z1(gamma) e^{i theta})
     * with z1(gamma) fitted over all of them */
    double lo = VMR_TWO_PI * h->first_cycle, hi = VMR_TWO_PI * (h->first_cycle + h->cycles);
    int i0 = 0, i1;
    while (i0 < n && omega * t[i0] < lo)
        i0++;
    for (i1 = i0; i1 < n && omega * t[i1] < hi; i1++)
        ;
    int m = i1 - i0;
    double *th = malloc((size_t)(m > 0 ? m : 1) * sizeof *th);
    if (!th)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    for (int i = 0; i < m; i++)
        th[i] = omega * t[i0 + i];
    double a[VMR_HARMONICS_MAX + 1], b[VMR_HARMONICS_MAX + 1];
    int st = vmr_harmonics_fit(th, g + i0, m, nmax, a, b);
    if (st) {
        free(th);
        return vmr_fail_prefix(st, "Lissajous curve");
    }
    /* z = G* z1 = (G' + i G'')(a1 + i b1) */
    double za = h->G_storage * a[1] - h->G_loss * b[1], zb = h->G_storage * b[1] + h->G_loss * a[1];
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) {
        free(th);
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    }
    fprintf(f, "cycle,time,phase,strain,shear_rate,sigma_xy,sigma_linear\n");
    for (int i = 0; i < m; i++) {
        int c = (int)floor(th[i] / (VMR_TWO_PI));
        double ph = th[i] - VMR_TWO_PI * c;
        double lin = h->sigma_mean + za * sin(th[i]) + zb * cos(th[i]);
        fprintf(f, "%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", c, t[i0 + i], ph, g[i0 + i], gd[i0 + i], sg[i0 + i],
                lin);
    }
    free(th);
    if (fclose(f) != 0) {
        free(buf);
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    }
    char *path = vmr_path_join(dir, "lissajous.csv");
    st = path ? vmr_write_file_atomic(path, buf, len) : vmr_fail(VMR_ERR_NOMEM, "out of memory");
    free(path);
    free(buf);
    return st;
}

int vmr_oscillate_run(vmr_sim **s, const char *dir, const vmr_oscillate_opts *o, int resume,
                      vmr_oscillate_result *r)
{
    memset(r, 0, sizeof *r);
    if (!s || !dir || !o || (resume ? *s != NULL : *s == NULL))
        return vmr_fail(VMR_ERR_INVALID, "vmr_oscillate_run: %s",
                        !s || !dir || !o ? "NULL argument" : resume ? "*s must be NULL with resume" : "*s is NULL");
    if (!resume) {
        int st = vmr_oscillate_check(vmr_sim_params(*s), o);
        if (st)
            return st;
    }
    if (vmr_mkdirs(dir) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot create %s: %s", dir, strerror(errno));
    if (!resume) {
        vmr_params p = *vmr_sim_params(*s);
        p.shear_mode = o->control;
        p.osc_amplitude = o->amplitude;
        p.osc_frequency = o->omega;
        /* from rest, as the creep: the clock's reset sets the rate to shear.rate,
         * which under stress control would be the feedback's initial rate (a
         * kick by a key of rate control); the strain control sets each step's */
        if (stress_control(o))
            p.rate = 0.0;
        int st = vmr_sim_set_params(*s, &p);
        if (st)
            return vmr_fail_prefix(st, "oscillation parameters");
        vmr_sim_reset_clock(*s); /* phase 0 at the start */
    }
    /* the length and sampling follow from the options and dt (the same on
     * resume: the checkpoint's dt is the one the point started with) */
    vmr_segment_opts so = o->segment;
    so.strain = 0;
    so.keep_checkpoints = 1;
    vmr_segment_result sr;
    double dt_guess = resume ? 0 : vmr_sim_params(*s)->dt;
    if (!resume) {
        so.steps = total_steps(o, dt_guess);
        so.output_every = sample_every(o, dt_guess);
    } else {
        /* read dt from the checkpoint before running */
        vmr_sim *probe = NULL;
        int st = vmr_segment_load_checkpoint(dir, &probe, NULL, NULL);
        if (st) {
            r->refused = 1;
            return st;
        }
        double dt = vmr_sim_params(probe)->dt;
        const vmr_params *pp = vmr_sim_params(probe);
        int same = pp->shear_mode == (int)o->control && pp->osc_amplitude == o->amplitude &&
                   pp->osc_frequency == o->omega;
        vmr_sim_free(&probe);
        if (!same) {
            r->refused = 1;
            return vmr_fail(VMR_ERR_INVALID, "the checkpoint in %s is not of this oscillation (its shear.mode, "
                            "shear.amplitude or shear.frequency differ)", dir);
        }
        so.steps = total_steps(o, dt);
        so.output_every = sample_every(o, dt);
    }
    int rc = vmr_segment_run(s, dir, &so, resume, NULL, &sr);
    if (rc != VMR_OK) {
        r->refused = sr.refused;
        vmr_segment_result_free(&sr);
        return rc;
    }
    const vmr_params *p = vmr_sim_params(*s);
    r->control = o->control;
    r->amplitude = o->amplitude;
    r->omega = o->omega;
    r->steps = vmr_sim_step_count(*s) - sr.step0;
    r->output_every = so.output_every;
    r->transient_cycles = o->transient_cycles;
    r->p0 = p->p0;
    r->T = p->T;
    r->seed = p->seed;
    r->t1_events = vmr_sim_t1_count(*s) - sr.t1_0;
    vmr_segment_result_free(&sr);
    double *t = NULL, *g = NULL, *gd = NULL, *sg = NULL;
    int n = 0;
    int st = read_series(dir, p->dt, &t, &g, &gd, &sg, &n);
    if (!st) {
        vmr_harmonics_opts ho;
        vmr_harmonics_opts_default(&ho);
        ho.omega = o->omega;
        ho.transient_cycles = o->transient_cycles;
        ho.max_cycles = o->cycles;
        ho.nmax = o->nmax;
        st = vmr_harmonics_analyze(t, g, sg, n, &ho, &r->h);
        if (st)
            vmr_fail_prefix(st, dir);
    }
    if (!st)
        st = write_lissajous(dir, t, g, gd, sg, n, o->omega, &r->h, o->nmax);
    free(t);
    free(g);
    free(gd);
    free(sg);
    if (!st && !(isfinite(r->h.G_storage) && isfinite(r->h.G_loss)))
        st = vmr_fail(VMR_ERR_BLOWUP, "numerical blow-up: non-finite moduli (G' %g, G'' %g) in %s", r->h.G_storage,
                      r->h.G_loss, dir);
    if (!st) {
        char *rp = vmr_path_join(dir, "result.json");
        st = rp ? vmr_oscillate_write(rp, r) : vmr_fail(VMR_ERR_NOMEM, "out of memory");
        free(rp);
    }
    if (!st)
        vmr_segment_remove_checkpoints(dir);
    return st;
}

/* ---- sweeps ---- */

int vmr_oscillate_sweep(const vmr_sim *start, const char *dir, const vmr_oscillate_opts *o,
                        const double *amplitudes, const double *omegas, int n, const vmr_oscillate_hooks *hooks,
                        vmr_oscillate_result *res, int *state)
{
    if (!start || !dir || !o || !amplitudes || !omegas || !res || !state || n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_oscillate_sweep: NULL argument");
    for (int i = 0; i < n; i++) {
        memset(&res[i], 0, sizeof res[i]);
        state[i] = VMR_POINT_PENDING;
    }
    int rc = VMR_OK;
    for (int i = 0; i < n && rc == VMR_OK; i++) {
        char sub[32];
        snprintf(sub, sizeof sub, "points/p%03d", i);
        char *pdir = vmr_path_join(dir, sub);
        char *pres = pdir ? vmr_path_join(pdir, "result.json") : NULL;
        vmr_sim *cur = NULL;
        if (!pdir || !pres) {
            rc = vmr_fail(VMR_ERR_NOMEM, "out of memory");
        } else if (vmr_path_exists(pres) && vmr_oscillate_read(pres, &res[i]) == 0) {
            state[i] = VMR_POINT_DONE;
        } else {
            vmr_oscillate_opts po = *o;
            po.amplitude = amplitudes[i];
            po.omega = omegas[i];
            int resume = vmr_segment_has_checkpoint(pdir);
            if (!resume) {
                rc = vmr_sim_copy(start, &cur);
                if (!rc) /* independent points draw independent noise */
                    rc = vmr_sim_set_noise_stream(cur, (uint32_t)VMR_STREAM_POINT_BASE + (uint32_t)i);
            }
            state[i] = VMR_POINT_RUNNING;
            if (!rc && hooks && hooks->begin && hooks->begin(i, pdir, &po, hooks->user) != 0)
                rc = vmr_fail(VMR_ERR_IO, "point %d of the oscillation sweep in %s: its observers cannot start", i,
                              dir);
            if (!rc)
                rc = vmr_oscillate_run(&cur, pdir, &po, resume, &res[i]);
            state[i] = rc == VMR_OK ? VMR_POINT_DONE : rc == VMR_ERR_INTERRUPTED ? VMR_POINT_RUNNING : VMR_POINT_FAILED;
            if (hooks && hooks->end)
                hooks->end(i, pdir, rc, &res[i], hooks->user);
            vmr_harmonics_result_free(&res[i].h);
        }
        vmr_sim_free(&cur);
        free(pdir);
        free(pres);
    }
    return rc;
}

/* ---- result.json ---- */

enum { F_DBL, F_LONG, F_INT };
static const struct {
    const char *name;
    int type;
    size_t off;
} fields[] = {
#define D(n, f) {n, F_DBL, offsetof(vmr_oscillate_result, f)}
    D("amplitude", amplitude), D("omega", omega),
    {"steps", F_LONG, offsetof(vmr_oscillate_result, steps)},
    {"output_every", F_LONG, offsetof(vmr_oscillate_result, output_every)},
    {"transient_cycles", F_INT, offsetof(vmr_oscillate_result, transient_cycles)},
    {"cycles", F_INT, offsetof(vmr_oscillate_result, h.cycles)},
    {"first_cycle", F_INT, offsetof(vmr_oscillate_result, h.first_cycle)},
    {"min_samples", F_INT, offsetof(vmr_oscillate_result, h.min_samples)},
    D("G_storage", h.G_storage), D("G_storage_err", h.G_storage_err), D("G_loss", h.G_loss),
    D("G_loss_err", h.G_loss_err), D("G_star", h.G_star), D("G_star_err", h.G_star_err),
    D("tan_delta", h.tan_delta), D("tan_delta_err", h.tan_delta_err), D("delta", h.delta),
    D("I3_I1", h.I3_I1), D("I3_I1_err", h.I3_I1_err), D("I5_I1", h.I5_I1), D("I5_I1_err", h.I5_I1_err),
    D("gamma_amp", h.gamma_amp), D("gamma_amp_err", h.gamma_amp_err), D("sigma_amp", h.sigma_amp),
    D("sigma_amp_err", h.sigma_amp_err), D("sigma_mean", h.sigma_mean), D("p0", p0), D("T", T),
    {"t1_events", F_LONG, offsetof(vmr_oscillate_result, t1_events)},
#undef D
};
#define NFIELDS (sizeof fields / sizeof fields[0])

int vmr_oscillate_write(const char *path, const vmr_oscillate_result *r)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    cJSON_AddStringToObject(o, "protocol", "oscillate");
    cJSON_AddStringToObject(o, "control", r->control == VMR_SHEAR_OSC_STRESS ? "stress" : "strain");
    for (size_t i = 0; i < NFIELDS; i++) {
        const char *p = (const char *)r + fields[i].off;
        double v = fields[i].type == F_DBL    ? *(const double *)p
                   : fields[i].type == F_LONG ? (double)*(const long *)p
                                              : (double)*(const int *)p;
        if (isfinite(v))
            cJSON_AddNumberToObject(o, fields[i].name, v);
        else
            cJSON_AddNullToObject(o, fields[i].name);
    }
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)r->seed);
    cJSON_AddStringToObject(o, "seed", seed);
    int st = vmr_json_write(path, o);
    cJSON_Delete(o);
    return st;
}

int vmr_oscillate_read(const char *path, vmr_oscillate_result *r)
{
    cJSON *o;
    int st = vmr_json_read(path, &o);
    if (st)
        return st;
    memset(r, 0, sizeof *r);
    const cJSON *pr = cJSON_GetObjectItemCaseSensitive(o, "protocol");
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(o, "control");
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(o, "seed");
    int ok = cJSON_IsString(pr) && strcmp(pr->valuestring, "oscillate") == 0 && cJSON_IsString(c) &&
             cJSON_IsString(sd);
    if (ok) {
        r->control = strcmp(c->valuestring, "stress") == 0 ? VMR_SHEAR_OSC_STRESS : VMR_SHEAR_OSCILLATORY;
        r->seed = strtoull(sd->valuestring, NULL, 10);
    }
    for (size_t i = 0; ok && i < NFIELDS; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, fields[i].name);
        char *p = (char *)r + fields[i].off;
        double x = cJSON_IsNumber(v) ? v->valuedouble : NAN;
        if (fields[i].type == F_DBL) {
            ok = cJSON_IsNumber(v) || cJSON_IsNull(v);
            *(double *)p = x;
        } else {
            /* a count: a whole number in range (the writer never nulls one; NaN or
             * 1e300 to an integer would be undefined behaviour) */
            double lim = fields[i].type == F_LONG ? 9007199254740992.0 : 2147483647.0;
            ok = cJSON_IsNumber(v) && x == floor(x) && fabs(x) <= lim;
            if (!ok)
                break;
            if (fields[i].type == F_LONG)
                *(long *)p = (long)x;
            else
                *(int *)p = (int)x;
        }
    }
    cJSON_Delete(o);
    return ok ? VMR_OK
              : vmr_fail(VMR_ERR_FORMAT, "%s: not an oscillation result (a key is missing or mistyped)", path);
}

int vmr_oscillate_csv(const char *path, const vmr_oscillate_result *r, int n)
{
    return vmr_oscillate_csv_column(path, r, n, NULL, NULL);
}

int vmr_oscillate_csv_column(const char *path, const vmr_oscillate_result *r, int n, const char *name,
                             const double *value)
{
    return vmr_oscillate_csv_points(path, r, NULL, n, name, value);
}

int vmr_oscillate_csv_points(const char *path, const vmr_oscillate_result *r, const int *point, int n,
                             const char *name, const double *value)
{
    if (name && !value)
        return vmr_fail(VMR_ERR_INVALID, "vmr_oscillate_csv_column: a column name without values");
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    fprintf(f, "point,control,amplitude,gamma0,omega,G_storage,G_storage_err,G_loss,G_loss_err,G_star,G_star_err,"
               "tan_delta,tan_delta_err,delta,I3_I1,I3_I1_err,I5_I1,I5_I1_err,sigma_amp,gamma_amp,sigma_mean,cycles,"
               "p0,T,seed,steps,t1_events");
    if (name)
        fprintf(f, ",%s", name);
    fputc('\n', f);
    for (int i = 0; i < n; i++) {
        const vmr_oscillate_result *x = r + i;
        const vmr_harmonics_result *h = &x->h;
        fprintf(f,
                "%d,%s,%.10g,%.10g,%.10g,%.10g,%.6g,%.10g,%.6g,%.10g,%.6g,%.10g,%.6g,%.10g,%.10g,%.6g,%.10g,%.6g,"
                "%.10g,%.10g,%.10g,%d,%.10g,%.10g,%llu,%ld,%ld",
                point ? point[i] : i, x->control == VMR_SHEAR_OSC_STRESS ? "stress" : "strain", x->amplitude,
                x->control == VMR_SHEAR_OSC_STRESS ? h->gamma_amp : x->amplitude, x->omega,
                h->G_storage, h->G_storage_err, h->G_loss, h->G_loss_err, h->G_star, h->G_star_err, h->tan_delta,
                h->tan_delta_err, h->delta, h->I3_I1, h->I3_I1_err, h->I5_I1, h->I5_I1_err, h->sigma_amp,
                h->gamma_amp, h->sigma_mean, h->cycles, x->p0, x->T, (unsigned long long)x->seed, x->steps,
                x->t1_events);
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
