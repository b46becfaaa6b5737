/* vmrheo: accumulating histograms of per-cell quantities and of the major
 * axis orientation of the cells (docs/observables.md). */
#ifndef VMRHEO_HISTOGRAM_H
#define VMRHEO_HISTOGRAM_H

#include "vmrheo/status.h"
#include "vmrheo/sim.h"
#include "vmrheo/observe.h" /* vmr_class_opts, vmr_cell_shape */

#ifdef __cplusplus
extern "C" {
#endif

/* Accumulating histogram of weighted samples over uniform bins on [lo, hi). */
typedef struct vmr_hist vmr_hist;

/* New empty histogram of nbins >= 1 bins over [lo, hi), lo < hi finite. */
VMR_API int vmr_hist_create(int nbins, double lo, double hi, vmr_hist **out);
/* Free *h and set it to NULL. */
VMR_API void vmr_hist_free(vmr_hist **h);
/* Empty all bins and counters. */
VMR_API void vmr_hist_reset(vmr_hist *h);
/* Add x with weight w >= 0 (x < lo: underflow, x >= hi: overflow). */
VMR_API int vmr_hist_add(vmr_hist *h, double x, double weight);
/* Add n values with weight 1. */
VMR_API int vmr_hist_add_values(vmr_hist *h, const double *x, int n);
/* Add the named per-cell field (see vmr_sim_cell_field) of every cell, weight 1. */
VMR_API int vmr_hist_add_cell_field(vmr_hist *h, vmr_sim *s, const char *name,
                                    const vmr_class_opts *o);
/* Number of bins. */
VMR_API int vmr_hist_nbins(const vmr_hist *h);
/* Edges [lo, hi) of bin i. */
VMR_API int vmr_hist_bin_range(const vmr_hist *h, int i, double *lo, double *hi);
/* Summed weight in bin i (NaN if i is out of range). */
VMR_API double vmr_hist_count(const vmr_hist *h, int i);
/* count_i / (total weight x bin width), out-of-range samples included in the total. */
VMR_API double vmr_hist_density(const vmr_hist *h, int i);
/* Summed weight of the samples below lo. */
VMR_API double vmr_hist_underflow(const vmr_hist *h);
/* Summed weight of the samples at or above hi. */
VMR_API double vmr_hist_overflow(const vmr_hist *h);
/* Summed weight of all samples, in range or not. */
VMR_API double vmr_hist_total_weight(const vmr_hist *h);
/* Number of add calls that were accepted. */
VMR_API long vmr_hist_nsamples(const vmr_hist *h);
/* Write bin_lo,bin_hi,center,count,density (header and one row per bin), atomically. */
VMR_API int vmr_hist_write_csv(const vmr_hist *h, const char *path);

/* Histogram of the major-axis angle over [-90, 90) degrees with the mean
 * aspect ratio of the cells in each angular bin (Fig. 1(c) of the paper). */
typedef struct vmr_orient_hist vmr_orient_hist;

/* New empty orientation histogram of nbins >= 1 equal bins over [-90, 90) degrees. */
VMR_API int vmr_orient_hist_create(int nbins, vmr_orient_hist **out);
/* Free *h and set it to NULL. */
VMR_API void vmr_orient_hist_free(vmr_orient_hist **h);
/* Empty all bins. */
VMR_API void vmr_orient_hist_reset(vmr_orient_hist *h);
/* Add one axis: angle in radians (taken modulo pi), aspect ratio finite and > 0. */
VMR_API int vmr_orient_hist_add(vmr_orient_hist *h, double angle, double aspect_ratio);
/* Add the axes of n shapes; a self-intersecting cell's shape (angle and
 * aspect ratio NaN, from vmr_sim_cell_shapes) is left out and counted. */
VMR_API int vmr_orient_hist_add_shapes(vmr_orient_hist *h, const vmr_cell_shape *sh, int n);
/* Add the axes of every cell of s. */
VMR_API int vmr_orient_hist_add_sim(vmr_orient_hist *h, vmr_sim *s);
/* Number of bins. */
VMR_API int vmr_orient_hist_nbins(const vmr_orient_hist *h);
/* Edges [lo, hi) of bin i, in degrees. */
VMR_API int vmr_orient_hist_bin_range(const vmr_orient_hist *h, int i, double *lo, double *hi);
/* Number of axes in bin i (-1 if i is out of range). */
VMR_API long vmr_orient_hist_count(const vmr_orient_hist *h, int i);
/* Mean aspect ratio in bin i (NaN if the bin is empty or i is out of range). */
VMR_API double vmr_orient_hist_mean_aspect_ratio(const vmr_orient_hist *h, int i);
/* Number of axes added. */
VMR_API long vmr_orient_hist_nsamples(const vmr_orient_hist *h);
/* Number of self-intersecting cells left out (no axis); the set function
 * restores it with the state below. */
VMR_API long vmr_orient_hist_nskipped(const vmr_orient_hist *h);
VMR_API int vmr_orient_hist_set_skipped(vmr_orient_hist *h, long n);
/* Write angle_lo,angle_hi,angle_center,count,fraction,mean_aspect_ratio, atomically. */
VMR_API int vmr_orient_hist_write_csv(const vmr_orient_hist *h, const char *path);

/* Exact state of a histogram (nbins bin weights, under/overflow, total
 * weight, samples), to save and restore it bit for bit. */
VMR_API int vmr_hist_get_state(const vmr_hist *h, double *bins, double *under, double *over, double *total,
                               long *n);
VMR_API int vmr_hist_set_state(vmr_hist *h, const double *bins, double under, double over, double total,
                               long n);
/* Exact state of an orientation histogram (counts and summed aspect ratios per bin, samples). */
VMR_API int vmr_orient_hist_get_state(const vmr_orient_hist *h, double *counts, double *ar_sums, long *n);
VMR_API int vmr_orient_hist_set_state(vmr_orient_hist *h, const double *counts, const double *ar_sums, long n);

#ifdef __cplusplus
}
#endif
#endif
