/* Parameter descriptors (vmrheo/params.h): the functions that work on any
 * table, and the library's table of vmr_params.
 *
 * How to add a parameter: a field in vmr_params (include/vmrheo/sim.h) and
 * its descriptor in `table` below (key, type, default, range, unit, meaning,
 * state record); the defaults, the single-key checks, get/set by name, the
 * state file, the program's configuration, run.json and docs/config.md
 * follow from it (docs/architecture.md "Parameters").
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "param_table.h"

/* ---------------------------------------------------------------- text */

void vmr_param_fmt_double(double x, char *buf, size_t n)
{
    snprintf(buf, n, "%.15g", x);
    if (strtod(buf, NULL) != x)
        snprintf(buf, n, "%.17g", x);
}

/* Strict numbers: the whole text (blanks after it allowed); ERANGE is a
 * range error, not "not a number". */
enum { NUM_OK = 0, NUM_NAN, NUM_RANGE, NUM_INF };
static int parse_number(const char *text, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(text, &end);
    if (end == text)
        return NUM_NAN;
    while (*end == ' ' || *end == '\t')
        end++;
    if (*end != '\0')
        return NUM_NAN;
    if (errno == ERANGE)
        return NUM_RANGE;
    if (!isfinite(d))
        return NUM_INF;
    *out = d;
    return NUM_OK;
}

/* A bound as people write it: the shorter of the round-trip decimal and the
 * shortest exact mantissa-exponent form without padding ("5e7", "1e-6"). */
static void bound_text(double x, char *buf, size_t n)
{
    if (isinf(x)) {
        snprintf(buf, n, "%sinf", x < 0 ? "-" : "");
        return;
    }
    char plain[40], e[64], t[48];
    vmr_param_fmt_double(x, plain, sizeof plain);
    e[0] = '\0';
    for (int p = 0; p <= 16; p++) {
        snprintf(t, sizeof t, "%.*e", p, x);
        if (strtod(t, NULL) == x) {
            char *m = strchr(t, 'e');
            int ex = atoi(m + 1);
            *m = '\0';
            snprintf(e, sizeof e, "%se%d", t, ex);
            break;
        }
    }
    snprintf(buf, n, "%s", e[0] && strlen(e) < strlen(plain) ? e : plain);
}

static int interval_text(const vmr_param *d, char *buf, size_t n)
{
    char lo[40], hi[40];
    bound_text(d->lo, lo, sizeof lo);
    bound_text(d->hi, hi, sizeof hi);
    return snprintf(buf, n, "%c%s, %s%c", (d->flags & VMR_PARAM_LO_OPEN) || isinf(d->lo) ? '(' : '[', lo, hi,
                    (d->flags & VMR_PARAM_HI_OPEN) || isinf(d->hi) ? ')' : ']');
}

static int in_range(const vmr_param *d, double x)
{
    if (!isfinite(x))
        return 0;
    if ((d->flags & VMR_PARAM_LO_OPEN) ? !(x > d->lo) : !(x >= d->lo))
        return 0;
    if ((d->flags & VMR_PARAM_HI_OPEN) ? !(x < d->hi) : !(x <= d->hi))
        return 0;
    return 1;
}

static int choices_text(const vmr_param *d, char *buf, size_t n)
{
    size_t len = 0;
    if (n)
        buf[0] = '\0';
    for (const vmr_param_choice *c = d->choices; c && c->name; c++) {
        int w = snprintf(n > len ? buf + len : NULL, n > len ? n - len : 0, "%s%s", c == d->choices ? "" : ", ",
                         c->name);
        len += (size_t)w;
    }
    return (int)len;
}

int vmr_param_range_text(const vmr_param *d, char *buf, size_t n)
{
    char iv[100], ch[512];
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
        interval_text(d, iv, sizeof iv);
        return snprintf(buf, n, "integer in %s", iv);
    case VMR_PARAM_DOUBLE:
        interval_text(d, iv, sizeof iv);
        return snprintf(buf, n, "number in %s", iv);
    case VMR_PARAM_UINT64:
        return snprintf(buf, n, "integer in [0, 2^64 - 1]");
    case VMR_PARAM_LIST:
        interval_text(d, iv, sizeof iv);
        return snprintf(buf, n, "list of %d to %d numbers in %s", d->min_count, d->max_count, iv);
    case VMR_PARAM_CHOICE:
        choices_text(d, ch, sizeof ch);
        return snprintf(buf, n, "one of %s", ch);
    case VMR_PARAM_NAMES:
        if (d->max_count > 1)
            return snprintf(buf, n, "comma list of at most %d names", d->max_count);
        return snprintf(buf, n, "a name");
    }
    return snprintf(buf, n, "?");
}

const char *vmr_param_choice_name(const vmr_param *d, int v)
{
    for (const vmr_param_choice *c = d->choices; c && c->name; c++)
        if (c->value == v)
            return c->name;
    return NULL;
}

int vmr_param_choice_value(const vmr_param *d, const char *name, int *v)
{
    for (const vmr_param_choice *c = d->choices; c && c->name; c++)
        if (strcasecmp(c->name, name) == 0) {
            *v = c->value;
            return 0;
        }
    return -1;
}

/* ---------------------------------------------------------------- values */

#define AT(type, base, off) ((type *)((char *)(base) + (off)))
#define CAT(type, base, off) ((const type *)((const char *)(base) + (off)))

/* Parse "a, b, c" into at most max finite numbers in range: the number of
 * entries, or -1 (entry *bad is not a number), -3 (entry *bad is out of
 * range) or -2 (more than max); the bad entry's text into tok. */
static int parse_list(const vmr_param *d, const char *text, double *vals, int max, int *bad, char *tok,
                      size_t ntok)
{
    int n = 0;
    const char *p = text;
    while (*p) {
        size_t len = strcspn(p, ",");
        const char *t = p, *e = p + len;
        while (t < e && (*t == ' ' || *t == '\t'))
            t++;
        p = *e ? e + 1 : e;
        if (t == e)
            continue; /* empty entries (", ,") are skipped */
        snprintf(tok, ntok, "%.*s", (int)(e - t), t);
        *bad = n + 1;
        if ((size_t)(e - t) >= ntok)
            return -1;
        double x;
        if (n == max)
            return -2;
        if (parse_number(tok, &x) != NUM_OK)
            return -1;
        if (!in_range(d, x))
            return -3;
        vals[n++] = x;
    }
    return n;
}

static const char *key_of(const vmr_param *d, char *buf, size_t n)
{
    snprintf(buf, n, "%s.%s", d->section, d->key);
    return buf;
}

/* the check hook's detail, prefixed with the key unless it names it */
static int hook_check(const vmr_param *d, const void *base)
{
    if (!d->check)
        return VMR_OK;
    int st = d->check(d, base);
    if (st) {
        char k[96], det[900];
        key_of(d, k, sizeof k);
        snprintf(det, sizeof det, "%s", vmr_error_detail());
        if (strncmp(det, k, strlen(k)) == 0)
            return st;
        return vmr_fail(st, "%s: %s", k, det);
    }
    return VMR_OK;
}

int vmr_param_set_text(const vmr_param *d, void *base, const char *text)
{
    char k[96], iv[100];
    key_of(d, k, sizeof k);
    double x = 0;
    int nr;
    if (!text)
        text = "";
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
    case VMR_PARAM_DOUBLE:
        nr = parse_number(text, &x);
        interval_text(d, iv, sizeof iv);
        if (nr == NUM_RANGE)
            return vmr_fail(VMR_ERR_INVALID, "%s = %s is out of range %s", k, text, iv);
        if (nr == NUM_NAN)
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' is not a number", k, text);
        if (nr == NUM_INF)
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' is not a finite number", k, text);
        if (!in_range(d, x))
            return vmr_fail(VMR_ERR_INVALID, "%s = %s is out of range %s", k, text, iv);
        if (d->type != VMR_PARAM_DOUBLE && x != floor(x))
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' is not an integer", k, text);
        if (d->type == VMR_PARAM_INT)
            *AT(int, base, d->offset) = (int)x;
        else if (d->type == VMR_PARAM_LONG)
            *AT(long, base, d->offset) = (long)x;
        else
            *AT(double, base, d->offset) = x;
        return VMR_OK;
    case VMR_PARAM_UINT64: {
        const char *digits = text;
        while (*digits == ' ' || *digits == '\t')
            digits++; /* strtoull skips blanks, then takes "-1" as 2^64 - 1 */
        if (digits[0] == '-')
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' must be a non-negative integer", k, text);
        char *end;
        errno = 0;
        unsigned long long u = strtoull(text, &end, 0);
        if (end != text && *end == '\0' && errno == ERANGE)
            return vmr_fail(VMR_ERR_INVALID, "%s = %s is out of range [0, %llu]", k, text,
                            (unsigned long long)UINT64_MAX);
        if (end == text || *end != '\0' || errno == ERANGE)
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' is not a non-negative integer", k, text);
        *AT(uint64_t, base, d->offset) = (uint64_t)u;
        return VMR_OK;
    }
    case VMR_PARAM_LIST: {
        double vals[256];
        char tok[128];
        int max = d->max_count < 256 ? d->max_count : 256, bad = 0;
        int n = parse_list(d, text, vals, max, &bad, tok, sizeof tok);
        interval_text(d, iv, sizeof iv);
        if (n == -1)
            return vmr_fail(VMR_ERR_INVALID, "%s: entry %d of '%s' is not a number", k, bad, text);
        if (n == -3)
            return vmr_fail(VMR_ERR_INVALID, "%s: entry %d of '%s' (%s) is out of range %s", k, bad, text, tok, iv);
        if (n < d->min_count) {
            if (d->min_count == d->max_count)
                return vmr_fail(VMR_ERR_INVALID, "%s: '%s' must be a list of %d numbers in %s", k, text,
                                d->max_count, iv);
            if (d->min_count > 0)
                return vmr_fail(VMR_ERR_INVALID, "%s: '%s' must be a list of %d to %d numbers in %s", k, text,
                                d->min_count, d->max_count, iv);
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' must be a list of at most %d numbers in %s", k, text,
                            d->max_count, iv);
        }
        double *v = AT(double, base, d->offset);
        for (int i = 0; i < d->max_count; i++)
            v[i] = i < n ? vals[i] : 0.0;
        *AT(int, base, d->count_offset) = n;
        return VMR_OK;
    }
    case VMR_PARAM_CHOICE: {
        int v;
        char *t = strdup(text), *e;
        if (!t)
            return vmr_fail(VMR_ERR_NOMEM, "%s", k);
        for (e = t + strlen(t); e > t && (e[-1] == ' ' || e[-1] == '\t'); e--)
            *(e - 1) = '\0';
        int r = vmr_param_choice_value(d, t, &v);
        free(t);
        if (r != 0) {
            char ch[512];
            choices_text(d, ch, sizeof ch);
            return vmr_fail(VMR_ERR_INVALID, "%s: '%s' must be one of %s", k, text, ch);
        }
        *AT(int, base, d->offset) = v;
        return VMR_OK;
    }
    case VMR_PARAM_NAMES: {
        size_t len = strlen(text);
        if (len >= d->size)
            return vmr_fail(VMR_ERR_INVALID, "%s: '%.40s...' is longer than %zu characters", k, text, d->size - 1);
        char *dst = AT(char, base, d->offset);
        char old[VMR_PARAMS_NAMES_SIZE > 64 ? VMR_PARAMS_NAMES_SIZE : 64];
        if (d->size > sizeof old)
            return vmr_fail(VMR_ERR_INVALID, "%s: name buffer too large", k);
        memcpy(old, dst, d->size);
        memset(dst, 0, d->size); /* zeros after the text: params compare as bytes */
        memcpy(dst, text, len);
        int st = hook_check(d, base);
        if (st)
            memcpy(dst, old, d->size);
        return st;
    }
    }
    return vmr_fail(VMR_ERR_INVALID, "%s: unknown parameter type %d", k, d->type);
}

int vmr_param_get_text(const vmr_param *d, const void *base, char *buf, size_t n)
{
    char t[40];
    switch (d->type) {
    case VMR_PARAM_INT:
        return snprintf(buf, n, "%d", *CAT(int, base, d->offset));
    case VMR_PARAM_LONG:
        return snprintf(buf, n, "%ld", *CAT(long, base, d->offset));
    case VMR_PARAM_DOUBLE:
        vmr_param_fmt_double(*CAT(double, base, d->offset), t, sizeof t);
        return snprintf(buf, n, "%s", t);
    case VMR_PARAM_UINT64:
        return snprintf(buf, n, "%llu", (unsigned long long)*CAT(uint64_t, base, d->offset));
    case VMR_PARAM_LIST: {
        const double *v = CAT(double, base, d->offset);
        int cnt = *CAT(int, base, d->count_offset);
        size_t len = 0;
        if (n)
            buf[0] = '\0';
        for (int i = 0; i < cnt && i < d->max_count; i++) {
            vmr_param_fmt_double(v[i], t, sizeof t);
            len += (size_t)snprintf(n > len ? buf + len : NULL, n > len ? n - len : 0, "%s%s", i ? ", " : "", t);
        }
        return (int)len;
    }
    case VMR_PARAM_CHOICE: {
        const char *name = vmr_param_choice_name(d, *CAT(int, base, d->offset));
        return snprintf(buf, n, "%s", name ? name : "?");
    }
    case VMR_PARAM_NAMES: {
        const char *s = CAT(char, base, d->offset);
        return snprintf(buf, n, "%.*s", (int)strnlen(s, d->size), s);
    }
    }
    return snprintf(buf, n, "?");
}

void vmr_param_set_default(const vmr_param *d, void *base)
{
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_CHOICE:
        *AT(int, base, d->offset) = (int)d->def;
        break;
    case VMR_PARAM_LONG:
        *AT(long, base, d->offset) = (long)d->def;
        break;
    case VMR_PARAM_DOUBLE:
        *AT(double, base, d->offset) = d->def;
        break;
    case VMR_PARAM_UINT64:
        *AT(uint64_t, base, d->offset) = (uint64_t)d->def;
        break;
    case VMR_PARAM_LIST: {
        double vals[256];
        char tok[128];
        int max = d->max_count < 256 ? d->max_count : 256, bad;
        int n = parse_list(d, d->def_text ? d->def_text : "", vals, max, &bad, tok, sizeof tok);
        double *v = AT(double, base, d->offset);
        for (int i = 0; i < d->max_count; i++)
            v[i] = i < n ? vals[i] : 0.0;
        *AT(int, base, d->count_offset) = n > 0 ? n : 0;
        break;
    }
    case VMR_PARAM_NAMES: {
        char *dst = AT(char, base, d->offset);
        memset(dst, 0, d->size);
        snprintf(dst, d->size, "%s", d->def_text ? d->def_text : "");
        break;
    }
    }
}

void vmr_param_table_defaults(const vmr_param *t, int n, void *base)
{
    for (int i = 0; i < n; i++)
        vmr_param_set_default(t + i, base);
}

int vmr_param_check(const vmr_param *d, const void *base)
{
    char k[96], iv[100], t[40];
    key_of(d, k, sizeof k);
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
    case VMR_PARAM_DOUBLE: {
        double x = d->type == VMR_PARAM_INT    ? (double)*CAT(int, base, d->offset)
                   : d->type == VMR_PARAM_LONG ? (double)*CAT(long, base, d->offset)
                                               : *CAT(double, base, d->offset);
        if (!in_range(d, x)) {
            interval_text(d, iv, sizeof iv);
            vmr_param_get_text(d, base, t, sizeof t);
            return vmr_fail(VMR_ERR_INVALID, "%s = %s is out of range %s", k, t, iv);
        }
        break;
    }
    case VMR_PARAM_UINT64:
        break;
    case VMR_PARAM_LIST: {
        int cnt = *CAT(int, base, d->count_offset);
        interval_text(d, iv, sizeof iv);
        if (cnt < d->min_count || cnt > d->max_count)
            return vmr_fail(VMR_ERR_INVALID, "%s must list %d to %d numbers (got %d)", k, d->min_count,
                            d->max_count, cnt);
        const double *v = CAT(double, base, d->offset);
        for (int i = 0; i < cnt; i++)
            if (!in_range(d, v[i]))
                return vmr_fail(VMR_ERR_INVALID, "%s: entry %d is %g, out of range %s", k, i + 1, v[i], iv);
        break;
    }
    case VMR_PARAM_CHOICE:
        if (!vmr_param_choice_name(d, *CAT(int, base, d->offset))) {
            char ch[512];
            choices_text(d, ch, sizeof ch);
            return vmr_fail(VMR_ERR_INVALID, "%s must be one of %s (got the value %d)", k, ch,
                            *CAT(int, base, d->offset));
        }
        break;
    case VMR_PARAM_NAMES:
        if (strnlen(CAT(char, base, d->offset), d->size) >= d->size)
            return vmr_fail(VMR_ERR_INVALID, "%s is not terminated within %zu characters", k, d->size);
        break;
    }
    return hook_check(d, base);
}

void vmr_param_value_of(const vmr_param *d, const void *base, vmr_param_value *v)
{
    memset(v, 0, sizeof *v);
    v->type = d->type;
    switch (d->type) {
    case VMR_PARAM_INT:
        v->i = *CAT(int, base, d->offset);
        break;
    case VMR_PARAM_LONG:
        v->i = *CAT(long, base, d->offset);
        break;
    case VMR_PARAM_DOUBLE:
        v->d = *CAT(double, base, d->offset);
        break;
    case VMR_PARAM_UINT64:
        v->u = *CAT(uint64_t, base, d->offset);
        break;
    case VMR_PARAM_LIST:
        v->list = CAT(double, base, d->offset);
        v->count = *CAT(int, base, d->count_offset);
        break;
    case VMR_PARAM_CHOICE:
        v->i = *CAT(int, base, d->offset);
        v->text = vmr_param_choice_name(d, (int)v->i);
        break;
    case VMR_PARAM_NAMES:
        v->text = CAT(char, base, d->offset);
        break;
    }
}

const vmr_param *vmr_param_table_find(const vmr_param *t, int n, const char *name)
{
    const char *dot = name ? strchr(name, '.') : NULL;
    if (!dot)
        return NULL;
    size_t ls = (size_t)(dot - name);
    for (int i = 0; i < n; i++)
        if (strlen(t[i].section) == ls && strncmp(t[i].section, name, ls) == 0 && strcmp(t[i].key, dot + 1) == 0)
            return t + i;
    return NULL;
}

/* ---------------------------------------------------------------- the table of vmr_params */

static int check_forces(const vmr_param *d, const void *base)
{
    const char *names = CAT(char, base, d->offset);
    if (!names[0])
        return VMR_OK; /* the terms their parameters switch on */
    const vmr_force_term *list[VMR_MAX_FORCE_TERMS];
    int n;
    return vmr_force_parse_terms(names, list, &n);
}

static int check_integrator(const vmr_param *d, const void *base)
{
    const char *name = CAT(char, base, d->offset);
    if (!name[0])
        return VMR_OK; /* keep the current one */
    return vmr_integrator_check_name(name);
}

static const vmr_param_choice shear_modes[] = {{"rate", VMR_SHEAR_RATE},
                                               {"stress", VMR_SHEAR_STRESS},
                                               {"oscillatory", VMR_SHEAR_OSCILLATORY},
                                               {"oscillatory_stress", VMR_SHEAR_OSC_STRESS},
                                               {NULL, 0}};
static const vmr_param_choice active_models[] = {
    {"none", VMR_ACTIVE_NONE}, {"abp", VMR_ACTIVE_ABP}, {"aoup", VMR_ACTIVE_AOUP}, {NULL, 0}};
static const vmr_param_choice active_distributions[] = {
    {"cells", VMR_ACTIVE_CELLS}, {"length", VMR_ACTIVE_LENGTH}, {NULL, 0}};
static const vmr_param_choice active_stresses[] = {
    {"passive", VMR_ACTIVE_STRESS_PASSIVE}, {"swim", VMR_ACTIVE_STRESS_SWIM}, {NULL, 0}};
static const vmr_param_choice initial_states[] = {
    {"voronoi", VMR_INITIAL_VORONOI}, {"hexagonal", VMR_INITIAL_HEXAGONAL}, {NULL, 0}};
static const vmr_param_choice conventions[] = {
    {"paper", VMR_STRESS_PAPER}, {"virial", VMR_STRESS_VIRIAL}, {NULL, 0}};

#define OFF(f) offsetof(vmr_params, f)
#define NUM(sec, key, type, f, def, lo, hi, flags, unit, doc, rec)                                              \
    {sec, key, type, OFF(f), def, NULL, lo, hi, flags, unit, doc, NULL, 0, 0, 0, 0, NULL, rec, NULL, 0}
#define INF HUGE_VAL

/* The order is that of the configuration sections and of the state file's
 * records (src/state.c writes the scalar records in this order, then the
 * arrays, then the names). */
static const vmr_param table[] = {
    NUM("tissue", "N", VMR_PARAM_INT, N, 100, 4, 5e7, 0, "cells", "number of cells", "N"),
    NUM("tissue", "p0", VMR_PARAM_DOUBLE, p0, 3.9, 1e-6, 100, 0, "-", "target shape index P0 / sqrt(A0)", "p0"),
    NUM("tissue", "KA", VMR_PARAM_DOUBLE, KA, 1.0, 0, 1e6, 0, "energy / length^4",
        "area modulus (H = KA (A - A0)^2 + KP (P - P0)^2)", "KA"),
    NUM("tissue", "KP", VMR_PARAM_DOUBLE, KP, 1.0, 0, 1e6, 0, "energy / length^2", "perimeter modulus", "KP"),
    {"tissue", "A0", VMR_PARAM_LIST, OFF(A0), 0, "0.8, 1.2", 1e-9, 1e9, 0, "length^2",
     "preferred areas of the species, equal shares (comma list). Species are assigned in equal shares at random "
     "positions; the mean of A0 is the unit of area.",
     NULL, OFF(n_species), 1, VMR_MAX_SPECIES, 0, NULL, "A0_species", "n_species", VMR_MAX_SPECIES},
    {"tissue", "line_tension", VMR_PARAM_DOUBLE, OFF(force_param[0]), 0, NULL, -1e6, 1e6, VMR_PARAM_REC_OPTIONAL,
     "energy / length",
     "uniform tension Lambda of every edge, H += Lambda sum_e l_e (force term line_tension, active when nonzero)",
     NULL, 0, 0, 0, 0, NULL, "force_param", NULL, VMR_MAX_FORCE_PARAMS},
    /* slot 1 of force_param: saved with the record force_param of the line above */
    {"tissue", "perimeter_contractility", VMR_PARAM_DOUBLE, OFF(force_param[1]), 0, NULL, 0, 1e6, 0,
     "energy / length^2",
     "perimeter contractility Gamma, H += Gamma/2 sum_c P_c^2 (force term perimeter_contractility, active when "
     "nonzero; docs/physics.md)",
     NULL, 0, 0, 0, 0, NULL, NULL, NULL, 0},
    {"tissue", "forces", VMR_PARAM_NAMES, OFF(forces), 0, "", 0, 0, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
     "-",
     "the active force terms by name, comma-separated, summed in this order (e.g. area_perimeter,line_tension); "
     "empty: the terms that their parameters switch on (area_perimeter, line_tension when "
     "tissue.line_tension is nonzero, perimeter_contractility when tissue.perimeter_contractility is, active "
     "when active.model is not none; a chosen list must name active for an active model). A name the library "
     "does not have is refused, naming the known ones.",
     NULL, 0, 0, VMR_MAX_FORCE_TERMS, VMR_PARAMS_NAMES_SIZE, check_forces, "forces", NULL, 0},
    NUM("tissue", "seed", VMR_PARAM_UINT64, seed, 1, 0, 0, 0, "-",
        "seed of the tessellation and of the noise. Read by strtoull: decimal, hexadecimal with `0x`, octal with "
        "a leading 0.",
        "seed"),
    /* the initial tissue: records written only when not the default (REC_SPARSE), so that the state
     * file of a Voronoi tissue keeps its bytes */
    {"tissue", "initial", VMR_PARAM_CHOICE, OFF(initial), VMR_INITIAL_VORONOI, NULL, 0, 0,
     VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "-",
     "the initial tissue: voronoi (periodic Voronoi tessellation of N random points, disordered) or hexagonal "
     "(a regular hexagonal lattice of N = nx x ny cells of area mean(A0), ny even, in a box nx a by ny a sqrt(3)/2; "
     "the preparation skips its hot run; docs/protocols.md \"Hexagonal reference\")",
     initial_states, 0, 0, 0, 0, NULL, "initial", NULL, 0},
    NUM("tissue", "hex_nx", VMR_PARAM_INT, hex_nx, 0, 0, 5e7, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "cells",
        "cells per row of the hexagonal lattice (tissue.initial = hexagonal); N / hex_nx rows, an even number. 0: "
        "the factorisation N = nx ny with ny even whose box is closest to square (N = 100: 10 x 10)",
        "hex_nx"),
    NUM("dynamics", "T", VMR_PARAM_DOUBLE, T, 2e-4, 0, 1e3, 0, "energy", "temperature: <f f> = 2 xi T delta", "T"),
    NUM("dynamics", "dt", VMR_PARAM_DOUBLE, dt, 0.01, 1e-12, 10, 0, "time", "time step", "dt"),
    NUM("dynamics", "xi", VMR_PARAM_DOUBLE, xi, 1.0, 1e-12, 1e12, 0, "energy time / length^2",
        "friction coefficient", "xi"),
    {"dynamics", "integrator", VMR_PARAM_NAMES, OFF(integrator), 0, "euler_maruyama", 0, 0, VMR_PARAM_REC_OPTIONAL,
     "-",
     "the integrator by name: euler_maruyama (overdamped Euler-Maruyama with affine shear flow). A name the "
     "library does not have is refused, naming the known ones.",
     NULL, 0, 0, 1, VMR_PARAMS_NAME_SIZE, check_integrator, "integrator", NULL, 0},
    /* the thermal noise's generator: absent in a state file (one from before the key) means 1 */
    NUM("dynamics", "noise", VMR_PARAM_INT, noise, 2, 1, 2, VMR_PARAM_REC_LEGACY_LO, "-",
        "version of the thermal noise's generator (docs/physics.md \"Thermal noise\"): 1 the double-precision "
        "Box-Muller of one Philox call per vertex (runs before this key), 2 one Philox call per two vertices and a "
        "binary32 Box-Muller (about 2x cheaper; Gaussian up to |g| <= 6.66). A state or checkpoint keeps the "
        "version it was run with (one from before this key: 1)",
        "noise"),
    /* memory order of the mesh: absent in a state file (one from before the key) and not written at the
     * default, so such files keep their bytes */
    NUM("dynamics", "renumber_every", VMR_PARAM_LONG, renumber_every, 0, 0, 1e15,
        VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "steps",
        "renumber the vertices and edges in the order the cells reach them before every step whose number is a "
        "multiple of this (0: never), which keeps the data of neighbours close in memory after many T1s "
        "(docs/performance.md). The physics is unchanged, but a vertex's noise is keyed by its number, so a run "
        "with renumbering is another realisation than one without; resumes and thread counts still give the same "
        "bits. Vertex and edge numbers then change at each renumbering: outputs that list vertices (trajectory "
        "frames, VTP snapshots) are consistent within each frame, not across renumberings",
        "renumber_every"),
    NUM("t1", "threshold", VMR_PARAM_DOUBLE, t1_threshold, 0.04, 0, INF, 0, "length",
        "edges shorter than this undergo a T1. 0 disables T1s. Must be below 0.3 sqrt(min A0) (typical edges are "
        "0.62 sqrt(A0)).",
        "t1_threshold"),
    NUM("t1", "new_length", VMR_PARAM_DOUBLE, t1_new_length, 1.5, 1, 20, VMR_PARAM_LO_OPEN | VMR_PARAM_HI_OPEN,
        "thresholds (t1.threshold)", "length of the new edge after a T1, in thresholds", "t1_new_length"),
    {"shear", "mode", VMR_PARAM_CHOICE, OFF(shear_mode), VMR_SHEAR_RATE, NULL, 0, 0, 0, "-",
     "rate (constant gdot), stress (feedback on gdot), oscillatory (strain gamma0 sin(omega t), t = step dt) or "
     "oscillatory_stress (the feedback towards sigma0 sin(omega t)). See docs/physics.md and docs/protocols.md.",
     shear_modes, 0, 0, 0, 0, NULL,
     "shear_mode", NULL, 0},
    NUM("shear", "rate", VMR_PARAM_DOUBLE, rate, 1e-3, -1e6, 1e6, 0, "1 / time",
        "shear rate gdot (initial rate under stress control)", "rate"),
    NUM("shear", "stress", VMR_PARAM_DOUBLE, stress, 0.01, -1e6, 1e6, 0, "energy / length^2",
        "target shear stress sigma0 (stress control)", "stress"),
    NUM("shear", "B", VMR_PARAM_DOUBLE, B, 1.0, 0, 1e9, 0, "1 / (stress time^2)",
        "feedback gain: d gdot/dt = B (sigma0 - sigma)", "B"),
    NUM("shear", "amplitude", VMR_PARAM_DOUBLE, osc_amplitude, 0.01, 0, 1e6,
        VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "- (strain) or energy / length^2 (stress)",
        "oscillation amplitude: strain gamma0 (shear.mode = oscillatory) or stress sigma0 (oscillatory_stress)",
        "osc_amplitude"),
    NUM("shear", "frequency", VMR_PARAM_DOUBLE, osc_frequency, 0.01, 0, 1e6,
        VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "rad / time",
        "angular frequency omega of the oscillation (shear.mode = oscillatory or oscillatory_stress); the phase "
        "is omega step dt from the clock's step count",
        "osc_frequency"),
    {"stress", "convention", VMR_PARAM_CHOICE, OFF(stress_convention), VMR_STRESS_PAPER, NULL, 0, 0, 0, "-",
     "paper (own-cell tension, half the virial shear) or virial. See docs/physics.md.", conventions, 0, 0, 0, 0,
     NULL, "stress_conv", NULL, 0},
    /* active tissues: records written only when not the default (REC_SPARSE), so that the
     * state file of a passive run keeps its bytes */
    {"active", "model", VMR_PARAM_CHOICE, OFF(active_model), VMR_ACTIVE_NONE, NULL, 0, 0,
     VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "-",
     "none, abp (self-propelled cells: a polarity angle per cell in rotational diffusion, force term active) or "
     "aoup (a persistent active force per vertex, an Ornstein-Uhlenbeck process). dynamics.T stays on top. See "
     "docs/physics.md \"Active tissues\".",
     active_models, 0, 0, 0, 0, NULL, "active_model", NULL, 0},
    NUM("active", "v0", VMR_PARAM_DOUBLE, active_v0, 0, 0, 1e3, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
        "length / time", "self-propulsion speed v0 of a cell (abp): the force xi v0 n_c reaches the vertices as "
        "active.distribution says", "active_v0"),
    NUM("active", "Dr", VMR_PARAM_DOUBLE, active_Dr, 0, 0, 1e6, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
        "1 / time", "rotational diffusion constant of the polarity (abp): d theta = sqrt(2 Dr) dW", "active_Dr"),
    {"active", "distribution", VMR_PARAM_CHOICE, OFF(active_distribution), VMR_ACTIVE_CELLS, NULL, 0, 0,
     VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "-",
     "how the cells' self-propulsion reaches a vertex (abp): cells, v_i = (v0/3) sum of the polarities of its "
     "three cells (cellGPU); length, the edge-length weights w_ci = l_ci / (12 L_Ti) of Hertaeg et al. (their "
     "Eq. 5 as read from their text, not checked against their code)",
     active_distributions, 0, 0, 0, 0, NULL, "active_dist", NULL, 0},
    NUM("active", "T", VMR_PARAM_DOUBLE, active_T, 0, 0, 1e3, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
        "energy", "active temperature T_a (aoup): tau_p d eta = -eta dt + sqrt(2 xi T_a) dW per component, "
        "<eta eta> = xi T_a / tau_p", "active_T"),
    NUM("active", "tau", VMR_PARAM_DOUBLE, active_tau, 0, 0, 1e9, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
        "time", "persistence time tau_p of the active force (aoup); 0: white noise, exactly the thermal noise of "
        "temperature T_a (it is added to dynamics.T)", "active_tau"),
    NUM("active", "align", VMR_PARAM_DOUBLE, active_align, 0, -1e3, 1e3, VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE,
        "-", "co-rotation of the polarities with the imposed flow (abp): d theta_c += -align (gdot/2) dt, -gdot/2 "
        "being the rotation rate of simple shear; 1: the polarity turns with the mean flow, 0 (default): off. The "
        "imposed (affine) flow's rotation, not each cell's own non-affine rotation.", "active_align"),
    {"active", "stress", VMR_PARAM_CHOICE, OFF(active_stress), VMR_ACTIVE_STRESS_PASSIVE, NULL, 0, 0,
     VMR_PARAM_REC_OPTIONAL | VMR_PARAM_REC_SPARSE, "-",
     "whether the active forces enter the tissue stress (the outputs and the stress feedback): passive "
     "(default), the stress of the force terms only; swim, plus the swim stress -(1/A) sum_i l_i (x) f_i of the "
     "active forces f_i, l_i the displacement each caused as for a free vertex (abp: f_i/(xi Dr), needs Dr > 0; "
     "aoup: tau_p eta_i/xi). See docs/physics.md \"Stress of an active tissue\".",
     active_stresses, 0, 0, 0, 0, NULL, "active_stress", NULL, 0},
};
#define NTABLE ((int)(sizeof table / sizeof table[0]))

const vmr_param *vmr_params_table(int *count)
{
    if (count)
        *count = NTABLE;
    return table;
}

const vmr_param *vmr_params_find(const char *name) { return vmr_param_table_find(table, NTABLE, name); }

int vmr_params_set(vmr_params *p, const char *name, const char *text)
{
    vmr_clear_error();
    const vmr_param *d = vmr_params_find(name);
    if (!d)
        return vmr_fail(VMR_ERR_INVALID, "unknown parameter '%s'", name ? name : "");
    return vmr_param_set_text(d, p, text);
}

int vmr_params_get(const vmr_params *p, const char *name, char *buf, size_t n)
{
    const vmr_param *d = vmr_params_find(name);
    if (!d) {
        vmr_fail(VMR_ERR_INVALID, "unknown parameter '%s'", name ? name : "");
        return -1;
    }
    return vmr_param_get_text(d, p, buf, n);
}

void vmr_params_visit(const vmr_params *p, void (*fn)(const vmr_param *d, const vmr_param_value *v, void *user),
                      void *user)
{
    for (int i = 0; i < NTABLE; i++) {
        vmr_param_value v;
        vmr_param_value_of(table + i, p, &v);
        fn(table + i, &v, user);
    }
}
