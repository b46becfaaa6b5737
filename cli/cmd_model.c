/* `vmrheo model ...`: predictions of the constitutive model (docs/model.md). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "cli_model.h"
#include "vmrheo/model.h"
#include "vmrheo/plot.h"

/* ------------------------------------------------------------------ */
/* Options common to the model subcommands                             */
/* ------------------------------------------------------------------ */

#define MAX_LIST 64

typedef struct common {
    vmr_cli_model_sources src;
    const char *out;
    int no_plot;
    int help;
} common;

/* Every argument: a common option or one of the n options of defs. Returns
 * -1 to go on, VMR_EXIT_OK after printing the help asked for, or another
 * status after a message. */
static int parse_options(common *c, int argc, char **argv, const vmr_cli_model_optdef *defs,
                         size_t n, void (*help)(void))
{
    vmr_cli_model_optdef all[16];
    const vmr_cli_model_optdef common_defs[] = {
        {"--help", VMR_CLI_MODEL_FLAG, &c->help, 0, NULL},
        {"--no-plot", VMR_CLI_MODEL_FLAG, &c->no_plot, 0, NULL},
        {"--out", VMR_CLI_MODEL_TEXT, &c->out, 0, NULL},
    };
    const size_t nc = sizeof common_defs / sizeof common_defs[0];
    if (n + nc > sizeof all / sizeof all[0])
        return vmr_cli_model_bad_input("internal: too many options");
    memcpy(all, common_defs, sizeof common_defs);
    if (n)
        memcpy(all + nc, defs, n * sizeof *defs);
    int r = vmr_cli_model_parse(argc, argv, all, n + nc, &c->src, NULL);
    if (r != VMR_EXIT_OK)
        return r;
    if (c->help) {
        help();
        return VMR_EXIT_OK;
    }
    return -1;
}

/* Plot next to the CSV file: OUT-without-.csv + suffix. */
static int plot_out(const common *c, const char *suffix, const vmr_plot_spec *sp,
                    const vmr_plot_series *ser, size_t n)
{
    char base[4096];
    vmr_cli_model_plot_base(c->out, base, sizeof base);
    return vmr_cli_model_plot(base, suffix, sp, ser, n);
}

static const char common_help[] =
    "  --params FILE         read the [model] section of an INI parameter file (repeatable;\n"
    "                        e.g. the file written by 'vmrheo fit')\n"
    "  --set model.KEY=VALUE\n"
    "                        override one model constant (repeatable, applied after --params);\n"
    "                        keys: A alpha p0m C B n c a b pstar sigma_star kappa delta beta\n"
    "                        f_form (pstar/sigma_star accept 'none'; f_form: exp tanh hill erf)\n"
    "  --out FILE            output CSV (plots FILE-without-.csv.png/.svg next to it)\n"
    "  --no-plot             do not write the PNG and SVG plots\n"
    "  -h, --help            show this help\n";

/* ------------------------------------------------------------------ */
/* flowcurve                                                           */
/* ------------------------------------------------------------------ */

static void flowcurve_help(void)
{
    printf("usage: vmrheo model flowcurve --p0 P[,P...] [--T T[,T...]] [options]\n"
           "Stress-controlled flow curve gdot(sigma) of the model. Prints one line\n"
           "'class=DST|CST|Newtonian G_max=VALUE' per curve (prefixed by 'p0=.. T=..' when\n"
           "several curves are asked for).\n"
           "  --p0 LIST             target shape index, or a comma-separated list (required)\n"
           "  --T LIST              temperature(s) (default 2e-4); one value or one per p0\n"
           "  --sigma-min S         smallest stress (default 1e-5)\n"
           "  --sigma-max S         largest stress (default 1)\n"
           "  --points N            stresses, log-spaced (default 200)\n"
           "CSV columns: sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T (default out model_flowcurve.csv)\n"
           "%s",
           common_help);
}

static int cmd_flowcurve(int argc, char **argv)
{
    common c = {.out = "model_flowcurve.csv"};
    double p0s[MAX_LIST], Ts[MAX_LIST] = {2e-4};
    size_t np0 = 0, nT = 1, npts = 200;
    double smin = 1e-5, smax = 1.0;
    const vmr_cli_model_optdef defs[] = {
        {"--p0", VMR_CLI_MODEL_LIST, p0s, MAX_LIST, &np0},
        {"--T", VMR_CLI_MODEL_LIST, Ts, MAX_LIST, &nT},
        {"--sigma-min", VMR_CLI_MODEL_NUMBER, &smin, 0, NULL},
        {"--sigma-max", VMR_CLI_MODEL_NUMBER, &smax, 0, NULL},
        {"--points", VMR_CLI_MODEL_COUNT, &npts, 2, NULL},
    };
    int r = parse_options(&c, argc, argv, defs, 5, flowcurve_help);
    if (r >= 0)
        return r;
    if (np0 == 0)
        return vmr_cli_model_bad_input("--p0 is required");
    if (nT != 1 && nT != np0)
        return vmr_cli_model_bad_input("give one --T or one per p0 (%zu p0, %zu T)", np0,
                                   nT);
    if (!(smin > 0 && smax > smin))
        return vmr_cli_model_bad_input("need 0 < --sigma-min < --sigma-max");
    vmr_model_params p;
    if ((r = vmr_cli_model_load(&c.src, &p)) != VMR_EXIT_OK)
        return r;
    size_t ncurve = np0;
    double *sig = malloc(npts * sizeof *sig);
    vmr_model_point *pts = malloc(ncurve * npts * sizeof *pts);
    double *gx = malloc(ncurve * npts * sizeof *gx);
    double *sy = malloc(ncurve * npts * sizeof *sy);
    double *bl = malloc(2 * npts * sizeof *bl);
    char *txt = NULL;
    int ret = VMR_EXIT_OK;
    if (!sig || !pts || !gx || !sy || !bl) {
        vmr_cli_error("out of memory");
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    vmr_model_log_grid(smin, smax, npts, sig);
    for (size_t k = 0; k < ncurve; k++) {
        double T = Ts[nT == 1 ? 0 : k];
        int rc = vmr_model_flowcurve_stress(&p, p0s[k], T, sig, npts, pts + k * npts);
        if (rc) {
            ret = vmr_cli_model_report("flow curve", rc);
            goto done;
        }
        vmr_model_class_info ci;
        rc = vmr_model_classify(&p, p0s[k], T, &ci);
        if (rc) {
            ret = vmr_cli_model_report("classification", rc);
            goto done;
        }
        if (ncurve > 1)
            printf("p0=%.10g T=%.10g ", p0s[k], T);
        printf("class=%s G_max=%.10g\n", vmr_model_class_name(ci.cls), ci.G_max);
    }
    /* One CSV for all curves: rows of each curve in increasing sigma. */
    size_t cap = ncurve * npts * 160 + 128, len = 0;
    txt = malloc(cap);
    if (!txt) {
        ret = VMR_EXIT_FAIL;
        goto done;
    }
    len += (size_t)snprintf(txt + len, cap - len, "sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T\n");
    for (size_t k = 0; k < ncurve; k++) {
        double T = Ts[nT == 1 ? 0 : k];
        for (size_t i = 0; i < npts; i++) {
            const vmr_model_point *q = &pts[k * npts + i];
            len += (size_t)snprintf(txt + len, cap - len,
                                    "%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", q->sigma,
                                    q->gdot, q->eta, q->f, q->dlog, p0s[k], T);
        }
    }
    int rc = vmr_model_write_file(c.out, txt, len);
    if (rc) {
        ret = vmr_cli_model_report("writing the CSV", rc);
        goto done;
    }
    if (c.no_plot)
        goto done;
    vmr_plot_series ser[MAX_LIST + 2];
    char labels[MAX_LIST][64];
    size_t ns = 0;
    for (size_t k = 0; k < ncurve; k++) {
        for (size_t i = 0; i < npts; i++) {
            gx[k * npts + i] = pts[k * npts + i].gdot;
            sy[k * npts + i] = pts[k * npts + i].sigma;
        }
        vmr_cli_model_curve_label(labels[k], sizeof labels[k], p0s[k], Ts[nT == 1 ? 0 : k]);
        ser[ns++] = (vmr_plot_series){gx + k * npts, sy + k * npts, NULL, npts, labels[k],
                                      VMR_PLOT_LINE, 0, 0, NULL};
    }
    /* The plotted rates: where the curves differ (vmr_model_gdot_window,
     * one decade below the first flowing rate), not down to the 1e-131 of an
     * unstable branch; the CSV keeps every point. */
    double wlo = NAN, whi = NAN;
    if (vmr_model_gdot_window(pts, ncurve, npts, 1.0, &wlo, &whi) != VMR_OK)
        wlo = whi = NAN;
    if (ncurve == 1) {
        /* The two branches show between which limits the curve turns. */
        double T = Ts[0], glo = INFINITY, ghi = 0;
        for (size_t i = 0; i < npts; i++) {
            double g = pts[i].gdot;
            if (g > 0 && g < glo)
                glo = g;
            if (g > ghi)
                ghi = g;
        }
        if (isfinite(wlo) && wlo > glo)
            glo = wlo;
        double *bx = sig; /* the stress grid is no longer needed */
        if (ghi > glo)
            vmr_model_log_grid(glo, ghi, npts, bx);
        else
            for (size_t i = 0; i < npts; i++)
                bx[i] = NAN;
        for (size_t i = 0; i < npts; i++) {
            bl[i] = vmr_model_sigma_liquid(&p, p0s[0], bx[i]);
            bl[npts + i] = vmr_model_sigma_solid(&p, p0s[0], T, bx[i]);
        }
        ser[ns++] = (vmr_plot_series){bx, bl, NULL, npts, "liquid branch \xcf\x83\xe2\x82\x97",
                                      VMR_PLOT_DASHED, 9, 0, NULL};
        ser[ns++] = (vmr_plot_series){bx, bl + npts, NULL, npts, "solid branch \xcf\x83\xe2\x82\x9b",
                                      VMR_PLOT_DASHED, 10, 0, NULL};
    }
    vmr_plot_spec sp;
    vmr_cli_model_flow_spec(&sp, "model flow curve (stress control)");
    sp.ymin = smin;
    sp.ymax = smax;
    sp.xmin = wlo;
    sp.xmax = whi;
    ret = plot_out(&c, "", &sp, ser, ns);
done:
    free(sig);
    free(pts);
    free(gx);
    free(sy);
    free(bl);
    free(txt);
    return ret;
}

/* ------------------------------------------------------------------ */
/* ratecurve                                                           */
/* ------------------------------------------------------------------ */

static void ratecurve_help(void)
{
    printf("usage: vmrheo model ratecurve --p0 P [--T T] [options]\n"
           "Rate-controlled prediction: every stress solution at each rate, with the\n"
           "stress followed by an increasing and a decreasing rate ramp (hysteresis).\n"
           "Prints 'class=... G_max=... n_turn=K' and one 'turn sigma=.. gdot=..' line per\n"
           "turning point.\n"
           "  --p0 P                target shape index (required)\n"
           "  --T T                 temperature (default 2e-4)\n"
           "  --gdot-min G          smallest rate (default 1e-6)\n"
           "  --gdot-max G          largest rate (default 1)\n"
           "  --points N            rates, log-spaced (default 200)\n"
           "CSV columns: gdot,sigma_up,sigma_down,n_sol,sigma_1,stable_1,...,p0,T\n"
           "(default out model_ratecurve.csv)\n"
           "%s",
           common_help);
}

static int cmd_ratecurve(int argc, char **argv)
{
    common c = {.out = "model_ratecurve.csv"};
    double p0 = NAN, T = 2e-4, gmin = 1e-6, gmax = 1.0;
    size_t npts = 200;
    const vmr_cli_model_optdef defs[] = {
        {"--p0", VMR_CLI_MODEL_NUMBER, &p0, 0, NULL},
        {"--T", VMR_CLI_MODEL_NUMBER, &T, 0, NULL},
        {"--gdot-min", VMR_CLI_MODEL_NUMBER, &gmin, 0, NULL},
        {"--gdot-max", VMR_CLI_MODEL_NUMBER, &gmax, 0, NULL},
        {"--points", VMR_CLI_MODEL_COUNT, &npts, 2, NULL},
    };
    int r = parse_options(&c, argc, argv, defs, 5, ratecurve_help);
    if (r >= 0)
        return r;
    if (isnan(p0))
        return vmr_cli_model_bad_input("--p0 is required");
    if (!(gmin > 0 && gmax > gmin))
        return vmr_cli_model_bad_input("need 0 < --gdot-min < --gdot-max");
    vmr_model_params p;
    if ((r = vmr_cli_model_load(&c.src, &p)) != VMR_EXIT_OK)
        return r;
    double *g = malloc(npts * sizeof *g);
    if (!g)
        return VMR_EXIT_FAIL;
    vmr_model_log_grid(gmin, gmax, npts, g);
    vmr_model_ratecurve *rcv = NULL;
    int rc = vmr_model_flowcurve_rate(&p, p0, T, g, npts, &rcv);
    if (rc) {
        free(g);
        return vmr_cli_model_report("rate curve", rc);
    }
    vmr_model_class_info ci;
    rc = vmr_model_classify(&p, p0, T, &ci);
    int ret = VMR_EXIT_OK;
    if (rc) {
        ret = vmr_cli_model_report("classification", rc);
        goto done;
    }
    printf("class=%s G_max=%.10g n_turn=%zu\n", vmr_model_class_name(ci.cls), ci.G_max,
           ci.n_turn);
    for (size_t k = 0; k < ci.n_turn; k++)
        printf("turn sigma=%.10g gdot=%.10g\n", ci.sigma_turn[k], ci.gdot_turn[k]);
    rc = vmr_model_ratecurve_write_csv(c.out, p0, T, rcv);
    if (rc) {
        ret = vmr_cli_model_report("writing the CSV", rc);
        goto done;
    }
    if (!c.no_plot) {
        size_t m = rcv->max_sol;
        double *pbuf = malloc(4 * npts * m * sizeof *pbuf);
        if (!pbuf) {
            ret = VMR_EXIT_FAIL;
            goto done;
        }
        double *gs = pbuf, *st = pbuf + npts * m, *gu = pbuf + 2 * npts * m,
               *un = pbuf + 3 * npts * m;
        size_t nst = 0, nun = 0;
        for (size_t i = 0; i < npts; i++)
            for (size_t k = 0; k < rcv->nsol[i]; k++) {
                double s = rcv->sigma[i * m + k];
                if (rcv->stable[i * m + k]) {
                    gs[nst] = g[i];
                    st[nst++] = s;
                } else {
                    gu[nun] = g[i];
                    un[nun++] = s;
                }
            }
        vmr_plot_series ser[4] = {
            {g, rcv->sigma_up, NULL, npts, "increasing rate ramp", VMR_PLOT_LINE, 3, 0, NULL},
            {g, rcv->sigma_down, NULL, npts, "decreasing rate ramp", VMR_PLOT_DASHED, 2, 0, NULL},
            {gs, st, NULL, nst, "stable solutions", VMR_PLOT_POINTS, 1, 5, NULL},
            {gu, un, NULL, nun, "unstable solutions", VMR_PLOT_POINTS, 9, 8, NULL},
        };
        vmr_plot_spec sp;
        vmr_cli_model_flow_spec(&sp, "model flow curve (rate control)");
        ret = plot_out(&c, "", &sp, ser, 4);
        free(pbuf);
    }
done:
    vmr_model_ratecurve_free(&rcv);
    free(g);
    return ret;
}

/* ------------------------------------------------------------------ */
/* dst                                                                 */
/* ------------------------------------------------------------------ */

static void dst_help(void)
{
    printf("usage: vmrheo model dst [--T T] [options]\n"
           "DST region in the (p0, sigma) plane: the two turning stresses of gdot(sigma)\n"
           "at each p0 and the stress jumps of rate ramps. Prints 'p0_c=.. sigma_c=..', the\n"
           "p0 where the turning stresses merge and DST gives way to CST.\n"
           "  --T T                 temperature (default 2e-4)\n"
           "  --p0-min P            smallest p0 (default p0m + 0.001)\n"
           "  --p0-max P            largest p0 (default p0*(T))\n"
           "  --points N            p0 values (default 100)\n"
           "CSV columns: p0,T,dst,sigma_lo,sigma_hi,gdot_lo,gdot_hi,sigma_up_to,\n"
           "sigma_down_to,delta_sigma,delta_sigma_down (default out model_dst.csv);\n"
           "plots: OUT.png/.svg (region) and OUT_jump.png/.svg (delta_sigma)\n"
           "%s",
           common_help);
}

static int cmd_dst(int argc, char **argv)
{
    common c = {.out = "model_dst.csv"};
    double T = 2e-4, pmin = NAN, pmax = NAN;
    size_t npts = 100;
    const vmr_cli_model_optdef defs[] = {
        {"--T", VMR_CLI_MODEL_NUMBER, &T, 0, NULL},
        {"--p0-min", VMR_CLI_MODEL_NUMBER, &pmin, 0, NULL},
        {"--p0-max", VMR_CLI_MODEL_NUMBER, &pmax, 0, NULL},
        {"--points", VMR_CLI_MODEL_COUNT, &npts, 2, NULL},
    };
    int r = parse_options(&c, argc, argv, defs, 4, dst_help);
    if (r >= 0)
        return r;
    vmr_model_params p;
    if ((r = vmr_cli_model_load(&c.src, &p)) != VMR_EXIT_OK)
        return r;
    if (!(T >= 0))
        return vmr_cli_model_bad_input("--T must be >= 0");
    if (isnan(pmin))
        pmin = p.p0m + 1e-3;
    if (isnan(pmax))
        pmax = vmr_model_pstar(&p, T);
    if (!(pmax > pmin))
        return vmr_cli_model_bad_input("empty p0 range [%g, %g]", pmin, pmax);
    vmr_model_dst *d = calloc(npts, sizeof *d);
    double *buf = malloc(5 * (npts + 1) * sizeof *buf);
    if (!d || !buf) {
        free(d);
        free(buf);
        return VMR_EXIT_FAIL;
    }
    int ret = VMR_EXIT_OK;
    for (size_t i = 0; i < npts && ret == 0; i++) {
        double p0 = pmin + (pmax - pmin) * (double)i / (double)(npts - 1);
        int rc = vmr_model_dst_at(&p, p0, T, &d[i]);
        if (rc)
            ret = vmr_cli_model_report("DST region", rc);
    }
    double pc = NAN, sc = NAN;
    if (ret == 0) {
        int rc = vmr_model_dst_end(&p, T, pmin, pmax, &pc, &sc);
        if (rc == VMR_OK)
            printf("p0_c=%.10g sigma_c=%.10g\n", pc, sc);
        else if (rc == VMR_ERR_NOTFOUND)
            printf("p0_c=nan sigma_c=nan\n");
        else
            ret = vmr_cli_model_report("DST-CST boundary", rc);
    }
    if (ret == 0) {
        int rc = vmr_model_dst_write_csv(c.out, d, npts);
        if (rc)
            ret = vmr_cli_model_report("writing the CSV", rc);
    }
    if (ret == 0 && !c.no_plot) {
        size_t m = npts + 1;
        double *x = buf, *lo = buf + m, *hi = buf + 2 * m, *ju = buf + 3 * m, *jd = buf + 4 * m;
        /* The merge point (p0_c, sigma_c) closes the region between grid points. */
        size_t k = 0;
        for (size_t i = 0; i < npts; i++) {
            if (isfinite(pc) && k == i && d[i].p0 > pc) {
                x[k] = pc;
                lo[k] = hi[k] = sc;
                ju[k] = jd[k] = 0.0;
                k++;
            }
            x[k] = d[i].p0;
            lo[k] = d[i].sigma_lo;
            hi[k] = d[i].sigma_hi;
            ju[k] = d[i].delta_sigma;
            jd[k] = d[i].delta_sigma_down;
            k++;
        }
        npts = k;
        vmr_plot_series ser[2] = {
            {x, lo, NULL, npts, "\xcf\x83_lo (end of the liquid branch)", VMR_PLOT_LINE, 0, 0, NULL},
            {x, hi, NULL, npts, "\xcf\x83_hi (start of the solid branch)", VMR_PLOT_LINE, 0, 0, NULL},
        };
        vmr_plot_spec sp;
        vmr_cli_model_spec(&sp, 0, 1, "p\xe2\x82\x80", "turning stress \xcf\x83",
                           "DST region (between the lines)", VMR_PLOT_LEGEND_TOP_RIGHT);
        ret = plot_out(&c, "", &sp, ser, 2);
        if (ret == 0) {
            vmr_plot_series s2[2] = {
                {x, ju, NULL, npts, "\xce\x94\xcf\x83, increasing rate ramp", VMR_PLOT_LINE, 0, 0, NULL},
                {x, jd, NULL, npts, "\xce\x94\xcf\x83, decreasing rate ramp", VMR_PLOT_DASHED, 0, 0, NULL},
            };
            sp.ylog = 0;
            sp.ylabel = "stress jump \xce\x94\xcf\x83";
            sp.title = "stress jump across DST";
            ret = plot_out(&c, "_jump", &sp, s2, 2);
        }
    }
    free(d);
    free(buf);
    return ret;
}

/* ------------------------------------------------------------------ */
/* phase                                                               */
/* ------------------------------------------------------------------ */

static void phase_help(void)
{
    printf("usage: vmrheo model phase [options]\n"
           "Phase diagram in the (T, p0) plane: G_max and class on a grid (T log-spaced),\n"
           "with the DST-CST and CST-Newtonian boundaries. Prints 'Tc=..' (p0*(Tc) = p0m)\n"
           "and the computing time.\n"
           "  --T-min T             smallest T (default 1e-6)\n"
           "  --T-max T             largest T (default 0.1)\n"
           "  --nT N                temperatures (default 200)\n"
           "  --p0-min P            smallest p0 (default 3.75)\n"
           "  --p0-max P            largest p0 (default 4.1)\n"
           "  --np0 N               p0 values (default 200)\n"
           "CSV columns: T,p0,G_max,class (default out model_phase.csv); boundaries in\n"
           "OUT_boundaries.csv (T,p0_dst_cst,p0_cst_newtonian,Tc); heat map OUT.png/.svg\n"
           "%s",
           common_help);
}

static int cmd_phase(int argc, char **argv)
{
    common c = {.out = "model_phase.csv"};
    vmr_model_phase_spec spec;
    vmr_model_phase_spec_default(&spec);
    const vmr_cli_model_optdef defs[] = {
        {"--T-min", VMR_CLI_MODEL_NUMBER, &spec.T_min, 0, NULL},
        {"--T-max", VMR_CLI_MODEL_NUMBER, &spec.T_max, 0, NULL},
        {"--nT", VMR_CLI_MODEL_COUNT, &spec.nT, 1, NULL},
        {"--p0-min", VMR_CLI_MODEL_NUMBER, &spec.p0_min, 0, NULL},
        {"--p0-max", VMR_CLI_MODEL_NUMBER, &spec.p0_max, 0, NULL},
        {"--np0", VMR_CLI_MODEL_COUNT, &spec.np0, 1, NULL},
    };
    int r = parse_options(&c, argc, argv, defs, 6, phase_help);
    if (r >= 0)
        return r;
    vmr_model_params p;
    if ((r = vmr_cli_model_load(&c.src, &p)) != VMR_EXIT_OK)
        return r;
    vmr_model_phase *ph = NULL;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = vmr_model_phase_diagram(&p, &spec, &ph);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (rc)
        return vmr_cli_model_report("phase diagram", rc);
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("Tc=%.10g\n", ph->Tc);
    printf("time=%.3f s for %zu x %zu points\n", secs, ph->nT, ph->np0);
    int ret = VMR_EXIT_OK;
    char base[4096], bpath[4200];
    vmr_cli_model_plot_base(c.out, base, sizeof base);
    snprintf(bpath, sizeof bpath, "%s_boundaries.csv", base);
    rc = vmr_model_phase_write_csv(c.out, ph);
    if (rc == VMR_OK)
        rc = vmr_model_phase_write_boundaries_csv(bpath, ph);
    if (rc)
        ret = vmr_cli_model_report("writing the CSV", rc);
    if (ret == 0 && !c.no_plot) {
        size_t nT = ph->nT;
        double *buf = malloc((6 * nT + 4) * sizeof *buf);
        if (!buf) {
            vmr_model_phase_free(&ph);
            return VMR_EXIT_FAIL;
        }
        double *pd = buf, *pc = buf + nT, *ps = buf + 2 * nT, *tt = buf + 3 * nT;
        double *tcx = buf + 6 * nT, *tcy = tcx + 2;
        for (size_t i = 0; i < nT; i++) {
            pd[i] = ph->p0_dst[i];
            pc[i] = ph->p0_cst[i];
            ps[i] = vmr_model_pstar(&p, ph->T[i]);
            tt[i] = ph->T[i];
        }
        tcx[0] = spec.p0_min;
        tcx[1] = spec.p0_max;
        tcy[0] = tcy[1] = ph->Tc;
        vmr_plot_series lines[3] = {
            {pd, tt, NULL, nT, "DST-CST", VMR_PLOT_DASHED, 4, 0, NULL},
            {pc, tt, NULL, nT, "CST-Newtonian", VMR_PLOT_LINE, 1, 0, NULL},
            {tcx, tcy, NULL, isfinite(ph->Tc) ? 2 : 0, "T\xe1\xb6\x9c", VMR_PLOT_DASHED, 3, 0, NULL},
        };
        vmr_plot_map map = {ph->p0, ph->T, ph->G_max, ph->np0, ph->nT, 0.3, 100.0, 1,
                            "G_max (DST: top colour)"};
        vmr_plot_spec sp;
        vmr_cli_model_spec(&sp, 0, 1, "p\xe2\x82\x80", "T", "model phase diagram",
                           VMR_PLOT_LEGEND_TOP_RIGHT);
        rc = vmr_plot_heatmap(&sp, &map, lines, 3, base);
        if (rc)
            ret = vmr_cli_model_report("plot", rc);
        free(buf);
    }
    vmr_model_phase_free(&ph);
    return ret;
}

/* ------------------------------------------------------------------ */
/* params, tc                                                          */
/* ------------------------------------------------------------------ */

/* The commands with only the common options: parse, load the constants, act. */
static int run_simple(int argc, char **argv, void (*help)(void),
                      int (*act)(const common *c, const vmr_model_params *p))
{
    common c = {.out = NULL};
    int r = parse_options(&c, argc, argv, NULL, 0, help);
    if (r >= 0)
        return r;
    vmr_model_params p;
    if ((r = vmr_cli_model_load(&c.src, &p)) != VMR_EXIT_OK)
        return r;
    return act(&c, &p);
}

static void params_help(void)
{
    printf("usage: vmrheo model params [--params FILE] [--set model.KEY=VALUE]... [--out FILE]\n"
           "Write the effective parameter file (INI, [model] section) to FILE, or print it.\n"
           "%s",
           common_help);
}

static int params_act(const common *c, const vmr_model_params *p)
{
    if (c->out) {
        int rc = vmr_model_params_write(p, c->out);
        return rc ? vmr_cli_model_report("writing", rc) : VMR_EXIT_OK;
    }
    printf("[model]\n");
    char val[64];
    for (size_t i = 0; vmr_model_param_key(i); i++) {
        vmr_model_params_get(p, vmr_model_param_key(i), val, sizeof val);
        printf("%s = %s\n", vmr_model_param_key(i), val);
    }
    return VMR_EXIT_OK;
}

static int cmd_params(int argc, char **argv)
{
    return run_simple(argc, argv, params_help, params_act);
}

static void tc_help(void)
{
    printf("usage: vmrheo model tc [--params FILE] [--set model.KEY=VALUE]...\n"
           "Print 'Tc=..', the temperature where p0*(Tc) = p0m.\n%s",
           common_help);
}

static int tc_act(const common *c, const vmr_model_params *p)
{
    double Tc;
    int rc = vmr_model_Tc(p, &Tc);
    if (rc)
        return vmr_cli_model_report("T^c", rc);
    printf("Tc=%.10g\n", Tc);
    return VMR_EXIT_OK;
}

static int cmd_tc(int argc, char **argv)
{
    return run_simple(argc, argv, tc_help, tc_act);
}

static void model_help(void)
{
    printf("usage: vmrheo model COMMAND [options]   (COMMAND --help for details)\n"
           "Constitutive model of discontinuous shear thickening (docs/model.md).\n"
           "commands:\n"
           "  flowcurve   stress-controlled flow curve, class and G_max\n"
           "  ratecurve   rate-controlled solutions and ramp branches\n"
           "  dst         DST region in the (p0, sigma) plane and stress jumps\n"
           "  phase       (T, p0) phase diagram of G_max with boundaries and Tc\n"
           "  tc          temperature where shear thickening disappears\n"
           "  params      print or write the effective parameter file\n");
}

int vmr_cli_model(int argc, char **argv)
{
    static const struct {
        const char *name;
        const char *full; /* the command in messages */
        int (*run)(int argc, char **argv);
    } cmds[] = {
        {"flowcurve", "model flowcurve", cmd_flowcurve},
        {"ratecurve", "model ratecurve", cmd_ratecurve},
        {"dst", "model dst", cmd_dst},
        {"phase", "model phase", cmd_phase},
        {"tc", "model tc", cmd_tc},
        {"params", "model params", cmd_params},
    };
    if (vmr_cli_model_wants_help(argc, argv)) {
        model_help();
        return argc < 2 ? VMR_EXIT_USAGE : VMR_EXIT_OK;
    }
    for (size_t k = 0; k < sizeof cmds / sizeof cmds[0]; k++)
        if (strcmp(argv[1], cmds[k].name) == 0) {
            vmr_cli_set_command(cmds[k].full);
            return cmds[k].run(argc - 1, argv + 1);
        }
    vmr_cli_error("unknown command '%s' (see vmrheo model --help)", argv[1]);
    return VMR_EXIT_USAGE;
}
