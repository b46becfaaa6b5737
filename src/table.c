/* The CSV table reader of vmrheo/table.h: the whole file is read once, split
 * in place into cells, and addressed by column name. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/table.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

/* ------------------------------------------------------------------ */
/* CSV tables read by column name                                      */
/* ------------------------------------------------------------------ */

struct vmr_table {
    char *path;
    size_t ncol, nrow;
    char **names;   /* [ncol] */
    char **cells;   /* [nrow * ncol] */
    size_t *lines;  /* [nrow] line numbers in the file */
    char *store;    /* all text, split in place */
};

void vmr_table_free(vmr_table **t)
{
    if (!t || !*t)
        return;
    vmr_table *x = *t;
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

int vmr_table_read(const char *path, vmr_table **out)
{
    if (!path || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_table_read: NULL argument");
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
    vmr_table *t = calloc(1, sizeof *t);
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
        vmr_table_free(&t);
        return rc;
    }
    *out = t;
    return VMR_OK;
}

size_t vmr_table_rows(const vmr_table *t)
{
    return t ? t->nrow : 0;
}

int vmr_table_column(const vmr_table *t, const char *name)
{
    if (!t || !name)
        return -1;
    for (size_t i = 0; i < t->ncol; i++)
        if (strcmp(t->names[i], name) == 0)
            return (int)i;
    return -1;
}

const char *vmr_table_text(const vmr_table *t, size_t row, int col)
{
    if (!t || row >= t->nrow || col < 0 || (size_t)col >= t->ncol)
        return NULL;
    return t->cells[row * t->ncol + (size_t)col];
}

size_t vmr_table_line(const vmr_table *t, size_t row)
{
    if (!t || row >= t->nrow)
        return 0;
    return t->lines[row];
}

const char *vmr_table_path(const vmr_table *t)
{
    return t ? t->path : NULL;
}

int vmr_table_number(const vmr_table *t, size_t row, int col, int allow_missing,
                         double *v)
{
    const char *s = vmr_table_text(t, row, col);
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
