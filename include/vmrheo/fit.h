/* vmrheo: the fits that obtain the constants of the constitutive model
 * (vmrheo/model.h) from simulation data (docs/model.md, "Fits").
 *
 * Two levels. The single fits (vmr_fit_herschel_bulkley, vmr_fit_yield_line,
 * ...) fit one functional form to arrays. The pipelines (vmr_fit_hb_run,
 * vmr_fit_liquid_run, vmr_fit_fstar_run, vmr_fit_tau_run, vmr_fit_pstar_run,
 * vmr_fit_classify_run, vmr_fit_all_run) are the paper's procedures on the
 * rows of measured flow curves (vmr_fit_data): they select the points, run
 * the single fits, combine them (pooled B and n, the common C of the yield
 * lines, ...) and write what they obtain into a vmr_model_params with its
 * standard errors. `vmrheo fit` is a shell around them.
 *
 * Every pipeline takes an options struct (filled by its _opts_default
 * function) and fills a result struct (freed by its _result_free function).
 * On failure a pipeline keeps in its result, and in the parameters, what the
 * stages before the failure obtained (result.stage says how far it got),
 * so that a caller can report them.
 */
#ifndef VMRHEO_FIT_H
#define VMRHEO_FIT_H

#include <stddef.h>
#include "vmrheo/model.h"
#include "vmrheo/status.h"
#include "vmrheo/table.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- single fits ---- */

#define VMR_FIT_MAX_PAR 4

/* Result of a fit with few parameters: values, standard errors, covariance. */
typedef struct vmr_fit_result {
    int npar;
    double par[VMR_FIT_MAX_PAR];
    double err[VMR_FIT_MAX_PAR];  /* 0 for a fixed parameter */
    int fixed[VMR_FIT_MAX_PAR];   /* 1 if the parameter was held fixed */
    double cov[VMR_FIT_MAX_PAR][VMR_FIT_MAX_PAR];
    double chi2;  /* weighted sum of squared residuals */
    int dof;      /* points - free parameters */
    int npoints;
    int weighted; /* 1 if the data errors were used as weights */
} vmr_fit_result;

/* Parameter indices of the fits. */
enum { VMR_HB_SIGMA_Y = 0, VMR_HB_B = 1, VMR_HB_N = 2 };
enum { VMR_YIELD_C = 0, VMR_YIELD_PSTAR = 1 };
enum { VMR_PSTAR_T_C = 0, VMR_PSTAR_T_A = 1, VMR_PSTAR_T_B = 2 };
/* former spelling of the p0*(T) indices */
enum { VMR_PSTART_C = 0, VMR_PSTART_A = 1, VMR_PSTART_B = 2 };
enum { VMR_LIQ_A = 0, VMR_LIQ_ALPHA = 1, VMR_LIQ_P0M = 2 };
enum { VMR_TAU_TAU0 = 0, VMR_TAU_ALPHA = 1, VMR_TAU_P0M = 2 };
enum { VMR_LINE_INTERCEPT = 0, VMR_LINE_SLOPE = 1 };

/* Herschel-Bulkley sigma = sigma_y + B gdot^n (err may be NULL: unweighted). */
VMR_API int vmr_fit_herschel_bulkley(const double *gdot, const double *sigma, const double *err,
                                     size_t n, vmr_fit_result *out);

/* Yield line sigma_y = C (p0* - p0); fix_C finite keeps C fixed. */
VMR_API int vmr_fit_yield_line(const double *p0, const double *sigma_y, const double *err,
                               size_t n, double fix_C, vmr_fit_result *out);

/* p0*(T) = c [1 - a ln(1 + b T)]. */
VMR_API int vmr_fit_pstar_T(const double *T, const double *pstar, const double *err, size_t n,
                            vmr_fit_result *out);

/* Liquid branch sigma = A gdot / (p0 - p0m)^alpha, fitted in log; fix_* finite keeps it fixed. */
VMR_API int vmr_fit_liquid(const double *p0, const double *gdot, const double *sigma,
                           const double *err, size_t n, double fix_alpha, double fix_p0m,
                           vmr_fit_result *out);

/* Relaxation time tau = tau0 (p0 - p0m)^(-alpha), fitted in log. */
VMR_API int vmr_fit_tau(const double *p0, const double *tau, const double *err, size_t n,
                        double fix_alpha, double fix_p0m, vmr_fit_result *out);

/* Straight line y = intercept + slope x (tau against 1/gdot_c). */
VMR_API int vmr_fit_line(const double *x, const double *y, const double *err, size_t n,
                         vmr_fit_result *out);

/* One measured flow curve, for the fits of sigma* and delta. */
typedef struct vmr_fit_curve {
    double p0, T;
    size_t n;
    const double *sigma, *gdot, *gdot_err; /* gdot_err may be NULL */
} vmr_fit_curve;

/* Result of the fit of sigma* and delta: one sigma* per curve and a shared delta. */
typedef struct vmr_fit_fstar_result {
    double delta, delta_err;
    size_t ncurves;
    double *sigma_star, *sigma_star_err; /* [ncurves] */
    double chi2;
    int dof, npoints, weighted;
} vmr_fit_fstar_result;

/* Fit sigma* of each stress-controlled curve and a shared delta (fix_delta
 * finite keeps it), the other constants from base, in ln gdot. */
VMR_API int vmr_fit_fstar(const vmr_model_params *base, const vmr_fit_curve *curves,
                          size_t ncurves, double fix_delta, vmr_fit_fstar_result *out);

/* Free the arrays of a sigma* fit result. */
VMR_API void vmr_fit_fstar_result_free(vmr_fit_fstar_result *r);

/* kappa of sigma* = kappa T^1.5 (p0 - p0m)^1.5 (proportional fit). */
VMR_API int vmr_fit_kappa(const double *p0, const double *T, const double *sigma_star,
                          const double *err, size_t n, double p0m, vmr_fit_result *out);

/* Rate of the stress jump of a rate-controlled curve: geometric mean of the
 * two consecutive rates with the largest rise of ln(sigma/gdot); jump (may be
 * NULL) receives the stress difference across it. Rates must not decrease;
 * points at the same rate (several seeds) enter with their mean stress. */
VMR_API int vmr_fit_jump_rate(const double *gdot, const double *sigma, size_t n, double *gdot_c,
                              double *jump);

/* ---- Classifying a simulated flow curve ---- */

/* Thresholds on G = d ln sigma / d ln gdot between consecutive points
 * (docs/model.md, "Classifying simulated flow curves"). */
typedef struct vmr_fit_class_opts {
    double dst_slope;     /* G_max >= this: DST (default 2) */
    double newtonian_tol; /* G_max <= 1 + this: Newtonian-like, no thickening (default 0.2) */
} vmr_fit_class_opts;

/* The defaults above. */
VMR_API void vmr_fit_class_opts_default(vmr_fit_class_opts *o);

typedef struct vmr_fit_class {
    int cls;            /* enum vmr_model_class */
    double G_max;       /* steepest G between consecutive points; INFINITY when gdot falls as
                         * sigma rises (an S-shaped stress-controlled curve) */
    double G_lo, G_hi;  /* G_max two standard errors down and up (NaN without errors) */
    double from, to;    /* control values (gdot or sigma) bounding the steepest interval */
    size_t npoints;     /* distinct control values */
    int uncertain;      /* G_lo and G_hi fall in different classes */
} vmr_fit_class;

/* Classify one measured curve. Rate control: x = gdot (non-decreasing), y =
 * sigma; stress control: x = sigma (non-decreasing), y = gdot. err: standard
 * errors of y, or NULL. Points at the same x (several seeds) enter with their
 * mean, whose error is the larger of the propagated error and the spread. */
VMR_API int vmr_fit_classify(const double *x, const double *y, const double *err, size_t n,
                             int stress_control, const vmr_fit_class_opts *opts, vmr_fit_class *out);

/* ---- measured flow curves: the input of the pipelines ---- */

/* Which rows of a flow curve a step uses. */
enum vmr_fit_control {
    VMR_FIT_ANY = -1,   /* every row (a row without a control column is any) */
    VMR_FIT_RATE = 0,   /* rate-controlled rows */
    VMR_FIT_STRESS = 1  /* stress-controlled rows */
};

/* One measured point of a flow curve (a row of flowcurve.csv or sweep.csv). */
typedef struct vmr_fit_row {
    double p0, T;
    double sigma, sigma_err; /* sigma_err NaN when unknown */
    double gdot, gdot_err;   /* gdot_err NaN when unknown */
    int control;             /* enum vmr_fit_control (VMR_FIT_ANY: not recorded) */
    int steady;              /* 0 for a point that did not reach a steady state */
} vmr_fit_row;

/* A growable set of rows. Zero-initialise, add rows, free with vmr_fit_data_free. */
typedef struct vmr_fit_data {
    vmr_fit_row *row;
    size_t n, cap;
} vmr_fit_data;

/* Append one row (copied). */
VMR_API int vmr_fit_data_add(vmr_fit_data *d, const vmr_fit_row *r);

/* Append the rows of a CSV table with columns sigma, gdot and optionally
 * sigma_err, gdot_err, control (rate|stress), steady (0/1, true/false,
 * yes/no), p0, T. A table without a p0 (T) column takes p0 (T) for every row;
 * NaN there makes the missing column an error (VMR_ERR_NOTFOUND, the detail
 * names file and column). Bad cells: VMR_ERR_FORMAT naming file, line and
 * column. On failure the rows read before the bad one stay in d. */
VMR_API int vmr_fit_data_add_table(vmr_fit_data *d, const vmr_table *t, double p0, double T);

/* vmr_table_read and vmr_fit_data_add_table in one call. */
VMR_API int vmr_fit_data_read(vmr_fit_data *d, const char *path, double p0, double T);

/* Free the rows and zero d. */
VMR_API void vmr_fit_data_free(vmr_fit_data *d);

/* The rows of one (p0, T): indices into vmr_fit_data.row, sorted by gdot
 * (sigma for stress-controlled rows); rows of equal key stay in file order. */
typedef struct vmr_fit_group {
    double p0, T;
    size_t n;
    size_t *idx;
} vmr_fit_group;

/* The curves of a data set, sorted by T, then p0. */
typedef struct vmr_fit_groups {
    size_t n;
    vmr_fit_group *g;
} vmr_fit_groups;

/* Group the usable rows of d (of this control unless VMR_FIT_ANY, steady
 * unless include_unsteady, gdot > 0 and sigma > 0) by (p0, T). A row
 * without a recorded control goes with every control. */
VMR_API int vmr_fit_group_rows(const vmr_fit_data *d, int control, int include_unsteady,
                               vmr_fit_groups *out);

/* Free the groups and zero g. */
VMR_API void vmr_fit_groups_free(vmr_fit_groups *g);

/* The data errors e[0..n-1] for a weighted fit, or NULL (an unweighted fit)
 * when none is finite and > 0. */
VMR_API const double *vmr_fit_errors_or_null(const double *e, size_t n);

/* Set every standard error of e to NaN (= not fitted). */
VMR_API void vmr_fit_errors_clear(vmr_model_params *e);

/* ---- pipeline: the solid branch (Herschel-Bulkley, yield lines, p0*(T)) ---- */

typedef struct vmr_fit_hb_opts {
    int control;          /* rows used (default VMR_FIT_ANY) */
    int include_unsteady; /* default 0 */
    int automatic;        /* pick the solid-branch points of each curve (vmr_fit_solid_start); default 0 */
    double gdot_min, gdot_max; /* rate window of the HB fits; NaN = open (default) */
    double sigma_y_min;   /* yield stresses <= this stay out of the yield lines (default 0) */
    double fix_C;         /* finite: C of the yield lines held at this value (default NaN) */
} vmr_fit_hb_opts;

/* The defaults above. */
VMR_API void vmr_fit_hb_opts_default(vmr_fit_hb_opts *o);

/* What became of one curve or one temperature in a pipeline. */
enum vmr_fit_status {
    VMR_FIT_USED = 0,       /* fitted and used */
    VMR_FIT_LIQUID = 1,     /* liquid-like curve: no solid branch (automatic selection) */
    VMR_FIT_TOO_FEW = 2,    /* too few points (or curves) for the fit */
    VMR_FIT_NO_FIT = 3,     /* the fit failed; the detail says why */
    VMR_FIT_OUTSIDE = 4     /* outside the window where the step applies */
};

/* Length of the detail texts of the pipeline results. */
#define VMR_FIT_DETAIL_LEN 256

/* One curve of the HB step. */
typedef struct vmr_fit_hb_curve {
    double p0, T;
    int status;        /* enum vmr_fit_status */
    size_t first;      /* first point of the solid branch in the group (automatic selection) */
    size_t npoints;    /* points in the rate window (those fitted when USED) */
    vmr_fit_result fit; /* par[VMR_HB_SIGMA_Y], par[VMR_HB_B], par[VMR_HB_N] when USED */
    char detail[VMR_FIT_DETAIL_LEN]; /* why the fit failed (NO_FIT) */
} vmr_fit_hb_curve;

/* One temperature of the yield lines sigma_y = C (p0* - p0). */
typedef struct vmr_fit_yield_temp {
    double T;
    size_t ncurves;  /* curves with sigma_y > sigma_y_min at this T */
    int first_status; /* enum vmr_fit_status of the first pass (C free unless fix_C) */
    int status;      /* of the last pass; USED when the line is in vmr_fit_hb_result.line */
    char detail[VMR_FIT_DETAIL_LEN];
} vmr_fit_yield_temp;

/* A fitted yield line. C_err = 0 when C was held (common or fixed). */
typedef struct vmr_fit_yield_line_fit {
    double T, C, C_err, pstar, pstar_err;
} vmr_fit_yield_line_fit;

/* How the HB step set p0*. */
enum vmr_fit_pstar_mode {
    VMR_FIT_PSTAR_NONE = 0,  /* no yield line: p0* kept */
    VMR_FIT_PSTAR_FIXED = 1, /* one temperature: pstar (and C) from its line */
    VMR_FIT_PSTAR_KEPT = 2,  /* 2 or 3 temperatures: too few for c, a, b; kept */
    VMR_FIT_PSTAR_T = 3      /* >= 4 temperatures: c, a, b of p0*(T) fitted */
};

/* Stages of the HB step, in order (vmr_fit_hb_result.stage: the last one completed). */
enum { VMR_FIT_HB_CURVES = 1, VMR_FIT_HB_POOLED = 2, VMR_FIT_HB_LINES = 3, VMR_FIT_HB_PSTAR = 4 };

typedef struct vmr_fit_hb_result {
    int stage;
    size_t ncurves;
    vmr_fit_hb_curve *curve;     /* [ncurves], in the order of the groups */
    int pooled;                  /* 1 when B and n were set (some curve had finite errors) */
    double B, B_err, n, n_err;   /* inverse-variance means over the USED curves */
    size_t ntemps;
    vmr_fit_yield_temp *temp;    /* [ntemps], temperatures of the USED curves */
    size_t nlines;
    vmr_fit_yield_line_fit *line; /* [nlines] lines of the last pass */
    int C_set;                   /* 0: C not set (no line), 1: pooled from the lines, 2: held at fix_C */
    double C, C_err;             /* the common C (C_err NaN when held) */
    vmr_fit_groups groups;       /* the curves of the data (points of curve[k] in groups.g[k]) */
    int pstar_mode;              /* enum vmr_fit_pstar_mode */
    vmr_fit_result pstar_fit;    /* VMR_FIT_PSTAR_T: c, a, b */
} vmr_fit_hb_result;

/* First point of the solid-like branch of a rate-controlled curve (x = gdot
 * increasing, y = sigma): the points above a clear stress jump (the viscosity
 * rises by more than 3 across vmr_fit_jump_rate, with >= 4 points above), or
 * the whole curve when it only thins (viscosity falls by more than 3).
 * *use = 0 for a liquid-like curve (or fewer than 4 points). */
VMR_API int vmr_fit_solid_start(const double *gdot, const double *sigma, size_t n, int *use,
                                size_t *start);

/* B and n as global constants: inverse-variance weighted means of the HB fits
 * of the USED curves with finite errors. VMR_ERR_INVALID when no curve is
 * USED; *set = 0 (B, n untouched) when none has finite errors. */
VMR_API int vmr_fit_hb_pool(const vmr_fit_hb_curve *c, size_t n, int *set, double *B,
                            double *B_err, double *nexp, double *n_err);

/* The yield lines of the USED curves per temperature, in two passes: the
 * first fits C and p0* at each T (C held at fix_C when finite) and pools C
 * (inverse-variance mean; weight 1 for a line without error); with two or
 * more lines and C free, the second refits p0* at each T with that common C,
 * as in the paper, where C varies only slightly with T. Fills temp, line, C,
 * C_err of out (the other fields untouched). */
VMR_API int vmr_fit_yield_lines_common_C(const vmr_fit_hb_curve *c, size_t n, double sigma_y_min,
                                         double fix_C, vmr_fit_hb_result *out);

/* The whole solid-branch step on the curves of d: HB per curve, pooled B and
 * n, the yield lines with their common C, then p0*(T) (>= 4 lines), pstar
 * (one line) or nothing. Sets B, n, C, and pstar or c, a, b in p with their
 * errors in err (NaN where not fitted). VMR_ERR_INVALID when no curve can be
 * fitted. */
VMR_API int vmr_fit_hb_run(const vmr_fit_data *d, const vmr_fit_hb_opts *o, vmr_model_params *p,
                           vmr_model_params *err, vmr_fit_hb_result *out);

/* Free the arrays of an HB result and zero it. */
VMR_API void vmr_fit_hb_result_free(vmr_fit_hb_result *r);

/* ---- pipeline: p0*(T) from a table of p0* ---- */

/* Fit c, a, b of p0*(T) = c [1 - a ln(1 + b T)] and set them in p (pstar
 * unset) with their errors in err; perr may be NULL. */
VMR_API int vmr_fit_pstar_run(const double *T, const double *pstar, const double *perr, size_t n,
                              vmr_model_params *p, vmr_model_params *err, vmr_fit_result *out);

/* ---- pipeline: the liquid branch ---- */

typedef struct vmr_fit_liquid_opts {
    int control;          /* default VMR_FIT_RATE */
    int include_unsteady; /* default 0 */
    double gdot_max;      /* finite: the points up to this rate replace the automatic selection */
    double eta_tol;       /* automatic selection: the leading points whose viscosity is within
                           * a factor 1 + eta_tol of the first (default 0.25) */
    double fix_alpha, fix_p0m; /* finite: held fixed (default NaN) */
} vmr_fit_liquid_opts;

/* The defaults above. */
VMR_API void vmr_fit_liquid_opts_default(vmr_fit_liquid_opts *o);

/* One curve of the liquid step. */
typedef struct vmr_fit_liquid_curve {
    double p0, T;
    int status;     /* USED or TOO_FEW (fewer than 3 liquid-branch points) */
    size_t npoints; /* liquid-branch points found */
} vmr_fit_liquid_curve;

typedef struct vmr_fit_liquid_result {
    int stage;      /* 1: points selected, 2: fitted */
    size_t ncurves;
    vmr_fit_liquid_curve *curve; /* [ncurves] */
    size_t npoints;              /* points fitted */
    double *p0, *gdot, *sigma;   /* [npoints] the points fitted */
    double *sigma_err;           /* [npoints] their errors (NaN when unknown) */
    int weighted;                /* 1 when some error was finite and > 0 */
    vmr_fit_result fit;          /* par[VMR_LIQ_A], par[VMR_LIQ_ALPHA], par[VMR_LIQ_P0M] */
} vmr_fit_liquid_result;

/* The liquid branch sigma = A gdot / (p0 - p0m)^alpha on the low-rate points
 * of every curve; sets A, alpha, p0m (errors of the free ones). */
VMR_API int vmr_fit_liquid_run(const vmr_fit_data *d, const vmr_fit_liquid_opts *o,
                               vmr_model_params *p, vmr_model_params *err,
                               vmr_fit_liquid_result *out);

/* Free the arrays of a liquid result and zero it. */
VMR_API void vmr_fit_liquid_result_free(vmr_fit_liquid_result *r);

/* ---- pipeline: sigma*, delta and kappa ---- */

typedef struct vmr_fit_fstar_opts {
    int control;          /* default VMR_FIT_STRESS */
    int include_unsteady; /* default 0 */
    double fix_delta;     /* finite: delta held fixed (default NaN) */
} vmr_fit_fstar_opts;

/* The defaults above. */
VMR_API void vmr_fit_fstar_opts_default(vmr_fit_fstar_opts *o);

/* One curve of the sigma* step. */
typedef struct vmr_fit_fstar_curve {
    double p0, T;
    int status;   /* USED, or OUTSIDE (p0 not in (p0m, p0*(T)) or fewer than 3 points) */
    double pstar; /* p0*(T) of the window */
} vmr_fit_fstar_curve;

/* How the sigma* step set sigma*. */
enum { VMR_FIT_SIGMA_STAR_NONE = 0, VMR_FIT_SIGMA_STAR_KAPPA = 1, VMR_FIT_SIGMA_STAR_CONSTANT = 2 };

/* Stages of the sigma* step (vmr_fit_fstar_result.stage). */
enum { VMR_FIT_FSTAR_CURVES = 1, VMR_FIT_FSTAR_DELTA = 2, VMR_FIT_FSTAR_KAPPA = 3 };

typedef struct vmr_fit_fstar_run_result {
    int stage;
    size_t ngroups;
    vmr_fit_fstar_curve *group;   /* [ngroups] every curve of the data */
    size_t ncurves;
    vmr_fit_curve *curve;         /* [ncurves] the USED curves (arrays owned by the result) */
    vmr_fit_fstar_result fit;     /* sigma* per USED curve and delta */
    int sigma_star_mode;          /* VMR_FIT_SIGMA_STAR_* */
    vmr_fit_result kappa;         /* VMR_FIT_SIGMA_STAR_KAPPA */
    double *buf;                  /* storage of the curves */
} vmr_fit_fstar_run_result;

/* sigma* per stress-controlled curve inside (p0m, p0*) and a shared delta,
 * the other constants from p; then kappa of sigma* = kappa T^1.5 (p0 -
 * p0m)^1.5 (two or more curves) or a constant sigma_star (one curve). Sets
 * delta and kappa or sigma_star in p, errors in err. */
VMR_API int vmr_fit_fstar_run(const vmr_fit_data *d, const vmr_fit_fstar_opts *o,
                              vmr_model_params *p, vmr_model_params *err,
                              vmr_fit_fstar_run_result *out);

/* Free the arrays of a sigma* step result and zero it. */
VMR_API void vmr_fit_fstar_run_result_free(vmr_fit_fstar_run_result *r);

/* ---- pipeline: relaxation times ---- */

typedef struct vmr_fit_tau_opts {
    double fix_alpha, fix_p0m; /* finite: held fixed (default NaN) */
    int set_model;             /* 1: also set alpha and p0m of the model (default 0) */
    int include_unsteady;      /* rows of the flow curves (default 0) */
} vmr_fit_tau_opts;

/* The defaults above. */
VMR_API void vmr_fit_tau_opts_default(vmr_fit_tau_opts *o);

/* Stages of the tau step (vmr_fit_tau_result.stage). */
enum { VMR_FIT_TAU_POWERLAW = 1, VMR_FIT_TAU_LINE = 2 };

typedef struct vmr_fit_tau_result {
    int stage;
    vmr_fit_result fit;   /* par[VMR_TAU_TAU0], par[VMR_TAU_ALPHA], par[VMR_TAU_P0M] */
    size_t n;
    double *gdot_c;       /* [n] jump rate of the matching rate-controlled curve, NaN if none */
    size_t nmatch;        /* rows with a gdot_c */
    int matched;          /* 1 when flow curves were given and matched to the rows */
    int has_line;         /* 1 when the line tau = t0 + t1 / gdot_c was fitted (nmatch >= 3) */
    vmr_fit_result line;  /* par[VMR_LINE_INTERCEPT], par[VMR_LINE_SLOPE] */
} vmr_fit_tau_result;

/* tau = tau0 (p0 - p0m)^-alpha over n measured relaxation times (T[i] < 0
 * or NaN: temperature unknown; tau_err may be NULL); then, with flow curves
 * (may be NULL), the jump rate gdot_c of the rate-controlled curve at each p0
 * (and T when known) and the line tau = t0 + t1 / gdot_c when three or more
 * match. Sets alpha and p0m of p only with set_model. */
VMR_API int vmr_fit_tau_run(const double *p0, const double *T, const double *tau,
                            const double *tau_err, size_t n, const vmr_fit_data *flow,
                            const vmr_fit_tau_opts *o, vmr_model_params *p, vmr_model_params *err,
                            vmr_fit_tau_result *out);

/* Free the arrays of a tau result and zero it. */
VMR_API void vmr_fit_tau_result_free(vmr_fit_tau_result *r);

/* ---- pipeline: classifying measured curves ---- */

typedef struct vmr_fit_classify_opts {
    int control;          /* VMR_FIT_ANY (default): rate, and stress when the data record it */
    int include_unsteady; /* default 0 */
    vmr_fit_class_opts cls;
} vmr_fit_classify_opts;

/* The defaults above. */
VMR_API void vmr_fit_classify_opts_default(vmr_fit_classify_opts *o);

/* One classified curve. */
typedef struct vmr_fit_classified {
    double p0, T;
    int control;    /* VMR_FIT_RATE or VMR_FIT_STRESS */
    int status;     /* USED, or TOO_FEW (skipped; detail says why) */
    vmr_fit_class c;
    char detail[VMR_FIT_DETAIL_LEN];
} vmr_fit_classified;

typedef struct vmr_fit_classify_result {
    size_t n;
    vmr_fit_classified *curve; /* [n] rate-controlled curves first, then stress-controlled */
    size_t nused;
} vmr_fit_classify_result;

/* DST, CST or Newtonian-like per (p0, T) curve and control from G_max
 * (vmr_fit_classify). A curve with too few distinct points is skipped when
 * the thresholds are sound; VMR_ERR_INVALID when no curve is classified. */
VMR_API int vmr_fit_classify_run(const vmr_fit_data *d, const vmr_fit_classify_opts *o,
                                 vmr_fit_classify_result *out);

/* Free the array of a classification result and zero it. */
VMR_API void vmr_fit_classify_result_free(vmr_fit_classify_result *r);

/* ---- pipeline: all steps ---- */

/* The steps of vmr_fit_all_run, in the order they run. */
enum vmr_fit_step { VMR_FIT_STEP_LIQUID = 0, VMR_FIT_STEP_HB = 1, VMR_FIT_STEP_FSTAR = 2,
                    VMR_FIT_STEP_TAU = 3 };
#define VMR_FIT_STEP_COUNT 4

/* Name of a step ("liquid", "hb", "fstar", "tau"), NULL if out of range. */
VMR_API const char *vmr_fit_step_name(int step);

typedef struct vmr_fit_all_opts {
    vmr_fit_liquid_opts liquid; /* control forced to VMR_FIT_RATE */
    vmr_fit_hb_opts hb;         /* control forced to VMR_FIT_RATE, automatic forced on */
    vmr_fit_fstar_opts fstar;   /* control forced to VMR_FIT_STRESS */
    vmr_fit_tau_opts tau;
} vmr_fit_all_opts;

/* Defaults of every step. */
VMR_API void vmr_fit_all_opts_default(vmr_fit_all_opts *o);

/* Relaxation times for the tau step of vmr_fit_all_run (as vmr_fit_tau_run). */
typedef struct vmr_fit_relax_data {
    size_t n;
    const double *p0, *T, *tau, *tau_err;
} vmr_fit_relax_data;

typedef struct vmr_fit_all_result {
    int status[VMR_FIT_STEP_COUNT]; /* VMR_OK, the step's failure, or -1: not run */
    char detail[VMR_FIT_STEP_COUNT][VMR_FIT_DETAIL_LEN]; /* error detail of a failed step */
    int fitted;                     /* steps that succeeded */
    vmr_fit_liquid_result liquid;
    vmr_fit_hb_result hb;
    vmr_fit_fstar_run_result fstar;
    vmr_fit_tau_result tau;
} vmr_fit_all_result;

/* 1 when a step's status means its data did not allow the fit (too few
 * points, no convergence, a bad or missing input): vmr_fit_all_run skips
 * such a step; other failures (memory, I/O) stop it. */
VMR_API int vmr_fit_status_skippable(int status);

/* The liquid branch and the solid branch (automatic selection) on the
 * rate-controlled rows, sigma* on the stress-controlled rows, and tau when
 * relax is not NULL; each step starts from the constants of the previous
 * ones. A skippable failure skips the step (its constants keep the values
 * they had, apart from those its completed stages set); VMR_ERR_INVALID when
 * no step could be fitted. */
VMR_API int vmr_fit_all_run(const vmr_fit_data *d, const vmr_fit_relax_data *relax,
                            const vmr_fit_all_opts *o, vmr_model_params *p, vmr_model_params *err,
                            vmr_fit_all_result *out);

/* Free every step's result and zero r. */
VMR_API void vmr_fit_all_result_free(vmr_fit_all_result *r);

#ifdef __cplusplus
}
#endif
#endif
