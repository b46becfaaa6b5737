/* `vmrheo fit ...`: model constants from simulation CSV files (docs/model.md, "Fits").
 *
 * A shell around the fit pipelines of the library (vmrheo/fit.h): options,
 * input files, the lines printed for each step, its tables and plots. Every
 * subcommand starts from a parameter set (defaults, --params files, --set),
 * lets a pipeline replace the constants it fits and writes the result as the
 * INI file that `vmrheo model --params` reads, with the standard errors in [fit].
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli.h"
#include "cli_model.h"
#include "vmrheo/fit.h"
#include "vmrheo/plot.h"
#include "vmrheo/table.h"

#define MAX_FILES 256

/* The subcommands. */
enum fit_sub { SUB_HB, SUB_LIQUID, SUB_FSTAR, SUB_TAU, SUB_PSTAR, SUB_ALL, SUB_CLASSIFY };

typedef struct fit_opts {
    int sub; /* enum fit_sub */
    const char *filev[MAX_FILES];
    vmr_cli_model_files files;
    const char *flowv[MAX_FILES]; /* fit tau --flowcurves */
    vmr_cli_model_files flowfiles;
    vmr_cli_model_sources src;
    const char *out;
    const char *relax; /* fit all --relax */
    const char *control_text;
    double p0, T;      /* for files without p0 / T columns */
    double gdot_min, gdot_max, sigma_y_min, eta_tol;
    double fix_C, fix_alpha, fix_p0m, fix_delta;
    double dst_slope, newtonian_tol; /* classify */
    int control;     /* enum vmr_fit_control */
    int control_set; /* --control given */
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

static void extra_add(fit_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void extra_add(fit_ctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(c->extra + c->nextra, sizeof c->extra - c->nextra, fmt, ap);
    va_end(ap);
    if (w > 0 && c->nextra + (size_t)w < sizeof c->extra)
        c->nextra += (size_t)w;
}

/* ------------------------------------------------------------------ */
/* Input files                                                         */
/* ------------------------------------------------------------------ */

/* Exit status for a failure to read input: out of memory is a failure, the rest bad input. */
static int input_error(int status)
{
    vmr_cli_error("%s", vmr_error_detail());
    return status == VMR_ERR_NOMEM ? VMR_EXIT_FAIL : VMR_EXIT_USAGE;
}

/* The rows of the flow-curve files. */
static int load_flow(const fit_opts *o, const vmr_cli_model_files *files, vmr_fit_data *d)
{
    for (size_t f = 0; f < files->n; f++) {
        vmr_table *t = NULL;
        int rc = vmr_table_read(files->v[f], &t);
        if (rc)
            return input_error(rc);
        if (vmr_table_rows(t) > 0 && vmr_table_column(t, "sigma") >= 0 &&
            vmr_table_column(t, "gdot") >= 0) {
            /* name the option that supplies a missing p0 or T column */
            if (vmr_table_column(t, "p0") < 0 && isnan(o->p0)) {
                vmr_cli_error("%s: no column 'p0'; give --p0", files->v[f]);
                vmr_table_free(&t);
                return VMR_EXIT_USAGE;
            }
            if (vmr_table_column(t, "T") < 0 && isnan(o->T)) {
                vmr_cli_error("%s: no column 'T'; give --T", files->v[f]);
                vmr_table_free(&t);
                return VMR_EXIT_USAGE;
            }
        }
        rc = vmr_fit_data_add_table(d, t, o->p0, o->T);
        vmr_table_free(&t);
        if (rc)
            return input_error(rc);
    }
    return VMR_EXIT_OK;
}

/* A cell of an optional column (col < 0: NaN); VMR_EXIT_USAGE after a message. */
static int cell(const vmr_table *t, size_t row, int col, int missing_ok, double *v)
{
    if (col < 0) {
        *v = NAN;
        return VMR_EXIT_OK;
    }
    if (vmr_table_number(t, row, col, missing_ok, v) != VMR_OK)
        return vmr_cli_model_bad_input("%s", vmr_error_detail());
    return VMR_EXIT_OK;
}

static int need_column(const vmr_table *t, const char *name)
{
    int c = vmr_table_column(t, name);
    if (c < 0)
        vmr_cli_error("%s: no column '%s' in the header", vmr_table_path(t), name);
    return c;
}

/* Relaxation times of `vmrheo relax` (columns p0, tau, and optionally
 * tau_err, T): the rows with a tau, T = -1 where unknown. */
typedef struct relax_rows {
    size_t n;
    double *p0, *tau, *te, *T;
} relax_rows;

static void relax_free(relax_rows *r)
{
    free(r->p0);
    memset(r, 0, sizeof *r);
}

static int load_relax(const fit_opts *o, const char *path, relax_rows *out)
{
    memset(out, 0, sizeof *out);
    vmr_table *t = NULL;
    int rc = vmr_table_read(path, &t);
    if (rc)
        return input_error(rc);
    int cp = need_column(t, "p0"), ct = need_column(t, "tau");
    int ce = vmr_table_column(t, "tau_err"), cT = vmr_table_column(t, "T");
    size_t n = vmr_table_rows(t), m = n + 1;
    int ret = VMR_EXIT_OK;
    double *p0 = malloc(4 * m * sizeof *p0);
    if (!p0) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto out;
    }
    out->p0 = p0;
    out->tau = p0 + m;
    out->te = p0 + 2 * m;
    out->T = p0 + 3 * m;
    if (cp < 0 || ct < 0) {
        ret = VMR_EXIT_USAGE;
        goto out;
    }
    /* vmrheo relax writes tau = nan for a p0 whose runs never reached
     * Q = 1/3 in the measured time: such a row has no relaxation time to fit
     * and is skipped with a warning (a row with any other unreadable cell is
     * still refused) */
    double Tdef = isnan(o->T) ? -1.0 : o->T;
    size_t kept = 0;
    for (size_t row = 0; row < n; row++) {
        size_t i = kept;
        if (cell(t, row, cp, 0, &out->p0[i]) || cell(t, row, ct, 1, &out->tau[i]) ||
            cell(t, row, ce, 1, &out->te[i]) || cell(t, row, cT, 0, &out->T[i])) {
            ret = VMR_EXIT_USAGE;
            goto out;
        }
        if (cT < 0)
            out->T[i] = Tdef;
        if (isnan(out->tau[i])) {
            vmr_cli_warn("%s:%zu: p0 = %g: tau is missing (the overlap did not fall to 1/3 "
                         "within relax.time); row skipped",
                         vmr_table_path(t), vmr_table_line(t, row), out->p0[i]);
            continue;
        }
        kept++;
    }
    if (kept == 0) {
        ret = vmr_cli_model_bad_input("%s: no row with a relaxation time to fit", vmr_table_path(t));
        goto out;
    }
    out->n = kept;
out:
    if (ret)
        relax_free(out);
    vmr_table_free(&t);
    return ret;
}

/* ------------------------------------------------------------------ */
/* Output helpers                                                      */
/* ------------------------------------------------------------------ */

typedef struct tbuf {
    char *s;
    size_t len, cap;
} tbuf;

static void tb_printf(tbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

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

/* Write the table to PATH and free its text; returns the exit status. */
static int tb_write_path(tbuf *b, const char *path, const char *what)
{
    int rc = vmr_model_write_file(path, b->s ? b->s : "", b->len);
    free(b->s);
    b->s = NULL;
    b->len = b->cap = 0;
    if (rc)
        return vmr_cli_model_report(what, rc);
    printf("wrote %s\n", path);
    return VMR_EXIT_OK;
}

/* Write the table to OUT-without-.ini_suffix; returns the exit status. */
static int tb_write(const fit_ctx *c, tbuf *b, const char *suffix)
{
    char path[4200];
    snprintf(path, sizeof path, "%s_%s", c->base, suffix);
    return tb_write_path(b, path, "writing a table");
}

/* Plot to OUT-without-.ini_suffix.png/.svg; returns the exit status. */
static int plot_side(const fit_ctx *c, const char *suffix, const vmr_plot_spec *sp,
                     const vmr_plot_series *ser, size_t n)
{
    char sfx[64];
    snprintf(sfx, sizeof sfx, "_%s", suffix);
    return vmr_cli_model_plot(c->base, sfx, sp, ser, n);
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

/* Print the p0*(T) fit; with_stats adds chi2 and dof. */
static void print_pstar_T(const vmr_fit_result *r, int with_stats)
{
    printf("pstar(T): c=%.6g+-%.2g a=%.6g+-%.2g b=%.6g+-%.2g", r->par[VMR_PSTAR_T_C],
           r->err[VMR_PSTAR_T_C], r->par[VMR_PSTAR_T_A], r->err[VMR_PSTAR_T_A],
           r->par[VMR_PSTAR_T_B], r->err[VMR_PSTAR_T_B]);
    if (with_stats)
        printf(" (chi2=%.4g, dof=%d)", r->chi2, r->dof);
    printf("\n");
}

/* Print a power-law fit "what: K=..+-.. alpha=..+-.. p0m=..+-.. (chi2=.., dof=..)". */
static void print_powerlaw(const char *what, const char *K, const vmr_fit_result *r)
{
    printf("%s: %s=%.6g+-%.2g alpha=%.6g+-%.2g p0m=%.6g+-%.2g (chi2=%.4g, dof=%d)\n", what, K,
           r->par[0], r->err[0], r->par[1], r->err[1], r->par[2], r->err[2], r->chi2, r->dof);
}

/* Points y(p0) against p0 - p0m on log axes with the fitted power law
 * K (p0 - p0m)^-alpha of r; returns the exit status (OK when out of memory:
 * the plot is optional). */
static int plot_powerlaw(const fit_ctx *c, const double *p0, const double *y, const double *yerr,
                         size_t n, const vmr_fit_result *r, const char *plabel,
                         const char *flabel, const char *ylabel, const char *title,
                         const char *suffix)
{
    double fx[64], fy[64], lo = INFINITY, hi = 0;
    double *ex = malloc((n ? n : 1) * sizeof *ex);
    if (!ex)
        return VMR_EXIT_OK;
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

/* The detail of a failed library call, copied before later calls replace it. */
static void keep_why(char *why, int status)
{
    snprintf(why, VMR_FIT_DETAIL_LEN, "%s", status && vmr_error_detail() ? vmr_error_detail() : "");
}

/* Print "WHAT: detail" (or the detail alone when it starts with WHAT:) for a
 * failed step, detail as the step left it; returns the exit status. */
static int step_error(const char *what, int status, const char *detail)
{
    if (!detail || !*detail)
        detail = vmr_strerror(status);
    size_t wl = strlen(what);
    if (strncmp(detail, what, wl) == 0 && detail[wl] == ':')
        vmr_cli_error("%s", detail);
    else
        vmr_cli_error("%s: %s", what, detail);
    return vmr_cli_model_exit(status);
}

/* ------------------------------------------------------------------ */
/* Reports of the steps: what each printed, its tables and plots       */
/* ------------------------------------------------------------------ */

/* The plots of the HB step: data and fitted HB curves; sigma_y against p0 with the lines. */
static int plot_hb(const fit_ctx *c, const vmr_fit_data *d, const vmr_fit_hb_result *h)
{
    size_t ng = h->ncurves, nd = d->n, nline = h->nlines;
    const vmr_fit_group *g = h->groups.g;
    const vmr_fit_yield_line_fit *L = h->line;
    int ret = VMR_EXIT_OK;
    vmr_plot_series *ser = calloc(2 * ng + 2 * nline + 1, sizeof *ser);
    double *fx = malloc((2 * (ng * 64 + nd) + 1) * sizeof *fx), *fy = fx ? fx + ng * 64 : NULL;
    double *dx = fy ? fy + ng * 64 : NULL, *dy = dx ? dx + nd : NULL;
    char(*lab)[64] = calloc(ng + 1, sizeof *lab);
    double lx[2 * 64], ly[2 * 64];
    if (!ser || !fx || !lab) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    size_t ns = 0, off = 0;
    for (size_t k = 0; k < ng; k++) {
        const vmr_fit_hb_curve *hc = &h->curve[k];
        if (hc->status != VMR_FIT_USED)
            continue;
        double lo = INFINITY, hi = 0;
        size_t m0 = off;
        for (size_t i = hc->first; i < g[k].n; i++) {
            const vmr_fit_row *r = &d->row[g[k].idx[i]];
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
            fy[64 * k + i] = hc->fit.par[VMR_HB_SIGMA_Y] +
                             hc->fit.par[VMR_HB_B] * pow(fx[64 * k + i], hc->fit.par[VMR_HB_N]);
        ns = add_fit_pair(ser, ns, dx + m0, dy + m0, off - m0, lab[k], fx + 64 * k, fy + 64 * k,
                          64, (int)(ns / 2 % 10) + 2);
    }
    vmr_plot_spec sp;
    vmr_cli_model_flow_spec(&sp, "Herschel-Bulkley fits");
    ret = plot_side(c, "hb", &sp, ser, ns);
    if (ret == VMR_EXIT_OK && nline > 0) {
        /* sigma_y(p0) per T with its line */
        ns = 0;
        off = 0;
        for (size_t j = 0; j < nline && j < 64 && j < ng; j++) {
            size_t m0 = off;
            double lo = INFINITY;
            for (size_t k = 0; k < ng; k++) {
                if (h->curve[k].status != VMR_FIT_USED || g[k].T != L[j].T)
                    continue;
                dx[off] = g[k].p0;
                dy[off] = h->curve[k].fit.par[VMR_HB_SIGMA_Y];
                off++;
                if (g[k].p0 < lo)
                    lo = g[k].p0;
            }
            snprintf(lab[j], sizeof lab[j], "T = %g", L[j].T);
            lx[2 * j] = lo;
            lx[2 * j + 1] = L[j].pstar;
            ly[2 * j] = L[j].C * (L[j].pstar - lo);
            ly[2 * j + 1] = 0.0;
            ns = add_fit_pair(ser, ns, dx + m0, dy + m0, off - m0, lab[j], lx + 2 * j, ly + 2 * j,
                              2, (int)j % 10 + 2);
        }
        vmr_cli_model_spec(&sp, 0, 0, "p\xe2\x82\x80", "yield stress \xcf\x83_y",
                           "yield stress: C (p0* - p0)", VMR_PLOT_LEGEND_TOP_RIGHT);
        ret = plot_side(c, "yield", &sp, ser, ns);
    }
done:
    free(ser);
    free(fx);
    free(lab);
    return ret;
}

/* Report of the solid-branch step (status: of vmr_fit_hb_run). */
static int report_hb(const fit_ctx *c, const vmr_fit_data *d, const vmr_fit_hb_result *h,
                     int status, const char *detail)
{
    const fit_opts *o = c->o;
    if (h->stage < VMR_FIT_HB_CURVES)
        return step_error("hb", status, detail);
    tbuf tb = {0};
    tb_printf(&tb, "p0,T,sigma_y,sigma_y_err,B,B_err,n,n_err,chi2,dof,npoints\n");
    for (size_t k = 0; k < h->ncurves; k++) {
        const vmr_fit_hb_curve *hc = &h->curve[k];
        const vmr_fit_result *f = &hc->fit;
        switch (hc->status) {
        case VMR_FIT_LIQUID:
            printf("hb p0=%g T=%g: liquid-like curve, skipped\n", hc->p0, hc->T);
            break;
        case VMR_FIT_TOO_FEW:
            printf("hb p0=%g T=%g: %zu points in range, skipped\n", hc->p0, hc->T, hc->npoints);
            break;
        case VMR_FIT_NO_FIT:
            vmr_cli_warn("hb p0=%g T=%g skipped: %s", hc->p0, hc->T, hc->detail);
            printf("hb p0=%g T=%g: no Herschel-Bulkley fit, skipped\n", hc->p0, hc->T);
            break;
        default:
            printf("hb p0=%g T=%g sigma_y=%.6g+-%.2g B=%.6g+-%.2g n=%.6g+-%.2g (%zu points)\n",
                   hc->p0, hc->T, f->par[VMR_HB_SIGMA_Y], f->err[VMR_HB_SIGMA_Y],
                   f->par[VMR_HB_B], f->err[VMR_HB_B], f->par[VMR_HB_N], f->err[VMR_HB_N],
                   hc->npoints);
            tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g,%.12g,%.6g,%.12g,%.6g,%.6g,%d,%d\n", hc->p0,
                      hc->T, f->par[VMR_HB_SIGMA_Y], f->err[VMR_HB_SIGMA_Y], f->par[VMR_HB_B],
                      f->err[VMR_HB_B], f->par[VMR_HB_N], f->err[VMR_HB_N], f->chi2, f->dof,
                      f->npoints);
            break;
        }
    }
    int ret = tb_write(c, &tb, "hb.csv");
    if (ret)
        return ret;
    if (h->stage < VMR_FIT_HB_LINES)
        return step_error("hb", status, detail);
    for (size_t j = 0; j < h->ntemps; j++) {
        const vmr_fit_yield_temp *t = &h->temp[j];
        if (t->first_status == VMR_FIT_TOO_FEW)
            printf("yield T=%g: %zu curves with sigma_y > %g, no line fit\n", t->T, t->ncurves,
                   o->sigma_y_min);
        if (t->first_status == VMR_FIT_NO_FIT || t->status == VMR_FIT_NO_FIT)
            vmr_cli_warn("yield line T=%g skipped: %s", t->T, t->detail);
    }
    const vmr_fit_yield_line_fit *L = h->line;
    for (size_t j = 0; j < h->nlines; j++)
        printf("yield T=%g C=%.6g%s pstar=%.6g+-%.2g\n", L[j].T, L[j].C,
               L[j].C_err == 0 ? " (common, fixed)" : "", L[j].pstar, L[j].pstar_err);
    tb_printf(&tb, "T,C,C_err,pstar,pstar_err\n");
    for (size_t j = 0; j < h->nlines; j++)
        tb_printf(&tb, "%.12g,%.12g,%.6g,%.12g,%.6g\n", L[j].T, L[j].C, L[j].C_err, L[j].pstar,
                  L[j].pstar_err);
    if ((ret = tb_write(c, &tb, "pstar.csv")) != VMR_EXIT_OK)
        return ret;
    if (h->stage < VMR_FIT_HB_PSTAR)
        return step_error("p0*(T) fit", status, detail);
    if (h->pstar_mode == VMR_FIT_PSTAR_T)
        print_pstar_T(&h->pstar_fit, 0);
    else if (h->pstar_mode == VMR_FIT_PSTAR_KEPT)
        printf("pstar(T): %zu temperatures, at least 4 needed to fit c, a, b (kept)\n",
               h->nlines);
    return o->no_plot ? VMR_EXIT_OK : plot_hb(c, d, h);
}

/* Report of the liquid-branch step. */
static int report_liquid(const fit_ctx *c, const vmr_fit_liquid_result *r, int status,
                         const char *detail)
{
    if (r->stage < 1)
        return step_error("liquid", status, detail);
    for (size_t k = 0; k < r->ncurves; k++) {
        const vmr_fit_liquid_curve *lc = &r->curve[k];
        if (lc->status == VMR_FIT_TOO_FEW)
            printf("liquid p0=%g T=%g: no liquid branch (%zu points), skipped\n", lc->p0, lc->T,
                   lc->npoints);
        else
            printf("liquid p0=%g T=%g: %zu points\n", lc->p0, lc->T, lc->npoints);
    }
    if (r->stage < 2)
        return step_error("liquid", status, detail);
    print_powerlaw("liquid", "A", &r->fit);
    if (c->o->no_plot)
        return VMR_EXIT_OK;
    /* the viscosity against p0 - p0m */
    double *eta = malloc((r->npoints ? r->npoints : 1) * sizeof *eta);
    if (!eta)
        return VMR_EXIT_OK;
    for (size_t i = 0; i < r->npoints; i++)
        eta[i] = r->sigma[i] / r->gdot[i];
    int ret = plot_powerlaw(c, r->p0, eta, NULL, r->npoints, &r->fit, "liquid-branch points",
                            "A (p0 - p0m)^-alpha", "viscosity \xcf\x83/\xce\xb3\xcc\x87",
                            "liquid branch", "liquid");
    free(eta);
    return ret;
}

/* The plot of the sigma* step: the curves with the fitted model. */
static int plot_fstar(const fit_ctx *c, const vmr_fit_fstar_run_result *r)
{
    size_t nc = r->ncurves;
    int ret = VMR_EXIT_OK;
    vmr_plot_series *ser = calloc(2 * nc + 1, sizeof *ser);
    double *mx = malloc((2 * nc * 64 + 1) * sizeof *mx), *my = mx ? mx + nc * 64 : NULL;
    char(*lab)[64] = calloc(nc + 1, sizeof *lab);
    if (ser && mx && lab) {
        vmr_model_params q = c->p;
        for (size_t k = 0; k < nc; k++) {
            const vmr_fit_curve *cv = &r->curve[k];
            double lo = cv->sigma[0], hi = cv->sigma[cv->n - 1];
            q.sigma_star = r->fit.sigma_star[k];
            double sg[64];
            vmr_model_point pt[64];
            vmr_model_log_grid(lo, hi > lo ? hi : lo * 10, 64, sg);
            if (vmr_model_flowcurve_stress(&q, cv->p0, cv->T, sg, 64, pt) == VMR_OK)
                for (int i = 0; i < 64; i++) {
                    mx[64 * k + i] = pt[i].gdot;
                    my[64 * k + i] = pt[i].sigma;
                }
            vmr_cli_model_curve_label(lab[k], sizeof lab[k], cv->p0, cv->T);
            add_fit_pair(ser, 2 * k, cv->gdot, cv->sigma, cv->n, lab[k], mx + 64 * k,
                         my + 64 * k, 64, (int)(k % 10) + 2);
        }
        vmr_plot_spec sp;
        vmr_cli_model_flow_spec(&sp, "stress-controlled curves and fitted model");
        ret = plot_side(c, "fstar", &sp, ser, 2 * nc);
    }
    free(ser);
    free(mx);
    free(lab);
    return ret;
}

/* Report of the sigma* step. */
static int report_fstar(const fit_ctx *c, const vmr_fit_fstar_run_result *r, int status,
                        const char *detail)
{
    if (r->stage < VMR_FIT_FSTAR_CURVES)
        return step_error("fstar", status, detail);
    for (size_t k = 0; k < r->ngroups; k++) {
        const vmr_fit_fstar_curve *g = &r->group[k];
        if (g->status != VMR_FIT_USED)
            printf("fstar p0=%g T=%g: outside (p0m, p0*) = (%g, %g) or too few points, skipped\n",
                   g->p0, g->T, c->p.p0m, g->pstar);
    }
    if (r->stage < VMR_FIT_FSTAR_DELTA)
        return step_error("fstar", status, detail);
    const vmr_fit_fstar_result *fr = &r->fit;
    printf("fstar: delta=%.6g+-%.2g (chi2=%.4g, dof=%d)\n", fr->delta, fr->delta_err, fr->chi2,
           fr->dof);
    tbuf tb = {0};
    tb_printf(&tb, "p0,T,sigma_star,sigma_star_err\n");
    for (size_t k = 0; k < r->ncurves; k++) {
        printf("fstar p0=%g T=%g sigma_star=%.6g+-%.2g\n", r->curve[k].p0, r->curve[k].T,
               fr->sigma_star[k], fr->sigma_star_err[k]);
        tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g\n", r->curve[k].p0, r->curve[k].T,
                  fr->sigma_star[k], fr->sigma_star_err[k]);
    }
    int ret = tb_write(c, &tb, "fstar.csv");
    if (ret)
        return ret;
    if (r->stage < VMR_FIT_FSTAR_KAPPA)
        return step_error("kappa fit", status, detail);
    if (r->sigma_star_mode == VMR_FIT_SIGMA_STAR_KAPPA)
        printf("fstar: kappa=%.6g+-%.2g (sigma* = kappa T^1.5 (p0 - p0m)^1.5)\n",
               r->kappa.par[0], r->kappa.err[0]);
    else
        printf("fstar: one curve: sigma_star set to a constant\n");
    return c->o->no_plot ? VMR_EXIT_OK : plot_fstar(c, r);
}

/* Report of the tau step on the relaxation times rr. */
static int report_tau(fit_ctx *c, const relax_rows *rr, const vmr_fit_tau_result *r, int status,
                      const char *detail)
{
    if (r->stage < VMR_FIT_TAU_POWERLAW)
        return step_error("tau(p0) fit", status, detail);
    const vmr_fit_result *f = &r->fit;
    print_powerlaw("tau", "tau0", f);
    extra_add(c, "tau0 = %.12g\ntau0_err = %.6g\ntau_alpha = %.12g\ntau_alpha_err = %.6g\n"
                 "tau_p0m = %.12g\ntau_p0m_err = %.6g\n",
              f->par[VMR_TAU_TAU0], f->err[VMR_TAU_TAU0], f->par[VMR_TAU_ALPHA],
              f->err[VMR_TAU_ALPHA], f->par[VMR_TAU_P0M], f->err[VMR_TAU_P0M]);
    if (r->has_line) {
        const vmr_fit_result *l = &r->line;
        printf("tau = %.6g(+-%.2g) + %.6g(+-%.2g) / gdot_c (%zu points)\n",
               l->par[VMR_LINE_INTERCEPT], l->err[VMR_LINE_INTERCEPT], l->par[VMR_LINE_SLOPE],
               l->err[VMR_LINE_SLOPE], r->nmatch);
        extra_add(c, "tau_gdotc_intercept = %.12g\ntau_gdotc_intercept_err = %.6g\n"
                     "tau_gdotc_slope = %.12g\ntau_gdotc_slope_err = %.6g\n",
                  l->par[VMR_LINE_INTERCEPT], l->err[VMR_LINE_INTERCEPT], l->par[VMR_LINE_SLOPE],
                  l->err[VMR_LINE_SLOPE]);
    }
    if (r->stage < VMR_FIT_TAU_LINE)
        return step_error("tau against 1/gdot_c", status, detail);
    if (r->matched && !r->has_line)
        printf("tau against 1/gdot_c: %zu matching curves, at least 3 needed\n", r->nmatch);
    tbuf tb = {0};
    tb_printf(&tb, "p0,T,tau,tau_err,gdot_c\n");
    for (size_t i = 0; i < rr->n; i++)
        tb_printf(&tb, "%.12g,%.12g,%.12g,%.6g,%.12g\n", rr->p0[i], rr->T[i] >= 0 ? rr->T[i] : NAN,
                  rr->tau[i], rr->te[i], r->gdot_c[i]);
    int ret = tb_write(c, &tb, "tau.csv");
    if (ret == VMR_EXIT_OK && !c->o->no_plot)
        ret = plot_powerlaw(c, rr->p0, rr->tau, vmr_fit_errors_or_null(rr->te, rr->n), rr->n, f,
                            "relaxation times", "\xcf\x84\xe2\x82\x80 (p0 - p0m)^-alpha",
                            "relaxation time \xcf\x84", "relaxation time", "tau");
    return ret;
}

/* ------------------------------------------------------------------ */
/* Subcommands                                                         */
/* ------------------------------------------------------------------ */

static int cmd_hb(fit_ctx *c, const vmr_fit_data *d)
{
    const fit_opts *o = c->o;
    vmr_fit_hb_opts ho;
    vmr_fit_hb_opts_default(&ho);
    if (o->control_set)
        ho.control = o->control;
    ho.include_unsteady = o->unsteady;
    ho.automatic = o->automatic;
    ho.gdot_min = o->gdot_min;
    ho.gdot_max = o->gdot_max;
    ho.sigma_y_min = o->sigma_y_min;
    ho.fix_C = o->fix_C;
    vmr_fit_hb_result r;
    int rc = vmr_fit_hb_run(d, &ho, &c->p, &c->err, &r);
    char why[VMR_FIT_DETAIL_LEN];
    keep_why(why, rc);
    int ret = report_hb(c, d, &r, rc, why);
    vmr_fit_hb_result_free(&r);
    return ret;
}

static void liquid_opts(const fit_opts *o, vmr_fit_liquid_opts *lo)
{
    vmr_fit_liquid_opts_default(lo);
    if (o->control_set)
        lo->control = o->control;
    lo->include_unsteady = o->unsteady;
    lo->gdot_max = o->gdot_max;
    lo->eta_tol = o->eta_tol;
    lo->fix_alpha = o->fix_alpha;
    lo->fix_p0m = o->fix_p0m;
}

static int cmd_liquid(fit_ctx *c, const vmr_fit_data *d)
{
    vmr_fit_liquid_opts lo;
    liquid_opts(c->o, &lo);
    vmr_fit_liquid_result r;
    int rc = vmr_fit_liquid_run(d, &lo, &c->p, &c->err, &r);
    char why[VMR_FIT_DETAIL_LEN];
    keep_why(why, rc);
    int ret = report_liquid(c, &r, rc, why);
    vmr_fit_liquid_result_free(&r);
    return ret;
}

static int cmd_fstar(fit_ctx *c, const vmr_fit_data *d)
{
    const fit_opts *o = c->o;
    vmr_fit_fstar_opts fo;
    vmr_fit_fstar_opts_default(&fo);
    if (o->control_set)
        fo.control = o->control;
    fo.include_unsteady = o->unsteady;
    fo.fix_delta = o->fix_delta;
    vmr_fit_fstar_run_result r;
    int rc = vmr_fit_fstar_run(d, &fo, &c->p, &c->err, &r);
    char why[VMR_FIT_DETAIL_LEN];
    keep_why(why, rc);
    int ret = report_fstar(c, &r, rc, why);
    vmr_fit_fstar_run_result_free(&r);
    return ret;
}

static void tau_opts(const fit_opts *o, vmr_fit_tau_opts *to)
{
    vmr_fit_tau_opts_default(to);
    to->fix_alpha = o->fix_alpha;
    to->fix_p0m = o->fix_p0m;
    to->set_model = o->set_model;
    to->include_unsteady = o->unsteady;
}

static int cmd_tau(fit_ctx *c, const char *relax, const vmr_fit_data *flow)
{
    relax_rows rr;
    int ret = load_relax(c->o, relax, &rr);
    if (ret)
        return ret;
    vmr_fit_tau_opts to;
    tau_opts(c->o, &to);
    vmr_fit_tau_result r;
    int rc = vmr_fit_tau_run(rr.p0, rr.T, rr.tau, rr.te, rr.n, flow, &to, &c->p, &c->err, &r);
    char why[VMR_FIT_DETAIL_LEN];
    keep_why(why, rc);
    ret = report_tau(c, &rr, &r, rc, why);
    vmr_fit_tau_result_free(&r);
    relax_free(&rr);
    return ret;
}

static int cmd_pstar(fit_ctx *c, const char *file)
{
    vmr_table *t = NULL;
    int rc = vmr_table_read(file, &t);
    if (rc)
        return input_error(rc);
    int cT = need_column(t, "T"), cp = need_column(t, "pstar");
    int ce = vmr_table_column(t, "pstar_err");
    size_t n = vmr_table_rows(t);
    double *T = malloc(3 * (n + 1) * sizeof *T), *ps = T ? T + n + 1 : NULL;
    double *pe = T ? T + 2 * (n + 1) : NULL;
    int ret = VMR_EXIT_OK;
    if (!T) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto out;
    }
    if (cT < 0 || cp < 0) {
        ret = VMR_EXIT_USAGE;
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        if (cell(t, i, cT, 0, &T[i]) || cell(t, i, cp, 0, &ps[i]) || cell(t, i, ce, 1, &pe[i])) {
            ret = VMR_EXIT_USAGE;
            goto out;
        }
    }
    const double *perr = vmr_fit_errors_or_null(pe, n);
    vmr_fit_result r;
    if ((rc = vmr_fit_pstar_run(T, ps, perr, n, &c->p, &c->err, &r)) != VMR_OK) {
        ret = vmr_cli_model_report("p0*(T) fit", rc);
        goto out;
    }
    print_pstar_T(&r, 1);
    if (!c->o->no_plot) {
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
    vmr_table_free(&t);
    return ret;
}

/* `fit all`: a step that found too little to fit (exit status VMR_EXIT_USAGE)
 * is reported and skipped; other failures are returned. */
static int all_step(const char *name, int ret)
{
    if (ret != VMR_EXIT_USAGE)
        return ret;
    vmr_cli_warn("step '%s' skipped (see above); its constants keep their values", name);
    return VMR_EXIT_OK;
}

static int cmd_all(fit_ctx *c, const vmr_fit_data *d)
{
    const fit_opts *o = c->o;
    vmr_fit_all_opts ao;
    vmr_fit_all_opts_default(&ao);
    liquid_opts(o, &ao.liquid);
    ao.hb.include_unsteady = o->unsteady;
    ao.hb.gdot_min = o->gdot_min;
    ao.hb.gdot_max = o->gdot_max;
    ao.hb.sigma_y_min = o->sigma_y_min;
    ao.hb.fix_C = o->fix_C;
    ao.fstar.include_unsteady = o->unsteady;
    ao.fstar.fix_delta = o->fix_delta;
    tau_opts(o, &ao.tau);
    /* the relaxation times, read first; unreadable ones skip the tau step */
    relax_rows rr = {0};
    int relax_ret = VMR_EXIT_OK;
    if (o->relax) {
        relax_ret = load_relax(o, o->relax, &rr);
        if (relax_ret != VMR_EXIT_OK && relax_ret != VMR_EXIT_USAGE)
            return relax_ret;
    }
    vmr_fit_relax_data rd = {rr.n, rr.p0, rr.T, rr.tau, rr.te};
    vmr_fit_all_result r;
    int rc = vmr_fit_all_run(d, o->relax && relax_ret == VMR_EXIT_OK ? &rd : NULL, &ao, &c->p,
                             &c->err, &r);
    char why[VMR_FIT_DETAIL_LEN];
    keep_why(why, rc);
    int ret = VMR_EXIT_OK;
    for (int s = 0; s < VMR_FIT_STEP_COUNT && ret == VMR_EXIT_OK; s++) {
        int st = r.status[s], sr;
        if (s == VMR_FIT_STEP_TAU && o->relax && relax_ret != VMR_EXIT_OK) {
            ret = all_step(vmr_fit_step_name(s), relax_ret);
            continue;
        }
        if (st < 0)
            continue;
        switch (s) {
        case VMR_FIT_STEP_LIQUID: sr = report_liquid(c, &r.liquid, st, r.detail[s]); break;
        case VMR_FIT_STEP_HB: sr = report_hb(c, d, &r.hb, st, r.detail[s]); break;
        case VMR_FIT_STEP_FSTAR: sr = report_fstar(c, &r.fstar, st, r.detail[s]); break;
        default: sr = report_tau(c, &rr, &r.tau, st, r.detail[s]); break;
        }
        ret = all_step(vmr_fit_step_name(s), sr);
    }
    if (ret == VMR_EXIT_OK && rc != VMR_OK)
        ret = rc == VMR_ERR_INVALID ? vmr_cli_model_bad_input("%s", why)
                                    : step_error("all", rc, why);
    vmr_fit_all_result_free(&r);
    relax_free(&rr);
    return ret;
}

/* `fit classify`: DST / CST / Newtonian-like per (p0, T) curve and control
 * mode from G_max of the data (docs/model.md, "Classifying simulated flow
 * curves"); a CSV table, no parameter file. */
static int cmd_classify(const fit_opts *o, const vmr_fit_data *d)
{
    vmr_fit_classify_opts co;
    vmr_fit_classify_opts_default(&co);
    co.control = o->control_set ? o->control : VMR_FIT_ANY;
    co.include_unsteady = o->unsteady;
    co.cls.dst_slope = o->dst_slope;
    co.cls.newtonian_tol = o->newtonian_tol;
    vmr_fit_classify_result r;
    int rc = vmr_fit_classify_run(d, &co, &r);
    tbuf b = {0};
    tb_printf(&b, "p0,T,control,points,G_max,G_lo,G_hi,class,uncertain,from,to\n");
    for (size_t q = 0; q < r.n; q++) {
        const vmr_fit_classified *k = &r.curve[q];
        const int stress = k->control == VMR_FIT_STRESS;
        if (k->status != VMR_FIT_USED) {
            vmr_cli_note("p0 %g T %g %s: skipped (%s)", k->p0, k->T, stress ? "stress" : "rate",
                         k->detail);
            continue;
        }
        const vmr_fit_class *cl = &k->c;
        const char *name = vmr_model_class_name(cl->cls);
        printf("p0 %g T %g %s: %s, G_max %.3g [%.3g, %.3g] between %s %.3g and %.3g (%zu "
               "points)%s\n",
               k->p0, k->T, stress ? "stress" : "rate", name, cl->G_max, cl->G_lo, cl->G_hi,
               stress ? "sigma" : "gdot", cl->from, cl->to, cl->npoints,
               cl->uncertain ? ", uncertain" : "");
        tb_printf(&b, "%.10g,%.10g,%s,%zu,%.6g,%.6g,%.6g,%s,%d,%.6g,%.6g\n", k->p0, k->T,
                  stress ? "stress" : "rate", cl->npoints, cl->G_max, cl->G_lo, cl->G_hi, name,
                  cl->uncertain, cl->from, cl->to);
    }
    vmr_fit_classify_result_free(&r);
    int ret;
    if (rc == VMR_ERR_INVALID)
        ret = vmr_cli_model_bad_input("%s", vmr_error_detail());
    else if (rc)
        ret = vmr_cli_model_report("classification", rc);
    else
        ret = tb_write_path(&b, o->out, "writing the table");
    free(b.s);
    return ret;
}

/* ------------------------------------------------------------------ */
/* Command line                                                        */
/* ------------------------------------------------------------------ */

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
    const vmr_cli_model_optdef defs[] = {
        {"--help", VMR_CLI_MODEL_FLAG, &o->help, 0, NULL},
        {"--no-plot", VMR_CLI_MODEL_FLAG, &o->no_plot, 0, NULL},
        {"--include-unsteady", VMR_CLI_MODEL_FLAG, &o->unsteady, 0, NULL},
        {"--auto", VMR_CLI_MODEL_FLAG, &o->automatic, 0, NULL},
        {"--set-model", VMR_CLI_MODEL_FLAG, &o->set_model, 0, NULL},
        {"--flowcurves", VMR_CLI_MODEL_FILES, &o->flowfiles, 0, NULL},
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
        {"--control", VMR_CLI_MODEL_TEXT, &o->control_text, 0, NULL},
    };
    int r = vmr_cli_model_parse(argc, argv, defs, sizeof defs / sizeof defs[0], &o->src,
                                &o->files);
    if (r != VMR_EXIT_OK)
        return r;
    if (o->control_text) {
        static const struct {
            const char *name;
            int control;
        } controls[] = {{"rate", VMR_FIT_RATE}, {"stress", VMR_FIT_STRESS}, {"any", VMR_FIT_ANY}};
        size_t k;
        for (k = 0; k < sizeof controls / sizeof controls[0]; k++)
            if (strcmp(o->control_text, controls[k].name) == 0)
                break;
        if (k == sizeof controls / sizeof controls[0])
            return vmr_cli_model_bad_input("--control: expected rate, stress or any (got '%s')",
                                       o->control_text);
        o->control = controls[k].control;
        o->control_set = 1;
    }
    if (!(o->eta_tol > 0))
        return vmr_cli_model_bad_input("--eta-tol must be > 0");
    if (!(o->newtonian_tol >= 0))
        return vmr_cli_model_bad_input("--newtonian-tol must be >= 0");
    if (!(o->dst_slope > 1.0 + o->newtonian_tol) || !isfinite(o->dst_slope))
        return vmr_cli_model_bad_input("--dst-slope must be finite and above 1 + --newtonian-tol");
    if (!isnan(o->T) && !(o->T >= 0))
        return vmr_cli_model_bad_input("--T must be >= 0");
    return VMR_EXIT_OK;
}

/* The starting constants and the base name of the side outputs. */
static int ctx_params(fit_ctx *c)
{
    const fit_opts *o = c->o;
    vmr_fit_errors_clear(&c->err);
    int r = vmr_cli_model_load(&o->src, &c->p);
    if (r != VMR_EXIT_OK)
        return r;
    snprintf(c->base, sizeof c->base, "%s", o->out);
    size_t n = strlen(c->base);
    if (n > 4 && strcasecmp(c->base + n - 4, ".ini") == 0)
        c->base[n - 4] = '\0';
    return VMR_EXIT_OK;
}

static int ctx_write(fit_ctx *c)
{
    if (vmr_model_params_check(&c->p) != VMR_OK) {
        vmr_cli_error("fitted constants are not usable: %s", vmr_error_detail());
        return VMR_EXIT_FAIL;
    }
    int rc = vmr_model_params_write_ex(&c->p, &c->err, c->nextra ? c->extra : NULL, c->o->out);
    if (rc)
        return vmr_cli_model_report("writing the parameter file", rc);
    printf("wrote %s\n", c->o->out);
    return VMR_EXIT_OK;
}

int vmr_cli_fit(int argc, char **argv)
{
    if (vmr_cli_model_wants_help(argc, argv)) {
        fit_help();
        return argc < 2 ? VMR_EXIT_USAGE : VMR_EXIT_OK;
    }
    static const struct {
        const char *name;
        const char *full; /* the command in messages */
        int sub;
    } subs[] = {
        {"hb", "fit hb", SUB_HB},          {"liquid", "fit liquid", SUB_LIQUID},
        {"fstar", "fit fstar", SUB_FSTAR}, {"tau", "fit tau", SUB_TAU},
        {"pstar", "fit pstar", SUB_PSTAR}, {"all", "fit all", SUB_ALL},
        {"classify", "fit classify", SUB_CLASSIFY},
    };
    size_t k;
    for (k = 0; k < sizeof subs / sizeof subs[0]; k++)
        if (strcmp(argv[1], subs[k].name) == 0)
            break;
    if (k == sizeof subs / sizeof subs[0]) {
        vmr_cli_error("unknown command '%s' (see vmrheo fit --help)", argv[1]);
        return VMR_EXIT_USAGE;
    }
    vmr_cli_set_command(subs[k].full);
    fit_opts *o = calloc(1, sizeof *o);
    fit_ctx *c = calloc(1, sizeof *c);
    vmr_fit_data d = {0}, fl = {0};
    int ret = VMR_EXIT_OK;
    if (!o || !c) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    o->sub = subs[k].sub;
    o->files = (vmr_cli_model_files){o->filev, 0, MAX_FILES};
    o->flowfiles = (vmr_cli_model_files){o->flowv, 0, MAX_FILES};
    o->out = o->sub == SUB_CLASSIFY ? "classes.csv" : "params.ini";
    o->p0 = o->T = NAN;
    o->gdot_min = o->gdot_max = NAN;
    o->sigma_y_min = 0.0;
    o->eta_tol = 0.25;
    o->fix_C = o->fix_alpha = o->fix_p0m = o->fix_delta = NAN;
    o->control = VMR_FIT_ANY;
    vmr_fit_class_opts cdef;
    vmr_fit_class_opts_default(&cdef);
    o->dst_slope = cdef.dst_slope;
    o->newtonian_tol = cdef.newtonian_tol;
    if ((ret = parse_fit_args(o, argc - 1, argv + 1)) != VMR_EXIT_OK)
        goto done;
    if (o->help) {
        fit_help();
        goto done;
    }
    if (o->files.n == 0) {
        ret = vmr_cli_model_bad_input("no input file (see --help)");
        goto done;
    }
    if ((o->sub == SUB_TAU || o->sub == SUB_PSTAR) && o->files.n != 1) {
        ret = vmr_cli_model_bad_input("exactly one input file expected");
        goto done;
    }
    if (o->sub == SUB_CLASSIFY) { /* a table, no parameter file */
        if ((ret = load_flow(o, &o->files, &d)) == VMR_EXIT_OK)
            ret = cmd_classify(o, &d);
        goto done;
    }
    c->o = o;
    if ((ret = ctx_params(c)) != VMR_EXIT_OK)
        goto done;
    switch (o->sub) {
    case SUB_HB:
    case SUB_LIQUID:
    case SUB_FSTAR:
    case SUB_ALL:
        if ((ret = load_flow(o, &o->files, &d)) != VMR_EXIT_OK)
            break;
        ret = o->sub == SUB_HB       ? cmd_hb(c, &d)
              : o->sub == SUB_LIQUID ? cmd_liquid(c, &d)
              : o->sub == SUB_FSTAR  ? cmd_fstar(c, &d)
                                     : cmd_all(c, &d);
        break;
    case SUB_TAU:
        if ((ret = load_flow(o, &o->flowfiles, &fl)) == VMR_EXIT_OK)
            ret = cmd_tau(c, o->files.v[0], &fl);
        break;
    default: /* SUB_PSTAR */
        ret = cmd_pstar(c, o->files.v[0]);
        break;
    }
    if (ret == VMR_EXIT_OK)
        ret = ctx_write(c);
done:
    vmr_fit_data_free(&d);
    vmr_fit_data_free(&fl);
    free(o);
    free(c);
    return ret;
}
