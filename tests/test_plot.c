/* Tests of the PLplot layer: PNG and SVG files, sizes, repeated calls,
 * heat maps, and errors that must not end the process. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xy),
        cmocka_unit_test(test_heatmap),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
