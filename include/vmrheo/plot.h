/* vmrheo: small plotting layer over PLplot (x-y plots and heat maps).
 *
 * One call writes one figure to BASE.png and BASE.svg (or only one of them),
 * each atomically. PLplot keeps global state, so these functions must not be
 * called from two threads at once; calling them repeatedly is fine.
 */
#ifndef VMRHEO_PLOT_H
#define VMRHEO_PLOT_H

#include <stddef.h>
#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Drawing style of a series (bit flags). */
enum { VMR_PLOT_LINE = 1, VMR_PLOT_POINTS = 2, VMR_PLOT_DASHED = 4 };
/* Output formats (bit flags); 0 means both. */
enum { VMR_PLOT_PNG = 1, VMR_PLOT_SVG = 2 };
/* Legend placement. */
enum {
    VMR_PLOT_LEGEND_NONE = -1,
    VMR_PLOT_LEGEND_TOP_LEFT = 0,
    VMR_PLOT_LEGEND_TOP_RIGHT = 1,
    VMR_PLOT_LEGEND_BOTTOM_LEFT = 2,
    VMR_PLOT_LEGEND_BOTTOM_RIGHT = 3,
    VMR_PLOT_LEGEND_OUTSIDE = 4 /* right of the plot area */
};
/* A legend is kept off the data: the corner asked for is used when its box
 * holds no point, line or error bar of a series (in plotted coordinates);
 * else the first such corner of top-left, top-right, bottom-left,
 * bottom-right; else the legend goes outside, right of the plot area (of
 * a heat map, whose colour bar is there: the corner asked for). */

/* One data series. Points with a non-finite coordinate, or a non-positive
 * one on a log axis, are skipped (a line is broken there). */
typedef struct vmr_plot_series {
    const double *x, *y;
    const double *yerr; /* symmetric error bars, or NULL */
    size_t n;
    const char *label;  /* legend text; NULL or "" keeps it out of the legend */
    int style;          /* VMR_PLOT_LINE | VMR_PLOT_POINTS | VMR_PLOT_DASHED; 0 = line */
    int color;          /* 0 = next colour of the palette, k >= 1 = palette colour k */
    int symbol;         /* 0 = next symbol, k >= 1 = symbol k of a fixed list */
    const double *xerr; /* symmetric error bars in x, or NULL (last, so that positional
                         * initialisers of the fields above stay valid) */
} vmr_plot_series;

/* Axes and page of an x-y plot or a heat map. Ranges that are NaN (or have
 * min >= max) are taken from the data. */
typedef struct vmr_plot_spec {
    const char *title, *xlabel, *ylabel; /* PLplot text escapes (#gs = sigma) allowed */
    int xlog, ylog;                      /* logarithmic axes */
    double xmin, xmax, ymin, ymax;
    int width, height;                   /* pixels; 0 = 800 x 600 */
    int legend;                          /* VMR_PLOT_LEGEND_* */
    int formats;                         /* VMR_PLOT_PNG | VMR_PLOT_SVG; 0 = both */
} vmr_plot_spec;

/* Colour map data of a heat map: z[j*nx + i] is the value at (x[i], y[j]);
 * x and y are increasing cell centres. NaN cells stay blank; values beyond
 * [zmin, zmax] (including infinities) take the end colours. */
typedef struct vmr_plot_map {
    const double *x, *y, *z;
    size_t nx, ny;
    double zmin, zmax; /* NaN = from the finite data */
    int zlog;          /* colour by log10(z) (non-positive cells stay blank) */
    const char *zlabel;
} vmr_plot_map;

/* One tick of a logarithmic axis, in plotted coordinates (log10 of the value). */
typedef struct vmr_plot_tick {
    double pos;
    int major;      /* 1: a labelled tick, 0: a minor (unlabelled) one */
    char label[32]; /* PLplot text: "10#u-20#d" or a plain number such as "0.5" */
} vmr_plot_tick;

/* Ticks of a logarithmic axis from 10^lo to 10^hi (lo < hi in log10). At
 * most maxlabels (>= 2) major ticks: with three or more decades inside the
 * axis, decades every 1, 2, 5, 10, 20, 50, ... decades (the smallest step that
 * keeps within maxlabels), minor ticks at 2..9 x 10^k when the step is one
 * decade, else at every decade or every step/5 decades. With fewer, labels at
 * 1, 2, 5 x 10^k (else 1, 2, 3, 5, else 1..9), the first set giving three or
 * more labels none closer than (hi - lo) / maxlabels, minor ticks at the other
 * 1..9 x 10^k; narrower axes get at least two labels at round values of a
 * linear step of 1, 2, 5 x 10^k in the values, e.g. 0.0032, 0.0034, 0.0036,
 * 0.0038 between 0.0031 and 0.0039. Returns VMR_OK and the number of ticks
 * written into ticks[0..cap) in *n. */
VMR_API int vmr_plot_log_ticks(double lo, double hi, int maxlabels, vmr_plot_tick *ticks,
                               size_t cap, size_t *n);

/* The axis ranges vmr_plot_xy draws, in plotted coordinates (log10 on log
 * axes): range[0..3] = xlo, xhi, ylo, yhi. They hold every point with its
 * error bars in x and y (an error bar reaching below 0 on a log axis is cut at
 * the axis), or the ranges the spec fixes. */
VMR_API int vmr_plot_ranges(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n,
                            double range[4]);

/* Where vmr_plot_xy puts a legend box of bw x bh (fractions of the plot
 * area's width and height): a VMR_PLOT_LEGEND_* corner or
 * VMR_PLOT_LEGEND_OUTSIDE (see above); VMR_PLOT_LEGEND_NONE if spec asks for none.
 * box (may be NULL) receives the box in plot-area fractions x0, x1, y0, y1 (y up)
 * for a corner. */
VMR_API int vmr_plot_legend_place(const vmr_plot_spec *spec, const vmr_plot_series *series,
                                  size_t n, double bw, double bh, double box[4]);

/* Fill spec with the defaults (automatic ranges, linear axes, legend top left, both formats). */
VMR_API void vmr_plot_spec_default(vmr_plot_spec *spec);

/* x-y plot of n series, written to base.png and/or base.svg. */
VMR_API int vmr_plot_xy(const vmr_plot_spec *spec, const vmr_plot_series *series, size_t n,
                        const char *base);

/* Heat map with a colour bar, and optional overlaid lines, written to base.png and/or base.svg. */
VMR_API int vmr_plot_heatmap(const vmr_plot_spec *spec, const vmr_plot_map *map,
                             const vmr_plot_series *lines, size_t nlines, const char *base);

#ifdef __cplusplus
}
#endif
#endif
