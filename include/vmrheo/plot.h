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
    VMR_PLOT_LEGEND_BOTTOM_RIGHT = 3
};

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
