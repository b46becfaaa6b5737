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

#include <getopt.h>
#include <ini.h>

#include "cli.h"
#include "cli_model.h"
#include "config.h"
#include "vmrheo/io.h"

int vmr_cli_model_bad_input(const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    vmr_cli_error("%s", msg);
    return VMR_EXIT_USAGE;
}


int vmr_cli_model_wants_help(int argc, char **argv)
{
    return argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
           strcmp(argv[1], "help") == 0;
}

static int model_number(const char *opt, const char *text, double *v)
{
    return vmr_cli_option_number(vmr_cli_command(), opt, text, -HUGE_VAL, HUGE_VAL, v)
               ? VMR_EXIT_USAGE
               : VMR_EXIT_OK;
}

static int model_count(const char *opt, const char *text, size_t min, size_t *v)
{
    long x;
    if (vmr_cli_option_integer(vmr_cli_command(), opt, text, (long)min, 10000000, &x))
        return VMR_EXIT_USAGE;
    *v = (size_t)x;
    return VMR_EXIT_OK;
}

static int model_list(const char *opt, const char *text, double *v, size_t max, size_t *n)
{
    *n = 0;
    char buf[4096];
    if (strlen(text) >= sizeof buf)
        return vmr_cli_model_bad_input("%s: list too long", opt);
    strcpy(buf, text);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= max)
            return vmr_cli_model_bad_input("%s: at most %zu values", opt, max);
        if (model_number(opt, tok, &v[*n]))
            return VMR_EXIT_USAGE;
        (*n)++;
    }
    if (*n == 0)
        return vmr_cli_model_bad_input("%s: empty list", opt);
    return VMR_EXIT_OK;
}

/* Store the value of option d. */
static int model_store(const vmr_cli_model_optdef *d, const char *v)
{
    switch (d->kind) {
    case VMR_CLI_MODEL_NUMBER: return model_number(d->name, v, d->val);
    case VMR_CLI_MODEL_COUNT: return model_count(d->name, v, d->arg, d->val);
    case VMR_CLI_MODEL_LIST: return model_list(d->name, v, d->val, d->arg, d->n);
    case VMR_CLI_MODEL_TEXT: *(const char **)d->val = v; return VMR_EXIT_OK;
    default: *(int *)d->val = 1; return VMR_EXIT_OK; /* FLAG */
    }
}

static int add_file(vmr_cli_model_files *list, const char *arg)
{
    if (!list)
        return vmr_cli_model_bad_input("unknown option or argument '%s' (see --help)", arg);
    if (list->n >= list->max)
        return vmr_cli_model_bad_input("at most %zu files", list->max);
    list->v[list->n++] = arg;
    return VMR_EXIT_OK;
}

/* Values of getopt_long for the options of a table: OPT_BASE + index. */
enum { OPT_BASE = 256 };

int vmr_cli_model_parse(int argc, char **argv, const vmr_cli_model_optdef *defs, size_t n,
                        vmr_cli_model_sources *src, vmr_cli_model_files *positional)
{
    struct option *lo = calloc(n + 3, sizeof *lo);
    if (!lo) {
        vmr_cli_error("out of memory");
        return VMR_EXIT_FAIL;
    }
    int help = -1;
    for (size_t k = 0; k < n; k++) {
        int novalue = defs[k].kind == VMR_CLI_MODEL_FLAG || defs[k].kind == VMR_CLI_MODEL_FILES;
        lo[k] = (struct option){defs[k].name + 2, novalue ? no_argument : required_argument, NULL,
                                OPT_BASE + (int)k};
        if (strcmp(defs[k].name, "--help") == 0)
            help = (int)k;
    }
    const int o_params = OPT_BASE + (int)n, o_set = OPT_BASE + (int)n + 1;
    lo[n] = (struct option){"params", required_argument, NULL, o_params};
    lo[n + 1] = (struct option){"set", required_argument, NULL, o_set};
    /* "-": the other arguments come back in order (as 1), so that a FILES
     * option takes those that follow it; ":": a missing value is reported as ':'. */
    const char *shortopts = help >= 0 ? "-:h" : "-:";
    vmr_cli_model_files *files = positional;
    int ret = VMR_EXIT_OK, ch;
    optind = 0; /* glibc: start afresh (another command may have parsed before) */
    opterr = 0;
    while (ret == VMR_EXIT_OK && (ch = getopt_long(argc, argv, shortopts, lo, NULL)) != -1) {
        if (ch == 1) {
            ret = add_file(files, optarg);
            continue;
        }
        files = positional; /* a FILES list ends at the next option */
        if (ch == 'h') {
            *(int *)defs[help].val = 1;
        } else if (ch == '?') {
            ret = vmr_cli_model_bad_input("unknown option '%s' (see --help)", argv[optind - 1]);
        } else if (ch == ':') {
            const char *name = argv[optind - 1];
            if (optopt >= OPT_BASE && optopt < OPT_BASE + (int)n)
                name = defs[optopt - OPT_BASE].name;
            else if (optopt == o_params)
                name = "--params";
            else if (optopt == o_set)
                name = "--set";
            ret = vmr_cli_model_bad_input("option %s needs a value", name);
        } else if (ch == o_params) {
            if (src->nparams >= VMR_CLI_MODEL_MAX_PARAMS)
                ret = vmr_cli_model_bad_input("at most %d --params files", VMR_CLI_MODEL_MAX_PARAMS);
            else
                src->params[src->nparams++] = optarg;
        } else if (ch == o_set) {
            if (src->nsets >= VMR_CLI_MODEL_MAX_SETS)
                ret = vmr_cli_model_bad_input("at most %d --set options", VMR_CLI_MODEL_MAX_SETS);
            else
                src->sets[src->nsets++] = optarg;
        } else {
            const vmr_cli_model_optdef *d = &defs[ch - OPT_BASE];
            if (d->kind == VMR_CLI_MODEL_FILES)
                files = d->val;
            else
                ret = model_store(d, optarg);
        }
    }
    /* after "--", every argument is a file */
    for (int i = optind; ret == VMR_EXIT_OK && i < argc; i++)
        ret = add_file(files, argv[i]);
    free(lo);
    return ret;
}

int vmr_cli_model_load(const vmr_cli_model_sources *src, vmr_model_params *p)
{
    int rc;
    vmr_model_params_default(p);
    for (size_t k = 0; k < src->nparams; k++)
        if ((rc = vmr_cli_model_read_params(src->params[k], p)) != VMR_EXIT_OK)
            return rc;
    for (size_t k = 0; k < src->nsets; k++)
        if ((rc = vmr_cli_model_apply_set(src->sets[k], p)) != VMR_EXIT_OK)
            return rc;
    if (vmr_model_params_check(p) != VMR_OK)
        return vmr_cli_model_bad_input("%s", vmr_error_detail());
    return VMR_EXIT_OK;
}

int vmr_cli_model_exit(int status)
{
    switch (status) {
    case VMR_OK: return VMR_EXIT_OK;
    case VMR_ERR_INVALID:
    case VMR_ERR_NOTFOUND:
    case VMR_ERR_FORMAT: return VMR_EXIT_USAGE;
    default: return VMR_EXIT_FAIL;
    }
}

int vmr_cli_model_report(const char *what, int status)
{
    const char *d = vmr_error_detail();
    if (!d || !*d)
        d = vmr_strerror(status);
    /* the library's details usually start with the same name */
    size_t wl = strlen(what);
    if (strncmp(d, what, wl) == 0 && d[wl] == ':')
        vmr_cli_error("%s", d);
    else
        vmr_cli_error("%s: %s", what, d);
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

static int ini_result(const char *where, int r, ini_ctx *c)
{
    if (r == 0)
        return VMR_EXIT_OK;
    if (r == -1)
        vmr_cli_error("%s: cannot open: %s", where, strerror(errno));
    else if (r == -2)
        vmr_cli_error("%s: out of memory", where);
    else if (c->msg[0] && c->fail_line == r) /* else the first error was a syntax error */
        vmr_cli_error("%s:%d: %s", where, r, c->msg);
    else
        vmr_cli_error("%s:%d: syntax error", where, r);
    return VMR_EXIT_USAGE;
}

int vmr_cli_model_read_params(const char *path, vmr_model_params *p)
{
    char *text = NULL, err[1024];
    int rr = vmr_cli_ini_read(path, &text, err, sizeof err);
    if (rr != 0) {
        vmr_cli_error("%s", err);
        return rr == -2 ? VMR_EXIT_FAIL : VMR_EXIT_USAGE;
    }
    ini_ctx c = {.p = p, .file = path};
    int r = model_parse(&c, text);
    free(text);
    return ini_result(path, r, &c);
}

int vmr_cli_model_apply_set(const char *assignment, vmr_model_params *p)
{
    if (strncmp(assignment, "model.", 6) != 0 || !strchr(assignment, '='))
        return vmr_cli_model_bad_input("--set expects model.KEY=VALUE (got '%s')", assignment);
    /* Through inih as a one-line [model] file, so --set and files parse alike. */
    size_t n = strlen(assignment);
    char *buf = malloc(n + 16);
    if (!buf) {
        vmr_cli_error("out of memory");
        return VMR_EXIT_FAIL;
    }
    snprintf(buf, n + 16, "[model]\n%s\n", assignment + 6);
    ini_ctx c = {.p = p, .file = "--set"};
    int r = model_parse(&c, buf);
    free(buf);
    if (r != 0)
        return vmr_cli_model_bad_input("--set %s: %s", assignment,
                                   c.msg[0] ? c.msg : "syntax error");
    return VMR_EXIT_OK;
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

int vmr_cli_model_plot(const char *base, const char *suffix, const vmr_plot_spec *sp,
                      const vmr_plot_series *ser, size_t n)
{
    char path[4200];
    snprintf(path, sizeof path, "%s%s", base, suffix);
    int rc = vmr_plot_xy(sp, ser, n, path);
    return rc ? vmr_cli_model_report("plot", rc) : VMR_EXIT_OK;
}
