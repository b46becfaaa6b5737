/* Cell shapes, liquid/solid classes, histograms and per-cell fields. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/observe.h"

static const double PI = 3.14159265358979323846;

/* ----------------------------------------------------------------- helpers */

/* Regular n-gon of circumradius R around (x0, y0), first vertex at phase,
 * stretched by (sa, sb) along its own axes and rotated by theta. */
static void make_polygon(int n, double R, double phase, double sa, double sb, double theta,
                         double x0, double y0, double *x, double *y)
{
    double c = cos(theta), s = sin(theta);
    for (int k = 0; k < n; k++) {
        double t = phase + 2 * PI * k / n;
        double u = sa * R * cos(t), v = sb * R * sin(t);
        x[k] = x0 + c * u - s * v;
        y[k] = y0 + s * u + c * v;
    }
}

/* a x b rectangle centred at (x0, y0), long side a along angle theta, CCW. */
static void make_rect(double a, double b, double theta, double x0, double y0, double *x,
                      double *y)
{
    const double u[4] = {-0.5 * a, 0.5 * a, 0.5 * a, -0.5 * a};
    const double v[4] = {-0.5 * b, -0.5 * b, 0.5 * b, 0.5 * b};
    double c = cos(theta), s = sin(theta);
    for (int k = 0; k < 4; k++) {
        x[k] = x0 + c * u[k] - s * v[k];
        y[k] = y0 + s * u[k] + c * v[k];
    }
}

/* Smallest difference of two axis angles modulo pi. */
static double axis_diff(double a, double b)
{
    double d = fmod(a - b, PI);
    if (d > 0.5 * PI)
        d -= PI;
    if (d < -0.5 * PI)
        d += PI;
    return fabs(d);
}


/* Read a whole small text file into a static buffer. */
static char *slurp(const char *path)
{
    static char buf[65536];
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return buf;
}

/* ------------------------------------------------------------ polygon shape */

static void test_regular_hexagon(void **state)
{
    const double R = 1.3;
    double x[6], y[6];
    make_polygon(6, R, 0.2, 1, 1, 0, 2.5, -1.0, x, y);
    vmr_cell_shape sh;
    assert_int_equal(vmr_polygon_shape(x, y, 6, &sh), 0);
    print_message("hexagon: AR - 1 = %.3g, angle %.3g\n", sh.aspect_ratio - 1, sh.angle);
    assert_true(fabs(sh.aspect_ratio - 1) < 1e-12);
    assert_true(sh.angle == 0.0); /* undefined axis: reported as 0 */
    assert_true(isnan(sh.shape_index));
    assert_true(vmr_test_reldiff(sh.area, 1.5 * sqrt(3.0) * R * R, 1e-300) < 1e-13);
    assert_true(vmr_test_reldiff(sh.perimeter, 6 * R, 1e-300) < 1e-13);
    double I = 5 * sqrt(3.0) / 16 * R * R * R * R; /* area moment about any centroidal axis */
    assert_true(vmr_test_reldiff(sh.q[0], I, 1e-300) < 1e-12);
    assert_true(vmr_test_reldiff(sh.q[2], I, 1e-300) < 1e-12);
    assert_true(fabs(sh.q[1]) < 1e-12 * I);
    assert_true(fabs(sh.cx - 2.5) < 1e-13 && fabs(sh.cy + 1.0) < 1e-13);
}

static void test_rectangle_rotated(void **state)
{
    const double a = 3.0, b = 1.2;
    const double deg[] = {0, 10, 30, 45, 60, 89.5, 89.999, -10, -45, -75, -89.5, -89.999};
    for (size_t i = 0; i < sizeof deg / sizeof deg[0]; i++) {
        double th = deg[i] * PI / 180, x[4], y[4];
        make_rect(a, b, th, 0.7, 0.3, x, y);
        vmr_cell_shape sh;
        assert_int_equal(vmr_polygon_shape(x, y, 4, &sh), 0);
        print_message("rect %8.3f deg: AR %.15g angle %.12f deg\n", deg[i], sh.aspect_ratio,
                      sh.angle * 180 / PI);
        assert_true(vmr_test_reldiff(sh.aspect_ratio, a / b, 1e-300) < 1e-12);
        assert_true(fabs(sh.angle - th) < 1e-11);
        assert_true(sh.angle > -0.5 * PI && sh.angle <= 0.5 * PI);
        assert_true(vmr_test_reldiff(sh.area, a * b, 1e-300) < 1e-13);
        assert_true(vmr_test_reldiff(sh.perimeter, 2 * (a + b), 1e-300) < 1e-13);
        /* the tensor itself: R diag(a^3 b, a b^3)/12 R^T */
        double l1 = a * a * a * b / 12, l2 = a * b * b * b / 12, c = cos(th), s = sin(th);
        assert_true(fabs(sh.q[0] - (l1 * c * c + l2 * s * s)) < 1e-12 * l1);
        assert_true(fabs(sh.q[1] - (l1 - l2) * c * s) < 1e-12 * l1);
        assert_true(fabs(sh.q[2] - (l1 * s * s + l2 * c * c)) < 1e-12 * l1);
    }
    /* exactly vertical: the axis is +-pi/2, reported inside (-pi/2, pi/2] */
    double x[4], y[4];
    make_rect(a, b, 0.5 * PI, 0, 0, x, y);
    vmr_cell_shape sh;
    assert_int_equal(vmr_polygon_shape(x, y, 4, &sh), 0);
    assert_true(axis_diff(sh.angle, 0.5 * PI) < 1e-12);
    assert_true(sh.angle > -0.5 * PI && sh.angle <= 0.5 * PI);
    /* the range end itself: a tall rectangle with exactly zero q_xy */
    const double tx[4] = {0, 1, 1, 0}, ty[4] = {0, 0, 3, 3};
    assert_int_equal(vmr_polygon_shape(tx, ty, 4, &sh), 0);
    assert_true(sh.angle == 0.5 * PI);
    assert_true(vmr_test_reldiff(sh.aspect_ratio, 3.0, 1e-300) < 1e-13);
    /* clockwise, q_xy is -0: the same axis must still come out as +pi/2 */
    const double cx[4] = {0, 0, 1, 1}, cy[4] = {0, 3, 3, 0};
    assert_int_equal(vmr_polygon_shape(cx, cy, 4, &sh), 0);
    assert_true(sh.angle == 0.5 * PI);
}

static void test_clockwise_and_collinear(void **state)
{
    double x[8], y[8], rx[8], ry[8];
    make_rect(2.0, 0.5, 0.4, 1, 1, x, y);
    vmr_cell_shape a, b;
    assert_int_equal(vmr_polygon_shape(x, y, 4, &a), 0);
    for (int k = 0; k < 4; k++) {
        rx[k] = x[3 - k];
        ry[k] = y[3 - k];
    }
    assert_int_equal(vmr_polygon_shape(rx, ry, 4, &b), 0);
    assert_true(b.area > 0);
    assert_true(fabs(a.area - b.area) < 1e-14);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(a.q[i] - b.q[i]) < 1e-14);
    assert_true(fabs(a.angle - b.angle) < 1e-14);
    /* extra vertices on one long side change the vertex moments, not the
     * area moment: the shape is that of the region */
    double cx[7], cy[7];
    cx[0] = x[0];
    cy[0] = y[0];
    for (int k = 1; k <= 3; k++) {
        double t = 0.2 * k * k;
        cx[k] = x[0] + t * (x[1] - x[0]);
        cy[k] = y[0] + t * (y[1] - y[0]);
    }
    for (int k = 1; k < 4; k++) {
        cx[3 + k] = x[k];
        cy[3 + k] = y[k];
    }
    assert_int_equal(vmr_polygon_shape(cx, cy, 7, &b), 0);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(a.q[i] - b.q[i]) < 1e-13);
    assert_true(fabs(a.aspect_ratio - b.aspect_ratio) < 1e-12);
    assert_true(fabs(a.angle - b.angle) < 1e-12);
    assert_true(fabs(a.cx - b.cx) < 1e-13 && fabs(a.cy - b.cy) < 1e-13);
}

/* Non-convex L: two rectangles combined with the parallel-axis theorem. */
static void test_l_shape(void **state)
{
    const double x[6] = {0, 2, 2, 1, 1, 0}, y[6] = {0, 0, 1, 1, 3, 3};
    /* rectangles [0,2]x[0,1] and [0,1]x[1,3] */
    const double w[2] = {2, 1}, h[2] = {1, 2}, mx[2] = {1, 0.5}, my[2] = {0.5, 2};
    double A = 0, Cx = 0, Cy = 0;
    for (int r = 0; r < 2; r++) {
        A += w[r] * h[r];
        Cx += w[r] * h[r] * mx[r];
        Cy += w[r] * h[r] * my[r];
    }
    Cx /= A;
    Cy /= A;
    double qxx = 0, qxy = 0, qyy = 0;
    for (int r = 0; r < 2; r++) {
        double ar = w[r] * h[r];
        qxx += h[r] * w[r] * w[r] * w[r] / 12 + ar * (mx[r] - Cx) * (mx[r] - Cx);
        qyy += w[r] * h[r] * h[r] * h[r] / 12 + ar * (my[r] - Cy) * (my[r] - Cy);
        qxy += ar * (mx[r] - Cx) * (my[r] - Cy);
    }
    vmr_cell_shape sh;
    assert_int_equal(vmr_polygon_shape(x, y, 6, &sh), 0);
    print_message("L: q = %.15g %.15g %.15g (expect %.15g %.15g %.15g)\n", sh.q[0], sh.q[1],
                  sh.q[2], qxx, qxy, qyy);
    assert_true(fabs(sh.area - A) < 1e-14);
    assert_true(fabs(sh.cx - Cx) < 1e-14 && fabs(sh.cy - Cy) < 1e-14);
    assert_true(fabs(sh.q[0] - qxx) < 1e-13);
    assert_true(fabs(sh.q[1] - qxy) < 1e-13);
    assert_true(fabs(sh.q[2] - qyy) < 1e-13);
    double m = 0.5 * (qxx + qyy), d = hypot(0.5 * (qxx - qyy), qxy);
    assert_true(fabs(sh.aspect_ratio - sqrt((m + d) / (m - d))) < 1e-12);
    assert_true(fabs(sh.angle - 0.5 * atan2(qxy, 0.5 * (qxx - qyy))) < 1e-12);
}

/* An affine image of a regular polygon has exactly R diag(a^2, b^2) R^T
 * times a constant as its area moment: AR = a/b and angle = theta. */
static void test_ellipse_like(void **state)
{
    const double th[] = {-1.3, -0.6, 0.0, 0.4, 1.1};
    for (size_t i = 0; i < sizeof th / sizeof th[0]; i++) {
        double x[64], y[64];
        make_polygon(64, 1.0, 0.37, 2.5, 1.0, th[i], -3.0, 4.0, x, y);
        vmr_cell_shape sh;
        assert_int_equal(vmr_polygon_shape(x, y, 64, &sh), 0);
        print_message("ellipse theta %.2f: AR %.15g angle %.15g\n", th[i], sh.aspect_ratio,
                      sh.angle);
        assert_true(vmr_test_reldiff(sh.aspect_ratio, 2.5, 1e-300) < 1e-11);
        assert_true(fabs(sh.angle - th[i]) < 1e-11);
        /* polygon area -> ellipse area pi a b from below */
        assert_true(sh.area < PI * 2.5 && sh.area > 0.99 * PI * 2.5);
    }
}

static void test_translation_invariance(void **state)
{
    double x[64], y[64], tx[64], ty[64];
    make_polygon(7, 1.0, 0.1, 1.7, 0.8, 0.9, 0.0, 0.0, x, y);
    const double shift[][2] = {{1234.5, -987.25}, {-33.3, 0.01}, {1e-3, 77.0}};
    vmr_cell_shape a;
    assert_int_equal(vmr_polygon_shape(x, y, 7, &a), 0);
    for (int j = 0; j < 3; j++) {
        for (int k = 0; k < 7; k++) {
            tx[k] = x[k] + shift[j][0];
            ty[k] = y[k] + shift[j][1];
        }
        vmr_cell_shape b;
        assert_int_equal(vmr_polygon_shape(tx, ty, 7, &b), 0);
        assert_true(vmr_test_reldiff(a.area, b.area, 1e-300) < 1e-10);
        assert_true(vmr_test_reldiff(a.aspect_ratio, b.aspect_ratio, 1e-300) < 1e-10);
        assert_true(fabs(a.angle - b.angle) < 1e-10);
        for (int i = 0; i < 3; i++)
            assert_true(fabs(a.q[i] - b.q[i]) < 1e-10 * a.q[0]);
        assert_true(fabs(b.cx - a.cx - shift[j][0]) < 1e-10);
        assert_true(fabs(b.cy - a.cy - shift[j][1]) < 1e-10);
    }
}

static void test_polygon_invalid(void **state)
{
    vmr_cell_shape sh;
    const double x[3] = {0, 1, 2}, y[3] = {0, 1, 2}; /* collinear */
    assert_int_equal(vmr_polygon_shape(x, y, 3, &sh), VMR_ERR_INVALID);
    assert_int_equal(vmr_polygon_shape(x, y, 2, &sh), VMR_ERR_INVALID);
    assert_int_equal(vmr_polygon_shape(NULL, y, 3, &sh), VMR_ERR_INVALID);
    const double xn[3] = {0, 1, NAN}, yn[3] = {0, 0, 1};
    assert_int_equal(vmr_polygon_shape(xn, yn, 3, &sh), VMR_ERR_INVALID);
    assert_true(strlen(vmr_error_detail()) > 0);
    /* a bowtie (self-intersecting quadrilateral of signed area -1 whose
     * second moment is indefinite, eigenvalues -0.70 and 0.20): VMR_ERR_NUMERIC,
     * area and centroid filled, no axis (NaN); the orientation histogram
     * leaves such a shape out and counts it */
    const double xb[4] = {0, 2, 2, 0}, yb[4] = {0, 2, 0, 1};
    assert_int_equal(vmr_polygon_shape(xb, yb, 4, &sh), VMR_ERR_NUMERIC);
    assert_true(fabs(sh.area - 1.0) < 1e-14);
    assert_true(isnan(sh.angle) && isnan(sh.aspect_ratio));
    vmr_orient_hist *h = NULL;
    assert_int_equal(vmr_orient_hist_create(4, &h), 0);
    vmr_cell_shape two[2] = {sh, sh};
    two[1].angle = 0.3;
    two[1].aspect_ratio = 1.5;
    assert_int_equal(vmr_orient_hist_add_shapes(h, two, 2), 0);
    assert_int_equal(vmr_orient_hist_nsamples(h), 1);
    assert_int_equal(vmr_orient_hist_nskipped(h), 1);
    two[1].aspect_ratio = NAN; /* NaN in one of the two only: still refused */
    assert_int_equal(vmr_orient_hist_add_shapes(h, two, 2), VMR_ERR_INVALID);
    vmr_orient_hist_reset(h);
    assert_int_equal(vmr_orient_hist_nskipped(h), 0);
    vmr_orient_hist_free(&h);
}

/* ----------------------------------------------------------- tissue shapes */

static void test_hex_tissue_shapes(void **state)
{
    const double a = 1.1;
    vmr_sim *s = vmr_test_hex_tissue(3.9, 6, 6, a);
    assert_non_null(s);
    int nc = vmr_sim_ncells(s);
    vmr_cell_shape sh[36];
    assert_int_equal(nc, 36);
    assert_int_equal(vmr_sim_cell_shapes(s, sh), 0);
    double worst = 0;
    for (int c = 0; c < nc; c++) {
        double A = vmr_sim_cell_area(s, c);
        double expect = sqrt(8 * sqrt(3.0) * A) / sqrt(vmr_sim_cell_A0(s, c));
        worst = fmax(worst, sh[c].aspect_ratio - 1);
        assert_true(fabs(sh[c].aspect_ratio - 1) < 1e-12);
        assert_true(sh[c].angle == 0.0);
        assert_true(vmr_test_reldiff(sh[c].shape_index, expect, 1e-300) < 1e-12);
        assert_true(vmr_test_reldiff(sh[c].shape_index, 6 * a / sqrt(3.0), 1e-300) < 1e-12);
        assert_true(vmr_test_reldiff(sh[c].area, sqrt(3.0) / 2 * a * a, 1e-300) < 1e-12);
    }
    print_message("hex tissue: max AR - 1 = %.3g\n", worst);
    /* simple shear g maps the isotropic moment to F F^T: AR = lambda_max(F F^T),
     * tan(2 angle) = 2 / g; every cell alike */
    const double g = 0.2;
    vmr_sim_affine_shear(s, g);
    assert_int_equal(vmr_sim_cell_shapes(s, sh), 0);
    double ar = (2 + g * g + g * sqrt(g * g + 4)) / 2, th = 0.5 * atan2(2.0, g);
    for (int c = 0; c < nc; c++) {
        assert_true(vmr_test_reldiff(sh[c].aspect_ratio, ar, 1e-300) < 1e-10);
        assert_true(fabs(sh[c].angle - th) < 1e-10);
    }
    print_message("sheared hex: AR %.12g (expect %.12g), angle %.6f deg\n", sh[0].aspect_ratio,
                  ar, sh[0].angle * 180 / PI);
    vmr_sim_free(&s);
}

static void test_sim_shapes_match_polygon(void **state)
{
    vmr_sim *s = vmr_test_sim(64, 3.8, 7);
    assert_non_null(s);
    vmr_sim_affine_shear(s, 0.31); /* unwrapped cells across the sheared boundary */
    int nc = vmr_sim_ncells(s);
    vmr_cell_shape *sh = malloc(nc * sizeof *sh);
    assert_int_equal(vmr_sim_cell_shapes(s, sh), 0);
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
    for (int c = 0; c < nc; c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
        vmr_cell_shape p;
        assert_int_equal(vmr_polygon_shape(px, py, n, &p), 0);
        /* Green's-theorem area and perimeter against the simulator's */
        assert_true(vmr_test_reldiff(p.area, vmr_sim_cell_area(s, c), 1e-300) < 1e-12);
        assert_true(vmr_test_reldiff(p.perimeter, vmr_sim_cell_perimeter(s, c), 1e-300) < 1e-12);
        assert_true(sh[c].area == vmr_sim_cell_area(s, c));
        assert_true(sh[c].aspect_ratio == p.aspect_ratio && sh[c].angle == p.angle);
        assert_true(sh[c].aspect_ratio >= 1);
    }
    free(sh);
    vmr_sim_free(&s);
}

/* ------------------------------------------------------------------ classes */

static void test_class_defaults(void **state)
{
    vmr_class_opts o;
    vmr_class_opts_default(&o);
    assert_true(o.perimeter_threshold == 0.02 && o.stress_threshold == 0.02);
    assert_int_equal(o.stress_measure, VMR_CLASS_SIGMA_XY);
    assert_int_equal(o.stress_convention, VMR_STRESS_PAPER);
    const double t[3] = {0.3, -0.4, -0.3};
    assert_true(vmr_stress_measure(t, VMR_CLASS_SIGMA_XY) == -0.4);
    assert_true(fabs(vmr_stress_measure(t, VMR_CLASS_SHEAR_MAGNITUDE) - 0.5) < 1e-15);
    assert_true(fabs(vmr_stress_measure(t, VMR_CLASS_DEVIATORIC_NORM) - 0.5 * sqrt(2.0)) < 1e-15);
    assert_true(isnan(vmr_stress_measure(t, 99)));
    vmr_sim *s = vmr_test_sim(16, 3.9, 1);
    double f;
    o.stress_threshold = -1;
    assert_int_equal(vmr_sim_cell_classes(s, &o, NULL, NULL, &f, NULL), VMR_ERR_INVALID);
    vmr_class_opts_default(&o);
    o.stress_measure = 7;
    assert_int_equal(vmr_sim_cell_classes(s, &o, NULL, NULL, NULL, &f), VMR_ERR_INVALID);
    vmr_sim_free(&s);
}

static void test_fluid_all_liquid(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 4.2, 5);
    assert_non_null(s);
    vmr_params p = *vmr_sim_params(s);
    p.T = 0;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    long it = 0;
    assert_int_equal(vmr_sim_minimize(s, 1e-10, 200000, &it), 0);
    int nc = vmr_sim_ncells(s);
    int *kp = malloc(nc * sizeof *kp), *ks = malloc(nc * sizeof *ks);
    double fp = -1, fs = -1;
    assert_int_equal(vmr_sim_cell_classes(s, NULL, kp, ks, &fp, &fs), 0);
    double dp = 0, smax = 0, *sig = malloc(3 * nc * sizeof *sig);
    vmr_sim_cell_stress(s, VMR_STRESS_PAPER, sig);
    for (int c = 0; c < nc; c++) {
        dp = fmax(dp, fabs(vmr_sim_cell_perimeter(s, c) / sqrt(vmr_sim_cell_A0(s, c)) - 4.2));
        smax = fmax(smax, fabs(sig[3 * c + 1]));
        assert_int_equal(kp[c], 0);
        assert_int_equal(ks[c], 0);
    }
    print_message("relaxed p0 = 4.2 (%ld FIRE iterations): max|p_i - p0| %.3g, max|sxy| %.3g\n",
                  it, dp, smax);
    assert_true(fp == 0.0 && fs == 0.0);
    /* the other measures agree that nothing is stressed */
    vmr_class_opts o;
    vmr_class_opts_default(&o);
    for (int m = VMR_CLASS_SHEAR_MAGNITUDE; m <= VMR_CLASS_DEVIATORIC_NORM; m++) {
        o.stress_measure = m;
        assert_int_equal(vmr_sim_cell_classes(s, &o, NULL, NULL, NULL, &fs), 0);
        assert_true(fs == 0.0);
    }
    free(sig);
    free(kp);
    free(ks);
    vmr_sim_free(&s);
}

static void test_displaced_all_solid(void **state)
{
    /* p_hex = 6 a / sqrt(3) = 3.81 against p0 = 3.5; a shear makes sigma_xy
     * non-zero, the same in every cell of the affine lattice */
    vmr_sim *s = vmr_test_hex_tissue(3.5, 6, 6, 1.1);
    assert_non_null(s);
    vmr_sim_affine_shear(s, 0.1);
    int nc = vmr_sim_ncells(s);
    double sig[3 * 36], smin = INFINITY, smax = 0, dmin = INFINITY, dmax = 0;
    vmr_sim_cell_stress(s, VMR_STRESS_PAPER, sig);
    for (int c = 0; c < nc; c++) {
        smin = fmin(smin, fabs(sig[3 * c + 1]));
        smax = fmax(smax, fabs(sig[3 * c + 1]));
        double dp = fabs(vmr_sim_cell_perimeter(s, c) / sqrt(vmr_sim_cell_A0(s, c)) - 3.5);
        dmin = fmin(dmin, dp);
        dmax = fmax(dmax, dp);
    }
    print_message("sheared hex: |p - p0| >= %.4g, |sxy| in [%.6g, %.6g]\n", dmin, smin, smax);
    assert_true(dmin > 0.02 && smin > 0);
    vmr_class_opts o;
    vmr_class_opts_default(&o);
    o.stress_threshold = 0.5 * smin;
    int kp[36], ks[36];
    double fp = -1, fs = -1;
    assert_int_equal(vmr_sim_cell_classes(s, &o, kp, ks, &fp, &fs), 0);
    for (int c = 0; c < nc; c++)
        assert_true(kp[c] == 1 && ks[c] == 1);
    assert_true(fp == 1.0 && fs == 1.0);
    /* thresholds equal to the largest deviation (the cells agree to rounding):
     * liquid, since solid-like means strictly above the threshold */
    o.perimeter_threshold = dmax;
    o.stress_threshold = smax;
    assert_int_equal(vmr_sim_cell_classes(s, &o, NULL, NULL, &fp, &fs), 0);
    assert_true(fp == 0.0 && fs == 0.0);
    vmr_sim_free(&s);
}

/* --------------------------------------------------------------- histograms */

static void test_hist_counts(void **state)
{
    vmr_hist *h = NULL;
    assert_int_equal(vmr_hist_create(0, 0, 1, &h), VMR_ERR_INVALID);
    assert_int_equal(vmr_hist_create(4, 1, 1, &h), VMR_ERR_INVALID);
    assert_int_equal(vmr_hist_create(4, 0, INFINITY, &h), VMR_ERR_INVALID);
    assert_null(h);
    assert_int_equal(vmr_hist_create(4, 0.0, 2.0, &h), 0);
    assert_int_equal(vmr_hist_nbins(h), 4);
    const double xs[] = {0.0, 0.49, 0.5, 1.99, 2.0, -0.1};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++)
        assert_int_equal(vmr_hist_add(h, xs[i], 1.0), 0);
    assert_int_equal(vmr_hist_add(h, 1.0, 2.5), 0);
    assert_int_equal(vmr_hist_add(h, NAN, 1.0), VMR_ERR_INVALID);
    assert_int_equal(vmr_hist_add(h, 1.0, -1.0), VMR_ERR_INVALID);
    const double expect[4] = {2, 1, 2.5, 1};
    double sum = 0, integral = 0;
    for (int i = 0; i < 4; i++) {
        double lo, hi;
        assert_int_equal(vmr_hist_bin_range(h, i, &lo, &hi), 0);
        assert_true(fabs(lo - 0.5 * i) < 1e-15 && fabs(hi - 0.5 * (i + 1)) < 1e-15);
        assert_true(vmr_hist_count(h, i) == expect[i]);
        sum += vmr_hist_count(h, i);
        integral += vmr_hist_density(h, i) * (hi - lo);
    }
    assert_true(vmr_hist_underflow(h) == 1.0 && vmr_hist_overflow(h) == 1.0);
    assert_int_equal(vmr_hist_nsamples(h), 7);
    assert_true(vmr_hist_total_weight(h) == 8.5);
    assert_true(sum + vmr_hist_underflow(h) + vmr_hist_overflow(h) == vmr_hist_total_weight(h));
    /* out-of-range samples count in the normalisation */
    assert_true(fabs(integral - 6.5 / 8.5) < 1e-14);
    assert_true(isnan(vmr_hist_count(h, 4)));
    vmr_hist_reset(h);
    assert_int_equal(vmr_hist_nsamples(h), 0);
    assert_true(vmr_hist_count(h, 2) == 0 && vmr_hist_total_weight(h) == 0);
    assert_true(vmr_hist_density(h, 0) == 0);
    /* all in range: density integrates to one */
    double v[1000];
    for (int i = 0; i < 1000; i++)
        v[i] = 2.0 * ((i * 7919) % 1000) / 1000.0;
    assert_int_equal(vmr_hist_add_values(h, v, 1000), 0);
    integral = 0;
    sum = 0;
    for (int i = 0; i < 4; i++) {
        sum += vmr_hist_count(h, i);
        integral += vmr_hist_density(h, i) * 0.5;
    }
    assert_true(sum == 1000 && vmr_hist_nsamples(h) == 1000);
    assert_true(fabs(integral - 1) < 1e-14);
    vmr_hist_free(&h);
    assert_null(h);
    vmr_hist_free(&h);
}

static void test_hist_cells_csv(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.85, 2);
    assert_non_null(s);
    vmr_hist *h = NULL;
    assert_int_equal(vmr_hist_create(20, 0.0, 8.0, &h), 0);
    assert_int_equal(vmr_hist_add_cell_field(h, s, "shape_index", NULL), 0);
    assert_int_equal(vmr_hist_add_cell_field(h, s, "no_such_field", NULL), VMR_ERR_NOTFOUND);
    assert_int_equal(vmr_hist_nsamples(h), 100);
    double sum = vmr_hist_underflow(h) + vmr_hist_overflow(h), integral = 0;
    for (int i = 0; i < 20; i++) {
        sum += vmr_hist_count(h, i);
        integral += vmr_hist_density(h, i) * 0.4;
    }
    print_message("shape index: %g below, %g above the range\n", vmr_hist_underflow(h),
                  vmr_hist_overflow(h));
    assert_true(sum == 100);
    assert_true(vmr_hist_underflow(h) == 0 && vmr_hist_overflow(h) == 0);
    assert_true(fabs(integral - 1) < 1e-12);

    char *dir = vmr_test_tmpdir("observe");
    assert_non_null(dir);
    char path[1024];
    snprintf(path, sizeof path, "%s/hist.csv", dir);
    assert_int_equal(vmr_hist_write_csv(h, path), 0);
    char *txt = slurp(path);
    assert_non_null(txt);
    const char *hdr = "bin_lo,bin_hi,center,count,density\n";
    assert_true(strncmp(txt, hdr, strlen(hdr)) == 0);
    char *line = strchr(txt, '\n') + 1;
    int rows = 0;
    double csum = 0;
    while (*line) {
        double lo, hi, ce, cn, de;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf", &lo, &hi, &ce, &cn, &de), 5);
        double elo, ehi;
        assert_int_equal(vmr_hist_bin_range(h, rows, &elo, &ehi), 0);
        assert_true(lo == elo && hi == ehi && ce == 0.5 * (elo + ehi));
        assert_true(cn == vmr_hist_count(h, rows) && de == vmr_hist_density(h, rows));
        csum += cn;
        rows++;
        line = strchr(line, '\n') + 1;
    }
    assert_int_equal(rows, 20);
    assert_true(csum == 100);
    /* no temporary file is left behind */
    assert_int_equal(vmr_test_system("test $(ls %s | wc -l) -eq 1", dir), 0);
    snprintf(path, sizeof path, "%s/no/such/dir/hist.csv", dir);
    assert_int_equal(vmr_hist_write_csv(h, path), VMR_ERR_IO);
    vmr_hist_free(&h);
    vmr_sim_free(&s);
}

static void test_orient_hist(void **state)
{
    vmr_orient_hist *h = NULL;
    assert_int_equal(vmr_orient_hist_create(0, &h), VMR_ERR_INVALID);
    assert_int_equal(vmr_orient_hist_create(6, &h), 0);
    /* (degrees, AR); an axis at 90 or 95 degrees is the one at -90 or -85 */
    const double in[][2] = {{10, 2},  {20, 4},  {-85, 1.5}, {90, 5},
                            {95, 3},  {-90, 1}, {45, 1.2},  {179, 2}};
    for (size_t i = 0; i < sizeof in / sizeof in[0]; i++)
        assert_int_equal(vmr_orient_hist_add(h, in[i][0] * PI / 180, in[i][1]), 0);
    assert_int_equal(vmr_orient_hist_add(h, NAN, 1), VMR_ERR_INVALID);
    assert_int_equal(vmr_orient_hist_add(h, 0.1, 0), VMR_ERR_INVALID);
    const long cnt[6] = {4, 0, 1, 2, 1, 0};
    const double mar[6] = {(1.5 + 5 + 3 + 1) / 4, NAN, 2, 3, 1.2, NAN};
    assert_int_equal(vmr_orient_hist_nsamples(h), 8);
    for (int i = 0; i < 6; i++) {
        double lo, hi;
        assert_int_equal(vmr_orient_hist_bin_range(h, i, &lo, &hi), 0);
        assert_true(lo == -90 + 30 * i && hi == -60 + 30 * i);
        assert_int_equal(vmr_orient_hist_count(h, i), cnt[i]);
        double m = vmr_orient_hist_mean_aspect_ratio(h, i);
        if (isnan(mar[i]))
            assert_true(isnan(m));
        else
            assert_true(fabs(m - mar[i]) < 1e-14);
    }
    /* axes a hair beyond -90 degrees fold to the top or bottom bin, never out */
    vmr_orient_hist *edge = NULL;
    assert_int_equal(vmr_orient_hist_create(6, &edge), 0);
    for (int k = 0; k <= 40; k++) {
        double eps = k * 2.5e-17;
        assert_int_equal(vmr_orient_hist_add(edge, -0.5 * PI - eps, 1), 0);
        assert_int_equal(vmr_orient_hist_add(edge, 0.5 * PI + eps, 1), 0);
        assert_int_equal(vmr_orient_hist_add(edge, 0.5 * PI - eps, 1), 0);
    }
    assert_int_equal(vmr_orient_hist_count(edge, 0) + vmr_orient_hist_count(edge, 5), 123);
    vmr_orient_hist_free(&edge);
    char *dir = vmr_test_tmpdir("orient");
    assert_non_null(dir);
    char path[1024];
    snprintf(path, sizeof path, "%s/orient.csv", dir);
    assert_int_equal(vmr_orient_hist_write_csv(h, path), 0);
    char *txt = slurp(path);
    assert_non_null(txt);
    const char *hdr = "angle_lo,angle_hi,angle_center,count,fraction,mean_aspect_ratio\n";
    assert_true(strncmp(txt, hdr, strlen(hdr)) == 0);
    char *line = strchr(txt, '\n') + 1;
    int rows = 0;
    double fsum = 0;
    while (*line) {
        char *e;
        double lo = strtod(line, &e), hi = strtod(e + 1, &e), ce = strtod(e + 1, &e);
        long n = strtol(e + 1, &e, 10);
        double fr = strtod(e + 1, &e), m = strtod(e + 1, &e);
        assert_true(*e == '\n');
        assert_true(lo == -90 + 30 * rows && hi == lo + 30 && ce == lo + 15);
        assert_int_equal(n, cnt[rows]);
        assert_true(fabs(fr - cnt[rows] / 8.0) < 1e-15);
        if (isnan(mar[rows]))
            assert_true(isnan(m));
        else
            assert_true(fabs(m - mar[rows]) < 1e-14);
        fsum += fr;
        rows++;
        line = e + 1;
    }
    assert_int_equal(rows, 6);
    assert_true(fabs(fsum - 1) < 1e-14);

    /* a sheared tissue: every cell lands in some bin */
    vmr_orient_hist_reset(h);
    assert_int_equal(vmr_orient_hist_nsamples(h), 0);
    vmr_sim *s = vmr_test_sim(64, 3.8, 9);
    vmr_sim_affine_shear(s, 0.3);
    assert_int_equal(vmr_orient_hist_add_sim(h, s), 0);
    long tot = 0;
    for (int i = 0; i < 6; i++)
        tot += vmr_orient_hist_count(h, i);
    assert_int_equal(tot, 64);
    /* a positive shear elongates cells towards +45 degrees */
    assert_true(vmr_orient_hist_count(h, 4) + vmr_orient_hist_count(h, 3) >
                vmr_orient_hist_count(h, 0) + vmr_orient_hist_count(h, 1));
    vmr_sim_free(&s);
    vmr_orient_hist_free(&h);
    assert_null(h);
}

/* ------------------------------------------------------------------- fields */

static void test_cell_fields(void **state)
{
    vmr_sim *s = vmr_test_sim(64, 3.8, 3);
    assert_non_null(s);
    vmr_sim_affine_shear(s, 0.08);
    int nc = vmr_sim_ncells(s);
    double *out = malloc(nc * sizeof *out), *sp = malloc(3 * nc * sizeof *sp);
    double *sv = malloc(3 * nc * sizeof *sv);
    vmr_cell_shape *sh = malloc(nc * sizeof *sh);
    int *kp = malloc(nc * sizeof *kp), *ks = malloc(nc * sizeof *ks);
    vmr_sim_cell_stress(s, VMR_STRESS_PAPER, sp);
    vmr_sim_cell_stress(s, VMR_STRESS_VIRIAL, sv);
    double p0 = vmr_sim_params(s)->p0;
    vmr_class_opts o;
    vmr_class_opts_default(&o);
    o.stress_threshold = 0.01;
    o.perimeter_threshold = 0.05;
    int nfield = 0;
    for (const char *name; (name = vmr_cell_field_name(nfield)) != NULL; nfield++) {
        for (int conv = 0; conv < 2; conv++) {
            o.stress_convention = conv;
            const double *sg = conv == VMR_STRESS_PAPER ? sp : sv;
            for (int c = 0; c < nc; c++)
                out[c] = NAN;
            assert_int_equal(vmr_sim_cell_field(s, name, &o, out), 0);
            int nsp = 0, nss = 0;
            for (int c = 0; c < nc; c++) {
                double P = vmr_sim_cell_perimeter(s, c), A0 = vmr_sim_cell_A0(s, c);
                double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
                int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
                vmr_cell_shape ps;
                assert_int_equal(vmr_polygon_shape(px, py, n, &ps), 0);
                int isp = fabs(P / sqrt(A0) - p0) > o.perimeter_threshold;
                int iss = fabs(sg[3 * c + 1]) > o.stress_threshold;
                nsp += isp;
                nss += iss;
                double want;
                if (!strcmp(name, "area"))
                    want = vmr_sim_cell_area(s, c);
                else if (!strcmp(name, "perimeter"))
                    want = P;
                else if (!strcmp(name, "shape_index"))
                    want = P / sqrt(A0);
                else if (!strcmp(name, "aspect_ratio"))
                    want = ps.aspect_ratio;
                else if (!strcmp(name, "angle"))
                    want = ps.angle;
                else if (!strcmp(name, "sigma_xx"))
                    want = sg[3 * c];
                else if (!strcmp(name, "sigma_xy"))
                    want = sg[3 * c + 1];
                else if (!strcmp(name, "sigma_yy"))
                    want = sg[3 * c + 2];
                else if (!strcmp(name, "pressure"))
                    want = -0.5 * (sg[3 * c] + sg[3 * c + 2]);
                else if (!strcmp(name, "stress_measure"))
                    want = sg[3 * c + 1];
                else if (!strcmp(name, "perimeter_class"))
                    want = isp;
                else if (!strcmp(name, "stress_class"))
                    want = iss;
                else if (!strcmp(name, "species"))
                    want = vmr_sim_cell_species(s, c);
                else
                    fail_msg("untested field %s", name);
                if (out[c] != want)
                    fail_msg("field %s cell %d: %.17g != %.17g", name, c, out[c], want);
            }
            /* the classes agree with the fractions */
            double fp, fs;
            assert_int_equal(vmr_sim_cell_classes(s, &o, kp, ks, &fp, &fs), 0);
            assert_true(fp == (double)nsp / nc && fs == (double)nss / nc);
            if (conv == 0 && nfield == 0)
                print_message("sheared tissue: perimeter-solid %.3f, stress-solid %.3f\n", fp, fs);
        }
    }
    assert_int_equal(nfield, 13);
    assert_null(vmr_cell_field_name(-1));
    /* mixed populations, so the class comparisons above were not trivial */
    o.stress_convention = VMR_STRESS_PAPER;
    double fp, fs;
    assert_int_equal(vmr_sim_cell_classes(s, &o, NULL, NULL, &fp, &fs), 0);
    assert_true(fp > 0 && fp < 1 && fs > 0 && fs < 1);
    /* stress_measure follows the selected measure */
    o.stress_measure = VMR_CLASS_SHEAR_MAGNITUDE;
    assert_int_equal(vmr_sim_cell_field(s, "stress_measure", &o, out), 0);
    for (int c = 0; c < nc; c++)
        assert_true(out[c] == hypot(0.5 * (sp[3 * c] - sp[3 * c + 2]), sp[3 * c + 1]));
    /* NULL options are the defaults */
    assert_int_equal(vmr_sim_cell_field(s, "sigma_xy", NULL, out), 0);
    for (int c = 0; c < nc; c++)
        assert_true(out[c] == sp[3 * c + 1]);
    assert_int_equal(vmr_sim_cell_field(s, "Area", NULL, out), VMR_ERR_NOTFOUND);
    assert_non_null(strstr(vmr_error_detail(), "Area"));
    assert_non_null(strstr(vmr_error_detail(), "shape_index"));
    assert_non_null(strstr(vmr_error_detail(), "species"));
    assert_int_equal(vmr_sim_cell_field(s, NULL, NULL, out), VMR_ERR_INVALID);
    free(out);
    free(sp);
    free(sv);
    free(sh);
    free(kp);
    free(ks);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_regular_hexagon),
        cmocka_unit_test(test_rectangle_rotated),
        cmocka_unit_test(test_clockwise_and_collinear),
        cmocka_unit_test(test_l_shape),
        cmocka_unit_test(test_ellipse_like),
        cmocka_unit_test(test_translation_invariance),
        cmocka_unit_test(test_polygon_invalid),
        cmocka_unit_test(test_hex_tissue_shapes),
        cmocka_unit_test(test_sim_shapes_match_polygon),
        cmocka_unit_test(test_class_defaults),
        cmocka_unit_test(test_fluid_all_liquid),
        cmocka_unit_test(test_displaced_all_solid),
        cmocka_unit_test(test_hist_counts),
        cmocka_unit_test(test_hist_cells_csv),
        cmocka_unit_test(test_orient_hist),
        cmocka_unit_test(test_cell_fields),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
