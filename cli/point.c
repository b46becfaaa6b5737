/* Steady-state points: run, average, store, tabulate and plot. */
#define _POSIX_C_SOURCE 200809L
#include "point.h"
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "observers.h"
#include "vmrheo/io.h"
#include "vmrheo/plot.h"
#include "vmrheo/steady.h"

void vmr_cli_point_params(vmr_params *p, int control, double value)
{
    p->shear_mode = control ? VMR_SHEAR_STRESS : VMR_SHEAR_RATE;
    if (control)
        p->stress = value;
    else
        p->rate = value;
}

int vmr_cli_point_check(const vmr_params *base, int control, double value, const char *cmd)
{
    vmr_params p = *base;
    vmr_cli_point_params(&p, control, value);
    int st = vmr_params_check(&p);
    if (st)
        vmr_cli_error("%s: the point at %s = %g is refused: %s; no point was run", cmd,
                      control ? "shear.stress" : "shear.rate", value, vmr_error_detail());
    return st ? VMR_EXIT_USAGE : VMR_EXIT_OK;
}

int vmr_cli_point_run(vmr_sim **s, const char *pdir, const run_opts *o, int control, double value, int resume,
                      const char *label, vmr_point_result *r)
{
    const vmr_cli_config *c = &o->cfg;
    if (vmr_cli_mkdirs(pdir) != 0) {
        vmr_cli_error("cannot create %s: %s", pdir, strerror(errno));
        return VMR_EXIT_FAIL;
    }
    if (!resume) {
        vmr_params p = *vmr_sim_params(*s);
        vmr_cli_point_params(&p, control, value);
        int st = vmr_sim_set_params(*s, &p);
        if (st) {
            vmr_cli_lib_error("point parameters", st);
            return VMR_EXIT_USAGE;
        }
    }
    char *meta = vmr_cli_config_text(c);
    vmr_segment_opts so = vmr_cli_segment_opts(o, meta);
    so.steps = c->fc_point_steps;
    so.strain = c->fc_point_strain;
    so.label = label;
    vmr_cli_observers obs;
    int rc = vmr_cli_observers_init(&obs, c, pdir, c->fc_transient, 0);
    if (rc) {
        free(meta);
        return rc;
    }
    so.classes = &obs.classes;
    so.hooks = &obs.hooks;
    vmr_segment_result sr;
    rc = vmr_segment_run(s, pdir, &so, resume, NULL, &sr);
    free(meta);
    if (rc == VMR_EXIT_OK) {
        char title[128];
        snprintf(title, sizeof title, "p#d0#u = %g, T = %g, %s = %g", vmr_sim_params(*s)->p0, vmr_sim_params(*s)->T,
                 control ? "#gs#d0#u" : "#gg#u#(729)#d", value);
        if (vmr_cli_observers_write(&obs, title) != 0)
            rc = VMR_EXIT_FAIL;
    }
    vmr_cli_observers_free(&obs);
    if (rc != VMR_EXIT_OK) {
        vmr_segment_result_free(&sr);
        return rc;
    }
    const vmr_params *p = vmr_sim_params(*s);
    memset(r, 0, sizeof *r);
    r->control = control;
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
    double dt = vmr_sim_time(*s) - sr.time0;
    r->t1_refused = vmr_sim_t1_refused(*s) - sr.t1r_0;
    r->t1_rate = dt > 0 ? (double)(vmr_sim_t1_count(*s) - sr.t1_0) / (vmr_sim_ncells(*s) * dt) : 0.0;
    vmr_steady_opts so2;
    vmr_steady_opts_default(&so2);
    so2.transient_strain = c->fc_transient;
    so2.min_blocks = c->fc_min_blocks;
    so2.drift_threshold = c->fc_drift;
    vmr_steady_result rs, rg, rp, rq;
    int st = vmr_steady_estimate(sr.strain, sr.sigma, sr.n, &so2, &rs);
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.gdot, sr.n, &so2, &rg);
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.fperim, sr.n, &so2, &rp);
    if (!st)
        st = vmr_steady_estimate(sr.strain, sr.fstress, sr.n, &so2, &rq);
    if (!st) {
        r->fsolid_p = rp.mean;
        r->fsolid_p_err = rp.err;
        r->fsolid_s = rq.mean;
        r->fsolid_s_err = rq.err;
    }
    vmr_segment_result_free(&sr);
    if (st) {
        vmr_cli_lib_error("steady-state estimate", st);
        return VMR_EXIT_FAIL;
    }
    /* the rows are finite (cli/segment.c), so a non-finite average is a
     * blow-up of its own: it must not reach result.json or sweep.csv */
    if (!isfinite(rs.mean) || (control && !isfinite(rg.mean)) || !isfinite(rp.mean) || !isfinite(rq.mean)) {
        vmr_cli_error("numerical blow-up: non-finite steady average (sigma_xy %g, shear rate %g, solid fractions "
                      "%g, %g) in %s", rs.mean, control ? rg.mean : p->rate, rp.mean, rq.mean, pdir);
        return VMR_EXIT_FAIL;
    }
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
    r->eta = r->sigma / r->gdot;
    double rel2 = 0;
    if (r->sigma != 0)
        rel2 += (r->sigma_err / r->sigma) * (r->sigma_err / r->sigma);
    if (r->gdot != 0)
        rel2 += (r->gdot_err / r->gdot) * (r->gdot_err / r->gdot);
    r->eta_err = fabs(r->eta) * sqrt(rel2);
    return VMR_EXIT_OK;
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

int vmr_cli_point_write(const char *path, const vmr_point_result *r)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "control", r->control ? "stress" : "rate");
    cJSON_AddStringToObject(o, "direction", r->direction);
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
    int st = vmr_cli_write_json(path, o);
    cJSON_Delete(o);
    return st;
}

int vmr_cli_point_read(const char *path, vmr_point_result *r)
{
    unsigned char *buf;
    size_t len;
    if (vmr_read_file(path, &buf, &len) != 0)
        return -1;
    cJSON *o = cJSON_ParseWithLength((const char *)buf, len);
    free(buf);
    if (!o)
        return -1;
    memset(r, 0, sizeof *r);
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(o, "control");
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(o, "direction");
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(o, "seed");
    int ok = cJSON_IsString(c) && cJSON_IsString(d) && cJSON_IsString(sd);
    if (ok) {
        r->control = strcmp(c->valuestring, "stress") == 0;
        snprintf(r->direction, sizeof r->direction, "%s", d->valuestring);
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
    cJSON_Delete(o);
    return ok ? 0 : -1;
}

int vmr_cli_points_csv(const char *path, const vmr_point_result *r, int n)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return VMR_ERR_NOMEM;
    fprintf(f, "point,control,direction,target,p0,T,seed,sigma,sigma_err,gdot,gdot_err,eta,eta_err,strain,"
               "steps,steady,reason,n_blocks,plateau,drift,t1_rate,frac_solid_perimeter,frac_solid_perimeter_err,"
               "frac_solid_stress,frac_solid_stress_err,precise,prepared_converged,t1_refused\n");
    for (int i = 0; i < n; i++) {
        const vmr_point_result *x = r + i;
        fprintf(f, "%d,%s,%s,%.10g,%.10g,%.10g,%llu,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%ld,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.3g,%.6g,%.3g,%d,%d,%ld\n",
                i, x->control ? "stress" : "rate", x->direction[0] ? x->direction : "-", x->target, x->p0, x->T,
                (unsigned long long)x->seed, x->sigma, x->sigma_err, x->gdot, x->gdot_err, x->eta, x->eta_err,
                x->strain, x->steps, x->steady, x->steady ? "ok" : (x->reason == 2 ? "drift" : "too_short"),
                x->n_blocks, x->plateau, x->drift, x->t1_rate, x->fsolid_p, x->fsolid_p_err, x->fsolid_s,
                x->fsolid_s_err, vmr_cli_point_precise(x), x->prep_converged, x->t1_refused);
    }
    fclose(f);
    int st = vmr_write_file_atomic(path, buf, len);
    free(buf);
    return st;
}

int vmr_cli_point_precise(const vmr_point_result *r)
{
    /* the measured response: the rate under stress control, else the stress */
    double v = r->control ? r->gdot : r->sigma, e = r->control ? r->gdot_err : r->sigma_err;
    return isfinite(v) && isfinite(e) && v != 0 && fabs(e) <= VMR_CLI_PRECISE_REL * fabs(v);
}

int vmr_cli_points_plot(const char *base, const vmr_point_result *r, int n, const char *title)
{
    /* up to six series: {steady and precise, imprecise, unsteady} x {up, down};
     * lines join only the steady, precise points, so that noise does not
     * draw an S-curve; stress control has error bars in the rate too */
    enum { NG = 6 };
    size_t cap = NG * (size_t)(n + 1);
    double *x = malloc(cap * sizeof *x), *ys = malloc(cap * sizeof *ys);
    double *ye = malloc(cap * sizeof *ye), *es = malloc(cap * sizeof *es);
    double *ee = malloc(cap * sizeof *ee), *xe = malloc(cap * sizeof *xe);
    if (!x || !ys || !ye || !es || !ee || !xe) {
        free(x);
        free(ys);
        free(ye);
        free(es);
        free(ee);
        free(xe);
        return VMR_ERR_NOMEM;
    }
    size_t cnt[NG] = {0};
    /* short legend texts (a long legend finds no free corner); the title says what imprecise is */
    const char *labels[NG] = {"ramp up",         "ramp down",      "imprecise (up)", "imprecise (down)",
                              "not steady (up)", "not steady (down)"};
    int any_imprecise = 0, hidden = 0;
    static const int colors[NG] = {1, 2, 1, 2, 3, 4}, symbols[NG] = {1, 2, 5, 6, 3, 4};
    int any_xerr = 0;
    for (int i = 0; i < n; i++) {
        int state = !r[i].steady ? 2 : !vmr_cli_point_precise(&r[i]);
        any_imprecise |= state == 1;
        hidden += !(r[i].gdot > 0 && r[i].sigma > 0); /* not drawable on log axes */
        int g = (strcmp(r[i].direction, "down") == 0) + 2 * state;
        size_t k = (size_t)g * (n + 1) + cnt[g]++;
        x[k] = r[i].gdot;
        xe[k] = r[i].control ? r[i].gdot_err : 0.0;
        any_xerr |= r[i].control;
        ys[k] = r[i].sigma;
        ye[k] = r[i].sigma_err;
        es[k] = r[i].eta;
        ee[k] = r[i].eta_err;
    }
    vmr_plot_series sig[NG], eta[NG];
    size_t ns = 0;
    for (int g = 0; g < NG; g++) {
        if (!cnt[g])
            continue;
        size_t o = (size_t)g * (n + 1);
        vmr_plot_series a = {x + o, ys + o, ye + o, cnt[g], labels[g],
                             g < 2 ? VMR_PLOT_LINE | VMR_PLOT_POINTS : VMR_PLOT_POINTS, colors[g], symbols[g],
                             any_xerr ? xe + o : NULL};
        vmr_plot_series b = a;
        b.y = es + o;
        b.yerr = ee + o;
        sig[ns] = a;
        eta[ns] = b;
        ns++;
    }
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.xlog = sp.ylog = 1;
    /* The title says what imprecise means and how many points a log plot
     * cannot show (a rate <= 0 measured under stress control). */
    char tbuf[256], ibuf[64] = "", hbuf[64] = "";
    if (any_imprecise)
        snprintf(ibuf, sizeof ibuf, "open: error > %.0f %%", 100 * VMR_CLI_PRECISE_REL);
    if (hidden)
        snprintf(hbuf, sizeof hbuf, "%d not shown, <= 0", hidden);
    snprintf(tbuf, sizeof tbuf, "%s%s%s%s%s%s", title ? title : "", ibuf[0] || hbuf[0] ? " (" : "", ibuf,
             ibuf[0] && hbuf[0] ? "; " : "", hbuf, ibuf[0] || hbuf[0] ? ")" : "");
    sp.title = tbuf;
    sp.xlabel = "shear rate #gg#u#(729)#d";
    sp.ylabel = "shear stress #gs";
    size_t bl = strlen(base) + 16;
    char *b1 = malloc(bl), *b2 = malloc(bl);
    int st = VMR_ERR_NOMEM;
    if (b1 && b2) {
        snprintf(b1, bl, "%s_sigma", base);
        snprintf(b2, bl, "%s_eta", base);
        st = vmr_plot_xy(&sp, sig, ns, b1);
        if (!st) {
            sp.ylabel = "viscosity #gy = #gs/#gg#u#(729)#d";
            sp.legend = VMR_PLOT_LEGEND_TOP_RIGHT;
            st = vmr_plot_xy(&sp, eta, ns, b2);
        }
    }
    free(b1);
    free(b2);
    free(x);
    free(ys);
    free(ye);
    free(es);
    free(ee);
    free(xe);
    return vmr_cli_optional_output(st, "plots of the flow curve");
}
