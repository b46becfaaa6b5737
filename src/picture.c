/* Pictures of the tissue with cairo: cells filled by a per-cell field, seen
 * through the periodic Lees-Edwards box.
 *
 * A cell polygon is unwrapped around its first vertex, so a cell that crosses
 * the boundary sticks out of the box on one side and is missing on the other.
 * Drawing every periodic image that can overlap the box (shifts i Lx + j off,
 * j Ly) and clipping to the box puts the missing parts back, and the sheared
 * images above and below line up with the offset.
 *
 * Both formats are rendered into memory and handed to vmr_write_file_atomic,
 * so a file under its final name is always a complete picture. Built
 * without cairo (VMR_WITH_CAIRO=OFF), vmr_sim_picture fails with
 * VMR_ERR_UNSUPPORTED; the layout, the caption and the PNG reader work.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/picture.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if VMR_HAVE_CAIRO
#include <cairo.h>
#include <cairo-svg.h>
#endif

#include "buf.h"
#include "internal.h"

#define PIC_MIN_WIDTH 64
#define PIC_MAX_WIDTH 16384
#define PIC_MAX_HEIGHT 32767 /* cairo's limit for image surfaces */

typedef struct rgb {
    double r, g, b;
} rgb;

void vmr_picture_opts_default(vmr_picture_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mode = VMR_PICTURE_CONTINUOUS;
    o->vmin = o->vmax = NAN;
    o->class_labels[0] = "liquid-like";
    o->class_labels[1] = "solid-like";
    o->width = 800;
    o->line_width = 1.0;
    o->box_outline = 1;
}

#if VMR_HAVE_CAIRO
/* Viridis sampled at nine equally spaced points; linear interpolation between
 * them stays within a fraction of a percent of the full map, and keeps the
 * lightness monotonic so that the map reads correctly in grey scale too. */
#define PIC_NMAP 9
static const unsigned char pic_map[PIC_NMAP][3] = {
    {68, 1, 84},    {72, 40, 120},  {62, 73, 137},   {49, 104, 142}, {38, 130, 142},
    {31, 158, 137}, {53, 183, 121}, {110, 206, 88},  {253, 231, 37},
};

static const rgb pic_class_color[2] = {
    {0.231, 0.435, 0.800}, /* blue: liquid-like */
    {0.980, 0.835, 0.176}, /* yellow: solid-like */
};
static const rgb pic_plain = {0.855, 0.890, 0.929};
static const rgb pic_missing = {0.62, 0.62, 0.62}; /* NaN values */
static const rgb pic_edge = {0.10, 0.10, 0.12};
static const rgb pic_text = {0.0, 0.0, 0.0};


static rgb map_color(double u)
{
    if (!(u > 0.0))
        u = 0.0; /* also catches NaN, which callers handle before */
    if (u > 1.0)
        u = 1.0;
    double t = u * (PIC_NMAP - 1);
    int k = (int)floor(t);
    if (k >= PIC_NMAP - 1)
        k = PIC_NMAP - 2;
    double f = t - k;
    rgb c;
    c.r = ((1.0 - f) * pic_map[k][0] + f * pic_map[k + 1][0]) / 255.0;
    c.g = ((1.0 - f) * pic_map[k][1] + f * pic_map[k + 1][1]) / 255.0;
    c.b = ((1.0 - f) * pic_map[k][2] + f * pic_map[k + 1][2]) / 255.0;
    return c;
}
#endif

/* Scientific notation without the zero padding of printf ("2e-4", not
 * "2.000000e-04"), which is what a reader expects in a caption. */
static void fmt_compact(char *buf, size_t n, double v)
{
    if (v == 0.0 || !isfinite(v) || (fabs(v) >= 1e-2 && fabs(v) < 1e4)) {
        snprintf(buf, n, "%.3g", v);
        return;
    }
    char tmp[24]; /* "%.2e" of a double needs at most 10 characters */
    snprintf(tmp, sizeof tmp, "%.2e", v);
    char *e = strchr(tmp, 'e');
    if (!e) {
        snprintf(buf, n, "%s", tmp);
        return;
    }
    *e = '\0';
    /* trim trailing zeros of the mantissa, then a dangling point */
    char *end = e - 1;
    while (end > tmp && *end == '0')
        *end-- = '\0';
    if (*end == '.')
        *end = '\0';
    int ex = atoi(e + 1);
    snprintf(buf, n, "%se%d", tmp, ex);
}

int vmr_picture_caption(const vmr_sim *s, char *buf, size_t size)
{
    if (!s || !buf || size == 0)
        return vmr_fail(VMR_ERR_INVALID, "picture caption: no simulation or buffer");
    const vmr_params *p = vmr_sim_params(s);
    char tstr[48], timestr[48];
    fmt_compact(tstr, sizeof tstr, p->T);
    snprintf(timestr, sizeof timestr, "%.6g", vmr_sim_time(s));
    int n = snprintf(buf, size, "p0 = %.2f  T = %s  strain = %.2f  t = %s", p->p0, tstr,
                     vmr_sim_strain(s), timestr);
    if (n < 0 || (size_t)n >= size)
        return vmr_fail(VMR_ERR_INVALID, "picture caption: buffer of %zu bytes is too small", size);
    return 0;
}

/* Sizes derived from the width, shared by the layout and the drawing. */
typedef struct pic_geom {
    vmr_picture_layout l;
    double fs;      /* font size in pixels */
    int margin;
    int panel_x;    /* left edge of the colour bar / legend */
    int panel_w;
    int cap_h;
} pic_geom;

static int has_text(const char *t)
{
    return t && t[0] != '\0';
}

static int compute_geom(const vmr_sim *s, const vmr_picture_opts *o, pic_geom *g)
{
    if (o->width < PIC_MIN_WIDTH || o->width > PIC_MAX_WIDTH)
        return vmr_fail(VMR_ERR_INVALID, "picture: width %d outside [%d, %d]", o->width,
                        PIC_MIN_WIDTH, PIC_MAX_WIDTH);
    if (o->mode != VMR_PICTURE_CONTINUOUS && o->mode != VMR_PICTURE_CLASSES)
        return vmr_fail(VMR_ERR_INVALID, "picture: unknown mode %d", o->mode);
    if (!(o->line_width >= 0.0) || o->line_width > 100.0)
        return vmr_fail(VMR_ERR_INVALID, "picture: line width %g outside [0, 100]", o->line_width);
    if (o->formats & ~(VMR_PICTURE_PNG | VMR_PICTURE_SVG))
        return vmr_fail(VMR_ERR_INVALID, "picture: unknown format flags %#x", (unsigned)o->formats);
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    if (!(Lx > 0.0) || !(Ly > 0.0) || !isfinite(Lx) || !isfinite(Ly) || !isfinite(off))
        return vmr_fail(VMR_ERR_NUMERIC, "picture: box %g x %g (offset %g) cannot be drawn", Lx, Ly,
                        off);
    int W = o->width;
    memset(g, 0, sizeof *g);
    g->fs = W / 50.0 < 9.0 ? 9.0 : W / 50.0;
    g->margin = (int)lround(W * 0.025);
    if (g->margin < 4)
        g->margin = 4;
    g->panel_w = o->field ? (int)lround(W * 0.2) : 0;
    g->cap_h = has_text(o->caption) ? (int)lround(g->fs * 1.8) : 0;
    int bw = W - 2 * g->margin - g->panel_w;
    double bh = nearbyint(bw * (Ly / Lx));
    if (bh < 1.0)
        bh = 1.0;
    g->l.width = W;
    g->l.box_x = g->margin;
    g->l.box_y = g->margin + g->cap_h;
    g->l.box_w = bw;
    if (bh > PIC_MAX_HEIGHT)
        return vmr_fail(VMR_ERR_INVALID, "picture: box aspect %g gives a picture too tall", Ly / Lx);
    g->l.box_h = (int)bh;
    g->panel_x = g->l.box_x + bw + g->margin;
    /* the legend or colour bar must fit beside the box even when it is flat */
    int need = 0;
    if (o->field)
        need = (int)ceil(o->mode == VMR_PICTURE_CLASSES ? 3.5 * g->fs : 6.0 * g->fs);
    int content = g->l.box_h > need ? g->l.box_h : need;
    g->l.height = g->l.box_y + content + g->margin;
    if (g->l.height > PIC_MAX_HEIGHT)
        return vmr_fail(VMR_ERR_INVALID, "picture: height %d too large", g->l.height);
    return 0;
}

int vmr_picture_get_layout(const vmr_sim *s, const vmr_picture_opts *o, vmr_picture_layout *out)
{
    if (!s || !out)
        return vmr_fail(VMR_ERR_INVALID, "picture layout: no simulation or output");
    vmr_picture_opts d;
    if (!o) {
        vmr_picture_opts_default(&d);
        o = &d;
    }
    pic_geom g;
    int st = compute_geom(s, o, &g);
    if (st)
        return st;
    *out = g.l;
    return 0;
}

#if VMR_HAVE_CAIRO

static void set_color(cairo_t *cr, rgb c)
{
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

/* Font size at which text fits into maxw pixels (never above fs), so long
 * labels shrink instead of running off the picture. */
static double fit_font(cairo_t *cr, const char *text, double fs, double maxw)
{
    cairo_set_font_size(cr, fs);
    cairo_text_extents_t e;
    cairo_text_extents(cr, text, &e);
    if (e.x_advance > maxw && e.x_advance > 0.0) {
        fs *= maxw / e.x_advance;
        if (fs < 5.0)
            fs = 5.0;
        cairo_set_font_size(cr, fs);
    }
    return fs;
}

static void field_range(const vmr_picture_opts *o, int n, double *lo, double *hi)
{
    if (isfinite(o->vmin) && isfinite(o->vmax) && o->vmin < o->vmax) {
        *lo = o->vmin;
        *hi = o->vmax;
        return;
    }
    double a = INFINITY, b = -INFINITY;
    for (int c = 0; c < n; c++) {
        double v = o->field[c];
        if (!isfinite(v))
            continue;
        if (v < a)
            a = v;
        if (v > b)
            b = v;
    }
    if (!(a <= b)) {
        a = 0.0;
        b = 1.0;
    } else if (a == b) {
        double d = a == 0.0 ? 0.5 : 0.05 * fabs(a);
        a -= d;
        b += d;
    }
    *lo = a;
    *hi = b;
}

static rgb cell_color(const vmr_picture_opts *o, int c, double lo, double hi)
{
    if (!o->field)
        return pic_plain;
    double v = o->field[c];
    if (isnan(v))
        return pic_missing;
    if (o->mode == VMR_PICTURE_CLASSES)
        return pic_class_color[v >= 0.5 ? 1 : 0];
    return map_color((v - lo) / (hi - lo));
}

/* Box-to-device transform: y points up in the simulation, down on the page. */
typedef struct pic_xf {
    double x0, y1, sx, sy;
} pic_xf;

/* Add the periodic images of polygon (px, py) that can overlap the box to the
 * current path. The ranges follow from the polygon's bounding box, so a cell
 * larger than the usual one-cell overhang is still complete. */
static void path_images(cairo_t *cr, const pic_xf *xf, const double *px, const double *py, int n,
                        double Lx, double Ly, double off)
{
    double xmin = px[0], xmax = px[0], ymin = py[0], ymax = py[0];
    for (int k = 1; k < n; k++) {
        xmin = fmin(xmin, px[k]);
        xmax = fmax(xmax, px[k]);
        ymin = fmin(ymin, py[k]);
        ymax = fmax(ymax, py[k]);
    }
    int jlo = (int)floor(-ymax / Ly), jhi = (int)ceil((Ly - ymin) / Ly);
    for (int j = jlo; j <= jhi; j++) {
        double dy = j * Ly;
        if (ymax + dy <= 0.0 || ymin + dy >= Ly)
            continue;
        double sh = j * off;
        int ilo = (int)floor((-xmax - sh) / Lx), ihi = (int)ceil((Lx - xmin - sh) / Lx);
        for (int i = ilo; i <= ihi; i++) {
            double dx = i * Lx + sh;
            if (xmax + dx <= 0.0 || xmin + dx >= Lx)
                continue;
            for (int k = 0; k < n; k++) {
                double X = xf->x0 + (px[k] + dx) * xf->sx;
                double Y = xf->y1 - (py[k] + dy) * xf->sy;
                if (k == 0)
                    cairo_move_to(cr, X, Y);
                else
                    cairo_line_to(cr, X, Y);
            }
            cairo_close_path(cr);
        }
    }
}

static int polygon_ok(const double *px, const double *py, int n)
{
    for (int k = 0; k < n; k++)
        if (!isfinite(px[k]) || !isfinite(py[k]))
            return 0;
    return n >= 3;
}

static void draw_colorbar(cairo_t *cr, const pic_geom *g, const vmr_picture_opts *o, double lo,
                          double hi)
{
    double fs = g->fs;
    double bx = g->panel_x, bwid = fs;
    double top = g->l.box_y + 0.6 * fs;
    double bot = g->l.box_y + (g->l.box_h > 6.0 * fs ? g->l.box_h : 6.0 * fs) - 0.6 * fs;
    cairo_pattern_t *pat = cairo_pattern_create_linear(0.0, bot, 0.0, top);
    for (int k = 0; k < PIC_NMAP; k++)
        cairo_pattern_add_color_stop_rgb(pat, (double)k / (PIC_NMAP - 1), pic_map[k][0] / 255.0,
                                          pic_map[k][1] / 255.0, pic_map[k][2] / 255.0);
    cairo_rectangle(cr, bx, top, bwid, bot - top);
    cairo_set_source(cr, pat);
    cairo_fill_preserve(cr);
    cairo_pattern_destroy(pat);
    set_color(cr, pic_edge);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);

    /* five ticks including both ends: the range is always readable */
    double avail = g->l.width - (bx + bwid + 0.3 * fs) - 0.3 * g->margin;
    double lab_w = has_text(o->field_label) ? 1.4 * fs : 0.0;
    double tick_fs = fs * 0.85;
    char t[5][32];
    double maxw = 0.0;
    cairo_set_font_size(cr, tick_fs);
    for (int k = 0; k < 5; k++) {
        snprintf(t[k], sizeof t[k], "%.3g", lo + (hi - lo) * k / 4.0);
        cairo_text_extents_t e;
        cairo_text_extents(cr, t[k], &e);
        if (e.x_advance > maxw)
            maxw = e.x_advance;
    }
    if (maxw > avail - lab_w && maxw > 0.0)
        tick_fs *= (avail - lab_w > 1.0 ? avail - lab_w : 1.0) / maxw;
    if (tick_fs < 5.0)
        tick_fs = 5.0;
    cairo_set_font_size(cr, tick_fs);
    maxw = 0.0;
    for (int k = 0; k < 5; k++) {
        double y = bot + (top - bot) * k / 4.0;
        cairo_move_to(cr, bx + bwid, y);
        cairo_line_to(cr, bx + bwid + 0.25 * fs, y);
        cairo_stroke(cr);
        cairo_text_extents_t e;
        cairo_text_extents(cr, t[k], &e);
        if (e.x_advance > maxw)
            maxw = e.x_advance;
        set_color(cr, pic_text);
        cairo_move_to(cr, bx + bwid + 0.35 * fs, y - (e.y_bearing + e.height / 2.0));
        cairo_show_text(cr, t[k]);
        set_color(cr, pic_edge);
    }
    if (has_text(o->field_label)) {
        double lx = bx + bwid + 0.35 * fs + maxw + 0.3 * fs;
        double fsl = fit_font(cr, o->field_label, fs, bot - top);
        cairo_text_extents_t e;
        cairo_text_extents(cr, o->field_label, &e);
        cairo_save(cr);
        /* read bottom to top along the bar, centred on it */
        cairo_translate(cr, lx + fsl * 0.8, (top + bot) / 2.0);
        cairo_rotate(cr, -0.5 * 3.14159265358979323846);
        set_color(cr, pic_text);
        cairo_move_to(cr, -e.x_advance / 2.0, 0.0);
        cairo_show_text(cr, o->field_label);
        cairo_restore(cr);
    }
}

static void draw_legend(cairo_t *cr, const pic_geom *g, const vmr_picture_opts *o)
{
    double fs = g->fs;
    for (int k = 0; k < 2; k++) {
        double y = g->l.box_y + 0.5 * fs + k * 1.6 * fs;
        cairo_rectangle(cr, g->panel_x, y, fs, fs);
        set_color(cr, pic_class_color[k]);
        cairo_fill_preserve(cr);
        set_color(cr, pic_edge);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
        const char *lab = o->class_labels[k];
        if (!has_text(lab))
            continue;
        double lx = g->panel_x + 1.4 * fs;
        fit_font(cr, lab, fs, g->l.width - lx - 0.3 * g->margin);
        cairo_text_extents_t e;
        cairo_text_extents(cr, lab, &e);
        set_color(cr, pic_text);
        cairo_move_to(cr, lx, y + fs / 2.0 - (e.y_bearing + e.height / 2.0));
        cairo_show_text(cr, lab);
    }
}

static int render(cairo_t *cr, vmr_sim *s, const vmr_picture_opts *o, const pic_geom *g)
{
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    const vmr_picture_layout *l = &g->l;
    int N = vmr_sim_ncells(s);
    double lo = 0.0, hi = 1.0;
    if (o->field && o->mode == VMR_PICTURE_CONTINUOUS)
        field_range(o, N, &lo, &hi);

    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

    pic_xf xf = {l->box_x, (double)l->box_y + l->box_h, l->box_w / Lx, l->box_h / Ly};
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];

    cairo_save(cr);
    cairo_rectangle(cr, l->box_x, l->box_y, l->box_w, l->box_h);
    cairo_clip(cr);
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
    for (int c = 0; c < N; c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
        if (n > VMR_MAX_SIDES || !polygon_ok(px, py, n)) {
            cairo_restore(cr);
            return vmr_fail(VMR_ERR_NUMERIC, "picture: cell %d has a broken polygon (%d sides)", c, n);
        }
        path_images(cr, &xf, px, py, n, Lx, Ly, off);
        set_color(cr, cell_color(o, c, lo, hi));
        cairo_fill(cr);
    }
    /* edges go on top of all fills, in one path, so that the seams between
     * antialiased neighbours are covered */
    if (o->line_width > 0.0) {
        for (int c = 0; c < N; c++) {
            int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
            path_images(cr, &xf, px, py, n, Lx, Ly, off);
        }
        cairo_set_line_width(cr, o->line_width);
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
        set_color(cr, pic_edge);
        cairo_stroke(cr);
    }
    cairo_restore(cr);

    if (o->box_outline) {
        double w = o->line_width > 1.0 ? o->line_width : 1.0;
        cairo_set_line_width(cr, w);
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
        cairo_rectangle(cr, l->box_x, l->box_y, l->box_w, l->box_h);
        set_color(cr, pic_edge);
        cairo_stroke(cr);
    }
    if (has_text(o->caption)) {
        fit_font(cr, o->caption, g->fs, l->width - 2.0 * g->margin);
        cairo_font_extents_t fe;
        cairo_font_extents(cr, &fe);
        set_color(cr, pic_text);
        cairo_move_to(cr, g->margin, g->margin + (g->cap_h + fe.ascent - fe.descent) / 2.0);
        cairo_show_text(cr, o->caption);
    }
    if (o->field) {
        if (o->mode == VMR_PICTURE_CLASSES)
            draw_legend(cr, g, o);
        else
            draw_colorbar(cr, g, o, lo, hi);
    }
    cairo_status_t cs = cairo_status(cr);
    if (cs != CAIRO_STATUS_SUCCESS)
        return vmr_fail(cs == CAIRO_STATUS_NO_MEMORY ? VMR_ERR_NOMEM : VMR_ERR_IO,
                        "picture: cairo: %s", cairo_status_to_string(cs));
    return 0;
}

static cairo_status_t membuf_write(void *closure, const unsigned char *data, unsigned int len)
{
    return vmr_buf_append(closure, data, len) ? CAIRO_STATUS_NO_MEMORY : CAIRO_STATUS_SUCCESS;
}

static char *join_ext(const char *base, const char *ext)
{
    size_t n = strlen(base) + strlen(ext) + 1;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s%s", base, ext);
    return p;
}

static int cairo_fail(cairo_status_t cs, const char *path)
{
    return vmr_fail(cs == CAIRO_STATUS_NO_MEMORY ? VMR_ERR_NOMEM : VMR_ERR_IO,
                    "cannot write %s: cairo: %s", path, cairo_status_to_string(cs));
}

static int write_png(vmr_sim *s, const vmr_picture_opts *o, const pic_geom *g, const char *path)
{
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, g->l.width, g->l.height);
    cairo_status_t cs = cairo_surface_status(sf);
    if (cs != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        return cairo_fail(cs, path);
    }
    cairo_t *cr = cairo_create(sf);
    int st = render(cr, s, o, g);
    cairo_destroy(cr);
    vmr_buf b = {0};
    if (!st) {
        cairo_surface_flush(sf);
        cs = cairo_surface_write_to_png_stream(sf, membuf_write, &b);
        if (cs != CAIRO_STATUS_SUCCESS)
            st = cairo_fail(cs, path);
    }
    cairo_surface_destroy(sf);
    if (!st)
        st = vmr_write_file_atomic(path, b.data, b.len);
    vmr_buf_free(&b);
    return st;
}

static int write_svg(vmr_sim *s, const vmr_picture_opts *o, const pic_geom *g, const char *path)
{
    vmr_buf b = {0};
    cairo_surface_t *sf =
        cairo_svg_surface_create_for_stream(membuf_write, &b, g->l.width, g->l.height);
    cairo_status_t cs = cairo_surface_status(sf);
    if (cs != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        vmr_buf_free(&b);
        return cairo_fail(cs, path);
    }
#if CAIRO_VERSION >= CAIRO_VERSION_ENCODE(1, 16, 0)
    /* one SVG unit per pixel of the PNG, so both open at the same size */
    cairo_svg_surface_set_document_unit(sf, CAIRO_SVG_UNIT_PX);
#endif
    cairo_t *cr = cairo_create(sf);
    int st = render(cr, s, o, g);
    cairo_destroy(cr);
    /* the SVG is only complete in the buffer after finish */
    cairo_surface_finish(sf);
    cs = cairo_surface_status(sf);
    if (!st && cs != CAIRO_STATUS_SUCCESS)
        st = cairo_fail(cs, path);
    cairo_surface_destroy(sf);
    if (!st)
        st = vmr_write_file_atomic(path, b.data, b.len);
    vmr_buf_free(&b);
    return st;
}

int vmr_sim_picture(vmr_sim *s, const vmr_picture_opts *o, const char *base)
{
    if (!s || !base || !base[0])
        return vmr_fail(VMR_ERR_INVALID, "picture: no simulation or file name");
    vmr_picture_opts d;
    if (!o) {
        vmr_picture_opts_default(&d);
        o = &d;
    }
    pic_geom g;
    int st = compute_geom(s, o, &g);
    if (st)
        return st;
    int formats = o->formats ? o->formats : (VMR_PICTURE_PNG | VMR_PICTURE_SVG);
    static const char *const ext[2] = {".png", ".svg"};
    for (int k = 0; k < 2 && !st; k++) {
        if (!(formats & (1 << k)))
            continue;
        char *path = join_ext(base, ext[k]);
        if (!path)
            return vmr_fail(VMR_ERR_NOMEM, "picture %s", base);
        st = k == 0 ? write_png(s, o, &g, path) : write_svg(s, o, &g, path);
        free(path);
    }
    return st;
}

#else /* !VMR_HAVE_CAIRO */

int vmr_sim_picture(vmr_sim *s, const vmr_picture_opts *o, const char *base)
{
    return vmr_fail(VMR_ERR_UNSUPPORTED, "picture %s: vmrheo was built without cairo (VMR_WITH_CAIRO=OFF)",
                    base ? base : "");
}

#endif

int vmr_picture_png_size(const char *path, int *w, int *h)
{
    if (!path || !w || !h)
        return vmr_fail(VMR_ERR_INVALID, "png size: no path or output");
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return vmr_fail(VMR_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    unsigned char b[24];
    size_t n = fread(b, 1, sizeof b, fp);
    fclose(fp);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n < sizeof b || memcmp(b, sig, 8) != 0 || memcmp(b + 12, "IHDR", 4) != 0)
        return vmr_fail(VMR_ERR_FORMAT, "%s is not a PNG file", path);
    unsigned long W = (unsigned long)b[16] << 24 | (unsigned long)b[17] << 16 |
                      (unsigned long)b[18] << 8 | b[19];
    unsigned long H = (unsigned long)b[20] << 24 | (unsigned long)b[21] << 16 |
                      (unsigned long)b[22] << 8 | b[23];
    /* the PNG specification caps dimensions at 2^31 - 1 */
    if (W == 0 || H == 0 || W > 0x7fffffffUL || H > 0x7fffffffUL)
        return vmr_fail(VMR_ERR_FORMAT, "%s: bad PNG size %lu x %lu", path, W, H);
    *w = (int)W;
    *h = (int)H;
    return 0;
}
