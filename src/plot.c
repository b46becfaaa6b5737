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

#if VMR_HAVE_PLPLOT
#include <plplot.h>
#endif

#include "internal.h"

#if VMR_HAVE_PLPLOT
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
#endif

void vmr_plot_spec_default(vmr_plot_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->xmin = spec->xmax = spec->ymin = spec->ymax = NAN;
    spec->legend = VMR_PLOT_LEGEND_TOP_LEFT;
}

#if VMR_HAVE_PLPLOT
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
#endif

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
            /* Error bars are data too: a range that cut them would hide how
             * uncertain a point is. */
            if (s[k].xerr && isfinite(s[k].xerr[i])) {
                double e = fabs(s[k].xerr[i]);
                if (plot_coord(s[k].x[i] + e, spec->xlog, &X))
                    range_add(rx, X);
                if (plot_coord(s[k].x[i] - e, spec->xlog, &X))
                    range_add(rx, X);
            }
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

static int series_style(const vmr_plot_series *s)
{
    return s->style ? s->style : VMR_PLOT_LINE;
}

#if VMR_HAVE_PLPLOT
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

/* Draw one series; buf holds 2*n doubles of scratch. */
static void draw_series(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t k, double *buf,
                        const plot_range *rx, const plot_range *ry)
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
            if (!plot_coord(s->y[i] - e, spec->ylog, &lo) || lo < ry->lo)
                lo = ry->lo; /* a bar reaching below the (log) axis: to its edge */
            plerry(1, &x, &lo, &hi);
        }
    }
    if (s->xerr) {
        plwidth(1.0);
        for (size_t i = 0; i < s->n; i++) {
            double x, y, lo, hi, e = s->xerr[i];
            if (!isfinite(e) || e <= 0.0 || !plot_coord(s->x[i], spec->xlog, &x) ||
                !plot_coord(s->y[i], spec->ylog, &y))
                continue;
            if (!plot_coord(s->x[i] + e, spec->xlog, &hi))
                continue;
            if (!plot_coord(s->x[i] - e, spec->xlog, &lo) || lo < rx->lo)
                lo = rx->lo; /* a bar reaching below the (log) axis: to its edge */
            plerrx(1, &lo, &hi, &y);
        }
    }
    plwidth(1.0);
}

static void draw_legend(int place, const vmr_plot_series *s, size_t n)
{
    if (place == VMR_PLOT_LEGEND_NONE)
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
    PLINT pos = PL_POSITION_VIEWPORT |
                (place == VMR_PLOT_LEGEND_OUTSIDE ? PL_POSITION_OUTSIDE : PL_POSITION_INSIDE);
    switch (place) {
    case VMR_PLOT_LEGEND_OUTSIDE: pos |= PL_POSITION_RIGHT; break; /* centred on the right side */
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


/* ---- Ticks of logarithmic axes ------------------------------------------
 * PLplot's "l" option labels every decade (131 labels on an axis of 131
 * decades run into a black bar) and labels nothing but the one decade inside
 * an axis spanning less than a decade; the ticks of log axes are therefore
 * chosen here and drawn by draw_log_axis. */

#endif

static int tick_push(vmr_plot_tick *t, size_t cap, size_t *n, double pos, int major,
                     const char *label)
{
    if (*n >= cap)
        return 0;
    t[*n].pos = pos;
    t[*n].major = major;
    snprintf(t[*n].label, sizeof t[*n].label, "%s", label ? label : "");
    (*n)++;
    return 1;
}

int vmr_plot_log_ticks(double lo, double hi, int maxlabels, vmr_plot_tick *ticks, size_t cap,
                       size_t *n)
{
    if (!ticks || !n || !(isfinite(lo) && isfinite(hi) && lo < hi) || maxlabels < 2)
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_log_ticks: need finite lo < hi, maxlabels >= 2");
    *n = 0;
    double d0 = ceil(lo - 1e-9), d1 = floor(hi + 1e-9);
    if (d1 - d0 >= 2.0) {
        /* Two or more decades inside: the smallest step of 1, 2, 5 x 10^k
         * decades that keeps the labels within maxlabels. */
        double step = 1.0;
        for (int k = 0;; k++) {
            static const double m[3] = {1.0, 2.0, 5.0};
            step = m[k % 3] * pow(10.0, (double)(k / 3));
            double first = ceil(lo / step - 1e-9) * step;
            double count = floor((hi - first) / step + 1e-9) + 1.0;
            if (count <= maxlabels || step > 1e6)
                break;
        }
        /* minor ticks: 2..9 x 10^k for a step of one decade, else every
         * decade (step <= 5) or every step/5 decades */
        double minor = step <= 5.0 ? 1.0 : step / 5.0;
        /* from a multiple of the minor step, so that the major ticks are hit */
        for (double d = floor(lo / minor) * minor; d <= hi + 1e-9; d += minor) {
            if (d >= lo - 1e-9) {
                double q = d / step;
                int major = fabs(q - nearbyint(q)) < 1e-6;
                char lab[32];
                snprintf(lab, sizeof lab, "10#u%.0f#d", d);
                if (!tick_push(ticks, cap, n, d, major, major ? lab : ""))
                    return VMR_OK;
            }
            if (step == 1.0)
                for (int j = 2; j <= 9; j++) {
                    double v = d + log10((double)j);
                    if (v > lo && v < hi && !tick_push(ticks, cap, n, v, 0, ""))
                        return VMR_OK;
                }
        }
        return VMR_OK;
    }
    /* Fewer than three decades inside: the labels 1, 2, 5 x 10^k, else 1, 2,
     * 3, 5 x 10^k, else 1..9 x 10^k, the first of these that puts three or
     * more labels on the axis, no two closer than span / maxlabels (so none
     * collide), with minor ticks at the other 1..9 x 10^k. */
    double span = hi - lo, mingap = span / maxlabels;
    static const int sets[3][9] = {{1, 2, 5}, {1, 2, 3, 5}, {1, 2, 3, 4, 5, 6, 7, 8, 9}};
    static const int nset[3] = {3, 4, 9};
    for (int k = 0; k < 3; k++) {
        double pos[64];
        int cnt = 0, ok = 1;
        for (double d = floor(lo); d <= hi && ok; d += 1.0)
            for (int j = 0; j < nset[k]; j++) {
                double v = d + log10((double)sets[k][j]);
                if (v < lo - 1e-12 || v > hi + 1e-12)
                    continue;
                if (cnt >= 64 || (cnt > 0 && v - pos[cnt - 1] < mingap)) {
                    ok = 0;
                    break;
                }
                pos[cnt++] = v;
            }
        if (!ok || cnt < 3 || cnt > maxlabels)
            continue;
        for (double d = floor(lo); d <= hi; d += 1.0)
            for (int m = 1; m <= 9; m++) {
                double v = d + log10((double)m);
                if (v < lo - 1e-12 || v > hi + 1e-12)
                    continue;
                int major = 0;
                for (int j = 0; j < nset[k]; j++)
                    major |= sets[k][j] == m;
                char lab[32];
                snprintf(lab, sizeof lab, "%.6g", (double)m * pow(10.0, d));
                if (!tick_push(ticks, cap, n, v, major, major ? lab : ""))
                    return VMR_OK;
            }
        return VMR_OK;
    }
    /* Narrower still: round values of a linear step in the values
     * themselves, 1, 2 or 5 x 10^k, at least two of them inside. */
    double vlo = pow(10.0, lo), vhi = pow(10.0, hi);
    double raw = (vhi - vlo) / 4.0;
    if (!(raw > 0) || !isfinite(raw)) {
        /* an axis too narrow for a double's resolution: its two ends */
        char lab[32];
        snprintf(lab, sizeof lab, "%.6g", vlo);
        tick_push(ticks, cap, n, lo, 1, lab);
        snprintf(lab, sizeof lab, "%.6g", vhi);
        tick_push(ticks, cap, n, hi, 1, lab);
        return VMR_OK;
    }
    double e = pow(10.0, floor(log10(raw))), step = e;
    if (raw >= 5 * e)
        step = 5 * e;
    else if (raw >= 2 * e)
        step = 2 * e;
    /* On a log axis the values crowd at the top: keep at most maxlabels,
     * the top two no closer than span / maxlabels, by widening the step,
     * but never below two labels. */
    for (;;) {
        double first = ceil(vlo / step - 1e-9) * step;
        double count = floor((vhi - first) / step + 1e-9) + 1.0;
        double last = first + (count - 1.0) * step;
        int crowded = count >= 2 && last - step > 0 && log10(last / (last - step)) < mingap;
        if ((count <= maxlabels && !crowded) || count <= 2)
            break;
        step *= 2.0;
    }
    for (double v = ceil(vlo / step - 1e-9) * step; v <= vhi * (1 + 1e-12); v += step) {
        if (!(v > 0))
            continue;
        char lab[32];
        /* the value rounded to the step, so that 0.30000000000000004 reads 0.3 */
        double r = nearbyint(v / step) * step;
        snprintf(lab, sizeof lab, "%.6g", r);
        if (!tick_push(ticks, cap, n, log10(r), 1, lab))
            break;
    }
    return VMR_OK;
}

#if VMR_HAVE_PLPLOT
#define PLOT_MAX_TICKS 512

static double text_glyphs(const char *t);

/* Draw a log axis (x: which = 0, y: 1) with the ticks of vmr_plot_log_ticks:
 * ticks on both sides of the box, labels on the bottom (left) side. Returns
 * the glyphs of the longest label (for the place of the axis title). */
static double draw_log_axis(const plot_range *rx, const plot_range *ry, int which)
{
    PLFLT sx0, sx1, sy0, sy1, vx0, vx1, vy0, vy1;
    plgspa(&sx0, &sx1, &sy0, &sy1); /* subpage in mm */
    plgvpd(&vx0, &vx1, &vy0, &vy1); /* viewport in subpage fractions */
    double wmm = (vx1 - vx0) * (sx1 - sx0), hmm = (vy1 - vy0) * (sy1 - sy0);
    const plot_range *r = which ? ry : rx;
    /* labels "10^-130" need about 20 mm side by side, horizontal y labels 12 mm above each other */
    int maxl = which ? (int)(hmm / 12.0) : (int)(wmm / 20.0);
    if (maxl < 2)
        maxl = 2;
    vmr_plot_tick t[PLOT_MAX_TICKS];
    size_t n = 0;
    if (vmr_plot_log_ticks(r->lo, r->hi, maxl, t, PLOT_MAX_TICKS, &n) != VMR_OK)
        return 0;
    double span = r->hi - r->lo, longest = 0;
    for (size_t i = 0; i < n; i++) {
        double len = t[i].major ? 3.0 : 1.5; /* mm, as PLplot's default ticks */
        PLFLT a[2], b[2];
        if (which == 0) {
            double l = len / hmm * (ry->hi - ry->lo);
            a[0] = a[1] = t[i].pos;
            b[0] = ry->lo;
            b[1] = ry->lo + l;
            plline(2, a, b);
            b[0] = ry->hi;
            b[1] = ry->hi - l;
            plline(2, a, b);
            if (t[i].major)
                plmtex("b", 1.6, (t[i].pos - r->lo) / span, 0.5, t[i].label);
        } else {
            double l = len / wmm * (rx->hi - rx->lo);
            a[0] = rx->lo;
            a[1] = rx->lo + l;
            b[0] = b[1] = t[i].pos;
            plline(2, a, b);
            a[0] = rx->hi;
            a[1] = rx->hi - l;
            plline(2, a, b);
            if (t[i].major) {
                plmtex("lv", 0.6, (t[i].pos - r->lo) / span, 1.0, t[i].label);
                double g = text_glyphs(t[i].label);
                if (g > longest)
                    longest = g;
            }
        }
    }
    return longest;
}

#endif

/* ---- Legend placement ---------------------------------------------------- */

/* 1 when the segment (x0,y0)-(x1,y1) meets the box [bx0,bx1] x [by0,by1]
 * (Liang-Barsky clipping). */
static int segment_meets_box(double x0, double y0, double x1, double y1, const double b[4])
{
    double t0 = 0.0, t1 = 1.0, dx = x1 - x0, dy = y1 - y0;
    double p[4] = {-dx, dx, -dy, dy};
    double q[4] = {x0 - b[0], b[1] - x0, y0 - b[2], b[3] - y0};
    for (int k = 0; k < 4; k++) {
        if (p[k] == 0.0) {
            if (q[k] < 0.0)
                return 0;
        } else {
            double t = q[k] / p[k];
            if (p[k] < 0.0) {
                if (t > t1)
                    return 0;
                if (t > t0)
                    t0 = t;
            } else {
                if (t < t0)
                    return 0;
                if (t < t1)
                    t1 = t;
            }
        }
    }
    return 1;
}

/* A value in plot-area fractions (0..1 inside the axes). */
static double frac(const plot_range *r, double v)
{
    return (v - r->lo) / (r->hi - r->lo);
}

/* 1 when something of the series is drawn inside box (plot-area fractions). */
static int series_meet_box(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t n,
                           const plot_range *rx, const plot_range *ry, const double box[4])
{
    for (size_t k = 0; k < n; k++) {
        int style = series_style(&s[k]);
        int lines = (style & (VMR_PLOT_LINE | VMR_PLOT_DASHED)) != 0;
        double px = 0, py = 0;
        int have = 0;
        for (size_t i = 0; i < s[k].n; i++) {
            double X, Y;
            if (!plot_coord(s[k].x[i], spec->xlog, &X) || !plot_coord(s[k].y[i], spec->ylog, &Y)) {
                have = 0;
                continue;
            }
            double fx = frac(rx, X), fy = frac(ry, Y);
            /* a symbol is about 2 % of the plot area wide */
            double sb[4] = {box[0] - 0.015, box[1] + 0.015, box[2] - 0.02, box[3] + 0.02};
            if (segment_meets_box(fx, fy, fx, fy, sb))
                return 1;
            if (lines && have && segment_meets_box(px, py, fx, fy, box))
                return 1;
            if (s[k].yerr && isfinite(s[k].yerr[i]) && s[k].yerr[i] > 0) {
                double hi, lo;
                if (plot_coord(s[k].y[i] + fabs(s[k].yerr[i]), spec->ylog, &hi)) {
                    if (!plot_coord(s[k].y[i] - fabs(s[k].yerr[i]), spec->ylog, &lo))
                        lo = ry->lo;
                    if (segment_meets_box(fx, frac(ry, lo), fx, frac(ry, hi), box))
                        return 1;
                }
            }
            if (s[k].xerr && isfinite(s[k].xerr[i]) && s[k].xerr[i] > 0) {
                double hi, lo;
                if (plot_coord(s[k].x[i] + fabs(s[k].xerr[i]), spec->xlog, &hi)) {
                    if (!plot_coord(s[k].x[i] - fabs(s[k].xerr[i]), spec->xlog, &lo))
                        lo = rx->lo;
                    if (segment_meets_box(frac(rx, lo), fy, frac(rx, hi), fy, box))
                        return 1;
                }
            }
            px = fx;
            py = fy;
            have = 1;
        }
    }
    return 0;
}

/* The box of a corner, 0.02 in from the axes as draw_legend puts it. */
static void corner_box(int corner, double bw, double bh, double b[4])
{
    int right = corner == VMR_PLOT_LEGEND_TOP_RIGHT || corner == VMR_PLOT_LEGEND_BOTTOM_RIGHT;
    int bottom = corner == VMR_PLOT_LEGEND_BOTTOM_LEFT || corner == VMR_PLOT_LEGEND_BOTTOM_RIGHT;
    b[0] = right ? 0.98 - bw : 0.02;
    b[1] = right ? 0.98 : 0.02 + bw;
    b[2] = bottom ? 0.02 : 0.98 - bh;
    b[3] = bottom ? 0.02 + bh : 0.98;
}

static int legend_place(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t n,
                        const plot_range *rx, const plot_range *ry, double bw, double bh,
                        int outside_ok, double box[4])
{
    int want = spec->legend;
    if (want == VMR_PLOT_LEGEND_NONE || want == VMR_PLOT_LEGEND_OUTSIDE)
        return want == VMR_PLOT_LEGEND_OUTSIDE && !outside_ok ? VMR_PLOT_LEGEND_TOP_LEFT : want;
    if (want < 0 || want > 3)
        want = VMR_PLOT_LEGEND_TOP_LEFT;
    int order[5] = {want, 0, 1, 2, 3};
    double b[4];
    if (bw < 0.96 && bh < 0.96)
        for (int k = 0; k < 5; k++) {
            corner_box(order[k], bw, bh, b);
            if (!series_meet_box(spec, s, n, rx, ry, b)) {
                if (box)
                    memcpy(box, b, sizeof b);
                return order[k];
            }
        }
    if (outside_ok)
        return VMR_PLOT_LEGEND_OUTSIDE;
    if (box)
        corner_box(want, bw, bh, box);
    return want;
}

static void xy_ranges(const vmr_plot_spec *spec, const vmr_plot_series *s, size_t n,
                      plot_range *rx, plot_range *ry)
{
    memset(rx, 0, sizeof *rx);
    memset(ry, 0, sizeof *ry);
    plot_series_ranges(spec, s, n, rx, ry);
    range_finish(rx, spec->xmin, spec->xmax, spec->xlog);
    range_finish(ry, spec->ymin, spec->ymax, spec->ylog);
}

int vmr_plot_ranges(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n,
                    double range[4])
{
    if (!spec || !range || (n > 0 && !series))
        return vmr_fail(VMR_ERR_INVALID, "vmr_plot_ranges: NULL argument");
    plot_range rx, ry;
    xy_ranges(spec, series, n, &rx, &ry);
    range[0] = rx.lo;
    range[1] = rx.hi;
    range[2] = ry.lo;
    range[3] = ry.hi;
    return VMR_OK;
}

int vmr_plot_legend_place(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n,
                          double bw, double bh, double box[4])
{
    if (!spec || (n > 0 && !series))
        return VMR_PLOT_LEGEND_NONE;
    plot_range rx, ry;
    xy_ranges(spec, series, n, &rx, &ry);
    return legend_place(spec, series, n, &rx, &ry, bw, bh, 1, box);
}

#if VMR_HAVE_PLPLOT
/* Glyphs of a PLplot text: UTF-8 continuation bytes and the escapes #u, #d
 * take no width, #gX is one Greek letter. (PLplot has no public call that
 * measures a string, so the legend's width is estimated from this at about
 * 0.62 character heights a glyph, a sans-serif average.) */
static double text_glyphs(const char *t)
{
    double g = 0;
    for (const unsigned char *p = (const unsigned char *)t; *p; p++) {
        if ((*p & 0xc0) == 0x80)
            continue;
        if (p[0] == '#' && (p[1] == 'u' || p[1] == 'd')) {
            p++;
            continue;
        }
        if (p[0] == '#' && p[1] == 'g' && p[2]) {
            p += 2;
            g += 1;
            continue;
        }
        g += 1;
    }
    return g;
}

/* Size of the legend box of pllegend below, in fractions of the viewport
 * (vw x vh mm): rows of 1.6 character heights, a sample line of 0.08 of the
 * width, the longest text, margins; 10 % added for safety. */
static void legend_size(const vmr_plot_series *s, size_t n, double vw, double vh, double *bw,
                        double *bh)
{
    PLFLT def, ht;
    plschr(0.0, 0.8);
    plgchr(&def, &ht);
    double tw = 0;
    size_t nl = 0;
    for (size_t k = 0; k < n; k++)
        if (s[k].label && s[k].label[0]) {
            double l = text_glyphs(s[k].label) * 0.62 * ht;
            if (l > tw)
                tw = l;
            nl++;
        }
    plschr(0.0, 1.0);
    *bw = 1.1 * (0.08 + (tw + 3.0 * ht) / vw);
    *bh = 1.1 * ((double)nl * 1.6 * ht + 1.0 * ht) / vh;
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
    double vx1 = job->map ? 0.80 : 0.95;
    plvpor(0.12, vx1, 0.12, 0.90);
    /* The legend's place: a corner free of data, else outside on the right,
     * where the plot area gives up the legend's width. */
    int place = spec->legend;
    if (place != VMR_PLOT_LEGEND_NONE) {
        PLFLT sx0, sx1, sy0, sy1;
        plgspa(&sx0, &sx1, &sy0, &sy1);
        double vw = (vx1 - 0.12) * (sx1 - sx0), vh = 0.78 * (sy1 - sy0), bw, bh;
        legend_size(job->series, job->nseries, vw, vh, &bw, &bh);
        place = legend_place(spec, job->series, job->nseries, &job->rx, &job->ry, bw, bh,
                             job->map == NULL, NULL);
        if (place == VMR_PLOT_LEGEND_OUTSIDE) {
            double right = vx1 - bw * (vx1 - 0.12) - 0.02;
            if (right < 0.45)
                right = 0.45;
            plvpor(0.12, right, 0.12, 0.90);
        }
    }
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
    /* Log axes get their ticks from vmr_plot_log_ticks (see there). */
    plbox(spec->xlog ? "bc" : xo, 0.0, 0, spec->ylog ? "bc" : yo, 0.0, 0);
    double ylong = 0;
    if (spec->xlog)
        draw_log_axis(&job->rx, &job->ry, 0);
    if (spec->ylog)
        ylong = draw_log_axis(&job->rx, &job->ry, 1);
    /* The y title as pllab puts it (5 character heights out), or further out
     * when the labels of a log axis are longer (0.0011 reaches 4.3). */
    double ydisp = 0.6 + 0.7 * ylong + 1.6;
    if (ydisp < 5.0)
        ydisp = 5.0;
    pllab(spec->xlabel ? spec->xlabel : "", "", spec->title ? spec->title : "");
    plmtex("l", ydisp, 0.5, 0.5, spec->ylabel ? spec->ylabel : "");
    for (size_t k = 0; k < job->nseries; k++)
        draw_series(spec, &job->series[k], k, job->scratch, &job->rx, &job->ry);
    draw_legend(place, job->series, job->nseries);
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
    xy_ranges(spec, series, n, &job.rx, &job.ry);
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

#else /* !VMR_HAVE_PLPLOT */

static int no_plplot(const char *base)
{
    return vmr_fail(VMR_ERR_UNSUPPORTED, "plot %s: vmrheo was built without PLplot (VMR_WITH_PLPLOT=OFF)",
                    base ? base : "");
}

int vmr_plot_xy(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n, const char *base)
{
    return no_plplot(base);
}

int vmr_plot_heatmap(const vmr_plot_spec *spec, const vmr_plot_map *map, const vmr_plot_series *lines,
                     size_t nlines, const char *base)
{
    return no_plplot(base);
}

#endif
