/* Helpers shared by `vmrheo model` (cmd_model.c) and `vmrheo fit` (cmd_fit.c):
 * option parsing, parameter sources, messages and plots. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <ini.h>

#include "cli_model.h"
#include "config.h"
#include "vmrheo/io.h"

int vmr_cli_model_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "vmrheo %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

int vmr_cli_model_wants_help(int argc, char **argv)
{
    return argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
           strcmp(argv[1], "help") == 0;
}

int vmr_cli_model_option(const char *cmd, int argc, char **argv, int *i, const char *name,
                         const char **val)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return 0;
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n] != '\0')
        return 0;
    if (*i + 1 >= argc) {
        fprintf(stderr, "vmrheo %s: option %s needs a value\n", cmd, name);
        return -1;
    }
    *i += 1;
    *val = argv[*i];
    return 1;
}

int vmr_cli_model_number(const char *cmd, const char *opt, const char *text, double *v)
{
    return vmr_cli_option_number(cmd, opt, text, -HUGE_VAL, HUGE_VAL, v);
}

int vmr_cli_model_count(const char *cmd, const char *opt, const char *text, size_t min,
                        size_t *v)
{
    long x;
    if (vmr_cli_option_integer(cmd, opt, text, (long)min, 10000000, &x))
        return 2;
    *v = (size_t)x;
    return 0;
}

int vmr_cli_model_list(const char *cmd, const char *opt, const char *text, double *v,
                       size_t max, size_t *n)
{
    *n = 0;
    char buf[4096];
    if (strlen(text) >= sizeof buf)
        return vmr_cli_model_usage(cmd, "%s: list too long", opt);
    strcpy(buf, text);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= max)
            return vmr_cli_model_usage(cmd, "%s: at most %zu values", opt, max);
        if (vmr_cli_model_number(cmd, opt, tok, &v[*n]))
            return 2;
        (*n)++;
    }
    if (*n == 0)
        return vmr_cli_model_usage(cmd, "%s: empty list", opt);
    return 0;
}

int vmr_cli_model_options(const char *cmd, int argc, char **argv, int *i,
                          const vmr_cli_model_optdef *defs, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        const vmr_cli_model_optdef *d = &defs[k];
        if (d->kind == VMR_CLI_MODEL_FLAG) {
            if (strcmp(argv[*i], d->name) != 0)
                continue;
            *(int *)d->val = 1;
            return 1;
        }
        const char *v;
        int r = vmr_cli_model_option(cmd, argc, argv, i, d->name, &v);
        if (r < 0)
            return -1;
        if (r == 0)
            continue;
        switch (d->kind) {
        case VMR_CLI_MODEL_NUMBER:
            r = vmr_cli_model_number(cmd, d->name, v, d->val);
            break;
        case VMR_CLI_MODEL_COUNT:
            r = vmr_cli_model_count(cmd, d->name, v, d->arg, d->val);
            break;
        case VMR_CLI_MODEL_LIST:
            r = vmr_cli_model_list(cmd, d->name, v, d->val, d->arg, d->n);
            break;
        default: /* VMR_CLI_MODEL_TEXT */
            *(const char **)d->val = v;
            r = 0;
            break;
        }
        return r ? -1 : 1;
    }
    return 0;
}

int vmr_cli_model_source_option(const char *cmd, int argc, char **argv, int *i,
                                vmr_cli_model_sources *src)
{
    const char *v;
    int r;
    if ((r = vmr_cli_model_option(cmd, argc, argv, i, "--params", &v)) != 0) {
        if (r < 0)
            return -1;
        if (src->nparams >= VMR_CLI_MODEL_MAX_PARAMS) {
            fprintf(stderr, "vmrheo %s: at most %d --params files\n", cmd,
                    VMR_CLI_MODEL_MAX_PARAMS);
            return -1;
        }
        src->params[src->nparams++] = v;
        return 1;
    }
    if ((r = vmr_cli_model_option(cmd, argc, argv, i, "--set", &v)) != 0) {
        if (r < 0)
            return -1;
        if (src->nsets >= VMR_CLI_MODEL_MAX_SETS) {
            fprintf(stderr, "vmrheo %s: at most %d --set options\n", cmd, VMR_CLI_MODEL_MAX_SETS);
            return -1;
        }
        src->sets[src->nsets++] = v;
        return 1;
    }
    return 0;
}

int vmr_cli_model_load(const char *cmd, const vmr_cli_model_sources *src, vmr_model_params *p)
{
    vmr_model_params_default(p);
    for (size_t k = 0; k < src->nparams; k++)
        if (vmr_cli_model_read_params(cmd, src->params[k], p))
            return 2;
    for (size_t k = 0; k < src->nsets; k++)
        if (vmr_cli_model_apply_set(cmd, src->sets[k], p))
            return 2;
    if (vmr_model_params_check(p) != VMR_OK)
        return vmr_cli_model_usage(cmd, "%s", vmr_error_detail());
    return 0;
}

int vmr_cli_model_exit(int status)
{
    switch (status) {
    case VMR_OK: return 0;
    case VMR_ERR_INVALID:
    case VMR_ERR_NOTFOUND:
    case VMR_ERR_FORMAT: return 2;
    default: return 1;
    }
}

int vmr_cli_model_report(const char *cmd, const char *what, int status)
{
    const char *d = vmr_error_detail();
    if (!d || !*d)
        d = vmr_strerror(status);
    /* the library's details usually start with the same name */
    size_t wl = strlen(what);
    if (strncmp(d, what, wl) == 0 && d[wl] == ':')
        fprintf(stderr, "vmrheo %s: %s\n", cmd, d);
    else
        fprintf(stderr, "vmrheo %s: %s: %s\n", cmd, what, d);
    return vmr_cli_model_exit(status);
}

void vmr_cli_model_plot_base(const char *csv, char *base, size_t len)
{
    snprintf(base, len, "%s", csv);
    size_t n = strlen(base);
    if (n > 4 && strcasecmp(base + n - 4, ".csv") == 0)
        base[n - 4] = '\0';
}

typedef struct ini_ctx {
    vmr_model_params *p;
    const char *file;
    char msg[1024];
    const char *text; /* rest of the text (stream reader) */
    int lineno, indented;
    int fail_line; /* line of msg */
    vmr_cli_ini_seen seen;
} ini_ctx;

static int model_ini_handler(void *user, const char *section, const char *name, const char *value)
{
    ini_ctx *c = user;
    /* a key set twice, or an indented line that inih takes as the
     * continuation of the previous key (replacing its value), is refused in
     * every section (config.c, vmr_cli_ini_check_key) */
    if (c->msg[0])
        return 0; /* keep the first message */
    c->fail_line = c->lineno;
    if (vmr_cli_ini_check_key(&c->seen, section, name, c->lineno, c->indented, c->msg, sizeof c->msg) != 0)
        return 0;
    if (strcmp(section, "model") != 0)
        return 1; /* other sections ([fit], simulator sections) are not ours */
    int rc = vmr_model_params_set(c->p, name, value);
    if (rc) {
        snprintf(c->msg, sizeof c->msg, "%s", vmr_error_detail());
        return 0;
    }
    return 1;
}

/* ini_reader over c->text that counts lines (inih tells the handler neither
 * the line nor whether it was indented). */
static char *model_read_line(char *out, int num, void *stream)
{
    ini_ctx *c = stream;
    if (!*c->text)
        return NULL;
    const char *eol = strchr(c->text, '\n');
    size_t len = eol ? (size_t)(eol - c->text) + 1 : strlen(c->text);
    size_t take = len < (size_t)num - 1 ? len : (size_t)num - 1;
    memcpy(out, c->text, take);
    out[take] = '\0';
    c->indented = take > 0 && (out[0] == ' ' || out[0] == '\t');
    c->text += take;
    if (take == len)
        c->lineno++;
    return out;
}

static int model_parse(ini_ctx *c, const char *text)
{
    c->text = text;
    int r = ini_parse_stream(model_read_line, c, model_ini_handler, c);
    vmr_cli_ini_seen_free(&c->seen);
    return r;
}

static int ini_result(const char *cmd, const char *where, int r, ini_ctx *c)
{
    if (r == 0)
        return 0;
    if (r == -1)
        fprintf(stderr, "vmrheo %s: %s: cannot open: %s\n", cmd, where, strerror(errno));
    else if (r == -2)
        fprintf(stderr, "vmrheo %s: %s: out of memory\n", cmd, where);
    else if (c->msg[0] && c->fail_line == r) /* else the first error was a syntax error */
        fprintf(stderr, "vmrheo %s: %s:%d: %s\n", cmd, where, r, c->msg);
    else
        fprintf(stderr, "vmrheo %s: %s:%d: syntax error\n", cmd, where, r);
    return 2;
}

int vmr_cli_model_read_params(const char *cmd, const char *path, vmr_model_params *p)
{
    char *text = NULL, err[1024];
    int rr = vmr_cli_ini_read(path, &text, err, sizeof err);
    if (rr != 0) {
        fprintf(stderr, "vmrheo %s: %s\n", cmd, err);
        return rr == -2 ? 1 : 2;
    }
    ini_ctx c = {.p = p, .file = path};
    int r = model_parse(&c, text);
    free(text);
    return ini_result(cmd, path, r, &c);
}

int vmr_cli_model_apply_set(const char *cmd, const char *assignment, vmr_model_params *p)
{
    if (strncmp(assignment, "model.", 6) != 0 || !strchr(assignment, '='))
        return vmr_cli_model_usage(cmd, "--set expects model.KEY=VALUE (got '%s')", assignment);
    /* Through inih as a one-line [model] file, so --set and files parse alike. */
    size_t n = strlen(assignment);
    char *buf = malloc(n + 16);
    if (!buf)
        return 1;
    snprintf(buf, n + 16, "[model]\n%s\n", assignment + 6);
    ini_ctx c = {.p = p, .file = "--set"};
    int r = model_parse(&c, buf);
    free(buf);
    if (r != 0)
        return vmr_cli_model_usage(cmd, "--set %s: %s", assignment,
                                   c.msg[0] ? c.msg : "syntax error");
    return 0;
}

void vmr_cli_model_curve_label(char *buf, size_t len, double p0, double T)
{
    snprintf(buf, len, "p\xe2\x82\x80 = %g, T = %g", p0, T);
}

void vmr_cli_model_spec(vmr_plot_spec *sp, int xlog, int ylog, const char *xlabel,
                        const char *ylabel, const char *title, int legend)
{
    vmr_plot_spec_default(sp);
    sp->xlog = xlog;
    sp->ylog = ylog;
    sp->xlabel = xlabel;
    sp->ylabel = ylabel;
    sp->title = title;
    sp->legend = legend;
}

void vmr_cli_model_flow_spec(vmr_plot_spec *sp, const char *title)
{
    vmr_cli_model_spec(sp, 1, 1, "shear rate \xce\xb3\xcc\x87", "shear stress \xcf\x83", title,
                       VMR_PLOT_LEGEND_TOP_LEFT);
}

int vmr_cli_model_plot(const char *cmd, const char *base, const char *suffix,
                       const vmr_plot_spec *sp, const vmr_plot_series *ser, size_t n)
{
    char path[4200];
    snprintf(path, sizeof path, "%s%s", base, suffix);
    int rc = vmr_plot_xy(sp, ser, n, path);
    return rc ? vmr_cli_model_report(cmd, "plot", rc) : 0;
}
