/* vmrheo: pictures of the tissue (cairo), coloured by a per-cell field.
 *
 * The picture shows the periodic tissue seen through the simulation box:
 * every cell is drawn together with its Lees-Edwards periodic images and the
 * drawing is clipped to the box, so cells that cross the boundary appear
 * whole on each side. One call writes BASE.png and/or BASE.svg, each
 * atomically (rendered in memory, written to a temporary name, renamed).
 * docs/pictures.md describes the layout and the colour conventions.
 */
#ifndef VMRHEO_PICTURE_H
#define VMRHEO_PICTURE_H

#include <stddef.h>
#include "vmrheo/status.h"
#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Output formats (bit flags); 0 means both. */
enum { VMR_PICTURE_PNG = 1, VMR_PICTURE_SVG = 2 };

/* How the field is turned into colours. */
enum {
    VMR_PICTURE_CONTINUOUS = 0, /* colour map with a colour bar */
    VMR_PICTURE_CLASSES = 1     /* 0 -> blue (liquid-like), 1 -> yellow (solid-like), with a legend */
};

/* Options of a picture; start from vmr_picture_opts_default(). */
typedef struct vmr_picture_opts {
    const double *field;         /* one value per cell; NULL = plain cells, no colour bar */
    int mode;                    /* VMR_PICTURE_CONTINUOUS or VMR_PICTURE_CLASSES */
    double vmin, vmax;           /* colour range; NaN (or vmin >= vmax) = from the finite values */
    const char *field_label;     /* colour-bar label (continuous mode); NULL or "" = none */
    const char *class_labels[2]; /* legend labels of class 0 and class 1 */
    int width;                   /* width of the picture in pixels (64 .. 16384) */
    const char *caption;         /* text above the box; NULL or "" = no caption line */
    double line_width;           /* cell edges, in pixels; 0 = no edges */
    int box_outline;             /* draw the outline of the box */
    int formats;                 /* VMR_PICTURE_PNG | VMR_PICTURE_SVG; 0 = both */
} vmr_picture_opts;

/* Pixel geometry of a picture: its size and where the box is drawn (the box
 * spans [box_x, box_x + box_w) x [box_y, box_y + box_h), y pointing down). */
typedef struct vmr_picture_layout {
    int width, height;
    int box_x, box_y, box_w, box_h;
} vmr_picture_layout;

/* Fill o with the defaults: no field, continuous, auto range, 800 px, 1 px edges, outline, both formats. */
VMR_API void vmr_picture_opts_default(vmr_picture_opts *o);

/* Default caption "p0 = 3.90  T = 2e-4  strain = 1.25  t = 1250" of s; VMR_ERR_INVALID if it was truncated. */
VMR_API int vmr_picture_caption(const vmr_sim *s, char *buf, size_t size);

/* Compute the pixel layout the picture of s with options o would have. */
VMR_API int vmr_picture_get_layout(const vmr_sim *s, const vmr_picture_opts *o,
                                   vmr_picture_layout *out);

/* Draw s and write base.png and/or base.svg (o may be NULL: the defaults). */
VMR_API int vmr_sim_picture(vmr_sim *s, const vmr_picture_opts *o, const char *base);

/* Width and height of a PNG file from its IHDR chunk (VMR_ERR_FORMAT if it is not a PNG). */
VMR_API int vmr_picture_png_size(const char *path, int *w, int *h);

#ifdef __cplusplus
}
#endif
#endif
