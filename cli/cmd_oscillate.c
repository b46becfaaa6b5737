/* vmrheo oscillate: oscillatory shear, one point or an amplitude or
 * frequency sweep (vmrheo/oscillate.h); the table oscillate.csv, the
 * Lissajous-Bowditch data of each point, plots, run.json; resumable by running
 * the same command again. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "vmrheo/io.h"
#include "vmrheo/oscillate.h"
#include "vmrheo/flowcurve.h"
#include "vmrheo/plot.h"
#include "vmrheo/table.h"
#include "outdir.h"
#include "runcommon.h"

static void oscillate_help(void)
{
    printf("usage: vmrheo oscillate [CONFIG] [options]\n"
           "\n"
           "Oscillatory shear: gamma(t) = gamma0 sin(omega t) (shear.amplitude, shear.frequency;\n"
           "oscillate.control = stress: the stress feedback towards sigma0 sin(omega t)), run for\n"
           "oscillate.transient_cycles + oscillate.cycles periods; G', G'' from the first harmonic\n"
           "of sigma(t) per cycle with errors over the cycles, |G*|, tan delta, I3/I1, I5/I1.\n"
           "One point, an amplitude sweep (--amplitudes at shear.frequency) or a frequency\n"
           "sweep (--frequencies at shear.amplitude), each point from the prepared state in\n"
           "DIR/points/pNNN (timeseries.csv, lissajous.csv, result.json). Writes oscillate.csv,\n"
           "oscillate_moduli.{png,svg}, oscillate_nonlinear.{png,svg},\n"
           "oscillate_lissajous_elastic.{png,svg}, oscillate_lissajous_viscous.{png,svg} and\n"
           "run.json into DIR. Running the same command again continues; --force starts over.\n"
           "\n"
           "options:\n"
           "  --amplitudes LIST        amplitude sweep: oscillate.amplitudes (comma list)\n"
           "  --frequencies LIST       frequency sweep: oscillate.frequencies (comma list)\n"
           "  --set SECTION.KEY=VALUE  override one configuration key (repeatable)\n"
           "  --out DIR                output directory (default: vmrheo_out)\n"
           "  --from STATE             start from a saved state (skips the preparation)\n"
           "  --force                  delete vmrheo's earlier outputs in DIR first (docs/cli.md)\n"
           "  --quiet                  no progress line\n"
           "  --help                   this text\n");
}

/* --amplitudes L / --frequencies L (also --name=L) become --set oscillate.NAME=L */
static char **rewrite_args(int argc, char **argv, int *nargc, char ***owned, int *nowned)
{
    /* --name=L (one word) becomes two: --set oscillate.name=L */
    char **out = calloc(2 * (size_t)argc + 1, sizeof *out);
    char **own = calloc((size_t)argc + 1, sizeof *own);
    if (!out || !own) {
        free(out);
        free(own);
        return NULL;
    }
    int k = 0, no = 0, after = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *names[] = {"amplitudes", "frequencies"};
        int hit = -1;
        const char *val = NULL;
        for (int j = 0; j < 2 && !after && i > 0; j++) {
            size_t l = strlen(names[j]);
            if (strncmp(a, "--", 2) == 0 && strncmp(a + 2, names[j], l) == 0) {
                if (a[2 + l] == '=') {
                    hit = j;
                    val = a + 3 + l;
                } else if (a[2 + l] == '\0') {
                    hit = j;
                    val = i + 1 < argc ? argv[++i] : NULL;
                }
            }
        }
        if (strcmp(a, "--") == 0)
            after = 1;
        if (hit < 0) {
            out[k++] = argv[i];
            continue;
        }
        if (!val) {
            vmr_cli_error("--%s needs a value", names[hit]);
            free(out);
            for (int j = 0; j < no; j++)
                free(own[j]);
            free(own);
            *nargc = -1;
            return NULL;
        }
        size_t len = strlen(val) + 32;
        char *s = malloc(len);
        if (!s)
            continue;
        snprintf(s, len, "oscillate.%s=%s", names[hit], val);
        own[no++] = s;
        out[k++] = "--set";
        out[k++] = s;
    }
    out[k] = NULL;
    *nargc = k;
    *owned = own;
    *nowned = no;
    return out;
}

typedef struct osc_ctx {
    const run_opts *o;
    const char *run_json;
    const char *cfgtext;
    const double *amp, *omega;
    const int *state;
    int n, kind; /* 0 one point, 1 amplitude sweep, 2 frequency sweep */
    int show_progress;
    double t0;
} osc_ctx;

static const char *kind_name(int kind) { return kind == 1 ? "amplitude" : kind == 2 ? "frequency" : "point"; }

static int write_run_json(const osc_ctx *x, const char *status, const vmr_oscillate_result *res)
{
    cJSON *root = vmr_cli_json_header(x->o, "oscillate");
    cJSON_AddStringToObject(root, "config_text", x->cfgtext);
    cJSON_AddStringToObject(root, "sweep", kind_name(x->kind));
    cJSON_AddStringToObject(root, "status", status);
    cJSON_AddNumberToObject(root, "wall_seconds", vmr_cli_now() - x->t0);
    cJSON *pts = cJSON_AddArrayToObject(root, "points");
    static const char *names[] = {"pending", "running", "done", "failed"};
    for (int i = 0; i < x->n; i++) {
        cJSON *p = cJSON_CreateObject();
        char d[32];
        snprintf(d, sizeof d, "points/p%03d", i);
        cJSON_AddNumberToObject(p, "index", i);
        cJSON_AddNumberToObject(p, "amplitude", x->amp[i]);
        cJSON_AddNumberToObject(p, "omega", x->omega[i]);
        cJSON_AddStringToObject(p, "dir", d);
        cJSON_AddStringToObject(p, "state", names[x->state[i]]);
        if (res && x->state[i] == VMR_POINT_DONE) {
            cJSON_AddNumberToObject(p, "G_storage", res[i].h.G_storage);
            cJSON_AddNumberToObject(p, "G_loss", res[i].h.G_loss);
        }
        cJSON_AddItemToArray(pts, p);
    }
    int st = vmr_cli_write_json(x->run_json, root);
    cJSON_Delete(root);
    return st;
}

static int point_begin(int i, const char *pdir, vmr_oscillate_opts *po, void *user)
{
    osc_ctx *x = user;
    (void)pdir;
    write_run_json(x, "running", NULL);
    char label[96];
    snprintf(label, sizeof label, "[point %d/%d gamma0 %.3g omega %.3g]", i + 1, x->n, po->amplitude, po->omega);
    vmr_cli_segment_callbacks(&po->segment, x->show_progress, label);
    return 0;
}

static void point_end(int i, const char *pdir, int status, const vmr_oscillate_result *r, void *user)
{
    osc_ctx *x = user;
    (void)pdir;
    if (x->show_progress)
        fputc('\n', stderr);
    if (status == VMR_OK && !x->o->quiet)
        vmr_cli_note("point %d/%d (%s %g, omega %g): G' = %.5g +- %.2g, G'' = %.5g +- %.2g, tan delta %.3g, "
                     "I3/I1 %.3g (%d cycles)", i + 1, x->n, r->control == VMR_SHEAR_OSC_STRESS ? "sigma0" : "gamma0",
                     r->amplitude, r->omega, r->h.G_storage, r->h.G_storage_err, r->h.G_loss, r->h.G_loss_err,
                     r->h.tan_delta, r->h.I3_I1, r->h.cycles);
}

/* ---- plots ---- */

/* G' and G'' (and I3/I1, I5/I1) against gamma0 or omega on log axes; points
 * with a non-positive value are left out of the log plot */
static int plot_moduli(const char *out, const vmr_oscillate_result *r, int n, int kind, const char *title)
{
    double *x = malloc(4 * (size_t)(n + 1) * sizeof *x), *y = malloc(4 * (size_t)(n + 1) * sizeof *y);
    double *e = malloc(4 * (size_t)(n + 1) * sizeof *e);
    if (!x || !y || !e) {
        free(x);
        free(y);
        free(e);
        return VMR_ERR_NOMEM;
    }
    size_t cnt[4] = {0};
    for (int i = 0; i < n; i++) {
        double xv = kind == 2 ? r[i].omega : r[i].h.gamma_amp;
        double v[4] = {r[i].h.G_storage, r[i].h.G_loss, r[i].h.I3_I1, r[i].h.I5_I1};
        double ev[4] = {r[i].h.G_storage_err, r[i].h.G_loss_err, r[i].h.I3_I1_err, r[i].h.I5_I1_err};
        for (int k = 0; k < 4; k++)
            if (xv > 0 && v[k] > 0 && isfinite(v[k])) {
                size_t j = (size_t)k * (n + 1) + cnt[k]++;
                x[j] = xv;
                y[j] = v[k];
                e[j] = isfinite(ev[k]) ? ev[k] : 0.0;
            }
    }
    const char *labels[4] = {"G' (storage)", "G'' (loss)", "I#d3#u/I#d1#u", "I#d5#u/I#d1#u"};
    vmr_plot_series s[4];
    size_t ns[2] = {0, 0};
    vmr_plot_series two[2][2];
    for (int k = 0; k < 4; k++) {
        if (!cnt[k])
            continue;
        size_t o = (size_t)k * (n + 1);
        vmr_plot_series a = {x + o, y + o, e + o, cnt[k], labels[k], VMR_PLOT_LINE | VMR_PLOT_POINTS, k % 2 + 1,
                             k % 2 + 1, NULL};
        s[k] = a;
        two[k / 2][ns[k / 2]++] = a;
    }
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.xlog = sp.ylog = 1;
    sp.title = title;
    sp.xlabel = kind == 2 ? "angular frequency #gw" : "strain amplitude #gg#d0#u";
    sp.ylabel = "moduli G', G''";
    int st = VMR_OK;
    char *b = vmr_cli_path(out, "oscillate_moduli");
    if (ns[0])
        st = vmr_plot_xy(&sp, two[0], ns[0], b);
    free(b);
    if (!st && ns[1]) {
        sp.ylabel = "intensity ratios I#dn#u/I#d1#u";
        b = vmr_cli_path(out, "oscillate_nonlinear");
        st = vmr_plot_xy(&sp, two[1], ns[1], b);
        free(b);
    }
    (void)s;
    free(x);
    free(y);
    free(e);
    return st;
}

/* Lissajous-Bowditch curves of each point (at most 12, spread over the
 * sweep): the kept cycles folded by phase into 48 bins and averaged (the
 * thermal noise of one cycle hides the curve), normalised: (sigma -
 * sigma_mean) / max against gamma / max (elastic) and gdot / max (viscous) */
static int plot_lissajous(const char *out, const vmr_oscillate_result *r, int n, int kind, const char *title)
{
    enum { MAXS = 12, NB = 48 };
    vmr_plot_series el[MAXS], vi[MAXS];
    static double buf[MAXS][3][NB + 1];
    char lab[MAXS][48];
    int ns = 0, st = VMR_OK;
    int m = n < MAXS ? n : MAXS;
    for (int q = 0; q < m; q++) {
        int i = n <= MAXS ? q : (int)((double)q * (n - 1) / (MAXS - 1) + 0.5);
        char sub[64];
        snprintf(sub, sizeof sub, "points/p%03d/lissajous.csv", i);
        char *path = vmr_cli_path(out, sub);
        vmr_table *t = NULL;
        int rs = vmr_table_read(path, &t);
        free(path);
        if (rs)
            continue;
        int cp = vmr_table_column(t, "phase"), cg = vmr_table_column(t, "strain");
        int cr = vmr_table_column(t, "shear_rate"), cs = vmr_table_column(t, "sigma_xy");
        double sum[3][NB] = {{0}};
        int cnt[NB] = {0};
        for (size_t j = 0; cp >= 0 && cg >= 0 && cr >= 0 && cs >= 0 && j < vmr_table_rows(t); j++) {
            double ph, v[3];
            if (vmr_table_number(t, j, cp, 0, &ph) || vmr_table_number(t, j, cg, 0, &v[0]) ||
                vmr_table_number(t, j, cr, 0, &v[1]) || vmr_table_number(t, j, cs, 0, &v[2]))
                continue;
            int b = (int)floor(ph / 6.283185307179586 * NB);
            b = b < 0 ? 0 : b >= NB ? NB - 1 : b;
            for (int k = 0; k < 3; k++)
                sum[k][b] += v[k];
            cnt[b]++;
        }
        vmr_table_free(&t);
        size_t k = 0;
        double mean[3] = {0, 0, 0}, mx[3] = {0, 0, 0};
        for (int b = 0; b < NB; b++)
            if (cnt[b]) {
                for (int c = 0; c < 3; c++) {
                    buf[ns][c][k] = sum[c][b] / cnt[b];
                    mean[c] += buf[ns][c][k];
                }
                k++;
            }
        if (k < 4)
            continue;
        for (int c = 0; c < 3; c++)
            mean[c] /= (double)k;
        mean[1] = 0; /* the rate keeps its zero; strain and stress are taken about their means */
        for (size_t j = 0; j < k; j++)
            for (int c = 0; c < 3; c++) {
                buf[ns][c][j] -= mean[c];
                mx[c] = fmax(mx[c], fabs(buf[ns][c][j]));
            }
        if (!(mx[0] > 0 && mx[1] > 0 && mx[2] > 0))
            continue;
        for (size_t j = 0; j < k; j++)
            for (int c = 0; c < 3; c++)
                buf[ns][c][j] /= mx[c];
        for (int c = 0; c < 3; c++) /* close the loop */
            buf[ns][c][k] = buf[ns][c][0];
        k++;
        if (kind == 2)
            snprintf(lab[ns], sizeof lab[ns], "#gw = %.3g", r[i].omega);
        else
            snprintf(lab[ns], sizeof lab[ns], "#gg#d0#u = %.3g", r[i].h.gamma_amp);
        vmr_plot_series a = {buf[ns][0], buf[ns][2], NULL, k, lab[ns], VMR_PLOT_LINE, 0, 0, NULL};
        el[ns] = a;
        a.x = buf[ns][1];
        vi[ns] = a;
        ns++;
    }
    if (ns > 0) {
        vmr_plot_spec sp;
        vmr_plot_spec_default(&sp);
        char tt[256];
        snprintf(tt, sizeof tt, "%s (cycles averaged)", title);
        sp.title = tt;
        sp.legend = VMR_PLOT_LEGEND_OUTSIDE;
        sp.xmin = sp.ymin = -1.15;
        sp.xmax = sp.ymax = 1.15;
        sp.xlabel = "#gg / #gg#dmax#u";
        sp.ylabel = "(#gs - #gs#dmean#u) / max";
        char *b = vmr_cli_path(out, "oscillate_lissajous_elastic");
        st = vmr_plot_xy(&sp, el, (size_t)ns, b);
        free(b);
        if (!st) {
            sp.xlabel = "#gg#u#(729)#d / #gg#u#(729)#d#dmax#u";
            b = vmr_cli_path(out, "oscillate_lissajous_viscous");
            st = vmr_plot_xy(&sp, vi, (size_t)ns, b);
            free(b);
        }
    }
    return st;
}

int vmr_cli_oscillate(int argc, char **argv)
{
    int nargc = 0, nowned = 0;
    char **owned = NULL;
    char **nargv = rewrite_args(argc, argv, &nargc, &owned, &nowned);
    if (!nargv)
        return nargc < 0 ? VMR_EXIT_USAGE : VMR_EXIT_FAIL;
    run_opts o;
    int r = vmr_cli_opts_parse(nargc, nargv, &o, VMR_CLI_OPT_FROM, oscillate_help);
    int rc = VMR_EXIT_OK;
    char *cfgtext = NULL, *prep = NULL, *rj = NULL;
    double *amp = NULL, *om = NULL;
    int *state = NULL;
    vmr_oscillate_result *res = NULL;
    vmr_sim *base = NULL;
    if (r >= 0) {
        rc = r;
        goto out;
    }
    vmr_cli_install_log(o.quiet);
    const vmr_cli_config *c = &o.cfg;
    if (c->os_amplitudes.n > 0 && c->os_frequencies.n > 0) {
        vmr_cli_error("oscillate.amplitudes and oscillate.frequencies are both set: a sweep is over one of them "
                      "(the other is shear.frequency or shear.amplitude)");
        rc = VMR_EXIT_USAGE;
        goto out;
    }
    int kind = c->os_amplitudes.n > 0 ? 1 : c->os_frequencies.n > 0 ? 2 : 0;
    int n = kind == 1 ? c->os_amplitudes.n : kind == 2 ? c->os_frequencies.n : 1;
    amp = malloc((size_t)n * sizeof *amp);
    om = malloc((size_t)n * sizeof *om);
    state = calloc((size_t)n, sizeof *state);
    res = calloc((size_t)n, sizeof *res);
    if (!amp || !om || !state || !res) {
        vmr_cli_error("out of memory");
        rc = VMR_EXIT_FAIL;
        goto out;
    }
    for (int i = 0; i < n; i++) {
        amp[i] = kind == 1 ? c->os_amplitudes.v[i] : c->p.osc_amplitude;
        om[i] = kind == 2 ? c->os_frequencies.v[i] : c->p.osc_frequency;
    }
    vmr_oscillate_opts oo;
    vmr_oscillate_opts_default(&oo);
    oo.control = c->os_control;
    oo.cycles = c->os_cycles;
    oo.transient_cycles = c->os_transient;
    oo.samples_per_cycle = c->os_samples;
    oo.nmax = c->os_harmonics;
    cfgtext = vmr_cli_config_text(c);
    oo.segment = vmr_cli_segment_opts(&o, cfgtext);
    /* every point before any work */
    for (int i = 0; i < n; i++) {
        vmr_oscillate_opts po = oo;
        po.amplitude = amp[i];
        po.omega = om[i];
        if (vmr_oscillate_check(&c->p, &po) != 0) {
            vmr_cli_error("%s (%s %d of %d); no point was run", vmr_error_detail(),
                          kind == 1 ? "oscillate.amplitudes entry" : kind == 2 ? "oscillate.frequencies entry"
                                                                               : "shear.amplitude, shear.frequency",
                          i + 1, n);
            rc = VMR_EXIT_USAGE;
            goto out;
        }
    }
    if (o.force && o.from && vmr_cli_outdir_holds(o.out, o.from)) {
        vmr_cli_error("--from %s is among the outputs that --force deletes from %s; copy it elsewhere first",
                      o.from, o.out);
        rc = VMR_EXIT_USAGE;
        goto out;
    }
    static const char *const own[] = {"run.json",
                                      "oscillate.csv",
                                      "oscillate_moduli.png",
                                      "oscillate_moduli.svg",
                                      "oscillate_nonlinear.png",
                                      "oscillate_nonlinear.svg",
                                      "oscillate_lissajous_elastic.png",
                                      "oscillate_lissajous_elastic.svg",
                                      "oscillate_lissajous_viscous.png",
                                      "oscillate_lissajous_viscous.svg",
                                      "prepared.state",
                                      "points",
                                      NULL};
    if ((rc = vmr_cli_open_out(&o, VMR_OUTDIR_CONTINUE, own)) != 0)
        goto out;
    rj = vmr_cli_path(o.out, "run.json");
    if (vmr_cli_same_config(rj, cfgtext, NULL) < 0) {
        vmr_cli_error("%s holds an oscillation with another configuration; nothing was changed. Choose another "
                      "--out, or --force to delete it and start over", o.out);
        rc = VMR_EXIT_USAGE;
        goto out;
    }
    prep = vmr_cli_path(o.out, "prepared.state");
    vmr_cli_install_signals();
    if ((rc = vmr_cli_starting_state(&o, prep, &base, NULL, NULL, NULL)) != 0)
        goto out;
    osc_ctx x = {&o, rj, cfgtext, amp, om, state, n, kind, vmr_cli_show_progress(&o), vmr_cli_now()};
    vmr_oscillate_hooks hk = {point_begin, point_end, &x};
    int st = vmr_oscillate_sweep(base, o.out, &oo, amp, om, n, &hk, res, state);
    int refused = 0;
    for (int i = 0; i < n; i++)
        refused |= res[i].refused;
    rc = vmr_cli_segment_status(st, refused);
    if (rc == VMR_EXIT_OK) {
        char *csv = vmr_cli_path(o.out, "oscillate.csv");
        st = vmr_oscillate_csv(csv, res, n);
        free(csv);
        if (st) {
            vmr_cli_lib_error("writing oscillate.csv", st);
            rc = VMR_EXIT_FAIL;
        } else {
            char title[160];
            snprintf(title, sizeof title, "p#d0#u = %g, T = %g, N = %d, %s sweep", c->p.p0, c->p.T, c->p.N,
                     kind == 2 ? "frequency" : "amplitude");
            int ps = plot_moduli(o.out, res, n, kind, title);
            if (!ps)
                ps = plot_lissajous(o.out, res, n, kind, title);
            if (vmr_cli_optional_output(ps, "plots of the oscillation") != 0)
                rc = VMR_EXIT_FAIL;
        }
        if (rc == VMR_EXIT_OK && !o.quiet)
            vmr_cli_note("%s of %d point%s written to %s/oscillate.csv (plots: oscillate_moduli.png, "
                         "oscillate_lissajous_elastic.png, ...)", kind ? "sweep" : "oscillation", n, n > 1 ? "s" : "",
                         o.out);
    } else if (rc == VMR_EXIT_INTERRUPTED) {
        vmr_cli_note("interrupted; run the same command again to continue");
    }
    write_run_json(&x, rc == VMR_EXIT_OK ? "done" : rc == VMR_EXIT_INTERRUPTED ? "interrupted" : "failed", res);
out:
    vmr_sim_free(&base);
    free(amp);
    free(om);
    free(state);
    free(res);
    free(prep);
    free(rj);
    free(cfgtext);
    for (int i = 0; i < nowned; i++)
        free(owned[i]);
    free(owned);
    free(nargv);
    return rc;
}
