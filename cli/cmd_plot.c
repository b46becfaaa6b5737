/* `vmrheo plot`: an x-y plot (PNG and SVG) of columns of CSV files.
 *
 * The other commands draw their own standard plots; this one draws what they
 * do not (a stress-strain curve from timeseries.csv, P(sigma_i) of several
 * points, tau against 1/gdot_c, ...) from any CSV file whose first line names
 * the columns, so that every figure of the paper can be made by vmrheo itself
 * (examples/paper/). Reading goes through vmr_table_read, drawing through
 * vmr_plot_xy, so the files are written atomically like every other output.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "options.h"
#include "vmrheo/table.h"
#include "vmrheo/plot.h"
#include "vmrheo/status.h"

#define PLOT_MAX_FILES 64
#define PLOT_MAX_Y 8
#define PLOT_MAX_WHERE 16

/* Report bad input (options, files, cells) and give its exit status. */
#define PLOT_BAD(...) (vmr_cli_error(__VA_ARGS__), VMR_EXIT_USAGE)

/* A column as asked for: NAME, or 1/NAME for its reciprocal. */
typedef struct plot_colspec {
    char name[128];
    int inverse;
} plot_colspec;

typedef struct plot_where {
    char col[128];
    const char *value;
} plot_where;

typedef struct plot_opts {
    const char *files[PLOT_MAX_FILES];
    size_t nfiles;
    const char *labels[PLOT_MAX_FILES];
    size_t nlabels;
    int styles[PLOT_MAX_FILES];
    size_t nstyles;
    plot_colspec x, y[PLOT_MAX_Y], yerr[PLOT_MAX_Y], xerr;
    size_t ny, nyerr;
    int have_x, have_xerr;
    const char *group;
    plot_where where[PLOT_MAX_WHERE];
    size_t nwhere;
    int average, sort;
    vmr_plot_spec spec;
    const char *out;
    int help;
} plot_opts;

/* One series being built. */
typedef struct plot_build {
    double *x, *y, *e, *xe;
    size_t n, cap;
    char label[256];
    int color, symbol, style;
} plot_build;

static void plot_help(const vmr_cli_option *opts)
{
    printf("usage: vmrheo plot CSV [CSV...] --x COL --y COL[,COL...] --out BASE [options]\n"
           "x-y plot of columns of CSV files whose first line names the columns (the tables of\n"
           "run, flowcurve, sweep, relax, model and fit). Writes BASE.png and BASE.svg.\n"
           "A column is NAME or 1/NAME (its reciprocal). Cells that are empty, 'nan', or not\n"
           "positive on a log axis are left out (a line is broken there).\n");
    vmr_cli_options_print(stdout, opts);
    printf("Exit status 2 for bad options, unreadable files, unknown columns (the message names\n"
           "the column and the file) and cells that are not numbers.\n");
}

static int plot_parse_col(const char *text, plot_colspec *c)
{
    c->inverse = 0;
    if (strncmp(text, "1/", 2) == 0) {
        c->inverse = 1;
        text += 2;
    }
    size_t n = strlen(text);
    if (n == 0 || n >= sizeof c->name)
        return PLOT_BAD("bad column name '%s'", text);
    memcpy(c->name, text, n + 1);
    return VMR_EXIT_OK;
}

/* Comma-separated columns into cols[], at most PLOT_MAX_Y. */
static int plot_parse_cols(const char *opt, const char *text, plot_colspec *cols, size_t *n)
{
    char buf[1024];
    if (strlen(text) >= sizeof buf)
        return PLOT_BAD("%s: list too long", opt);
    snprintf(buf, sizeof buf, "%s", text);
    *n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= PLOT_MAX_Y)
            return PLOT_BAD("%s: at most %d columns", opt, PLOT_MAX_Y);
        if (plot_parse_col(tok, &cols[(*n)++]))
            return VMR_EXIT_USAGE;
    }
    if (*n == 0)
        return PLOT_BAD("%s: no column given", opt);
    return VMR_EXIT_OK;
}

/* The names of --style and --legend and what they stand for. */
static const char *const style_names[] = {"lines", "points", "linespoints", "dashed", NULL};
static const int style_values[] = {VMR_PLOT_LINE, VMR_PLOT_POINTS, VMR_PLOT_LINE | VMR_PLOT_POINTS,
                                   VMR_PLOT_DASHED};
static const char *const legend_names[] = {"top-left", "top-right", "bottom-left", "bottom-right",
                                           "outside",  "none",      NULL};
static const int legend_values[] = {VMR_PLOT_LEGEND_TOP_LEFT,    VMR_PLOT_LEGEND_TOP_RIGHT,
                                    VMR_PLOT_LEGEND_BOTTOM_LEFT, VMR_PLOT_LEGEND_BOTTOM_RIGHT,
                                    VMR_PLOT_LEGEND_OUTSIDE,     VMR_PLOT_LEGEND_NONE};

enum {
    OPT_X = VMR_CLI_OPT_LONG, OPT_Y, OPT_YERR, OPT_XERR, OPT_GROUP, OPT_WHERE, OPT_AVERAGE, OPT_SORT, OPT_LABEL,
    OPT_STYLE, OPT_LOGX, OPT_LOGY, OPT_XMIN, OPT_XMAX, OPT_YMIN, OPT_YMAX, OPT_TITLE, OPT_XLABEL, OPT_YLABEL,
    OPT_LEGEND, OPT_WIDTH, OPT_HEIGHT, OPT_OUT
};

#define PLOT_STR(x) #x
#define PLOT_XSTR(x) PLOT_STR(x)

static const vmr_cli_option plot_options[] = {
    {"x", "COL", OPT_X, "column of the x axis (required)"},
    {"y", "COL[,COL...]", OPT_Y,
     "column(s) of the y axis, one series each (required, at most " PLOT_XSTR(PLOT_MAX_Y) ")"},
    {"yerr", "COL[,COL...]", OPT_YERR, "error-bar column(s), one per --y column"},
    {"xerr", "COL", OPT_XERR, "error bars in x (e.g. gdot_err of a stress-controlled flow\n"
                              "curve, where the rate is the measured quantity)"},
    {"group", "COL", OPT_GROUP, "one series per distinct value of COL (e.g. p0, T, seed); the\n"
                                "same value has the same colour in every file"},
    {"where", "COL=V[,V...]", OPT_WHERE, "keep only the rows where COL equals one of the values (numbers\n"
                                         "compared as numbers; repeatable, all must hold)"},
    {"average", NULL, OPT_AVERAGE, "rows of a series with the same x become one point: the mean\n"
                                   "of y, error bar the standard error of the mean (seeds)"},
    {"sort", NULL, OPT_SORT, "order each series by x (default: file order)"},
    {"label", "TEXT", OPT_LABEL, "legend text of a file: once per CSV, in their order\n"
                                 "(default: the file name, when several files and no --group)"},
    {"style", "lines|points|linespoints|dashed", OPT_STYLE,
     "drawing: once for every file, or once per CSV in their order\n(default linespoints)"},
    {"logx", NULL, OPT_LOGX, "logarithmic x axis"},
    {"logy", NULL, OPT_LOGY, "logarithmic y axis"},
    {"xmin", "X", OPT_XMIN, "x axis from X (default: from the data)"},
    {"xmax", "X", OPT_XMAX, "x axis up to X (default: from the data)"},
    {"ymin", "Y", OPT_YMIN, "y axis from Y (default: from the data)"},
    {"ymax", "Y", OPT_YMAX, "y axis up to Y (default: from the data)"},
    {"title", "T", OPT_TITLE, "plot title"},
    {"xlabel", "T", OPT_XLABEL, "x axis label (default: the column name)"},
    {"ylabel", "T", OPT_YLABEL, "y axis label (default: the column names)"},
    {"legend", "top-left|top-right|bottom-left|bottom-right|outside|none", OPT_LEGEND,
     "preferred legend place (default top-left); a corner whose\n"
     "box would cover data gives way to an empty corner, else\n"
     "the legend goes outside, right of the plot"},
    {"width", "PX", OPT_WIDTH, "width of the PNG (default 800)"},
    {"height", "PX", OPT_HEIGHT, "height of the PNG (default 600)"},
    {"out", "BASE", OPT_OUT, "output base name (required): BASE.png and BASE.svg"},
    {NULL, NULL, 0, NULL},
};

static int plot_parse_args(plot_opts *o, int argc, char **argv)
{
    vmr_plot_spec_default(&o->spec);
    o->spec.xlabel = o->spec.ylabel = NULL;
    double width = 0, height = 0;
    int idx;
    vmr_cli_parser p;
    vmr_cli_parser_init(&p, argc, argv, plot_options);
    for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;) {
        const char *v = p.value;
        switch (k) {
        case VMR_CLI_OPT_HELP:
            o->help = 1;
            return VMR_EXIT_OK;
        case VMR_CLI_OPT_BAD:
            return VMR_EXIT_USAGE;
        case VMR_CLI_OPT_ARG:
            if (o->nfiles >= PLOT_MAX_FILES)
                return PLOT_BAD("at most %d CSV files", PLOT_MAX_FILES);
            o->files[o->nfiles++] = v;
            break;
        case OPT_LOGX:
            o->spec.xlog = 1;
            break;
        case OPT_LOGY:
            o->spec.ylog = 1;
            break;
        case OPT_AVERAGE:
            o->average = 1;
            break;
        case OPT_SORT:
            o->sort = 1;
            break;
        case OPT_X:
            if (plot_parse_col(v, &o->x))
                return VMR_EXIT_USAGE;
            o->have_x = 1;
            break;
        case OPT_Y:
            if (plot_parse_cols("--y", v, o->y, &o->ny))
                return VMR_EXIT_USAGE;
            break;
        case OPT_YERR:
            if (plot_parse_cols("--yerr", v, o->yerr, &o->nyerr))
                return VMR_EXIT_USAGE;
            break;
        case OPT_XERR:
            if (plot_parse_col(v, &o->xerr))
                return VMR_EXIT_USAGE;
            if (o->xerr.inverse)
                return PLOT_BAD("--xerr takes a column, not 1/COL (the error of --x 1/COL is propagated by "
                                "itself)");
            o->have_xerr = 1;
            break;
        case OPT_GROUP:
            o->group = v;
            break;
        case OPT_WHERE: {
            const char *eq = strchr(v, '=');
            if (!eq || eq == v || (size_t)(eq - v) >= sizeof o->where[0].col)
                return PLOT_BAD("--where expects COL=VALUE (got '%s')", v);
            if (o->nwhere >= PLOT_MAX_WHERE)
                return PLOT_BAD("at most %d --where options", PLOT_MAX_WHERE);
            plot_where *w = &o->where[o->nwhere++];
            memcpy(w->col, v, (size_t)(eq - v));
            w->col[eq - v] = '\0';
            w->value = eq + 1;
            break;
        }
        case OPT_LABEL:
            if (o->nlabels >= PLOT_MAX_FILES)
                return PLOT_BAD("at most %d --label options", PLOT_MAX_FILES);
            o->labels[o->nlabels++] = v;
            break;
        case OPT_STYLE:
            if (o->nstyles >= PLOT_MAX_FILES)
                return PLOT_BAD("at most %d --style options", PLOT_MAX_FILES);
            if (vmr_cli_parser_choice(&p, style_names, &idx))
                return VMR_EXIT_USAGE;
            o->styles[o->nstyles++] = style_values[idx];
            break;
        case OPT_LEGEND:
            if (vmr_cli_parser_choice(&p, legend_names, &idx))
                return VMR_EXIT_USAGE;
            o->spec.legend = legend_values[idx];
            break;
        case OPT_TITLE:
            o->spec.title = v;
            break;
        case OPT_XLABEL:
            o->spec.xlabel = v;
            break;
        case OPT_YLABEL:
            o->spec.ylabel = v;
            break;
        case OPT_OUT:
            o->out = v;
            break;
        case OPT_XMIN:
        case OPT_XMAX:
        case OPT_YMIN:
        case OPT_YMAX:
        case OPT_WIDTH:
        case OPT_HEIGHT: {
            double *dst = k == OPT_XMIN   ? &o->spec.xmin
                          : k == OPT_XMAX ? &o->spec.xmax
                          : k == OPT_YMIN ? &o->spec.ymin
                          : k == OPT_YMAX ? &o->spec.ymax
                          : k == OPT_WIDTH ? &width
                                           : &height;
            if (vmr_cli_parser_number(&p, -HUGE_VAL, HUGE_VAL, dst))
                return VMR_EXIT_USAGE;
            break;
        }
        default:
            return VMR_EXIT_USAGE;
        }
    }
    if (o->nfiles == 0)
        return PLOT_BAD("no CSV file given (see vmrheo plot --help)");
    if (!o->have_x || o->ny == 0)
        return PLOT_BAD("--x and --y are required");
    if (!o->out || !o->out[0])
        return PLOT_BAD("--out BASE is required");
    if (o->nyerr && o->nyerr != o->ny)
        return PLOT_BAD("--yerr needs one column per --y column (%zu, %zu)", o->nyerr, o->ny);
    if (o->nlabels && o->nlabels != o->nfiles)
        return PLOT_BAD("give one --label per CSV file (%zu labels, %zu files)", o->nlabels, o->nfiles);
    if (o->nstyles > 1 && o->nstyles != o->nfiles)
        return PLOT_BAD("give one --style, or one per CSV file (%zu styles, %zu files)", o->nstyles, o->nfiles);
    /* PNG size: reasonable pixels only (PLplot would happily allocate anything). */
    if (width != 0 && !(width >= 100 && width <= 10000 && width == floor(width)))
        return PLOT_BAD("--width must be an integer in [100, 10000]");
    if (height != 0 && !(height >= 100 && height <= 10000 && height == floor(height)))
        return PLOT_BAD("--height must be an integer in [100, 10000]");
    o->spec.width = (int)width;
    o->spec.height = (int)height;
    return VMR_EXIT_OK;
}

/* Column index, or -1 after a message naming the column and the file. */
static int plot_column(const vmr_table *t, const char *name, const char *what)
{
    int c = vmr_table_column(t, name);
    if (c < 0)
        vmr_cli_error("%s: no column '%s' (%s) in the header", vmr_table_path(t), name, what);
    return c;
}

/* The value of a cell under a column spec: NaN for missing cells; 2 after a message. */
static int plot_cell(const vmr_table *t, size_t row, int col, int inverse, double *v)
{
    if (vmr_table_number(t, row, col, 1, v) != VMR_OK)
        return PLOT_BAD("%s", vmr_error_detail());
    if (inverse)
        *v = (*v != 0 && isfinite(*v)) ? 1.0 / *v : NAN;
    return VMR_EXIT_OK;
}

/* Canonical text of a cell for grouping and --where: numbers in %.10g, so that
 * 3.88 and 3.8800000000 (two commands' formats) are the same value. */
static void plot_key(const char *text, char *key, size_t len)
{
    char *end = NULL;
    double v = strtod(text, &end);
    if (end != text && *end == '\0' && isfinite(v))
        snprintf(key, len, "%.10g", v);
    else
        snprintf(key, len, "%s", text);
}

/* 1 when key (canonical) is one of the comma-separated values of a --where. */
static int plot_where_match(const char *values, const char *key)
{
    const char *v = values;
    for (;;) {
        const char *end = strchr(v, ',');
        size_t n = end ? (size_t)(end - v) : strlen(v);
        char one[128], canon[64];
        if (n < sizeof one) {
            memcpy(one, v, n);
            one[n] = '\0';
            plot_key(one, canon, sizeof canon);
            if (strcmp(canon, key) == 0)
                return 1;
        }
        if (!end)
            return 0;
        v = end + 1;
    }
}

/* One point more in the series (VMR_OK or VMR_ERR_NOMEM). */
static int plot_append(plot_build *b, double x, double y, double e, double xe)
{
    if (b->n == b->cap) {
        size_t nc = b->cap ? 2 * b->cap : 64;
        double *nx = realloc(b->x, nc * sizeof *nx);
        if (!nx)
            return VMR_ERR_NOMEM;
        b->x = nx;
        double *ny = realloc(b->y, nc * sizeof *ny);
        if (!ny)
            return VMR_ERR_NOMEM;
        b->y = ny;
        double *ne = realloc(b->e, nc * sizeof *ne);
        if (!ne)
            return VMR_ERR_NOMEM;
        b->e = ne;
        double *nxe = realloc(b->xe, nc * sizeof *nxe);
        if (!nxe)
            return VMR_ERR_NOMEM;
        b->xe = nxe;
        b->cap = nc;
    }
    b->x[b->n] = x;
    b->y[b->n] = y;
    b->e[b->n] = e;
    b->xe[b->n] = xe;
    b->n++;
    return VMR_OK;
}

typedef struct plot_pt {
    double x, y, e, xe;
} plot_pt;

static int plot_pt_cmp(const void *a, const void *b)
{
    double u = ((const plot_pt *)a)->x, v = ((const plot_pt *)b)->x;
    return (u > v) - (u < v);
}

/* Sort by x (dropping points that cannot be drawn) and, with average, merge
 * equal x (relative 1e-9) into their mean with the standard error of the mean
 * as error bar. VMR_OK or VMR_ERR_NOMEM. */
static int plot_finish(plot_build *b, int average)
{
    if (b->n == 0)
        return VMR_OK;
    plot_pt *p = malloc(b->n * sizeof *p);
    if (!p)
        return VMR_ERR_NOMEM;
    /* Points that cannot be drawn would spoil the order and the means. */
    size_t np = 0;
    for (size_t i = 0; i < b->n; i++)
        if (isfinite(b->x[i]) && isfinite(b->y[i]))
            p[np++] = (plot_pt){b->x[i], b->y[i], b->e[i], b->xe[i]};
    qsort(p, np, sizeof *p, plot_pt_cmp);
    size_t m = 0;
    for (size_t i = 0; i < np;) {
        size_t j = i + 1;
        if (average)
            while (j < np && fabs(p[j].x - p[i].x) <= 1e-9 * fabs(p[i].x))
                j++;
        if (j - i == 1) {
            b->x[m] = p[i].x;
            b->y[m] = p[i].y;
            b->e[m] = p[i].e;
            b->xe[m] = p[i].xe;
        } else {
            double s = 0, s2 = 0, sx = 0;
            size_t k = j - i;
            for (size_t q = i; q < j; q++) {
                s += p[q].y;
                sx += p[q].xe; /* the x error of the mean x: the mean of the x errors */
            }
            b->xe[m] = sx / (double)k;
            double mean = s / (double)k;
            for (size_t q = i; q < j; q++)
                s2 += (p[q].y - mean) * (p[q].y - mean);
            b->x[m] = p[i].x;
            b->y[m] = mean;
            b->e[m] = sqrt(s2 / (double)(k - 1) / (double)k);
        }
        m++;
        i = j;
    }
    b->n = m;
    free(p);
    return VMR_OK;
}

static const char *plot_basename(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Colour index of a group key: its position among the keys seen so far, so
 * that one p0 (or T) keeps its colour over every file. */
static int plot_group_color(char (*keys)[64], size_t *nkeys, size_t cap, const char *key)
{
    for (size_t k = 0; k < *nkeys; k++)
        if (strcmp(keys[k], key) == 0)
            return (int)k;
    if (*nkeys < cap)
        snprintf(keys[(*nkeys)++], 64, "%s", key);
    return (int)(*nkeys - 1);
}

#define PLOT_MAX_SERIES 4096
#define PLOT_MAX_KEYS 1024

int vmr_cli_plot(int argc, char **argv)
{
    static plot_opts o;
    memset(&o, 0, sizeof o);
    int ret = plot_parse_args(&o, argc, argv);
    if (ret)
        return ret;
    if (o.help) {
        plot_help(plot_options);
        return VMR_EXIT_OK;
    }
    plot_build *bs = calloc(PLOT_MAX_SERIES, sizeof *bs);
    char(*keys)[64] = calloc(PLOT_MAX_KEYS, sizeof *keys);
    size_t nb = 0, nkeys = 0, npoints = 0;
    vmr_table *t = NULL;
    if (!bs || !keys) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    for (size_t f = 0; f < o.nfiles; f++) {
        if (vmr_table_read(o.files[f], &t) != VMR_OK) {
            ret = PLOT_BAD("%s", vmr_error_detail());
            goto done;
        }
        int cx = plot_column(t, o.x.name, "--x"), cy[PLOT_MAX_Y], ce[PLOT_MAX_Y];
        int cxe = o.have_xerr ? plot_column(t, o.xerr.name, "--xerr") : -1;
        int cg = o.group ? plot_column(t, o.group, "--group") : -1;
        int cw[PLOT_MAX_WHERE];
        int bad = cx < 0 || (o.group && cg < 0) || (o.have_xerr && cxe < 0);
        for (size_t k = 0; k < o.ny; k++) {
            cy[k] = plot_column(t, o.y[k].name, "--y");
            ce[k] = o.nyerr ? plot_column(t, o.yerr[k].name, "--yerr") : -1;
            bad |= cy[k] < 0 || (o.nyerr && ce[k] < 0);
        }
        for (size_t k = 0; k < o.nwhere; k++) {
            cw[k] = plot_column(t, o.where[k].col, "--where");
            bad |= cw[k] < 0;
        }
        if (bad) {
            ret = VMR_EXIT_USAGE;
            goto done;
        }
        /* One file needs no file name in its legend entries, nor do groups
         * (their value says it; the files differ by symbol). */
        const char *flabel = o.nlabels                    ? o.labels[f]
                             : (o.nfiles == 1 || o.group) ? ""
                                                          : plot_basename(o.files[f]);
        int style = o.nstyles == 0   ? VMR_PLOT_LINE | VMR_PLOT_POINTS
                    : o.nstyles == 1 ? o.styles[0]
                                     : o.styles[f];
        /* Series of this file start here; they are found again by their key. */
        size_t first = nb;
        for (size_t row = 0; row < vmr_table_rows(t); row++) {
            int keep = 1;
            char key[64];
            for (size_t k = 0; k < o.nwhere && keep; k++) {
                plot_key(vmr_table_text(t, row, cw[k]), key, sizeof key);
                keep = plot_where_match(o.where[k].value, key);
            }
            if (!keep)
                continue;
            double x, xe = NAN;
            if (plot_cell(t, row, cx, o.x.inverse, &x) ||
                (cxe >= 0 && plot_cell(t, row, cxe, 0, &xe))) {
                ret = VMR_EXIT_USAGE;
                goto done;
            }
            if (o.x.inverse)
                xe *= x * x; /* error of 1/COL: err / COL^2 */
            key[0] = '\0';
            if (cg >= 0)
                plot_key(vmr_table_text(t, row, cg), key, sizeof key);
            for (size_t k = 0; k < o.ny; k++) {
                double y, e = NAN;
                if (plot_cell(t, row, cy[k], o.y[k].inverse, &y) ||
                    (ce[k] >= 0 && plot_cell(t, row, ce[k], 0, &e))) {
                    ret = VMR_EXIT_USAGE;
                    goto done;
                }
                /* The series of (file, group key, y column). */
                char label[256];
                if (cg >= 0)
                    snprintf(label, sizeof label, "%s%s%s = %s%s%s", flabel, flabel[0] ? " " : "",
                             o.group, key, o.ny > 1 ? " " : "", o.ny > 1 ? o.y[k].name : "");
                else
                    snprintf(label, sizeof label, "%s%s%s", flabel,
                             o.ny > 1 && flabel[0] ? " " : "", o.ny > 1 ? o.y[k].name : "");
                size_t s = first;
                while (s < nb && strcmp(bs[s].label, label) != 0)
                    s++;
                if (s == nb) {
                    if (nb >= PLOT_MAX_SERIES) {
                        ret = PLOT_BAD("more than %d series", PLOT_MAX_SERIES);
                        goto done;
                    }
                    plot_build *b = &bs[nb++];
                    snprintf(b->label, sizeof b->label, "%s", label);
                    /* Colour: the group, else the y column (so one column has one
                     * colour in every file), else the file; symbol: the file. */
                    int c = cg >= 0  ? plot_group_color(keys, &nkeys, PLOT_MAX_KEYS, key)
                            : o.ny > 1 ? (int)k
                                       : (int)f;
                    b->color = 2 + c % 10;
                    b->symbol = 1 + (int)(o.nfiles > 1 ? f : k) % 8;
                    b->style = style;
                }
                if (plot_append(&bs[s], x, y, e, xe)) {
                    vmr_cli_error("out of memory");
                    ret = VMR_EXIT_FAIL;
                    goto done;
                }
            }
        }
        vmr_table_free(&t);
    }
    vmr_plot_series *ser = calloc(nb ? nb : 1, sizeof *ser);
    if (!ser) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    int any_err = o.nyerr > 0 || o.average;
    for (size_t s = 0; s < nb; s++) {
        if ((o.sort || o.average) && plot_finish(&bs[s], o.average)) {
            free(ser);
            vmr_cli_error("out of memory");
            ret = VMR_EXIT_FAIL;
            goto done;
        }
        for (size_t i = 0; i < bs[s].n; i++)
            if (isfinite(bs[s].x[i]) && isfinite(bs[s].y[i]))
                npoints++;
        ser[s] = (vmr_plot_series){bs[s].x, bs[s].y, any_err ? bs[s].e : NULL, bs[s].n,
                                   bs[s].label, bs[s].style, bs[s].color, bs[s].symbol,
                                   o.have_xerr ? bs[s].xe : NULL};
    }
    if (npoints == 0) {
        free(ser);
        ret = PLOT_BAD("no points to plot (check --where and the columns)");
        goto done;
    }
    char xl[160], yl[1200];
    vmr_plot_spec sp = o.spec;
    if (!sp.xlabel) {
        snprintf(xl, sizeof xl, "%s%s", o.x.inverse ? "1/" : "", o.x.name);
        sp.xlabel = xl;
    }
    if (!sp.ylabel) {
        size_t len = 0;
        yl[0] = '\0';
        for (size_t k = 0; k < o.ny; k++)
            len += (size_t)snprintf(yl + len, sizeof yl - len, "%s%s%s", k ? ", " : "",
                                    o.y[k].inverse ? "1/" : "", o.y[k].name);
        sp.ylabel = yl;
    }
    /* A single unlabelled series needs no legend. */
    if (nb == 1 && o.nlabels == 0 && !o.group)
        sp.legend = VMR_PLOT_LEGEND_NONE;
    int rc = vmr_plot_xy(&sp, ser, nb, o.out);
    free(ser);
    if (rc) {
        vmr_cli_lib_error("writing the plot", rc);
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    vmr_cli_note("%zu series, %zu points -> %s.png, %s.svg", nb, npoints, o.out, o.out);
done:
    vmr_table_free(&t);
    if (bs)
        for (size_t s = 0; s < nb; s++) {
            free(bs[s].x);
            free(bs[s].y);
            free(bs[s].e);
            free(bs[s].xe);
        }
    free(bs);
    free(keys);
    return ret;
}
