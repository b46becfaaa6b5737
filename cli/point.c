/* Steady-state points of the program: options from the configuration,
 * observers of each point, plots. */
#define _POSIX_C_SOURCE 200809L
#include "point.h"
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "vmrheo/plot.h"

int vmr_cli_point_check(const vmr_params *base, int control, double value, const char *cmd)
{
    int st = vmr_point_check(base, control ? VMR_SHEAR_STRESS : VMR_SHEAR_RATE, value);
    if (st)
        vmr_cli_error("%s: %s; no point was run", cmd, vmr_error_detail());
    return st ? VMR_EXIT_USAGE : VMR_EXIT_OK;
}

void vmr_cli_point_opts(const run_opts *o, double value, const char *meta, vmr_point_opts *po)
{
    const vmr_cli_config *c = &o->cfg;
    vmr_point_opts_default(po);
    po->control = c->fc_control;
    po->value = value;
    po->segment = vmr_cli_segment_opts(o, meta);
    po->segment.steps = c->fc_point_steps;
    po->segment.strain = c->fc_point_strain;
    po->steady.transient_strain = c->fc_transient;
    po->steady.min_blocks = c->fc_min_blocks;
    po->steady.drift_threshold = c->fc_drift;
    po->target_rel_err = c->fc_target_rel_err;
    po->min_strain = c->fc_min_point_strain;
    po->stop_confidence = c->fc_stop_confidence;
}

void vmr_cli_flowcurve_opts(const run_opts *o, const char *meta, vmr_flowcurve_opts *fo)
{
    const vmr_cli_config *c = &o->cfg;
    vmr_flowcurve_opts_default(fo);
    fo->values = c->fc_values.n > 0 ? c->fc_values.v : NULL;
    fo->n_values = c->fc_values.n;
    fo->min = c->fc_min;
    fo->max = c->fc_max;
    fo->points = c->fc_points;
    fo->ramp = c->fc_ramp == VMR_RAMP_DOWN ? VMR_FLOWCURVE_DOWN
               : c->fc_ramp == VMR_RAMP_UPDOWN ? VMR_FLOWCURVE_UPDOWN : VMR_FLOWCURVE_UP;
    fo->start = c->fc_start == VMR_START_PREPARED ? VMR_FLOWCURVE_FROM_PREPARED : VMR_FLOWCURVE_FROM_PREVIOUS;
    vmr_cli_point_opts(o, 0.0, meta, &fo->point);
}

/* After the point's segment: its histograms and their plots. */
static int write_observers(vmr_sim *s, void *user)
{
    vmr_cli_point_ctx *pc = user;
    const vmr_params *p = vmr_sim_params(s);
    int control = pc->o->cfg.fc_control == VMR_SHEAR_STRESS;
    char title[128];
    snprintf(title, sizeof title, "p#d0#u = %g, T = %g, %s = %g", p->p0, p->T, control ? "#gs#d0#u" : "#gg#u#(729)#d",
             control ? p->stress : p->rate);
    return vmr_cli_observers_write(&pc->obs, title) != 0 ? -1 : 0;
}

int vmr_cli_point_begin(int index, const char *pdir, vmr_point_opts *po, void *user)
{
    vmr_cli_point_ctx *pc = user;
    if (pc->on_begin)
        pc->on_begin(pc->on_begin_user);
    if (vmr_cli_mkdirs(pdir) != 0)
        return 0; /* vmr_point_run names the directory it cannot create */
    if (vmr_cli_observers_init(&pc->obs, &pc->o->cfg, pdir, pc->o->cfg.fc_transient, 0) != 0)
        return -1;
    pc->active = 1;
    po->segment.classes = &pc->obs.classes;
    po->segment.hooks = &pc->obs.hooks;
    po->after_segment = write_observers;
    po->after_user = pc;
    char label[64];
    if (pc->n > 0)
        snprintf(label, sizeof label, "[point %d/%d %s %.3g]", index + 1, pc->n,
                 vmr_point_direction_name(pc->dirs[index]), pc->vals[index]);
    vmr_cli_segment_callbacks(&po->segment, pc->show_progress, pc->n > 0 ? label : NULL);
    return 0;
}

void vmr_cli_point_end(int index, const char *pdir, int status, const vmr_point_result *r, void *user)
{
    vmr_cli_point_ctx *pc = user;
    (void)index;
    (void)pdir;
    (void)r;
    (void)status;
    if (pc->show_progress)
        fputc('\n', stderr);
    if (pc->active)
        vmr_cli_observers_free(&pc->obs);
    pc->active = 0;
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
        int state = !r[i].steady ? 2 : !vmr_point_precise(&r[i]);
        any_imprecise |= state == 1;
        hidden += !(r[i].gdot > 0 && r[i].sigma > 0); /* not drawable on log axes */
        int g = (r[i].direction == VMR_POINT_DOWN) + 2 * state;
        size_t k = (size_t)g * (n + 1) + cnt[g]++;
        x[k] = r[i].gdot;
        xe[k] = r[i].control == VMR_SHEAR_STRESS ? r[i].gdot_err : 0.0;
        any_xerr |= r[i].control == VMR_SHEAR_STRESS;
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
        snprintf(ibuf, sizeof ibuf, "open: error > %.0f %%", 100 * VMR_POINT_PRECISE_REL);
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
