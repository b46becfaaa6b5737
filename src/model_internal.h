/* Internals of the constitutive model shared by its source files (not
 * installed): the forms of f, the state of one (p0, T) point with its solver,
 * the scan of a curve. src/model_point.c explains the solver,
 * src/model_curves.c the scan. */
#ifndef VMRHEO_MODEL_INTERNAL_H
#define VMRHEO_MODEL_INTERNAL_H

#include <gsl/gsl_math.h>
#include <gsl/gsl_roots.h>

#include "internal.h"
#include "vmrheo/model.h"

/* Values of a form at x: f, ln(1 - f), g0 = x F'/F and g1 = x F'/(1 - F) (sigma f'/f is delta g0). Each is
 * computed so that it stays accurate where f or 1 - f underflows. */
typedef struct form_val {
    double f, l1f, g0, g1, dF;
} form_val;

enum { MODE_MIX = 0, MODE_LIQUID = 1, MODE_SOLID = 2 };

typedef struct mstate {
    const vmr_model_params *p;
    double p0, T;
    int mode;
    double beta, ib;  /* beta, 1/beta */
    double lneta;     /* ln of the liquid viscosity A / (p0 - p0m)^alpha */
    double sy;        /* yield stress */
    double lnsstar;   /* ln sigma* */
    double tol;       /* target |ln(L + S)| of the inner solve */
    gsl_root_fsolver *rs;
    gsl_root_fdfsolver *rn; /* Newton from a predicted rate while scanning */
} mstate;

/* Local solution at one stress: everything the derivatives need. */
typedef struct mpoint {
    double lns, u;    /* ln sigma, ln gdot */
    form_val fv;
    double H;         /* d ln gdot / d ln sigma */
} mpoint;

typedef struct scan_opts {
    int find_turns; /* locate every turning point (rate curves, DST region) */
    int early_exit; /* stop at the first negative slope: DST is all that is asked */
} scan_opts;

/* Monotonic pieces of gdot(sigma) between turning points. */
typedef struct pieces {
    size_t n;
    double a[VMR_MODEL_MAX_TURN + 1], b[VMR_MODEL_MAX_TURN + 1];   /* ln sigma */
    double ua[VMR_MODEL_MAX_TURN + 1], ub[VMR_MODEL_MAX_TURN + 1]; /* ln gdot */
    int inc[VMR_MODEL_MAX_TURN + 1];
} pieces;

/* ---- forms of f (model_equations.c) ---- */

/* Value, ln(1 - f) and the log-derivatives of a form at x >= 0. */
VMR_INTERNAL void vmr_mform_eval(int form, double x, form_val *v);

/* Inverse of a form: x where F(x) = phi, given q = 1 - phi too for accuracy near 1. */
VMR_INTERNAL double vmr_mform_inverse(int form, double phi, double q);

/* ---- one (p0, T) point (model_point.c) ---- */

/* Check the inputs and set up the state (no solver allocated yet). */
VMR_INTERNAL int vmr_mstate_init(mstate *st, const vmr_model_params *p, double p0, double T);

/* Free the solvers of a state. */
VMR_INTERNAL void vmr_mstate_free(mstate *st);

/* Solve for ln gdot at ln sigma = lns, starting from the prediction u_guess
 * (NaN: none); fills pt with the point and its slope. */
VMR_INTERNAL int vmr_mstate_solve_guess(mstate *st, double lns, double u_guess, mpoint *pt);

/* vmr_mstate_solve_guess without a prediction. */
VMR_INTERNAL int vmr_mstate_solve(mstate *st, double lns, mpoint *pt);

/* Brent's root of F in [a, b]; *err (may be NULL) set by F aborts it. */
VMR_INTERNAL int vmr_model_brent(gsl_function *F, double a, double b, int maxit, double epsabs,
                                 const int *err, double *root);

/* ---- scanning a curve (model_curves.c) ---- */

/* Classify the curve of a state: slopes, H_min, turning points per opt. */
VMR_INTERNAL int vmr_mstate_classify(mstate *st, const scan_opts *opt, vmr_model_class_info *ci);

/* Full classification, with every turning point (fn of vmr_mstate_run). */
VMR_INTERNAL int vmr_mstate_classify_full(mstate *st, void *ci);

/* The public computations at one (p0, T): check the inputs (who names the
 * caller), run fn on the state with GSL's abort handler quiet, free the solvers. */
VMR_INTERNAL int vmr_mstate_run(const vmr_model_params *p, double p0, double T, void *out,
                                const char *who, int (*fn)(mstate *st, void *out));

/* ln sigma in the monotonic piece [a, b] (ln gdot from ua to ub) where ln gdot = target. */
VMR_INTERNAL int vmr_mpiece_solve(mstate *st, double a, double b, double ua, double ub,
                                  double target, double *lns_out);

/* The monotonic pieces of a classified curve. */
VMR_INTERNAL int vmr_mpieces_make(mstate *st, const vmr_model_class_info *ci, pieces *pc);

#endif
