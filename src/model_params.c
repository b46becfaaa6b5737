/* The parameters of the constitutive model: their table (names, kinds,
 * ranges), defaults, checks and text form, and the names of the forms of f
 * and of the classes (docs/model.md). */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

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
