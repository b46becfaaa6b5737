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
#include "cli_model.h"
#include "vmrheo/table.h"
#include "vmrheo/plot.h"

int vmr_cli_plot(int argc, char **argv);

#define PLOT_MAX_FILES 64
#define PLOT_MAX_Y 8
#define PLOT_MAX_WHERE 16

static const char plot_cmd[] = "plot";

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

static void plot_help(void)
{
    printf(
        "usage: vmrheo plot CSV [CSV...] --x COL --y COL[,COL...] --out BASE [options]\n"
        "x-y plot of columns of CSV files whose first line names the columns (the tables of\n"
        "run, flowcurve, sweep, relax, model and fit). Writes BASE.png and BASE.svg.\n"
        "A column is NAME or 1/NAME (its reciprocal). Cells that are empty, 'nan', or not\n"
        "positive on a log axis are left out (a line is broken there).\n"
        "  --x COL               column of the x axis (required)\n"
        "  --y COL[,COL...]      column(s) of the y axis, one series each (required, at most %d)\n"
        "  --yerr COL[,COL...]   error-bar column(s), one per --y column\n"
        "  --xerr COL            error bars in x (e.g. gdot_err of a stress-controlled flow\n"
        "                        curve, where the rate is the measured quantity)\n"
        "  --group COL           one series per distinct value of COL (e.g. p0, T, seed); the\n"
        "                        same value has the same colour in every file\n"
        "  --where COL=V[,V...]  keep only the rows where COL equals one of the values (numbers\n"
        "                        compared as numbers; repeatable, all must hold)\n"
        "  --average             rows of a series with the same x become one point: the mean\n"
        "                        of y, error bar the standard error of the mean (seeds)\n"
        "  --sort                order each series by x (default: file order)\n"
        "  --label TEXT          legend text of a file: once per CSV, in their order\n"
        "                        (default: the file name, when several files and no --group)\n"
        "  --style lines|points|linespoints|dashed\n"
        "                        drawing: once for every file, or once per CSV in their order\n"
        "                        (default linespoints)\n"
        "  --logx, --logy        logarithmic axes\n"
        "  --xmin X, --xmax X, --ymin Y, --ymax Y   axis ranges (default: from the data)\n"
        "  --title T, --xlabel T, --ylabel T        texts (defaults: the column names)\n"
        "  --legend top-left|top-right|bottom-left|bottom-right|outside|none\n"
        "                        preferred legend place (default top-left); a corner whose\n"
        "                        box would cover data gives way to an empty corner, else\n"
        "                        the legend goes outside, right of the plot\n"
        "  --width PX, --height PX                  size of the PNG (default 800 x 600)\n"
        "  --out BASE            output base name (required): BASE.png and BASE.svg\n"
        "  -h, --help            show this help\n"
        "Exit status 2 for bad options, unreadable files, unknown columns (the message names\n"
        "the column and the file) and cells that are not numbers.\n",
        PLOT_MAX_Y);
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
        return vmr_cli_model_usage(plot_cmd, "bad column name '%s'", text);
    memcpy(c->name, text, n + 1);
    return 0;
}

/* Comma-separated columns into cols[], at most PLOT_MAX_Y. */
static int plot_parse_cols(const char *opt, const char *text, plot_colspec *cols, size_t *n)
{
    char buf[1024];
    if (strlen(text) >= sizeof buf)
        return vmr_cli_model_usage(plot_cmd, "%s: list too long", opt);
    snprintf(buf, sizeof buf, "%s", text);
    *n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= PLOT_MAX_Y)
            return vmr_cli_model_usage(plot_cmd, "%s: at most %d columns", opt, PLOT_MAX_Y);
        if (plot_parse_col(tok, &cols[(*n)++]))
            return 2;
    }
    if (*n == 0)
        return vmr_cli_model_usage(plot_cmd, "%s: no column given", opt);
    return 0;
}

static int plot_parse_style(const char *text, int *style)
{
    static const struct {
        const char *name;
        int style;
    } st[] = {
        {"lines", VMR_PLOT_LINE},
        {"points", VMR_PLOT_POINTS},
        {"linespoints", VMR_PLOT_LINE | VMR_PLOT_POINTS},
        {"dashed", VMR_PLOT_DASHED},
    };
    for (size_t k = 0; k < sizeof st / sizeof st[0]; k++)
        if (strcmp(text, st[k].name) == 0) {
            *style = st[k].style;
            return 0;
        }
    return vmr_cli_model_usage(plot_cmd,
                               "--style: '%s' is not lines, points, linespoints or dashed", text);
}

static int plot_parse_legend(const char *text, int *legend)
{
    static const struct {
        const char *name;
        int legend;
    } lg[] = {
        {"top-left", VMR_PLOT_LEGEND_TOP_LEFT},       {"top-right", VMR_PLOT_LEGEND_TOP_RIGHT},
        {"bottom-left", VMR_PLOT_LEGEND_BOTTOM_LEFT}, {"bottom-right", VMR_PLOT_LEGEND_BOTTOM_RIGHT},
        {"outside", VMR_PLOT_LEGEND_OUTSIDE}, {"none", VMR_PLOT_LEGEND_NONE},
    };
    for (size_t k = 0; k < sizeof lg / sizeof lg[0]; k++)
        if (strcmp(text, lg[k].name) == 0) {
            *legend = lg[k].legend;
            return 0;
        }
    return vmr_cli_model_usage(plot_cmd, "--legend: '%s' is not top-left, top-right, "
                               "bottom-left, bottom-right, outside or none", text);
}

static int plot_parse_args(plot_opts *o, int argc, char **argv)
{
    vmr_plot_spec_default(&o->spec);
    o->spec.xlabel = o->spec.ylabel = NULL;
    double width = 0, height = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = NULL;
        int r;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            o->help = 1;
            continue;
        }
        if (strcmp(a, "--logx") == 0) {
            o->spec.xlog = 1;
            continue;
        }
        if (strcmp(a, "--logy") == 0) {
            o->spec.ylog = 1;
            continue;
        }
        if (strcmp(a, "--average") == 0) {
            o->average = 1;
            continue;
        }
        if (strcmp(a, "--sort") == 0) {
            o->sort = 1;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--x", &v)) != 0) {
            if (r < 0 || plot_parse_col(v, &o->x))
                return 2;
            o->have_x = 1;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--y", &v)) != 0) {
            if (r < 0 || plot_parse_cols("--y", v, o->y, &o->ny))
                return 2;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--yerr", &v)) != 0) {
            if (r < 0 || plot_parse_cols("--yerr", v, o->yerr, &o->nyerr))
                return 2;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--xerr", &v)) != 0) {
            if (r < 0 || plot_parse_col(v, &o->xerr))
                return 2;
            if (o->xerr.inverse)
                return vmr_cli_model_usage(plot_cmd, "--xerr takes a column, not 1/COL (the "
                                           "error of --x 1/COL is propagated by itself)");
            o->have_xerr = 1;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--group", &v)) != 0) {
            if (r < 0)
                return 2;
            o->group = v;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--where", &v)) != 0) {
            if (r < 0)
                return 2;
            const char *eq = strchr(v, '=');
            if (!eq || eq == v || (size_t)(eq - v) >= sizeof o->where[0].col)
                return vmr_cli_model_usage(plot_cmd, "--where expects COL=VALUE (got '%s')", v);
            if (o->nwhere >= PLOT_MAX_WHERE)
                return vmr_cli_model_usage(plot_cmd, "at most %d --where options", PLOT_MAX_WHERE);
            plot_where *w = &o->where[o->nwhere++];
            memcpy(w->col, v, (size_t)(eq - v));
            w->col[eq - v] = '\0';
            w->value = eq + 1;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--label", &v)) != 0) {
            if (r < 0)
                return 2;
            if (o->nlabels >= PLOT_MAX_FILES)
                return vmr_cli_model_usage(plot_cmd, "at most %d --label options", PLOT_MAX_FILES);
            o->labels[o->nlabels++] = v;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--style", &v)) != 0) {
            if (r < 0)
                return 2;
            if (o->nstyles >= PLOT_MAX_FILES)
                return vmr_cli_model_usage(plot_cmd, "at most %d --style options", PLOT_MAX_FILES);
            if (plot_parse_style(v, &o->styles[o->nstyles++]))
                return 2;
            continue;
        }
        if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, "--legend", &v)) != 0) {
            if (r < 0 || plot_parse_legend(v, &o->spec.legend))
                return 2;
            continue;
        }
        static const char *const texts[] = {"--title", "--xlabel", "--ylabel", "--out"};
        const char **tdst[] = {&o->spec.title, &o->spec.xlabel, &o->spec.ylabel, &o->out};
        int done = 0;
        for (size_t k = 0; k < 4 && !done; k++)
            if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, texts[k], &v)) != 0) {
                if (r < 0)
                    return 2;
                *tdst[k] = v;
                done = 1;
            }
        if (done)
            continue;
        static const char *const nums[] = {"--xmin", "--xmax", "--ymin", "--ymax", "--width",
                                           "--height"};
        double *ndst[] = {&o->spec.xmin, &o->spec.xmax, &o->spec.ymin, &o->spec.ymax, &width,
                          &height};
        for (size_t k = 0; k < 6 && !done; k++)
            if ((r = vmr_cli_model_option(plot_cmd, argc, argv, &i, nums[k], &v)) != 0) {
                if (r < 0 || vmr_cli_model_number(plot_cmd, nums[k], v, ndst[k]))
                    return 2;
                done = 1;
            }
        if (done)
            continue;
        if (a[0] == '-' && a[1] != '\0')
            return vmr_cli_model_usage(plot_cmd, "unknown option '%s' (see vmrheo plot --help)", a);
        if (o->nfiles >= PLOT_MAX_FILES)
            return vmr_cli_model_usage(plot_cmd, "at most %d CSV files", PLOT_MAX_FILES);
        o->files[o->nfiles++] = a;
    }
    if (o->help)
        return 0;
    if (o->nfiles == 0)
        return vmr_cli_model_usage(plot_cmd, "no CSV file given (see vmrheo plot --help)");
    if (!o->have_x || o->ny == 0)
        return vmr_cli_model_usage(plot_cmd, "--x and --y are required");
    if (!o->out || !o->out[0])
        return vmr_cli_model_usage(plot_cmd, "--out BASE is required");
    if (o->nyerr && o->nyerr != o->ny)
        return vmr_cli_model_usage(plot_cmd, "--yerr needs one column per --y column (%zu, %zu)",
                                   o->nyerr, o->ny);
    if (o->nlabels && o->nlabels != o->nfiles)
        return vmr_cli_model_usage(plot_cmd, "give one --label per CSV file (%zu labels, %zu files)",
                                   o->nlabels, o->nfiles);
    if (o->nstyles > 1 && o->nstyles != o->nfiles)
        return vmr_cli_model_usage(plot_cmd,
                                   "give one --style, or one per CSV file (%zu styles, %zu files)",
                                   o->nstyles, o->nfiles);
    /* PNG size: reasonable pixels only (PLplot would happily allocate anything). */
    if (width != 0 && !(width >= 100 && width <= 10000 && width == floor(width)))
        return vmr_cli_model_usage(plot_cmd, "--width must be an integer in [100, 10000]");
    if (height != 0 && !(height >= 100 && height <= 10000 && height == floor(height)))
        return vmr_cli_model_usage(plot_cmd, "--height must be an integer in [100, 10000]");
    o->spec.width = (int)width;
    o->spec.height = (int)height;
    return 0;
}

/* Column index, or -1 after a message naming the column and the file. */
static int plot_column(const vmr_table *t, const char *name, const char *what)
{
    int c = vmr_table_column(t, name);
    if (c < 0)
        fprintf(stderr, "vmrheo plot: %s: no column '%s' (%s) in the header\n",
                vmr_table_path(t), name, what);
    return c;
}

/* The value of a cell under a column spec: NaN for missing cells; 2 after a message. */
static int plot_cell(const vmr_table *t, size_t row, int col, int inverse, double *v)
{
    if (vmr_table_number(t, row, col, 1, v) != VMR_OK)
        return vmr_cli_model_usage(plot_cmd, "%s", vmr_error_detail());
    if (inverse)
        *v = (*v != 0 && isfinite(*v)) ? 1.0 / *v : NAN;
    return 0;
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

static int plot_append(plot_build *b, double x, double y, double e, double xe)
{
    if (b->n == b->cap) {
        size_t nc = b->cap ? 2 * b->cap : 64;
        double *nx = realloc(b->x, nc * sizeof *nx);
        if (!nx)
            return 1;
        b->x = nx;
        double *ny = realloc(b->y, nc * sizeof *ny);
        if (!ny)
            return 1;
        b->y = ny;
        double *ne = realloc(b->e, nc * sizeof *ne);
        if (!ne)
            return 1;
        b->e = ne;
        double *nxe = realloc(b->xe, nc * sizeof *nxe);
        if (!nxe)
            return 1;
        b->xe = nxe;
        b->cap = nc;
    }
    b->x[b->n] = x;
    b->y[b->n] = y;
    b->e[b->n] = e;
    b->xe[b->n] = xe;
    b->n++;
    return 0;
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
 * as error bar. */
static int plot_finish(plot_build *b, int average)
{
    if (b->n == 0)
        return 0;
    plot_pt *p = malloc(b->n * sizeof *p);
    if (!p)
        return 1;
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
    return 0;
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
        plot_help();
        return VMR_EXIT_OK;
    }
    plot_build *bs = calloc(PLOT_MAX_SERIES, sizeof *bs);
    char(*keys)[64] = calloc(PLOT_MAX_KEYS, sizeof *keys);
    size_t nb = 0, nkeys = 0, npoints = 0;
    vmr_table *t = NULL;
    if (!bs || !keys) {
        vmr_cli_error("plot: out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    for (size_t f = 0; f < o.nfiles; f++) {
        if (vmr_table_read(o.files[f], &t) != VMR_OK) {
            ret = vmr_cli_model_usage(plot_cmd, "%s", vmr_error_detail());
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
                        ret = vmr_cli_model_usage(plot_cmd, "more than %d series",
                                                  PLOT_MAX_SERIES);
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
                    vmr_cli_error("plot: out of memory");
                    ret = VMR_EXIT_FAIL;
                    goto done;
                }
            }
        }
        vmr_table_free(&t);
    }
    vmr_plot_series *ser = calloc(nb ? nb : 1, sizeof *ser);
    if (!ser) {
        vmr_cli_error("plot: out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    int any_err = o.nyerr > 0 || o.average;
    for (size_t s = 0; s < nb; s++) {
        if ((o.sort || o.average) && plot_finish(&bs[s], o.average)) {
            free(ser);
            vmr_cli_error("plot: out of memory");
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
        ret = vmr_cli_model_usage(plot_cmd, "no points to plot (check --where and the columns)");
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
        vmr_cli_lib_error("plot", rc);
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    fprintf(stderr, "vmrheo plot: %zu series, %zu points -> %s.png, %s.svg\n", nb, npoints, o.out,
            o.out);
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
