/* The relaxation measurement protocol (vmrheo/relax.h): one run from a
 * prepared tissue, and the table over p0 and independent runs with the mean
 * and standard error of Q(t), the MSD and tau. `vmrheo relax` is this
 * protocol plus its configuration, progress lines and plots. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "internal.h"
#include "vmrheo/relax.h"

void vmr_relax_opts_default(vmr_relax_opts *o)
{
    memset(o, 0, sizeof *o);
    o->equilibrate = 100;
    o->time = 1000;
    o->sample_every = 10;
    o->max_samples = 20000;
    o->cutoff = 0.3;
    o->centre = VMR_CENTRE_VERTICES;
    o->nlags = 40;
    o->max_origins = 64;
    o->tau_level = 1.0 / 3.0;
}

int vmr_relax_opts_check(const vmr_relax_opts *o)
{
    if (!o)
        return vmr_fail(VMR_ERR_INVALID, "relax: no options");
    if (!(o->equilibrate >= 0) || !isfinite(o->equilibrate))
        return vmr_fail(VMR_ERR_INVALID, "relax: equilibrate = %g must be finite and >= 0", o->equilibrate);
    if (!(o->time > 0) || !isfinite(o->time))
        return vmr_fail(VMR_ERR_INVALID, "relax: time = %g must be finite and > 0", o->time);
    if (o->sample_every < 1)
        return vmr_fail(VMR_ERR_INVALID, "relax: sample_every = %ld must be >= 1", o->sample_every);
    if (o->max_samples < 2)
        return vmr_fail(VMR_ERR_INVALID, "relax: max_samples = %d must be >= 2", o->max_samples);
    if (!(o->cutoff > 0) || !isfinite(o->cutoff))
        return vmr_fail(VMR_ERR_INVALID, "relax: cutoff = %g must be finite and > 0", o->cutoff);
    if (o->centre != VMR_CENTRE_VERTICES && o->centre != VMR_CENTRE_CENTROID)
        return vmr_fail(VMR_ERR_INVALID, "relax: unknown centre definition %d", o->centre);
    if (o->nlags < 2)
        return vmr_fail(VMR_ERR_INVALID, "relax: nlags = %d must be >= 2", o->nlags);
    if (o->max_origins < 1)
        return vmr_fail(VMR_ERR_INVALID, "relax: max_origins = %d must be >= 1", o->max_origins);
    if (!(o->tau_level > 0 && o->tau_level < 1))
        return vmr_fail(VMR_ERR_INVALID, "relax: tau_level = %g must lie in (0, 1)", o->tau_level);
    return VMR_OK;
}

void vmr_relax_curve_free(vmr_relax_curve *c)
{
    if (!c)
        return;
    free(c->t);
    free(c->Q);
    free(c->msd);
    memset(c, 0, sizeof *c);
}

int vmr_relax_measure(vmr_sim *s, const vmr_relax_opts *o, vmr_relax_curve *out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "relax: no output");
    memset(out, 0, sizeof *out);
    if (!s)
        return vmr_fail(VMR_ERR_INVALID, "relax: no simulation");
    int st = vmr_relax_opts_check(o);
    if (st)
        return st;
    const double dt = vmr_sim_params(s)->dt;
    long eq = (long)llround(o->equilibrate / dt), steps = (long)llround(o->time / dt);
    long every = o->sample_every;
    /* too many samples: widen the spacing so that max_samples cover the time */
    if (steps / every + 1 > o->max_samples)
        every = (steps + o->max_samples - 2) / (o->max_samples - 1);
    int ns = (int)(steps / every) + 1;
    const int L = o->nlags;
    vmr_relax_curve c = {0};
    c.t = malloc((size_t)L * sizeof *c.t);
    c.Q = malloc((size_t)L * sizeof *c.Q);
    c.msd = malloc((size_t)L * sizeof *c.msd);
    if (!c.t || !c.Q || !c.msd) {
        vmr_relax_curve_free(&c);
        return vmr_fail(VMR_ERR_NOMEM, "relax: curves of %d lags", L);
    }
    vmr_relax *r = NULL;
    st = vmr_sim_run(s, eq);
    if (!st)
        st = vmr_relax_create(vmr_sim_ncells(s), ns, o->centre, &r);
    double t0 = vmr_sim_time(s);
    for (int k = 0; !st && k < ns; k++) {
        if (k)
            st = vmr_sim_run(s, every);
        if (!st)
            st = vmr_relax_sample(r, s, vmr_sim_time(s) - t0);
        if (!st && o->stop && o->stop(o->stop_user))
            st = vmr_fail(VMR_ERR_INTERRUPTED, "relax: stopped after sample %d of %d", k + 1, ns);
    }
    if (!st)
        st = vmr_relax_compute(r, o->cutoff, L, o->max_origins, c.t, c.Q, c.msd, &c.n);
    vmr_relax_free(&r);
    if (st) {
        vmr_relax_curve_free(&c);
        return st;
    }
    c.tau = vmr_relax_tau(c.t, c.Q, c.n, o->tau_level);
    c.samples = ns;
    c.sample_every = every;
    *out = c;
    return VMR_OK;
}

int vmr_relax_prepare_default(const vmr_params *p, vmr_sim **out, void *user)
{
    (void)user;
    vmr_sim *s = NULL;
    int st = vmr_sim_create(p, &s);
    if (st)
        return st;
    long it = 0;
    st = vmr_sim_minimize(s, 1e-8, 100000, &it);
    if (st && st != VMR_ERR_NOCONV) {
        vmr_sim_free(&s);
        return st;
    }
    vmr_sim_reset_clock(s);
    *out = s;
    return VMR_OK;
}

static void row_free(vmr_relax_row *w)
{
    free(w->t);
    free(w->Q);
    free(w->Q_err);
    free(w->msd);
    free(w->msd_err);
    memset(w, 0, sizeof *w);
}

void vmr_relax_table_free(vmr_relax_table *t)
{
    if (!t)
        return;
    for (int i = 0; i < t->nrows; i++)
        row_free(&t->rows[i]);
    free(t->rows);
    memset(t, 0, sizeof *t);
}

/* Mean and standard error over the R runs, lag by lag, and of the tau that
 * were reached. */
static int row_fill(vmr_relax_row *w, double p0, const vmr_relax_curve *cv, int R)
{
    int n = cv[0].n;
    for (int k = 1; k < R; k++)
        n = cv[k].n < n ? cv[k].n : n;
    size_t sz = (size_t)(n > 0 ? n : 1) * sizeof(double);
    w->p0 = p0;
    w->n = n;
    w->runs = R;
    w->t = malloc(sz);
    w->Q = malloc(sz);
    w->Q_err = malloc(sz);
    w->msd = malloc(sz);
    w->msd_err = malloc(sz);
    if (!w->t || !w->Q || !w->Q_err || !w->msd || !w->msd_err) {
        row_free(w);
        return vmr_fail(VMR_ERR_NOMEM, "relax: table row of %d lags", n);
    }
    for (int j = 0; j < n; j++) {
        double s1 = 0, s2 = 0, u1 = 0, u2 = 0;
        for (int k = 0; k < R; k++) {
            double x = cv[k].Q[j], y = cv[k].msd[j];
            s1 += x;
            s2 += x * x;
            u1 += y;
            u2 += y * y;
        }
        double mq = s1 / R, mu = u1 / R;
        w->t[j] = cv[R - 1].t[j];
        w->Q[j] = mq;
        w->Q_err[j] = R > 1 ? sqrt(fmax(0, (s2 / R - mq * mq) * R / (R - 1)) / R) : NAN;
        w->msd[j] = mu;
        w->msd_err[j] = R > 1 ? sqrt(fmax(0, (u2 / R - mu * mu) * R / (R - 1)) / R) : NAN;
    }
    double ts = 0, ts2 = 0;
    int reached = 0;
    for (int k = 0; k < R; k++)
        if (isfinite(cv[k].tau)) {
            reached++;
            ts += cv[k].tau;
            ts2 += cv[k].tau * cv[k].tau;
        }
    double tm = reached ? ts / reached : NAN;
    w->tau = tm;
    w->tau_err = reached > 1 ? sqrt(fmax(0, (ts2 / reached - tm * tm) * reached / (reached - 1)) / reached) : NAN;
    w->runs_reached = reached;
    return VMR_OK;
}

int vmr_relax_table_run(const vmr_params *p, const double *p0, int np0, int runs, const vmr_relax_opts *o,
                        vmr_relax_prepare_fn prepare, vmr_relax_progress_fn progress, void *user,
                        vmr_relax_table *out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "relax table: no output");
    memset(out, 0, sizeof *out);
    if (!p || runs < 1 || np0 < 0 || (np0 > 0 && !p0))
        return vmr_fail(VMR_ERR_INVALID, "relax table: need parameters, runs >= 1 (%d) and the p0 list", runs);
    int st = vmr_relax_opts_check(o);
    if (st)
        return st;
    if (!prepare)
        prepare = vmr_relax_prepare_default;
    const int nrows = np0 > 0 ? np0 : 1;
    vmr_relax_table t = {0};
    t.T = p->T;
    t.opts = *o;
    t.rows = calloc((size_t)nrows, sizeof *t.rows);
    vmr_relax_curve *cv = calloc((size_t)runs, sizeof *cv);
    if (!t.rows || !cv) {
        free(t.rows);
        free(cv);
        return vmr_fail(VMR_ERR_NOMEM, "relax table of %d x %d runs", nrows, runs);
    }
    for (int a = 0; a < nrows && !st; a++) {
        double pa = np0 > 0 ? p0[a] : p->p0;
        for (int k = 0; k < runs && !st; k++) {
            if (progress)
                progress(a, pa, k, runs, NULL, user);
            vmr_params q = *p;
            q.p0 = pa;
            q.seed = p->seed + (uint64_t)k;
            q.rate = 0.0;
            q.shear_mode = VMR_SHEAR_RATE;
            vmr_sim *s = NULL;
            st = prepare(&q, &s, user);
            if (!st && !s)
                st = vmr_fail(VMR_ERR_INVALID, "relax table: the preparation gave no tissue");
            if (!st)
                st = vmr_relax_measure(s, o, &cv[k]);
            vmr_sim_free(&s);
        }
        if (!st)
            st = row_fill(&t.rows[a], pa, cv, runs);
        for (int k = 0; k < runs; k++)
            vmr_relax_curve_free(&cv[k]);
        if (!st) {
            t.nrows = a + 1;
            if (progress)
                progress(a, pa, runs, runs, &t.rows[a], user);
        }
    }
    free(cv);
    if (st) {
        t.nrows = nrows; /* rows not reached are zeroed: free them all */
        vmr_relax_table_free(&t);
        return st;
    }
    *out = t;
    return VMR_OK;
}

int vmr_relax_table_write_csv(const vmr_relax_table *t, const char *overlap_csv, const char *relax_csv)
{
    if (!t)
        return vmr_fail(VMR_ERR_INVALID, "relax table: none to write");
    vmr_buf bo = {0}, bt = {0};
    vmr_buf_printf(&bo, "p0,T,t,Q,Q_err,msd,msd_err,runs\n");
    vmr_buf_printf(&bt, "p0,T,tau,tau_err,runs,runs_reached,cutoff,time\n");
    for (int a = 0; a < t->nrows; a++) {
        const vmr_relax_row *w = &t->rows[a];
        for (int j = 0; j < w->n; j++)
            vmr_buf_printf(&bo, "%.10g,%.10g,%.10g,%.10g,%.6g,%.10g,%.6g,%d\n", w->p0, t->T, w->t[j], w->Q[j],
                           w->Q_err[j], w->msd[j], w->msd_err[j], w->runs);
        vmr_buf_printf(&bt, "%.10g,%.10g,%.10g,%.6g,%d,%d,%.10g,%.10g\n", w->p0, t->T, w->tau, w->tau_err, w->runs,
                       w->runs_reached, t->opts.cutoff, t->opts.time);
    }
    int st = VMR_OK;
    if (bo.failed || bt.failed)
        st = vmr_fail(VMR_ERR_NOMEM, "relax table: formatting the tables");
    if (!st && overlap_csv)
        st = vmr_write_file_atomic(overlap_csv, bo.data, bo.len);
    if (!st && relax_csv)
        st = vmr_write_file_atomic(relax_csv, bt.data, bt.len);
    vmr_buf_free(&bo);
    vmr_buf_free(&bt);
    return st;
}
