/* HDF5 trajectories of configurations, one group per frame (libvmrheo_output).
 *
 * Every cell gets its own unwrapped copy of its vertices (as in the VTP
 * files), and the file also keeps the shared vertex ids and the wrapped
 * positions, which is what a restart or an analysis of the topology needs.
 *
 * HDF5 prints its error stack to stderr by default; the library must stay
 * silent, so automatic printing is switched off and the innermost HDF5 error
 * message is copied into the vmr_fail detail instead.
 *
 * Built without HDF5 (VMR_WITH_HDF5=OFF) every function fails with
 * VMR_ERR_UNSUPPORTED.
 */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/trajectory.h"

#include <stdlib.h>

#include "export_cells.h"

#if VMR_HAVE_HDF5

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>

#define TRAJ_FORMAT "vmrheo-trajectory"
#define TRAJ_VERSION 1

struct vmr_traj {
    hid_t file, frames;
    char *path, *partial;
    int nframes, N, nv;
};

static herr_t h5_walk_cb(unsigned n, const H5E_error2_t *e, void *data)
{
    char *buf = data;
    /* walking downward, the last record seen is the innermost and most specific */
    if (e && e->desc)
        snprintf(buf, 256, "%s", e->desc);
    (void)n;
    return 0;
}

/* The innermost message on HDF5's error stack, then clear it. */
static const char *h5_detail(char *buf)
{
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, h5_walk_cb, buf);
    H5Eclear2(H5E_DEFAULT);
    if (!buf[0])
        snprintf(buf, 256, "HDF5 error");
    return buf;
}

/* Called before the first HDF5 call of every entry point: HDF5 prints no
 * error stack (the messages name the file, h5_detail gives the cause), and
 * it installs no atexit handler. A file whose H5Fclose failed (a full disk:
 * HDF5 could not write its metadata) stays registered half torn down, and
 * closing it again, which H5_term_library does at exit, crashes inside
 * libhdf5 (status 139 after a clean error message). h5_release avoids that
 * failure; should a close fail anyway, the process still exits cleanly. */
static void h5_quiet(void)
{
    static int atexit_off;
    if (!atexit_off) {
        atexit_off = 1;
        H5dont_atexit();
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* Close a file that is to be deleted after a failed write: its contents
 * are emptied first (truncate frees the disk blocks), so that the metadata
 * HDF5 writes while closing finds space and the close succeeds and releases
 * the file and its descriptor. */
static void h5_release(hid_t file, const char *partial)
{
    if (truncate(partial, 0) != 0) {
        /* nothing to free: close anyway */
    }
    H5Fclose(file);
    H5Eclear2(H5E_DEFAULT);
}

static int h5_fail(int status, const char *what, const char *path)
{
    char buf[256];
    return vmr_fail(status, "%s %s: %s", what, path, h5_detail(buf));
}

/* 1-D dataset of n elements. */
static int ds_write(hid_t loc, const char *name, hid_t ftype, hid_t mtype, size_t n,
                    const void *data)
{
    hsize_t dim = n;
    hid_t sp = H5Screate_simple(1, &dim, NULL);
    if (sp < 0)
        return -1;
    hid_t d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    int bad = d < 0;
    if (!bad && n > 0 && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        bad = 1;
    if (d >= 0 && H5Dclose(d) < 0)
        bad = 1;
    H5Sclose(sp);
    return bad ? -1 : 0;
}

/* Scalar attribute, so that h5py gives a number rather than a 1-element array. */
static int attr_write(hid_t loc, const char *name, hid_t ftype, hid_t mtype, const void *data)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    if (sp < 0)
        return -1;
    hid_t a;
    if (H5Aexists(loc, name) > 0)
        a = H5Aopen(loc, name, H5P_DEFAULT);
    else
        a = H5Acreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
    int bad = a < 0 || H5Awrite(a, mtype, data) < 0;
    if (a >= 0 && H5Aclose(a) < 0)
        bad = 1;
    H5Sclose(sp);
    return bad ? -1 : 0;
}

/* Variable-length UTF-8 string: h5py returns it as str. */
static int attr_write_str(hid_t loc, const char *name, const char *value)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return -1;
    int bad = H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0;
    if (!bad)
        bad = attr_write(loc, name, t, t, &value) < 0;
    H5Tclose(t);
    return bad ? -1 : 0;
}

static char *join_suffix(const char *a, const char *b)
{
    size_t n = strlen(a) + strlen(b) + 1;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s%s", a, b);
    return p;
}

int vmr_traj_create(const char *path, vmr_traj **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "trajectory: no output handle");
    *out = NULL;
    if (!path || !path[0])
        return vmr_fail(VMR_ERR_INVALID, "trajectory: no path");
    h5_quiet();
    vmr_traj *t = calloc(1, sizeof *t);
    if (!t)
        return vmr_fail(VMR_ERR_NOMEM, "trajectory %s", path);
    t->file = t->frames = -1;
    t->path = join_suffix(path, "");
    t->partial = join_suffix(path, ".partial");
    if (!t->path || !t->partial) {
        free(t->path);
        free(t->partial);
        free(t);
        return vmr_fail(VMR_ERR_NOMEM, "trajectory %s", path);
    }
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    /* closing the file must really close it before the fsync and rename */
    if (fapl >= 0)
        H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    t->file = H5Fcreate(t->partial, H5F_ACC_TRUNC, H5P_DEFAULT, fapl >= 0 ? fapl : H5P_DEFAULT);
    if (fapl >= 0)
        H5Pclose(fapl);
    int st = 0;
    if (t->file < 0) {
        st = h5_fail(VMR_ERR_IO, "cannot create", t->partial);
    } else {
        int version = TRAJ_VERSION, zero = 0;
        char creator[64];
        snprintf(creator, sizeof creator, "vmrheo %s", vmr_version());
        if (attr_write_str(t->file, "format", TRAJ_FORMAT) < 0 ||
            attr_write(t->file, "version", H5T_STD_I32LE, H5T_NATIVE_INT, &version) < 0 ||
            attr_write_str(t->file, "creator", creator) < 0 ||
            attr_write(t->file, "n_frames", H5T_STD_I32LE, H5T_NATIVE_INT, &zero) < 0)
            st = h5_fail(VMR_ERR_IO, "cannot write", t->partial);
        else if ((t->frames = H5Gcreate2(t->file, "frames", H5P_DEFAULT, H5P_DEFAULT,
                                         H5P_DEFAULT)) < 0)
            st = h5_fail(VMR_ERR_IO, "cannot write", t->partial);
    }
    if (st) {
        vmr_traj_discard(&t);
        return st;
    }
    *out = t;
    return 0;
}

int vmr_traj_frames(const vmr_traj *t)
{
    return t ? t->nframes : 0;
}

/* Parameters that identify the run, written with the first frame. */
static int write_run_attrs(vmr_traj *t, vmr_sim *s)
{
    const vmr_params *p = vmr_sim_params(s);
    unsigned long long seed = p->seed;
    return (attr_write(t->file, "N", H5T_STD_I32LE, H5T_NATIVE_INT, &t->N) < 0 ||
            attr_write(t->file, "n_vertices", H5T_STD_I32LE, H5T_NATIVE_INT, &t->nv) < 0 ||
            attr_write(t->file, "p0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &p->p0) < 0 ||
            attr_write(t->file, "T", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &p->T) < 0 ||
            attr_write(t->file, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &p->dt) < 0 ||
            attr_write(t->file, "seed", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &seed) < 0)
               ? -1
               : 0;
}

static int write_frame(hid_t g, vmr_sim *s, const int *off, const int *ids, const double *px,
                       const double *py, const vmr_field *fields, int nfields)
{
    int N = vmr_sim_ncells(s), nv = vmr_sim_nverts(s), P = off[N];
    double box[3];
    vmr_sim_box(s, &box[0], &box[1], &box[2]);
    int *species = malloc((size_t)N * sizeof *species);
    if (!species)
        return -2;
    for (int c = 0; c < N; c++)
        species[c] = vmr_sim_cell_species(s, c);
    long long step = vmr_sim_step_count(s), t1 = vmr_sim_t1_count(s);
    double time = vmr_sim_time(s), strain = vmr_sim_strain(s), rate = vmr_sim_shear_rate(s);
    int bad = ds_write(g, "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, (size_t)nv, vmr_sim_x(s)) < 0 ||
              ds_write(g, "y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, (size_t)nv, vmr_sim_y(s)) < 0 ||
              ds_write(g, "cell_offsets", H5T_STD_I32LE, H5T_NATIVE_INT, (size_t)N + 1, off) < 0 ||
              ds_write(g, "cell_vertices", H5T_STD_I32LE, H5T_NATIVE_INT, (size_t)P, ids) < 0 ||
              ds_write(g, "polygon_x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, (size_t)P, px) < 0 ||
              ds_write(g, "polygon_y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, (size_t)P, py) < 0 ||
              ds_write(g, "species", H5T_STD_I32LE, H5T_NATIVE_INT, (size_t)N, species) < 0 ||
              ds_write(g, "box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, box) < 0 ||
              attr_write(g, "step", H5T_STD_I64LE, H5T_NATIVE_LLONG, &step) < 0 ||
              attr_write(g, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time) < 0 ||
              attr_write(g, "strain", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &strain) < 0 ||
              attr_write(g, "shear_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &rate) < 0 ||
              attr_write(g, "t1_count", H5T_STD_I64LE, H5T_NATIVE_LLONG, &t1) < 0;
    free(species);
    if (bad)
        return -1;
    hid_t cg = H5Gcreate2(g, "cells", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (cg < 0)
        return -1;
    for (int i = 0; i < nfields && !bad; i++)
        bad = ds_write(cg, fields[i].name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, (size_t)N,
                       fields[i].data) < 0;
    if (H5Gclose(cg) < 0)
        bad = 1;
    return bad ? -1 : 0;
}

int vmr_traj_append(vmr_traj *t, vmr_sim *s, const vmr_field *fields, int nfields)
{
    if (!t || !s || t->file < 0)
        return vmr_fail(VMR_ERR_INVALID, "trajectory append: no trajectory or simulation");
    int st = vmr_export_check_fields(fields, nfields, 0);
    if (st)
        return st;
    int N = vmr_sim_ncells(s), nv = vmr_sim_nverts(s);
    if (t->nframes > 0 && (N != t->N || nv != t->nv))
        return vmr_fail(VMR_ERR_INVALID,
                        "trajectory %s: frame with %d cells / %d vertices, file has %d / %d",
                        t->path, N, nv, t->N, t->nv);
    int *off = NULL, *ids = NULL;
    double *px = NULL, *py = NULL;
    st = vmr_export_cell_lists(s, &off, &ids);
    if (!st)
        st = vmr_export_cell_polygons(s, off, &px, &py);
    if (st) {
        free(off);
        free(ids);
        return st;
    }
    h5_quiet();
    if (t->nframes == 0) {
        t->N = N;
        t->nv = nv;
        if (write_run_attrs(t, s) < 0)
            st = h5_fail(VMR_ERR_IO, "cannot write", t->partial);
    }
    char name[32];
    snprintf(name, sizeof name, "%06d", t->nframes);
    if (!st) {
        hid_t g = H5Gcreate2(t->frames, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        int w = g < 0 ? -1 : write_frame(g, s, off, ids, px, py, fields, nfields);
        if (g >= 0 && H5Gclose(g) < 0 && w == 0)
            w = -1;
        if (w == -2) {
            st = vmr_fail(VMR_ERR_NOMEM, "trajectory %s: frame %s", t->path, name);
        } else if (w < 0) {
            st = h5_fail(VMR_ERR_IO, "cannot write", t->partial);
        }
        /* a half-written frame would be mistaken for data: unlink it */
        if (st && g >= 0)
            H5Ldelete(t->frames, name, H5P_DEFAULT);
    }
    if (!st) {
        int n = t->nframes + 1;
        if (attr_write(t->file, "n_frames", H5T_STD_I32LE, H5T_NATIVE_INT, &n) < 0)
            st = h5_fail(VMR_ERR_IO, "cannot write", t->partial);
        else
            t->nframes = n;
    }
    free(off);
    free(ids);
    free(px);
    free(py);
    return st;
}

static void traj_free(vmr_traj *t)
{
    free(t->path);
    free(t->partial);
    free(t);
}

static void fsync_dir_of(const char *path)
{
    char *d = strdup(path);
    if (!d)
        return;
    int fd = open(dirname(d), O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
    free(d);
}

int vmr_traj_close(vmr_traj **tp)
{
    if (!tp)
        return vmr_fail(VMR_ERR_INVALID, "trajectory close: no handle");
    vmr_traj *t = *tp;
    if (!t)
        return 0;
    *tp = NULL;
    h5_quiet();
    int st = 0;
    if (t->frames >= 0 && H5Gclose(t->frames) < 0)
        st = h5_fail(VMR_ERR_IO, "cannot close", t->partial);
    if (!st && H5Fflush(t->file, H5F_SCOPE_GLOBAL) < 0)
        st = h5_fail(VMR_ERR_IO, "cannot flush", t->partial);
    if (st) {
        /* a failed flush (disk full) would make the close fail too, and a
         * failed close leaves HDF5 unable to release the file (h5_quiet):
         * the partial file, not a valid file anyway, is emptied and removed */
        h5_release(t->file, t->partial);
        unlink(t->partial);
    } else if (H5Fclose(t->file) < 0) {
        st = h5_fail(VMR_ERR_IO, "cannot close", t->partial);
        unlink(t->partial);
    }
    if (!st) {
        /* HDF5 does not fsync; the rename must not overtake the data */
        int fd = open(t->partial, O_RDONLY);
        if (fd < 0 || fsync(fd) != 0) {
            int e = errno;
            st = vmr_fail(VMR_ERR_IO, "cannot sync %s: %s", t->partial, strerror(e));
        }
        if (fd >= 0)
            close(fd);
    }
    if (!st && rename(t->partial, t->path) != 0)
        st = vmr_fail(VMR_ERR_IO, "cannot rename %s onto %s: %s", t->partial, t->path,
                      strerror(errno));
    if (!st)
        fsync_dir_of(t->path);
    /* on failure the final name is untouched; a partial file that HDF5
     * could not flush or close was removed above (on a full disk it holds
     * nothing readable), one that could not be synced or renamed stays */
    traj_free(t);
    return st;
}

void vmr_traj_discard(vmr_traj **tp)
{
    if (!tp || !*tp)
        return;
    vmr_traj *t = *tp;
    *tp = NULL;
    h5_quiet();
    if (t->frames >= 0)
        H5Gclose(t->frames);
    if (t->file >= 0)
        h5_release(t->file, t->partial);
    unlink(t->partial);
    traj_free(t);
}

/* ---------------------------------------------------------------- reader */

static int attr_read(hid_t loc, const char *name, hid_t mtype, void *out)
{
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    int bad = H5Aread(a, mtype, out) < 0;
    H5Aclose(a);
    return bad ? -1 : 0;
}

/* Compare a string attribute with want, whether it is stored variable or fixed length. */
static int attr_str_is(hid_t loc, const char *name, const char *want)
{
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return 0;
    hid_t ft = H5Aget_type(a);
    int ok = 0;
    if (ft >= 0 && H5Tget_class(ft) == H5T_STRING) {
        if (H5Tis_variable_str(ft) > 0) {
            hid_t mt = H5Tcopy(H5T_C_S1);
            char *v = NULL;
            /* HDF5 does not convert between character sets: read in the stored one */
            if (mt >= 0 && H5Tset_size(mt, H5T_VARIABLE) >= 0 &&
                H5Tset_cset(mt, H5Tget_cset(ft)) >= 0 && H5Aread(a, mt, &v) >= 0 && v) {
                ok = strcmp(v, want) == 0;
                H5free_memory(v);
            }
            if (mt >= 0)
                H5Tclose(mt);
        } else {
            size_t n = H5Tget_size(ft);
            char *v = n > 0 && n < 4096 ? calloc(n + 1, 1) : NULL;
            if (v && H5Aread(a, ft, v) >= 0)
                ok = strcmp(v, want) == 0;
            free(v);
        }
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    return ok;
}

static int traj_open(const char *path, hid_t *file)
{
    if (!path)
        return vmr_fail(VMR_ERR_INVALID, "trajectory: no path");
    h5_quiet();
    if (access(path, R_OK) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    /* HDF5 would wait on a FIFO and read a device: regular files only */
    struct stat sb;
    if (stat(path, &sb) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return vmr_fail(VMR_ERR_IO, "%s is %s, not a regular file", path, vmr_file_kind(sb.st_mode));
    if (H5Fis_hdf5(path) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return vmr_fail(VMR_ERR_FORMAT, "%s is not an HDF5 file", path);
    }
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
        return h5_fail(VMR_ERR_IO, "cannot open", path);
    if (!attr_str_is(f, "format", TRAJ_FORMAT)) {
        H5Fclose(f);
        H5Eclear2(H5E_DEFAULT);
        return vmr_fail(VMR_ERR_FORMAT, "%s is not a %s file", path, TRAJ_FORMAT);
    }
    int version = 0;
    if (attr_read(f, "version", H5T_NATIVE_INT, &version) < 0 || version != TRAJ_VERSION) {
        H5Fclose(f);
        H5Eclear2(H5E_DEFAULT);
        return vmr_fail(VMR_ERR_VERSION, "%s: trajectory version %d, expected %d", path, version,
                        TRAJ_VERSION);
    }
    *file = f;
    return 0;
}

int vmr_traj_info(const char *path, int *nframes, int *ncells, int *nverts)
{
    hid_t f;
    int st = traj_open(path, &f);
    if (st)
        return st;
    int N = 0, nv = 0;
    H5G_info_t gi;
    hid_t g = H5Gopen2(f, "frames", H5P_DEFAULT);
    /* count the groups rather than trust n_frames: it is the data that matters */
    if (g < 0 || H5Gget_info(g, &gi) < 0) {
        st = h5_fail(VMR_ERR_FORMAT, "no frames in", path);
    } else if (gi.nlinks > 0 && (attr_read(f, "N", H5T_NATIVE_INT, &N) < 0 ||
                                 attr_read(f, "n_vertices", H5T_NATIVE_INT, &nv) < 0)) {
        st = h5_fail(VMR_ERR_FORMAT, "no N / n_vertices in", path);
    }
    if (g >= 0)
        H5Gclose(g);
    H5Fclose(f);
    if (st)
        return st;
    if (nframes)
        *nframes = (int)gi.nlinks;
    if (ncells)
        *ncells = N;
    if (nverts)
        *nverts = nv;
    return 0;
}

/* Read a 1-D dataset that must have exactly n elements into a new array. */
static int ds_read(hid_t g, const char *name, hid_t mtype, size_t elsize, size_t n, void **out,
                   const char *path)
{
    *out = NULL;
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0)
        return h5_fail(VMR_ERR_FORMAT, name, path);
    hid_t sp = H5Dget_space(d);
    hsize_t dim = 0;
    int nd = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    if (nd == 1)
        H5Sget_simple_extent_dims(sp, &dim, NULL);
    if (sp >= 0)
        H5Sclose(sp);
    if (nd != 1 || dim != n) {
        H5Dclose(d);
        return vmr_fail(VMR_ERR_FORMAT, "%s: dataset %s has %llu elements, expected %zu", path,
                        name, (unsigned long long)dim, n);
    }
    void *buf = malloc(n > 0 ? n * elsize : 1);
    if (!buf) {
        H5Dclose(d);
        return vmr_fail(VMR_ERR_NOMEM, "%s: dataset %s", path, name);
    }
    int bad = n > 0 && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0;
    H5Dclose(d);
    if (bad) {
        free(buf);
        return h5_fail(VMR_ERR_FORMAT, name, path);
    }
    *out = buf;
    return 0;
}

static hid_t open_frame(hid_t f, int frame, const char *path, int *st)
{
    char name[48];
    snprintf(name, sizeof name, "frames/%06d", frame);
    if (frame < 0 || H5Lexists(f, "frames", H5P_DEFAULT) <= 0 ||
        H5Lexists(f, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        *st = vmr_fail(VMR_ERR_NOTFOUND, "%s: no frame %d", path, frame);
        return -1;
    }
    hid_t g = H5Gopen2(f, name, H5P_DEFAULT);
    *st = g < 0 ? h5_fail(VMR_ERR_FORMAT, name, path) : 0;
    return g;
}

void vmr_traj_frame_free(vmr_traj_frame *f)
{
    if (!f)
        return;
    free(f->x);
    free(f->y);
    free(f->cell_offsets);
    free(f->cell_vertices);
    free(f->polygon_x);
    free(f->polygon_y);
    free(f->species);
    memset(f, 0, sizeof *f);
}

int vmr_traj_read_frame(const char *path, int frame, vmr_traj_frame *out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "trajectory read: no output");
    memset(out, 0, sizeof *out);
    hid_t f;
    int st = traj_open(path, &f);
    if (st)
        return st;
    int N = 0, nv = 0;
    if (attr_read(f, "N", H5T_NATIVE_INT, &N) < 0 || attr_read(f, "n_vertices", H5T_NATIVE_INT, &nv) < 0 ||
        N <= 0 || nv <= 0) {
        H5Fclose(f);
        H5Eclear2(H5E_DEFAULT);
        return vmr_fail(frame >= 0 ? VMR_ERR_NOTFOUND : VMR_ERR_INVALID, "%s: no frame %d", path,
                        frame);
    }
    hid_t g = open_frame(f, frame, path, &st);
    if (st) {
        H5Fclose(f);
        return st;
    }
    vmr_traj_frame fr;
    memset(&fr, 0, sizeof fr);
    fr.ncells = N;
    fr.nverts = nv;
    void *p;
    st = ds_read(g, "cell_offsets", H5T_NATIVE_INT, sizeof(int), (size_t)N + 1, &p, path);
    fr.cell_offsets = p;
    if (!st) {
        /* the offsets size everything that follows, so check them first */
        for (int c = 0; c < N && !st; c++)
            if (fr.cell_offsets[c + 1] - fr.cell_offsets[c] < 3)
                st = vmr_fail(VMR_ERR_FORMAT, "%s frame %d: cell %d has %d vertices", path, frame,
                              c, fr.cell_offsets[c + 1] - fr.cell_offsets[c]);
        if (!st && fr.cell_offsets[0] != 0)
            st = vmr_fail(VMR_ERR_FORMAT, "%s frame %d: offsets do not start at 0", path, frame);
    }
    size_t P = st ? 0 : (size_t)fr.cell_offsets[N];
    if (!st) {
        st = ds_read(g, "x", H5T_NATIVE_DOUBLE, sizeof(double), (size_t)nv, &p, path);
        fr.x = p;
    }
    if (!st) {
        st = ds_read(g, "y", H5T_NATIVE_DOUBLE, sizeof(double), (size_t)nv, &p, path);
        fr.y = p;
    }
    if (!st) {
        st = ds_read(g, "cell_vertices", H5T_NATIVE_INT, sizeof(int), P, &p, path);
        fr.cell_vertices = p;
        for (size_t i = 0; !st && i < P; i++)
            if (fr.cell_vertices[i] < 0 || fr.cell_vertices[i] >= nv)
                st = vmr_fail(VMR_ERR_FORMAT, "%s frame %d: vertex id %d out of range", path,
                              frame, fr.cell_vertices[i]);
    }
    if (!st) {
        st = ds_read(g, "polygon_x", H5T_NATIVE_DOUBLE, sizeof(double), P, &p, path);
        fr.polygon_x = p;
    }
    if (!st) {
        st = ds_read(g, "polygon_y", H5T_NATIVE_DOUBLE, sizeof(double), P, &p, path);
        fr.polygon_y = p;
    }
    if (!st) {
        st = ds_read(g, "species", H5T_NATIVE_INT, sizeof(int), (size_t)N, &p, path);
        fr.species = p;
    }
    if (!st) {
        double *box;
        st = ds_read(g, "box", H5T_NATIVE_DOUBLE, sizeof(double), 3, &p, path);
        box = p;
        if (!st) {
            memcpy(fr.box, box, sizeof fr.box);
            free(box);
        }
    }
    if (!st) {
        long long step = 0;
        if (attr_read(g, "step", H5T_NATIVE_LLONG, &step) < 0 ||
            attr_read(g, "time", H5T_NATIVE_DOUBLE, &fr.time) < 0 ||
            attr_read(g, "strain", H5T_NATIVE_DOUBLE, &fr.strain) < 0 ||
            attr_read(g, "shear_rate", H5T_NATIVE_DOUBLE, &fr.shear_rate) < 0)
            st = h5_fail(VMR_ERR_FORMAT, "frame attributes of", path);
        fr.step = (long)step;
    }
    H5Gclose(g);
    H5Fclose(f);
    if (st) {
        vmr_traj_frame_free(&fr);
        return st;
    }
    *out = fr;
    return 0;
}

int vmr_traj_read_field(const char *path, int frame, const char *name, double *out, int ncells)
{
    if (!name || !out || ncells <= 0)
        return vmr_fail(VMR_ERR_INVALID, "trajectory field: no name or output");
    hid_t f;
    int st = traj_open(path, &f);
    if (st)
        return st;
    hid_t g = open_frame(f, frame, path, &st);
    if (st) {
        H5Fclose(f);
        return st;
    }
    char link[128];
    snprintf(link, sizeof link, "cells/%s", name);
    if (strchr(name, '/') || strlen(name) > VMR_EXPORT_FIELD_NAME_MAX || H5Lexists(g, "cells", H5P_DEFAULT) <= 0 ||
        H5Lexists(g, link, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        st = vmr_fail(VMR_ERR_NOTFOUND, "%s frame %d: no cell field %s", path, frame, name);
    } else {
        void *p;
        st = ds_read(g, link, H5T_NATIVE_DOUBLE, sizeof(double), (size_t)ncells, &p, path);
        if (!st) {
            memcpy(out, p, (size_t)ncells * sizeof(double));
            free(p);
        }
    }
    H5Gclose(g);
    H5Fclose(f);
    return st;
}

#else /* !VMR_HAVE_HDF5 */

#include <string.h>

static int no_hdf5(const char *what)
{
    return vmr_fail(VMR_ERR_UNSUPPORTED, "%s: vmrheo was built without HDF5 (VMR_WITH_HDF5=OFF)", what);
}

int vmr_traj_create(const char *path, vmr_traj **out)
{
    if (out)
        *out = NULL;
    return no_hdf5(path ? path : "HDF5 trajectory");
}

int vmr_traj_append(vmr_traj *t, vmr_sim *s, const vmr_field *fields, int nfields)
{
    return no_hdf5("HDF5 trajectory");
}

int vmr_traj_frames(const vmr_traj *t) { return 0; }

int vmr_traj_close(vmr_traj **t)
{
    if (t)
        *t = NULL;
    return 0;
}

void vmr_traj_discard(vmr_traj **t)
{
    if (t)
        *t = NULL;
}

int vmr_traj_info(const char *path, int *nframes, int *ncells, int *nverts)
{
    return no_hdf5(path ? path : "HDF5 trajectory");
}

int vmr_traj_read_frame(const char *path, int frame, vmr_traj_frame *f)
{
    if (f)
        memset(f, 0, sizeof *f);
    return no_hdf5(path ? path : "HDF5 trajectory");
}

int vmr_traj_read_field(const char *path, int frame, const char *name, double *out, int ncells)
{
    return no_hdf5(path ? path : "HDF5 trajectory");
}

void vmr_traj_frame_free(vmr_traj_frame *f)
{
    if (f)
        memset(f, 0, sizeof *f);
}

#endif
