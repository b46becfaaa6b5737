/* Steady-state points: run, average, store and tabulate. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/point.h"
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "protocol.h"

void vmr_point_opts_default(vmr_point_opts *o)
{
    memset(o, 0, sizeof *o);
    o->control = VMR_SHEAR_RATE;
    o->stop_confidence = 2.0;
    vmr_segment_opts_default(&o->segment);
    vmr_steady_opts_default(&o->steady);
}

void vmr_point_params(vmr_params *p, enum vmr_shear_mode control, double value)
{
    p->shear_mode = control == VMR_SHEAR_STRESS ? VMR_SHEAR_STRESS : VMR_SHEAR_RATE;
    if (control == VMR_SHEAR_STRESS)
        p->stress = value;
    else
        p->rate = value;
}

int vmr_point_check(const vmr_params *base, enum vmr_shear_mode control, double value)
{
    vmr_params p = *base;
    vmr_point_params(&p, control, value);
    int st = vmr_params_check(&p);
    if (st) {
        char d[900];
        snprintf(d, sizeof d, "%s", vmr_error_detail());
        return vmr_fail(st, "the point at %s = %g is refused: %s",
                        control == VMR_SHEAR_STRESS ? "shear.stress" : "shear.rate", value, d);
    }
    return VMR_OK;
}

const char *vmr_point_direction_name(enum vmr_point_direction d)
{
    return d == VMR_POINT_UP ? "up" : d == VMR_POINT_DOWN ? "down" : "";
}

/* The early-stop criterion, from the series alone (so a resumed point stops
 * at the same row): the measured response steady with a plateaued blocking
 * error, the upper confidence bound of its error over all blocking levels
 * (vmr_steady_bound) no longer rising and within the target, and the strain
 * past min_strain (docs/steady.md "Stopping on precision"). */
static int precise_enough(const vmr_segment_result *sr, void *user)
{
    const vmr_point_opts *o = user;
    if (sr->n < 2 || fabs(sr->strain[sr->n - 1]) < o->min_strain)
        return 0;
    const double *x = o->control == VMR_SHEAR_STRESS ? sr->gdot : sr->sigma;
    vmr_steady_result q;
    double bound;
    int rising;
    if (vmr_steady_bound(sr->strain, x, sr->n, &o->steady, o->stop_confidence, &q, &bound, &rising) != VMR_OK) {
        vmr_clear_error();
        return 0;
    }
    if (o->control == VMR_SHEAR_STRESS) {
        /* the imposed stress must be held, steadily, too */
        vmr_steady_result qs;
        if (vmr_steady_estimate(sr->strain, sr->sigma, sr->n, &o->steady, &qs) != VMR_OK) {
            vmr_clear_error();
            return 0;
        }
        if (!qs.steady)
            return 0;
    }
    return q.steady && q.plateau && !rising && isfinite(bound) && q.mean != 0 &&
           bound <= o->target_rel_err * fabs(q.mean);
}

int vmr_point_run(vmr_sim **s, const char *dir, const vmr_point_opts *o, int resume, vmr_point_result *r)
{
    memset(r, 0, sizeof *r);
    if (!s || !dir || !o)
        return vmr_fail(VMR_ERR_INVALID, "vmr_point_run: NULL argument");
    int control = o->control == VMR_SHEAR_STRESS;
    if (vmr_mkdirs(dir) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot create %s: %s", dir, strerror(errno));
    if (!resume) {
        vmr_params p = *vmr_sim_params(*s);
        vmr_point_params(&p, o->control, o->value);
        int st = vmr_sim_set_params(*s, &p);
        if (st)
            return vmr_fail_prefix(st, "point parameters");
    }
    vmr_segment_result sr;
    vmr_segment_opts so_seg = o->segment;
    if (o->target_rel_err > 0) {
        if (!(o->target_rel_err < 1) || !(o->min_strain >= 0) ||
            !(isfinite(o->stop_confidence) && o->stop_confidence >= 0))
            return vmr_fail(VMR_ERR_INVALID, "vmr_point_run: target_rel_err = %g must be in (0, 1), min_strain = %g "
                            ">= 0, stop_confidence = %g finite and >= 0", o->target_rel_err, o->min_strain,
                            o->stop_confidence);
        so_seg.done = precise_enough;
        so_seg.done_user = (void *)o;
    }
    int rc = vmr_segment_run(s, dir, &so_seg, resume, NULL, &sr);
    if (rc == VMR_OK && o->after_segment && o->after_segment(*s, o->after_user) != 0)
        rc = vmr_fail(VMR_ERR_IO, "the observers of the point in %s failed", dir);
    if (rc != VMR_OK) {
        r->refused = sr.refused;
        vmr_segment_result_free(&sr);
        return rc;
    }
    const vmr_params *p = vmr_sim_params(*s);
    r->control = control ? VMR_SHEAR_STRESS : VMR_SHEAR_RATE;
    r->target = control ? p->stress : p->rate;
    r->p0 = p->p0;
    r->T = p->T;
    r->seed = p->seed;
    r->steps = vmr_sim_step_count(*s) - sr.step0;
    r->checks = sr.checks;
    r->bowtie_checks = sr.bowtie_checks;
    int ps = vmr_sim_prep_status(*s);
    r->prep_converged = ps == VMR_PREP_CONVERGED ? 1 : ps == VMR_PREP_UNCONVERGED ? 0 : -1;
    r->strain = vmr_sim_strain(*s) - sr.strain0;
    int arrested = 0;
    double dt = vmr_sim_time(*s) - sr.time0;
    r->t1_refused = vmr_sim_t1_refused(*s) - sr.t1r_0;
    r->stopped_on_precision = sr.done_early;
    r->t1_rate = dt > 0 ? (double)(vmr_sim_t1_count(*s) - sr.t1_0) / (vmr_sim_ncells(*s) * dt) : 0.0;
    vmr_steady_result rs, rg, rp, rq;
    vmr_steady_opts so = o->steady;
    int st = vmr_steady_estimate(sr.strain, sr.sigma, sr.n, &so, &rs);
    /* a point stopped on precision reports the bound its stop was judged on
     * (the plain blocking error at the first row where it looked small enough
     * is biased low: docs/steady.md "Stopping on precision") */
    double stop_bound = NAN;
    if (!st && sr.done_early) {
        vmr_steady_result qb;
        int rising;
        st = vmr_steady_bound(sr.strain, control ? sr.gdot : sr.sigma, sr.n, &so, o->stop_confidence, &qb,
                              &stop_bound, &rising);
    }
    if (!st && control && rs.n_used == 0 && sr.n > 0) {
        /* under stress control an arrested tissue (below its yield stress) may never
         * reach the transient strain: then the second half in time is averaged and the
         * point is kept, flagged unsteady (too short), rather than lost (docs/steady.md) */
        so.transient_strain = 0.0;
        so.min_drop_fraction = so.min_drop_fraction > 0.5 ? so.min_drop_fraction : 0.5;
        vmr_log(VMR_LOG_WARN, "%s: the strain %g never reached the transient strain %g (an arrested "
                "tissue?): the second half in time is averaged, the point is flagged unsteady", dir, r->strain,
                o->steady.transient_strain);
        st = vmr_steady_estimate(sr.strain, sr.sigma, sr.n, &so, &rs);
        arrested = 1;
    }
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.gdot, sr.n, &so, &rg);
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.fperim, sr.n, &so, &rp);
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.fstress, sr.n, &so, &rq);
    if (!st) {
        r->fsolid_p = rp.mean;
        r->fsolid_p_err = rp.err;
        r->fsolid_s = rq.mean;
        r->fsolid_s_err = rq.err;
    }
    vmr_segment_result_free(&sr);
    if (st)
        return vmr_fail_prefix(st, "steady-state estimate");
    /* the rows are finite (segment.c), so a non-finite average is a blow-up
     * of its own: it must not reach result.json or sweep.csv */
    if (rs.n_used == 0)
        return vmr_fail(VMR_ERR_INVALID, "nothing to average in %s: the point's strain %g never reached the "
                        "transient strain %g; run the point longer or cut less", dir, r->strain,
                        o->steady.transient_strain);
    if (!isfinite(rs.mean) || (control && !isfinite(rg.mean)) || !isfinite(rp.mean) || !isfinite(rq.mean))
        return vmr_fail(VMR_ERR_BLOWUP, "numerical blow-up: non-finite steady average (sigma_xy %g, shear rate %g, "
                        "solid fractions %g, %g) in %s", rs.mean, control ? rg.mean : p->rate, rp.mean, rq.mean,
                        dir);
    r->sigma = rs.mean;
    r->sigma_err = rs.err;
    r->n_blocks = rs.n_blocks;
    r->drift = rs.drift;
    r->steady = rs.steady;
    r->reason = rs.reason;
    r->plateau = rs.plateau;
    if (control) {
        r->gdot = rg.mean;
        r->gdot_err = rg.err;
        r->steady = rs.steady && rg.steady;
        if (!rg.steady && rs.steady)
            r->reason = rg.reason;
        r->plateau = rs.plateau && rg.plateau;
        if (rg.n_blocks < r->n_blocks)
            r->n_blocks = rg.n_blocks;
        if (isfinite(rg.drift) && (!isfinite(r->drift) || fabs(rg.drift) > fabs(r->drift)))
            r->drift = rg.drift;
    } else {
        r->gdot = p->rate;
        r->gdot_err = 0.0;
    }
    if (arrested) {
        r->steady = 0;
        r->reason = VMR_STEADY_TOO_SHORT;
    }
    if (r->stopped_on_precision && isfinite(stop_bound)) {
        if (control)
            r->gdot_err = stop_bound;
        else
            r->sigma_err = stop_bound;
    }
    {
        double v = control ? r->gdot : r->sigma, e = control ? r->gdot_err : r->sigma_err;
        r->response_rel_err = isfinite(e) && v != 0 ? fabs(e / v) : NAN;
    }
    r->eta = r->sigma / r->gdot;
    double rel2 = 0;
    if (r->sigma != 0)
        rel2 += (r->sigma_err / r->sigma) * (r->sigma_err / r->sigma);
    if (r->gdot != 0)
        rel2 += (r->gdot_err / r->gdot) * (r->gdot_err / r->gdot);
    r->eta_err = fabs(r->eta) * sqrt(rel2);
    return VMR_OK;
}

/* The numeric fields of result.json, described once for writing and reading. */
typedef enum { F_DBL, F_LONG, F_INT, F_BOOL } ftype;
static const struct {
    const char *name;
    ftype type;
    size_t off;
} fields[] = {
    {"target", F_DBL, offsetof(vmr_point_result, target)},
    {"sigma", F_DBL, offsetof(vmr_point_result, sigma)},
    {"sigma_err", F_DBL, offsetof(vmr_point_result, sigma_err)},
    {"gdot", F_DBL, offsetof(vmr_point_result, gdot)},
    {"gdot_err", F_DBL, offsetof(vmr_point_result, gdot_err)},
    {"eta", F_DBL, offsetof(vmr_point_result, eta)},
    {"eta_err", F_DBL, offsetof(vmr_point_result, eta_err)},
    {"strain", F_DBL, offsetof(vmr_point_result, strain)},
    {"steps", F_LONG, offsetof(vmr_point_result, steps)},
    {"steady", F_BOOL, offsetof(vmr_point_result, steady)},
    {"reason_code", F_INT, offsetof(vmr_point_result, reason)},
    {"n_blocks", F_INT, offsetof(vmr_point_result, n_blocks)},
    {"plateau", F_BOOL, offsetof(vmr_point_result, plateau)},
    {"drift", F_DBL, offsetof(vmr_point_result, drift)},
    {"t1_rate", F_DBL, offsetof(vmr_point_result, t1_rate)},
    {"frac_solid_perimeter", F_DBL, offsetof(vmr_point_result, fsolid_p)},
    {"frac_solid_perimeter_err", F_DBL, offsetof(vmr_point_result, fsolid_p_err)},
    {"frac_solid_stress", F_DBL, offsetof(vmr_point_result, fsolid_s)},
    {"frac_solid_stress_err", F_DBL, offsetof(vmr_point_result, fsolid_s_err)},
    {"p0", F_DBL, offsetof(vmr_point_result, p0)},
    {"T", F_DBL, offsetof(vmr_point_result, T)},
};
#define NFIELDS (sizeof fields / sizeof fields[0])

int vmr_point_write(const char *path, const vmr_point_result *r)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    cJSON_AddStringToObject(o, "control", r->control == VMR_SHEAR_STRESS ? "stress" : "rate");
    cJSON_AddStringToObject(o, "direction", vmr_point_direction_name(r->direction));
    cJSON_AddStringToObject(o, "reason", vmr_steady_reason(r->reason));
    for (size_t i = 0; i < NFIELDS; i++) {
        const char *p = (const char *)r + fields[i].off;
        double v = fields[i].type == F_DBL    ? *(const double *)p
                   : fields[i].type == F_LONG ? (double)*(const long *)p
                                              : (double)*(const int *)p;
        if (fields[i].type == F_BOOL)
            cJSON_AddBoolToObject(o, fields[i].name, *(const int *)p);
        else if (isfinite(v))
            cJSON_AddNumberToObject(o, fields[i].name, v);
        else
            cJSON_AddNullToObject(o, fields[i].name);
    }
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)r->seed);
    cJSON_AddStringToObject(o, "seed", seed);
    cJSON_AddNumberToObject(o, "checks", (double)r->checks);
    cJSON_AddNumberToObject(o, "checks_with_self_intersecting_cells", (double)r->bowtie_checks);
    if (r->t1_refused >= 0)
        cJSON_AddNumberToObject(o, "t1_refused", (double)r->t1_refused);
    else
        cJSON_AddNullToObject(o, "t1_refused");
    if (r->prep_converged >= 0)
        cJSON_AddBoolToObject(o, "prepared_converged", r->prep_converged);
    else
        cJSON_AddNullToObject(o, "prepared_converged");
    cJSON_AddBoolToObject(o, "stopped_on_precision", r->stopped_on_precision);
    if (isfinite(r->response_rel_err))
        cJSON_AddNumberToObject(o, "response_rel_err", r->response_rel_err);
    else
        cJSON_AddNullToObject(o, "response_rel_err");
    int st = vmr_json_write(path, o);
    cJSON_Delete(o);
    return st;
}

int vmr_point_read(const char *path, vmr_point_result *r)
{
    cJSON *o;
    int st = vmr_json_read(path, &o);
    if (st)
        return st;
    memset(r, 0, sizeof *r);
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(o, "control");
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(o, "direction");
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(o, "seed");
    int ok = cJSON_IsString(c) && cJSON_IsString(d) && cJSON_IsString(sd);
    if (ok) {
        r->control = strcmp(c->valuestring, "stress") == 0 ? VMR_SHEAR_STRESS : VMR_SHEAR_RATE;
        r->direction = strcmp(d->valuestring, "up") == 0     ? VMR_POINT_UP
                       : strcmp(d->valuestring, "down") == 0 ? VMR_POINT_DOWN
                                                             : VMR_POINT_NONE;
        r->seed = strtoull(sd->valuestring, NULL, 10);
    }
    for (size_t i = 0; ok && i < NFIELDS; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, fields[i].name);
        char *p = (char *)r + fields[i].off;
        if (fields[i].type == F_BOOL) {
            ok = cJSON_IsBool(v);
            *(int *)p = cJSON_IsTrue(v);
            continue;
        }
        double x = cJSON_IsNumber(v) ? v->valuedouble : NAN;
        ok = cJSON_IsNumber(v) || cJSON_IsNull(v);
        if (fields[i].type == F_DBL)
            *(double *)p = x;
        else if (fields[i].type == F_LONG)
            *(long *)p = (long)x;
        else
            *(int *)p = (int)x;
    }
    /* optional: result.json files of earlier versions lack them */
    const cJSON *ck = cJSON_GetObjectItemCaseSensitive(o, "checks");
    const cJSON *bt = cJSON_GetObjectItemCaseSensitive(o, "checks_with_self_intersecting_cells");
    r->checks = cJSON_IsNumber(ck) ? (long)ck->valuedouble : -1;
    r->bowtie_checks = cJSON_IsNumber(bt) ? (long)bt->valuedouble : -1;
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(o, "t1_refused");
    r->t1_refused = cJSON_IsNumber(tr) ? (long)tr->valuedouble : -1;
    const cJSON *pc = cJSON_GetObjectItemCaseSensitive(o, "prepared_converged");
    r->prep_converged = cJSON_IsBool(pc) ? cJSON_IsTrue(pc) : -1;
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(o, "stopped_on_precision");
    r->stopped_on_precision = cJSON_IsTrue(sp);
    const cJSON *re = cJSON_GetObjectItemCaseSensitive(o, "response_rel_err");
    r->response_rel_err = cJSON_IsNumber(re) ? re->valuedouble : NAN;
    cJSON_Delete(o);
    return ok ? VMR_OK : vmr_fail(VMR_ERR_FORMAT, "%s: not a point result (a key is missing or mistyped)", path);
}

int vmr_point_precise(const vmr_point_result *r)
{
    /* the measured response: the rate under stress control, else the stress */
    int sc = r->control == VMR_SHEAR_STRESS;
    double v = sc ? r->gdot : r->sigma, e = sc ? r->gdot_err : r->sigma_err;
    return isfinite(v) && isfinite(e) && v != 0 && fabs(e) <= VMR_POINT_PRECISE_REL * fabs(v);
}

int vmr_points_csv(const char *path, const vmr_point_result *r, int n)
{
    return vmr_points_csv_column(path, r, n, NULL, NULL);
}

int vmr_points_csv_column(const char *path, const vmr_point_result *r, int n, const char *name, const double *value)
{
    return vmr_points_csv_points(path, r, NULL, n, name, value);
}

int vmr_points_csv_points(const char *path, const vmr_point_result *r, const int *point, int n, const char *name,
                          const double *value)
{
    if (name && !value)
        return vmr_fail(VMR_ERR_INVALID, "vmr_points_csv_column: a column name without values");
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    fprintf(f, "point,control,direction,target,p0,T,seed,sigma,sigma_err,gdot,gdot_err,eta,eta_err,strain,"
               "steps,steady,reason,n_blocks,plateau,drift,t1_rate,frac_solid_perimeter,frac_solid_perimeter_err,"
               "frac_solid_stress,frac_solid_stress_err,precise,prepared_converged,t1_refused,stop,response_rel_err");
    if (name)
        fprintf(f, ",%s", name);
    fputc('\n', f);
    for (int i = 0; i < n; i++) {
        const vmr_point_result *x = r + i;
        const char *dn = vmr_point_direction_name(x->direction);
        fprintf(f, "%d,%s,%s,%.10g,%.10g,%.10g,%llu,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%ld,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.3g,%.6g,%.3g,%d,%d,%ld",
                point ? point[i] : i, x->control == VMR_SHEAR_STRESS ? "stress" : "rate", dn[0] ? dn : "-", x->target, x->p0, x->T,
                (unsigned long long)x->seed, x->sigma, x->sigma_err, x->gdot, x->gdot_err, x->eta, x->eta_err,
                x->strain, x->steps, x->steady, x->steady ? "ok" : (x->reason == 2 ? "drift" : "too_short"),
                x->n_blocks, x->plateau, x->drift, x->t1_rate, x->fsolid_p, x->fsolid_p_err, x->fsolid_s,
                x->fsolid_s_err, vmr_point_precise(x), x->prep_converged, x->t1_refused);
        fprintf(f, ",%s,%.4g", x->stopped_on_precision ? "precision" : "length", x->response_rel_err);
        if (name)
            fprintf(f, ",%.10g", value[i]);
        fputc('\n', f);
    }
    if (fclose(f) != 0) {
        free(buf);
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    }
    int st = vmr_write_file_atomic(path, buf, len);
    free(buf);
    return st;
}
