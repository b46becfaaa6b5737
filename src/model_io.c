/* Files of the model: parameter files (INI) and CSV results. Every file is
 * written atomically. (The CSV reader is src/table.c.) */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/model.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

/* Every file goes through vmr_write_file_atomic (src/io.c): a crash leaves
 * either the old file or the new one, never a torn mix. */
int vmr_model_write_file(const char *path, const char *data, size_t len)
{
    if (len > 0 && !data)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_write_file: NULL data");
    if (!path || !*path)
        return vmr_fail(VMR_ERR_INVALID, "empty output path");
    return vmr_write_file_atomic(path, data, len);
}

/* Growing text buffer; after an allocation failure every append is a no-op
 * and the failure is reported once at the end. */
typedef struct sbuf {
    char *s;
    size_t len, cap;
    int oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) VMR_PRINTF(2, 3);

static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int need = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (need < 0) {
            b->oom = 1;
            return;
        }
        if (b->s && b->len + (size_t)need < b->cap) {
            b->len += (size_t)need;
            return;
        }
        size_t ncap = b->cap ? b->cap : 4096;
        while (ncap <= b->len + (size_t)need)
            ncap *= 2;
        char *ns = realloc(b->s, ncap);
        if (!ns) {
            b->oom = 1;
            return;
        }
        b->s = ns;
        b->cap = ncap;
    }
}

/* One CSV field: a comma unless it starts a line, then the number as %.12g,
 * with one spelling for NaN and the infinities. */
static void sb_field(sbuf *b, double v)
{
    if (b->len > 0 && b->s[b->len - 1] != '\n')
        sb_printf(b, ",");
    if (isnan(v))
        sb_printf(b, "nan");
    else if (isinf(v))
        sb_printf(b, v > 0 ? "inf" : "-inf");
    else
        sb_printf(b, "%.12g", v);
}

static void sb_fields(sbuf *b, const double *v, size_t n)
{
    for (size_t k = 0; k < n; k++)
        sb_field(b, v[k]);
}

static int sb_commit(sbuf *b, const char *path)
{
    int rc;
    if (b->oom)
        rc = vmr_fail(VMR_ERR_NOMEM, "%s: out of memory while formatting", path);
    else
        rc = vmr_model_write_file(path, b->s ? b->s : "", b->len);
    free(b->s);
    b->s = NULL;
    return rc;
}

/* ------------------------------------------------------------------ */
/* Parameter files                                                     */
/* ------------------------------------------------------------------ */

int vmr_model_params_write_ex(const vmr_model_params *p, const vmr_model_params *err,
                              const char *extra, const char *path)
{
    int rc = vmr_model_params_check(p);
    if (rc)
        return rc;
    sbuf b = {0};
    sb_printf(&b, "# vmrheo constitutive-model parameters (docs/model.md)\n[model]\n");
    char val[64];
    for (size_t i = 0; vmr_model_param_key(i); i++) {
        const char *k = vmr_model_param_key(i);
        vmr_model_params_get(p, k, val, sizeof val);
        sb_printf(&b, "%s = %s\n", k, val);
    }
    if (err || (extra && *extra)) {
        sb_printf(&b, "\n[fit]\n");
        if (err) {
            for (size_t i = 0; vmr_model_param_key(i); i++) {
                const char *k = vmr_model_param_key(i);
                if (strcmp(k, "f_form") == 0)
                    continue;
                vmr_model_params_get(err, k, val, sizeof val);
                if (strcmp(val, "none") != 0)
                    sb_printf(&b, "%s_err = %s\n", k, val);
            }
        }
        if (extra && *extra)
            sb_printf(&b, "%s%s", extra, extra[strlen(extra) - 1] == '\n' ? "" : "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_params_write(const vmr_model_params *p, const char *path)
{
    return vmr_model_params_write_ex(p, NULL, NULL, path);
}

/* ------------------------------------------------------------------ */
/* CSV results                                                         */
/* ------------------------------------------------------------------ */

int vmr_model_flowcurve_write_csv(const char *path, double p0, double T,
                                  const vmr_model_point *pts, size_t n)
{
    if (n > 0 && !pts)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_flowcurve_write_csv: NULL points");
    sbuf b = {0};
    sb_printf(&b, "sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T\n");
    for (size_t i = 0; i < n; i++) {
        const vmr_model_point *q = &pts[i];
        double v[7] = {q->sigma, q->gdot, q->eta, q->f, q->dlog, p0, T};
        sb_fields(&b, v, 7);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_ratecurve_write_csv(const char *path, double p0, double T,
                                  const vmr_model_ratecurve *rc)
{
    if (!rc)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_ratecurve_write_csv: NULL curve");
    sbuf b = {0};
    sb_printf(&b, "gdot,sigma_up,sigma_down,n_sol");
    for (size_t k = 0; k < rc->max_sol; k++)
        sb_printf(&b, ",sigma_%zu,stable_%zu", k + 1, k + 1);
    sb_printf(&b, ",p0,T\n");
    for (size_t i = 0; i < rc->n; i++) {
        double v[3] = {rc->gdot[i], rc->sigma_up[i], rc->sigma_down[i]};
        sb_fields(&b, v, 3);
        sb_printf(&b, ",%zu", rc->nsol[i]);
        for (size_t k = 0; k < rc->max_sol; k++) {
            sb_field(&b, rc->sigma[i * rc->max_sol + k]);
            sb_printf(&b, ",%d", k < rc->nsol[i] ? rc->stable[i * rc->max_sol + k] : 0);
        }
        sb_field(&b, p0);
        sb_field(&b, T);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_dst_write_csv(const char *path, const vmr_model_dst *d, size_t n)
{
    if (n > 0 && !d)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_dst_write_csv: NULL data");
    sbuf b = {0};
    sb_printf(&b, "p0,T,dst,sigma_lo,sigma_hi,gdot_lo,gdot_hi,sigma_up_to,sigma_down_to,"
                  "delta_sigma,delta_sigma_down\n");
    for (size_t i = 0; i < n; i++) {
        const vmr_model_dst *q = &d[i];
        sb_field(&b, q->p0);
        sb_field(&b, q->T);
        sb_printf(&b, ",%d", q->dst);
        double v[8] = {q->sigma_lo,    q->sigma_hi,      q->gdot_lo,     q->gdot_hi,
                       q->sigma_up_to, q->sigma_down_to, q->delta_sigma, q->delta_sigma_down};
        sb_fields(&b, v, 8);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}

int vmr_model_phase_write_csv(const char *path, const vmr_model_phase *ph)
{
    if (!ph)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_write_csv: NULL diagram");
    sbuf b = {0};
    sb_printf(&b, "T,p0,G_max,class\n");
    for (size_t i = 0; i < ph->nT; i++) {
        for (size_t j = 0; j < ph->np0; j++) {
            size_t k = i * ph->np0 + j;
            double v[3] = {ph->T[i], ph->p0[j], ph->G_max[k]};
            sb_fields(&b, v, 3);
            sb_printf(&b, ",%s\n", vmr_model_class_name(ph->cls[k]));
        }
    }
    return sb_commit(&b, path);
}

int vmr_model_phase_write_boundaries_csv(const char *path, const vmr_model_phase *ph)
{
    if (!ph)
        return vmr_fail(VMR_ERR_INVALID, "vmr_model_phase_write_boundaries_csv: NULL diagram");
    sbuf b = {0};
    sb_printf(&b, "T,p0_dst_cst,p0_cst_newtonian,Tc\n");
    for (size_t i = 0; i < ph->nT; i++) {
        double v[4] = {ph->T[i], ph->p0_dst[i], ph->p0_cst[i], ph->Tc};
        sb_fields(&b, v, 4);
        sb_printf(&b, "\n");
    }
    return sb_commit(&b, path);
}
