/* Per-cell observables: shapes, liquid/solid classes, fields (the
 * histograms are in src/histogram.c).
 *
 * Only the public simulator API is used here, so these observables cannot
 * depend on (or disturb) the hot-path data layout. docs/observables.md
 * defines every quantity.
 */
#include "vmrheo/observe.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    out->area = sg * A;
    out->perimeter = per;
    out->shape_index = NAN;
    out->cx = ox + mx;
    out->cy = oy + my;
    out->q[0] = qxx;
    out->q[1] = qxy;
    out->q[2] = qyy;
    if (!(lmin > 0) || !isfinite(lmax)) {
        /* a bowtie: no axis and no aspect ratio, the rest is still defined */
        out->aspect_ratio = NAN;
        out->angle = NAN;
        return vmr_fail(VMR_ERR_NUMERIC,
                        "vmr_polygon_shape: second moment not positive definite "
                        "(self-intersecting polygon?)");
    }
    double angle = 0.0;
    if (d > VMR_ISOTROPY_TOL * m) {
        angle = 0.5 * atan2(qxy, h);
        /* atan2(-0, h < 0) = -pi: the same axis as +pi/2, the end kept. */
        if (angle <= -0.5 * vmr_obs_pi)
            angle += vmr_obs_pi;
    }
    out->aspect_ratio = sqrt(lmax / lmin);
    out->angle = angle;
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
        if (st == VMR_ERR_NUMERIC) {
            /* a self-intersecting cell (the dynamics allows them, docs/observables.md):
             * kept with aspect ratio and angle NaN, for the caller to leave out */
            vmr_clear_error();
            st = VMR_OK;
        }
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

const char *vmr_sim_cell_field_name(const vmr_sim *s, int i)
{
    if (i >= 0 && i < F_COUNT)
        return field_names[i];
    if (i == F_COUNT && vmr_sim_polarity(s))
        return "polarity";
    return NULL;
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
    if (strcmp(name, "polarity") == 0) {
        /* the ABP polarity angle theta_c, reduced to (-pi, pi] */
        const double *th = vmr_sim_polarity(s);
        if (!th)
            return vmr_fail(VMR_ERR_NOTFOUND, "cell field 'polarity' needs active.model = abp");
        for (int c = 0; c < vmr_sim_ncells(s); c++)
            out[c] = atan2(sin(th[c]), cos(th[c]));
        return VMR_OK;
    }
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
