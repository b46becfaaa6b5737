/* Constitutive model of DST: branches, f(sigma), flow curves, classification,
 * DST region, phase diagram (paper, Secs. III.C-D; definitions in docs/model.md).
 *
 * Everything is solved in logarithms: along the unstable part of an S-shaped
 * curve the shear rate is exp(beta ln(1 - f)) times the liquid one and
 * underflows long before the equations become ill-posed.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_erf.h>

#include "gsl_quiet.h"
#include "internal.h"

/* Not every C11 libm header defines these. */
#define K_2_SQRTPI 1.12837916709551257390
#define K_SQRT2 1.41421356237309504880
#define K_LN2 0.69314718055994530942

/* ------------------------------------------------------------------ */
/* Parameters                                                          */
/* ------------------------------------------------------------------ */

void vmr_model_params_default(vmr_model_params *p)
{
    p->A = 0.07;
    p->alpha = 1.5;
    p->p0m = 3.823;
    p->C = 0.52;
    p->B = 0.16;
    p->n = 0.33;
    p->c = 4.06;
    p->a = 0.0064;
    p->b = 304667.0;
    p->pstar = NAN;
    p->sigma_star = NAN;
    p->kappa = pow(1127.0, 1.5);
    p->delta = 0.6;
    p->beta = 2.0;
    p->f_form = VMR_FFORM_EXP;
}

enum key_kind { KEY_POS, KEY_NONNEG, KEY_ANY, KEY_OPT_ANY, KEY_OPT_POS, KEY_FORM };

typedef struct key_def {
    const char *name;
    size_t off;
    int kind;
} key_def;

#define KEY(name, kind) {#name, offsetof(vmr_model_params, name), kind}
static const key_def model_keys[] = {
    KEY(A, KEY_POS),        KEY(alpha, KEY_NONNEG), KEY(p0m, KEY_ANY),
    KEY(C, KEY_NONNEG),     KEY(B, KEY_POS),        KEY(n, KEY_POS),
    KEY(c, KEY_POS),        KEY(a, KEY_NONNEG),     KEY(b, KEY_NONNEG),
    KEY(pstar, KEY_OPT_ANY), KEY(sigma_star, KEY_OPT_POS), KEY(kappa, KEY_POS),
    KEY(delta, KEY_POS),    KEY(beta, KEY_POS),     KEY(f_form, KEY_FORM),
};
#undef KEY
#define NKEYS (sizeof model_keys / sizeof model_keys[0])

static const char *const fform_names[VMR_FFORM_COUNT] = {"exp", "tanh", "hill", "erf"};

const char *vmr_model_fform_name(int form)
{
    if (form < 0 || form >= VMR_FFORM_COUNT)
        return NULL;
    return fform_names[form];
}

int vmr_model_fform_parse(const char *name, int *form)
{
    for (int i = 0; i < VMR_FFORM_COUNT; i++) {
        if (name && strcasecmp(name, fform_names[i]) == 0) {
            *form = i;
            return VMR_OK;
        }
    }
    return vmr_fail(VMR_ERR_NOTFOUND,
                    "model.f_form: unknown form '%s' (known: exp, tanh, hill, erf)",
                    name ? name : "");
}

const char *vmr_model_class_name(int cls)
{
    switch (cls) {
    case VMR_MODEL_DST: return "DST";
    case VMR_MODEL_CST: return "CST";
    case VMR_MODEL_NEWTONIAN: return "Newtonian";
    default: return "unknown";
    }
}

const char *vmr_model_param_key(size_t i)
{
    return i < NKEYS ? model_keys[i].name : NULL;
}

static const key_def *find_key(const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (strcmp(model_keys[i].name, key) == 0)
            return &model_keys[i];
    return NULL;
}

static int check_value(const key_def *k, double v)
{
    switch (k->kind) {
    case KEY_POS:
        if (!(isfinite(v) && v > 0))
            return vmr_fail(VMR_ERR_INVALID, "model.%s must be finite and > 0 (got %g)", k->name,
                            v);
        break;
    case KEY_NONNEG:
        if (!(isfinite(v) && v >= 0))
            return vmr_fail(VMR_ERR_INVALID, "model.%s must be finite and >= 0 (got %g)",
                            k->name, v);
        break;
    case KEY_ANY:
        if (!isfinite(v))
            return vmr_fail(VMR_ERR_INVALID, "model.%s must be finite (got %g)", k->name, v);
        break;
    case KEY_OPT_ANY:
        if (!isnan(v) && !isfinite(v))
            return vmr_fail(VMR_ERR_INVALID, "model.%s must be finite or none (got %g)", k->name,
                            v);
        break;
    case KEY_OPT_POS:
        if (!isnan(v) && !(isfinite(v) && v > 0))
            return vmr_fail(VMR_ERR_INVALID, "model.%s must be > 0 or none (got %g)", k->name, v);
        break;
    default: break;
    }
    return VMR_OK;
}

int vmr_model_params_check(const vmr_model_params *p)
{
    if (!p)
        return vmr_fail(VMR_ERR_INVALID, "model parameters: NULL");
    for (size_t i = 0; i < NKEYS; i++) {
        const key_def *k = &model_keys[i];
        if (k->kind == KEY_FORM) {
            if (!vmr_model_fform_name(p->f_form))
                return vmr_fail(VMR_ERR_INVALID, "model.f_form: invalid form %d", p->f_form);
            continue;
        }
        double v = *(const double *)((const char *)p + k->off);
        int rc = check_value(k, v);
        if (rc)
            return rc;
    }
    return VMR_OK;
}

int vmr_model_params_set(vmr_model_params *p, const char *key, const char *value)
{
    if (!p || !key || !value)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_params_set: NULL argument");
    const key_def *k = find_key(key);
    if (!k)
        return vmr_fail(VMR_ERR_NOTFOUND,
                        "unknown model key '%s' (known: A alpha p0m C B n c a b pstar "
                        "sigma_star kappa delta beta f_form)",
                        key);
    while (*value == ' ' || *value == '\t')
        value++;
    if (k->kind == KEY_FORM) {
        char name[32];
        size_t len = strlen(value);
        while (len > 0 && (value[len - 1] == ' ' || value[len - 1] == '\t'))
            len--;
        if (len >= sizeof name)
            return vmr_fail(VMR_ERR_NOTFOUND, "model.f_form: unknown form '%s'", value);
        memcpy(name, value, len);
        name[len] = '\0';
        int form = VMR_FFORM_EXP;
        int rc = vmr_model_fform_parse(name, &form);
        if (rc)
            return vmr_fail(VMR_ERR_INVALID, "%s", vmr_error_detail());
        p->f_form = form;
        return VMR_OK;
    }
    double v;
    if ((k->kind == KEY_OPT_ANY || k->kind == KEY_OPT_POS) && strncasecmp(value, "none", 4) == 0 &&
        strspn(value + 4, " \t") == strlen(value + 4)) {
        v = NAN;
    } else {
        char *end;
        errno = 0;
        v = strtod(value, &end);
        if (end == value || strspn(end, " \t") != strlen(end))
            return vmr_fail(VMR_ERR_INVALID, "model.%s: '%s' is not a number", key, value);
        if (isnan(v))
            return vmr_fail(VMR_ERR_INVALID, "model.%s: NaN is not allowed", key);
        if (errno == ERANGE && isinf(v))
            return vmr_fail(VMR_ERR_INVALID, "model.%s: '%s' is out of range", key, value);
    }
    int rc = check_value(k, v);
    if (rc)
        return rc;
    *(double *)((char *)p + k->off) = v;
    return VMR_OK;
}

int vmr_model_params_get(const vmr_model_params *p, const char *key, char *buf, size_t len)
{
    const key_def *k = find_key(key);
    if (!k)
        return vmr_fail(VMR_ERR_NOTFOUND, "unknown model key '%s'", key);
    int w;
    if (k->kind == KEY_FORM) {
        const char *nm = vmr_model_fform_name(p->f_form);
        w = snprintf(buf, len, "%s", nm ? nm : "invalid");
    } else {
        double v = *(const double *)((const char *)p + k->off);
        if (isnan(v))
            w = snprintf(buf, len, "none");
        else
            w = snprintf(buf, len, "%.17g", v);
    }
    if (w < 0 || (size_t)w >= len)
        return vmr_fail(VMR_ERR_INVALID, "model.%s: buffer too small", key);
    return VMR_OK;
}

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

/* Values of a form at x: f, ln(1 - f), g0 = x F'/F and g1 = x F'/(1 - F) (sigma f'/f is delta g0). Each is
 * computed so that it stays accurate where f or 1 - f underflows. */
typedef struct form_val {
    double f, l1f, g0, g1, dF;
} form_val;

static void form_eval(int form, double x, form_val *v)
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
    form_eval(form, x, &v);
    if (F)
        *F = v.f;
    if (dFdx)
        *dFdx = v.dF;
    return VMR_OK;
}

/* Inverse of a form: x where F(x) = phi, given q = 1 - phi too for accuracy near 1. */
static double form_inverse(int form, double phi, double q)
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

/* ------------------------------------------------------------------ */
/* State of one (p0, T) point                                          */
/* ------------------------------------------------------------------ */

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

static int state_init(mstate *st, const vmr_model_params *p, double p0, double T)
{
    memset(st, 0, sizeof *st);
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!isfinite(p0))
        return vmr_fail(VMR_ERR_INVALID, "p0 must be finite (got %g)", p0);
    if (!(isfinite(T) && T >= 0))
        return vmr_fail(VMR_ERR_INVALID, "T must be finite and >= 0 (got %g)", T);
    st->p = p;
    st->p0 = p0;
    st->T = T;
    st->beta = p->beta;
    st->ib = 1.0 / p->beta;
    st->sy = vmr_model_yield_stress(p, p0, T);
    double d = p0 - p->p0m;
    st->lneta = d > 0 ? log(p->A) - p->alpha * log(d) : INFINITY;
    double ss = vmr_model_sigma_star(p, p0, T);
    if (ss == 0.0)
        st->mode = MODE_SOLID;
    else if (isinf(ss))
        st->mode = MODE_LIQUID;
    else
        st->mode = MODE_MIX;
    st->lnsstar = log(ss);
    st->tol = 1e-14;
    return VMR_OK;
}

static int state_solver(mstate *st)
{
    if (!st->rs) {
        st->rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        if (!st->rs)
            return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the root solver");
    }
    return VMR_OK;
}

static void state_free(mstate *st)
{
    if (st->rs)
        gsl_root_fsolver_free(st->rs);
    if (st->rn)
        gsl_root_fdfsolver_free(st->rn);
    st->rs = NULL;
    st->rn = NULL;
}

static void form_at(const mstate *st, double lns, form_val *fv)
{
    double e = st->p->delta * (lns - st->lnsstar);
    double x = e > 700.0 ? INFINITY : exp(e);
    form_eval(st->p->f_form, x, fv);
}

static double logaddexp(double a, double b)
{
    if (a == -INFINITY)
        return b;
    if (b == -INFINITY)
        return a;
    return a > b ? a + log1p(exp(b - a)) : b + log1p(exp(a - b));
}

/* ln(L + S), L + S = sigma^(1/beta) [(1-f) sl^(-1/beta) + f ss^(-1/beta)]:
 * zero on the flow curve, decreasing in u = ln gdot. */
typedef struct ufun {
    const mstate *st;
    double lns;
    const form_val *fv;
    double cL;             /* ln L = cL - u / beta */
    double cS;             /* ln S = cS - ln(ss) / beta */
    double last_u, last_r; /* Brent's root is always its latest evaluation */
} ufun;

static void ufun_init(ufun *w, const mstate *st, double lns, const form_val *fv)
{
    w->st = st;
    w->lns = lns;
    w->fv = fv;
    w->cL = fv->l1f + (lns - st->lneta) * st->ib;
    w->cS = fv->f > 0 ? log(fv->f) + lns * st->ib : -INFINITY;
    w->last_u = w->last_r = NAN;
}

static double u_residual(double u, void *vp)
{
    ufun *w = vp;
    const mstate *st = w->st;
    double lnL = w->cL - u * st->ib;
    double ss = st->sy + st->p->B * exp(st->p->n * u);
    double lnS = w->cS - log(ss) * st->ib;
    w->last_u = u;
    w->last_r = logaddexp(lnL, lnS);
    return w->last_r;
}

static void u_residual_fdf(double u, void *vp, double *f, double *df)
{
    ufun *w = vp;
    const mstate *st = w->st;
    double lnL = w->cL - u * st->ib;
    double ey = st->p->B * exp(st->p->n * u);
    double ss = st->sy + ey;
    double lnS = w->cS - log(ss) * st->ib;
    double r = logaddexp(lnL, lnS);
    double wl = exp(lnL - r), ws = exp(lnS - r);
    w->last_u = u;
    w->last_r = r;
    *f = r;
    *df = -st->ib * (wl + ws * st->p->n * ey / ss);
}

static double u_residual_df(double u, void *vp)
{
    double f, df;
    u_residual_fdf(u, vp, &f, &df);
    return df;
}

/* Newton from a predicted root; 0 when it did not settle inside [lo, hi]. */
static int newton_u(mstate *st, ufun *w, double guess, double lo, double hi, double *root)
{
    if (!st->rn) {
        st->rn = gsl_root_fdfsolver_alloc(gsl_root_fdfsolver_newton);
        if (!st->rn)
            return 0;
    }
    gsl_function_fdf F = {u_residual, u_residual_df, u_residual_fdf, w};
    if (gsl_root_fdfsolver_set(st->rn, &F, guess) != GSL_SUCCESS)
        return 0;
    double x0 = guess;
    for (int it = 0; it < 8; it++) {
        if (gsl_root_fdfsolver_iterate(st->rn) != GSL_SUCCESS)
            return 0;
        double x1 = gsl_root_fdfsolver_root(st->rn);
        if (fabs(w->last_r) <= st->tol && w->last_u == x0) {
            *root = x0;
            return 1;
        }
        if (!(x1 >= lo && x1 <= hi))
            return 0;
        if (fabs(x1 - x0) <= 1e-9 * (1.0 + fabs(x0))) {
            *root = x1;
            return 1;
        }
        x0 = x1;
    }
    return 0;
}

/* d ln gdot / d ln sigma at a solved point (docs/model.md, "slopes"). */
static double point_slope(const mstate *st, const mpoint *pt)
{
    const vmr_model_params *p = st->p;
    if (st->mode == MODE_LIQUID)
        return 1.0;
    if (st->mode == MODE_SOLID || pt->fv.l1f == -INFINITY) {
        if (pt->u == -INFINITY)
            return 0.0;
        double ey = p->B * exp(p->n * pt->u);
        return (st->sy + ey) / (p->n * ey);
    }
    if (pt->fv.f == 0.0)
        return 1.0;
    double u = pt->u;
    double lnL = pt->fv.l1f + (pt->lns - st->lneta - u) * st->ib;
    double ey = p->B * exp(p->n * u);
    double ss = st->sy + ey;
    double lnS = log(pt->fv.f) + (pt->lns - log(ss)) * st->ib;
    double m = lnL > lnS ? lnL : lnS;
    double L = exp(lnL - m), S = exp(lnS - m);
    double norm = L + S;
    L /= norm;
    S /= norm;
    double ms = p->n * ey / ss;
    double D = 1.0 + st->beta * p->delta * (pt->fv.g0 * S - pt->fv.g1 * L);
    double N = L + S * ms;
    if (!(N > 0))
        return D > 0 ? INFINITY : -INFINITY;
    return D / N;
}

/* Solve the constitutive equation for u = ln gdot at ln sigma = lns;
 * u_guess (NaN for none) is a predicted root from a neighbouring point. */
static int solve_point_guess(mstate *st, double lns, double u_guess, mpoint *pt)
{
    const vmr_model_params *p = st->p;
    pt->lns = lns;
    double sigma = exp(lns);
    double u_l = lns - st->lneta;
    if (st->mode == MODE_LIQUID) {
        memset(&pt->fv, 0, sizeof pt->fv);
        pt->u = u_l;
        pt->H = 1.0;
        return VMR_OK;
    }
    if (st->mode == MODE_SOLID) {
        memset(&pt->fv, 0, sizeof pt->fv);
        pt->fv.f = 1.0;
        pt->fv.l1f = -INFINITY;
    } else {
        form_at(st, lns, &pt->fv);
    }
    if (pt->fv.f == 0.0) {
        pt->u = u_l;
        pt->H = 1.0;
        return VMR_OK;
    }
    double u_s = sigma > st->sy ? log((sigma - st->sy) / p->B) / p->n : -INFINITY;
    if (pt->fv.l1f == -INFINITY) {
        pt->u = u_s;
        pt->H = point_slope(st, pt);
        return VMR_OK;
    }
    /* Bracket: at u_lo the liquid term alone equals 1; at u_hi both branch
     * stresses exceed sigma (sigma is a weighted power mean of the two). */
    double u_lo = u_l + st->beta * pt->fv.l1f;
    double u_hi = u_s > u_l ? u_s : u_l;
    ufun w;
    ufun_init(&w, st, lns, &pt->fv);
    gsl_function F = {u_residual, &w};
    if (isfinite(u_guess) && u_lo < u_hi) {
        double g = u_guess < u_lo ? u_lo : (u_guess > u_hi ? u_hi : u_guess);
        double root;
        if (newton_u(st, &w, g, u_lo, u_hi, &root)) {
            pt->u = root;
            pt->H = point_slope(st, pt);
            return VMR_OK;
        }
    }
    double r_lo = u_residual(u_lo, &w), r_hi = u_residual(u_hi, &w);
    if (!(r_lo > 0)) {
        pt->u = u_lo;
    } else if (!(r_hi < 0)) {
        pt->u = u_hi;
    } else {
        int rc = state_solver(st);
        if (rc)
            return rc;
        gsl_root_fsolver_set(st->rs, &F, u_lo, u_hi);
        int status = GSL_CONTINUE;
        double root = 0.5 * (u_lo + u_hi);
        for (int it = 0; it < 200 && status == GSL_CONTINUE; it++) {
            if (gsl_root_fsolver_iterate(st->rs) != GSL_SUCCESS)
                break;
            root = gsl_root_fsolver_root(st->rs);
            double lo = gsl_root_fsolver_x_lower(st->rs), hi = gsl_root_fsolver_x_upper(st->rs);
            double res = root == w.last_u ? w.last_r : u_residual(root, &w);
            if (fabs(res) <= st->tol ||
                gsl_root_test_interval(lo, hi, 0.0, 4 * DBL_EPSILON) == GSL_SUCCESS)
                status = GSL_SUCCESS;
        }
        if (status != GSL_SUCCESS)
            return vmr_fail(VMR_ERR_NOCONV,
                            "model: no convergence for gdot at sigma = %g (p0 = %g, T = %g)",
                            sigma, st->p0, st->T);
        pt->u = root;
    }
    pt->H = point_slope(st, pt);
    return VMR_OK;
}

static int solve_point(mstate *st, double lns, mpoint *pt)
{
    return solve_point_guess(st, lns, NAN, pt);
}

static void point_out(const mpoint *pt, vmr_model_point *o)
{
    o->sigma = exp(pt->lns);
    o->log_gdot = pt->u;
    o->gdot = exp(pt->u);
    o->eta = o->gdot > 0 ? o->sigma / o->gdot : INFINITY;
    o->f = pt->fv.f;
    o->dlog = pt->H;
}

/* Brent's method on [a, b] until the bracket is narrower than epsabs, for
 * at most maxit iterations and while *err (set by F on a failed evaluation)
 * stays 0. The root is stored whenever [a, b] brackets one. Returns VMR_OK,
 * VMR_ERR_NOTFOUND when [a, b] is no bracket, VMR_ERR_NOCONV otherwise;
 * only an allocation failure sets a detail message: the callers word theirs. */
static int brent_solve(gsl_function *F, double a, double b, int maxit, double epsabs,
                       const int *err, double *root)
{
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the root solver");
    int rc = VMR_ERR_NOTFOUND;
    if (gsl_root_fsolver_set(s, F, a, b) == GSL_SUCCESS) {
        int status = GSL_CONTINUE;
        for (int it = 0; it < maxit && status == GSL_CONTINUE && !*err; it++) {
            if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS)
                break;
            status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                            gsl_root_fsolver_x_upper(s), epsabs, 0.0);
        }
        *root = gsl_root_fsolver_root(s);
        rc = *err || status != GSL_SUCCESS ? VMR_ERR_NOCONV : VMR_OK;
    }
    gsl_root_fsolver_free(s);
    return rc;
}

int vmr_model_f(const vmr_model_params *p, double p0, double T, double sigma, double *f,
                double *dfdsigma)
{
    mstate st;
    int rc = state_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (!(sigma >= 0) || !isfinite(sigma))
        return vmr_fail(VMR_ERR_INVALID, "sigma must be finite and >= 0 (got %g)", sigma);
    double fv = 0.0, df = 0.0;
    if (st.mode == MODE_SOLID) {
        fv = sigma > 0 ? 1.0 : 0.0;
    } else if (st.mode == MODE_MIX && sigma > 0) {
        form_val v;
        form_at(&st, log(sigma), &v);
        fv = v.f;
        /* d f / d sigma = delta x F'(x) / sigma */
        double x = exp(p->delta * (log(sigma) - st.lnsstar));
        df = isfinite(x) ? p->delta * x * v.dF / sigma : 0.0;
    }
    if (f)
        *f = fv;
    if (dfdsigma)
        *dfdsigma = df;
    return VMR_OK;
}

double vmr_model_residual(const vmr_model_params *p, double p0, double T, double sigma,
                          double gdot)
{
    mstate st;
    if (state_init(&st, p, p0, T) != VMR_OK || !(sigma > 0) || !(gdot >= 0))
        return NAN;
    double f, lns = log(sigma), u = log(gdot);
    double lnsl = st.lneta + u;
    double lnss = log(st.sy + p->B * pow(gdot, p->n));
    if (st.mode == MODE_LIQUID)
        f = 0.0;
    else if (st.mode == MODE_SOLID)
        f = 1.0;
    else
        vmr_model_f(p, p0, T, sigma, &f, NULL);
    form_val v;
    if (st.mode == MODE_MIX)
        form_at(&st, lns, &v);
    else
        v.l1f = f == 1.0 ? -INFINITY : 0.0;
    double lnL = v.l1f + (lns - lnsl) * st.ib;
    double lnS = f > 0 ? log(f) + (lns - lnss) * st.ib : -INFINITY;
    /* g / sigma = (L + S)^(-beta) */
    return expm1(-st.beta * logaddexp(lnL, lnS));
}

double vmr_model_dst_condition(const vmr_model_params *p, double p0, double T, double sigma,
                               double gdot)
{
    double f = 0.0, df = 0.0;
    if (vmr_model_f(p, p0, T, sigma, &f, &df) != VMR_OK)
        return NAN;
    double ib = 1.0 / p->beta;
    double sl = vmr_model_sigma_liquid(p, p0, gdot);
    double ss = vmr_model_sigma_solid(p, p0, T, gdot);
    return ib * pow(sigma, -ib - 1.0) + df * (pow(ss, -ib) - pow(sl, -ib));
}

int vmr_model_gdot(const vmr_model_params *p, double p0, double T, double sigma,
                   vmr_model_point *out)
{
    return vmr_model_flowcurve_stress(p, p0, T, &sigma, 1, out);
}

int vmr_model_flowcurve_stress(const vmr_model_params *p, double p0, double T,
                               const double *sigma, size_t n, vmr_model_point *out)
{
    mstate st;
    int rc = state_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (n > 0 && (!sigma || !out))
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_stress: NULL array");
    vmr_gsl_quiet_begin();
    for (size_t i = 0; i < n && rc == VMR_OK; i++) {
        if (!(sigma[i] > 0) || !isfinite(sigma[i])) {
            rc = vmr_fail(VMR_ERR_INVALID, "sigma[%zu] must be finite and > 0 (got %g)", i,
                          sigma[i]);
            break;
        }
        mpoint pt;
        rc = solve_point(&st, log(sigma[i]), &pt);
        if (rc == VMR_OK)
            point_out(&pt, &out[i]);
    }
    vmr_gsl_quiet_end();
    state_free(&st);
    return rc;
}

int vmr_model_log_grid(double lo, double hi, size_t n, double *out)
{
    if (!(lo > 0 && hi > 0) || !isfinite(lo) || !isfinite(hi))
        return vmr_fail(VMR_ERR_INVALID, "log grid needs finite positive ends (got %g, %g)", lo,
                        hi);
    if (n == 0 || !out)
        return vmr_fail(VMR_ERR_INVALID, "log grid needs at least one point");
    double a = log(lo), b = log(hi);
    for (size_t i = 0; i < n; i++)
        out[i] = n == 1 ? lo : exp(a + (b - a) * (double)i / (double)(n - 1));
    if (n > 1)
        out[n - 1] = hi;
    return VMR_OK;
}

int vmr_model_gdot_window(const vmr_model_point *pts, size_t ncurve, size_t npts,
                          double decades, double *gmin, double *gmax)
{
    if (!pts || !gmin || !gmax || ncurve == 0 || npts == 0 || !(decades >= 0))
        return vmr_fail(VMR_ERR_INVALID, "gdot window: no curves");
    /* In log10 gdot through log_gdot, since gdot itself can underflow. */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < ncurve; k++) {
        const vmr_model_point *c = pts + k * npts;
        double smin = INFINITY, start = NAN;
        for (size_t i = 0; i < npts; i++) {
            double lg = c[i].log_gdot / log(10.0);
            if (!(c[i].gdot > 0) || !isfinite(lg))
                continue;
            if (c[i].sigma < smin) {
                smin = c[i].sigma;
                start = lg;
            }
            if (lg > hi)
                hi = lg;
        }
        if (isfinite(start) && start < lo)
            lo = start;
    }
    if (!isfinite(lo) || !isfinite(hi))
        return vmr_fail(VMR_ERR_INVALID, "gdot window: no curve flows");
    lo -= decades;
    hi += 0.1 * decades;
    if (!(hi > lo))
        hi = lo + 1.0;
    *gmin = pow(10.0, lo);
    *gmax = pow(10.0, hi);
    return VMR_OK;
}

/* ------------------------------------------------------------------ */
/* Scanning a curve: slopes, turning points, classification            */
/* ------------------------------------------------------------------ */

#define SCAN_STEP 0.4   /* grid spacing in ln x, x = (sigma/sigma*)^delta */
#define SCAN_MAX 2000
#define F_LOW 1e-4      /* the scan starts where f = F_LOW ... */
#define Q_HIGH 1e-9     /* ... and ends where 1 - f = Q_HIGH (or above 4 sigma_y) */

/* Scan range in ln sigma for a MIX state. */
static void scan_range(const mstate *st, double *lo, double *hi)
{
    const vmr_model_params *p = st->p;
    double xa = form_inverse(p->f_form, F_LOW, 1.0 - F_LOW);
    double xb = form_inverse(p->f_form, 1.0 - Q_HIGH, Q_HIGH);
    *lo = st->lnsstar + log(xa) / p->delta;
    *hi = st->lnsstar + log(xb) / p->delta;
    if (st->sy > 0) {
        double ly = log(4.0 * st->sy);
        if (ly > *hi)
            *hi = ly;
    }
}

int vmr_model_stress_window(const vmr_model_params *p, double p0, double T, double *lo,
                            double *hi)
{
    mstate st;
    int rc = state_init(&st, p, p0, T);
    if (rc)
        return rc;
    double a, b;
    if (st.mode == MODE_MIX) {
        scan_range(&st, &a, &b);
    } else if (st.mode == MODE_SOLID && st.sy > 0) {
        a = log(st.sy) - log(10.0);
        b = log(st.sy) + log(100.0);
    } else {
        a = log(1e-5);
        b = 0.0;
    }
    *lo = exp(a);
    *hi = exp(b);
    return VMR_OK;
}

typedef struct hfun {
    mstate *st;
    int err;
    double lns, u, H; /* last point, to predict the next one */
} hfun;

/* H(ln sigma) for the minimiser and root finder; errors are remembered. */
static double h_of_lns(double lns, void *vp)
{
    hfun *w = vp;
    mpoint pt;
    double guess = isfinite(w->u) ? w->u + w->H * (lns - w->lns) : NAN;
    if (solve_point_guess(w->st, lns, guess, &pt) != VMR_OK) {
        w->err = 1;
        return NAN;
    }
    w->lns = lns;
    w->u = pt.u;
    w->H = pt.H;
    return pt.H;
}

/* Minimum of H in [a, b] around the grid minimum m. */
static int refine_min(mstate *st, double a, double m, double b, double hm, double *at,
                      double *val)
{
    hfun w = {st, 0, NAN, NAN, NAN};
    gsl_function F = {h_of_lns, &w};
    double ha = h_of_lns(a, &w), hb = h_of_lns(b, &w);
    *at = m;
    *val = hm;
    if (w.err)
        return VMR_ERR_NOCONV;
    if (!(hm < ha && hm < hb))
        return VMR_OK;
    gsl_min_fminimizer *mz = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!mz)
        return vmr_fail(VMR_ERR_NOMEM, "model: cannot allocate the minimiser");
    int rc = VMR_OK;
    if (gsl_min_fminimizer_set_with_values(mz, &F, m, hm, a, ha, b, hb) == GSL_SUCCESS) {
        for (int it = 0; it < 100; it++) {
            if (gsl_min_fminimizer_iterate(mz) != GSL_SUCCESS || w.err)
                break;
            double lo = gsl_min_fminimizer_x_lower(mz), hi = gsl_min_fminimizer_x_upper(mz);
            if (gsl_min_test_interval(lo, hi, 1e-7, 0.0) == GSL_SUCCESS)
                break;
        }
        if (!w.err) {
            *at = gsl_min_fminimizer_x_minimum(mz);
            *val = gsl_min_fminimizer_f_minimum(mz);
        }
    }
    if (w.err)
        rc = vmr_fail(VMR_ERR_NOCONV, "model: no convergence while minimising the slope");
    gsl_min_fminimizer_free(mz);
    return rc;
}

/* Root of H (a turning point) in [a, b] where H changes sign. */
static int refine_root(mstate *st, double a, double b, double *root)
{
    hfun w = {st, 0, NAN, NAN, NAN};
    gsl_function F = {h_of_lns, &w};
    int rc = brent_solve(&F, a, b, 200, 1e-13, &w.err, root);
    if (rc == VMR_ERR_NOTFOUND)
        return vmr_fail(VMR_ERR_NOCONV, "model: turning point not bracketed");
    if (rc == VMR_ERR_NOCONV)
        return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for a turning point");
    return rc;
}

typedef struct scan_opts {
    int find_turns; /* locate every turning point (rate curves, DST region) */
    int early_exit; /* stop at the first negative slope: DST is all that is asked */
} scan_opts;

static int add_turn(vmr_model_class_info *ci, double lns)
{
    if (ci->n_turn >= VMR_MODEL_MAX_TURN)
        return 0;
    ci->sigma_turn[ci->n_turn++] = lns; /* ln sigma for now */
    return 1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int classify_state(mstate *st, const scan_opts *opt, vmr_model_class_info *ci)
{
    memset(ci, 0, sizeof *ci);
    ci->sigma_at = NAN;
    const vmr_model_params *p = st->p;
    if (st->mode == MODE_LIQUID) {
        ci->cls = VMR_MODEL_NEWTONIAN;
        ci->G_max = 1.0;
        ci->H_min = 1.0;
        return VMR_OK;
    }
    if (st->mode == MODE_SOLID) {
        /* sigma = sigma_s: the slope n gdot^n B / sigma_s only approaches n. */
        ci->cls = VMR_MODEL_NEWTONIAN;
        ci->G_max = p->n;
        ci->H_min = 1.0 / p->n;
        return VMR_OK;
    }
    double a, b;
    scan_range(st, &a, &b);
    double step = SCAN_STEP / p->delta;
    size_t K = (size_t)ceil((b - a) / step) + 1;
    if (K > SCAN_MAX)
        K = SCAN_MAX;
    if (K < 8)
        K = 8;
    double *ls = malloc(2 * K * sizeof *ls);
    if (!ls)
        return vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
    double *H = ls + K;
    int rc = VMR_OK;
    size_t imin = 0, k_done = K;
    double u_prev = NAN, h_prev = NAN;
    for (size_t i = 0; i < K; i++) {
        mpoint pt;
        ls[i] = a + (b - a) * (double)i / (double)(K - 1);
        double guess = i > 0 ? u_prev + h_prev * (ls[i] - ls[i - 1]) : NAN;
        rc = solve_point_guess(st, ls[i], guess, &pt);
        if (rc)
            goto out;
        u_prev = pt.u;
        h_prev = pt.H;
        H[i] = pt.H;
        if (H[i] < H[imin])
            imin = i;
        if (opt->early_exit && H[i] < 0) {
            k_done = i + 1;
            break;
        }
    }
    if (opt->early_exit && H[imin] < 0) {
        ci->cls = VMR_MODEL_DST;
        ci->G_max = INFINITY;
        ci->H_min = H[imin];
        ci->sigma_at = exp(ls[imin]);
        goto out;
    }
    /* Global minimum of the slope, refined between the grid neighbours. */
    double at = ls[imin], hmin = H[imin];
    if (imin > 0 && imin + 1 < k_done) {
        rc = refine_min(st, ls[imin - 1], ls[imin], ls[imin + 1], H[imin], &at, &hmin);
        if (rc)
            goto out;
    }
    ci->H_min = hmin;
    ci->sigma_at = exp(at);
    if (opt->find_turns) {
        for (size_t i = 1; i < K; i++) {
            if ((H[i - 1] < 0) != (H[i] < 0)) {
                double r;
                rc = refine_root(st, ls[i - 1], ls[i], &r);
                if (rc)
                    goto out;
                add_turn(ci, r);
            } else if (H[i - 1] > 0 && i + 1 < K && H[i] > 0 && H[i] < H[i - 1] &&
                       H[i] <= H[i + 1]) {
                /* A dip between grid points may still cross zero. */
                double m, hm;
                rc = refine_min(st, ls[i - 1], ls[i], ls[i + 1], H[i], &m, &hm);
                if (rc)
                    goto out;
                if (hm < 0) {
                    double r1, r2;
                    rc = refine_root(st, ls[i - 1], m, &r1);
                    if (rc == VMR_OK)
                        rc = refine_root(st, m, ls[i + 1], &r2);
                    if (rc)
                        goto out;
                    add_turn(ci, r1);
                    add_turn(ci, r2);
                    if (hm < ci->H_min) {
                        ci->H_min = hm;
                        ci->sigma_at = exp(m);
                    }
                }
            }
        }
        qsort(ci->sigma_turn, ci->n_turn, sizeof(double), cmp_double);
        for (size_t k = 0; k < ci->n_turn; k++) {
            mpoint pt;
            rc = solve_point(st, ci->sigma_turn[k], &pt);
            if (rc)
                goto out;
            ci->sigma_turn[k] = exp(pt.lns);
            ci->gdot_turn[k] = exp(pt.u);
        }
    }
    if (ci->H_min <= 0 || ci->n_turn > 0) {
        ci->cls = VMR_MODEL_DST;
        ci->G_max = INFINITY;
    } else {
        double g = 1.0 / ci->H_min;
        ci->G_max = g > 1.0 ? g : 1.0; /* the liquid limit sigma -> 0 has slope 1 */
        ci->cls = ci->G_max > 1.0 + VMR_MODEL_CST_TOL ? VMR_MODEL_CST : VMR_MODEL_NEWTONIAN;
    }
out:
    free(ls);
    return rc;
}

/* The public computations at one (p0, T): check the inputs (who names the
 * caller), run fn on the state with GSL's abort handler off, free the solvers. */
static int run_at(const vmr_model_params *p, double p0, double T, void *out, const char *who,
                  int (*fn)(mstate *st, void *out))
{
    mstate st;
    int rc = state_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "%s: NULL output", who);
    vmr_gsl_quiet_begin();
    rc = fn(&st, out);
    vmr_gsl_quiet_end();
    state_free(&st);
    return rc;
}

/* Full classification, with every turning point. */
static int classify_full(mstate *st, void *ci)
{
    scan_opts opt = {1, 0};
    return classify_state(st, &opt, ci);
}

int vmr_model_classify(const vmr_model_params *p, double p0, double T, vmr_model_class_info *out)
{
    return run_at(p, p0, T, out, "vmr_model_classify", classify_full);
}

/* ------------------------------------------------------------------ */
/* Rate control                                                        */
/* ------------------------------------------------------------------ */

typedef struct gfun {
    mstate *st;
    double target; /* ln gdot */
    int err;
} gfun;

static double g_of_lns(double lns, void *vp)
{
    gfun *w = vp;
    mpoint pt;
    if (solve_point(w->st, lns, &pt) != VMR_OK) {
        w->err = 1;
        return NAN;
    }
    return pt.u - w->target;
}

/* Stress on the monotonic piece [a, b] (ln sigma; either end may be infinite)
 * where ln gdot = target; NaN if the piece does not reach it. */
static int piece_solve(mstate *st, double a, double b, double ua, double ub, double target,
                       double *lns_out)
{
    *lns_out = NAN;
    int inc = ub > ua;
    double lo = inc ? ua : ub, hi = inc ? ub : ua;
    if (!(target >= lo && target <= hi))
        return VMR_OK;
    gfun w = {st, target, 0};
    int open_a = isinf(a), open_b = isinf(b);
    if (open_a && open_b) {
        /* the whole curve: start around the stress of the liquid branch */
        double mid = target + (isfinite(st->lneta) ? st->lneta : 0.0);
        a = mid - 1.0;
        b = mid + 1.0;
    } else if (open_a) {
        a = b - 1.0;
    } else if (open_b) {
        b = a + 1.0;
    }
    /* Move open ends outward until the target is passed. */
    double stepsz = 1.0;
    for (int it = 0; open_a && it < 200; it++) {
        double g = g_of_lns(a, &w);
        if (w.err)
            return VMR_ERR_NOCONV;
        if ((inc && g <= 0) || (!inc && g >= 0))
            break;
        stepsz *= 2;
        a -= stepsz;
    }
    stepsz = 1.0;
    for (int it = 0; open_b && it < 200; it++) {
        double g = g_of_lns(b, &w);
        if (w.err)
            return VMR_ERR_NOCONV;
        if ((inc && g >= 0) || (!inc && g <= 0))
            break;
        stepsz *= 2;
        b += stepsz;
    }
    double ga = g_of_lns(a, &w), gb = g_of_lns(b, &w);
    if (w.err)
        return vmr_fail(VMR_ERR_NOCONV, "model: rate solve failed");
    if (ga == 0) {
        *lns_out = a;
        return VMR_OK;
    }
    if (gb == 0) {
        *lns_out = b;
        return VMR_OK;
    }
    if ((ga < 0) == (gb < 0))
        return VMR_OK;
    gsl_function F = {g_of_lns, &w};
    double r;
    int rc = brent_solve(&F, a, b, 200, 1e-14, &w.err, &r);
    if (rc == VMR_ERR_NOMEM)
        return rc;
    if (rc)
        return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for sigma at gdot = %g",
                        exp(target));
    *lns_out = r;
    return VMR_OK;
}

/* Monotonic pieces of gdot(sigma) between turning points. */
typedef struct pieces {
    size_t n;
    double a[VMR_MODEL_MAX_TURN + 1], b[VMR_MODEL_MAX_TURN + 1];   /* ln sigma */
    double ua[VMR_MODEL_MAX_TURN + 1], ub[VMR_MODEL_MAX_TURN + 1]; /* ln gdot */
    int inc[VMR_MODEL_MAX_TURN + 1];
} pieces;

static int make_pieces(mstate *st, const vmr_model_class_info *ci, pieces *pc)
{
    memset(pc, 0, sizeof *pc);
    pc->n = ci->n_turn + 1;
    for (size_t j = 0; j < pc->n; j++) {
        pc->a[j] = j == 0 ? -INFINITY : log(ci->sigma_turn[j - 1]);
        pc->b[j] = j + 1 == pc->n ? INFINITY : log(ci->sigma_turn[j]);
        pc->ua[j] = j == 0 ? -INFINITY : log(ci->gdot_turn[j - 1]);
        pc->ub[j] = j + 1 == pc->n ? INFINITY : log(ci->gdot_turn[j]);
        pc->inc[j] = (j % 2) == 0;
        if (!pc->inc[j]) {
            /* decreasing pieces run from +inf-like to -inf-like only at open ends */
            if (j == 0)
                pc->ua[j] = INFINITY;
            if (j + 1 == pc->n)
                pc->ub[j] = -INFINITY;
        }
    }
    if (st->mode == MODE_SOLID && st->sy > 0) {
        /* no flow below the yield stress: the curve starts at sigma_y */
        pc->a[0] = log(st->sy);
    }
    return VMR_OK;
}

/* All stresses at ln gdot = target, increasing, with stability flags. */
static int rate_solutions(mstate *st, const pieces *pc, double target, double *sig, int *stab,
                          size_t *piece, size_t *ns)
{
    *ns = 0;
    if (st->mode != MODE_MIX) {
        double g = exp(target);
        sig[0] = st->mode == MODE_LIQUID ? exp(st->lneta + target)
                                         : st->sy + st->p->B * pow(g, st->p->n);
        stab[0] = 1;
        piece[0] = 0;
        *ns = 1;
        return VMR_OK;
    }
    for (size_t j = 0; j < pc->n; j++) {
        double r;
        int rc = piece_solve(st, pc->a[j], pc->b[j], pc->ua[j], pc->ub[j], target, &r);
        if (rc)
            return rc;
        if (isnan(r))
            continue;
        sig[*ns] = exp(r);
        stab[*ns] = pc->inc[j];
        piece[*ns] = j;
        (*ns)++;
    }
    return VMR_OK;
}

/* Stress followed by a rate ramp (up: increasing rates) through the
 * solutions of r, piece[] naming the piece of each: stay on the current
 * stable piece while it exists, otherwise jump to the nearest stable
 * solution in the direction of the ramp, else to the outermost one. */
static void rate_ramp(const vmr_model_ratecurve *r, const size_t *piece, int up, double *out)
{
    const size_t none = (size_t)-1, m = r->max_sol;
    size_t cur = none;
    double last = 0.0;
    for (size_t step = 0; step < r->n; step++) {
        size_t i = up ? step : r->n - 1 - step, ns = r->nsol[i], pick = none;
        const double *sig = r->sigma + i * m;
        const int *stb = r->stable + i * m;
        const size_t *pcs = piece + i * m;
        for (size_t k = 0; k < ns; k++)
            if (stb[k] && pcs[k] == cur)
                pick = k;
        /* Solutions are in increasing stress: scan them in the ramp's direction. */
        for (size_t j = 0; j < ns && pick == none; j++) {
            size_t k = up ? j : ns - 1 - j;
            if (stb[k] && (cur == none || (up ? sig[k] >= last : sig[k] <= last)))
                pick = k;
        }
        for (size_t j = 0; j < ns && pick == none; j++) {
            size_t k = up ? ns - 1 - j : j;
            if (stb[k])
                pick = k;
        }
        out[i] = pick == none ? NAN : sig[pick];
        if (pick != none) {
            cur = pcs[pick];
            last = sig[pick];
        }
    }
}

void vmr_model_ratecurve_free(vmr_model_ratecurve **rc)
{
    if (!rc || !*rc)
        return;
    vmr_model_ratecurve *r = *rc;
    free(r->gdot);
    free(r->nsol);
    free(r->sigma);
    free(r->stable);
    free(r->sigma_up);
    free(r->sigma_down);
    free(r);
    *rc = NULL;
}

int vmr_model_flowcurve_rate(const vmr_model_params *p, double p0, double T,
                             const double *gdot, size_t n, vmr_model_ratecurve **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_rate: NULL output");
    *out = NULL;
    mstate st;
    int rc = state_init(&st, p, p0, T);
    if (rc)
        return rc;
    if (n == 0 || !gdot)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_rate: no rates");
    for (size_t i = 0; i < n; i++) {
        if (!(gdot[i] > 0) || !isfinite(gdot[i]))
            return vmr_fail(VMR_ERR_INVALID, "gdot[%zu] must be finite and > 0 (got %g)", i,
                            gdot[i]);
        if (i > 0 && !(gdot[i] > gdot[i - 1]))
            return vmr_fail(VMR_ERR_INVALID, "rates must increase (gdot[%zu] = %g)", i, gdot[i]);
    }
    vmr_model_ratecurve *r = calloc(1, sizeof *r);
    if (!r)
        return vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
    vmr_gsl_quiet_begin();
    vmr_model_class_info ci;
    pieces pc;
    size_t *piece_up = NULL;
    rc = classify_full(&st, &ci);
    if (rc)
        goto done;
    make_pieces(&st, &ci, &pc);
    r->n = n;
    r->max_sol = pc.n;
    r->n_turn = ci.n_turn;
    memcpy(r->sigma_turn, ci.sigma_turn, sizeof ci.sigma_turn);
    memcpy(r->gdot_turn, ci.gdot_turn, sizeof ci.gdot_turn);
    r->gdot = malloc(n * sizeof *r->gdot);
    r->nsol = calloc(n, sizeof *r->nsol);
    r->sigma = malloc(n * pc.n * sizeof *r->sigma);
    r->stable = calloc(n * pc.n, sizeof *r->stable);
    r->sigma_up = malloc(n * sizeof *r->sigma_up);
    r->sigma_down = malloc(n * sizeof *r->sigma_down);
    piece_up = malloc(n * pc.n * sizeof *piece_up);
    if (!r->gdot || !r->nsol || !r->sigma || !r->stable || !r->sigma_up || !r->sigma_down ||
        !piece_up) {
        rc = vmr_fail(VMR_ERR_NOMEM, "model: out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        r->gdot[i] = gdot[i];
        double *sig = r->sigma + i * pc.n;
        for (size_t k = 0; k < pc.n; k++)
            sig[k] = NAN;
        rc = rate_solutions(&st, &pc, log(gdot[i]), sig, r->stable + i * pc.n,
                            piece_up + i * pc.n, &r->nsol[i]);
        if (rc)
            goto done;
    }
    rate_ramp(r, piece_up, 1, r->sigma_up);
    rate_ramp(r, piece_up, 0, r->sigma_down);
done:
    free(piece_up);
    vmr_gsl_quiet_end();
    state_free(&st);
    if (rc)
        vmr_model_ratecurve_free(&r);
    *out = r;
    return rc;
}

/* ------------------------------------------------------------------ */
/* DST region in the (p0, sigma) plane                                 */
/* ------------------------------------------------------------------ */

static int dst_state(mstate *st, void *out)
{
    vmr_model_dst *d = out;
    vmr_model_class_info ci;
    d->p0 = st->p0;
    d->T = st->T;
    d->dst = 0;
    d->sigma_lo = d->sigma_hi = d->gdot_lo = d->gdot_hi = NAN;
    d->sigma_up_to = d->sigma_down_to = NAN;
    d->delta_sigma = d->delta_sigma_down = 0.0;
    int rc = classify_full(st, &ci);
    if (rc)
        return rc;
    if (ci.n_turn < 2)
        return VMR_OK;
    pieces pc;
    make_pieces(st, &ci, &pc);
    d->dst = 1;
    d->sigma_lo = ci.sigma_turn[0];
    d->sigma_hi = ci.sigma_turn[1];
    d->gdot_lo = ci.gdot_turn[0];
    d->gdot_hi = ci.gdot_turn[1];
    /* Up-ramp: from the end of the liquid branch to the first stable piece above. */
    for (size_t j = 2; j < pc.n; j += 2) {
        double r;
        rc = piece_solve(st, pc.a[j], pc.b[j], pc.ua[j], pc.ub[j], log(d->gdot_lo), &r);
        if (rc)
            return rc;
        if (!isnan(r)) {
            d->sigma_up_to = exp(r);
            break;
        }
    }
    /* Down-ramp: from the start of the solid branch down to the liquid branch. */
    {
        double r;
        rc = piece_solve(st, pc.a[0], pc.b[0], pc.ua[0], pc.ub[0], log(d->gdot_hi), &r);
        if (rc)
            return rc;
        d->sigma_down_to = exp(r);
    }
    d->delta_sigma = d->sigma_up_to - d->sigma_lo;
    d->delta_sigma_down = d->sigma_hi - d->sigma_down_to;
    return VMR_OK;
}

int vmr_model_dst_at(const vmr_model_params *p, double p0, double T, vmr_model_dst *out)
{
    return run_at(p, p0, T, out, "vmr_model_dst_at", dst_state);
}

/* Minimum slope H_min(p0): negative with DST, positive without. */
typedef struct pfun {
    const vmr_model_params *p;
    double T;
    int err;
    double sigma_at;
} pfun;

/* Scan-only classification at p0 for the boundary searches, with the looser
 * inner tolerance they can afford; *mode receives the state's mode (may be
 * NULL). Returns 0, or 1 after setting w->err. */
static int classify_at(pfun *w, double p0, int early_exit, vmr_model_class_info *ci, int *mode)
{
    mstate st;
    scan_opts opt = {0, early_exit};
    if (state_init(&st, w->p, p0, w->T) != VMR_OK) {
        w->err = 1;
        return 1;
    }
    if (mode)
        *mode = st.mode;
    st.tol = 1e-12;
    int rc = classify_state(&st, &opt, ci);
    state_free(&st);
    if (rc)
        w->err = 1;
    return rc != VMR_OK;
}

static double hmin_of_p0(double p0, void *vp)
{
    pfun *w = vp;
    vmr_model_class_info ci;
    int mode;
    if (classify_at(w, p0, 0, &ci, &mode))
        return NAN;
    /* Without a mixture the sign is known: always solid-like or always liquid. */
    if (mode != MODE_MIX)
        return mode == MODE_SOLID ? -1.0 : 1.0;
    w->sigma_at = ci.sigma_at;
    return ci.H_min;
}

/* Continuous version for the root finder: the scan-only classification
 * stops early on DST, so use the refined minimum everywhere. */
static int dst_end_bracketed(const vmr_model_params *p, double T, double lo, double hi,
                             double *p0_c, double *sigma_c)
{
    pfun w = {p, T, 0, NAN};
    gsl_function F = {hmin_of_p0, &w};
    double flo = hmin_of_p0(lo, &w), fhi = hmin_of_p0(hi, &w);
    if (w.err)
        return vmr_fail(VMR_ERR_NOCONV, "model: DST boundary: evaluation failed");
    if (!((flo <= 0) && (fhi > 0)))
        return vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change between p0 = %g and %g",
                        lo, hi);
    if (flo == 0) {
        *p0_c = lo;
    } else {
        int rc = brent_solve(&F, lo, hi, 100, 1e-10, &w.err, p0_c);
        if (rc == VMR_ERR_NOMEM)
            return rc;
        if (rc)
            return vmr_fail(VMR_ERR_NOCONV, "model: no convergence for the DST-CST boundary");
    }
    if (sigma_c) {
        hmin_of_p0(*p0_c, &w);
        *sigma_c = w.sigma_at;
    }
    return VMR_OK;
}

int vmr_model_dst_end(const vmr_model_params *p, double T, double p0_lo, double p0_hi,
                      double *p0_c, double *sigma_c)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!(isfinite(p0_lo) && isfinite(p0_hi) && p0_lo < p0_hi))
        return vmr_fail(VMR_ERR_INVALID, "DST boundary: need p0_lo < p0_hi (got %g, %g)", p0_lo,
                        p0_hi);
    if (!(isfinite(T) && T >= 0))
        return vmr_fail(VMR_ERR_INVALID, "T must be finite and >= 0 (got %g)", T);
    if (!p0_c)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_dst_end: NULL output");
    /* Only (p0m, p0*) can hold DST; search for the first change on a grid. */
    double lo = p0_lo > p->p0m ? p0_lo : p->p0m + 1e-9;
    double ps = vmr_model_pstar(p, T);
    double hi = p0_hi < ps ? p0_hi : ps - 1e-9;
    if (!(lo < hi))
        return vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change in [%g, %g]", p0_lo, p0_hi);
    vmr_gsl_quiet_begin();
    pfun w = {p, T, 0, NAN};
    const int K = 64;
    double prev_p = lo, prev = hmin_of_p0(lo, &w);
    rc = VMR_ERR_NOTFOUND;
    for (int k = 1; k <= K && !w.err; k++) {
        double x = lo + (hi - lo) * k / K;
        double v = hmin_of_p0(x, &w);
        if (prev <= 0 && v > 0) {
            rc = dst_end_bracketed(p, T, prev_p, x, p0_c, sigma_c);
            break;
        }
        prev = v;
        prev_p = x;
    }
    if (w.err)
        rc = vmr_fail(VMR_ERR_NOCONV, "model: DST boundary: evaluation failed");
    else if (rc == VMR_ERR_NOTFOUND)
        rc = vmr_fail(VMR_ERR_NOTFOUND, "model: no DST-CST change in [%g, %g] at T = %g", p0_lo,
                      p0_hi, T);
    vmr_gsl_quiet_end();
    return rc;
}

/* ------------------------------------------------------------------ */
/* Phase diagram in the (T, p0) plane                                  */
/* ------------------------------------------------------------------ */

int vmr_model_Tc(const vmr_model_params *p, double *Tc)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    *Tc = NAN;
    if (!isnan(p->pstar))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0* is fixed (pstar = %g), not a function of T",
                        p->pstar);
    if (!(p->c > p->p0m))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0*(0) = c = %g is not above p0m = %g", p->c,
                        p->p0m);
    if (!(p->a > 0 && p->b > 0))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c: p0*(T) does not decrease (a = %g, b = %g)", p->a,
                        p->b);
    /* c [1 - a ln(1 + b T)] = p0m has the closed-form solution below. */
    *Tc = expm1((1.0 - p->p0m / p->c) / p->a) / p->b;
    if (!isfinite(*Tc))
        return vmr_fail(VMR_ERR_NOTFOUND, "T^c overflows");
    return VMR_OK;
}

void vmr_model_phase_spec_default(vmr_model_phase_spec *spec)
{
    spec->T_min = 1e-6;
    spec->T_max = 1e-1;
    spec->nT = 200;
    spec->p0_min = 3.75;
    spec->p0_max = 4.10;
    spec->np0 = 200;
}

void vmr_model_phase_free(vmr_model_phase **ph)
{
    if (!ph || !*ph)
        return;
    vmr_model_phase *x = *ph;
    free(x->T);
    free(x->p0);
    free(x->G_max);
    free(x->cls);
    free(x->p0_dst);
    free(x->p0_cst);
    free(x);
    *ph = NULL;
}

/* Indicator for the CST-Newtonian boundary: G_max - (1 + tol). */
static double gexcess_of_p0(double p0, void *vp)
{
    pfun *w = vp;
    vmr_model_class_info ci;
    if (classify_at(w, p0, 1, &ci, NULL))
        return NAN;
    if (ci.cls == VMR_MODEL_DST)
        return 1.0;
    return ci.G_max - (1.0 + VMR_MODEL_CST_TOL);
}

static int cst_end_bracketed(const vmr_model_params *p, double T, double lo, double hi,
                             double *p0_c)
{
    pfun w = {p, T, 0, NAN};
    gsl_function F = {gexcess_of_p0, &w};
    double flo = gexcess_of_p0(lo, &w), fhi = gexcess_of_p0(hi, &w);
    if (w.err || !(flo > 0 && fhi <= 0))
        return VMR_ERR_NOTFOUND;
    int rc = brent_solve(&F, lo, hi, 100, 1e-8, &w.err, p0_c);
    return rc == VMR_ERR_NOTFOUND ? VMR_ERR_NOCONV : rc;
}

int vmr_model_phase_diagram(const vmr_model_params *p, const vmr_model_phase_spec *spec,
                            vmr_model_phase **out)
{
    if (!out || !spec)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_diagram: NULL argument");
    *out = NULL;
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    if (!(spec->T_min > 0 && spec->T_max >= spec->T_min && isfinite(spec->T_max)))
        return vmr_fail(VMR_ERR_INVALID, "phase: need 0 < T_min <= T_max (got %g, %g)",
                        spec->T_min, spec->T_max);
    if (!(isfinite(spec->p0_min) && isfinite(spec->p0_max) && spec->p0_max >= spec->p0_min))
        return vmr_fail(VMR_ERR_INVALID, "phase: need p0_min <= p0_max (got %g, %g)",
                        spec->p0_min, spec->p0_max);
    if (spec->nT < 1 || spec->np0 < 1 || spec->nT > 100000 || spec->np0 > 100000)
        return vmr_fail(VMR_ERR_INVALID, "phase: grid sizes must be in 1..100000 (got %zu, %zu)",
                        spec->nT, spec->np0);
    size_t nT = spec->nT, np = spec->np0;
    vmr_model_phase *ph = calloc(1, sizeof *ph);
    if (!ph)
        return vmr_fail(VMR_ERR_NOMEM, "phase: out of memory");
    ph->nT = nT;
    ph->np0 = np;
    ph->T = malloc(nT * sizeof *ph->T);
    ph->p0 = malloc(np * sizeof *ph->p0);
    ph->G_max = malloc(nT * np * sizeof *ph->G_max);
    ph->cls = malloc(nT * np * sizeof *ph->cls);
    ph->p0_dst = malloc(nT * sizeof *ph->p0_dst);
    ph->p0_cst = malloc(nT * sizeof *ph->p0_cst);
    if (!ph->T || !ph->p0 || !ph->G_max || !ph->cls || !ph->p0_dst || !ph->p0_cst) {
        vmr_model_phase_free(&ph);
        return vmr_fail(VMR_ERR_NOMEM, "phase: out of memory");
    }
    vmr_model_log_grid(spec->T_min, spec->T_max, nT, ph->T);
    for (size_t j = 0; j < np; j++)
        ph->p0[j] = np == 1 ? spec->p0_min
                            : spec->p0_min + (spec->p0_max - spec->p0_min) * (double)j /
                                                 (double)(np - 1);
    if (vmr_model_Tc(p, &ph->Tc) != VMR_OK)
        ph->Tc = NAN;
    vmr_gsl_quiet_begin();
    scan_opts opt = {0, 1};
    mstate st;
    memset(&st, 0, sizeof st);
    for (size_t i = 0; i < nT && rc == VMR_OK; i++) {
        double T = ph->T[i];
        ph->p0_dst[i] = ph->p0_cst[i] = NAN;
        for (size_t j = 0; j < np; j++) {
            vmr_model_class_info ci;
            gsl_root_fsolver *keep = st.rs;
            gsl_root_fdfsolver *keepn = st.rn;
            rc = state_init(&st, p, ph->p0[j], T);
            st.rs = keep;
            st.rn = keepn;
            if (rc)
                break;
            st.tol = 1e-11;
            rc = classify_state(&st, &opt, &ci);
            if (rc)
                break;
            ph->G_max[i * np + j] = ci.G_max;
            ph->cls[i * np + j] = ci.cls;
        }
        if (rc)
            break;
        /* Boundaries: first DST -> non-DST and first CST -> Newtonian change
         * above p0m, refined between the grid points. */
        int found_dst = 0, found_cst = 0;
        for (size_t j = 1; j < np; j++) {
            int c0 = ph->cls[i * np + j - 1], c1 = ph->cls[i * np + j];
            if (ph->p0[j] <= p->p0m)
                continue;
            if (!found_dst && c0 == VMR_MODEL_DST && c1 != VMR_MODEL_DST) {
                double pc;
                double lo = ph->p0[j - 1] > p->p0m ? ph->p0[j - 1] : p->p0m + 1e-12;
                int r2 = dst_end_bracketed(p, T, lo, ph->p0[j], &pc, NULL);
                if (r2 == VMR_OK)
                    ph->p0_dst[i] = pc;
                else if (r2 == VMR_ERR_NOTFOUND)
                    ph->p0_dst[i] = 0.5 * (ph->p0[j - 1] + ph->p0[j]);
                found_dst = 1;
            }
            if (!found_cst && c0 != VMR_MODEL_NEWTONIAN && c1 == VMR_MODEL_NEWTONIAN) {
                double pc = NAN;
                double ps = vmr_model_pstar(p, T);
                if (ps > ph->p0[j - 1] && ps <= ph->p0[j] &&
                    gexcess_of_p0(ps, &(pfun){p, T, 0, NAN}) <= 0 &&
                    gexcess_of_p0(ph->p0[j - 1], &(pfun){p, T, 0, NAN}) > 0) {
                    /* f drops to 0 at p0*: the boundary sits exactly there */
                    pc = ps;
                    ph->p0_cst[i] = pc;
                } else if (cst_end_bracketed(p, T, ph->p0[j - 1], ph->p0[j], &pc) == VMR_OK) {
                    ph->p0_cst[i] = pc;
                } else {
                    ph->p0_cst[i] = 0.5 * (ph->p0[j - 1] + ph->p0[j]);
                }
                found_cst = 1;
            }
        }
        vmr_clear_error();
    }
    state_free(&st);
    vmr_gsl_quiet_end();
    if (rc) {
        vmr_model_phase_free(&ph);
        return rc;
    }
    *out = ph;
    return VMR_OK;
}
