/* vmrheo: steady-state estimate from the time series of a sheared run.
 *
 * The samples x[i] (shear stress, shear rate, ...) are taken at a fixed step
 * interval together with the strain accumulated since the start of the run
 * segment. The estimator cuts the start-up transient, computes the mean of
 * the rest and its standard error by blocking (Flyvbjerg and Petersen 1989),
 * and tests the two halves of the kept series against each other for a
 * drift. docs/steady.md defines every quantity computed here.
 */
#ifndef VMRHEO_STEADY_H
#define VMRHEO_STEADY_H

#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Why a series is not steady (vmr_steady_result.reason). */
enum vmr_steady_reason {
    VMR_STEADY_OK = 0,        /* steady */
    VMR_STEADY_TOO_SHORT = 1, /* the transient never ended, or too few samples remain */
    VMR_STEADY_DRIFT = 2      /* the means of the two halves differ significantly */
};

/* Options of vmr_steady_estimate; the defaults are set by vmr_steady_opts_default. */
typedef struct vmr_steady_opts {
    double transient_strain;  /* cut until |strain| first reaches this (1.0) */
    double min_drop_fraction; /* and cut at least this fraction of the samples, in [0, 1] (0.0) */
    int min_blocks;           /* fewest blocks of an eligible blocking level, >= 4 (8) */
    double drift_threshold;   /* the series drifts if |drift| >= this, > 0 (3.0) */
} vmr_steady_opts;

/* Outcome of vmr_steady_estimate. */
typedef struct vmr_steady_result {
    double mean;    /* mean of the kept samples (NaN if none is kept) */
    double err;     /* standard error of mean from blocking (NaN if too short) */
    int n_used;     /* number of kept samples, x[first_used .. n-1] */
    int first_used; /* index of the first kept sample (n if none is kept) */
    int n_blocks;   /* independent blocks at the chosen blocking level (0 if too short) */
    int block_size; /* samples per block at the chosen level (0 if too short) */
    int plateau;    /* 1 if a higher eligible level confirmed the chosen one, else 0 */
    double drift;   /* (mean of 2nd half - mean of 1st half) / combined error (NaN if too short) */
    int steady;     /* 1 if steady (reason VMR_STEADY_OK), else 0 */
    int reason;     /* an enum vmr_steady_reason */
} vmr_steady_result;

/* Fill o with the defaults (transient strain 1, no minimum drop fraction,
 * 8 blocks, drift threshold 3). */
VMR_API void vmr_steady_opts_default(vmr_steady_opts *o);

/* Steady-state mean, error and flags of the series (strain[i], x[i]),
 * i = 0 .. n-1; o may be NULL for the defaults. A series that is not steady
 * is still a success (r->steady = 0, r->reason says why); VMR_ERR_INVALID
 * for NULL pointers, n < 0, non-finite samples or options out of range. */
VMR_API int vmr_steady_estimate(const double *strain, const double *x, int n,
                                const vmr_steady_opts *o, vmr_steady_result *r);

/* Mean of x[0 .. n-1] (already cut) and its blocking standard error, with
 * the chosen number of blocks and block size; needs min_blocks >= 4 and
 * n >= min_blocks (else VMR_ERR_INVALID). */
VMR_API int vmr_steady_block_error(const double *x, int n, int min_blocks, double *mean,
                                   double *err, int *n_blocks, int *block_size);

/* The error bound of a stop on precision (docs/steady.md "Stopping on
 * precision"): r as vmr_steady_estimate(strain, x, n, o, r); *bound the
 * largest over the blocking levels k with n_k >= min_blocks blocks of
 * SE_k (1 + confidence / sqrt(2 (n_k - 1))), an upper confidence bound of
 * the standard error of the mean (NaN with fewer than 4 x min_blocks kept
 * samples); *rising 1 if the coarsest level's SE exceeds the one before it
 * by more than that one's own uncertainty (the error has not levelled off),
 * else 0. confidence >= 0 and finite (else VMR_ERR_INVALID). */
VMR_API int vmr_steady_bound(const double *strain, const double *x, int n, const vmr_steady_opts *o,
                             double confidence, vmr_steady_result *r, double *bound, int *rising);

/* Short, static description of an enum vmr_steady_reason value. */
VMR_API const char *vmr_steady_reason(int reason);

#ifdef __cplusplus
}
#endif
#endif
