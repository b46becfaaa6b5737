/* Plotting over PLplot: x-y plots and heat maps, written as PNG and SVG.
 *
 * Each figure gets a stream of its own (plmkstrm ... plend1) so that calls
 * can be repeated and do not disturb a stream the caller may have open.
 * PLplot aborts the whole process when it cannot open its output file, so
 * the temporary file is created and checked here before PLplot sees it.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <plplot.h>

#include "internal.h"

#define PLOT_NCOLORS 12
/* White background, black axes, then ten well separated line colours. */
static const int plot_palette[PLOT_NCOLORS][3] = {
    {255, 255, 255}, {0, 0, 0},       {31, 119, 180}, {214, 39, 40},
    {44, 160, 44},   {255, 127, 14},  {148, 103, 189}, {140, 86, 75},
    {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
};
#define PLOT_NSYMBOLS 8
static const char *const plot_symbols[PLOT_NSYMBOLS] = {
    "\xe2\x97\x8f", /* filled circle */
    "\xe2\x96\xa0", /* filled square */
    "\xe2\x96\xb2", /* filled triangle */
    "\xe2\x97\x86", /* filled diamond */
    "\xe2\x97\x8b", /* open circle */
    "\xe2\x96\xa1", /* open square */
    "\xe2\x96\xb3", /* open triangle */
    "\xc3\x97",     /* times */
};

void vmr_plot_spec_default(vmr_plot_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->xmin = spec->xmax = spec->ymin = spec->ymax = NAN;
    spec->legend = VMR_PLOT_LEGEND_TOP_LEFT;
}

static unsigned long plot_counter;

/* PLplot writes to a file of its own; its bytes then go to path through
 * vmr_write_file_atomic, the one atomic-write routine of the library. */
static int plot_publish(const char *rendered, const char *path)
{
    unsigned char *data = NULL;
    size_t len = 0;
    int rc = vmr_read_file(rendered, &data, &len);
    unlink(rendered);
    if (rc == VMR_OK)
        rc = vmr_write_file_atomic(path, data, len);
    free(data);
    return rc;
}

/* Axis range in plotted coordinates (log10 on log axes). */
typedef struct plot_range {
    double lo, hi;
    int have;
} plot_range;

static int plot_coord(double v, int lg, double *out)
{
    if (!isfinite(v))
        return 0;
    if (lg) {
        if (v <= 0.0)
            return 0;
        *out = log10(v);
    } else {
        *out = v;
    }
    return 1;
}

static void range_add(plot_range *r, double v)
{
    if (!r->have) {
        r->lo = r->hi = v;
        r->have = 1;
    } else {
        if (v < r->lo)
            r->lo = v;
        if (v > r->hi)
            r->hi = v;
    }
}

/* A range the caller fixed (umin < umax, both drawable) replaces r. */
static int range_fixed(plot_range *r, double umin, double umax, int lg)
{
    double a, b;
    if (!(plot_coord(umin, lg, &a) && plot_coord(umax, lg, &b) && a < b))
        return 0;
    r->lo = a;
    r->hi = b;
    r->have = 1;
    return 1;
}

static void range_finish(plot_range *r, double umin, double umax, int lg)
{
    if (range_fixed(r, umin, umax, lg))
        return;
    if (!r->have) {
        r->lo = 0.0;
        r->hi = 1.0;
        r->have = 1;
        return;
    }
    double w = r->hi - r->lo;
    if (w <= 0.0) {
        double pad = lg ? 0.5 : (r->lo != 0.0 ? 0.1 * fabs(r->lo) : 1.0);
        r->lo -= pad;
        r->hi += pad;
    } else {
        r->lo -= 0.04 * w;
        r->hi += 0.04 * w;
    }
}

static void plot_series_ranges(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t n,
                               plot_range *rx, plot_range *ry)
{
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < s[k].n; i++) {
            double X, Y;
            if (!plot_coord(s[k].x[i], spec->xlog, &X) || !plot_coord(s[k].y[i], spec->ylog, &Y))
                continue;
            range_add(rx, X);
            range_add(ry, Y);
            if (s[k].yerr && isfinite(s[k].yerr[i])) {
                double e = fabs(s[k].yerr[i]);
                if (plot_coord(s[k].y[i] + e, spec->ylog, &Y))
                    range_add(ry, Y);
                if (plot_coord(s[k].y[i] - e, spec->ylog, &Y))
                    range_add(ry, Y);
            }
        }
    }
}

static int series_color(const vmr_plot_series *s, size_t k)
{
    if (s->color >= 1)
        return 1 + (s->color - 1) % (PLOT_NCOLORS - 1);
    return 2 + (int)(k % (PLOT_NCOLORS - 2));
}

static const char *series_symbol(const vmr_plot_series *s, size_t k)
{
    if (s->symbol >= 1)
        return plot_symbols[(s->symbol - 1) % PLOT_NSYMBOLS];
    return plot_symbols[k % PLOT_NSYMBOLS];
}

static int series_style(const vmr_plot_series *s)
{
    return s->style ? s->style : VMR_PLOT_LINE;
}

/* Draw one series; buf holds 2*n doubles of scratch. */
static void draw_series(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t k, double *buf)
{
    double *X = buf, *Y = buf + s->n;
    int style = series_style(s);
    plcol0(series_color(s, k));
    pllsty((style & VMR_PLOT_DASHED) ? 2 : 1);
    plwidth(1.6);
    if (style & (VMR_PLOT_LINE | VMR_PLOT_DASHED)) {
        /* Break the line at points that cannot be drawn. */
        size_t m = 0;
        for (size_t i = 0; i <= s->n; i++) {
            double x, y;
            int ok = i < s->n && plot_coord(s->x[i], spec->xlog, &x) &&
                     plot_coord(s->y[i], spec->ylog, &y);
            if (ok) {
                X[m] = x;
                Y[m] = y;
                m++;
            } else {
                if (m >= 2)
                    plline((PLINT)m, X, Y);
                m = 0;
            }
        }
    }
    pllsty(1);
    if (style & VMR_PLOT_POINTS) {
        size_t m = 0;
        for (size_t i = 0; i < s->n; i++) {
            double x, y;
            if (plot_coord(s->x[i], spec->xlog, &x) && plot_coord(s->y[i], spec->ylog, &y)) {
                X[m] = x;
                Y[m] = y;
                m++;
            }
        }
        if (m > 0) {
            plschr(0.0, 0.7);
            plstring((PLINT)m, X, Y, series_symbol(s, k));
            plschr(0.0, 1.0);
        }
    }
    if (s->yerr) {
        plwidth(1.0);
        for (size_t i = 0; i < s->n; i++) {
            double x, y, lo, hi, e = s->yerr[i];
            if (!isfinite(e) || e <= 0.0 || !plot_coord(s->x[i], spec->xlog, &x) ||
                !plot_coord(s->y[i], spec->ylog, &y))
                continue;
            if (!plot_coord(s->y[i] + e, spec->ylog, &hi))
                continue;
            if (!plot_coord(s->y[i] - e, spec->ylog, &lo))
                lo = y - (hi - y) * 10.0; /* bar reaching below the log axis */
            plerry(1, &x, &lo, &hi);
        }
    }
    plwidth(1.0);
}

static void draw_legend(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t n)
{
    if (spec->legend == VMR_PLOT_LEGEND_NONE)
        return;
    PLINT nl = 0;
    for (size_t k = 0; k < n; k++)
        if (s[k].label && s[k].label[0])
            nl++;
    if (nl == 0)
        return;
    PLINT *opt = calloc((size_t)nl, sizeof *opt);
    PLINT *tcol = calloc((size_t)nl, sizeof *tcol);
    PLINT *lcol = calloc((size_t)nl, sizeof *lcol);
    PLINT *lsty = calloc((size_t)nl, sizeof *lsty);
    PLFLT *lwid = calloc((size_t)nl, sizeof *lwid);
    PLINT *scol = calloc((size_t)nl, sizeof *scol);
    PLFLT *sscale = calloc((size_t)nl, sizeof *sscale);
    PLINT *snum = calloc((size_t)nl, sizeof *snum);
    const char **text = calloc((size_t)nl, sizeof *text);
    const char **sym = calloc((size_t)nl, sizeof *sym);
    if (!opt || !tcol || !lcol || !lsty || !lwid || !scol || !sscale || !snum || !text || !sym)
        goto out;
    PLINT j = 0;
    for (size_t k = 0; k < n; k++) {
        if (!(s[k].label && s[k].label[0]))
            continue;
        int style = series_style(&s[k]);
        opt[j] = 0;
        if (style & (VMR_PLOT_LINE | VMR_PLOT_DASHED))
            opt[j] |= PL_LEGEND_LINE;
        if (style & VMR_PLOT_POINTS)
            opt[j] |= PL_LEGEND_SYMBOL;
        tcol[j] = 1;
        lcol[j] = scol[j] = series_color(&s[k], k);
        lsty[j] = (style & VMR_PLOT_DASHED) ? 2 : 1;
        lwid[j] = 1.6;
        sscale[j] = 0.7;
        snum[j] = 1;
        text[j] = s[k].label;
        sym[j] = series_symbol(&s[k], k);
        j++;
    }
    PLINT pos = PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
    switch (spec->legend) {
    case VMR_PLOT_LEGEND_TOP_RIGHT: pos |= PL_POSITION_TOP | PL_POSITION_RIGHT; break;
    case VMR_PLOT_LEGEND_BOTTOM_LEFT: pos |= PL_POSITION_BOTTOM | PL_POSITION_LEFT; break;
    case VMR_PLOT_LEGEND_BOTTOM_RIGHT: pos |= PL_POSITION_BOTTOM | PL_POSITION_RIGHT; break;
    default: pos |= PL_POSITION_TOP | PL_POSITION_LEFT; break;
    }
    PLFLT w, h;
    plschr(0.0, 0.8);
    pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, pos, 0.02, 0.02, 0.08, 0, 1,
             1, 0, 0, nl, opt, 1.0, 1.0, 1.6, 0.0, tcol, text, NULL, NULL, NULL, NULL, lcol,
             lsty, lwid, scol, sscale, snum, sym);
    plschr(0.0, 1.0);
out:
    free(opt);
    free(tcol);
    free(lcol);
    free(lsty);
    free(lwid);
    free(scol);
    free(sscale);
    free(snum);
    free(text);
    free(sym);
}

static void axis_opts(char *buf, int lg, int y)
{
    snprintf(buf, 16, "bcnst%s%s", lg ? "l" : "", y ? "v" : "");
}

/* Everything a figure needs, so one drawing routine serves both formats. */
typedef struct plot_job {
    const vmr_plot_spec *spec;
    const vmr_plot_series *series;
    size_t nseries;
    const vmr_plot_map *map;
    plot_range rx, ry;
    double zlo, zhi;
    double *scratch;
    /* heat map image in plotted coordinates */
    PLFLT **img;
    PLFLT *xe, *ye;
} plot_job;

static void set_cmap1(void)
{
    /* A viridis-like map: dark blue through green to yellow. */
    static const PLFLT pos[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
    static const PLFLT r[5] = {0.267, 0.231, 0.129, 0.369, 0.992};
    static const PLFLT g[5] = {0.004, 0.322, 0.569, 0.788, 0.906};
    static const PLFLT b[5] = {0.329, 0.545, 0.549, 0.384, 0.145};
    static const PLFLT a[5] = {1.0, 1.0, 1.0, 1.0, 1.0};
    plscmap1n(256);
    plscmap1la(1, 5, pos, r, g, b, a, NULL);
}

static void draw_job(plot_job *job)
{
    const vmr_plot_spec *spec = job->spec;
    char xo[16], yo[16];
    axis_opts(xo, spec->xlog, 0);
    axis_opts(yo, spec->ylog, 1);
    pladv(0);
    if (job->map)
        plvpor(0.12, 0.80, 0.12, 0.90);
    else
        plvpor(0.12, 0.95, 0.12, 0.90);
    plwind(job->rx.lo, job->rx.hi, job->ry.lo, job->ry.hi);
    if (job->map) {
        const vmr_plot_map *m = job->map;
        PLcGrid grid;
        grid.xg = job->xe;
        grid.yg = job->ye;
        grid.zg = NULL;
        grid.nx = (PLINT)m->nx + 1;
        grid.ny = (PLINT)m->ny + 1;
        set_cmap1();
        plimagefr((PLFLT_MATRIX)job->img, (PLINT)m->nx, (PLINT)m->ny, job->xe[0],
                  job->xe[m->nx], job->ye[0], job->ye[m->ny], job->zlo, job->zhi, job->zlo,
                  job->zhi, pltr1, &grid);
    }
    plcol0(1);
    plwidth(1.0);
    plbox(xo, 0.0, 0, yo, 0.0, 0);
    pllab(spec->xlabel ? spec->xlabel : "", spec->ylabel ? spec->ylabel : "",
          spec->title ? spec->title : "");
    for (size_t k = 0; k < job->nseries; k++)
        draw_series(spec, &job->series[k], k, job->scratch);
    draw_legend(spec, job->series, job->nseries);
    if (job->map) {
        const vmr_plot_map *m = job->map;
        PLFLT cw, ch;
        const char *labels[1] = {m->zlabel ? m->zlabel : ""};
        PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
        const char *axis[1] = {m->zlog ? "bcvtmsl" : "bcvtms"};
        PLFLT ticks[1] = {0.0};
        PLINT sub[1] = {0};
        PLINT nval[1] = {2};
        PLFLT vals[2] = {job->zlo, job->zhi};
        const PLFLT *valp[1] = {vals};
        plcol0(1);
        plschr(0.0, 0.8);
        plcolorbar(&cw, &ch, PL_COLORBAR_IMAGE, PL_POSITION_RIGHT | PL_POSITION_VIEWPORT |
                   PL_POSITION_OUTSIDE, 0.03, 0.0, 0.04, 1.0, 0, 1, 0, 0.0, 0.0, 0, 0.0, 1,
                   label_opts, labels, 1, axis, ticks, sub, nval, valp);
        plschr(0.0, 1.0);
    }
}

/* Run one figure into one file with its own stream. */
static int render_one(plot_job *job, const char *base, const char *ext, const char *dev)
{
    char path[4096], tmp[4160];
    if ((size_t)snprintf(path, sizeof path, "%s.%s", base, ext) >= sizeof path)
        return vmr_fail(VMR_ERR_INVALID, "plot path too long: %s", base);
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld.%lu", path, (long)getpid(), ++plot_counter);
    FILE *probe = fopen(tmp, "wb");
    if (!probe)
        return vmr_fail(VMR_ERR_IO, "plot %s: cannot create %s: %s", path, tmp, strerror(errno));
    fclose(probe);

    PLINT old, strm = -1;
    plgstrm(&old);
    plmkstrm(&strm);
    if (strm < 0) {
        unlink(tmp);
        return vmr_fail(VMR_ERR_NOMEM, "plot %s: no free PLplot stream", path);
    }
    PLINT errcode = 0;
    char errmsg[1024] = "";
    plsError(&errcode, errmsg);
    plsdev(dev);
    plsfnam(tmp);
    int w = job->spec->width > 0 ? job->spec->width : 800;
    int h = job->spec->height > 0 ? job->spec->height : 600;
    plspage(0.0, 0.0, w, h, 0, 0);
    PLINT r[PLOT_NCOLORS], g[PLOT_NCOLORS], b[PLOT_NCOLORS];
    for (int i = 0; i < PLOT_NCOLORS; i++) {
        r[i] = plot_palette[i][0];
        g[i] = plot_palette[i][1];
        b[i] = plot_palette[i][2];
    }
    plscmap0(r, g, b, PLOT_NCOLORS);
    plinit();
    if (errcode == 0)
        draw_job(job);
    plend1();
    plsstrm(old);
    if (errcode != 0) {
        unlink(tmp);
        return vmr_fail(VMR_ERR_IO, "plot %s: PLplot error: %s", path, errmsg);
    }
    return plot_publish(tmp, path);
}

static int render(plot_job *job, const char *base)
{
    int f = job->spec->formats ? job->spec->formats : (VMR_PLOT_PNG | VMR_PLOT_SVG);
    int rc = VMR_OK;
    if (f & VMR_PLOT_PNG)
        rc = render_one(job, base, "png", "pngcairo");
    if (rc == VMR_OK && (f & VMR_PLOT_SVG))
        rc = render_one(job, base, "svg", "svgcairo");
    return rc;
}

static int check_series(const vmr_plot_series *s, size_t n, size_t *maxn)
{
    *maxn = 1;
    for (size_t k = 0; k < n; k++) {
        if (s[k].n > 0 && (!s[k].x || !s[k].y))
            return vmr_fail(VMR_ERR_INVALID, "plot series %zu has no data arrays", k);
        if (s[k].n > (size_t)0x7fffffff)
            return vmr_fail(VMR_ERR_INVALID, "plot series %zu is too long", k);
        if (s[k].n > *maxn)
            *maxn = s[k].n;
    }
    return VMR_OK;
}

/* Check the series and set up a job for them, with its scratch for the
 * longest one; who names the caller in messages. */
static int job_start(plot_job *job, const vmr_plot_spec *spec, const vmr_plot_series *series,
                     size_t n, const char *who)
{
    memset(job, 0, sizeof *job);
    size_t maxn;
    int rc = check_series(series, n, &maxn);
    if (rc)
        return rc;
    job->spec = spec;
    job->series = series;
    job->nseries = n;
    job->scratch = malloc(2 * maxn * sizeof(double));
    if (!job->scratch)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", who);
    return VMR_OK;
}

int vmr_plot_xy(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n,
                const char *base)
{
    if (!spec || !base || (n > 0 && !series))
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_xy: NULL argument");
    plot_job job;
    int rc = job_start(&job, spec, series, n, "vmr_plot_xy");
    if (rc)
        return rc;
    plot_series_ranges(spec, series, n, &job.rx, &job.ry);
    range_finish(&job.rx, spec->xmin, spec->xmax, spec->xlog);
    range_finish(&job.ry, spec->ymin, spec->ymax, spec->ylog);
    rc = render(&job, base);
    free(job.scratch);
    return rc;
}

/* Cell edges in plotted coordinates: midpoints between centres, ends mirrored. */
static int map_edges(const double *c, size_t n, int lg, double *e, const char *axis)
{
    double *t = malloc(n * sizeof *t);
    if (!t)
        return vmr_fail(VMR_ERR_NOMEM, "heat map: out of memory");
    for (size_t i = 0; i < n; i++) {
        if (!plot_coord(c[i], lg, &t[i]) || (i > 0 && !(t[i] > t[i - 1]))) {
            free(t);
            return vmr_fail(VMR_ERR_INVALID,
                            "heat map: %s[%zu] = %g is not finite%s and increasing", axis, i,
                            c[i], lg ? ", positive" : "");
        }
    }
    if (n == 1) {
        e[0] = t[0] - (lg ? 0.5 : 0.5 * (fabs(t[0]) > 0 ? fabs(t[0]) : 1.0));
        e[1] = 2 * t[0] - e[0];
    } else {
        for (size_t i = 1; i < n; i++)
            e[i] = 0.5 * (t[i - 1] + t[i]);
        e[0] = t[0] - (e[1] - t[0]);
        e[n] = t[n - 1] + (t[n - 1] - e[n - 1]);
    }
    free(t);
    return VMR_OK;
}

/* A value on the colour scale: log10 with zlog (NaN, a blank cell, if not positive). */
static double map_value(const vmr_plot_map *map, double z)
{
    if (!map->zlog)
        return z;
    return z > 0 ? log10(z) : NAN;
}

int vmr_plot_heatmap(const vmr_plot_spec *spec, const vmr_plot_map *map,
                     const vmr_plot_series *lines, size_t nlines, const char *base)
{
    if (!spec || !map || !base || (nlines > 0 && !lines))
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_heatmap: NULL argument");
    if (map->nx == 0 || map->ny == 0 || !map->x || !map->y || !map->z)
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_heatmap: empty map");
    if (map->nx > 100000 || map->ny > 100000)
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_heatmap: map too large");
    plot_job job;
    int rc = job_start(&job, spec, lines, nlines, "vmr_plot_heatmap");
    if (rc)
        return rc;
    job.map = map;
    size_t nx = map->nx, ny = map->ny;
    job.xe = malloc((nx + 1) * sizeof *job.xe);
    job.ye = malloc((ny + 1) * sizeof *job.ye);
    job.img = malloc(nx * sizeof *job.img);
    PLFLT *cells = malloc(nx * ny * sizeof *cells);
    if (!job.xe || !job.ye || !job.img || !cells) {
        rc = vmr_fail(VMR_ERR_NOMEM, "vmr_plot_heatmap: out of memory");
        goto out;
    }
    if ((rc = map_edges(map->x, nx, spec->xlog, job.xe, "x")) != VMR_OK ||
        (rc = map_edges(map->y, ny, spec->ylog, job.ye, "y")) != VMR_OK)
        goto out;
    /* Colour range from the finite data unless given. */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < nx * ny; k++) {
        double v = map_value(map, map->z[k]);
        if (isfinite(v)) {
            if (v < lo)
                lo = v;
            if (v > hi)
                hi = v;
        }
    }
    double ulo = map_value(map, map->zmin), uhi = map_value(map, map->zmax);
    if (isfinite(ulo))
        lo = ulo;
    if (isfinite(uhi))
        hi = uhi;
    if (!isfinite(lo) || !isfinite(hi)) {
        lo = 0.0;
        hi = 1.0;
    }
    if (!(hi > lo)) {
        double pad = fabs(lo) > 0 ? 0.05 * fabs(lo) : 0.5;
        lo -= pad;
        hi += pad;
    }
    job.zlo = lo;
    job.zhi = hi;
    double blank = lo - 1.0 - (hi - lo); /* below zmin: PLplot leaves the cell empty */
    for (size_t i = 0; i < nx; i++) {
        job.img[i] = cells + i * ny;
        for (size_t j = 0; j < ny; j++) {
            double v = map_value(map, map->z[j * nx + i]);
            if (isnan(v))
                v = blank;
            else if (v > hi)
                v = hi;
            else if (v < lo)
                v = lo;
            job.img[i][j] = v;
        }
    }
    job.rx.lo = job.xe[0];
    job.rx.hi = job.xe[nx];
    job.ry.lo = job.ye[0];
    job.ry.hi = job.ye[ny];
    job.rx.have = job.ry.have = 1;
    range_fixed(&job.rx, spec->xmin, spec->xmax, spec->xlog);
    range_fixed(&job.ry, spec->ymin, spec->ymax, spec->ylog);
    rc = render(&job, base);
out:
    free(job.xe);
    free(job.ye);
    free(job.img);
    free(cells);
    free(job.scratch);
    return rc;
}
