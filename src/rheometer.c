/* The virtual rheometer's transient tests: creep and recovery, start-up,
 * step strain, shear reversal (vmrheo/rheometer.h, docs/protocols.md). Each
 * test is a sequence of checkpointed segments, one directory per phase; the
 * analysis reads the phases' time series back by column name. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/rheometer.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "protocol.h"
#include "vmrheo/steady.h"
#include "vmrheo/table.h"

/* ------------------------------------------------------------------ series */

void vmr_rheo_series_free(vmr_rheo_series *s)
{
    if (!s)
        return;
    free(s->t);
    free(s->strain);
    free(s->sigma);
    free(s->gdot);
    free(s->phase);
    memset(s, 0, sizeof *s);
}

static int series_push(vmr_rheo_series *s, int *cap, double t, double g, double sig, double gd, int ph)
{
    if (s->n == *cap) {
        int nc = *cap ? 2 * *cap : 256;
        double *a = realloc(s->t, (size_t)nc * sizeof *a);
        if (a)
            s->t = a;
        double *b = realloc(s->strain, (size_t)nc * sizeof *b);
        if (b)
            s->strain = b;
        double *c = realloc(s->sigma, (size_t)nc * sizeof *c);
        if (c)
            s->sigma = c;
        double *d = realloc(s->gdot, (size_t)nc * sizeof *d);
        if (d)
            s->gdot = d;
        int *e = realloc(s->phase, (size_t)nc * sizeof *e);
        if (e)
            s->phase = e;
        if (!a || !b || !c || !d || !e)
            return vmr_fail(VMR_ERR_NOMEM, "time series of %d rows", nc);
        *cap = nc;
    }
    s->t[s->n] = t;
    s->strain[s->n] = g;
    s->sigma[s->n] = sig;
    s->gdot[s->n] = gd;
    s->phase[s->n] = ph;
    s->n++;
    return VMR_OK;
}

/* Append the rows of DIR/timeseries.csv (time and strain shifted by t0, g0;
 * the first row dropped when skip_first: it repeats the previous phase's
 * last row). */
static int series_read(vmr_rheo_series *s, int *cap, const char *pdir, double t0, double g0, int phase,
                       int skip_first)
{
    char *path = vmr_path_join(pdir, "timeseries.csv");
    if (!path)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    vmr_table *tb = NULL;
    int st = vmr_table_read(path, &tb);
    if (st) {
        free(path);
        return st;
    }
    static const char *names[4] = {"time", "strain", "sigma_xy", "shear_rate"};
    int col[4];
    for (int k = 0; k < 4 && !st; k++)
        if ((col[k] = vmr_table_column(tb, names[k])) < 0)
            st = vmr_fail(VMR_ERR_FORMAT, "%s has no column %s", path, names[k]);
    size_t n = vmr_table_rows(tb);
    for (size_t i = skip_first ? 1 : 0; i < n && !st; i++) {
        double v[4];
        for (int k = 0; k < 4 && !st; k++)
            st = vmr_table_number(tb, i, col[k], 0, &v[k]);
        if (!st)
            st = series_push(s, cap, t0 + v[0], g0 + v[1], v[2], v[3], phase);
    }
    vmr_table_free(&tb);
    free(path);
    return st;
}

/* ------------------------------------------------------------------ phases */

typedef int (*phase_prep)(vmr_sim *s, const void *user);

/* Run (or skip, or continue) the phase NAME of a protocol in DIR/NAME for
 * steps steps. With resume: a phase with its final state is loaded into *s
 * (replacing it), one with a checkpoint continues from it; else *s (which
 * must hold the state the phase starts from) gets prep, then the segment. */
static int run_phase(vmr_sim **s, const char *dir, const char *name, long steps, const vmr_segment_opts *tmpl,
                     int resume, phase_prep prep, const void *pu, int *refused)
{
    char *pdir = vmr_path_join(dir, name);
    char *fin = pdir ? vmr_path_join(pdir, "final.state") : NULL;
    char *tsp = pdir ? vmr_path_join(pdir, "timeseries.csv") : NULL;
    int st = VMR_OK;
    if (!pdir || !fin || !tsp) {
        st = vmr_fail(VMR_ERR_NOMEM, "out of memory");
        goto out;
    }
    if (vmr_mkdirs(pdir) != 0) {
        st = vmr_fail(VMR_ERR_IO, "cannot create %s: %s", pdir, strerror(errno));
        goto out;
    }
    if (resume && vmr_path_exists(fin) && vmr_path_exists(tsp)) {
        vmr_sim *t = NULL;
        st = vmr_sim_load(fin, &t);
        if (st) {
            st = vmr_fail_prefix(st, fin);
            goto out;
        }
        vmr_sim_free(s);
        *s = t;
        goto out;
    }
    vmr_segment_opts so = *tmpl;
    so.steps = steps;
    so.strain = 0.0;
    so.keep_checkpoints = 0;
    vmr_segment_result sr;
    if (resume && vmr_segment_has_checkpoint(pdir)) {
        vmr_sim_free(s);
        st = vmr_segment_run(s, pdir, &so, 1, NULL, &sr);
    } else {
        if (!*s) {
            st = vmr_fail(VMR_ERR_INVALID, "the phase %s in %s has no state to start from (the earlier phase "
                          "left none, or no start state was given)", name, dir);
            goto out;
        }
        if (prep && (st = prep(*s, pu)) != 0)
            goto out;
        st = vmr_segment_run(s, pdir, &so, 0, NULL, &sr);
    }
    if (sr.refused && refused)
        *refused = 1;
    vmr_segment_result_free(&sr);
out:
    free(pdir);
    free(fin);
    free(tsp);
    return st;
}

/* set the shear mode, rate and stress (and optionally B) of s */
typedef struct shear_set {
    int mode;
    double rate, stress, B;
    int keep_rate; /* stress control: keep the current rate (the feedback's state) */
} shear_set;

static int prep_shear(vmr_sim *s, const void *u)
{
    const shear_set *x = u;
    vmr_params p = *vmr_sim_params(s);
    int st;
    if (x->mode == VMR_SHEAR_STRESS && !x->keep_rate) {
        /* from rest: the rate to 0 first (set_params keeps the rate under stress control) */
        p.shear_mode = VMR_SHEAR_RATE;
        p.rate = 0.0;
        if ((st = vmr_sim_set_params(s, &p)) != 0)
            return vmr_fail_prefix(st, "shear parameters");
    }
    p.shear_mode = x->mode;
    if (x->mode == VMR_SHEAR_RATE)
        p.rate = x->rate;
    else
        p.stress = x->stress;
    if (x->B > 0)
        p.B = x->B;
    if ((st = vmr_sim_set_params(s, &p)) != 0)
        return vmr_fail_prefix(st, "shear parameters");
    return VMR_OK;
}

static int start_copy(const vmr_sim *start, vmr_sim **s)
{
    *s = NULL;
    return start ? vmr_sim_copy(start, s) : VMR_OK;
}

/* -1 beyond VMR_PHASE_STEPS_MAX, where llround would be out of the range of
 * a long (its value unspecified) and no run would end anyway. */
#define VMR_PHASE_STEPS_MAX 4e15
long vmr_rheometer_phase_steps(double n) { return n < VMR_PHASE_STEPS_MAX ? (long)llround(n) : -1; }
#define steps_of vmr_rheometer_phase_steps

/* mean of x[i0 .. i1-1] and its blocking error (NAN with fewer than 8 rows) */
static void late_mean(const double *x, int i0, int i1, double *mean, double *err)
{
    int n = i1 - i0;
    *mean = *err = NAN;
    if (n <= 0)
        return;
    int nb, bs;
    if (n >= 8 && vmr_steady_block_error(x + i0, n, 8, mean, err, &nb, &bs) == 0)
        return;
    double s = 0;
    for (int i = i0; i < i1; i++)
        s += x[i];
    *mean = s / n;
    *err = NAN;
}

/* first row of phase ph with t >= tmin (n if none) and one past its last row */
static void phase_rows(const vmr_rheo_series *s, int ph, double tmin, int *i0, int *i1)
{
    *i0 = *i1 = -1;
    for (int i = 0; i < s->n; i++)
        if (s->phase[i] == ph) {
            if (*i0 < 0 && s->t[i] >= tmin)
                *i0 = i;
            *i1 = i + 1;
        }
    if (*i1 < 0)
        *i0 = *i1 = 0;
    else if (*i0 < 0)
        *i0 = *i1;
}

static int check_frac(double f, const char *what)
{
    if (!(f > 0 && f <= 1))
        return vmr_fail(VMR_ERR_INVALID, "%s = %g must be in (0, 1]", what, f);
    return VMR_OK;
}

/* ------------------------------------------------------------------ CSV */

typedef struct csvw {
    char *buf;
    size_t len;
    FILE *f;
} csvw;

static int csv_open(csvw *w, const char *path)
{
    w->buf = NULL;
    w->len = 0;
    w->f = open_memstream(&w->buf, &w->len);
    return w->f ? VMR_OK : vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
}

static int csv_close(csvw *w, const char *path)
{
    if (fclose(w->f) != 0) {
        free(w->buf);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    }
    int st = vmr_write_file_atomic(path, w->buf, w->len);
    free(w->buf);
    return st;
}

/* dt of the start or of a phase's saved state (resume without a start) */
static double phase_dt(const vmr_sim *start, const char *dir, const char *name)
{
    if (start)
        return vmr_sim_params(start)->dt;
    char *p = vmr_path_join(dir, name);
    double dt = NAN;
    vmr_sim *t = NULL;
    if (p && vmr_segment_load_checkpoint(p, &t, NULL, NULL) == 0)
        dt = vmr_sim_params(t)->dt;
    vmr_sim_free(&t);
    char *f = p ? vmr_path_join(p, "final.state") : NULL;
    if (!(dt > 0) && f && vmr_sim_load(f, &t) == 0)
        dt = vmr_sim_params(t)->dt;
    vmr_sim_free(&t);
    free(f);
    free(p);
    return dt;
}

/* ------------------------------------------------------------------ creep */

void vmr_creep_opts_default(vmr_creep_opts *o)
{
    memset(o, 0, sizeof *o);
    o->sigma0 = 0.01;
    o->t_creep = 500.0;
    o->t_recovery = 500.0;
    o->B = 0.0;
    o->late_fraction = 0.5;
    o->flow_strain = 0.02;
    vmr_segment_opts_default(&o->segment);
}

void vmr_creep_result_free(vmr_creep_result *r)
{
    if (r)
        vmr_rheo_series_free(&r->series);
}

int vmr_creep_run(const vmr_sim *start, const char *dir, const vmr_creep_opts *o, int resume, vmr_creep_result *r)
{
    memset(r, 0, sizeof *r);
    if (!dir || !o || (!start && !resume))
        return vmr_fail(VMR_ERR_INVALID, "vmr_creep_run: NULL argument");
    int st = check_frac(o->late_fraction, "creep late_fraction");
    if (st)
        return st;
    if (!(o->t_creep > 0) || !(o->t_recovery >= 0) || !(o->B >= 0) || !isfinite(o->sigma0))
        return vmr_fail(VMR_ERR_INVALID, "creep: t_creep = %g must be positive, t_recovery = %g and B = %g "
                        "non-negative, sigma0 = %g finite", o->t_creep, o->t_recovery, o->B, o->sigma0);
    r->sigma0 = o->sigma0;
    double dt = phase_dt(start, dir, "creep");
    if (!(dt > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "creep in %s: nothing to resume and no start state", dir);
    if (start) {
        vmr_params pc = *vmr_sim_params(start);
        pc.shear_mode = VMR_SHEAR_STRESS;
        pc.stress = o->sigma0;
        if (o->B > 0)
            pc.B = o->B;
        if ((st = vmr_params_check(&pc)) != 0)
            return vmr_fail_prefix(st, "creep parameters");
    }
    long n1, n2;
    shear_set c1 = {VMR_SHEAR_STRESS, 0, o->sigma0, o->B, 0}, c2 = {VMR_SHEAR_STRESS, 0, 0.0, o->B, 1};
    n1 = steps_of(o->t_creep / dt);
    n2 = steps_of(o->t_recovery / dt);
    if (n1 < 0 || n2 < 0)
        return vmr_fail(VMR_ERR_INVALID, "creep: t_creep = %g and t_recovery = %g at dt = %g need more than %g steps",
                        o->t_creep, o->t_recovery, dt, VMR_PHASE_STEPS_MAX);
    if (n1 < 1)
        return vmr_fail(VMR_ERR_INVALID, "creep: t_creep = %g is shorter than a step (dt = %g)", o->t_creep, dt);
    if (o->t_recovery > 0 && n2 < 1) /* 0 is no recovery; this one would be dropped silently */
        return vmr_fail(VMR_ERR_INVALID, "creep: t_recovery = %g is shorter than a step (dt = %g; 0: no recovery)",
                        o->t_recovery, dt);
    vmr_sim *s = NULL;
    if ((st = start_copy(start, &s)) != 0)
        return st;
    st = run_phase(&s, dir, "creep", n1, &o->segment, resume, prep_shear, &c1, &r->refused);
    if (!st && n2 > 0)
        st = run_phase(&s, dir, "recovery", n2, &o->segment, resume, prep_shear, &c2, &r->refused);
    vmr_sim_free(&s);
    if (st)
        return st;
    r->steps = n1 + n2;
    /* the series */
    int cap = 0;
    char *p1 = vmr_path_join(dir, "creep"), *p2 = vmr_path_join(dir, "recovery");
    st = p1 && p2 ? series_read(&r->series, &cap, p1, 0.0, 0.0, 0, 0) : VMR_ERR_NOMEM;
    vmr_rheo_series *S = &r->series;
    if (!st && S->n < 2)
        st = vmr_fail(VMR_ERR_FORMAT, "creep in %s: a series of %d rows", dir, S->n);
    if (!st) {
        r->strain_creep = S->strain[S->n - 1];
        r->compliance = r->strain_creep / o->sigma0;
    }
    if (!st && n2 > 0)
        st = series_read(S, &cap, p2, S->t[S->n - 1], S->strain[S->n - 1], 1, 1);
    free(p1);
    free(p2);
    if (st)
        return st;
    int i0, i1;
    phase_rows(S, 0, (1.0 - o->late_fraction) * o->t_creep, &i0, &i1);
    late_mean(S->gdot, i0, i1, &r->creep_rate, &r->creep_rate_err);
    double jm = 0;
    for (int i = i0; i < i1; i++)
        jm += S->strain[i] / o->sigma0;
    r->compliance_late = i1 > i0 ? jm / (i1 - i0) : NAN;
    r->viscosity = o->sigma0 / r->creep_rate;
    r->viscosity_err = fabs(r->viscosity) * r->creep_rate_err / fabs(r->creep_rate);
    double late_strain = i1 > i0 ? S->strain[i1 - 1] - S->strain[i0] : 0.0;
    /* without a blocking error (too few late rows) the late strain alone
     * decides: a creep that ran off by a strain of 100 did not arrest */
    r->flows = (!isfinite(r->creep_rate_err) || fabs(r->creep_rate) > 3.0 * r->creep_rate_err) &&
               fabs(late_strain) >= o->flow_strain;
    r->strain_end = S->strain[S->n - 1];
    r->recovered_strain = r->strain_creep - r->strain_end;
    r->recovered_fraction = r->recovered_strain / r->strain_creep;
    return VMR_OK;
}

int vmr_creep_sweep(const vmr_sim *start, const char *dir, const double *sigma0, int n, const vmr_creep_opts *o,
                    int resume, vmr_creep_result *r)
{
    if (!dir || !o || !sigma0 || !r || n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_creep_sweep: NULL argument");
    for (int i = 0; i < n; i++)
        memset(r + i, 0, sizeof r[i]);
    for (int i = 0; i < n; i++) {
        char name[32];
        snprintf(name, sizeof name, "s%03d", i);
        char *d = vmr_path_join(dir, name);
        if (!d)
            return vmr_fail(VMR_ERR_NOMEM, "out of memory");
        vmr_creep_opts oi = *o;
        oi.sigma0 = sigma0[i];
        int st = vmr_creep_run(start, d, &oi, resume, r + i);
        if (st) {
            char msg[64];
            snprintf(msg, sizeof msg, "creep at sigma0 = %g", sigma0[i]);
            st = st == VMR_ERR_INTERRUPTED ? st : vmr_fail_prefix(st, msg);
        }
        free(d);
        if (st)
            return st;
    }
    return VMR_OK;
}

void vmr_creep_yield_bracket(const vmr_creep_result *r, int n, double *lo, double *hi)
{
    double h = NAN, l = NAN;
    for (int i = 0; i < n; i++)
        if (r[i].flows && (isnan(h) || fabs(r[i].sigma0) < h))
            h = fabs(r[i].sigma0);
    for (int i = 0; i < n; i++)
        if (!r[i].flows && (isnan(h) || fabs(r[i].sigma0) < h) && (isnan(l) || fabs(r[i].sigma0) > l))
            l = fabs(r[i].sigma0);
    if (lo)
        *lo = l;
    if (hi)
        *hi = h;
}

int vmr_creep_write_csv(const char *path, const vmr_creep_result *r)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    fprintf(w.f, "t,strain,compliance,sigma_xy,shear_rate,phase\n");
    for (int i = 0; i < S->n; i++)
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g,%.10g,%s\n", S->t[i], S->strain[i], S->strain[i] / r->sigma0,
                S->sigma[i], S->gdot[i], S->phase[i] ? "recovery" : "creep");
    return csv_close(&w, path);
}

int vmr_creep_table_csv(const char *path, const vmr_creep_result *r, int n)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    fprintf(w.f, "sigma0,strain_creep,compliance,compliance_late,creep_rate,creep_rate_err,viscosity,viscosity_err,"
                 "flows,strain_end,recovered_strain,recovered_fraction,steps\n");
    for (int i = 0; i < n; i++) {
        const vmr_creep_result *x = r + i;
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.10g,%.6g,%d,%.10g,%.10g,%.6g,%ld\n", x->sigma0,
                x->strain_creep, x->compliance, x->compliance_late, x->creep_rate, x->creep_rate_err, x->viscosity,
                x->viscosity_err, x->flows, x->strain_end, x->recovered_strain, x->recovered_fraction, x->steps);
    }
    return csv_close(&w, path);
}

/* ------------------------------------------------------------------ start-up */

void vmr_startup_opts_default(vmr_startup_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rate = 1e-3;
    o->strain = 2.0;
    o->linear_strain = 0.02;
    o->peak_window = 1;
    o->late_fraction = 0.5;
    vmr_segment_opts_default(&o->segment);
}

void vmr_startup_result_free(vmr_startup_result *r)
{
    if (r)
        vmr_rheo_series_free(&r->series);
}

int vmr_startup_run(const vmr_sim *start, const char *dir, const vmr_startup_opts *o, int resume,
                    vmr_startup_result *r)
{
    memset(r, 0, sizeof *r);
    if (!dir || !o || (!start && !resume))
        return vmr_fail(VMR_ERR_INVALID, "vmr_startup_run: NULL argument");
    int st = check_frac(o->late_fraction, "startup late_fraction");
    if (st)
        return st;
    if (!(o->rate != 0 && isfinite(o->rate)) || !(o->strain > 0) || !(o->linear_strain > 0) || o->peak_window < 1 ||
        o->peak_window % 2 == 0)
        return vmr_fail(VMR_ERR_INVALID, "start-up: rate = %g must be nonzero, strain = %g and linear_strain = %g "
                        "positive, peak_window = %d odd and positive", o->rate, o->strain, o->linear_strain,
                        o->peak_window);
    r->rate = o->rate;
    double dt = phase_dt(start, dir, "startup");
    if (!(dt > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "start-up in %s: nothing to resume and no start state", dir);
    long n = steps_of(o->strain / (fabs(o->rate) * dt));
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "start-up: strain %g at rate %g needs more than %g steps", o->strain,
                        o->rate, VMR_PHASE_STEPS_MAX);
    if (n < 1)
        return vmr_fail(VMR_ERR_INVALID, "start-up: strain %g at rate %g is shorter than a step", o->strain, o->rate);
    if (start) {
        vmr_params p = *vmr_sim_params(start);
        p.shear_mode = VMR_SHEAR_RATE;
        p.rate = o->rate;
        if ((st = vmr_params_check(&p)) != 0)
            return vmr_fail_prefix(st, "start-up parameters");
    }
    vmr_sim *s = NULL;
    if ((st = start_copy(start, &s)) != 0)
        return st;
    shear_set c = {VMR_SHEAR_RATE, o->rate, 0, 0, 0};
    st = run_phase(&s, dir, "startup", n, &o->segment, resume, prep_shear, &c, &r->refused);
    vmr_sim_free(&s);
    if (st)
        return st;
    r->steps = n;
    int cap = 0;
    char *pd = vmr_path_join(dir, "startup");
    st = pd ? series_read(&r->series, &cap, pd, 0.0, 0.0, 0, 0) : VMR_ERR_NOMEM;
    free(pd);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    if (S->n < 2)
        return vmr_fail(VMR_ERR_FORMAT, "start-up in %s: a series of %d rows", dir, S->n);
    double sgn = o->rate > 0 ? 1.0 : -1.0; /* the stress and strain of a negative rate, mirrored */
    r->sigma_start = S->sigma[0];
    double sxy = 0, sxx = 0;
    for (int i = 1; i < S->n; i++) {
        double g = sgn * S->strain[i];
        if (g > o->linear_strain)
            break;
        sxy += g * sgn * (S->sigma[i] - r->sigma_start);
        sxx += g * g;
    }
    r->modulus = sxx > 0 ? sxy / sxx : NAN;
    int h = o->peak_window / 2, ip = -1;
    double best = -HUGE_VAL;
    for (int i = 0; i < S->n; i++) {
        int a = i - h < 0 ? 0 : i - h, b = i + h >= S->n ? S->n - 1 : i + h;
        double m = 0;
        for (int k = a; k <= b; k++)
            m += sgn * S->sigma[k];
        m /= (b - a + 1);
        if (m > best) {
            best = m;
            ip = i;
        }
    }
    r->peak_stress = sgn * best;
    r->peak_strain = S->strain[ip];
    int i0 = 0;
    while (i0 < S->n && fabs(S->strain[i0]) < (1.0 - o->late_fraction) * o->strain)
        i0++;
    late_mean(S->sigma, i0, S->n, &r->steady_stress, &r->steady_stress_err);
    r->overshoot = r->peak_stress / r->steady_stress;
    return VMR_OK;
}

int vmr_startup_sweep(const vmr_sim *start, const char *dir, const double *rates, int n, const vmr_startup_opts *o,
                      int resume, vmr_startup_result *r)
{
    if (!dir || !o || !rates || !r || n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_startup_sweep: NULL argument");
    for (int i = 0; i < n; i++)
        memset(r + i, 0, sizeof r[i]);
    for (int i = 0; i < n; i++) {
        char name[32];
        snprintf(name, sizeof name, "r%03d", i);
        char *d = vmr_path_join(dir, name);
        if (!d)
            return vmr_fail(VMR_ERR_NOMEM, "out of memory");
        vmr_startup_opts oi = *o;
        oi.rate = rates[i];
        int st = vmr_startup_run(start, d, &oi, resume, r + i);
        if (st) {
            char msg[64];
            snprintf(msg, sizeof msg, "start-up at rate %g", rates[i]);
            st = st == VMR_ERR_INTERRUPTED ? st : vmr_fail_prefix(st, msg);
        }
        free(d);
        if (st)
            return st;
    }
    return VMR_OK;
}

int vmr_startup_write_csv(const char *path, const vmr_startup_result *r)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    fprintf(w.f, "t,strain,sigma_xy,shear_rate\n");
    for (int i = 0; i < S->n; i++)
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g\n", S->t[i], S->strain[i], S->sigma[i], S->gdot[i]);
    return csv_close(&w, path);
}

int vmr_startup_table_csv(const char *path, const vmr_startup_result *r, int n)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    fprintf(w.f, "rate,sigma_start,modulus,peak_stress,peak_strain,steady_stress,steady_stress_err,overshoot,steps\n");
    for (int i = 0; i < n; i++) {
        const vmr_startup_result *x = r + i;
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%ld\n", x->rate, x->sigma_start, x->modulus,
                x->peak_stress, x->peak_strain, x->steady_stress, x->steady_stress_err, x->overshoot, x->steps);
    }
    return csv_close(&w, path);
}

/* ------------------------------------------------------------------ step strain */

void vmr_step_strain_opts_default(vmr_step_strain_opts *o)
{
    memset(o, 0, sizeof *o);
    o->gamma0 = 0.01;
    o->t_relax = 200.0;
    o->late_fraction = 0.5;
    vmr_segment_opts_default(&o->segment);
}

void vmr_step_strain_result_free(vmr_step_strain_result *r)
{
    if (r)
        vmr_rheo_series_free(&r->series);
}

typedef struct step_ctx {
    double gamma0;
    double *sigma_before;
} step_ctx;

/* the step: rate control at 0, the stress before, the affine shear */
static int prep_step(vmr_sim *s, const void *u)
{
    const step_ctx *x = u;
    shear_set c = {VMR_SHEAR_RATE, 0.0, 0, 0, 0};
    int st = prep_shear(s, &c);
    if (st)
        return st;
    double sig[3];
    vmr_sim_stress(s, vmr_sim_params(s)->stress_convention, sig);
    *x->sigma_before = sig[1];
    vmr_sim_affine_shear(s, x->gamma0);
    return VMR_OK;
}

int vmr_step_strain_run(const vmr_sim *start, const char *dir, const vmr_step_strain_opts *o, int resume,
                        vmr_step_strain_result *r)
{
    memset(r, 0, sizeof *r);
    if (!dir || !o || (!start && !resume))
        return vmr_fail(VMR_ERR_INVALID, "vmr_step_strain_run: NULL argument");
    int st = check_frac(o->late_fraction, "step-strain late_fraction");
    if (st)
        return st;
    if (!(o->gamma0 != 0 && fabs(o->gamma0) <= 1) || !(o->t_relax > 0))
        return vmr_fail(VMR_ERR_INVALID, "step strain: gamma0 = %g must be nonzero and at most 1 in magnitude, "
                        "t_relax = %g positive", o->gamma0, o->t_relax);
    r->gamma0 = o->gamma0;
    r->sigma_before = NAN;
    double dt = phase_dt(start, dir, "relax");
    if (!(dt > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "step strain in %s: nothing to resume and no start state", dir);
    long n = steps_of(o->t_relax / dt);
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "step strain: t_relax = %g needs more than %g steps", o->t_relax,
                        VMR_PHASE_STEPS_MAX);
    if (n < 1)
        return vmr_fail(VMR_ERR_INVALID, "step strain: t_relax = %g is shorter than a step", o->t_relax);
    vmr_sim *s = NULL;
    if ((st = start_copy(start, &s)) != 0)
        return st;
    if (s) {
        double sig[3];
        vmr_sim_stress(s, vmr_sim_params(s)->stress_convention, sig);
        r->sigma_before = sig[1];
    }
    step_ctx c = {o->gamma0, &r->sigma_before};
    st = run_phase(&s, dir, "relax", n, &o->segment, resume, prep_step, &c, &r->refused);
    vmr_sim_free(&s);
    if (st)
        return st;
    r->steps = n;
    int cap = 0;
    char *pd = vmr_path_join(dir, "relax");
    st = pd ? series_read(&r->series, &cap, pd, 0.0, o->gamma0, 0, 0) : VMR_ERR_NOMEM;
    free(pd);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    if (S->n < 2)
        return vmr_fail(VMR_ERR_FORMAT, "step strain in %s: a series of %d rows", dir, S->n);
    double *G = malloc((size_t)S->n * sizeof *G);
    if (!G)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    for (int i = 0; i < S->n; i++)
        G[i] = S->sigma[i] / o->gamma0;
    r->G0 = G[0];
    int i0 = 0;
    while (i0 < S->n && S->t[i0] < (1.0 - o->late_fraction) * o->t_relax)
        i0++;
    late_mean(G, i0, S->n, &r->plateau, &r->plateau_err);
    r->tau = NAN;
    double lim = (r->G0 - r->plateau) / exp(1.0);
    for (int i = 0; i < S->n; i++)
        if ((r->G0 >= r->plateau && G[i] - r->plateau <= lim) || (r->G0 < r->plateau && G[i] - r->plateau >= lim)) {
            r->tau = S->t[i];
            break;
        }
    free(G);
    return VMR_OK;
}

int vmr_step_strain_write_csv(const char *path, const vmr_step_strain_result *r)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    fprintf(w.f, "t,strain,sigma_xy,modulus\n");
    for (int i = 0; i < S->n; i++)
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g\n", S->t[i], S->strain[i], S->sigma[i], S->sigma[i] / r->gamma0);
    return csv_close(&w, path);
}

int vmr_step_strain_table_csv(const char *path, const vmr_step_strain_result *r, int n)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    fprintf(w.f, "gamma0,sigma_before,G0,G_plateau,G_plateau_err,tau,steps\n");
    for (int i = 0; i < n; i++) {
        const vmr_step_strain_result *x = r + i;
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%ld\n", x->gamma0, x->sigma_before, x->G0, x->plateau,
                x->plateau_err, x->tau, x->steps);
    }
    return csv_close(&w, path);
}

/* ------------------------------------------------------------------ shear reversal */

void vmr_reversal_opts_default(vmr_reversal_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rate = 1e-3;
    o->strain_forward = 2.0;
    o->strain_reverse = 2.0;
    o->late_fraction = 0.5;
    o->recover_fraction = 0.9;
    vmr_segment_opts_default(&o->segment);
}

void vmr_reversal_result_free(vmr_reversal_result *r)
{
    if (r)
        vmr_rheo_series_free(&r->series);
}

int vmr_reversal_run(const vmr_sim *start, const char *dir, const vmr_reversal_opts *o, int resume,
                     vmr_reversal_result *r)
{
    memset(r, 0, sizeof *r);
    if (!dir || !o || (!start && !resume))
        return vmr_fail(VMR_ERR_INVALID, "vmr_reversal_run: NULL argument");
    int st = check_frac(o->late_fraction, "reversal late_fraction");
    if (!st)
        st = check_frac(o->recover_fraction, "reversal recover_fraction");
    if (st)
        return st;
    if (!(o->rate > 0 && isfinite(o->rate)) || !(o->strain_forward > 0) || !(o->strain_reverse > 0))
        return vmr_fail(VMR_ERR_INVALID, "reversal: rate = %g, strain_forward = %g and strain_reverse = %g must be "
                        "positive", o->rate, o->strain_forward, o->strain_reverse);
    r->rate = o->rate;
    double dt = phase_dt(start, dir, "forward");
    if (!(dt > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "reversal in %s: nothing to resume and no start state", dir);
    long n1 = steps_of(o->strain_forward / (o->rate * dt)), n2 = steps_of(o->strain_reverse / (o->rate * dt));
    if (n1 < 0 || n2 < 0)
        return vmr_fail(VMR_ERR_INVALID, "reversal: strains %g and %g at rate %g need more than %g steps",
                        o->strain_forward, o->strain_reverse, o->rate, VMR_PHASE_STEPS_MAX);
    if (n1 < 1 || n2 < 1)
        return vmr_fail(VMR_ERR_INVALID, "reversal: a phase shorter than a step");
    if (start) {
        vmr_params p = *vmr_sim_params(start);
        p.shear_mode = VMR_SHEAR_RATE;
        p.rate = o->rate;
        if ((st = vmr_params_check(&p)) != 0)
            return vmr_fail_prefix(st, "reversal parameters");
    }
    vmr_sim *s = NULL;
    if ((st = start_copy(start, &s)) != 0)
        return st;
    shear_set c1 = {VMR_SHEAR_RATE, o->rate, 0, 0, 0}, c2 = {VMR_SHEAR_RATE, -o->rate, 0, 0, 0};
    st = run_phase(&s, dir, "forward", n1, &o->segment, resume, prep_shear, &c1, &r->refused);
    if (!st)
        st = run_phase(&s, dir, "reverse", n2, &o->segment, resume, prep_shear, &c2, &r->refused);
    vmr_sim_free(&s);
    if (st)
        return st;
    r->steps = n1 + n2;
    int cap = 0;
    char *p1 = vmr_path_join(dir, "forward"), *p2 = vmr_path_join(dir, "reverse");
    vmr_rheo_series *S = &r->series;
    st = p1 && p2 ? series_read(S, &cap, p1, 0.0, 0.0, 0, 0) : VMR_ERR_NOMEM;
    int nf = S->n;
    if (!st && nf < 2)
        st = vmr_fail(VMR_ERR_FORMAT, "reversal in %s: a series of %d rows", dir, nf);
    if (!st)
        st = series_read(S, &cap, p2, S->t[nf - 1], S->strain[nf - 1], 1, 1);
    free(p1);
    free(p2);
    if (st)
        return st;
    double t1 = S->t[nf - 1], g1 = S->strain[nf - 1];
    int i0, i1;
    phase_rows(S, 0, (1.0 - o->late_fraction) * t1, &i0, &i1);
    late_mean(S->sigma, i0, i1, &r->sigma_forward, &r->sigma_forward_err);
    phase_rows(S, 1, t1 + (1.0 - o->late_fraction) * (S->t[S->n - 1] - t1), &i0, &i1);
    late_mean(S->sigma, i0, i1, &r->sigma_reverse, &r->sigma_reverse_err);
    r->strain_zero = r->strain_recover = r->strain_startup = NAN;
    for (int i = nf; i < S->n; i++)
        if (S->sigma[i] <= 0) {
            r->strain_zero = g1 - S->strain[i];
            break;
        }
    for (int i = nf; i < S->n; i++)
        if (S->sigma[i] <= o->recover_fraction * r->sigma_reverse) {
            r->strain_recover = g1 - S->strain[i];
            break;
        }
    for (int i = 0; i < nf; i++)
        if (S->sigma[i] >= o->recover_fraction * r->sigma_forward) {
            r->strain_startup = S->strain[i];
            break;
        }
    r->bauschinger_ratio = r->strain_recover / r->strain_startup;
    return VMR_OK;
}

int vmr_reversal_write_csv(const char *path, const vmr_reversal_result *r)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    const vmr_rheo_series *S = &r->series;
    double g1 = 0;
    for (int i = 0; i < S->n && S->phase[i] == 0; i++)
        g1 = S->strain[i];
    fprintf(w.f, "t,strain,strain_since_reversal,sigma_xy,shear_rate,phase\n");
    for (int i = 0; i < S->n; i++)
        fprintf(w.f, "%.10g,%.10g,%.10g,%.10g,%.10g,%s\n", S->t[i], S->strain[i],
                S->phase[i] ? g1 - S->strain[i] : 0.0, S->sigma[i], S->gdot[i], S->phase[i] ? "reverse" : "forward");
    return csv_close(&w, path);
}

int vmr_reversal_table_csv(const char *path, const vmr_reversal_result *r, int n)
{
    csvw w;
    int st = csv_open(&w, path);
    if (st)
        return st;
    fprintf(w.f, "rate,sigma_forward,sigma_forward_err,sigma_reverse,sigma_reverse_err,strain_zero,strain_recover,"
                 "strain_startup,bauschinger_ratio,steps\n");
    for (int i = 0; i < n; i++) {
        const vmr_reversal_result *x = r + i;
        fprintf(w.f, "%.10g,%.10g,%.6g,%.10g,%.6g,%.10g,%.10g,%.10g,%.6g,%ld\n", x->rate, x->sigma_forward,
                x->sigma_forward_err, x->sigma_reverse, x->sigma_reverse_err, x->strain_zero, x->strain_recover,
                x->strain_startup, x->bauschinger_ratio, x->steps);
    }
    return csv_close(&w, path);
}
