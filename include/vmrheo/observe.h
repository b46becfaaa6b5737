/* vmrheo: per-cell observables of a tissue snapshot.
 *
 * Cell shapes (area second moment, aspect ratio, major-axis angle), the
 * liquid-like / solid-like classification of cells by perimeter and by
 * stress, and a by-name accessor of per-cell fields for output code. The
 * histograms of per-cell quantities and of the major axis orientation are
 * in vmrheo/histogram.h, included here for programs written before the
 * split. docs/observables.md defines every quantity computed here.
 */
#ifndef VMRHEO_OBSERVE_H
#define VMRHEO_OBSERVE_H

#include "vmrheo/status.h"
#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Shape of one cell. */
typedef struct vmr_cell_shape {
    double area, perimeter;
    double shape_index;  /* P / sqrt(A0) (NaN from vmr_polygon_shape) */
    double aspect_ratio; /* sqrt(lambda_max / lambda_min) of q, >= 1 */
    double angle;        /* major axis vs the flow (x) direction, radians in (-pi/2, pi/2] */
    double cx, cy;       /* area centroid, in the frame of the cell's first vertex as stored
                          * (may lie outside the box) */
    double q[3];         /* area second moment about the centroid: xx, xy, yy */
} vmr_cell_shape;

/* Shape of a simple polygon of n >= 3 vertices, either orientation (shape_index NaN).
 * A self-intersecting polygon whose second moment is not positive definite
 * returns VMR_ERR_NUMERIC with out filled except aspect_ratio and angle (NaN). */
VMR_API int vmr_polygon_shape(const double *x, const double *y, int n, vmr_cell_shape *out);

/* Shapes of all vmr_sim_ncells(s) cells, shape_index = P_i / sqrt(A0_i). A
 * self-intersecting cell (a bowtie, which the dynamics allows) is not an
 * error: its aspect_ratio and angle are NaN (vmr_orient_hist_add_shapes
 * leaves it out and counts it). */
VMR_API int vmr_sim_cell_shapes(vmr_sim *s, vmr_cell_shape *out);

/* Scalar measure sigma_i of a cell stress tensor used for the classification. */
enum vmr_class_measure {
    VMR_CLASS_SIGMA_XY = 0,        /* sigma_xy, the shear component the paper calls sigma */
    VMR_CLASS_SHEAR_MAGNITUDE = 1, /* sqrt(((sxx - syy)/2)^2 + sxy^2), the maximal shear stress */
    VMR_CLASS_DEVIATORIC_NORM = 2  /* Frobenius norm of the deviatoric part (sqrt(2) x the above) */
};

/* Options of the classification; set the defaults with vmr_class_opts_default. */
typedef struct vmr_class_opts {
    double perimeter_threshold; /* solid-like if |p_i - p0| > this, >= 0 (0.02) */
    double stress_threshold;    /* solid-like if |sigma_i| > this, >= 0 (0.02) */
    int stress_measure;         /* enum vmr_class_measure (VMR_CLASS_SIGMA_XY) */
    int stress_convention;      /* enum vmr_stress_convention (VMR_STRESS_PAPER) */
} vmr_class_opts;

/* Fill o with the defaults (thresholds 0.02, sigma_xy, paper convention). */
VMR_API void vmr_class_opts_default(vmr_class_opts *o);

/* The measure of one stress tensor {xx, xy, yy}; NaN for an unknown measure. */
VMR_API double vmr_stress_measure(const double sigma[3], int measure);

/* Per-cell classes (1 solid-like) by perimeter and stress, fractions solid/N; NULLs allowed. */
VMR_API int vmr_sim_cell_classes(vmr_sim *s, const vmr_class_opts *o, int *perim_solid,
                                 int *stress_solid, double *frac_perim, double *frac_stress);

/* Named per-cell field into out[0 .. N-1] (o: stress options); VMR_ERR_NOTFOUND if unknown. */
VMR_API int vmr_sim_cell_field(vmr_sim *s, const char *name, const vmr_class_opts *o,
                               double *out);

/* Name of field i = 0, 1, ... for vmr_sim_cell_field; NULL after the last. */
VMR_API const char *vmr_cell_field_name(int i);
/* The fields of s, i = 0, 1, ...: those of vmr_cell_field_name, then the
 * fields of its model ("polarity" when active.model = abp); NULL after the
 * last. A passive tissue has exactly the fields of vmr_cell_field_name. */
VMR_API const char *vmr_sim_cell_field_name(const vmr_sim *s, int i);

#ifdef __cplusplus
}
#endif

/* after this header's definitions: histogram.h includes it back */
#include "vmrheo/histogram.h"
#endif
