/* Tests of the tissue pictures: file formats and sizes, the colour modes, a
 * sheared box, and that cells crossing the periodic boundary are drawn whole
 * (read back pixel by pixel, with a control that shows the check can fail). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cairo.h>

#include "vmrheo/picture.h"

/* fontconfig and cairo keep process-lifetime caches that LeakSanitizer reports. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig\nleak:libcairo\nleak:libpango\nleak:libglib\n"
           "leak:libgobject\nleak:libharfbuzz\nleak:libfreetype\nleak:libpixman\n";
}

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && st.st_size > 0;
}

static void read_head(const char *path, char *buf, size_t n)
{
    memset(buf, 0, n);
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    size_t k = fread(buf, 1, n - 1, fp);
    fclose(fp);
    assert_true(k > 0);
}

static double *cell_areas(vmr_sim *s)
{
    int N = vmr_sim_ncells(s);
    double *a = malloc((size_t)N * sizeof *a);
    for (int c = 0; c < N; c++)
        a[c] = vmr_sim_cell_area(s, c);
    return a;
}

static void test_png_signature_and_size(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_png");
    assert_non_null(dir);
    vmr_sim *s = vmr_test_sim(36, 3.9, 11);
    assert_non_null(s);
    double *a = cell_areas(s);
    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    o.field = a;
    o.field_label = "cell area";
    o.width = 400;
    o.formats = VMR_PICTURE_PNG;
    char base[600], png[640], svg[640];
    snprintf(base, sizeof base, "%s/plain", dir);
    snprintf(png, sizeof png, "%s.png", base);
    snprintf(svg, sizeof svg, "%s.svg", base);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    assert_true(file_exists(png));
    assert_false(file_exists(svg)); /* only the requested format */

    unsigned char sig[8];
    FILE *fp = fopen(png, "rb");
    assert_non_null(fp);
    assert_int_equal(fread(sig, 1, 8, fp), 8);
    fclose(fp);
    static const unsigned char want[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    assert_memory_equal(sig, want, 8);

    vmr_picture_layout l;
    assert_int_equal(vmr_picture_get_layout(s, &o, &l), 0);
    int w = 0, h = 0;
    assert_int_equal(vmr_picture_png_size(png, &w, &h), 0);
    assert_int_equal(w, 400);
    assert_int_equal(h, l.height);
    /* the box keeps the aspect of the simulation box, and everything fits */
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    assert_int_equal(l.box_h, (int)nearbyint(l.box_w * Ly / Lx));
    assert_true(l.box_x > 0 && l.box_x + l.box_w < w);
    assert_true(l.box_y > 0 && l.box_y + l.box_h < h);
    assert_int_equal(h, l.box_y + l.box_h + l.box_x); /* bottom margin = side margin */

    /* a caption adds a line above the box and makes the picture taller */
    o.caption = "caption";
    vmr_picture_layout lc;
    assert_int_equal(vmr_picture_get_layout(s, &o, &lc), 0);
    assert_true(lc.box_y > l.box_y);
    assert_int_equal(lc.height - l.height, lc.box_y - l.box_y);
    snprintf(base, sizeof base, "%s/captioned", dir);
    snprintf(png, sizeof png, "%s.png", base);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    assert_int_equal(vmr_picture_png_size(png, &w, &h), 0);
    assert_int_equal(w, 400);
    assert_int_equal(h, lc.height);

    free(a);
    vmr_sim_free(&s);
}

static void test_svg_header(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_svg");
    vmr_sim *s = vmr_test_sim(25, 3.9, 3);
    assert_non_null(s);
    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    o.width = 300;
    o.formats = VMR_PICTURE_SVG;
    char base[600], png[640], svg[640];
    snprintf(base, sizeof base, "%s/t", dir);
    snprintf(png, sizeof png, "%s.png", base);
    snprintf(svg, sizeof svg, "%s.svg", base);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    assert_false(file_exists(png));
    char head[512];
    read_head(svg, head, sizeof head);
    assert_memory_equal(head, "<?xml", 5);
    assert_non_null(strstr(head, "<svg"));
    assert_non_null(strstr(head, "width=\"300"));
    vmr_sim_free(&s);
}

/* Decode a PNG into a cairo image surface (RGB24 or ARGB32). */
static cairo_surface_t *load_png(const char *path)
{
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    return img;
}

static void pixel(cairo_surface_t *img, int x, int y, int *r, int *g, int *b)
{
    unsigned char *d = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    uint32_t p;
    memcpy(&p, d + (size_t)y * stride + 4 * (size_t)x, 4);
    *r = (p >> 16) & 255;
    *g = (p >> 8) & 255;
    *b = p & 255;
}

/* Pixels inside the box (a 2 px rim excluded for the outline) that are
 * neither the solid-like yellow nor a dark edge: the white background or the
 * blue of the other class would show up here. *yellow counts the yellow. */
static int count_holes(cairo_surface_t *img, const vmr_picture_layout *l, int *yellow)
{
    int holes = 0, yel = 0;
    for (int y = l->box_y + 2; y < l->box_y + l->box_h - 2; y++)
        for (int x = l->box_x + 2; x < l->box_x + l->box_w - 2; x++) {
            int r, g, b;
            pixel(img, x, y, &r, &g, &b);
            if (b >= 128)
                holes++;
            else if (r > 200 && g > 170)
                yel++;
        }
    *yellow = yel;
    return holes;
}

/* Control: draw the unwrapped polygons alone, as a renderer without periodic
 * images would, and count the holes the same way. */
static int holes_without_images(vmr_sim *s, const vmr_picture_layout *l)
{
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, l->width, l->height);
    cairo_t *cr = cairo_create(img);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
    cairo_rectangle(cr, l->box_x, l->box_y, l->box_w, l->box_h);
    cairo_clip(cr);
    for (int c = 0; c < vmr_sim_ncells(s); c++) {
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
        for (int k = 0; k < n; k++) {
            double X = l->box_x + px[k] * l->box_w / Lx;
            double Y = l->box_y + l->box_h - py[k] * l->box_h / Ly;
            if (k == 0)
                cairo_move_to(cr, X, Y);
            else
                cairo_line_to(cr, X, Y);
        }
        cairo_close_path(cr);
    }
    cairo_set_source_rgb(cr, 0.98, 0.835, 0.176);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_stroke(cr);
    cairo_destroy(cr);
    cairo_surface_flush(img);
    int yel;
    int holes = count_holes(img, l, &yel);
    cairo_surface_destroy(img);
    return holes;
}

static void check_whole_cells(vmr_sim *s, const char *dir, const char *name)
{
    int N = vmr_sim_ncells(s);
    double *cls = malloc((size_t)N * sizeof *cls);
    for (int c = 0; c < N; c++)
        cls[c] = 1.0;
    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    o.field = cls;
    o.mode = VMR_PICTURE_CLASSES;
    o.width = 360;
    o.formats = VMR_PICTURE_PNG;
    char base[600], png[640];
    snprintf(base, sizeof base, "%s/%s", dir, name);
    snprintf(png, sizeof png, "%s.png", base);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    vmr_picture_layout l;
    assert_int_equal(vmr_picture_get_layout(s, &o, &l), 0);

    cairo_surface_t *img = load_png(png);
    assert_int_equal(cairo_image_surface_get_width(img), l.width);
    assert_int_equal(cairo_image_surface_get_height(img), l.height);
    int yellow = 0;
    int holes = count_holes(img, &l, &yellow);
    int inner = (l.box_w - 4) * (l.box_h - 4);
    cairo_surface_destroy(img);
    assert_int_equal(holes, 0);
    assert_true(yellow > inner / 2); /* mostly cell interiors, not edges */

    /* the same tissue has boundary cells: without images the check fails */
    assert_true(holes_without_images(s, &l) > 100);
    free(cls);
}

static void test_boundary_cells_whole(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_whole");
    vmr_sim *s = vmr_test_sim(49, 3.9, 5);
    assert_non_null(s);
    check_whole_cells(s, dir, "plain_box");
    vmr_sim_free(&s);
}

static int near(int r1, int g1, int b1, int r2, int g2, int b2)
{
    return abs(r1 - r2) + abs(g1 - g2) + abs(b1 - b2) < 24;
}

static void test_sheared_box(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_shear");
    vmr_sim *s = vmr_test_sim(49, 3.9, 7);
    assert_non_null(s);
    vmr_sim_affine_shear(s, 0.3);
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    assert_true(fabs(off) > 0.1 * Lx);
    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    char caption[128];
    assert_int_equal(vmr_picture_caption(s, caption, sizeof caption), 0);
    o.caption = caption;
    char base[600];
    snprintf(base, sizeof base, "%s/sheared", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    /* whole cells also across the sheared top and bottom edges */
    check_whole_cells(s, dir, "sheared_classes");

    /* The tissue continues across the edges: with a distinct colour per cell
     * and no edges drawn, the row just inside the top edge at x shows the
     * same cells as the row just inside the bottom at x - offset (the image
     * above the box is shifted by +offset), and the left and right columns
     * agree at equal heights. */
    int N = vmr_sim_ncells(s);
    double *f = malloc((size_t)N * sizeof *f);
    for (int c = 0; c < N; c++)
        f[c] = (c * 17) % N;
    vmr_picture_opts q;
    vmr_picture_opts_default(&q);
    q.field = f;
    q.width = 600;
    q.line_width = 0.0;
    q.box_outline = 0;
    q.formats = VMR_PICTURE_PNG;
    snprintf(base, sizeof base, "%s/continuity", dir);
    assert_int_equal(vmr_sim_picture(s, &q, base), 0);
    char png[640];
    snprintf(png, sizeof png, "%s.png", base);
    vmr_picture_layout l;
    assert_int_equal(vmr_picture_get_layout(s, &q, &l), 0);
    cairo_surface_t *img = load_png(png);
    double shift_px = off / Lx * l.box_w;
    int same = 0, wrong = 0, n = 0, side = 0;
    for (int i = 0; i < l.box_w; i++) {
        int r1, g1, b1, r2, g2, b2, r3, g3, b3;
        pixel(img, l.box_x + i, l.box_y + 1, &r1, &g1, &b1);
        int ib = (int)lround(fmod(i - shift_px + 2.0 * l.box_w, (double)l.box_w));
        int iw = (int)lround(fmod(i + shift_px + 2.0 * l.box_w, (double)l.box_w));
        pixel(img, l.box_x + ib % l.box_w, l.box_y + l.box_h - 2, &r2, &g2, &b2);
        pixel(img, l.box_x + iw % l.box_w, l.box_y + l.box_h - 2, &r3, &g3, &b3);
        same += near(r1, g1, b1, r2, g2, b2);
        wrong += near(r1, g1, b1, r3, g3, b3);
        n++;
    }
    for (int j = 0; j < l.box_h; j++) {
        int r1, g1, b1, r2, g2, b2;
        pixel(img, l.box_x + 1, l.box_y + j, &r1, &g1, &b1);
        pixel(img, l.box_x + l.box_w - 2, l.box_y + j, &r2, &g2, &b2);
        side += near(r1, g1, b1, r2, g2, b2);
    }
    cairo_surface_destroy(img);
    /* edges crossing between the two rows, and antialiasing, make up the rest */
    assert_true(same > 0.75 * n);
    assert_true(wrong < 0.3 * n); /* the comparison tells the shift's sign */
    assert_true(side > 0.75 * l.box_h);
    free(f);
    vmr_sim_free(&s);
}

static void test_modes(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_modes");
    vmr_sim *s = vmr_test_sim(36, 3.9, 9);
    assert_non_null(s);
    int N = vmr_sim_ncells(s);
    double *f = malloc((size_t)N * sizeof *f);
    char base[600], png[640];

    /* classes: alternate 0 / 1, both colours must appear inside the box */
    for (int c = 0; c < N; c++)
        f[c] = c % 2;
    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    o.field = f;
    o.mode = VMR_PICTURE_CLASSES;
    o.class_labels[0] = "fluid";
    o.class_labels[1] = "jammed";
    o.width = 320;
    snprintf(base, sizeof base, "%s/classes", dir);
    snprintf(png, sizeof png, "%s.png", base);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    vmr_picture_layout l;
    assert_int_equal(vmr_picture_get_layout(s, &o, &l), 0);
    cairo_surface_t *img = load_png(png);
    int nblue = 0, nyellow = 0;
    for (int y = l.box_y + 2; y < l.box_y + l.box_h - 2; y++)
        for (int x = l.box_x + 2; x < l.box_x + l.box_w - 2; x++) {
            int r, g, b;
            pixel(img, x, y, &r, &g, &b);
            if (b > 150 && r < 100)
                nblue++;
            if (r > 200 && g > 170 && b < 100)
                nyellow++;
        }
    cairo_surface_destroy(img);
    assert_true(nblue > 1000);
    assert_true(nyellow > 1000);

    /* continuous, automatic and given range, and NaN values */
    for (int c = 0; c < N; c++)
        f[c] = c;
    f[0] = NAN;
    o.mode = VMR_PICTURE_CONTINUOUS;
    o.field_label = "cell index";
    snprintf(base, sizeof base, "%s/continuous", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    o.vmin = 0.0;
    o.vmax = 10.0;
    o.line_width = 0.0;
    o.box_outline = 0;
    snprintf(base, sizeof base, "%s/range", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    snprintf(png, sizeof png, "%s.png", base);
    /* distinct colours: the map is actually applied */
    img = load_png(png);
    uint32_t seen[64];
    int nseen = 0;
    for (int y = l.box_y + 2; y < l.box_y + l.box_h - 2 && nseen < 64; y += 3)
        for (int x = l.box_x + 2; x < l.box_x + l.box_w - 2 && nseen < 64; x += 3) {
            int r, g, b;
            pixel(img, x, y, &r, &g, &b);
            uint32_t v = (uint32_t)(r << 16 | g << 8 | b);
            int k = 0;
            while (k < nseen && seen[k] != v)
                k++;
            if (k == nseen)
                seen[nseen++] = v;
        }
    cairo_surface_destroy(img);
    assert_true(nseen >= 8);

    /* plain: no field, no colour bar, so the box gets the space */
    vmr_picture_opts p;
    vmr_picture_opts_default(&p);
    p.width = 320;
    vmr_picture_layout lp;
    assert_int_equal(vmr_picture_get_layout(s, &p, &lp), 0);
    assert_true(lp.box_w > l.box_w);
    snprintf(base, sizeof base, "%s/plain", dir);
    assert_int_equal(vmr_sim_picture(s, NULL, base), 0);

    /* the smallest width still lays out a caption and a colour bar */
    o.width = 64;
    o.caption = "a long caption that cannot fit into sixty-four pixels";
    o.line_width = 1.0;
    snprintf(base, sizeof base, "%s/tiny", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), 0);
    snprintf(png, sizeof png, "%s.png", base);
    int w, h;
    assert_int_equal(vmr_picture_png_size(png, &w, &h), 0);
    assert_int_equal(w, 64);
    assert_int_equal(vmr_picture_get_layout(s, &o, &l), 0);
    assert_int_equal(h, l.height);
    free(f);
    vmr_sim_free(&s);
}

static void test_caption_and_errors(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("picture_err");
    vmr_sim *s = vmr_test_sim(16, 3.9, 2);
    assert_non_null(s);
    char cap[128];
    assert_int_equal(vmr_picture_caption(s, cap, sizeof cap), 0);
    assert_string_equal(cap, "p0 = 3.90  T = 2e-4  strain = 0.00  t = 0");
    assert_int_equal(vmr_sim_run(s, 5), 0);
    assert_int_equal(vmr_picture_caption(s, cap, sizeof cap), 0);
    assert_non_null(strstr(cap, "t = 0.05"));
    char small[10];
    assert_int_equal(vmr_picture_caption(s, small, sizeof small), VMR_ERR_INVALID);

    vmr_picture_opts o;
    vmr_picture_opts_default(&o);
    o.width = 10;
    char base[600];
    snprintf(base, sizeof base, "%s/x", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), VMR_ERR_INVALID);
    o.width = 200;
    o.mode = 7;
    assert_int_equal(vmr_sim_picture(s, &o, base), VMR_ERR_INVALID);
    o.mode = VMR_PICTURE_CONTINUOUS;
    snprintf(base, sizeof base, "%s/no/such/dir/x", dir);
    assert_int_equal(vmr_sim_picture(s, &o, base), VMR_ERR_IO);
    assert_non_null(strstr(vmr_error_detail(), "no/such/dir"));

    /* the PNG reader refuses what is not a PNG */
    char txt[640];
    snprintf(txt, sizeof txt, "%s/not.png", dir);
    FILE *fp = fopen(txt, "wb");
    fputs("this is not a PNG file at all, really", fp);
    fclose(fp);
    int w, h;
    assert_int_equal(vmr_picture_png_size(txt, &w, &h), VMR_ERR_FORMAT);
    snprintf(txt, sizeof txt, "%s/missing.png", dir);
    assert_int_equal(vmr_picture_png_size(txt, &w, &h), VMR_ERR_IO);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_signature_and_size),
        cmocka_unit_test(test_svg_header),
        cmocka_unit_test(test_boundary_cells_whole),
        cmocka_unit_test(test_sheared_box),
        cmocka_unit_test(test_modes),
        cmocka_unit_test(test_caption_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
