/* Files of the model: parameter files (INI), CSV results, and the CSV
 * tables the fits read by column name. Every file is written atomically. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

/* Every file goes through vmr_write_file_atomic (src/io.c): a crash leaves
 * either the old file or the new one, never a torn mix. */
int vmr_model_write_file(const char *path, const char *data, size_t len)
{
    if (len > 0 && !data)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_write_file: NULL data");
    if (!path || !*path)
        return vmr_fail(VMR_ERR_INVALID, "empty output path");
    return vmr_write_file_atomic(path, data, len);
}

/* Growing text buffer; after an allocation failure every append is a no-op
 * and the failure is reported once at the end. */
typedef struct sbuf {
    char *s;
    size_t len, cap;
    int oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) VMR_PRINTF(2, 3);

static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int need = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (need < 0) {
            b->oom = 1;
            return;
        }
        if (b->s && b->len + (size_t)need < b->cap) {
            b->len += (size_t)need;
            return;
        }
        size_t ncap = b->cap ? b->cap : 4096;
        while (ncap <= b->len + (size_t)need)
            ncap *= 2;
        char *ns = realloc(b->s, ncap);
        if (!ns) {
            b->oom = 1;
            return;
        }
        b->s = ns;
        b->cap = ncap;
    }
}

/* One CSV field: a comma unless it starts a line, then the number as %.12g,
 * with one spelling for NaN and the infinities. */
static void sb_field(sbuf *b, double v)
{
    if (b->len > 0 && b->s[b->len - 1] != '\n')
        sb_printf(b, ",");
    if (isnan(v))
        sb_printf(b, "nan");
    else if (isinf(v))
        sb_printf(b, v > 0 ? "inf" : "-inf");
    else
        sb_printf(b, "%.12g", v);
}

static void sb_fields(sbuf *b, const double *v, size_t n)
{
    for (size_t k = 0; k < n; k++)
        sb_field(b, v[k]);
}

static int sb_commit(sbuf *b, const char *path)
{
    int rc;
    if (b->oom)
        rc = vmr_fail(VMR_ERR_NOMEM, "%s: out of memory while formatting", path);
    else
        rc = vmr_model_write_file(path, b->s ? b->s : "", b->len);
    free(b->s);
    b->s = NULL;
    return rc;
}

/* ------------------------------------------------------------------ */
/* Parameter files                                                     */
/* ------------------------------------------------------------------ */

int vmr_model_params_write_ex(const vmr_model_params *p, const vmr_model_params *err,
                              const char *extra, const char *path)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    sbuf b = {0};
    sb_printf(&b, "# vmrheo constitutive-model parameters (docs/model.md)\n[model]\n");
    char val[64];
    for (size_t i = 0; vmr_model_param_key(i); i++) {
        const char *k = vmr_model_param_key(i);
        vmr_model_params_get(p, k, val, sizeof val);
        sb_printf(&b, "%s = %s\n", k, val);
    }
    if (err || (extra && *extra)) {
        sb_printf(&b, "\n[fit]\n");
        if (err) {
            for (size_t i = 0; vmr_model_param_key(i); i++) {
                const char *k = vmr_model_param_key(i);
                if (strcmp(k, "f_form") == 0)
                    continue;
                vmr_model_params_get(err, k, val, sizeof val);
                if (strcmp(val, "none") != 0)
                    sb_printf(&b, "%s_err = %s\n", k, val);
            }
        }
        if (extra && *extra)
            sb_printf(&b, "%s%s", extra, extra[strlen(extra) - 1] == '\n' ? "" : "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_params_write(const vmr_model_params *p, const char *path)
{
    return vmr_model_params_write_ex(p, NULL, NULL, path);
}

/* ------------------------------------------------------------------ */
/* CSV results                                                         */
/* ------------------------------------------------------------------ */

int vmr_model_flowcurve_write_csv(const char *path, double p0, double T,
                                  const vmr_model_point *pts, size_t n)
{
    if (n > 0 && !pts)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_write_csv: NULL points");
    sbuf b = {0};
    sb_printf(&b, "sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T\n");
    for (size_t i = 0; i < n; i++) {
        const vmr_model_point *q = &pts[i];
        double v[7] = {q->sigma, q->gdot, q->eta, q->f, q->dlog, p0, T};
        sb_fields(&b, v, 7);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_ratecurve_write_csv(const char *path, double p0, double T,
                                  const vmr_model_ratecurve *rc)
{
    if (!rc)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_ratecurve_write_csv: NULL curve");
    sbuf b = {0};
    sb_printf(&b, "gdot,sigma_up,sigma_down,n_sol");
    for (size_t k = 0; k < rc->max_sol; k++)
        sb_printf(&b, ",sigma_%zu,stable_%zu", k + 1, k + 1);
    sb_printf(&b, ",p0,T\n");
    for (size_t i = 0; i < rc->n; i++) {
        double v[3] = {rc->gdot[i], rc->sigma_up[i], rc->sigma_down[i]};
        sb_fields(&b, v, 3);
        sb_printf(&b, ",%zu", rc->nsol[i]);
        for (size_t k = 0; k < rc->max_sol; k++) {
            sb_field(&b, rc->sigma[i * rc->max_sol + k]);
            sb_printf(&b, ",%d", k < rc->nsol[i] ? rc->stable[i * rc->max_sol + k] : 0);
        }
        sb_field(&b, p0);
        sb_field(&b, T);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_dst_write_csv(const char *path, const vmr_model_dst *d, size_t n)
{
    if (n > 0 && !d)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_dst_write_csv: NULL data");
    sbuf b = {0};
    sb_printf(&b, "p0,T,dst,sigma_lo,sigma_hi,gdot_lo,gdot_hi,sigma_up_to,sigma_down_to,"
                  "delta_sigma,delta_sigma_down\n");
    for (size_t i = 0; i < n; i++) {
        const vmr_model_dst *q = &d[i];
        sb_field(&b, q->p0);
        sb_field(&b, q->T);
        sb_printf(&b, ",%d", q->dst);
        double v[8] = {q->sigma_lo,    q->sigma_hi,      q->gdot_lo,     q->gdot_hi,
                       q->sigma_up_to, q->sigma_down_to, q->delta_sigma, q->delta_sigma_down};
        sb_fields(&b, v, 8);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_phase_write_csv(const char *path, const vmr_model_phase *ph)
{
    if (!ph)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_write_csv: NULL diagram");
    sbuf b = {0};
    sb_printf(&b, "T,p0,G_max,class\n");
    for (size_t i = 0; i < ph->nT; i++) {
        for (size_t j = 0; j < ph->np0; j++) {
            size_t k = i * ph->np0 + j;
            double v[3] = {ph->T[i], ph->p0[j], ph->G_max[k]};
            sb_fields(&b, v, 3);
            sb_printf(&b, ",%s\n", vmr_model_class_name(ph->cls[k]));
        }
    }
    return sb_commit(&b, path);
}

int vmr_model_phase_write_boundaries_csv(const char *path, const vmr_model_phase *ph)
{
    if (!ph)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_write_boundaries_csv: NULL diagram");
    sbuf b = {0};
    sb_printf(&b, "T,p0_dst_cst,p0_cst_newtonian,Tc\n");
    for (size_t i = 0; i < ph->nT; i++) {
        double v[4] = {ph->T[i], ph->p0_dst[i], ph->p0_cst[i], ph->Tc};
        sb_fields(&b, v, 4);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

/* ------------------------------------------------------------------ */
/* CSV tables read by column name                                      */
/* ------------------------------------------------------------------ */

struct vmr_fit_table {
    char *path;
    size_t ncol, nrow;
    char **names;   /* [ncol] */
    char **cells;   /* [nrow * ncol] */
    size_t *lines;  /* [nrow] line numbers in the file */
    char *store;    /* all text, split in place */
};

void vmr_fit_table_free(vmr_fit_table **t)
{
    if (!t || !*t)
        return;
    vmr_fit_table *x = *t;
    free(x->path);
    free(x->names);
    free(x->cells);
    free(x->lines);
    free(x->store);
    free(x);
    *t = NULL;
}

static char *trim_ws(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

/* A field: surrounding blanks and one pair of double quotes removed. */
static char *trim(char *s)
{
    s = trim_ws(s);
    size_t n = strlen(s);
    if (n >= 2 && s[0] == '"' && s[n - 1] == '"') {
        s[n - 1] = '\0';
        s++;
    }
    return s;
}

/* Split line in place at commas; returns the field count (up to max). */
static size_t split_fields(char *line, char **out, size_t max)
{
    size_t k = 0;
    char *s = line;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma)
            *comma = '\0';
        if (k < max)
            out[k] = trim(s);
        k++;
        if (!comma)
            break;
        s = comma + 1;
    }
    return k;
}

int vmr_fit_table_read(const char *path, vmr_fit_table **out)
{
    if (!path || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_fit_table_read: NULL argument");
    *out = NULL;
    unsigned char *data = NULL;
    size_t len = 0;
    int rc = vmr_read_file(path, &data, &len);
    if (rc)
        return rc;
    /* One more byte for the terminator: the text is split in place. */
    unsigned char *nd = realloc(data, len + 1);
    if (!nd) {
        free(data);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    }
    data = nd;
    data[len] = '\0';
    if (memchr(data, '\0', len)) {
        free(data);
        return vmr_fail(VMR_ERR_FORMAT, "%s: not a text file", path);
    }
    vmr_fit_table *t = calloc(1, sizeof *t);
    if (!t) {
        free(data);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    }
    t->store = (char *)data;
    t->path = strdup(path);
    /* Count lines and commas for the allocation of cells. */
    size_t nlines = 1, ncommas = 0;
    for (size_t i = 0; i < len; i++) {
        if (data[i] == '\n')
            nlines++;
        ncommas += data[i] == ',';
    }
    size_t lineno = 0, cap_rows = nlines;
    char *s = t->store;
    while (s && rc == VMR_OK) {
        char *nl = strchr(s, '\n');
        if (nl)
            *nl = '\0';
        lineno++;
        char *line = s;
        s = nl ? nl + 1 : NULL;
        char *tl = trim_ws(line);
        if (*tl == '\0' || *tl == '#')
            continue;
        if (!t->names) {
            size_t nc = 1;
            for (const char *c = tl; *c; c++)
                nc += *c == ',';
            t->ncol = nc;
            /* a row holds nc - 1 commas: lines x columns would be quadratic
             * in the file size (a 40 KB file of commas and newlines asked
             * for 3 GB) */
            if (nc > 1 && (ncommas - (nc - 1)) / (nc - 1) < cap_rows)
                cap_rows = (ncommas - (nc - 1)) / (nc - 1);
            t->names = calloc(nc, sizeof *t->names);
            t->cells = calloc(cap_rows ? cap_rows * nc : 1, sizeof *t->cells);
            t->lines = calloc(cap_rows ? cap_rows : 1, sizeof *t->lines);
            if (!t->names || !t->cells || !t->lines || !t->path) {
                rc = vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
                break;
            }
            split_fields(tl, t->names, nc);
            for (size_t a = 0; a < nc && rc == VMR_OK; a++) {
                if (!t->names[a][0])
                    rc = vmr_fail(VMR_ERR_FORMAT, "%s:%zu: column %zu of the header is empty",
                                  path, lineno, a + 1);
                for (size_t b2 = 0; b2 < a && rc == VMR_OK; b2++)
                    if (strcmp(t->names[a], t->names[b2]) == 0)
                        rc = vmr_fail(VMR_ERR_FORMAT, "%s:%zu: column '%s' appears twice", path,
                                      lineno, t->names[a]);
            }
            continue;
        }
        size_t k = 1;
        for (const char *c = tl; *c; c++)
            k += *c == ',';
        /* a row of ncol fields always fits in cap_rows (see above) */
        if (k != t->ncol || t->nrow >= cap_rows) {
            rc = vmr_fail(VMR_ERR_FORMAT, "%s:%zu: expected %zu columns as in the header, got %zu",
                          path, lineno, t->ncol, k);
            break;
        }
        split_fields(tl, t->cells + t->nrow * t->ncol, t->ncol);
        t->lines[t->nrow++] = lineno;
    }
    if (rc == VMR_OK && !t->names)
        rc = vmr_fail(VMR_ERR_FORMAT, "%s: no header line", path);
    if (rc) {
        vmr_fit_table_free(&t);
        return rc;
    }
    *out = t;
    return VMR_OK;
}

size_t vmr_fit_table_rows(const vmr_fit_table *t)
{
    return t ? t->nrow : 0;
}

int vmr_fit_table_column(const vmr_fit_table *t, const char *name)
{
    if (!t || !name)
        return -1;
    for (size_t i = 0; i < t->ncol; i++)
        if (strcmp(t->names[i], name) == 0)
            return (int)i;
    return -1;
}

const char *vmr_fit_table_text(const vmr_fit_table *t, size_t row, int col)
{
    if (!t || row >= t->nrow || col < 0 || (size_t)col >= t->ncol)
        return NULL;
    return t->cells[row * t->ncol + (size_t)col];
}

size_t vmr_fit_table_line(const vmr_fit_table *t, size_t row)
{
    if (!t || row >= t->nrow)
        return 0;
    return t->lines[row];
}

const char *vmr_fit_table_path(const vmr_fit_table *t)
{
    return t ? t->path : NULL;
}

int vmr_fit_table_number(const vmr_fit_table *t, size_t row, int col, int allow_missing,
                         double *v)
{
    const char *s = vmr_fit_table_text(t, row, col);
    if (!s)
        return vmr_fail(VMR_ERR_INVALID, "%s: no cell at row %zu, column %d",
                        t ? t->path : "table", row, col);
    const char *name = t->names[col];
    if (allow_missing && (*s == '\0' || strcasecmp(s, "nan") == 0 || strcasecmp(s, "-nan") == 0)) {
        *v = NAN;
        return VMR_OK;
    }
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end != '\0')
        return vmr_fail(VMR_ERR_FORMAT, "%s:%zu: column '%s': '%s' is not a number", t->path,
                        t->lines[row], name, s);
    if (!isfinite(x) && errno == ERANGE)
        return vmr_fail(VMR_ERR_FORMAT, "%s:%zu: column '%s': %s is out of range (beyond the largest double)",
                        t->path, t->lines[row], name, s);
    if (!isfinite(x))
        return vmr_fail(VMR_ERR_FORMAT, "%s:%zu: column '%s': '%s' is not finite", t->path,
                        t->lines[row], name, s);
    *v = x;
    return VMR_OK;
}
