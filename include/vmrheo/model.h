/* vmrheo: constitutive model of discontinuous shear thickening (DST).
 * The fits that obtain its constants from simulation data are in
 * vmrheo/fit.h, the CSV reader they use in vmrheo/table.h.
 *
 * The model interpolates between a liquid branch and a Herschel-Bulkley
 * solid branch with the fraction f(sigma) of solid-like cells:
 *   sigma = [(1 - f) sigma_l^(-1/beta) + f sigma_s^(-1/beta)]^(-beta).
 * Stresses are in the paper's convention. docs/model.md defines every
 * quantity computed here.
 */
#ifndef VMRHEO_MODEL_H
#define VMRHEO_MODEL_H

#include <stddef.h>
#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sigmoidal forms of f(sigma), with x = (sigma/sigma*)^delta. */
enum vmr_model_fform {
    VMR_FFORM_EXP = 0,  /* 1 - exp(-x) (the paper's) */
    VMR_FFORM_TANH = 1, /* tanh(x) */
    VMR_FFORM_HILL = 2, /* x / (1 + x) */
    VMR_FFORM_ERF = 3   /* erf(x) */
};
#define VMR_FFORM_COUNT 4

/* Flow behaviour of one flow curve. */
enum vmr_model_class { VMR_MODEL_NEWTONIAN = 0, VMR_MODEL_CST = 1, VMR_MODEL_DST = 2 };

/* Curves with G_max above 1 + this are shear thickening (CST). */
#define VMR_MODEL_CST_TOL 1e-3
/* Most turning points of gdot(sigma) reported for one curve. */
#define VMR_MODEL_MAX_TURN 8

/* Constants of the model; the names are the keys of the [model] section. */
typedef struct vmr_model_params {
    double A, alpha, p0m; /* liquid branch A gdot / (p0 - p0m)^alpha */
    double C, B, n;       /* solid branch C max(p0* - p0, 0) + B gdot^n */
    double c, a, b;       /* p0*(T) = c [1 - a ln(1 + b T)] */
    double pstar;         /* fixed p0*; NaN = use p0*(T) */
    double sigma_star;    /* constant sigma*; NaN = kappa T^1.5 (p0 - p0m)^1.5 */
    double kappa;
    double delta;         /* steepness of f */
    double beta;          /* interpolation exponent (not given by the paper; 2 here) */
    int f_form;           /* enum vmr_model_fform */
} vmr_model_params;

/* Fill p with the paper's constants (pstar and sigma_star unset, delta = 0.6, beta = 2). */
VMR_API void vmr_model_params_default(vmr_model_params *p);

/* Check every constant; the detail names the first bad key. */
VMR_API int vmr_model_params_check(const vmr_model_params *p);

/* Set one constant from text ("none" unsets pstar and sigma_star); rejects
 * unknown keys, non-numbers, NaN and out-of-range values. */
VMR_API int vmr_model_params_set(vmr_model_params *p, const char *key, const char *value);

/* Format the value of one key into buf (the text vmr_model_params_set accepts). */
VMR_API int vmr_model_params_get(const vmr_model_params *p, const char *key, char *buf,
                                 size_t len);

/* The i-th model key (in file order), NULL past the last one. */
VMR_API const char *vmr_model_param_key(size_t i);

/* Write p as an INI file with a [model] section, atomically. */
VMR_API int vmr_model_params_write(const vmr_model_params *p, const char *path);

/* Same, plus a [fit] section with KEY_err for every finite entry of err
 * (err may be NULL) and the literal INI text extra (may be NULL). */
VMR_API int vmr_model_params_write_ex(const vmr_model_params *p, const vmr_model_params *err,
                                      const char *extra, const char *path);

/* Name of a form of f ("exp", "tanh", "hill", "erf"), NULL if out of range. */
VMR_API const char *vmr_model_fform_name(int form);

/* Form of f from its name; VMR_ERR_NOTFOUND if unknown. */
VMR_API int vmr_model_fform_parse(const char *name, int *form);

/* Name of a class ("Newtonian", "CST", "DST"). */
VMR_API const char *vmr_model_class_name(int cls);

/* ---- ingredients ---- */

/* Liquid branch A gdot / (p0 - p0m)^alpha (infinite for p0 <= p0m and gdot > 0). */
VMR_API double vmr_model_sigma_liquid(const vmr_model_params *p, double p0, double gdot);

/* Solid branch C max(p0*(T) - p0, 0) + B gdot^n. */
VMR_API double vmr_model_sigma_solid(const vmr_model_params *p, double p0, double T, double gdot);

/* p0*(T), or the fixed p0* when pstar is set. */
VMR_API double vmr_model_pstar(const vmr_model_params *p, double T);

/* Yield stress C max(p0*(T) - p0, 0). */
VMR_API double vmr_model_yield_stress(const vmr_model_params *p, double p0, double T);

/* sigma*(p0, T) as used by f: 0 for p0 <= p0m (all solid-like), infinity for
 * p0 >= p0*(T) (all liquid-like), otherwise the constant or kappa T^1.5 (p0-p0m)^1.5. */
VMR_API double vmr_model_sigma_star(const vmr_model_params *p, double p0, double T);

/* Value and derivative dF/dx of a form at x >= 0. */
VMR_API int vmr_model_fform_eval(int form, double x, double *F, double *dFdx);

/* f(sigma) and df/dsigma at (p0, T); either output may be NULL. */
VMR_API int vmr_model_f(const vmr_model_params *p, double p0, double T, double sigma, double *f,
                        double *dfdsigma);

/* Right-hand side [(1-f) sl^(-1/beta) + f ss^(-1/beta)]^(-beta) of the model. */
VMR_API double vmr_model_interpolate(double f, double sigma_l, double sigma_s, double beta);

/* Relative residual (g(sigma, gdot) - sigma) / sigma of the constitutive equation. */
VMR_API double vmr_model_residual(const vmr_model_params *p, double p0, double T, double sigma,
                                  double gdot);

/* Left-hand side of the paper's DST condition,
 * (1/beta) sigma^(-1/beta-1) + f'(sigma) (ss^(-1/beta) - sl^(-1/beta)), at (sigma, gdot). */
VMR_API double vmr_model_dst_condition(const vmr_model_params *p, double p0, double T,
                                       double sigma, double gdot);

/* ---- flow curves ---- */

/* One point of a flow curve. */
typedef struct vmr_model_point {
    double sigma;
    double gdot;     /* 0 where the material does not flow (below the yield stress) */
    double log_gdot; /* ln gdot, kept separately because gdot can underflow */
    double eta;      /* sigma / gdot */
    double f;        /* fraction of solid-like cells */
    double dlog;     /* d ln gdot / d ln sigma along the curve; < 0 where it turns back */
} vmr_model_point;

/* The unique shear rate at imposed stress sigma > 0. */
VMR_API int vmr_model_gdot(const vmr_model_params *p, double p0, double T, double sigma,
                           vmr_model_point *out);

/* Stress-controlled flow curve at the n stresses sigma[] (any order). */
VMR_API int vmr_model_flowcurve_stress(const vmr_model_params *p, double p0, double T,
                                       const double *sigma, size_t n, vmr_model_point *out);

/* The shear rates worth plotting of ncurve flow curves of npts points each
 * (curve k at pts[k*npts ...]): from `decades` below the smallest rate at
 * which a curve starts to flow (its rate at its lowest flowing stress) to
 * 0.1 `decades` above the largest rate. The unstable middle branch of an S-shaped
 * curve turns back to rates like 1e-131, where all curves are flat and equal
 * to the eye; a plot to there squeezes the liquid branches, where the curves
 * differ, into a sliver. VMR_ERR_INVALID if no curve flows. */
VMR_API int vmr_model_gdot_window(const vmr_model_point *pts, size_t ncurve, size_t npts,
                                  double decades, double *gmin, double *gmax);

/* n values spaced evenly in log between lo and hi (n = 1 gives lo). */
VMR_API int vmr_model_log_grid(double lo, double hi, size_t n, double *out);

/* Classification of one flow curve. */
typedef struct vmr_model_class_info {
    int cls;          /* enum vmr_model_class */
    double G_max;     /* max d ln sigma / d ln gdot; INFINITY for DST */
    double H_min;     /* min d ln gdot / d ln sigma (= 1/G_max when positive) */
    double sigma_at;  /* stress where H_min is reached */
    size_t n_turn;    /* turning points of gdot(sigma) found */
    double sigma_turn[VMR_MODEL_MAX_TURN];
    double gdot_turn[VMR_MODEL_MAX_TURN];
} vmr_model_class_info;

/* Classify the curve at (p0, T): DST, CST (G_max > 1 + VMR_MODEL_CST_TOL) or Newtonian-like. */
VMR_API int vmr_model_classify(const vmr_model_params *p, double p0, double T,
                               vmr_model_class_info *out);

/* Stress range [lo, hi] outside of which the curve follows its limiting branches. */
VMR_API int vmr_model_stress_window(const vmr_model_params *p, double p0, double T, double *lo,
                                    double *hi);

/* Rate-controlled prediction: every stress solution at each rate. */
typedef struct vmr_model_ratecurve {
    size_t n;          /* rates */
    size_t max_sol;    /* columns of sigma and stable */
    double *gdot;      /* [n] */
    size_t *nsol;      /* [n] number of solutions */
    double *sigma;     /* [n * max_sol] increasing solutions, NaN padded */
    int *stable;       /* [n * max_sol] 1 where d sigma / d gdot > 0 */
    double *sigma_up;  /* [n] stress of an increasing rate ramp */
    double *sigma_down; /* [n] stress of a decreasing rate ramp */
    size_t n_turn;     /* turning points of the curve */
    double sigma_turn[VMR_MODEL_MAX_TURN];
    double gdot_turn[VMR_MODEL_MAX_TURN];
} vmr_model_ratecurve;

/* Solve for all stresses at the n rates gdot[] (increasing, > 0). */
VMR_API int vmr_model_flowcurve_rate(const vmr_model_params *p, double p0, double T,
                                     const double *gdot, size_t n, vmr_model_ratecurve **out);

/* Free a rate curve and set *rc to NULL. */
VMR_API void vmr_model_ratecurve_free(vmr_model_ratecurve **rc);

/* DST region and stress jumps at one p0 (see docs/model.md for the definitions). */
typedef struct vmr_model_dst {
    double p0, T;
    int dst;             /* 1 when gdot(sigma) turns back */
    double sigma_lo;     /* turning stress ending the liquid-like branch */
    double sigma_hi;     /* turning stress starting the solid-like branch */
    double gdot_lo;      /* gdot(sigma_lo): the up-ramp jumps here */
    double gdot_hi;      /* gdot(sigma_hi) < gdot_lo: the down-ramp jumps here */
    double sigma_up_to;  /* solid-branch stress the up-ramp lands on at gdot_lo */
    double sigma_down_to; /* liquid-branch stress the down-ramp lands on at gdot_hi */
    double delta_sigma;  /* sigma_up_to - sigma_lo: the jump of an increasing rate ramp */
    double delta_sigma_down; /* sigma_hi - sigma_down_to */
} vmr_model_dst;

/* DST region at (p0, T). Without DST the stresses and rates are NaN and
 * both jumps are 0 (the transition is continuous). */
VMR_API int vmr_model_dst_at(const vmr_model_params *p, double p0, double T, vmr_model_dst *out);

/* p0 in (p0_lo, p0_hi) where DST gives way to CST (the turning stresses
 * merge; VMR_ERR_NOTFOUND if there is no such change); sigma_c may be NULL. */
VMR_API int vmr_model_dst_end(const vmr_model_params *p, double T, double p0_lo, double p0_hi,
                              double *p0_c, double *sigma_c);

/* Temperature where p0*(T) = p0m and shear thickening disappears
 * (VMR_ERR_NOTFOUND when pstar is fixed or p0*(0) <= p0m). */
VMR_API int vmr_model_Tc(const vmr_model_params *p, double *Tc);

/* Grid of the (T, p0) phase diagram: T spaced in log, p0 linearly. */
typedef struct vmr_model_phase_spec {
    double T_min, T_max;
    size_t nT;
    double p0_min, p0_max;
    size_t np0;
} vmr_model_phase_spec;

/* Phase diagram; arrays indexed [iT * np0 + ip0]. */
typedef struct vmr_model_phase {
    size_t nT, np0;
    double *T, *p0;
    double *G_max;   /* INFINITY for DST */
    int *cls;        /* enum vmr_model_class */
    double *p0_dst;  /* [nT] p0 of the DST-CST boundary, NaN if none in range */
    double *p0_cst;  /* [nT] p0 of the CST-Newtonian boundary, NaN if none in range */
    double Tc;       /* NaN when undefined */
} vmr_model_phase;

/* Fill spec with a default grid (T in [1e-6, 1e-1], p0 in [3.75, 4.1], 200 x 200). */
VMR_API void vmr_model_phase_spec_default(vmr_model_phase_spec *spec);

/* Compute the phase diagram with its boundaries. */
VMR_API int vmr_model_phase_diagram(const vmr_model_params *p, const vmr_model_phase_spec *spec,
                                    vmr_model_phase **out);

/* Free a phase diagram and set *ph to NULL. */
VMR_API void vmr_model_phase_free(vmr_model_phase **ph);

/* ---- CSV output (atomic) ---- */

/* Flow curve as CSV: sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T. */
VMR_API int vmr_model_flowcurve_write_csv(const char *path, double p0, double T,
                                          const vmr_model_point *pts, size_t n);

/* Rate curve as CSV: gdot,sigma_up,sigma_down,n_sol,sigma_1,stable_1,... */
VMR_API int vmr_model_ratecurve_write_csv(const char *path, double p0, double T,
                                          const vmr_model_ratecurve *rc);

/* DST scan as CSV: p0,T,dst,sigma_lo,sigma_hi,gdot_lo,gdot_hi,sigma_up_to,sigma_down_to,delta_sigma,delta_sigma_down. */
VMR_API int vmr_model_dst_write_csv(const char *path, const vmr_model_dst *d, size_t n);

/* Phase diagram as CSV: T,p0,G_max,class. */
VMR_API int vmr_model_phase_write_csv(const char *path, const vmr_model_phase *ph);

/* Phase boundaries as CSV: T,p0_dst_cst,p0_cst_newtonian,pstar. */
VMR_API int vmr_model_phase_write_boundaries_csv(const char *path, const vmr_model_phase *ph);

/* Write len bytes to path atomically (temporary file, fsync, rename). */
VMR_API int vmr_model_write_file(const char *path, const char *data, size_t len);

#ifdef __cplusplus
}
#endif
#endif
