/* Per-cell observables: shapes, liquid/solid classes, histograms, fields.
 *
 * Only the public simulator API is used here, so these observables cannot
 * depend on (or disturb) the hot-path data layout. docs/observables.md
 * defines every quantity.
 */
#include "vmrheo/observe.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_histogram.h>

#include "internal.h"

static const double vmr_obs_pi = 3.14159265358979323846;

/* Relative anisotropy (lambda_max - lambda_min) / (lambda_max + lambda_min)
 * below which the major axis is rounding noise: a regular polygon built from
 * coordinates of order 10 has an anisotropy of order 1e-15. */
#define VMR_ISOTROPY_TOL 1e-12

/* ------------------------------------------------------------------ shapes */

int vmr_polygon_shape(const double *x, const double *y, int n, vmr_cell_shape *out)
{
    if (!x || !y || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_polygon_shape: NULL argument");
    if (n < 3)
        return vmr_fail(VMR_ERR_INVALID, "vmr_polygon_shape: %d vertices, need at least 3", n);
    /* Moments about the vertex mean rather than the input origin: the
     * central moment is a difference of origin moments, and a far origin
     * (an unwrapped cell outside the box) would cancel most of the digits. */
    double ox = 0, oy = 0;
    for (int k = 0; k < n; k++) {
        if (!isfinite(x[k]) || !isfinite(y[k]))
            return vmr_fail(VMR_ERR_INVALID, "vmr_polygon_shape: vertex %d is not finite", k);
        ox += x[k];
        oy += y[k];
    }
    ox /= n;
    oy /= n;
    double a2 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, per = 0;
    for (int k = 0; k < n; k++) {
        int j = k + 1 == n ? 0 : k + 1;
        double u0 = x[k] - ox, v0 = y[k] - oy, u1 = x[j] - ox, v1 = y[j] - oy;
        double c = u0 * v1 - u1 * v0;
        a2 += c;
        sx += (u0 + u1) * c;
        sy += (v0 + v1) * c;
        sxx += (u0 * u0 + u0 * u1 + u1 * u1) * c;
        syy += (v0 * v0 + v0 * v1 + v1 * v1) * c;
        sxy += (u0 * v1 + 2 * u0 * v0 + 2 * u1 * v1 + u1 * v0) * c;
        per += hypot(u1 - u0, v1 - v0);
    }
    if (!(a2 != 0) || !isfinite(a2))
        return vmr_fail(VMR_ERR_INVALID, "vmr_polygon_shape: polygon has zero area");
    double A = 0.5 * a2;
    double mx = sx / (3 * a2), my = sy / (3 * a2);
    /* Signed integrals: a clockwise polygon has A < 0 and all moments
     * negated; the sign is restored once at the end. */
    double sg = A < 0 ? -1.0 : 1.0;
    double qxx = sg * (sxx / 12 - A * mx * mx);
    double qyy = sg * (syy / 12 - A * my * my);
    double qxy = sg * (sxy / 24 - A * mx * my);
    double m = 0.5 * (qxx + qyy), h = 0.5 * (qxx - qyy);
    double d = hypot(h, qxy);
    double lmax = m + d, lmin = m - d;
    if (!(lmin > 0) || !isfinite(lmax))
        return vmr_fail(VMR_ERR_INVALID,
                        "vmr_polygon_shape: second moment not positive definite "
                        "(self-intersecting polygon?)");
    double angle = 0.0;
    if (d > VMR_ISOTROPY_TOL * m) {
        angle = 0.5 * atan2(qxy, h);
        /* atan2(-0, h < 0) = -pi: the same axis as +pi/2, the end kept. */
        if (angle <= -0.5 * vmr_obs_pi)
            angle += vmr_obs_pi;
    }
    out->area = sg * A;
    out->perimeter = per;
    out->shape_index = NAN;
    out->aspect_ratio = sqrt(lmax / lmin);
    out->angle = angle;
    out->cx = ox + mx;
    out->cy = oy + my;
    out->q[0] = qxx;
    out->q[1] = qxy;
    out->q[2] = qyy;
    return VMR_OK;
}

int vmr_sim_cell_shapes(vmr_sim *s, vmr_cell_shape *out)
{
    if (!s || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_sim_cell_shapes: NULL argument");
    int nc = vmr_sim_ncells(s);
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
    for (int c = 0; c < nc; c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
        if (n > VMR_MAX_SIDES)
            return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d has %d sides (at most %d)", c, n,
                            VMR_MAX_SIDES);
        int st = vmr_polygon_shape(px, py, n, &out[c]);
        if (st) {
            /* the detail buffer is both source and target of the new message */
            char why[256];
            snprintf(why, sizeof why, "%s", vmr_error_detail());
            return vmr_fail(st, "cell %d: %s", c, why);
        }
        /* The simulator's own area and perimeter (equal up to rounding), so
         * that shape_index and the classes agree bit for bit with the
         * energy and with vmr_sim_observe. */
        out[c].area = vmr_sim_cell_area(s, c);
        out[c].perimeter = vmr_sim_cell_perimeter(s, c);
        out[c].shape_index = out[c].perimeter / sqrt(vmr_sim_cell_A0(s, c));
    }
    return VMR_OK;
}

/* ----------------------------------------------------------------- classes */

void vmr_class_opts_default(vmr_class_opts *o)
{
    if (!o)
        return;
    o->perimeter_threshold = 0.02;
    o->stress_threshold = 0.02;
    o->stress_measure = VMR_CLASS_SIGMA_XY;
    o->stress_convention = VMR_STRESS_PAPER;
}

static int check_class_opts(const vmr_class_opts *o)
{
    if (!(o->perimeter_threshold >= 0) || !isfinite(o->perimeter_threshold))
        return vmr_fail(VMR_ERR_INVALID, "perimeter_threshold = %g must be finite and >= 0",
                        o->perimeter_threshold);
    if (!(o->stress_threshold >= 0) || !isfinite(o->stress_threshold))
        return vmr_fail(VMR_ERR_INVALID, "stress_threshold = %g must be finite and >= 0",
                        o->stress_threshold);
    if (o->stress_measure < VMR_CLASS_SIGMA_XY || o->stress_measure > VMR_CLASS_DEVIATORIC_NORM)
        return vmr_fail(VMR_ERR_INVALID, "stress_measure = %d is not a vmr_class_measure",
                        o->stress_measure);
    if (o->stress_convention != VMR_STRESS_PAPER && o->stress_convention != VMR_STRESS_VIRIAL)
        return vmr_fail(VMR_ERR_INVALID, "stress_convention = %d is not a vmr_stress_convention",
                        o->stress_convention);
    return VMR_OK;
}

/* Options with NULL meaning the defaults, validated. */
static int resolve_opts(const vmr_class_opts *o, vmr_class_opts *r)
{
    if (o)
        *r = *o;
    else
        vmr_class_opts_default(r);
    return check_class_opts(r);
}

double vmr_stress_measure(const double sigma[3], int measure)
{
    double h = 0.5 * (sigma[0] - sigma[2]);
    switch (measure) {
    case VMR_CLASS_SIGMA_XY:
        return sigma[1];
    case VMR_CLASS_SHEAR_MAGNITUDE:
        return hypot(h, sigma[1]);
    case VMR_CLASS_DEVIATORIC_NORM:
        /* dev = [[h, sxy], [sxy, -h]]: sqrt(dev:dev) = sqrt(2 h^2 + 2 sxy^2) */
        return sqrt(2.0) * hypot(h, sigma[1]);
    default:
        return NAN;
    }
}

/* Per-cell stress tensors in convention conv, malloc'd (3 per cell). */
static int cell_stresses(vmr_sim *s, int conv, double **out)
{
    int nc = vmr_sim_ncells(s);
    double *sig = malloc(3 * (size_t)nc * sizeof *sig);
    if (!sig)
        return vmr_fail(VMR_ERR_NOMEM, "cell stresses of %d cells", nc);
    vmr_sim_cell_stress(s, conv, sig);
    *out = sig;
    return VMR_OK;
}

static int perimeter_solid(vmr_sim *s, int c, double p0, double thr)
{
    double p = vmr_sim_cell_perimeter(s, c) / sqrt(vmr_sim_cell_A0(s, c));
    return fabs(p - p0) > thr;
}

int vmr_sim_cell_classes(vmr_sim *s, const vmr_class_opts *o, int *perim_solid,
                         int *stress_solid, double *frac_perim, double *frac_stress)
{
    if (!s)
        return vmr_fail(VMR_ERR_INVALID, "vmr_sim_cell_classes: NULL simulation");
    vmr_class_opts op;
    int st = resolve_opts(o, &op);
    if (st)
        return st;
    int nc = vmr_sim_ncells(s);
    if (perim_solid || frac_perim) {
        double p0 = vmr_sim_params(s)->p0;
        int ns = 0;
        for (int c = 0; c < nc; c++) {
            int k = perimeter_solid(s, c, p0, op.perimeter_threshold);
            ns += k;
            if (perim_solid)
                perim_solid[c] = k;
        }
        if (frac_perim)
            *frac_perim = (double)ns / nc;
    }
    if (stress_solid || frac_stress) {
        double *sig = NULL;
        st = cell_stresses(s, op.stress_convention, &sig);
        if (st)
            return st;
        int ns = 0;
        for (int c = 0; c < nc; c++) {
            int k = fabs(vmr_stress_measure(sig + 3 * c, op.stress_measure)) > op.stress_threshold;
            ns += k;
            if (stress_solid)
                stress_solid[c] = k;
        }
        free(sig);
        if (frac_stress)
            *frac_stress = (double)ns / nc;
    }
    return VMR_OK;
}

/* -------------------------------------------------------------- histograms */

/* The gsl_histogram struct is filled by hand rather than by
 * gsl_histogram_alloc: GSL reports allocation failures through its error
 * handler (abort by default), and the library must not exit. The range
 * array carries one spare +inf slot because GSL's uniform-bin shortcut may
 * look at range[n + 1] for an x that rounds onto the last edge. */
static int ghist_init(gsl_histogram *g, int nbins, double lo, double hi)
{
    g->n = (size_t)nbins;
    g->range = malloc(((size_t)nbins + 2) * sizeof *g->range);
    g->bin = calloc((size_t)nbins, sizeof *g->bin);
    if (!g->range || !g->bin) {
        free(g->range);
        free(g->bin);
        g->range = g->bin = NULL;
        return vmr_fail(VMR_ERR_NOMEM, "histogram of %d bins", nbins);
    }
    gsl_histogram_set_ranges_uniform(g, lo, hi);
    g->range[nbins + 1] = INFINITY;
    return VMR_OK;
}

static void ghist_release(gsl_histogram *g)
{
    free(g->range);
    free(g->bin);
    g->range = g->bin = NULL;
}

struct vmr_hist {
    gsl_histogram g;
    double under, over, total;
    long n;
};

int vmr_hist_create(int nbins, double lo, double hi, vmr_hist **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_create: NULL output");
    *out = NULL;
    if (nbins < 1)
        return vmr_fail(VMR_ERR_INVALID, "histogram: nbins = %d must be >= 1", nbins);
    if (!isfinite(lo) || !isfinite(hi) || !(lo < hi))
        return vmr_fail(VMR_ERR_INVALID, "histogram: range [%g, %g) must be finite with lo < hi",
                        lo, hi);
    vmr_hist *h = calloc(1, sizeof *h);
    if (!h)
        return vmr_fail(VMR_ERR_NOMEM, "histogram");
    int st = ghist_init(&h->g, nbins, lo, hi);
    if (st) {
        free(h);
        return st;
    }
    *out = h;
    return VMR_OK;
}

void vmr_hist_free(vmr_hist **h)
{
    if (!h || !*h)
        return;
    ghist_release(&(*h)->g);
    free(*h);
    *h = NULL;
}

void vmr_hist_reset(vmr_hist *h)
{
    if (!h)
        return;
    gsl_histogram_reset(&h->g);
    h->under = h->over = h->total = 0;
    h->n = 0;
}

int vmr_hist_add(vmr_hist *h, double x, double weight)
{
    if (!h)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add: NULL histogram");
    /* A NaN would reach an undefined float-to-size_t conversion inside GSL. */
    if (!isfinite(x))
        return vmr_fail(VMR_ERR_INVALID, "histogram sample %g is not finite", x);
    if (!isfinite(weight) || !(weight >= 0))
        return vmr_fail(VMR_ERR_INVALID, "histogram weight %g must be finite and >= 0", weight);
    size_t nb = h->g.n;
    if (x < h->g.range[0])
        h->under += weight;
    else if (x >= h->g.range[nb])
        h->over += weight;
    else
        gsl_histogram_accumulate(&h->g, x, weight);
    h->total += weight;
    h->n++;
    return VMR_OK;
}

int vmr_hist_add_values(vmr_hist *h, const double *x, int n)
{
    if (!h || (n > 0 && !x))
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_values: NULL argument");
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_values: n = %d", n);
    /* All or nothing: a bad value must not leave half of a snapshot behind. */
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return vmr_fail(VMR_ERR_INVALID, "histogram sample %d = %g is not finite", i, x[i]);
    for (int i = 0; i < n; i++)
        vmr_hist_add(h, x[i], 1.0);
    return VMR_OK;
}

int vmr_hist_add_cell_field(vmr_hist *h, vmr_sim *s, const char *name, const vmr_class_opts *o)
{
    if (!h || !s)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_cell_field: NULL argument");
    int nc = vmr_sim_ncells(s);
    double *v = malloc((size_t)nc * sizeof *v);
    if (!v)
        return vmr_fail(VMR_ERR_NOMEM, "field of %d cells", nc);
    int st = vmr_sim_cell_field(s, name, o, v);
    if (!st)
        st = vmr_hist_add_values(h, v, nc);
    free(v);
    return st;
}

int vmr_hist_nbins(const vmr_hist *h) { return h ? (int)h->g.n : 0; }

int vmr_hist_bin_range(const vmr_hist *h, int i, double *lo, double *hi)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return vmr_fail(VMR_ERR_INVALID, "histogram bin %d out of range", i);
    if (lo)
        *lo = h->g.range[i];
    if (hi)
        *hi = h->g.range[i + 1];
    return VMR_OK;
}

double vmr_hist_count(const vmr_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return NAN;
    return h->g.bin[i];
}

double vmr_hist_density(const vmr_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return NAN;
    if (h->total <= 0)
        return 0.0;
    return h->g.bin[i] / (h->total * (h->g.range[i + 1] - h->g.range[i]));
}

double vmr_hist_underflow(const vmr_hist *h) { return h ? h->under : NAN; }
double vmr_hist_overflow(const vmr_hist *h) { return h ? h->over : NAN; }
double vmr_hist_total_weight(const vmr_hist *h) { return h ? h->total : NAN; }
long vmr_hist_nsamples(const vmr_hist *h) { return h ? h->n : 0; }

/* Growing text buffer for the CSV writers. */
typedef struct textbuf {
    char *p;
    size_t len, cap;
    int failed;
} textbuf;

static void tb_printf(textbuf *b, const char *fmt, ...) VMR_PRINTF(2, 3);

static void tb_printf(textbuf *b, const char *fmt, ...)
{
    if (b->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->p ? b->p + b->len : NULL, b->p ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->failed = 1;
            return;
        }
        if (b->p && b->len + (size_t)k < b->cap) {
            b->len += (size_t)k;
            return;
        }
        size_t nc = b->cap ? 2 * b->cap : 4096;
        while (nc < b->len + (size_t)k + 1)
            nc *= 2;
        char *np = realloc(b->p, nc);
        if (!np) {
            b->failed = 1;
            return;
        }
        b->p = np;
        b->cap = nc;
    }
}

static int tb_write(textbuf *b, const char *path)
{
    int st;
    if (b->failed)
        st = vmr_fail(VMR_ERR_NOMEM, "formatting %s", path);
    else
        st = vmr_write_file_atomic(path, b->p, b->len);
    free(b->p);
    b->p = NULL;
    return st;
}

/* Bin edges are printed with 17 digits so that a reader recovers them
 * exactly; a count is an exact integer whenever all weights are 1. */
int vmr_hist_write_csv(const vmr_hist *h, const char *path)
{
    if (!h || !path)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_write_csv: NULL argument");
    textbuf b = {0};
    tb_printf(&b, "bin_lo,bin_hi,center,count,density\n");
    for (size_t i = 0; i < h->g.n; i++) {
        double lo = h->g.range[i], hi = h->g.range[i + 1];
        tb_printf(&b, "%.17g,%.17g,%.17g,%.17g,%.17g\n", lo, hi, 0.5 * (lo + hi), h->g.bin[i],
                  vmr_hist_density(h, (int)i));
    }
    return tb_write(&b, path);
}

/* ----------------------------------------------------- orientation histogram */

struct vmr_orient_hist {
    gsl_histogram cnt; /* number of axes per bin */
    gsl_histogram ars; /* summed aspect ratio per bin */
    long n;
};

int vmr_orient_hist_create(int nbins, vmr_orient_hist **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_create: NULL output");
    *out = NULL;
    if (nbins < 1)
        return vmr_fail(VMR_ERR_INVALID, "orientation histogram: nbins = %d must be >= 1", nbins);
    vmr_orient_hist *h = calloc(1, sizeof *h);
    if (!h)
        return vmr_fail(VMR_ERR_NOMEM, "orientation histogram");
    int st = ghist_init(&h->cnt, nbins, -90.0, 90.0);
    if (!st) {
        st = ghist_init(&h->ars, nbins, -90.0, 90.0);
        if (st)
            ghist_release(&h->cnt);
    }
    if (st) {
        free(h);
        return st;
    }
    *out = h;
    return VMR_OK;
}

void vmr_orient_hist_free(vmr_orient_hist **h)
{
    if (!h || !*h)
        return;
    ghist_release(&(*h)->cnt);
    ghist_release(&(*h)->ars);
    free(*h);
    *h = NULL;
}

void vmr_orient_hist_reset(vmr_orient_hist *h)
{
    if (!h)
        return;
    gsl_histogram_reset(&h->cnt);
    gsl_histogram_reset(&h->ars);
    h->n = 0;
}

/* An axis has period 180 degrees: fold into [-90, 90). */
static double fold_degrees(double rad)
{
    double d = fmod(rad * (180.0 / vmr_obs_pi) + 90.0, 180.0);
    if (d < 0)
        d += 180.0;
    /* -tiny + 180 may round to 180 itself */
    if (d >= 180.0)
        d -= 180.0;
    return d - 90.0;
}

int vmr_orient_hist_add(vmr_orient_hist *h, double angle, double aspect_ratio)
{
    if (!h)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add: NULL histogram");
    if (!isfinite(angle))
        return vmr_fail(VMR_ERR_INVALID, "orientation angle %g is not finite", angle);
    if (!isfinite(aspect_ratio) || !(aspect_ratio > 0))
        return vmr_fail(VMR_ERR_INVALID, "aspect ratio %g must be finite and > 0", aspect_ratio);
    double d = fold_degrees(angle);
    gsl_histogram_accumulate(&h->cnt, d, 1.0);
    gsl_histogram_accumulate(&h->ars, d, aspect_ratio);
    h->n++;
    return VMR_OK;
}

int vmr_orient_hist_add_shapes(vmr_orient_hist *h, const vmr_cell_shape *sh, int n)
{
    if (!h || (n > 0 && !sh))
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_shapes: NULL argument");
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_shapes: n = %d", n);
    for (int i = 0; i < n; i++)
        if (!isfinite(sh[i].angle) || !isfinite(sh[i].aspect_ratio) || !(sh[i].aspect_ratio > 0))
            return vmr_fail(VMR_ERR_INVALID, "shape %d: angle %g, aspect ratio %g", i,
                            sh[i].angle, sh[i].aspect_ratio);
    for (int i = 0; i < n; i++)
        vmr_orient_hist_add(h, sh[i].angle, sh[i].aspect_ratio);
    return VMR_OK;
}

int vmr_orient_hist_add_sim(vmr_orient_hist *h, vmr_sim *s)
{
    if (!h || !s)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_sim: NULL argument");
    int nc = vmr_sim_ncells(s);
    vmr_cell_shape *sh = malloc((size_t)nc * sizeof *sh);
    if (!sh)
        return vmr_fail(VMR_ERR_NOMEM, "shapes of %d cells", nc);
    int st = vmr_sim_cell_shapes(s, sh);
    if (!st)
        st = vmr_orient_hist_add_shapes(h, sh, nc);
    free(sh);
    return st;
}

int vmr_orient_hist_nbins(const vmr_orient_hist *h) { return h ? (int)h->cnt.n : 0; }

int vmr_orient_hist_bin_range(const vmr_orient_hist *h, int i, double *lo, double *hi)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n)
        return vmr_fail(VMR_ERR_INVALID, "orientation bin %d out of range", i);
    if (lo)
        *lo = h->cnt.range[i];
    if (hi)
        *hi = h->cnt.range[i + 1];
    return VMR_OK;
}

long vmr_orient_hist_count(const vmr_orient_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n)
        return -1;
    return (long)h->cnt.bin[i];
}

double vmr_orient_hist_mean_aspect_ratio(const vmr_orient_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n || !(h->cnt.bin[i] > 0))
        return NAN;
    return h->ars.bin[i] / h->cnt.bin[i];
}

long vmr_orient_hist_nsamples(const vmr_orient_hist *h) { return h ? h->n : 0; }

int vmr_orient_hist_write_csv(const vmr_orient_hist *h, const char *path)
{
    if (!h || !path)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_write_csv: NULL argument");
    textbuf b = {0};
    tb_printf(&b, "angle_lo,angle_hi,angle_center,count,fraction,mean_aspect_ratio\n");
    for (size_t i = 0; i < h->cnt.n; i++) {
        double lo = h->cnt.range[i], hi = h->cnt.range[i + 1];
        long k = (long)h->cnt.bin[i];
        double frac = h->n > 0 ? (double)k / (double)h->n : 0.0;
        tb_printf(&b, "%.17g,%.17g,%.17g,%ld,%.17g,", lo, hi, 0.5 * (lo + hi), k, frac);
        if (k > 0)
            tb_printf(&b, "%.17g\n", h->ars.bin[i] / h->cnt.bin[i]);
        else
            tb_printf(&b, "nan\n");
    }
    return tb_write(&b, path);
}

/* ------------------------------------------------------------------ fields */

enum {
    F_AREA, F_PERIMETER, F_SHAPE_INDEX, F_ASPECT_RATIO, F_ANGLE, F_SIGMA_XX, F_SIGMA_XY,
    F_SIGMA_YY, F_PRESSURE, F_STRESS_MEASURE, F_PERIMETER_CLASS, F_STRESS_CLASS, F_SPECIES,
    F_COUNT
};

static const char *const field_names[F_COUNT] = {
    "area", "perimeter", "shape_index", "aspect_ratio", "angle", "sigma_xx", "sigma_xy",
    "sigma_yy", "pressure", "stress_measure", "perimeter_class", "stress_class", "species"};

const char *vmr_cell_field_name(int i)
{
    if (i < 0 || i >= F_COUNT)
        return NULL;
    return field_names[i];
}

static int unknown_field(const char *name)
{
    char list[512];
    size_t len = 0;
    list[0] = '\0';
    for (int i = 0; i < F_COUNT && len < sizeof list; i++) {
        int k = snprintf(list + len, sizeof list - len, "%s%s", i ? ", " : "", field_names[i]);
        if (k < 0)
            break;
        len += (size_t)k;
    }
    return vmr_fail(VMR_ERR_NOTFOUND, "unknown cell field '%s' (valid: %s)", name, list);
}

int vmr_sim_cell_field(vmr_sim *s, const char *name, const vmr_class_opts *o, double *out)
{
    if (!s || !name || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_sim_cell_field: NULL argument");
    int f = 0;
    while (f < F_COUNT && strcmp(name, field_names[f]) != 0)
        f++;
    if (f == F_COUNT)
        return unknown_field(name);
    vmr_class_opts op;
    int st = resolve_opts(o, &op);
    if (st)
        return st;
    int nc = vmr_sim_ncells(s);
    switch (f) {
    case F_AREA:
        for (int c = 0; c < nc; c++)
            out[c] = vmr_sim_cell_area(s, c);
        return VMR_OK;
    case F_PERIMETER:
        for (int c = 0; c < nc; c++)
            out[c] = vmr_sim_cell_perimeter(s, c);
        return VMR_OK;
    case F_SHAPE_INDEX:
        for (int c = 0; c < nc; c++)
            out[c] = vmr_sim_cell_perimeter(s, c) / sqrt(vmr_sim_cell_A0(s, c));
        return VMR_OK;
    case F_SPECIES:
        for (int c = 0; c < nc; c++)
            out[c] = vmr_sim_cell_species(s, c);
        return VMR_OK;
    case F_ASPECT_RATIO:
    case F_ANGLE: {
        vmr_cell_shape *sh = malloc((size_t)nc * sizeof *sh);
        if (!sh)
            return vmr_fail(VMR_ERR_NOMEM, "shapes of %d cells", nc);
        st = vmr_sim_cell_shapes(s, sh);
        for (int c = 0; !st && c < nc; c++)
            out[c] = f == F_ANGLE ? sh[c].angle : sh[c].aspect_ratio;
        free(sh);
        return st;
    }
    case F_PERIMETER_CLASS:
    case F_STRESS_CLASS: {
        int *k = malloc((size_t)nc * sizeof *k);
        if (!k)
            return vmr_fail(VMR_ERR_NOMEM, "classes of %d cells", nc);
        st = f == F_PERIMETER_CLASS ? vmr_sim_cell_classes(s, &op, k, NULL, NULL, NULL)
                                    : vmr_sim_cell_classes(s, &op, NULL, k, NULL, NULL);
        for (int c = 0; !st && c < nc; c++)
            out[c] = k[c];
        free(k);
        return st;
    }
    default: {
        double *sig = NULL;
        st = cell_stresses(s, op.stress_convention, &sig);
        if (st)
            return st;
        for (int c = 0; c < nc; c++) {
            const double *t = sig + 3 * c;
            switch (f) {
            case F_SIGMA_XX: out[c] = t[0]; break;
            case F_SIGMA_XY: out[c] = t[1]; break;
            case F_SIGMA_YY: out[c] = t[2]; break;
            case F_PRESSURE: out[c] = -0.5 * (t[0] + t[2]); break;
            default: out[c] = vmr_stress_measure(t, op.stress_measure); break;
            }
        }
        free(sig);
        return VMR_OK;
    }
    }
}

/* Exact state of the accumulators, so that a checkpointed run can resume
 * them bit for bit. */
int vmr_hist_get_state(const vmr_hist *h, double *bins, double *under, double *over, double *total, long *n)
{
    if (!h || !bins || !under || !over || !total || !n)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_get_state: NULL argument");
    for (size_t i = 0; i < h->g.n; i++)
        bins[i] = h->g.bin[i];
    *under = h->under;
    *over = h->over;
    *total = h->total;
    *n = h->n;
    return VMR_OK;
}

int vmr_hist_set_state(vmr_hist *h, const double *bins, double under, double over, double total, long n)
{
    if (!h || !bins)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_set_state: NULL argument");
    for (size_t i = 0; i < h->g.n; i++)
        h->g.bin[i] = bins[i];
    h->under = under;
    h->over = over;
    h->total = total;
    h->n = n;
    return VMR_OK;
}

int vmr_orient_hist_get_state(const vmr_orient_hist *h, double *counts, double *ar_sums, long *n)
{
    if (!h || !counts || !ar_sums || !n)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_get_state: NULL argument");
    for (size_t i = 0; i < h->cnt.n; i++) {
        counts[i] = h->cnt.bin[i];
        ar_sums[i] = h->ars.bin[i];
    }
    *n = h->n;
    return VMR_OK;
}

int vmr_orient_hist_set_state(vmr_orient_hist *h, const double *counts, const double *ar_sums, long n)
{
    if (!h || !counts || !ar_sums)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_set_state: NULL argument");
    for (size_t i = 0; i < h->cnt.n; i++) {
        h->cnt.bin[i] = counts[i];
        h->ars.bin[i] = ar_sums[i];
    }
    h->n = n;
    return VMR_OK;
}
