/* Tests of the exports: the .vtp file parsed back by a small reader, and
 * HDF5 trajectories read back bit for bit, with the .partial protocol. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core.h"
#include "vmrheo/export.h"
#include "vmrheo/picture.h"
#include "vmrheo/plot.h"

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_int_equal(fread(b, 1, (size_t)n, fp), (size_t)n);
    b[n] = '\0';
    fclose(fp);
    return b;
}

/* Integer value of attribute key="..." in the first tag after p. */
static long attr_long(const char *p, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, "%s=\"", key);
    const char *q = strstr(p, pat);
    assert_non_null(q);
    return strtol(q + strlen(pat), NULL, 10);
}

/* Numbers of the DataArray called name inside the section that starts at
 * the tag sect: returns the count and up to max values. */
static int data_array(const char *doc, const char *sect, const char *name, double *vals, int max)
{
    const char *s = strstr(doc, sect);
    assert_non_null(s);
    char endtag[64];
    snprintf(endtag, sizeof endtag, "</%s", sect + 1);
    const char *e = strstr(s, endtag);
    assert_non_null(e);
    char pat[128];
    snprintf(pat, sizeof pat, "Name=\"%s\"", name);
    const char *a = strstr(s, pat);
    if (!a || a > e)
        return -1;
    const char *p = strchr(a, '>') + 1;
    const char *stop = strstr(p, "</DataArray>");
    int n = 0;
    while (p < stop) {
        char *end;
        double v = strtod(p, &end);
        if (end == p) {
            p++;
            continue;
        }
        if (n < max)
            vals[n] = v;
        n++;
        p = end;
    }
    return n;
}

static void test_vtp(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("export_vtp");
    vmr_sim *s = vmr_test_sim(36, 3.9, 21);
    assert_non_null(s);
    vmr_sim_affine_shear(s, 0.3);
    int N = vmr_sim_ncells(s);
    double *shape = malloc((size_t)N * sizeof *shape), *sxy = malloc((size_t)N * sizeof *sxy);
    for (int c = 0; c < N; c++) {
        shape[c] = vmr_sim_cell_perimeter(s, c) / sqrt(vmr_sim_cell_area(s, c));
        sxy[c] = -0.1 * c + 1.0 / 3.0;
    }
    vmr_field fields[2] = {{"shape_index", shape}, {"sigma<xy>", sxy}};
    char path[600];
    snprintf(path, sizeof path, "%s/t.vtp", dir);
    assert_int_equal(vmr_sim_write_vtp(s, fields, 2, path), 0);
    char *doc = slurp(path);
    assert_memory_equal(doc, "<?xml", 5);
    assert_non_null(strstr(doc, "<VTKFile type=\"PolyData\""));

    int P = 0;
    for (int c = 0; c < N; c++)
        P += vmr_sim_cell_polygon(s, c, NULL, NULL, 0);
    const char *piece = strstr(doc, "<Piece");
    assert_non_null(piece);
    assert_int_equal(attr_long(piece, "NumberOfPolys"), N);
    assert_int_equal(attr_long(piece, "NumberOfPoints"), P);

    size_t cap = (size_t)(3 * P + 8);
    double *v = malloc(cap * sizeof *v);
    assert_int_equal(data_array(doc, "<Polys", "connectivity", v, (int)cap), P);
    for (int i = 0; i < P; i++)
        assert_true(v[i] == i);
    assert_int_equal(data_array(doc, "<Polys", "offsets", v, (int)cap), N);
    int prev = 0;
    for (int c = 0; c < N; c++) {
        int sides = vmr_sim_cell_polygon(s, c, NULL, NULL, 0);
        assert_int_equal((int)v[c], prev + sides); /* end offsets, no leading 0 */
        prev = (int)v[c];
    }
    /* points are the unwrapped polygons, exactly */
    assert_int_equal(data_array(doc, "<Points", "Points", v, (int)cap), 3 * P);
    int k = 0;
    for (int c = 0; c < N; c++) {
        double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
        int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
        for (int j = 0; j < n; j++, k++) {
            assert_true(v[3 * k] == px[j]);
            assert_true(v[3 * k + 1] == py[j]);
            assert_true(v[3 * k + 2] == 0.0);
        }
    }
    /* every CellData array has one value per cell; fields survive exactly */
    const char *names[] = {"cell_id", "species", "area", "perimeter", "shape_index",
                           "sigma&lt;xy&gt;"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        assert_int_equal(data_array(doc, "<CellData", names[i], v, (int)cap), N);
    assert_int_equal(data_array(doc, "<CellData", "shape_index", v, (int)cap), N);
    for (int c = 0; c < N; c++)
        assert_true(v[c] == shape[c]);
    assert_int_equal(data_array(doc, "<CellData", "sigma&lt;xy&gt;", v, (int)cap), N);
    for (int c = 0; c < N; c++)
        assert_true(v[c] == sxy[c]);
    assert_int_equal(data_array(doc, "<PointData", "vertex_id", v, (int)cap), P);
    assert_null(strstr(doc, "sigma<xy>")); /* escaped, so the XML stays well formed */
    free(doc);

    /* a real XML parser agrees, when one is at hand */
    if (vmr_test_system("command -v python3 >/dev/null 2>&1") == 0) {
        int rc = vmr_test_system(
            "python3 -c \"import sys,xml.etree.ElementTree as E; r=E.parse(sys.argv[1]).getroot(); "
            "p=r.find('PolyData/Piece'); a=p.findall('CellData/DataArray'); "
            "sys.exit(0 if int(p.get('NumberOfPolys'))==%d and len(a)==6 and "
            "all(len(x.text.split())==%d for x in a) else 1)\" %s",
            N, N, path);
        assert_int_equal(rc, 0);
    }

    /* bad field names are refused before anything is written */
    char bad[640];
    snprintf(bad, sizeof bad, "%s/bad.vtp", dir);
    vmr_field slash = {"a/b", shape};
    assert_int_equal(vmr_sim_write_vtp(s, &slash, 1, bad), VMR_ERR_INVALID);
    vmr_field dup[2] = {{"q", shape}, {"q", sxy}};
    assert_int_equal(vmr_sim_write_vtp(s, dup, 2, bad), VMR_ERR_INVALID);
    assert_false(exists(bad));
    snprintf(bad, sizeof bad, "%s/no/dir/x.vtp", dir);
    assert_int_equal(vmr_sim_write_vtp(s, NULL, 0, bad), VMR_ERR_IO);

    free(v);
    free(shape);
    free(sxy);
    vmr_sim_free(&s);
}

#if VMR_HAVE_HDF5
/* Frame f must equal the state of s bit for bit. */
static void check_frame(const vmr_traj_frame *f, vmr_sim *s)
{
    const vmr_mesh *m = &s->m;
    int N = vmr_sim_ncells(s), nv = vmr_sim_nverts(s);
    assert_int_equal(f->ncells, N);
    assert_int_equal(f->nverts, nv);
    assert_memory_equal(f->x, vmr_sim_x(s), (size_t)nv * sizeof(double));
    assert_memory_equal(f->y, vmr_sim_y(s), (size_t)nv * sizeof(double));
    assert_int_equal(f->cell_offsets[0], 0);
    for (int c = 0; c < N; c++) {
        int o = f->cell_offsets[c], n = f->cell_offsets[c + 1] - o;
        assert_int_equal(n, m->cn[c]);
        for (int k = 0; k < n; k++)
            assert_int_equal(f->cell_vertices[o + k], vmr_he_start(m, m->che[c * VMR_MS + k]));
        double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
        assert_int_equal(vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES), n);
        assert_memory_equal(f->polygon_x + o, px, (size_t)n * sizeof(double));
        assert_memory_equal(f->polygon_y + o, py, (size_t)n * sizeof(double));
        assert_int_equal(f->species[c], vmr_sim_cell_species(s, c));
    }
    double box[3];
    vmr_sim_box(s, &box[0], &box[1], &box[2]);
    assert_memory_equal(f->box, box, sizeof box);
    assert_int_equal(f->step, vmr_sim_step_count(s));
    assert_true(f->time == vmr_sim_time(s));
    assert_true(f->strain == vmr_sim_strain(s));
    assert_true(f->shear_rate == vmr_sim_shear_rate(s));
}

static void test_traj_roundtrip(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("export_h5");
    vmr_sim *s = vmr_test_sim(36, 3.9, 31);
    assert_non_null(s);
    int N = vmr_sim_ncells(s);
    assert_int_equal(vmr_sim_run(s, 20), 0);
    char path[600], partial[640];
    snprintf(path, sizeof path, "%s/traj.h5", dir);
    snprintf(partial, sizeof partial, "%s.partial", path);

    vmr_traj *t = NULL;
    assert_int_equal(vmr_traj_create(path, &t), 0);
    assert_non_null(t);
    assert_true(exists(partial));
    assert_false(exists(path));

    double *area0 = malloc((size_t)N * sizeof *area0), *area1 = malloc((size_t)N * sizeof *area1);
    for (int c = 0; c < N; c++)
        area0[c] = vmr_sim_cell_area(s, c);
    vmr_field f0 = {"area", area0};
    assert_int_equal(vmr_traj_append(t, s, &f0, 1), 0);
    vmr_sim *s0 = NULL;
    assert_int_equal(vmr_sim_copy(s, &s0), 0);

    /* a failed append leaves no frame behind */
    vmr_field badf = {"", area0};
    assert_int_equal(vmr_traj_append(t, s, &badf, 1), VMR_ERR_INVALID);
    vmr_sim *other = vmr_test_sim(25, 3.9, 1);
    assert_int_equal(vmr_traj_append(t, other, NULL, 0), VMR_ERR_INVALID);
    vmr_sim_free(&other);
    assert_int_equal(vmr_traj_frames(t), 1);

    assert_int_equal(vmr_sim_run(s, 60), 0);
    for (int c = 0; c < N; c++)
        area1[c] = vmr_sim_cell_area(s, c);
    vmr_field f1 = {"area", area1};
    assert_int_equal(vmr_traj_append(t, s, &f1, 1), 0);
    assert_int_equal(vmr_traj_frames(t), 2);
    assert_false(exists(path)); /* nothing under the final name before close */

    assert_int_equal(vmr_traj_close(&t), 0);
    assert_null(t);
    assert_true(exists(path));
    assert_false(exists(partial));

    int nframes = 0, nc = 0, nv = 0;
    assert_int_equal(vmr_traj_info(path, &nframes, &nc, &nv), 0);
    assert_int_equal(nframes, 2);
    assert_int_equal(nc, N);
    assert_int_equal(nv, vmr_sim_nverts(s));

    vmr_traj_frame fr;
    assert_int_equal(vmr_traj_read_frame(path, 0, &fr), 0);
    check_frame(&fr, s0);
    vmr_traj_frame fr1;
    assert_int_equal(vmr_traj_read_frame(path, 1, &fr1), 0);
    check_frame(&fr1, s);
    /* the frames are different states: the run moved the vertices */
    assert_true(memcmp(fr.x, fr1.x, (size_t)nv * sizeof(double)) != 0);
    assert_true(fr1.step == fr.step + 60);
    vmr_traj_frame_free(&fr);
    vmr_traj_frame_free(&fr1);
    assert_null(fr.x);

    /* the documented h5py access works, when h5py is installed */
    const char *pys[] = {"python3", "/usr/bin/python3"};
    for (int i = 0; i < 2; i++) {
        if (vmr_test_system("%s -c 'import h5py' >/dev/null 2>&1", pys[i]) != 0)
            continue;
        int rc = vmr_test_system(
            "%s -c \"import sys,h5py; f=h5py.File(sys.argv[1],'r'); g=f['frames/000001']; "
            "o=g['cell_offsets'][:]; ok=f.attrs['format']=='vmrheo-trajectory' and "
            "len(f['frames'])==2 and f.attrs['N']==%d and g['x'].shape==(%d,) and "
            "o[-1]==len(g['cell_vertices']) and g.attrs['step']==%ld and "
            "g['cells/area'].shape==(%d,); sys.exit(0 if ok else 1)\" %s",
            pys[i], N, nv, vmr_sim_step_count(s), N, path);
        assert_int_equal(rc, 0);
        break;
    }

    double *back = malloc((size_t)N * sizeof *back);
    assert_int_equal(vmr_traj_read_field(path, 0, "area", back, N), 0);
    assert_memory_equal(back, area0, (size_t)N * sizeof(double));
    assert_int_equal(vmr_traj_read_field(path, 1, "area", back, N), 0);
    assert_memory_equal(back, area1, (size_t)N * sizeof(double));
    assert_int_equal(vmr_traj_read_field(path, 1, "nope", back, N), VMR_ERR_NOTFOUND);
    assert_int_equal(vmr_traj_read_frame(path, 2, &fr), VMR_ERR_NOTFOUND);
    assert_int_equal(vmr_traj_read_frame(path, -1, &fr), VMR_ERR_NOTFOUND);

    free(back);
    free(area0);
    free(area1);
    vmr_sim_free(&s0);
    vmr_sim_free(&s);
}

static void test_traj_errors(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("export_h5err");
    char path[600], partial[640];
    vmr_traj_frame fr;
    snprintf(path, sizeof path, "%s/missing.h5", dir);
    assert_int_equal(vmr_traj_read_frame(path, 0, &fr), VMR_ERR_IO);
    snprintf(path, sizeof path, "%s/text.h5", dir);
    FILE *fp = fopen(path, "w");
    fputs("not hdf5\n", fp);
    fclose(fp);
    assert_int_equal(vmr_traj_read_frame(path, 0, &fr), VMR_ERR_FORMAT);
    assert_int_equal(vmr_traj_info(path, NULL, NULL, NULL), VMR_ERR_FORMAT);

    vmr_traj *t = NULL;
    snprintf(path, sizeof path, "%s/no/such/dir/t.h5", dir);
    assert_int_equal(vmr_traj_create(path, &t), VMR_ERR_IO);
    assert_null(t);
    assert_non_null(strstr(vmr_error_detail(), "no/such/dir"));

    /* discard removes the partial file and never creates the final one */
    snprintf(path, sizeof path, "%s/d.h5", dir);
    snprintf(partial, sizeof partial, "%s.partial", path);
    assert_int_equal(vmr_traj_create(path, &t), 0);
    vmr_sim *s = vmr_test_sim(16, 3.9, 4);
    assert_int_equal(vmr_traj_append(t, s, NULL, 0), 0);
    vmr_traj_discard(&t);
    assert_null(t);
    assert_false(exists(partial));
    assert_false(exists(path));

    /* an empty trajectory is still a valid file with zero frames */
    assert_int_equal(vmr_traj_create(path, &t), 0);
    assert_int_equal(vmr_traj_close(&t), 0);
    int n = -1;
    assert_int_equal(vmr_traj_info(path, &n, NULL, NULL), 0);
    assert_int_equal(n, 0);
    assert_int_equal(vmr_traj_read_frame(path, 0, &fr), VMR_ERR_NOTFOUND);
    assert_int_equal(vmr_traj_close(&t), 0); /* closing NULL is harmless */
    vmr_sim_free(&s);
}

#endif

/* A backend left out of the build (VMR_WITH_*=OFF) makes its functions fail
 * with VMR_ERR_UNSUPPORTED and a detail naming the option, and leaves no file;
 * a backend built in does not answer so. */
static void test_output_backends(void **state)
{
    (void)state;
    char *dir = vmr_test_tmpdir("export_backends");
    char base[600], path[640];
    vmr_sim *s = vmr_test_sim(16, 3.9, 5);

    snprintf(base, sizeof base, "%s/pic", dir);
    int st = vmr_sim_picture(s, NULL, base);
    snprintf(path, sizeof path, "%s.png", base);
    if (VMR_HAVE_CAIRO) {
        assert_int_equal(st, 0);
        assert_true(exists(path));
    } else {
        assert_int_equal(st, VMR_ERR_UNSUPPORTED);
        assert_non_null(strstr(vmr_error_detail(), "VMR_WITH_CAIRO=OFF"));
        assert_false(exists(path));
    }
    /* the layout needs no cairo */
    vmr_picture_layout lay;
    assert_int_equal(vmr_picture_get_layout(s, NULL, &lay), 0);
    assert_true(lay.width == 800 && lay.height > 0);

    double x[3] = {1, 2, 3}, y[3] = {1, 4, 9};
    vmr_plot_series ser = {x, y, NULL, 3, "y", 0, 0, 0, NULL};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    snprintf(base, sizeof base, "%s/plot", dir);
    st = vmr_plot_xy(&sp, &ser, 1, base);
    snprintf(path, sizeof path, "%s.png", base);
    if (VMR_HAVE_PLPLOT) {
        assert_int_equal(st, 0);
        assert_true(exists(path));
    } else {
        assert_int_equal(st, VMR_ERR_UNSUPPORTED);
        assert_non_null(strstr(vmr_error_detail(), "VMR_WITH_PLPLOT=OFF"));
        assert_false(exists(path));
    }
    /* the ranges need no PLplot */
    double r[4];
    assert_int_equal(vmr_plot_ranges(&sp, &ser, 1, r), 0);
    assert_true(r[0] <= 1 && r[1] >= 3 && r[2] <= 1 && r[3] >= 9);

    vmr_traj *t = NULL;
    snprintf(path, sizeof path, "%s/t.h5", dir);
    st = vmr_traj_create(path, &t);
    if (VMR_HAVE_HDF5) {
        assert_int_equal(st, 0);
        assert_int_equal(vmr_traj_close(&t), 0);
        assert_true(exists(path));
    } else {
        assert_int_equal(st, VMR_ERR_UNSUPPORTED);
        assert_null(t);
        assert_non_null(strstr(vmr_error_detail(), "VMR_WITH_HDF5=OFF"));
        assert_string_equal(vmr_strerror(VMR_ERR_UNSUPPORTED), "not supported by this build");
        int n = -1;
        assert_int_equal(vmr_traj_info(path, &n, NULL, NULL), VMR_ERR_UNSUPPORTED);
        assert_false(exists(path));
    }
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vtp),
#if VMR_HAVE_HDF5
        cmocka_unit_test(test_traj_roundtrip),
        cmocka_unit_test(test_traj_errors),
#endif
        cmocka_unit_test(test_output_backends),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
