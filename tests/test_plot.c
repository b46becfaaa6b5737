/* Tests of the PLplot layer: PNG and SVG files, sizes, repeated calls,
 * heat maps, and errors that must not end the process. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "vmrheo/model.h"
#include "vmrheo/plot.h"

/* Under -fsanitize=address, fontconfig and cairo (used by PLplot's cairo
 * driver) keep process-lifetime caches that LeakSanitizer reports as leaks. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig\nleak:libcairo\nleak:libpango\nleak:libglib\n"
           "leak:libgobject\nleak:libharfbuzz\nleak:libfreetype\nleak:libpixman\n";
}

/* Width and height from the IHDR chunk; 0 if the file is not a PNG. */
static int png_size(const char *path, unsigned *w, unsigned *h)
{
    unsigned char b[24];
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    size_t n = fread(b, 1, sizeof b, fp);
    fclose(fp);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n < 24 || memcmp(b, sig, 8) != 0 || memcmp(b + 12, "IHDR", 4) != 0)
        return 0;
    *w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    *h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    return 1;
}

static int is_svg(const char *path)
{
    char buf[512] = "";
    FILE *fp = fopen(path, "r");
    if (!fp)
        return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    return strstr(buf, "<svg") != NULL;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* The figure at BASE: BASE.png a PNG of w x h pixels (0: that size is not
 * checked), BASE.svg an SVG (svg = 1), absent (svg = 0) or not checked (svg < 0). */
static void assert_figure(const char *base, unsigned w, unsigned h, int svg)
{
    char path[1100];
    unsigned pw = 0, ph = 0;
    snprintf(path, sizeof path, "%s.png", base);
    assert_true(png_size(path, &pw, &ph));
    if (w)
        assert_int_equal(pw, w);
    if (h)
        assert_int_equal(ph, h);
    snprintf(path, sizeof path, "%s.svg", base);
    if (svg > 0)
        assert_true(is_svg(path));
    else if (svg == 0)
        assert_false(exists(path));
}

static void test_xy(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("plot");
    assert_non_null(dir);
    enum { N = 50 };
    double x[N], y1[N], y2[N], e[N];
    for (int i = 0; i < N; i++) {
        x[i] = pow(10.0, -4.0 + 5.0 * i / (N - 1));
        y1[i] = 0.07 * x[i];
        y2[i] = 0.05 + 0.16 * pow(x[i], 0.33);
        e[i] = 0.1 * y2[i];
    }
    y1[10] = -1.0;  /* not drawable on a log axis: skipped */
    y1[11] = NAN;   /* skipped too */
    vmr_plot_series s[3] = {
        {x, y1, NULL, N, "liquid", VMR_PLOT_LINE, 0, 0},
        {x, y2, e, N, "solid \xcf\x83", VMR_PLOT_POINTS | VMR_PLOT_LINE, 0, 0},
        {x, y2, NULL, N, NULL, VMR_PLOT_DASHED, 3, 2},
    };
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.xlog = sp.ylog = 1;
    sp.title = "test";
    sp.xlabel = "x";
    sp.ylabel = "y";
    char base[1024];
    snprintf(base, sizeof base, "%s/xy", dir);
    assert_int_equal(vmr_plot_xy(&sp, s, 3, base), VMR_OK);
    assert_figure(base, 800, 600, 1);
    /* repeated calls in one process, other sizes, linear axes, PNG only */
    sp.width = 640;
    sp.height = 480;
    sp.xlog = sp.ylog = 0;
    sp.formats = VMR_PLOT_PNG;
    sp.legend = VMR_PLOT_LEGEND_BOTTOM_RIGHT;
    for (int k = 0; k < 5; k++) {
        snprintf(base, sizeof base, "%s/rep%d", dir, k);
        assert_int_equal(vmr_plot_xy(&sp, s + 1, 2, base), VMR_OK);
        assert_figure(base, 640, 480, 0);
    }
    /* fixed ranges, empty series */
    sp.xmin = 0;
    sp.xmax = 10;
    sp.ymin = 0;
    sp.ymax = 1;
    vmr_plot_series empty = {x, y1, NULL, 0, "empty", VMR_PLOT_LINE, 0, 0};
    snprintf(base, sizeof base, "%s/empty", dir);
    assert_int_equal(vmr_plot_xy(&sp, &empty, 1, base), VMR_OK);
    /* no temporary files left */
    assert_int_equal(vmr_test_system("ls %s | grep -q tmp", dir), 1);
}

static void test_heatmap(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("plot");
    assert_non_null(dir);
    enum { NX = 60, NY = 40 };
    static double x[NX], y[NY], z[NX * NY];
    for (int i = 0; i < NX; i++)
        x[i] = 3.7 + 0.4 * i / (NX - 1);
    for (int j = 0; j < NY; j++)
        y[j] = pow(10.0, -6.0 + 5.0 * j / (NY - 1));
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double v = 1.0 + (x[i] - 3.7) * 10.0;
            if (x[i] < 3.8)
                v = INFINITY; /* DST cells */
            if (x[i] > 4.05)
                v = NAN; /* blank */
            z[j * NX + i] = v;
        }
    double lx[2] = {3.8, 4.0}, ly[2] = {1e-6, 1e-2};
    vmr_plot_series line = {lx, ly, NULL, 2, "boundary", VMR_PLOT_DASHED, 0, 0};
    vmr_plot_map map = {x, y, z, NX, NY, NAN, NAN, 1, "G_max"};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.ylog = 1;
    sp.xlabel = "p0";
    sp.ylabel = "T";
    char base[1024];
    snprintf(base, sizeof base, "%s/map", dir);
    assert_int_equal(vmr_plot_heatmap(&sp, &map, &line, 1, base), VMR_OK);
    assert_figure(base, 800, 0, 1);
    /* linear colour scale with a given range */
    map.zlog = 0;
    map.zmin = 0.5;
    map.zmax = 3.0;
    sp.ylog = 0;
    snprintf(base, sizeof base, "%s/map2", dir);
    assert_int_equal(vmr_plot_heatmap(&sp, &map, NULL, 0, base), VMR_OK);
    /* bad grid */
    x[5] = x[4];
    assert_int_equal(vmr_plot_heatmap(&sp, &map, NULL, 0, base), VMR_ERR_INVALID);
}

static void test_errors(void **state)
{
    (void)state;
    double x[3] = {1, 2, 3}, y[3] = {1, 4, 9};
    vmr_plot_series s = {x, y, NULL, 3, "a", VMR_PLOT_LINE, 0, 0};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    /* an unwritable place fails cleanly and the process goes on */
    assert_int_equal(vmr_plot_xy(&sp, &s, 1, "/nonexistent-dir/x/plot"), VMR_ERR_IO);
    assert_non_null(strstr(vmr_error_detail(), "nonexistent"));
    assert_int_equal(vmr_plot_xy(NULL, &s, 1, "x"), VMR_ERR_INVALID);
    vmr_plot_series bad = {NULL, NULL, NULL, 3, "b", 0, 0, 0};
    assert_int_equal(vmr_plot_xy(&sp, &bad, 1, "x"), VMR_ERR_INVALID);
    /* and plotting still works afterwards */
    char *dir = vmr_test_tmpdir("plot");
    char base[1024];
    snprintf(base, sizeof base, "%s/after", dir);
    assert_int_equal(vmr_plot_xy(&sp, &s, 1, base), VMR_OK);
    assert_figure(base, 0, 0, -1);
}

/* Ticks of log axes: 131 decades thinned to at most maxlabels labels at a
 * regular step; an axis of less than a decade still gets two or more labels
 * inside it (PLplot's own "l" axis gave 131 labels and one, respectively). */
static void test_log_ticks(void **state)
{
    (void)state;
    vmr_plot_tick t[512];
    size_t n = 0;
    assert_int_equal(vmr_plot_log_ticks(-131.0, 0.5, 9, t, 512, &n), VMR_OK);
    size_t nmaj = 0;
    double prev = NAN, step = NAN;
    for (size_t i = 0; i < n; i++) {
        assert_true(t[i].pos >= -131.0 && t[i].pos <= 0.5);
        if (!t[i].major)
            continue;
        assert_non_null(strstr(t[i].label, "10#u"));
        if (nmaj >= 1) {
            if (nmaj == 1)
                step = t[i].pos - prev;
            else
                assert_true(fabs(t[i].pos - prev - step) < 1e-9); /* one step throughout */
        }
        prev = t[i].pos;
        nmaj++;
    }
    assert_true(nmaj >= 2 && nmaj <= 9);
    assert_true(n < 200); /* minor ticks thinned too: no black bar */
    /* a few decades: every decade labelled, minor ticks at 2..9 */
    assert_int_equal(vmr_plot_log_ticks(-4.2, 0.3, 9, t, 512, &n), VMR_OK);
    nmaj = 0;
    for (size_t i = 0; i < n; i++)
        nmaj += (size_t)t[i].major;
    assert_int_equal(nmaj, 5);
    assert_true(n > 30);
    /* axes of less than two decades: 0.15 .. 0.7, 1.2 .. 3.5, one holding no
     * decade at all, and two of 1.7 and 1.9 decades (Fig. 3(a): PLplot gave
     * 10^-2 alone, a linear step 0.01 .. 0.07 crowds at the top) */
    static const double ranges[5][3] = {{0.15, 0.7, 2},      {1.2, 3.5, 2}, {0.0031, 0.0039, 2},
                                        {0.0015, 0.075, 3}, {0.0015, 0.11, 3}};
    for (int r = 0; r < 5; r++) {
        double lo = log10(ranges[r][0]), hi = log10(ranges[r][1]), last = -INFINITY;
        assert_int_equal(vmr_plot_log_ticks(lo, hi, 9, t, 512, &n), VMR_OK);
        nmaj = 0;
        for (size_t i = 0; i < n; i++) {
            assert_true(t[i].pos >= lo - 1e-12 && t[i].pos <= hi + 1e-12);
            if (t[i].major) {
                /* a plain number equal to the tick's value, none crowding the one before */
                double v = strtod(t[i].label, NULL);
                assert_true(fabs(log10(v) - t[i].pos) < 1e-9);
                assert_true(t[i].pos - last >= (hi - lo) / 9 - 1e-12);
                last = t[i].pos;
                nmaj++;
            }
        }
        assert_true(nmaj >= (size_t)ranges[r][2] && nmaj <= 9);
    }
    assert_int_equal(vmr_plot_log_ticks(1.0, 1.0, 9, t, 512, &n), VMR_ERR_INVALID);
    /* an axis narrower than a double resolves, and the ends of the double range, end */
    assert_int_equal(vmr_plot_log_ticks(1.0, nextafter(1.0, 2.0), 9, t, 512, &n), VMR_OK);
    assert_true(n >= 1);
    assert_int_equal(vmr_plot_log_ticks(-323.5, -323.2, 9, t, 512, &n), VMR_OK);
    assert_int_equal(vmr_plot_log_ticks(-320.0, 308.0, 9, t, 512, &n), VMR_OK);
    assert_true(n >= 2 && n < 512);
}

/* Error bars in x widen the x range (as those in y widen the y range), and
 * a plot with them draws more than the same plot without. */
static void test_xerr(void **state)
{
    (void)state;
    double x[3] = {1e-3, 1e-2, 1e-1}, y[3] = {0.01, 0.02, 0.05}, xe[3] = {5e-4, 3e-2, 1e-2};
    vmr_plot_series s = {x, y, NULL, 3, "a", VMR_PLOT_POINTS, 0, 0, NULL};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.xlog = sp.ylog = 1;
    double r0[4], r1[4];
    assert_int_equal(vmr_plot_ranges(&sp, &s, 1, r0), VMR_OK);
    s.xerr = xe;
    assert_int_equal(vmr_plot_ranges(&sp, &s, 1, r1), VMR_OK);
    /* 1e-2 + 3e-2 = 4e-2 < 1e-1 + 1e-2: the upper end is that of the last bar;
     * the bar of 1e-2 reaches below 0 and is cut at the axis, the lower end
     * comes from 1e-3 - 5e-4 */
    assert_true(r1[1] > r0[1] && fabs(r1[1] - r1[0] - 1.08 * (log10(0.11) - log10(5e-4))) < 1e-9);
    assert_true(r1[0] < r0[0]);
    assert_true(r1[2] == r0[2] && r1[3] == r0[3]);
    /* drawn: the SVG with x error bars has more paths than the one without */
    char *dir = vmr_test_tmpdir("plot");
    char base[1100], path[1200];
    sp.formats = VMR_PLOT_SVG;
    int paths[2];
    for (int k = 0; k < 2; k++) {
        s.xerr = k ? xe : NULL;
        snprintf(base, sizeof base, "%s/xerr%d", dir, k);
        assert_int_equal(vmr_plot_xy(&sp, &s, 1, base), VMR_OK);
        snprintf(path, sizeof path, "%s.svg", base);
        paths[k] = vmr_test_system("test $(grep -o '<path' %s | wc -l) -gt 0", path) == 0;
        assert_true(paths[k]);
    }
    assert_int_equal(vmr_test_system("test $(grep -o '<path' %s/xerr1.svg | wc -l) -gt "
                                     "$(grep -o '<path' %s/xerr0.svg | wc -l)", dir, dir), 0);
}

/* 1 when some point of the n points lies in box (plot-area fractions) of an x-y plot with ranges r. */
static int point_in_box(const double *x, const double *y, size_t n, const double r[4],
                        const double box[4])
{
    for (size_t i = 0; i < n; i++) {
        double fx = (x[i] - r[0]) / (r[1] - r[0]), fy = (y[i] - r[2]) / (r[3] - r[2]);
        if (fx >= box[0] && fx <= box[1] && fy >= box[2] && fy <= box[3])
            return 1;
    }
    return 0;
}

/* The legend goes to a corner without data, else outside the plot area. */
static void test_legend_place(void **state)
{
    (void)state;
    enum { N = 40 };
    double x[N], y[N];
    /* points filling the top-left, top-right and bottom-left corners (an L
     * upside down), the bottom right empty; axes fixed to [0, 1] */
    for (int i = 0; i < N; i++) {
        double t = 0.1 + 0.8 * (double)(i % (N / 2)) / (N / 2 - 1);
        x[i] = i < N / 2 ? t : 0.1;
        y[i] = i < N / 2 ? 0.9 : t;
    }
    vmr_plot_series s = {x, y, NULL, N, "data", VMR_PLOT_POINTS, 0, 0, NULL};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.xmin = sp.ymin = 0.0;
    sp.xmax = sp.ymax = 1.0;
    double r[4], box[4];
    assert_int_equal(vmr_plot_ranges(&sp, &s, 1, r), VMR_OK);
    for (int want = 0; want < 4; want++) {
        sp.legend = want;
        int at = vmr_plot_legend_place(&sp, &s, 1, 0.3, 0.3, box);
        assert_int_equal(at, VMR_PLOT_LEGEND_BOTTOM_RIGHT);
        assert_false(point_in_box(x, y, N, r, box));
    }
    /* a line through the empty corner whose points lie outside it: outside */
    double lx[2] = {0.5, 0.95}, ly[2] = {0.05, 0.5};
    vmr_plot_series both[2] = {s, {lx, ly, NULL, 2, "line", VMR_PLOT_LINE, 0, 0, NULL}};
    sp.legend = VMR_PLOT_LEGEND_TOP_LEFT;
    assert_int_equal(vmr_plot_legend_place(&sp, both, 2, 0.3, 0.3, box), VMR_PLOT_LEGEND_OUTSIDE);
    /* the same as points only: the corner is free */
    both[1].style = VMR_PLOT_POINTS;
    assert_int_equal(vmr_plot_legend_place(&sp, both, 2, 0.3, 0.3, box),
                     VMR_PLOT_LEGEND_BOTTOM_RIGHT);
    /* an error bar (in y, then in x) into the free corner: outside */
    double bx[1] = {0.8}, by[1] = {0.5}, be[1] = {0.4}, bx2[1] = {0.5}, by2[1] = {0.2};
    vmr_plot_series bars[2] = {s, {bx, by, be, 1, "bar", VMR_PLOT_POINTS, 0, 0, NULL}};
    assert_int_equal(vmr_plot_legend_place(&sp, bars, 2, 0.3, 0.3, box), VMR_PLOT_LEGEND_OUTSIDE);
    bars[1] = (vmr_plot_series){bx2, by2, NULL, 1, "bar", VMR_PLOT_POINTS, 0, 0, be};
    assert_int_equal(vmr_plot_legend_place(&sp, bars, 2, 0.3, 0.3, box), VMR_PLOT_LEGEND_OUTSIDE);
    bars[1].xerr = NULL;
    assert_int_equal(vmr_plot_legend_place(&sp, bars, 2, 0.3, 0.3, box),
                     VMR_PLOT_LEGEND_BOTTOM_RIGHT);
    /* an empty corner is kept when it is the one asked for, left when not */
    double ex[2] = {0.0, 1.0}, ey[2] = {0.1, 0.1};
    vmr_plot_series low = {ex, ey, NULL, 2, "low", VMR_PLOT_LINE, 0, 0, NULL};
    sp.legend = VMR_PLOT_LEGEND_TOP_RIGHT;
    assert_int_equal(vmr_plot_legend_place(&sp, &low, 1, 0.3, 0.3, box), VMR_PLOT_LEGEND_TOP_RIGHT);
    sp.legend = VMR_PLOT_LEGEND_BOTTOM_RIGHT;
    assert_int_equal(vmr_plot_legend_place(&sp, &low, 1, 0.3, 0.3, box), VMR_PLOT_LEGEND_TOP_LEFT);
    sp.legend = VMR_PLOT_LEGEND_NONE;
    assert_int_equal(vmr_plot_legend_place(&sp, &low, 1, 0.3, 0.3, box), VMR_PLOT_LEGEND_NONE);
}

/* The plotted rates of model flow curves: the S-curve of T = 1e-5 turns back
 * to gdot ~ 1e-131; the window stops a decade below where the curves start
 * to flow, and keeps every curve's start and the largest rate. */
static void test_model_window(void **state)
{
    (void)state;
    vmr_model_params p;
    vmr_model_params_default(&p);
    enum { NP = 100 };
    double sig[NP], Ts[3] = {1e-5, 2e-4, 1e-2};
    static vmr_model_point pts[3 * NP];
    assert_int_equal(vmr_model_log_grid(1e-4, 0.3, NP, sig), VMR_OK);
    double gsmall = INFINITY, gbig = 0;
    for (int k = 0; k < 3; k++) {
        assert_int_equal(vmr_model_flowcurve_stress(&p, 3.88, Ts[k], sig, NP, pts + k * NP), VMR_OK);
        for (int i = 0; i < NP; i++) {
            double g = pts[k * NP + i].gdot;
            if (g > 0 && g < gsmall)
                gsmall = g;
            if (g > gbig)
                gbig = g;
        }
    }
    assert_true(gsmall < 1e-100); /* the case of the issue */
    double lo, hi;
    assert_int_equal(vmr_model_gdot_window(pts, 3, NP, 1.0, &lo, &hi), VMR_OK);
    assert_true(lo > 1e-12 && hi >= gbig && hi < 10 * gbig);
    for (int k = 0; k < 3; k++) {
        const vmr_model_point *c = pts + k * NP;
        int i = 0;
        while (i < NP && !(c[i].gdot > 0))
            i++;
        assert_true(i < NP && c[i].gdot >= 10 * lo * (1 - 1e-9)); /* one decade below every start */
    }
    assert_int_equal(vmr_model_gdot_window(pts, 0, NP, 1.0, &lo, &hi), VMR_ERR_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xy),
        cmocka_unit_test(test_heatmap),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_log_ticks),
        cmocka_unit_test(test_xerr),
        cmocka_unit_test(test_legend_place),
        cmocka_unit_test(test_model_window),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
