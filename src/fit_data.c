/* The input of the fit pipelines (vmrheo/fit.h): rows of measured flow
 * curves, read from CSV tables, and their grouping into curves of one
 * (p0, T) sorted along the curve. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

int vmr_fit_data_add(vmr_fit_data *d, const vmr_fit_row *r)
{
    if (!d || !r)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_data_add: NULL argument");
    if (d->n == d->cap) {
        size_t nc = d->cap ? 2 * d->cap : 256;
        vmr_fit_row *nr = realloc(d->row, nc * sizeof *nr);
        if (!nr)
            return vmr_fail(VMR_ERR_NOMEM, "flow-curve rows: out of memory");
        d->row = nr;
        d->cap = nc;
    }
    d->row[d->n++] = *r;
    return VMR_OK;
}

void vmr_fit_data_free(vmr_fit_data *d)
{
    if (!d)
        return;
    free(d->row);
    d->row = NULL;
    d->n = d->cap = 0;
}

/* A cell of an optional column (col < 0: NaN). */
static int cell(const vmr_table *t, size_t row, int col, int missing_ok, double *v)
{
    if (col < 0) {
        *v = NAN;
        return VMR_OK;
    }
    return vmr_table_number(t, row, col, missing_ok, v);
}

/* p0 or T of a row: its column, else the value given for the whole table. */
static int row_param(const vmr_table *t, size_t row, int col, double given, const char *name,
                     double *v)
{
    if (col >= 0)
        return cell(t, row, col, 0, v);
    if (isnan(given))
        return vmr_fail(VMR_ERR_NOTFOUND, "%s: no column '%s' and no value given for it",
                        vmr_table_path(t), name);
    *v = given;
    return VMR_OK;
}

int vmr_fit_data_add_table(vmr_fit_data *d, const vmr_table *t, double p0, double T)
{
    if (!d || !t)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_data_add_table: NULL argument");
    const char *path = vmr_table_path(t);
    int cs = vmr_table_column(t, "sigma"), cg = vmr_table_column(t, "gdot");
    if (cs < 0 || cg < 0)
        return vmr_fail(VMR_ERR_NOTFOUND, "%s: no column '%s' in the header", path,
                        cs < 0 ? "sigma" : "gdot");
    int cse = vmr_table_column(t, "sigma_err"), cge = vmr_table_column(t, "gdot_err");
    int cc = vmr_table_column(t, "control"), cst = vmr_table_column(t, "steady");
    int cp = vmr_table_column(t, "p0"), cT = vmr_table_column(t, "T");
    for (size_t i = 0; i < vmr_table_rows(t); i++) {
        vmr_fit_row r;
        memset(&r, 0, sizeof r);
        int rc;
        if ((rc = cell(t, i, cs, 0, &r.sigma)) || (rc = cell(t, i, cg, 0, &r.gdot)) ||
            (rc = cell(t, i, cse, 1, &r.sigma_err)) || (rc = cell(t, i, cge, 1, &r.gdot_err)) ||
            (rc = row_param(t, i, cp, p0, "p0", &r.p0)) ||
            (rc = row_param(t, i, cT, T, "T", &r.T)))
            return rc;
        r.control = VMR_FIT_ANY;
        if (cc >= 0) {
            const char *s = vmr_table_text(t, i, cc);
            if (strcasecmp(s, "rate") == 0)
                r.control = VMR_FIT_RATE;
            else if (strcasecmp(s, "stress") == 0)
                r.control = VMR_FIT_STRESS;
            else
                return vmr_fail(VMR_ERR_FORMAT,
                                "%s:%zu: column 'control': expected rate or stress, got '%s'",
                                path, vmr_table_line(t, i), s);
        }
        r.steady = 1;
        if (cst >= 0) {
            const char *s = vmr_table_text(t, i, cst);
            double v;
            if (strcasecmp(s, "true") == 0 || strcasecmp(s, "yes") == 0)
                v = 1;
            else if (strcasecmp(s, "false") == 0 || strcasecmp(s, "no") == 0)
                v = 0;
            else if ((rc = cell(t, i, cst, 0, &v)) != VMR_OK)
                return rc;
            r.steady = v != 0;
        }
        if (!(r.T >= 0))
            return vmr_fail(VMR_ERR_INVALID, "%s:%zu: column 'T': must be >= 0", path,
                            vmr_table_line(t, i));
        if ((rc = vmr_fit_data_add(d, &r)) != VMR_OK)
            return rc;
    }
    return VMR_OK;
}

int vmr_fit_data_read(vmr_fit_data *d, const char *path, double p0, double T)
{
    vmr_table *t = NULL;
    int rc = vmr_table_read(path, &t);
    if (rc == VMR_OK)
        rc = vmr_fit_data_add_table(d, t, p0, T);
    vmr_table_free(&t);
    return rc;
}

void vmr_fit_groups_free(vmr_fit_groups *g)
{
    if (!g)
        return;
    for (size_t k = 0; k < g->n; k++)
        free(g->g[k].idx);
    free(g->g);
    g->g = NULL;
    g->n = 0;
}

/* Sort key of a row; ties keep the file order (the index), as a stable sort would. */
typedef struct keyed {
    double key;
    size_t idx;
} keyed;

static int cmp_keyed(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    if (x->key != y->key)
        return (x->key > y->key) - (x->key < y->key);
    return (x->idx > y->idx) - (x->idx < y->idx);
}

static int cmp_group(const void *a, const void *b)
{
    const vmr_fit_group *x = a, *y = b;
    if (x->T != y->T)
        return (x->T > y->T) - (x->T < y->T);
    return (x->p0 > y->p0) - (x->p0 < y->p0);
}

int vmr_fit_group_rows(const vmr_fit_data *d, int control, int include_unsteady,
                       vmr_fit_groups *out)
{
    if (!d || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_group_rows: NULL argument");
    out->g = NULL;
    out->n = 0;
    vmr_fit_groups G = {0, NULL};
    for (size_t i = 0; i < d->n; i++) {
        const vmr_fit_row *r = &d->row[i];
        if (control != VMR_FIT_ANY && r->control != VMR_FIT_ANY && r->control != control)
            continue;
        if (!r->steady && !include_unsteady)
            continue;
        if (!(r->gdot > 0 && r->sigma > 0))
            continue;
        size_t k;
        for (k = 0; k < G.n; k++)
            if (G.g[k].p0 == r->p0 && G.g[k].T == r->T)
                break;
        if (k == G.n) {
            vmr_fit_group *ng = realloc(G.g, (G.n + 1) * sizeof *ng);
            if (!ng) {
                vmr_fit_groups_free(&G);
                return vmr_fail(VMR_ERR_NOMEM, "grouping the rows: out of memory");
            }
            G.g = ng;
            G.g[G.n].p0 = r->p0;
            G.g[G.n].T = r->T;
            G.g[G.n].n = 0;
            G.g[G.n].idx = malloc(d->n * sizeof(size_t));
            if (!G.g[G.n].idx) {
                vmr_fit_groups_free(&G);
                return vmr_fail(VMR_ERR_NOMEM, "grouping the rows: out of memory");
            }
            G.n++;
        }
        G.g[k].idx[G.g[k].n++] = i;
    }
    int by_sigma = control == VMR_FIT_STRESS;
    keyed *kb = G.n ? malloc(d->n * sizeof *kb) : NULL;
    if (G.n && !kb) {
        vmr_fit_groups_free(&G);
        return vmr_fail(VMR_ERR_NOMEM, "grouping the rows: out of memory");
    }
    for (size_t k = 0; k < G.n; k++) {
        vmr_fit_group *g = &G.g[k];
        for (size_t i = 0; i < g->n; i++) {
            const vmr_fit_row *r = &d->row[g->idx[i]];
            kb[i].key = by_sigma ? r->sigma : r->gdot;
            kb[i].idx = g->idx[i];
        }
        qsort(kb, g->n, sizeof *kb, cmp_keyed);
        for (size_t i = 0; i < g->n; i++)
            g->idx[i] = kb[i].idx;
    }
    free(kb);
    if (G.n > 1)
        qsort(G.g, G.n, sizeof *G.g, cmp_group);
    *out = G;
    return VMR_OK;
}

const double *vmr_fit_errors_or_null(const double *e, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (isfinite(e[i]) && e[i] > 0)
            return e;
    return NULL;
}

void vmr_fit_errors_clear(vmr_model_params *e)
{
    e->A = e->alpha = e->p0m = e->C = e->B = e->n = e->c = e->a = e->b = NAN;
    e->pstar = e->sigma_star = e->kappa = e->delta = e->beta = NAN;
    e->f_form = 0;
}
