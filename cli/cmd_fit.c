/* `vmrheo fit ...`: model constants from simulation CSV files (docs/model.md, "Fits").
 *
 * Every subcommand starts from a parameter set (defaults, --params files,
 * --set), replaces the constants it fits and writes the result as the INI
 * file that `vmrheo model --params` reads, with the standard errors in [fit].
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli_model.h"
#include "vmrheo/model.h"
#include "vmrheo/plot.h"

#define MAX_FILES 256

enum { CTRL_ANY = -1, CTRL_RATE = 0, CTRL_STRESS = 1 };

/* One row of a flow-curve CSV (flowcurve.csv / sweep.csv). */
typedef struct frow {
    double p0, T, sigma, sigma_err, gdot, gdot_err;
    int control; /* CTRL_RATE, CTRL_STRESS, or CTRL_ANY when the file has no column */
    int steady;
} frow;

typedef struct fdata {
    frow *r;
    size_t n, cap;
} fdata;

/* Rows of one (p0, T), sorted by gdot (rate data) or sigma (stress data). */
typedef struct group {
    double p0, T;
    size_t n;
    size_t *idx;
} group;

typedef struct fit_opts {
    const char *cmd;
    const char *files[MAX_FILES];
    size_t nfiles;
    const char *flowfiles[MAX_FILES]; /* fit tau --flowcurves */
    size_t nflow;
    vmr_cli_model_sources src;
    const char *out;
    const char *relax; /* fit all --relax */
    double p0, T;      /* for files without p0 / T columns */
    double gdot_min, gdot_max, sigma_y_min, eta_tol;
    double fix_C, fix_alpha, fix_p0m, fix_delta;
    double dst_slope, newtonian_tol; /* classify */
    int control;
    int control_set;
    int unsteady;
    int automatic;
    int set_model;
    int no_plot;
    int help;
} fit_opts;

/* Results gathered for the parameter file. */
typedef struct fit_ctx {
    const fit_opts *o;
    vmr_model_params p;   /* current constants */
    vmr_model_params err; /* standard errors, NaN where not fitted */
    char extra[8192];     /* more [fit] lines */
    size_t nextra;
    char base[4096];      /* output name without .ini */
} fit_ctx;

static void extra_add(fit_ctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(c->extra + c->nextra, sizeof c->extra - c->nextra, fmt, ap);
    va_end(ap);
    if (w > 0 && c->nextra + (size_t)w < sizeof c->extra)
        c->nextra += (size_t)w;
}

static void err_clear(vmr_model_params *e)
{
    e->A = e->alpha = e->p0m = e->C = e->B = e->n = e->c = e->a = e->b = NAN;
    e->pstar = e->sigma_star = e->kappa = e->delta = e->beta = NAN;
    e->f_form = 0;
}

/* ------------------------------------------------------------------ */
/* Reading the data                                                    */
/* ------------------------------------------------------------------ */

static int push_row(fdata *d, const frow *r)
{
    if (d->n == d->cap) {
        size_t nc = d->cap ? 2 * d->cap : 256;
        frow *nr = realloc(d->r, nc * sizeof *nr);
        if (!nr)
            return 1;
        d->r = nr;
        d->cap = nc;
    }
    d->r[d->n++] = *r;
    return 0;
}

static int need_column(const char *cmd, const vmr_fit_table *t, const char *name)
{
    int c = vmr_fit_table_column(t, name);
    if (c < 0)
        fprintf(stderr, "vmrheo %s: %s: no column '%s' in the header\n", cmd,
                vmr_fit_table_path(t), name);
    return c;
}

static int cell(const char *cmd, const vmr_fit_table *t, size_t row, int col, int missing_ok,
                double *v)
{
    if (col < 0) {
        *v = NAN;
        return 0;
    }
    if (vmr_fit_table_number(t, row, col, missing_ok, v) != VMR_OK)
        return vmr_cli_model_usage(cmd, "%s", vmr_error_detail());
    return 0;
}

/* Per-row p0 / T: from the column, else from --p0 / --T. */
static int row_param(const fit_opts *o, const vmr_fit_table *t, size_t row, int col,
                     double opt, const char *name, double *v)
{
    if (col >= 0)
        return cell(o->cmd, t, row, col, 0, v);
    if (isnan(opt)) {
        return vmr_cli_model_usage(o->cmd, "%s: no column '%s'; give --%s",
                                   vmr_fit_table_path(t), name, name);
    }
    *v = opt;
    return 0;
}

/* Read a CSV table; 0, or 2 after a message. */
static int open_table(const fit_opts *o, const char *path, vmr_fit_table **t)
{
    *t = NULL;
    if (vmr_fit_table_read(path, t) != VMR_OK)
        return vmr_cli_model_usage(o->cmd, "%s", vmr_error_detail());
    return 0;
}

/* The data errors e[0..n-1] for a fit, or NULL when none is finite and > 0. */
static const double *errors_or_null(const double *e, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (isfinite(e[i]) && e[i] > 0)
            return e;
    return NULL;
}

static int load_flow(const fit_opts *o, const char *const *files, size_t nfiles, fdata *d)
{
    for (size_t f = 0; f < nfiles; f++) {
        vmr_fit_table *t;
        if (open_table(o, files[f], &t))
            return 2;
        int cs = need_column(o->cmd, t, "sigma"), cg = need_column(o->cmd, t, "gdot");
        int cse = vmr_fit_table_column(t, "sigma_err"), cge = vmr_fit_table_column(t, "gdot_err");
        int cc = vmr_fit_table_column(t, "control"), cst = vmr_fit_table_column(t, "steady");
        int cp = vmr_fit_table_column(t, "p0"), cT = vmr_fit_table_column(t, "T");
        int bad = cs < 0 || cg < 0;
        for (size_t i = 0; i < vmr_fit_table_rows(t) && !bad; i++) {
            frow r;
            memset(&r, 0, sizeof r);
            bad = cell(o->cmd, t, i, cs, 0, &r.sigma) || cell(o->cmd, t, i, cg, 0, &r.gdot) ||
                  cell(o->cmd, t, i, cse, 1, &r.sigma_err) ||
                  cell(o->cmd, t, i, cge, 1, &r.gdot_err) ||
                  row_param(o, t, i, cp, o->p0, "p0", &r.p0) ||
                  row_param(o, t, i, cT, o->T, "T", &r.T);
            if (bad)
                break;
            r.control = CTRL_ANY;
            if (cc >= 0) {
                const char *s = vmr_fit_table_text(t, i, cc);
                if (strcasecmp(s, "rate") == 0)
                    r.control = CTRL_RATE;
                else if (strcasecmp(s, "stress") == 0)
                    r.control = CTRL_STRESS;
                else {
                    fprintf(stderr,
                            "vmrheo %s: %s:%zu: column 'control': expected rate or stress, got "
                            "'%s'\n",
                            o->cmd, files[f], vmr_fit_table_line(t, i), s);
                    bad = 1;
                    break;
                }
            }
            r.steady = 1;
            if (cst >= 0) {
                const char *s = vmr_fit_table_text(t, i, cst);
                double v;
                if (strcasecmp(s, "true") == 0 || strcasecmp(s, "yes") == 0)
                    v = 1;
                else if (strcasecmp(s, "false") == 0 || strcasecmp(s, "no") == 0)
                    v = 0;
                else if (cell(o->cmd, t, i, cst, 0, &v)) {
                    bad = 1;
                    break;
                }
                r.steady = v != 0;
            }
            if (!(r.T >= 0)) {
                fprintf(stderr, "vmrheo %s: %s:%zu: column 'T': must be >= 0\n", o->cmd,
                        files[f], vmr_fit_table_line(t, i));
                bad = 1;
                break;
            }
            if (push_row(d, &r)) {
                vmr_fit_table_free(&t);
                fprintf(stderr, "vmrheo %s: out of memory\n", o->cmd);
                return 1;
            }
        }
        vmr_fit_table_free(&t);
        if (bad)
            return 2;
    }
    return 0;
}

static const fdata *sort_data;
static int sort_by_sigma;

static int cmp_idx(const void *a, const void *b)
{
    const frow *x = &sort_data->r[*(const size_t *)a], *y = &sort_data->r[*(const size_t *)b];
    double u = sort_by_sigma ? x->sigma : x->gdot, v = sort_by_sigma ? y->sigma : y->gdot;
    return (u > v) - (u < v);
}

static int cmp_group(const void *a, const void *b)
{
    const group *x = a, *y = b;
    if (x->T != y->T)
        return (x->T > y->T) - (x->T < y->T);
    return (x->p0 > y->p0) - (x->p0 < y->p0);
}

static void free_groups(group *g, size_t n)
{
    for (size_t k = 0; k < n; k++)
        free(g[k].idx);
    free(g);
}

/* Group the usable rows (control, steady, gdot > 0, sigma > 0) by (p0, T). */
static int make_groups(const fit_opts *o, const fdata *d, int control, group **out, size_t *ng)
{
    group *g = NULL;
    size_t n = 0;
    *out = NULL;
    *ng = 0;
    for (size_t i = 0; i < d->n; i++) {
        const frow *r = &d->r[i];
        if (control != CTRL_ANY && r->control != CTRL_ANY && r->control != control)
            continue;
        if (!r->steady && !o->unsteady)
            continue;
        if (!(r->gdot > 0 && r->sigma > 0))
            continue;
        size_t k;
        for (k = 0; k < n; k++)
            if (g[k].p0 == r->p0 && g[k].T == r->T)
                break;
        if (k == n) {
            group *ngp = realloc(g, (n + 1) * sizeof *g);
            if (!ngp) {
                free_groups(g, n);
                return 1;
            }
            g = ngp;
            g[n].p0 = r->p0;
            g[n].T = r->T;
            g[n].n = 0;
            g[n].idx = malloc(d->n * sizeof(size_t));
            if (!g[n].idx) {
                free_groups(g, n);
                return 1;
            }
            n++;
        }
        g[k].idx[g[k].n++] = i;
    }
    sort_data = d;
    sort_by_sigma = control == CTRL_STRESS;
    for (size_t k = 0; k < n; k++)
        qsort(g[k].idx, g[k].n, sizeof(size_t), cmp_idx);
    if (n > 1) /* g is NULL when no row is usable */
        qsort(g, n, sizeof *g, cmp_group);
    *out = g;
    *ng = n;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Small output helpers                                                */
/* ------------------------------------------------------------------ */

typedef struct tbuf {
    char *s;
    size_t len, cap;
} tbuf;

static void tb_printf(tbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int need = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (need < 0)
        return;
    if (b->len + (size_t)need + 1 > b->cap) {
        size_t nc = b->cap ? b->cap : 4096;
        while (nc < b->len + (size_t)need + 1)
            nc *= 2;
        char *ns = realloc(b->s, nc);
        if (!ns)
            return;
        b->s = ns;
        b->cap = nc;
    }
    va_start(ap, fmt);
    vsnprintf(b->s + b->len, b->cap - b->len, fmt, ap);
    va_end(ap);
    b->len += (size_t)need;
}

/* Write the table to OUT-without-.ini_suffix and free its text; returns the exit status. */
static int tb_write(const fit_ctx *c, tbuf *b, const char *suffix)
{
    char path[4200];
    snprintf(path, sizeof path, "%s_%s", c->base, suffix);
    int rc = vmr_model_write_file(path, b->s ? b->s : "", b->len);
    free(b->s);
    b->s = NULL;
    b->len = b->cap = 0;
    if (rc)
        return vmr_cli_model_report(c->o->cmd, "writing a table", rc);
    printf("wrote %s\n", path);
    return 0;
}

/* Plot to OUT-without-.ini_suffix.png/.svg; returns the exit status. */
static int plot_side(const fit_ctx *c, const char *suffix, const vmr_plot_spec *sp,
                     const vmr_plot_series *ser, size_t n)
{
    char sfx[64];
    snprintf(sfx, sizeof sfx, "_%s", suffix);
    return vmr_cli_model_plot(c->o->cmd, c->base, sfx, sp, ser, n);
}

/* A data set as points and its fit as a line of the same colour; returns ns + 2. */
static size_t add_fit_pair(vmr_plot_series *ser, size_t ns, const double *x, const double *y,
                           size_t n, const char *label, const double *fx, const double *fy,
                           size_t nf, int col)
{
    ser[ns++] = (vmr_plot_series){x, y, NULL, n, label, VMR_PLOT_POINTS, col, 0, NULL};
    ser[ns++] = (vmr_plot_series){fx, fy, NULL, nf, NULL, VMR_PLOT_LINE, col, 0, NULL};
    return ns;
}

/* Fit c, a, b of p0*(T) and set them; with_stats adds chi2 and dof to the line
 * printed. Returns the exit status. */
static int fit_pstar_T(fit_ctx *c, const double *T, const double *ps, const double *pe, size_t n,
                       int with_stats)
{
    vmr_fit_result r;
    int rc = vmr_fit_pstar_T(T, ps, pe, n, &r);
    if (rc)
        return vmr_cli_model_report(c->o->cmd, "p0*(T) fit", rc);
    c->p.c = r.par[0];
    c->p.a = r.par[1];
    c->p.b = r.par[2];
    c->p.pstar = NAN;
    c->err.c = r.err[0];
    c->err.a = r.err[1];
    c->err.b = r.err[2];
    printf("pstar(T): c=%.6g+-%.2g a=%.6g+-%.2g b=%.6g+-%.2g", r.par[0], r.err[0], r.par[1],
           r.err[1], r.par[2], r.err[2]);
    if (with_stats)
        printf(" (chi2=%.4g, dof=%d)", r.chi2, r.dof);
    printf("\n");
    return 0;
}

/* Print a power-law fit "what: K=..+-.. alpha=..+-.. p0m=..+-.. (chi2=.., dof=..)". */
static void print_powerlaw(const char *what, const char *K, const vmr_fit_result *r)
{
    printf("%s: %s=%.6g+-%.2g alpha=%.6g+-%.2g p0m=%.6g+-%.2g (chi2=%.4g, dof=%d)\n", what, K,
           r->par[0], r->err[0], r->par[1], r->err[1], r->par[2], r->err[2], r->chi2, r->dof);
}

/* alpha and p0m of the model from a power-law fit (errors of the free ones). */
static void set_alpha_p0m(fit_ctx *c, const vmr_fit_result *r)
{
    c->p.alpha = r->par[1];
    c->p.p0m = r->par[2];
    if (!r->fixed[1])
        c->err.alpha = r->err[1];
    if (!r->fixed[2])
        c->err.p0m = r->err[2];
}

/* Points y(p0) against p0 - p0m on log axes with the fitted power law
 * K (p0 - p0m)^-alpha of r; returns the exit status (0 when out of memory:
 * the plot is optional). */
static int plot_powerlaw(const fit_ctx *c, const double *p0, const double *y, const double *yerr,
                         size_t n, const vmr_fit_result *r, const char *plabel,
                         const char *flabel, const char *ylabel, const char *title,
                         const char *suffix)
{
    double fx[64], fy[64], lo = INFINITY, hi = 0;
    double *ex = malloc(n * sizeof *ex);
    if (!ex)
        return 0;
    for (size_t i = 0; i < n; i++) {
        ex[i] = p0[i] - r->par[2];
        if (ex[i] > 0 && ex[i] < lo)
            lo = ex[i];
        if (ex[i] > hi)
            hi = ex[i];
    }
    int okr = hi > 0 && lo < hi;
    if (okr) {
        vmr_model_log_grid(lo, hi, 64, fx);
        for (int i = 0; i < 64; i++)
            fy[i] = r->par[0] * pow(fx[i], -r->par[1]);
    }
    vmr_plot_series ser[2] = {
        {ex, y, yerr, n, plabel, VMR_PLOT_POINTS, 0, 0, NULL},
        {fx, fy, NULL, okr ? 64 : 0, flabel, VMR_PLOT_LINE, 0, 0, NULL},
    };
    vmr_plot_spec sp;
    vmr_cli_model_spec(&sp, 1, 1, "p\xe2\x82\x80 - p\xe2\x82\x80\xe1\xb5\x90", ylabel, title,
                       VMR_PLOT_LEGEND_TOP_RIGHT);
    int ret = plot_side(c, suffix, &sp, ser, 2);
    free(ex);
    return ret;
}

/* ------------------------------------------------------------------ */
/* Steps                                                               */
/* ------------------------------------------------------------------ */

typedef int (*group_step)(fit_ctx *c, const fdata *d, const group *g, size_t ng);

/* Run a step on the rows grouped by (p0, T): with its default control unless
 * --control (or `fit all`) chose one. */
static int run_grouped(fit_ctx *c, const fdata *d, int control, group_step step)
{
    const fit_opts *o = c->o;
    group *g;
    size_t ng;
    if (make_groups(o, d, o->control_set ? o->control : control, &g, &ng))
        return 1;
    int ret = step(c, d, g, ng);
    free_groups(g, ng);
    return ret;
}

/* `fit all`: a step that found too little to fit (status 2) is reported and
 * skipped; other failures are returned. */
static int all_step(const fit_opts *o, const char *name, int rc, int *fitted)
{
    if (rc == 0) {
        (*fitted)++;
        return 0;
    }
    if (rc != 2)
        return rc;
    fprintf(stderr, "vmrheo %s: warning: step '%s' skipped (see above); its constants keep their values\n",
            o->cmd, name);
    return 0;
}

/* Points of a rate curve that belong to the solid-like branch (automatic):
 * above a clear jump, or the whole curve when it only thins; none when liquid. */
static size_t hb_auto_start(const fdata *d, const group *g, int *use)
{
    *use = 0;
    if (g->n < 4)
        return 0;
    double *x = malloc(2 * g->n * sizeof *x);
    if (!x)
        return 0;
    double *y = x + g->n;
    for (size_t i = 0; i < g->n; i++) {
        x[i] = d->r[g->idx[i]].gdot;
        y[i] = d->r[g->idx[i]].sigma;
    }
    double gc, jump;
    size_t start = 0;
    int ok = vmr_fit_jump_rate(x, y, g->n, &gc, &jump) == VMR_OK;
    double eta0 = y[0] / x[0], eta1 = y[g->n - 1] / x[g->n - 1];
    size_t k = 0;
    if (ok) {
        while (k < g->n && x[k] < gc)
            k++;
        double rise = log((y[k < g->n ? k : g->n - 1] / x[k < g->n ? k : g->n - 1]) /
                          (y[k ? k - 1 : 0] / x[k ? k - 1 : 0]));
        if (rise > log(3.0) && g->n - k >= 4) {
            start = k;
            *use = 1;
        }
    }
    if (!*use && eta0 > 3.0 * eta1) {
        start = 0;
        *use = 1;
    }
    free(x);
    return start;
}

static int step_hb(fit_ctx *c, const fdata *d, const group *g, size_t ng)
{
    const fit_opts *o = c->o;
    if (ng == 0)
        return vmr_cli_model_usage(o->cmd, "hb: no usable rows");
    int ret = 0;
    size_t nd = d->n;
    double *gx = malloc(3 * nd * sizeof *gx), *sy = gx + nd, *se = gx + 2 * nd;
    vmr_fit_result *hb = calloc(ng, sizeof *hb);
    int *ok = calloc(ng, sizeof *ok);
    size_t *first = calloc(ng, sizeof *first), *count = calloc(ng, sizeof *count);
    if (!gx || !hb || !ok || !first || !count) {
        ret = 1;
        goto out;
    }
    tbuf tb = {0};
    tb_printf(&tb, "p0,T,sigma_y,sigma_y_err,B,B_err,n,n_err,chi2,dof,npoints\n");
    for (size_t k = 0; k < ng; k++) {
        size_t start = 0;
        int use = 1;
        if (o->automatic)
            start = hb_auto_start(d, &g[k], &use);
        if (!use) {
            printf("hb p0=%g T=%g: liquid-like curve, skipped\n", g[k].p0, g[k].T);
            continue;
        }
        size_t m = 0;
        for (size_t i = start; i < g[k].n; i++) {
            const frow *r = &d->r[g[k].idx[i]];
            if (!isnan(o->gdot_min) && r->gdot < o->gdot_min)
                continue;
            if (!isnan(o->gdot_max) && r->gdot > o->gdot_max)
                continue;
            gx[m] = r->gdot;
            sy[m] = r->sigma;
            se[m] = r->sigma_err;
            m++;
        }
        if (m < 4) {
            printf("hb p0=%g T=%g: %zu points in range, skipped\n", g[k].p0, g[k].T, m);
            continue;
        }
        int rc = vmr_fit_herschel_bulkley(gx, sy, errors_or_null(se, m), m, &hb[k]);
        if (rc) {
            /* one curve that does not follow HB must not cost the others their fits */
            fprintf(stderr, "vmrheo %s: warning: hb p0=%g T=%g skipped: %s\n", o->cmd, g[k].p0,
                    g[k].T, vmr_error_detail());
            printf("hb p0=%g T=%g: no Herschel-Bulkley fit, skipped\n", g[k].p0, g[k].T);
            continue;
        }
        ok[k] = 1;
        first[k] = start;
        count[k] = m;
        const vmr_fit_result *h = &hb[k];
        printf("hb p0=%g T=%g sigma_y=%.6g+-%.2g B=%.6g+-%.2g n=%.6g+-%.2g (%zu points)\n",
               g[k].p0, g[k].T, h->par[0], h->err[0], h->par[1], h->err[1], h->par[2],
               h->err[2], m);
        tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g,%.12g,%.6g,%.12g,%.6g,%.6g,%d,%d\n", g[k].p0,
                  g[k].T, h->par[0], h->err[0], h->par[1], h->err[1], h->par[2], h->err[2],
                  h->chi2, h->dof, h->npoints);
    }
    if ((ret = tb_write(c, &tb, "hb.csv")) != 0)
        goto out;
    /* B and n are global constants: inverse-variance means over the curves. */
    double sb = 0, wb = 0, sn = 0, wn = 0;
    size_t nok = 0;
    for (size_t k = 0; k < ng; k++) {
        if (!ok[k])
            continue;
        nok++;
        double w1 = 1.0 / (hb[k].err[1] * hb[k].err[1]), w2 = 1.0 / (hb[k].err[2] * hb[k].err[2]);
        if (isfinite(w1) && isfinite(w2)) {
            sb += w1 * hb[k].par[1];
            wb += w1;
            sn += w2 * hb[k].par[2];
            wn += w2;
        }
    }
    if (nok == 0) {
        fprintf(stderr, "vmrheo %s: hb: no curve could be fitted\n", o->cmd);
        ret = 2;
        goto out;
    }
    if (wb > 0) {
        c->p.B = sb / wb;
        c->err.B = 1.0 / sqrt(wb);
        c->p.n = sn / wn;
        c->err.n = 1.0 / sqrt(wn);
    }
    /* Yield line per temperature. */
    double temps[MAX_FILES * 4];
    size_t nt = 0;
    for (size_t k = 0; k < ng; k++) {
        if (!ok[k])
            continue;
        size_t j;
        for (j = 0; j < nt; j++)
            if (temps[j] == g[k].T)
                break;
        if (j == nt && nt < sizeof temps / sizeof temps[0])
            temps[nt++] = g[k].T;
    }
    /* yield-line points (per curve), then the lines (per temperature) */
    double *yp = malloc((3 * ng + 5 * nt) * sizeof *yp);
    if (!yp) {
        ret = 1;
        goto out;
    }
    double *ys = yp + ng, *ye = yp + 2 * ng, *tT = yp + 3 * ng, *tC = tT + nt, *tCe = tT + 2 * nt,
           *tP = tT + 3 * nt, *tPe = tT + 4 * nt;
    size_t nline = 0;
    for (int pass = 0; pass < 2 && ret == 0; pass++) {
        /* Pass 0 fits C and p0* per T; with several T, pass 1 refits p0* with
         * the common C (as in the paper, where C varies only slightly with T). */
        double fixC = pass == 0 ? o->fix_C : c->p.C;
        if (pass == 1 && (nline < 2 || isfinite(o->fix_C)))
            break;
        nline = 0;
        for (size_t j = 0; j < nt && ret == 0; j++) {
            size_t m = 0;
            for (size_t k = 0; k < ng; k++) {
                if (!ok[k] || g[k].T != temps[j] || !(hb[k].par[0] > o->sigma_y_min))
                    continue;
                yp[m] = g[k].p0;
                ys[m] = hb[k].par[0];
                ye[m] = hb[k].err[0];
                m++;
            }
            if (m < (isfinite(fixC) ? 1u : 3u)) {
                if (pass == 0)
                    printf("yield T=%g: %zu curves with sigma_y > %g, no line fit\n", temps[j],
                           m, o->sigma_y_min);
                continue;
            }
            vmr_fit_result yl;
            int rc = vmr_fit_yield_line(yp, ys, ye, m, fixC, &yl);
            if (rc) {
                fprintf(stderr, "vmrheo %s: warning: yield line T=%g skipped: %s\n", o->cmd,
                        temps[j], vmr_error_detail());
                continue;
            }
            tT[nline] = temps[j];
            tC[nline] = yl.par[0];
            tCe[nline] = yl.err[0];
            tP[nline] = yl.par[1];
            tPe[nline] = yl.err[1];
            nline++;
        }
        if (ret)
            break;
        if (pass == 0 && nline > 0 && !isfinite(o->fix_C)) {
            double s = 0, w = 0;
            for (size_t j = 0; j < nline; j++) {
                double wj = 1.0 / (tCe[j] * tCe[j]);
                if (!isfinite(wj))
                    wj = 1.0;
                s += wj * tC[j];
                w += wj;
            }
            c->p.C = s / w;
            c->err.C = 1.0 / sqrt(w);
        } else if (pass == 0 && isfinite(o->fix_C)) {
            c->p.C = o->fix_C;
        }
    }
    if (ret)
        goto out2;
    for (size_t j = 0; j < nline; j++)
        printf("yield T=%g C=%.6g%s pstar=%.6g+-%.2g\n", tT[j], tC[j],
               tCe[j] == 0 ? " (common, fixed)" : "", tP[j], tPe[j]);
    tb_printf(&tb, "T,C,C_err,pstar,pstar_err\n");
    for (size_t j = 0; j < nline; j++)
        tb_printf(&tb, "%.12g,%.12g,%.6g,%.12g,%.6g\n", tT[j], tC[j], tCe[j], tP[j], tPe[j]);
    if ((ret = tb_write(c, &tb, "pstar.csv")) != 0)
        goto out2;
    if (nline >= 4) {
        if ((ret = fit_pstar_T(c, tT, tP, tPe, nline, 0)) != 0)
            goto out2;
    } else if (nline == 1) {
        c->p.pstar = tP[0];
        c->err.pstar = tPe[0];
        if (!isfinite(o->fix_C)) {
            c->p.C = tC[0];
            c->err.C = tCe[0];
        }
    } else if (nline > 1) {
        printf("pstar(T): %zu temperatures, at least 4 needed to fit c, a, b (kept)\n", nline);
    }
    if (!o->no_plot) {
        /* Data and fitted HB curves; sigma_y against p0 with the lines. */
        vmr_plot_series *ser = calloc(2 * ng + 2 * nline, sizeof *ser);
        double *fx = malloc(2 * (ng * 64 + nd) * sizeof *fx), *fy = fx + ng * 64;
        double *dx = fy + ng * 64, *dy = dx + nd;
        char (*lab)[64] = calloc(ng, sizeof *lab);
        if (!ser || !fx || !lab) {
            ret = 1;
        } else {
            size_t ns = 0, off = 0;
            for (size_t k = 0; k < ng; k++) {
                if (!ok[k])
                    continue;
                double lo = INFINITY, hi = 0;
                size_t m0 = off;
                for (size_t i = first[k]; i < g[k].n; i++) {
                    const frow *r = &d->r[g[k].idx[i]];
                    dx[off] = r->gdot;
                    dy[off] = r->sigma;
                    off++;
                    if (r->gdot < lo)
                        lo = r->gdot;
                    if (r->gdot > hi)
                        hi = r->gdot;
                }
                vmr_cli_model_curve_label(lab[k], sizeof lab[k], g[k].p0, g[k].T);
                vmr_model_log_grid(lo, hi > lo ? hi : lo * 10, 64, fx + 64 * k);
                for (size_t i = 0; i < 64; i++)
                    fy[64 * k + i] = hb[k].par[0] + hb[k].par[1] * pow(fx[64 * k + i], hb[k].par[2]);
                ns = add_fit_pair(ser, ns, dx + m0, dy + m0, off - m0, lab[k], fx + 64 * k,
                                  fy + 64 * k, 64, (int)(ns / 2 % 10) + 2);
            }
            vmr_plot_spec sp;
            vmr_cli_model_flow_spec(&sp, "Herschel-Bulkley fits");
            ret = plot_side(c, "hb", &sp, ser, ns);
            if (ret == 0 && nline > 0) {
                /* sigma_y(p0) per T with its line */
                ns = 0;
                off = 0;
                static double lx[2 * 64], ly[2 * 64];
                for (size_t j = 0; j < nline && j < 64; j++) {
                    size_t m0 = off;
                    double lo = INFINITY, hi = -INFINITY;
                    for (size_t k = 0; k < ng; k++) {
                        if (!ok[k] || g[k].T != tT[j])
                            continue;
                        dx[off] = g[k].p0;
                        dy[off] = hb[k].par[0];
                        off++;
                        if (g[k].p0 < lo)
                            lo = g[k].p0;
                        if (g[k].p0 > hi)
                            hi = g[k].p0;
                    }
                    snprintf(lab[j], sizeof lab[j], "T = %g", tT[j]);
                    lx[2 * j] = lo;
                    lx[2 * j + 1] = tP[j];
                    ly[2 * j] = tC[j] * (tP[j] - lo);
                    ly[2 * j + 1] = 0.0;
                    ns = add_fit_pair(ser, ns, dx + m0, dy + m0, off - m0, lab[j], lx + 2 * j,
                                      ly + 2 * j, 2, (int)j % 10 + 2);
                    (void)hi;
                }
                vmr_cli_model_spec(&sp, 0, 0, "p\xe2\x82\x80", "yield stress \xcf\x83_y",
                                   "yield stress: C (p0* - p0)", VMR_PLOT_LEGEND_TOP_RIGHT);
                ret = plot_side(c, "yield", &sp, ser, ns);
            }
        }
        free(ser);
        free(fx);
        free(lab);
    }
out2:
    free(yp);
out:
    free(gx);
    free(hb);
    free(ok);
    free(first);
    free(count);
    return ret;
}

static int step_liquid(fit_ctx *c, const fdata *d, const group *g, size_t ng)
{
    const fit_opts *o = c->o;
    size_t nd = d->n;
    double *xp = malloc(4 * nd * sizeof *xp), *xg = xp + nd, *xs = xp + 2 * nd, *xe = xp + 3 * nd;
    int ret = 0;
    if (!xp) {
        ret = 1;
        goto out;
    }
    size_t m = 0;
    int any_err = 0; /* over every row taken, those of skipped curves too */
    double tol = log(1.0 + o->eta_tol);
    for (size_t k = 0; k < ng; k++) {
        size_t m0 = m;
        double eta0 = NAN;
        for (size_t i = 0; i < g[k].n; i++) {
            const frow *r = &d->r[g[k].idx[i]];
            if (!isnan(o->gdot_max)) {
                if (r->gdot > o->gdot_max)
                    break;
            } else {
                /* the liquid branch: leading points of constant viscosity */
                double eta = r->sigma / r->gdot;
                if (isnan(eta0))
                    eta0 = eta;
                else if (fabs(log(eta / eta0)) > tol)
                    break;
            }
            xp[m] = r->p0;
            xg[m] = r->gdot;
            xs[m] = r->sigma;
            xe[m] = r->sigma_err;
            any_err |= isfinite(r->sigma_err) && r->sigma_err > 0;
            m++;
        }
        if (isnan(o->gdot_max) && m - m0 < 3) {
            printf("liquid p0=%g T=%g: no liquid branch (%zu points), skipped\n", g[k].p0,
                   g[k].T, m - m0);
            m = m0;
        } else {
            printf("liquid p0=%g T=%g: %zu points\n", g[k].p0, g[k].T, m - m0);
        }
    }
    if (m < 2) {
        fprintf(stderr, "vmrheo %s: liquid: not enough liquid-branch points (%zu)\n", o->cmd, m);
        ret = 2;
        goto out;
    }
    vmr_fit_result r;
    int rc = vmr_fit_liquid(xp, xg, xs, any_err ? xe : NULL, m, o->fix_alpha, o->fix_p0m, &r);
    if (rc) {
        ret = vmr_cli_model_report(o->cmd, "liquid-branch fit", rc);
        goto out;
    }
    c->p.A = r.par[VMR_LIQ_A];
    c->err.A = r.err[0];
    set_alpha_p0m(c, &r);
    print_powerlaw("liquid", "A", &r);
    if (!o->no_plot) {
        /* the viscosity replaces the rate: xs is not needed any more */
        for (size_t i = 0; i < m; i++)
            xs[i] /= xg[i];
        ret = plot_powerlaw(c, xp, xs, NULL, m, &r, "liquid-branch points", "A (p0 - p0m)^-alpha",
                            "viscosity \xcf\x83/\xce\xb3\xcc\x87", "liquid branch", "liquid");
    }
out:
    free(xp);
    return ret;
}

static int step_fstar(fit_ctx *c, const fdata *d, const group *g, size_t ng)
{
    const fit_opts *o = c->o;
    int ret = 0;
    vmr_fit_curve *cv = calloc(ng ? ng : 1, sizeof *cv);
    double *buf = malloc(3 * (d->n + 1) * sizeof *buf);
    if (!cv || !buf) {
        ret = 1;
        goto out;
    }
    size_t nc = 0, off = 0;
    for (size_t k = 0; k < ng; k++) {
        double ps = vmr_model_pstar(&c->p, g[k].T);
        if (!(g[k].p0 > c->p.p0m && g[k].p0 < ps) || g[k].n < 3) {
            printf("fstar p0=%g T=%g: outside (p0m, p0*) = (%g, %g) or too few points, skipped\n",
                   g[k].p0, g[k].T, c->p.p0m, ps);
            continue;
        }
        double *s = buf + off, *gg = buf + (d->n + 1) + off, *ge = buf + 2 * (d->n + 1) + off;
        for (size_t i = 0; i < g[k].n; i++) {
            const frow *r = &d->r[g[k].idx[i]];
            s[i] = r->sigma;
            gg[i] = r->gdot;
            ge[i] = r->gdot_err;
        }
        cv[nc++] = (vmr_fit_curve){g[k].p0, g[k].T, g[k].n, s, gg, errors_or_null(ge, g[k].n)};
        off += g[k].n;
    }
    if (nc == 0) {
        fprintf(stderr, "vmrheo %s: fstar: no stress-controlled curve inside (p0m, p0*)\n",
                o->cmd);
        ret = 2;
        goto out;
    }
    vmr_model_params base = c->p;
    base.sigma_star = NAN;
    vmr_fit_fstar_result fr;
    int rc = vmr_fit_fstar(&base, cv, nc, o->fix_delta, &fr);
    if (rc) {
        ret = vmr_cli_model_report(o->cmd, "sigma*/delta fit", rc);
        goto out;
    }
    c->p.delta = fr.delta;
    if (isnan(o->fix_delta))
        c->err.delta = fr.delta_err;
    printf("fstar: delta=%.6g+-%.2g (chi2=%.4g, dof=%d)\n", fr.delta, fr.delta_err, fr.chi2,
           fr.dof);
    tbuf tb = {0};
    tb_printf(&tb, "p0,T,sigma_star,sigma_star_err\n");
    double *kp = malloc(2 * nc * sizeof *kp), *kT = kp ? kp + nc : NULL;
    size_t nk = 0;
    for (size_t k = 0; k < nc; k++) {
        printf("fstar p0=%g T=%g sigma_star=%.6g+-%.2g\n", cv[k].p0, cv[k].T, fr.sigma_star[k],
               fr.sigma_star_err[k]);
        tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g\n", cv[k].p0, cv[k].T, fr.sigma_star[k],
                  fr.sigma_star_err[k]);
        if (kp && kT) {
            kp[nk] = cv[k].p0;
            kT[nk] = cv[k].T;
            nk++;
        }
    }
    ret = tb_write(c, &tb, "fstar.csv");
    if (ret == 0 && nk >= 2) {
        vmr_fit_result kr;
        rc = vmr_fit_kappa(kp, kT, fr.sigma_star, fr.sigma_star_err, nk, c->p.p0m, &kr);
        if (rc == VMR_OK) {
            c->p.kappa = kr.par[0];
            c->err.kappa = kr.err[0];
            printf("fstar: kappa=%.6g+-%.2g (sigma* = kappa T^1.5 (p0 - p0m)^1.5)\n", kr.par[0],
                   kr.err[0]);
        } else {
            ret = vmr_cli_model_report(o->cmd, "kappa fit", rc);
        }
    } else if (ret == 0 && nk == 1) {
        c->p.sigma_star = fr.sigma_star[0];
        c->err.sigma_star = fr.sigma_star_err[0];
        printf("fstar: one curve: sigma_star set to a constant\n");
    }
    if (ret == 0 && !o->no_plot) {
        vmr_plot_series *ser = calloc(2 * nc, sizeof *ser);
        double *mx = malloc(2 * nc * 64 * sizeof *mx), *my = mx + nc * 64;
        char (*lab)[64] = calloc(nc, sizeof *lab);
        if (ser && mx && lab) {
            vmr_model_params q = c->p;
            for (size_t k = 0; k < nc; k++) {
                double lo = cv[k].sigma[0], hi = cv[k].sigma[cv[k].n - 1];
                q.sigma_star = fr.sigma_star[k];
                double sg[64];
                vmr_model_point pt[64];
                vmr_model_log_grid(lo, hi > lo ? hi : lo * 10, 64, sg);
                if (vmr_model_flowcurve_stress(&q, cv[k].p0, cv[k].T, sg, 64, pt) == VMR_OK)
                    for (int i = 0; i < 64; i++) {
                        mx[64 * k + i] = pt[i].gdot;
                        my[64 * k + i] = pt[i].sigma;
                    }
                vmr_cli_model_curve_label(lab[k], sizeof lab[k], cv[k].p0, cv[k].T);
                add_fit_pair(ser, 2 * k, cv[k].gdot, cv[k].sigma, cv[k].n, lab[k], mx + 64 * k,
                             my + 64 * k, 64, (int)(k % 10) + 2);
            }
            vmr_plot_spec sp;
            vmr_cli_model_flow_spec(&sp, "stress-controlled curves and fitted model");
            ret = plot_side(c, "fstar", &sp, ser, 2 * nc);
        }
        free(ser);
        free(mx);
        free(lab);
    }
    free(kp);
    vmr_fit_fstar_result_free(&fr);
out:
    free(cv);
    free(buf);
    return ret;
}

static int step_tau(fit_ctx *c, const char *relax, const fdata *flow)
{
    const fit_opts *o = c->o;
    vmr_fit_table *t;
    if (open_table(o, relax, &t))
        return 2;
    int cp = need_column(o->cmd, t, "p0"), ct = need_column(o->cmd, t, "tau");
    int ce = vmr_fit_table_column(t, "tau_err"), cT = vmr_fit_table_column(t, "T");
    size_t n = vmr_fit_table_rows(t);
    int ret = 0;
    size_t m = n + 1;
    double *p0 = malloc(5 * m * sizeof *p0), *tau = p0 + m, *te = p0 + 2 * m, *TT = p0 + 3 * m,
           *gc = p0 + 4 * m;
    if (!p0) {
        ret = 1;
        goto out;
    }
    if (cp < 0 || ct < 0) {
        ret = 2;
        goto out;
    }
    /* vmrheo relax writes tau = nan for a p0 whose runs never reached
     * Q = 1/3 in the measured time: such a row has no relaxation time to fit
     * and is skipped with a warning (a row with any other unreadable cell is
     * still refused) */
    size_t kept = 0;
    for (size_t row = 0; row < n; row++) {
        size_t i = kept;
        if (cell(o->cmd, t, row, cp, 0, &p0[i]) || cell(o->cmd, t, row, ct, 1, &tau[i]) ||
            cell(o->cmd, t, row, ce, 1, &te[i]) ||
            row_param(o, t, row, cT, isnan(o->T) ? -1.0 : o->T, "T", &TT[i])) {
            ret = 2;
            goto out;
        }
        if (isnan(tau[i])) {
            fprintf(stderr,
                    "vmrheo %s: warning: %s:%zu: p0 = %g: tau is missing (the overlap did not fall to 1/3 "
                    "within relax.time); row skipped\n",
                    o->cmd, vmr_fit_table_path(t), vmr_fit_table_line(t, row), p0[i]);
            continue;
        }
        gc[i] = NAN;
        kept++;
    }
    if (kept == 0) {
        ret = vmr_cli_model_usage(o->cmd, "%s: no row with a relaxation time to fit", vmr_fit_table_path(t));
        goto out;
    }
    n = kept;
    const double *terr = errors_or_null(te, n);
    vmr_fit_result r;
    int rc = vmr_fit_tau(p0, tau, terr, n, o->fix_alpha, o->fix_p0m, &r);
    if (rc) {
        ret = vmr_cli_model_report(o->cmd, "tau(p0) fit", rc);
        goto out;
    }
    print_powerlaw("tau", "tau0", &r);
    extra_add(c, "tau0 = %.12g\ntau0_err = %.6g\ntau_alpha = %.12g\ntau_alpha_err = %.6g\n"
                 "tau_p0m = %.12g\ntau_p0m_err = %.6g\n",
              r.par[0], r.err[0], r.par[1], r.err[1], r.par[2], r.err[2]);
    if (o->set_model)
        set_alpha_p0m(c, &r);
    /* gdot_c of the rate-controlled curve at each p0 (and T when known). */
    size_t nm = 0;
    double *mx = malloc(3 * m * sizeof *mx), *my = mx + m, *me = mx + 2 * m;
    if (flow && flow->n > 0 && mx) {
        group *g;
        size_t ng;
        if (make_groups(o, flow, CTRL_RATE, &g, &ng)) {
            ret = 1;
        } else {
            double *gx = malloc(2 * flow->n * sizeof *gx), *sy = gx + flow->n;
            for (size_t i = 0; i < n && gx; i++) {
                for (size_t k = 0; k < ng; k++) {
                    if (g[k].p0 != p0[i] || (TT[i] >= 0 && g[k].T != TT[i]) || g[k].n < 2)
                        continue;
                    for (size_t j = 0; j < g[k].n; j++) {
                        gx[j] = flow->r[g[k].idx[j]].gdot;
                        sy[j] = flow->r[g[k].idx[j]].sigma;
                    }
                    double gcv;
                    if (vmr_fit_jump_rate(gx, sy, g[k].n, &gcv, NULL) == VMR_OK) {
                        gc[i] = gcv;
                        mx[nm] = 1.0 / gcv;
                        my[nm] = tau[i];
                        me[nm] = te[i];
                        nm++;
                    }
                    break;
                }
            }
            free(gx);
            free_groups(g, ng);
        }
        if (ret == 0 && nm >= 3) {
            vmr_fit_result lr;
            rc = vmr_fit_line(mx, my, errors_or_null(me, nm), nm, &lr);
            if (rc) {
                ret = vmr_cli_model_report(o->cmd, "tau against 1/gdot_c", rc);
            } else {
                printf("tau = %.6g(+-%.2g) + %.6g(+-%.2g) / gdot_c (%zu points)\n", lr.par[0],
                       lr.err[0], lr.par[1], lr.err[1], nm);
                extra_add(c, "tau_gdotc_intercept = %.12g\ntau_gdotc_intercept_err = %.6g\n"
                             "tau_gdotc_slope = %.12g\ntau_gdotc_slope_err = %.6g\n",
                          lr.par[0], lr.err[0], lr.par[1], lr.err[1]);
            }
        } else if (ret == 0) {
            printf("tau against 1/gdot_c: %zu matching curves, at least 3 needed\n", nm);
        }
    }
    if (ret == 0) {
        tbuf tb = {0};
        tb_printf(&tb, "p0,T,tau,tau_err,gdot_c\n");
        for (size_t i = 0; i < n; i++)
            tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g,%.12g\n", p0[i], TT[i] >= 0 ? TT[i] : NAN,
                      tau[i], te[i], gc[i]);
        ret = tb_write(c, &tb, "tau.csv");
    }
    if (ret == 0 && !o->no_plot)
        ret = plot_powerlaw(c, p0, tau, terr, n, &r, "relaxation times",
                            "\xcf\x84\xe2\x82\x80 (p0 - p0m)^-alpha", "relaxation time \xcf\x84",
                            "relaxation time", "tau");
    free(mx);
out:
    free(p0);
    vmr_fit_table_free(&t);
    return ret;
}

static int step_pstar(fit_ctx *c, const char *file)
{
    const fit_opts *o = c->o;
    vmr_fit_table *t;
    if (open_table(o, file, &t))
        return 2;
    int cT = need_column(o->cmd, t, "T"), cp = need_column(o->cmd, t, "pstar");
    int ce = vmr_fit_table_column(t, "pstar_err");
    size_t n = vmr_fit_table_rows(t);
    double *T = malloc(3 * (n + 1) * sizeof *T), *ps = T + n + 1, *pe = T + 2 * (n + 1);
    int ret = 0;
    if (!T) {
        ret = 1;
        goto out;
    }
    if (cT < 0 || cp < 0) {
        ret = 2;
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        if (cell(o->cmd, t, i, cT, 0, &T[i]) || cell(o->cmd, t, i, cp, 0, &ps[i]) ||
            cell(o->cmd, t, i, ce, 1, &pe[i])) {
            ret = 2;
            goto out;
        }
    }
    const double *perr = errors_or_null(pe, n);
    if ((ret = fit_pstar_T(c, T, ps, perr, n, 1)) != 0)
        goto out;
    if (!o->no_plot) {
        double fx[64], fy[64], lo = INFINITY, hi = 0;
        for (size_t i = 0; i < n; i++) {
            if (T[i] < lo)
                lo = T[i];
            if (T[i] > hi)
                hi = T[i];
        }
        vmr_model_log_grid(lo, hi > lo ? hi : lo * 10, 64, fx);
        for (int i = 0; i < 64; i++)
            fy[i] = vmr_model_pstar(&c->p, fx[i]);
        vmr_plot_series ser[2] = {
            {T, ps, perr, n, "p0* from the yield lines", VMR_PLOT_POINTS, 0, 0, NULL},
            {fx, fy, NULL, 64, "c [1 - a ln(1 + b T)]", VMR_PLOT_LINE, 0, 0, NULL},
        };
        vmr_plot_spec sp;
        vmr_cli_model_spec(&sp, 1, 0, "T", "p\xe2\x82\x80*", "p0*(T)", VMR_PLOT_LEGEND_BOTTOM_LEFT);
        ret = plot_side(c, "pstarT", &sp, ser, 2);
    }
out:
    free(T);
    vmr_fit_table_free(&t);
    return ret;
}

/* ------------------------------------------------------------------ */
/* Command line                                                        */
/* ------------------------------------------------------------------ */

/* `fit classify`: DST / CST / Newtonian-like per (p0, T) curve and control
 * mode from G_max of the data (docs/model.md, "Classifying simulated flow
 * curves"); a CSV table, no parameter file. */
static int cmd_classify(const fit_opts *o, const fdata *d)
{
    vmr_fit_class_opts co = {o->dst_slope, o->newtonian_tol};
    int has_ctrl = 0;
    for (size_t i = 0; i < d->n; i++)
        has_ctrl |= d->r[i].control != CTRL_ANY;
    int controls[2], nctl = 0;
    if (o->control_set && o->control != CTRL_ANY)
        controls[nctl++] = o->control;
    else {
        controls[nctl++] = CTRL_RATE;
        if (has_ctrl) /* rows without a control column are rate-controlled */
            controls[nctl++] = CTRL_STRESS;
    }
    tbuf b = {0};
    tb_printf(&b, "p0,T,control,points,G_max,G_lo,G_hi,class,uncertain,from,to\n");
    size_t done = 0;
    int ret = 0;
    for (int k = 0; k < nctl && ret == 0; k++) {
        const int ctl = controls[k], stress = ctl == CTRL_STRESS;
        group *g;
        size_t ng;
        if (make_groups(o, d, ctl, &g, &ng)) {
            ret = 1;
            break;
        }
        for (size_t q = 0; q < ng && ret == 0; q++) {
            size_t n = g[q].n;
            double *x = malloc(3 * (n ? n : 1) * sizeof *x);
            if (!x) {
                ret = 1;
                break;
            }
            double *y = x + n, *e = y + n;
            for (size_t i = 0; i < n; i++) {
                const frow *r = &d->r[g[q].idx[i]];
                x[i] = stress ? r->sigma : r->gdot;
                y[i] = stress ? r->gdot : r->sigma;
                e[i] = stress ? r->gdot_err : r->sigma_err;
            }
            vmr_fit_class c;
            int rc = vmr_fit_classify(x, y, errors_or_null(e, n), n, stress, &co, &c);
            free(x);
            if (rc == VMR_ERR_INVALID && n > 0 && co.dst_slope > 1.0 + co.newtonian_tol) {
                fprintf(stderr, "vmrheo %s: p0 %g T %g %s: skipped (%s)\n", o->cmd, g[q].p0, g[q].T,
                        stress ? "stress" : "rate", vmr_error_detail());
                continue;
            }
            if (rc) {
                ret = rc == VMR_ERR_INVALID ? vmr_cli_model_usage(o->cmd, "%s", vmr_error_detail())
                                            : vmr_cli_model_report(o->cmd, "classification", rc);
                break;
            }
            const char *name = vmr_model_class_name(c.cls);
            printf("p0 %g T %g %s: %s, G_max %.3g [%.3g, %.3g] between %s %.3g and %.3g (%zu points)%s\n",
                   g[q].p0, g[q].T, stress ? "stress" : "rate", name, c.G_max, c.G_lo, c.G_hi,
                   stress ? "sigma" : "gdot", c.from, c.to, c.npoints, c.uncertain ? ", uncertain" : "");
            tb_printf(&b, "%.10g,%.10g,%s,%zu,%.6g,%.6g,%.6g,%s,%d,%.6g,%.6g\n", g[q].p0, g[q].T,
                      stress ? "stress" : "rate", c.npoints, c.G_max, c.G_lo, c.G_hi, name, c.uncertain,
                      c.from, c.to);
            done++;
        }
        free_groups(g, ng);
    }
    if (ret == 0 && done == 0)
        ret = vmr_cli_model_usage(o->cmd, "no curve with at least 2 usable points (steady, gdot > 0, sigma > 0)");
    if (ret == 0) {
        int rc = vmr_model_write_file(o->out, b.s ? b.s : "", b.len);
        if (rc)
            ret = vmr_cli_model_report(o->cmd, "writing the table", rc);
        else
            printf("wrote %s\n", o->out);
    }
    free(b.s);
    return ret;
}

static void fit_help(void)
{
    printf(
        "usage: vmrheo fit COMMAND FILE... [options]\n"
        "Fit the constitutive-model constants to simulation CSV files and write the\n"
        "parameter file that 'vmrheo model --params' reads (docs/model.md, 'Fits').\n"
        "Commands:\n"
        "  hb FILE...       Herschel-Bulkley sigma_y + B gdot^n per (p0, T) curve; yield lines\n"
        "                   sigma_y = C (p0* - p0) per T; p0*(T) = c [1 - a ln(1 + b T)] with\n"
        "                   >= 4 temperatures (else pstar is set). Sets C, B, n, pstar or c a b.\n"
        "  liquid FILE...   liquid branch A gdot / (p0 - p0m)^alpha from the low-rate points\n"
        "                   (rate control). Sets A, alpha, p0m.\n"
        "  fstar FILE...    sigma* per stress-controlled curve and a shared delta, then kappa\n"
        "                   of sigma* = kappa T^1.5 (p0 - p0m)^1.5. Sets delta, kappa (or\n"
        "                   sigma_star for a single curve).\n"
        "  tau RELAX.csv    tau = tau0 (p0 - p0m)^-alpha from relax output (p0,T,tau,tau_err);\n"
        "                   with --flowcurves, the line tau = t0 + t1 / gdot_c. Adds [fit] keys.\n"
        "  pstar FILE       p0*(T) from a table with columns T,pstar[,pstar_err]\n"
        "                   (e.g. OUT_pstar.csv of 'fit hb'). Sets c, a, b.\n"
        "  classify FILE... DST, CST or Newtonian-like per (p0, T) curve and control mode\n"
        "                   from G_max, the steepest d ln sigma / d ln gdot between points;\n"
        "                   writes a CSV table (--out, default classes.csv), no parameters.\n"
        "  all FILE...      hb (automatic solid-branch selection) and liquid on the rate-\n"
        "                   controlled rows, fstar on the stress-controlled rows, tau with\n"
        "                   --relax; each step uses the constants of the previous ones.\n"
        "Input: CSV with a header naming the columns (extra columns are ignored): sigma, gdot\n"
        "and optionally sigma_err, gdot_err, control (rate|stress), steady, p0, T.\n"
        "Options:\n"
        "  --out FILE            parameter file to write (default params.ini); tables and\n"
        "                        plots go to FILE-without-.ini_{hb,pstar,yield,liquid,fstar,tau}\n"
        "  --params FILE         start from this parameter file (repeatable)\n"
        "  --set model.KEY=VALUE\n"
        "                        override a constant before fitting (repeatable)\n"
        "  --p0 P, --T T         p0 and T of files without those columns\n"
        "  --control rate|stress|any  rows to use (defaults: hb any, liquid rate, fstar stress)\n"
        "  --include-unsteady    also use rows with steady = 0\n"
        "  --gdot-min G, --gdot-max G  rate window (hb: both; liquid: --gdot-max replaces the\n"
        "                        automatic selection)\n"
        "  --auto                hb: select the solid-like points automatically\n"
        "  --sigma-y-min S       hb: yield stresses <= S are left out of the lines (default 0)\n"
        "  --fix-C C             hb: keep C fixed in the yield lines\n"
        "  --eta-tol X           liquid: automatic selection keeps the leading points whose\n"
        "                        viscosity is within a factor 1+X of the first (default 0.25)\n"
        "  --fix-alpha A, --fix-p0m P  liquid, tau: keep alpha or p0m fixed\n"
        "  --fix-delta D         fstar: keep delta fixed\n"
        "  --dst-slope G         classify: G_max >= G is DST (default 2)\n"
        "  --newtonian-tol X     classify: G_max <= 1 + X is Newtonian-like (default 0.2)\n"
        "  --flowcurves FILE...  tau: rate-controlled curves for gdot_c (until the next option)\n"
        "  --relax FILE          all: relaxation times for the tau step\n"
        "  --set-model           tau: also set model alpha and p0m from the tau fit\n"
        "  --no-plot             do not write the PNG and SVG plots\n"
        "  -h, --help            show this help\n");
}

static int parse_fit_args(fit_opts *o, int argc, char **argv)
{
    int in_flow = 0;
    const vmr_cli_model_optdef defs[] = {
        {"--help", VMR_CLI_MODEL_FLAG, &o->help, 0, NULL},
        {"-h", VMR_CLI_MODEL_FLAG, &o->help, 0, NULL},
        {"--no-plot", VMR_CLI_MODEL_FLAG, &o->no_plot, 0, NULL},
        {"--include-unsteady", VMR_CLI_MODEL_FLAG, &o->unsteady, 0, NULL},
        {"--auto", VMR_CLI_MODEL_FLAG, &o->automatic, 0, NULL},
        {"--set-model", VMR_CLI_MODEL_FLAG, &o->set_model, 0, NULL},
        {"--flowcurves", VMR_CLI_MODEL_FLAG, &in_flow, 0, NULL},
        {"--p0", VMR_CLI_MODEL_NUMBER, &o->p0, 0, NULL},
        {"--T", VMR_CLI_MODEL_NUMBER, &o->T, 0, NULL},
        {"--gdot-min", VMR_CLI_MODEL_NUMBER, &o->gdot_min, 0, NULL},
        {"--gdot-max", VMR_CLI_MODEL_NUMBER, &o->gdot_max, 0, NULL},
        {"--sigma-y-min", VMR_CLI_MODEL_NUMBER, &o->sigma_y_min, 0, NULL},
        {"--eta-tol", VMR_CLI_MODEL_NUMBER, &o->eta_tol, 0, NULL},
        {"--fix-C", VMR_CLI_MODEL_NUMBER, &o->fix_C, 0, NULL},
        {"--fix-alpha", VMR_CLI_MODEL_NUMBER, &o->fix_alpha, 0, NULL},
        {"--fix-p0m", VMR_CLI_MODEL_NUMBER, &o->fix_p0m, 0, NULL},
        {"--fix-delta", VMR_CLI_MODEL_NUMBER, &o->fix_delta, 0, NULL},
        {"--dst-slope", VMR_CLI_MODEL_NUMBER, &o->dst_slope, 0, NULL},
        {"--newtonian-tol", VMR_CLI_MODEL_NUMBER, &o->newtonian_tol, 0, NULL},
        {"--out", VMR_CLI_MODEL_TEXT, &o->out, 0, NULL},
        {"--relax", VMR_CLI_MODEL_TEXT, &o->relax, 0, NULL},
    };
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (a[0] != '-' || a[1] == '\0') {
            const char **list = in_flow ? o->flowfiles : o->files;
            size_t *cnt = in_flow ? &o->nflow : &o->nfiles;
            if (*cnt >= MAX_FILES)
                return vmr_cli_model_usage(o->cmd, "at most %d files", MAX_FILES);
            list[(*cnt)++] = a;
            continue;
        }
        in_flow = 0; /* --flowcurves lists files up to the next option */
        int r = vmr_cli_model_source_option(o->cmd, argc, argv, &i, &o->src);
        if (r == 0)
            r = vmr_cli_model_options(o->cmd, argc, argv, &i, defs, sizeof defs / sizeof defs[0]);
        if (r < 0)
            return 2;
        if (r > 0)
            continue;
        if ((r = vmr_cli_model_option(o->cmd, argc, argv, &i, "--control", &v)) != 0) {
            if (r < 0)
                return 2;
            if (strcmp(v, "rate") == 0)
                o->control = CTRL_RATE;
            else if (strcmp(v, "stress") == 0)
                o->control = CTRL_STRESS;
            else if (strcmp(v, "any") == 0)
                o->control = CTRL_ANY;
            else {
                return vmr_cli_model_usage(
                    o->cmd, "--control: expected rate, stress or any (got '%s')", v);
            }
            o->control_set = 1;
            continue;
        }
        return vmr_cli_model_usage(o->cmd, "unknown option '%s' (see --help)", a);
    }
    if (!(o->eta_tol > 0))
        return vmr_cli_model_usage(o->cmd, "--eta-tol must be > 0");
    if (!(o->newtonian_tol >= 0))
        return vmr_cli_model_usage(o->cmd, "--newtonian-tol must be >= 0");
    if (!(o->dst_slope > 1.0 + o->newtonian_tol) || !isfinite(o->dst_slope))
        return vmr_cli_model_usage(o->cmd, "--dst-slope must be finite and above 1 + --newtonian-tol");
    if (!isnan(o->T) && !(o->T >= 0))
        return vmr_cli_model_usage(o->cmd, "--T must be >= 0");
    return 0;
}

static int ctx_params(fit_ctx *c)
{
    const fit_opts *o = c->o;
    err_clear(&c->err);
    if (vmr_cli_model_load(o->cmd, &o->src, &c->p))
        return 2;
    snprintf(c->base, sizeof c->base, "%s", o->out);
    size_t n = strlen(c->base);
    if (n > 4 && strcasecmp(c->base + n - 4, ".ini") == 0)
        c->base[n - 4] = '\0';
    return 0;
}

static int ctx_write(fit_ctx *c)
{
    if (vmr_model_params_check(&c->p) != VMR_OK) {
        fprintf(stderr, "vmrheo %s: fitted constants are not usable: %s\n", c->o->cmd,
                vmr_error_detail());
        return 1;
    }
    int rc = vmr_model_params_write_ex(&c->p, &c->err, c->nextra ? c->extra : NULL, c->o->out);
    if (rc)
        return vmr_cli_model_report(c->o->cmd, "writing the parameter file", rc);
    printf("wrote %s\n", c->o->out);
    return 0;
}

int vmr_cli_fit(int argc, char **argv)
{
    if (vmr_cli_model_wants_help(argc, argv)) {
        fit_help();
        return argc < 2 ? 2 : 0;
    }
    const char *sub = argv[1];
    /* The steps on grouped flow-curve rows, then tau, pstar and all. */
    static const struct {
        const char *name;
        int control; /* default rows of a grouped step */
        group_step step;
    } subs[] = {
        {"hb", CTRL_ANY, step_hb},       {"liquid", CTRL_RATE, step_liquid},
        {"fstar", CTRL_STRESS, step_fstar}, {"tau", CTRL_ANY, NULL},
        {"pstar", CTRL_ANY, NULL},       {"all", CTRL_ANY, NULL},
        {"classify", CTRL_ANY, NULL},
    };
    int which = -1;
    for (int k = 0; k < 7; k++)
        if (strcmp(sub, subs[k].name) == 0)
            which = k;
    if (which < 0) {
        fprintf(stderr, "vmrheo fit: unknown command '%s' (see vmrheo fit --help)\n", sub);
        return 2;
    }
    static fit_opts o; /* large; one per process call */
    memset(&o, 0, sizeof o);
    char cmdname[32];
    snprintf(cmdname, sizeof cmdname, "fit %s", sub);
    o.cmd = cmdname;
    o.out = "params.ini";
    o.p0 = o.T = NAN;
    o.gdot_min = o.gdot_max = NAN;
    o.sigma_y_min = 0.0;
    o.eta_tol = 0.25;
    o.fix_C = o.fix_alpha = o.fix_p0m = o.fix_delta = NAN;
    o.control = CTRL_ANY;
    vmr_fit_class_opts cdef;
    vmr_fit_class_opts_default(&cdef);
    o.dst_slope = cdef.dst_slope;
    o.newtonian_tol = cdef.newtonian_tol;
    if (which == 6)
        o.out = "classes.csv";
    int rc = parse_fit_args(&o, argc - 1, argv + 1);
    if (rc)
        return rc;
    if (o.help) {
        fit_help();
        return 0;
    }
    if (o.nfiles == 0)
        return vmr_cli_model_usage(o.cmd, "no input file (see --help)");
    if ((which == 3 || which == 4) && o.nfiles != 1)
        return vmr_cli_model_usage(o.cmd, "exactly one input file expected");
    if (which == 6) { /* classify: a table, no parameter file */
        fdata cd = {0};
        rc = load_flow(&o, o.files, o.nfiles, &cd);
        if (rc == 0)
            rc = cmd_classify(&o, &cd);
        free(cd.r);
        return rc;
    }
    static fit_ctx c;
    memset(&c, 0, sizeof c);
    c.o = &o;
    if (ctx_params(&c))
        return 2;
    fdata d = {0}, fl = {0};
    int ret = 0;
    switch (which) {
    case 0: /* hb */
    case 1: /* liquid */
    case 2: /* fstar */
        ret = load_flow(&o, o.files, o.nfiles, &d);
        if (ret == 0)
            ret = run_grouped(&c, &d, subs[which].control, subs[which].step);
        break;
    case 3: /* tau */
        ret = load_flow(&o, o.flowfiles, o.nflow, &fl);
        if (ret == 0)
            ret = step_tau(&c, o.files[0], &fl);
        break;
    case 4: /* pstar */
        ret = step_pstar(&c, o.files[0]);
        break;
    default: { /* all */
        ret = load_flow(&o, o.files, o.nfiles, &d);
        int had_control = o.control_set;
        o.automatic = 1;
        /* A step whose data do not allow a fit (status 2: too few points, no
         * convergence) is skipped and its constants keep their values, so that
         * one missing kind of data does not cost the others their fits; an I/O
         * or memory failure (1) stops. */
        int fitted = 0;
        if (ret == 0) {
            o.control = CTRL_RATE;
            o.control_set = 1;
            ret = all_step(&o, "liquid", run_grouped(&c, &d, CTRL_RATE, step_liquid), &fitted);
        }
        if (ret == 0)
            ret = all_step(&o, "hb", run_grouped(&c, &d, CTRL_ANY, step_hb), &fitted);
        if (ret == 0) {
            o.control = CTRL_STRESS;
            ret = all_step(&o, "fstar", run_grouped(&c, &d, CTRL_STRESS, step_fstar), &fitted);
        }
        o.control_set = had_control;
        if (ret == 0 && o.relax) {
            o.control = CTRL_RATE;
            ret = all_step(&o, "tau", step_tau(&c, o.relax, &d), &fitted);
        }
        if (ret == 0 && !fitted) {
            fprintf(stderr, "vmrheo fit all: no step could be fitted\n");
            ret = 2;
        }
        break;
    }
    }
    if (ret == 0)
        ret = ctx_write(&c);
    free(d.r);
    free(fl.r);
    return ret;
}
