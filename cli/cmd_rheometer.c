/* vmrheo creep, startup, step-strain, reversal: the rheometer's transient
 * tests (vmrheo/rheometer.h, docs/protocols.md). This file maps the
 * configuration onto the library's options, prepares (or loads) the tissue
 * once, runs each test in DIR/points/pNNN/, and writes the tables, run.json
 * and the plots. Running the same command again continues an interrupted
 * one; --force starts it over. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "outdir.h"
#include "point.h"
#include "runcommon.h"
#include "vmrheo/io.h"
#include "vmrheo/plot.h"
#include "vmrheo/rheometer.h"

enum rheo_kind { K_CREEP, K_STARTUP, K_STEP, K_REVERSAL };

static const char *const own_names[] = {
    "run.json", "prepared.state", "points", "creep_summary.csv", "creep_compliance.png", "creep_compliance.svg",
    "creep_viscosity.png", "creep_viscosity.svg", "startup_summary.csv", "startup_stress.png", "startup_stress.svg",
    "startup_overshoot.png", "startup_overshoot.svg", "step_strain_summary.csv", "step_strain_modulus.png",
    "step_strain_modulus.svg", "reversal_summary.csv", "reversal_stress.png", "reversal_stress.svg", NULL};

static void common_options(void)
{
    printf("\n"
           "options:\n"
           "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
           "  --out DIR                output directory (default: vmrheo_out)\n"
           "  --from STATE             start from a saved state (skips the preparation)\n"
           "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
           "  --quiet                  no progress line\n"
           "  --help                   this text\n");
}

static void creep_help(void)
{
    printf("usage: vmrheo creep [CONFIG] [options]\n"
           "\n"
           "Creep and recovery: for each [creep] stress sigma0 (empty: shear.stress), the\n"
           "tissue starts from rest under stress control at sigma0 for creep.time, then at\n"
           "sigma = 0 for creep.recovery_time. Writes points/pNNN/creep.csv (t, strain,\n"
           "compliance, sigma_xy, shear_rate, phase), creep_summary.csv (sigma0, creep_rate,\n"
           "viscosity, viscosity_err, recovered_strain, ...), creep_compliance.{png,svg} and\n"
           "creep_viscosity.{png,svg} into DIR. Running the same command again continues.\n");
    common_options();
}

static void startup_help(void)
{
    printf("usage: vmrheo startup [CONFIG] [options]\n"
           "\n"
           "Start-up of steady shear: for each [startup] rate (empty: shear.rate), shear\n"
           "from rest to startup.strain. Writes points/pNNN/startup.csv (t, strain,\n"
           "sigma_xy, shear_rate), startup_summary.csv (rate, modulus, peak_stress,\n"
           "peak_strain, steady_stress, overshoot, ...), startup_stress.{png,svg} and\n"
           "startup_overshoot.{png,svg} into DIR. Running the same command again continues.\n");
    common_options();
}

static void step_help(void)
{
    printf("usage: vmrheo step-strain [CONFIG] [options]\n"
           "\n"
           "Step strain: every vertex and the box sheared affinely by step_strain.gamma0 at\n"
           "once, then relaxation at fixed strain for step_strain.time. Writes\n"
           "points/p000/step_strain.csv (t, strain, sigma_xy, modulus = G(t)),\n"
           "step_strain_summary.csv (gamma0, G0, G_plateau, G_plateau_err, tau, ...) and\n"
           "step_strain_modulus.{png,svg} into DIR. Running the same command again continues.\n");
    common_options();
}

static void reversal_help(void)
{
    printf("usage: vmrheo reversal [CONFIG] [options]\n"
           "\n"
           "Shear reversal: shear at +reversal.rate (0: shear.rate) to\n"
           "reversal.strain_forward, then at -rate for reversal.strain_reverse. Writes\n"
           "points/p000/reversal.csv (t, strain, strain_since_reversal, sigma_xy,\n"
           "shear_rate, phase), reversal_summary.csv (sigma_forward, sigma_reverse,\n"
           "strain_zero, strain_recover, bauschinger_ratio, ...) and\n"
           "reversal_stress.{png,svg} into DIR. Running the same command again continues.\n");
    common_options();
}

/* run.json's config_text of an earlier invocation: 1 same, 0 none, -1 other */
static void add_num(cJSON *o, const char *name, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(o, name, v);
    else
        cJSON_AddNullToObject(o, name);
}

/* ------------------------------------------------------------------ plots */

static int plot_lines(const char *base, const char *title, const char *xl, const char *yl, int xlog, int ylog,
                      vmr_plot_series *ser, size_t n)
{
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.title = title;
    sp.xlabel = xl;
    sp.ylabel = yl;
    sp.xlog = xlog;
    sp.ylog = ylog;
    return vmr_plot_xy(&sp, ser, n, base);
}

static int creep_plots(const char *out, const vmr_creep_result *r, int n, const char *title)
{
    vmr_plot_series *s = calloc((size_t)n + 1, sizeof *s);
    char(*lab)[48] = calloc((size_t)n + 1, sizeof *lab);
    double **J = calloc((size_t)n + 1, sizeof *J);
    double *x = malloc(((size_t)n + 1) * sizeof *x), *y = malloc(((size_t)n + 1) * sizeof *y),
           *e = malloc(((size_t)n + 1) * sizeof *e);
    char *b1 = vmr_cli_path(out, "creep_compliance"), *b2 = vmr_cli_path(out, "creep_viscosity");
    int st = s && lab && J && x && y && e && b1 && b2 ? VMR_OK : VMR_ERR_NOMEM;
    for (int i = 0; !st && i < n; i++) {
        const vmr_rheo_series *S = &r[i].series;
        if (!(J[i] = malloc((size_t)S->n * sizeof **J))) {
            st = VMR_ERR_NOMEM;
            break;
        }
        for (int k = 0; k < S->n; k++)
            J[i][k] = S->strain[k] / r[i].sigma0;
        snprintf(lab[i], sizeof lab[i], "stress %g", r[i].sigma0);
        vmr_plot_series a = {S->t, J[i], NULL, (size_t)S->n, lab[i], VMR_PLOT_LINE, 0, 0, NULL};
        s[i] = a;
    }
    if (!st)
        st = plot_lines(b1, title, "time t", "compliance J(t) = #gg/#gs#d0#u", 1, 1, s, (size_t)n);
    /* the viscosity bifurcation: flowing tests with their errors, arrested ones (no finite positive
     * viscosity) left out and counted in the title */
    size_t m = 0;
    int arrested = 0;
    for (int i = 0; !st && i < n; i++) {
        if (r[i].flows && r[i].viscosity > 0) {
            x[m] = fabs(r[i].sigma0);
            y[m] = r[i].viscosity;
            e[m] = r[i].viscosity_err;
            m++;
        } else
            arrested++;
    }
    if (!st && m > 0) {
        char t2[200];
        snprintf(t2, sizeof t2, "%s; %d arrested", title, arrested);
        vmr_plot_series a = {x, y, e, m, "flowing", VMR_PLOT_LINE | VMR_PLOT_POINTS, 1, 1, NULL};
        st = plot_lines(b2, t2, "step stress #gs#d0#u", "creep viscosity #gh = #gs#d0#u / #gg#u.#d", 1, 1, &a, 1);
    }
    for (int i = 0; J && i < n; i++)
        free(J[i]);
    free(J);
    free(s);
    free(lab);
    free(x);
    free(y);
    free(e);
    free(b1);
    free(b2);
    return st;
}

static int startup_plots(const char *out, const vmr_startup_result *r, int n, const char *title)
{
    vmr_plot_series *s = calloc((size_t)n + 1, sizeof *s);
    char(*lab)[48] = calloc((size_t)n + 1, sizeof *lab);
    double *x = malloc(((size_t)n + 1) * sizeof *x), *yp = malloc(((size_t)n + 1) * sizeof *yp),
           *ys = malloc(((size_t)n + 1) * sizeof *ys), *es = malloc(((size_t)n + 1) * sizeof *es);
    char *b1 = vmr_cli_path(out, "startup_stress"), *b2 = vmr_cli_path(out, "startup_overshoot");
    int st = s && lab && x && yp && ys && es && b1 && b2 ? VMR_OK : VMR_ERR_NOMEM;
    for (int i = 0; !st && i < n; i++) {
        const vmr_rheo_series *S = &r[i].series;
        snprintf(lab[i], sizeof lab[i], "rate %g", r[i].rate);
        vmr_plot_series a = {S->strain, S->sigma, NULL, (size_t)S->n, lab[i], VMR_PLOT_LINE, 0, 0, NULL};
        s[i] = a;
        x[i] = fabs(r[i].rate);
        yp[i] = fabs(r[i].peak_stress);
        ys[i] = fabs(r[i].steady_stress);
        es[i] = r[i].steady_stress_err;
    }
    if (!st)
        st = plot_lines(b1, title, "strain #gg", "shear stress #gs#dxy#u", 0, 0, s, (size_t)n);
    if (!st) {
        vmr_plot_series a[2] = {{x, yp, NULL, (size_t)n, "peak", VMR_PLOT_LINE | VMR_PLOT_POINTS, 1, 1, NULL},
                                {x, ys, es, (size_t)n, "steady", VMR_PLOT_LINE | VMR_PLOT_POINTS, 2, 2, NULL}};
        st = plot_lines(b2, title, "shear rate #gg#u.#d", "shear stress #gs#dxy#u", 1, 1, a, 2);
    }
    free(s);
    free(lab);
    free(x);
    free(yp);
    free(ys);
    free(es);
    free(b1);
    free(b2);
    return st;
}

static int step_plots(const char *out, const vmr_step_strain_result *r, const char *title, double Gref)
{
    const vmr_rheo_series *S = &r->series;
    double *G = malloc(((size_t)S->n + 1) * sizeof *G), *ref = malloc(((size_t)S->n + 1) * sizeof *ref);
    char *b = vmr_cli_path(out, "step_strain_modulus");
    int st = G && ref && b ? VMR_OK : VMR_ERR_NOMEM;
    for (int i = 0; !st && i < S->n; i++) {
        G[i] = S->sigma[i] / r->gamma0;
        ref[i] = Gref;
    }
    if (!st) {
        /* t = 0 is off the log axis: the series starts at the first row after it */
        vmr_plot_series a[2] = {{S->t + 1, G + 1, NULL, (size_t)S->n - 1, "G(t)", VMR_PLOT_LINE, 1, 0, NULL},
                                {S->t + 1, ref + 1, NULL, (size_t)S->n - 1, "hexagonal G (analytic)",
                                 VMR_PLOT_DASHED, 2, 0, NULL}};
        st = plot_lines(b, title, "time t after the step", "relaxation modulus G(t) = #gs#dxy#u/#gg#d0#u", 1, 0, a,
                        isfinite(Gref) ? 2 : 1);
    }
    free(G);
    free(ref);
    free(b);
    return st;
}

static int reversal_plots(const char *out, const vmr_reversal_result *r, const char *title)
{
    const vmr_rheo_series *S = &r->series;
    size_t n = (size_t)S->n;
    double *xf = malloc((n + 1) * sizeof *xf), *yf = malloc((n + 1) * sizeof *yf);
    double *xr = malloc((n + 1) * sizeof *xr), *yr = malloc((n + 1) * sizeof *yr);
    char *b = vmr_cli_path(out, "reversal_stress");
    int st = xf && yf && xr && yr && b ? VMR_OK : VMR_ERR_NOMEM;
    size_t nf = 0, nr = 0;
    double g1 = 0;
    for (size_t i = 0; !st && i < n; i++)
        if (S->phase[i] == 0) {
            xf[nf] = S->strain[i];
            yf[nf++] = S->sigma[i];
            g1 = S->strain[i];
        }
    /* after the reversal, the stress against the strain since it, sign turned: on top of
     * the start-up curve when there is no memory of the forward flow */
    if (nf) {
        xr[nr] = 0;
        yr[nr++] = -S->sigma[nf - 1];
    }
    for (size_t i = 0; !st && i < n; i++)
        if (S->phase[i] == 1) {
            xr[nr] = g1 - S->strain[i];
            yr[nr++] = -S->sigma[i];
        }
    if (!st) {
        vmr_plot_series a[2] = {{xf, yf, NULL, nf, "forward (start-up)", VMR_PLOT_LINE, 1, 0, NULL},
                                {xr, yr, NULL, nr, "after the reversal, sign turned", VMR_PLOT_LINE, 2, 0, NULL}};
        st = plot_lines(b, title, "strain since the start or the reversal", "shear stress", 0, 0, a, 2);
    }
    free(xf);
    free(yf);
    free(xr);
    free(yr);
    free(b);
    return st;
}

/* ------------------------------------------------------------------ the driver */

/* a continuation: the "prepare" record of the run.json it continues, into root */
static void keep_prep_json(cJSON *root, const char *rj)
{
    unsigned char *buf;
    size_t len;
    if (vmr_read_file(rj, &buf, &len) != 0)
        return;
    cJSON *old = cJSON_ParseWithLength((const char *)buf, len);
    free(buf);
    cJSON *p = old ? cJSON_DetachItemFromObjectCaseSensitive(old, "prepare") : NULL;
    if (p)
        cJSON_AddItemToObject(root, "prepare", p);
    cJSON_Delete(old);
}

static int rheo_main(int argc, char **argv, enum rheo_kind kind, const char *command, void (*help)(void))
{
    run_opts o;
    int r = vmr_cli_opts_parse(argc, argv, &o, VMR_CLI_OPT_FROM, help);
    if (r >= 0)
        return r;
    vmr_cli_install_log(o.quiet);
    const vmr_cli_config *c = &o.cfg;
    /* the values of the tests, and the checks the table cannot make */
    double vals[VMR_CLI_MAXLIST];
    int n = 1;
    if (kind == K_CREEP) {
        n = c->cr_stress.n ? c->cr_stress.n : 1;
        for (int i = 0; i < n; i++)
            vals[i] = c->cr_stress.n ? c->cr_stress.v[i] : c->p.stress;
        for (int i = 0; i < n; i++)
            if (vals[i] == 0) {
                vmr_cli_error("creep.stress (or shear.stress) must be nonzero: a creep at sigma0 = 0 has no "
                              "compliance");
                return VMR_EXIT_USAGE;
            } else {
                vmr_cli_config cc = *c;
                if (c->cr_B > 0)
                    cc.p.B = c->cr_B;
                if ((r = vmr_cli_point_check(&cc.p, VMR_SHEAR_STRESS, vals[i], "creep")) != 0)
                    return r;
            }
        if ((r = vmr_cli_creep_length_check(c, &c->p, "creep")) != 0)
            return r;
    } else if (kind == K_STARTUP) {
        n = c->su_rates.n ? c->su_rates.n : 1;
        for (int i = 0; i < n; i++)
            vals[i] = c->su_rates.n ? c->su_rates.v[i] : c->p.rate;
        for (int i = 0; i < n; i++)
            if (vals[i] == 0) {
                vmr_cli_error("startup.rates (or shear.rate) must be nonzero");
                return VMR_EXIT_USAGE;
            } else if ((r = vmr_cli_point_check(&c->p, VMR_SHEAR_RATE, vals[i], "startup")) != 0 ||
                       (r = vmr_cli_startup_length_check(c, &c->p, vals[i], "startup")) != 0)
                return r;
        if (c->su_window % 2 == 0) {
            vmr_cli_error("startup.peak_window = %d must be odd (a centred moving average)", c->su_window);
            return VMR_EXIT_USAGE;
        }
    } else if (kind == K_STEP) {
        vals[0] = c->ss_gamma0;
        if (c->ss_gamma0 == 0) {
            vmr_cli_error("step_strain.gamma0 must be nonzero");
            return VMR_EXIT_USAGE;
        }
        if ((r = vmr_cli_step_strain_length_check(c, &c->p, "step-strain")) != 0)
            return r;
    } else {
        vals[0] = c->rv_rate > 0 ? c->rv_rate : c->p.rate;
        if (!(vals[0] > 0)) {
            vmr_cli_error("reversal.rate = %g (0: shear.rate = %g) must be positive", c->rv_rate, c->p.rate);
            return VMR_EXIT_USAGE;
        }
        if ((r = vmr_cli_point_check(&c->p, VMR_SHEAR_RATE, vals[0], "reversal")) != 0 ||
            (r = vmr_cli_reversal_length_check(c, &c->p, vals[0], "reversal")) != 0)
            return r;
    }
    if (o.force && o.from && vmr_cli_outdir_holds(o.out, o.from)) {
        vmr_cli_error("--from %s is among the outputs that --force deletes from %s; copy it elsewhere first",
                      o.from, o.out);
        return VMR_EXIT_USAGE;
    }
    char *cfgtext = vmr_cli_config_text(c);
    if ((r = vmr_cli_open_out(&o, VMR_OUTDIR_CONTINUE, own_names)) != 0) {
        free(cfgtext);
        return r;
    }
    char *rj = vmr_cli_path(o.out, "run.json"), *prep = vmr_cli_path(o.out, "prepared.state"),
         *pts = vmr_cli_path(o.out, "points");
    vmr_sim *base = NULL;
    int rc = VMR_EXIT_OK, resume = 0;
    void *res = NULL;
    int same = vmr_cli_same_config(rj, cfgtext, command);
    if (same < 0) {
        vmr_cli_error("%s holds a test with another configuration or command; nothing was changed. Choose "
                      "another --out, or --force to delete it and start over", o.out);
        rc = VMR_EXIT_USAGE;
        goto out;
    }
    vmr_cli_install_signals();
    prep_info pi;
    int prepared = 0, loaded = 0;
    if ((rc = vmr_cli_starting_state(&o, prep, &base, &pi, &loaded, &prepared)) != 0)
        goto out;
    if (loaded)
        resume = same > 0;
    /* run.json first records the configuration (what a continuation must match), then the results */
    cJSON *root = vmr_cli_json_header(&o, command);
    cJSON_AddStringToObject(root, "config_text", cfgtext);
    cJSON_AddStringToObject(root, "status", "running");
    if (prepared)
        vmr_cli_add_prep_json(root, &pi);
    else if (resume)
        keep_prep_json(root, rj); /* the tissue was prepared by the run this one continues */
    double Gref = vmr_sim_params(base)->initial == VMR_INITIAL_HEXAGONAL
                      ? vmr_hexagonal_shear_modulus(vmr_sim_params(base), vmr_sim_params(base)->stress_convention)
                      : NAN;
    if (isfinite(Gref))
        cJSON_AddNumberToObject(root, "hexagonal_G", Gref);
    if ((r = vmr_cli_write_json(rj, root)) != 0) {
        vmr_cli_lib_error("writing run.json", r);
        cJSON_Delete(root);
        rc = VMR_EXIT_FAIL;
        goto out;
    }
    if (vmr_mkdirs(pts) != 0) {
        vmr_cli_error("cannot create %s", pts);
        cJSON_Delete(root);
        rc = VMR_EXIT_FAIL;
        goto out;
    }
    vmr_segment_opts seg = vmr_cli_segment_opts(&o, cfgtext);
    seg.steps = 0; /* each phase sets its own length; the progress line shows no target */
    seg.strain = 0;
    const int show = vmr_cli_show_progress(&o);
    vmr_cli_segment_callbacks(&seg, show, command);
    char title[160];
    snprintf(title, sizeof title, "p#d0#u = %g, T = %g, N = %d%s", c->p.p0, c->p.T, c->p.N,
             c->p.initial == VMR_INITIAL_HEXAGONAL ? ", hexagonal" : "");
    cJSON *arr = cJSON_AddArrayToObject(root, "results");
    int st = VMR_OK, refused = 0, done = 0;
    const char *csvname = kind == K_CREEP ? "creep.csv" : kind == K_STARTUP ? "startup.csv"
                        : kind == K_STEP  ? "step_strain.csv" : "reversal.csv";
    size_t rsz = kind == K_CREEP ? sizeof(vmr_creep_result) : kind == K_STARTUP ? sizeof(vmr_startup_result)
               : kind == K_STEP ? sizeof(vmr_step_strain_result) : sizeof(vmr_reversal_result);
    res = calloc((size_t)n, rsz);
    if (!res) {
        vmr_cli_error("out of memory");
        cJSON_Delete(root);
        rc = VMR_EXIT_FAIL;
        goto out;
    }
    for (int i = 0; i < n && !st; i++) {
        char name[32];
        snprintf(name, sizeof name, "p%03d", i);
        char *pd = vmr_cli_path(pts, name);
        char *csv = pd ? vmr_cli_path(pd, csvname) : NULL;
        if (!csv) {
            free(pd);
            st = VMR_ERR_NOMEM;
            break;
        }
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "dir", name);
        if (kind == K_CREEP) {
            vmr_creep_result *x = (vmr_creep_result *)res + i;
            vmr_creep_opts co;
            vmr_cli_creep_opts(c, &seg, &co);
            co.sigma0 = vals[i];
            st = vmr_creep_run(base, pd, &co, resume, x);
            if (show)
                fputc('\n', stderr); /* end the progress line */
            refused |= x->refused;
            if (!st)
                st = vmr_creep_write_csv(csv, x);
            if (!st) {
                add_num(j, "sigma0", x->sigma0);
                add_num(j, "compliance", x->compliance);
                add_num(j, "compliance_late", x->compliance_late);
                add_num(j, "creep_rate", x->creep_rate);
                add_num(j, "creep_rate_err", x->creep_rate_err);
                add_num(j, "viscosity", x->viscosity);
                add_num(j, "viscosity_err", x->viscosity_err);
                cJSON_AddBoolToObject(j, "flows", x->flows);
                add_num(j, "recovered_strain", x->recovered_strain);
                if (!isfinite(x->creep_rate_err))
                    vmr_cli_warn("creep at sigma0 %g: too few time-series rows in the late part of the creep for a "
                                 "blocking error (a row every %ld steps): creep_rate_err is nan and flows is judged "
                                 "on the late strain alone; lower run.output_every", x->sigma0, c->output_every);
                if (!o.quiet)
                    vmr_cli_note("creep %d/%d (sigma0 %g): J(t1) = %.5g, creep rate %.4g +- %.2g, viscosity %.4g "
                                 "+- %.2g (%s), recovered strain %.4g", i + 1, n, x->sigma0, x->compliance,
                                 x->creep_rate, x->creep_rate_err, x->viscosity, x->viscosity_err,
                                 x->flows ? "flows" : "arrested", x->recovered_strain);
            }
        } else if (kind == K_STARTUP) {
            vmr_startup_result *x = (vmr_startup_result *)res + i;
            vmr_startup_opts so;
            vmr_cli_startup_opts(c, &seg, &so);
            so.rate = vals[i];
            st = vmr_startup_run(base, pd, &so, resume, x);
            if (show)
                fputc('\n', stderr); /* end the progress line */
            refused |= x->refused;
            if (!st)
                st = vmr_startup_write_csv(csv, x);
            if (!st) {
                add_num(j, "rate", x->rate);
                add_num(j, "modulus", x->modulus);
                add_num(j, "peak_stress", x->peak_stress);
                add_num(j, "peak_strain", x->peak_strain);
                add_num(j, "steady_stress", x->steady_stress);
                add_num(j, "steady_stress_err", x->steady_stress_err);
                add_num(j, "overshoot", x->overshoot);
                if (!isfinite(x->modulus))
                    vmr_cli_warn("start-up at rate %g: no time-series row within startup.linear_strain = %g (a row "
                                 "every %g of strain): the modulus is nan; lower run.output_every",
                                 x->rate, c->su_linear, fabs(x->rate) * c->p.dt * (double)c->output_every);
                if (!o.quiet)
                    vmr_cli_note("start-up %d/%d (rate %g): modulus %.5g, peak %.5g at strain %.3g, steady %.5g +- "
                                 "%.2g, overshoot %.3g", i + 1, n, x->rate, x->modulus, x->peak_stress,
                                 x->peak_strain, x->steady_stress, x->steady_stress_err, x->overshoot);
            }
        } else if (kind == K_STEP) {
            vmr_step_strain_result *x = (vmr_step_strain_result *)res;
            vmr_step_strain_opts so;
            vmr_cli_step_strain_opts(c, &seg, &so);
            st = vmr_step_strain_run(base, pd, &so, resume, x);
            if (show)
                fputc('\n', stderr); /* end the progress line */
            refused |= x->refused;
            if (!st)
                st = vmr_step_strain_write_csv(csv, x);
            if (!st) {
                add_num(j, "gamma0", x->gamma0);
                add_num(j, "G0", x->G0);
                add_num(j, "G_plateau", x->plateau);
                add_num(j, "G_plateau_err", x->plateau_err);
                add_num(j, "tau", x->tau);
                if (!o.quiet)
                    vmr_cli_note("step strain %g: G(0+) = %.5g, plateau %.5g +- %.2g, tau %.3g%s", x->gamma0, x->G0,
                                 x->plateau, x->plateau_err, x->tau,
                                 isfinite(Gref) ? " (hexagonal reference G in run.json)" : "");
            }
        } else {
            vmr_reversal_result *x = (vmr_reversal_result *)res;
            vmr_reversal_opts ro;
            vmr_reversal_opts_default(&ro);
            ro.rate = vals[0];
            ro.strain_forward = c->rv_forward;
            ro.strain_reverse = c->rv_reverse;
            ro.late_fraction = c->rv_late;
            ro.recover_fraction = c->rv_recover;
            ro.segment = seg;
            st = vmr_reversal_run(base, pd, &ro, resume, x);
            if (show)
                fputc('\n', stderr); /* end the progress line */
            refused |= x->refused;
            if (!st)
                st = vmr_reversal_write_csv(csv, x);
            if (!st) {
                add_num(j, "rate", x->rate);
                add_num(j, "sigma_forward", x->sigma_forward);
                add_num(j, "sigma_reverse", x->sigma_reverse);
                add_num(j, "strain_zero", x->strain_zero);
                add_num(j, "strain_recover", x->strain_recover);
                add_num(j, "strain_startup", x->strain_startup);
                add_num(j, "bauschinger_ratio", x->bauschinger_ratio);
                if (!o.quiet)
                    vmr_cli_note("reversal at %g: sigma forward %.5g +- %.2g, reverse %.5g +- %.2g; zero after %.3g, "
                                 "recovered after %.3g (start-up %.3g, ratio %.3g)", x->rate, x->sigma_forward,
                                 x->sigma_forward_err, x->sigma_reverse, x->sigma_reverse_err, x->strain_zero,
                                 x->strain_recover, x->strain_startup, x->bauschinger_ratio);
            }
        }
        if (!st) {
            cJSON_AddItemToArray(arr, j);
            done++;
        } else
            cJSON_Delete(j);
        free(csv);
        free(pd);
    }
    if (st) {
        rc = vmr_cli_segment_status(st, refused);
        if (rc == VMR_EXIT_INTERRUPTED)
            vmr_cli_note("interrupted; run the same command again to continue");
        /* run.json must not go on saying "running" (the results of the tests done are in it) */
        cJSON_ReplaceItemInObject(root, "status",
                                  cJSON_CreateString(rc == VMR_EXIT_INTERRUPTED ? "interrupted" : "failed"));
        if (rc == VMR_EXIT_INTERRUPTED)
            cJSON_AddNullToObject(root, "reason");
        else
            cJSON_AddStringToObject(root, "reason", vmr_cli_first_error());
        if ((r = vmr_cli_write_json(rj, root)) != 0)
            vmr_cli_lib_error("writing run.json", r);
        cJSON_Delete(root);
        goto out;
    }
    /* the summary table and the plots */
    const char *sumname = kind == K_CREEP ? "creep_summary.csv" : kind == K_STARTUP ? "startup_summary.csv"
                        : kind == K_STEP  ? "step_strain_summary.csv" : "reversal_summary.csv";
    char *sum = vmr_cli_path(o.out, sumname);
    st = !sum ? VMR_ERR_NOMEM
         : kind == K_CREEP   ? vmr_creep_table_csv(sum, res, n)
         : kind == K_STARTUP ? vmr_startup_table_csv(sum, res, n)
         : kind == K_STEP    ? vmr_step_strain_table_csv(sum, res, 1)
                             : vmr_reversal_table_csv(sum, res, 1);
    free(sum);
    if (st) {
        vmr_cli_lib_error("writing the summary table", st);
        cJSON_Delete(root);
        rc = VMR_EXIT_FAIL;
        goto out;
    }
    if (kind == K_CREEP) {
        double lo, hi;
        vmr_creep_yield_bracket(res, n, &lo, &hi);
        cJSON *y = cJSON_AddObjectToObject(root, "yield_stress_bracket");
        add_num(y, "arrests_at", lo);
        add_num(y, "flows_at", hi);
    }
    int pst = kind == K_CREEP     ? creep_plots(o.out, res, n, title)
              : kind == K_STARTUP ? startup_plots(o.out, res, n, title)
              : kind == K_STEP    ? step_plots(o.out, res, title, Gref)
                                  : reversal_plots(o.out, res, title);
    pst = vmr_cli_optional_output(pst, "the plots");
    if (pst) {
        vmr_cli_lib_error("plotting", pst);
        rc = VMR_EXIT_FAIL;
    }
    cJSON_ReplaceItemInObject(root, "status", cJSON_CreateString(rc == VMR_EXIT_OK ? "done" : "failed"));
    if ((st = vmr_cli_write_json(rj, root)) != 0) {
        vmr_cli_lib_error("writing run.json", st);
        rc = VMR_EXIT_FAIL;
    }
    cJSON_Delete(root);
    if (rc == VMR_EXIT_OK && !o.quiet)
        vmr_cli_note("%d test%s written to %s/ (%s, points/pNNN/%s, run.json, plots)", done, done == 1 ? "" : "s",
                     o.out, sumname, csvname);
out:
    if (res) {
        for (int i = 0; i < n; i++) {
            if (kind == K_CREEP)
                vmr_creep_result_free((vmr_creep_result *)res + i);
            else if (kind == K_STARTUP)
                vmr_startup_result_free((vmr_startup_result *)res + i);
            else if (kind == K_STEP && i == 0)
                vmr_step_strain_result_free(res);
            else if (i == 0)
                vmr_reversal_result_free(res);
        }
        free(res);
    }
    vmr_sim_free(&base);
    free(rj);
    free(prep);
    free(pts);
    free(cfgtext);
    return rc;
}

int vmr_cli_creep(int argc, char **argv) { return rheo_main(argc, argv, K_CREEP, "creep", creep_help); }
int vmr_cli_startup(int argc, char **argv) { return rheo_main(argc, argv, K_STARTUP, "startup", startup_help); }
int vmr_cli_step_strain(int argc, char **argv) { return rheo_main(argc, argv, K_STEP, "step-strain", step_help); }
int vmr_cli_reversal(int argc, char **argv) { return rheo_main(argc, argv, K_REVERSAL, "reversal", reversal_help); }
