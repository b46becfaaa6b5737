/* The equations of the constitutive model (paper, Secs. III.C-D;
 * docs/model.md): the liquid and solid branches, p0*(T), sigma*, the
 * sigmoidal forms of f and the interpolation between the branches. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_erf.h>

#include "internal.h"
#include "model_internal.h"

/* Not every C11 libm header defines these. */
#define K_2_SQRTPI 1.12837916709551257390
#define K_SQRT2 1.41421356237309504880
#define K_LN2 0.69314718055994530942

/* ------------------------------------------------------------------ */
/* Ingredients                                                         */
/* ------------------------------------------------------------------ */

double vmr_model_pstar(const vmr_model_params *p, double T)
{
    if (!isnan(p->pstar))
        return p->pstar;
    return p->c * (1.0 - p->a * log1p(p->b * T));
}

double vmr_model_yield_stress(const vmr_model_params *p, double p0, double T)
{
    double d = vmr_model_pstar(p, T) - p0;
    return d > 0 ? p->C * d : 0.0;
}

double vmr_model_sigma_liquid(const vmr_model_params *p, double p0, double gdot)
{
    double d = p0 - p->p0m;
    if (d <= 0)
        return gdot > 0 ? INFINITY : 0.0;
    return p->A * gdot / pow(d, p->alpha);
}

double vmr_model_sigma_solid(const vmr_model_params *p, double p0, double T, double gdot)
{
    return vmr_model_yield_stress(p, p0, T) + p->B * pow(gdot, p->n);
}

double vmr_model_sigma_star(const vmr_model_params *p, double p0, double T)
{
    double d = p0 - p->p0m;
    if (d <= 0)
        return 0.0;
    if (p0 >= vmr_model_pstar(p, T))
        return INFINITY;
    if (!isnan(p->sigma_star))
        return p->sigma_star;
    if (!(T > 0))
        return 0.0;
    return p->kappa * pow(T * d, 1.5);
}

double vmr_model_interpolate(double f, double sigma_l, double sigma_s, double beta)
{
    double w = (1.0 - f) * pow(sigma_l, -1.0 / beta) + f * pow(sigma_s, -1.0 / beta);
    return pow(w, -beta);
}

void vmr_mform_eval(int form, double x, form_val *v)
{
    if (!(x > 0)) {
        v->f = 0.0;
        v->l1f = 0.0;
        v->dF = (form == VMR_FFORM_ERF) ? K_2_SQRTPI : 1.0;
        v->g0 = 1.0;
        v->g1 = 0.0;
        return;
    }
    if (isinf(x)) {
        v->f = 1.0;
        v->l1f = -INFINITY;
        v->dF = 0.0;
        v->g0 = 0.0;
        v->g1 = INFINITY;
        return;
    }
    switch (form) {
    case VMR_FFORM_TANH: {
        double e = exp(-2.0 * x);
        v->f = tanh(x);
        v->l1f = K_LN2 - 2.0 * x - log1p(e);
        double ch = cosh(x);
        v->dF = isinf(ch) ? 0.0 : 1.0 / (ch * ch);
        v->g0 = x < 1e-8 ? 1.0 : 2.0 * x / sinh(2.0 * x);
        v->g1 = x * (1.0 + v->f);
        break;
    }
    case VMR_FFORM_HILL:
        v->f = x / (1.0 + x);
        v->l1f = -log1p(x);
        v->dF = 1.0 / ((1.0 + x) * (1.0 + x));
        v->g0 = 1.0 / (1.0 + x);
        v->g1 = x / (1.0 + x);
        break;
    case VMR_FFORM_ERF:
        v->f = gsl_sf_erf(x);
        v->l1f = gsl_sf_log_erfc(x);
        v->dF = K_2_SQRTPI * exp(-x * x);
        v->g0 = x < 1e-8 ? 1.0 - 2.0 * x * x / 3.0 : x * v->dF / v->f;
        /* x e^{-x^2}/erfc(x) through the Gaussian hazard keeps it finite for large x. */
        v->g1 = x * K_SQRT2 * gsl_sf_hazard(x * K_SQRT2);
        break;
    default: /* VMR_FFORM_EXP */
        v->f = -expm1(-x);
        v->l1f = -x;
        v->dF = exp(-x);
        v->g0 = x < 1e-8 ? 1.0 - 0.5 * x : x / expm1(x);
        v->g1 = x;
        break;
    }
}

int vmr_model_fform_eval(int form, double x, double *F, double *dFdx)
{
    if (!vmr_model_fform_name(form))
        return vmr_fail(VMR_ERR_INVALID, "invalid form %d", form);
    if (!(x >= 0))
        return vmr_fail(VMR_ERR_INVALID, "form argument must be >= 0 (got %g)", x);
    form_val v;
    vmr_mform_eval(form, x, &v);
    if (F)
        *F = v.f;
    if (dFdx)
        *dFdx = v.dF;
    return VMR_OK;
}

/* Inverse of a form: x where F(x) = phi, given q = 1 - phi too for accuracy near 1. */
double vmr_mform_inverse(int form, double phi, double q)
{
    switch (form) {
    case VMR_FFORM_TANH: return 0.5 * log((1.0 + phi) / q);
    case VMR_FFORM_HILL: return phi / q;
    case VMR_FFORM_ERF:
        return (phi < 0.5 ? gsl_cdf_ugaussian_Pinv(0.5 * (1.0 + phi))
                          : gsl_cdf_ugaussian_Qinv(0.5 * q)) / K_SQRT2;
    default: return phi < 0.5 ? -log1p(-phi) : -log(q);
    }
}
