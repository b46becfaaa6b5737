/* Observers of runs and points (the snapshot and export commands are in
 * cmd_snapshot.c and cmd_export.c). */
#define _POSIX_C_SOURCE 200809L
#include "observers.h"
#include "cellfields.h"
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "vmrheo/io.h"
#include "vmrheo/export.h"
#include "vmrheo/model.h"
#include "vmrheo/picture.h"
#include "vmrheo/plot.h"



static int cmp_names(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* DIR/trajectory/trajectory.pvd: a ParaView collection of every frame_*.vtp
 * there, with time = step x dt from the zero-padded names. Rebuilt from the
 * directory at each frame, so a resumed run lists the earlier frames too. */
static int write_pvd(const char *tdir, double dt)
{
    DIR *d = opendir(tdir);
    if (!d)
        return VMR_ERR_IO;
    char **names = NULL;
    size_t n = 0, cap = 0;
    int st = VMR_OK;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        size_t len = strlen(e->d_name);
        if (strncmp(e->d_name, "frame_", 6) != 0 || len < 10 || strcmp(e->d_name + len - 4, ".vtp") != 0)
            continue;
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 64;
            char **nn = realloc(names, nc * sizeof *nn);
            if (!nn) {
                st = VMR_ERR_NOMEM;
                break;
            }
            names = nn;
            cap = nc;
        }
        if (!(names[n] = strdup(e->d_name))) {
            st = VMR_ERR_NOMEM;
            break;
        }
        n++;
    }
    closedir(d);
    char *buf = NULL;
    size_t blen = 0;
    FILE *f = st ? NULL : open_memstream(&buf, &blen);
    if (!st && !f)
        st = VMR_ERR_NOMEM;
    if (f) {
        qsort(names, n, sizeof *names, cmp_names);
        fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n");
        for (size_t i = 0; i < n; i++)
            fprintf(f, "    <DataSet timestep=\"%.17g\" file=\"%s\"/>\n", (double)strtoll(names[i] + 6, NULL, 10) * dt,
                    names[i]);
        fprintf(f, "  </Collection>\n</VTKFile>\n");
        if (fclose(f) != 0)
            st = VMR_ERR_IO;
    }
    if (!st) {
        char *path = vmr_cli_path(tdir, "trajectory.pvd");
        st = path ? vmr_model_write_file(path, buf, blen) : VMR_ERR_NOMEM;
        free(path);
    }
    free(buf);
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return st;
}

/* The .vtp of the fields, less those the VTP writer adds itself (cell_id,
 * species, area, perimeter). */
/* A trajectory frame: every cell field, computed once, as HDF5 and/or VTP
 * (then the ParaView collection is brought up to date). */
static int write_traj_frame(vmr_sim *s, const vmr_cli_observers *ob)
{
    vmr_field *fl;
    double *buf;
    int nf;
    int st = vmr_cli_cell_fields(s, &ob->classes, &fl, &buf, &nf);
    if (st)
        return st;
    char name[64];
    if (ob->traj_format != VMR_TRAJ_VTP) {
        snprintf(name, sizeof name, "trajectory/frame_%010ld.h5", vmr_sim_step_count(s));
        char *path = vmr_cli_path(ob->dir, name);
        st = path ? vmr_cli_cell_fields_h5(s, fl, nf, path) : VMR_ERR_NOMEM;
        free(path);
    }
    if (!st && ob->traj_format != VMR_TRAJ_H5) {
        snprintf(name, sizeof name, "trajectory/frame_%010ld.vtp", vmr_sim_step_count(s));
        char *path = vmr_cli_path(ob->dir, name), *tdir = vmr_cli_path(ob->dir, "trajectory");
        st = path && tdir ? vmr_cli_cell_fields_vtp(s, fl, nf, path) : VMR_ERR_NOMEM;
        if (!st)
            st = write_pvd(tdir, vmr_sim_params(s)->dt);
        free(path);
        free(tdir);
    }
    free(fl);
    free(buf);
    return st;
}

static int on_row(vmr_sim *s, double strain, void *user)
{
    vmr_cli_observers *ob = user;
    int st = VMR_OK;
    if (fabs(strain) >= ob->from_strain * (1 - 1e-9)) {
        st = vmr_hist_add_cell_field(ob->hist, s, "sigma_xy", &ob->classes);
        if (!st)
            st = vmr_orient_hist_add_sim(ob->orient, s);
    }
    if (!st && ob->frame_strain > 0 && fabs(strain) >= ob->next_frame * ob->frame_strain * (1 - 1e-9)) {
        char name[64];
        snprintf(name, sizeof name, "frames/frame_%05ld", ob->next_frame);
        char *base = vmr_cli_path(ob->dir, name);
        const char *field = ob->frame_field == VMR_FRAME_NONE
                                ? NULL
                                : vmr_cli_config_choice_name("observe.frame_field", ob->frame_field);
        st = vmr_cli_cell_picture(s, &ob->classes, field, base, VMR_PICTURE_PNG, 0, NAN, NAN);
        free(base);
        ob->next_frame++;
    }
    if (!st && ob->traj_every > 0 && vmr_sim_step_count(s) % ob->traj_every == 0)
        st = write_traj_frame(s, ob);
    if (st)
        vmr_cli_lib_error("observing the run", st);
    return st ? -1 : 0;
}

/* Doubles go into checkpoints as text with 17 significant digits, which reads
 * back to the same double; never as JSON numbers: cJSON prints 15 digits
 * whenever they read back within an ulp, which is not exact (a resumed
 * orientation histogram then differed in its last digit). */
static cJSON *exact_number(double x)
{
    char buf[40];
    snprintf(buf, sizeof buf, "%.17g", x);
    return cJSON_CreateString(buf);
}

static cJSON *exact_array(const double *x, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++)
        cJSON_AddItemToArray(a, exact_number(x[i]));
    return a;
}

static int exact_value(const cJSON *e, double *out)
{
    if (!cJSON_IsString(e) || !e->valuestring[0])
        return -1;
    char *end;
    *out = strtod(e->valuestring, &end);
    return *end ? -1 : 0;
}

/* The accumulators' exact state as JSON, for checkpoints. */
static char *save_state(void *user)
{
    vmr_cli_observers *ob = user;
    int nb = vmr_hist_nbins(ob->hist), no = vmr_orient_hist_nbins(ob->orient);
    double *b = malloc((size_t)nb * sizeof *b), *oc = malloc((size_t)no * sizeof *oc), *oa = malloc((size_t)no * sizeof *oa);
    double under, over, total;
    long n, on;
    char *txt = NULL;
    if (b && oc && oa && !vmr_hist_get_state(ob->hist, b, &under, &over, &total, &n) &&
        !vmr_orient_hist_get_state(ob->orient, oc, oa, &on)) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddItemToObject(j, "bins", exact_array(b, nb));
        cJSON_AddItemToObject(j, "under", exact_number(under));
        cJSON_AddItemToObject(j, "over", exact_number(over));
        cJSON_AddItemToObject(j, "total", exact_number(total));
        cJSON_AddNumberToObject(j, "n", (double)n);
        cJSON_AddItemToObject(j, "ocount", exact_array(oc, no));
        cJSON_AddItemToObject(j, "oar", exact_array(oa, no));
        cJSON_AddNumberToObject(j, "on", (double)on);
        cJSON_AddNumberToObject(j, "oskipped", (double)vmr_orient_hist_nskipped(ob->orient));
        cJSON_AddNumberToObject(j, "next_frame", (double)ob->next_frame);
        txt = cJSON_PrintUnformatted(j);
        cJSON_Delete(j);
    }
    free(b);
    free(oc);
    free(oa);
    return txt;
}

static int read_array(const cJSON *j, const char *k, double *out, int n)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(j, k);
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != n)
        return -1;
    int i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, a)
    {
        if (exact_value(e, &out[i++]) != 0)
            return -1;
    }
    return 0;
}

static double exact_of(const cJSON *j, const char *k, int *ok)
{
    double x = 0;
    if (exact_value(cJSON_GetObjectItemCaseSensitive(j, k), &x) != 0)
        *ok = 0;
    return x;
}

static double num_of(const cJSON *j, const char *k, int *ok)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
    if (!cJSON_IsNumber(v))
        *ok = 0;
    return cJSON_IsNumber(v) ? v->valuedouble : 0;
}

static int load_state(void *user, const char *text)
{
    vmr_cli_observers *ob = user;
    cJSON *j = cJSON_Parse(text);
    if (!j)
        return -1;
    int nb = vmr_hist_nbins(ob->hist), no = vmr_orient_hist_nbins(ob->orient), ok = 1;
    double *b = malloc((size_t)nb * sizeof *b), *oc = malloc((size_t)no * sizeof *oc), *oa = malloc((size_t)no * sizeof *oa);
    ok = b && oc && oa && read_array(j, "bins", b, nb) == 0 && read_array(j, "ocount", oc, no) == 0 &&
         read_array(j, "oar", oa, no) == 0;
    double under = exact_of(j, "under", &ok), over = exact_of(j, "over", &ok), total = exact_of(j, "total", &ok);
    long n = (long)num_of(j, "n", &ok), on = (long)num_of(j, "on", &ok);
    long nf = (long)num_of(j, "next_frame", &ok);
    if (ok) {
        vmr_hist_set_state(ob->hist, b, under, over, total, n);
        vmr_orient_hist_set_state(ob->orient, oc, oa, on);
        /* absent from checkpoints written before the count existed */
        const cJSON *sk = cJSON_GetObjectItemCaseSensitive(j, "oskipped");
        vmr_orient_hist_set_skipped(ob->orient, cJSON_IsNumber(sk) ? (long)sk->valuedouble : 0);
        ob->next_frame = nf;
    }
    free(b);
    free(oc);
    free(oa);
    cJSON_Delete(j);
    return ok ? 0 : -1;
}

int vmr_cli_observers_init(vmr_cli_observers *ob, const vmr_cli_config *c, const char *dir, double from_strain,
                           int with_frames)
{
    memset(ob, 0, sizeof *ob);
    vmr_cli_class_opts(c, &ob->classes);
    ob->from_strain = from_strain;
    ob->dir = dir;
    ob->frame_strain = with_frames ? c->ob_frame_strain : 0;
    ob->frame_field = c->ob_frame_field;
    ob->traj_every = with_frames ? c->ob_traj_every : 0;
    ob->traj_format = c->ob_traj_format;
    if (vmr_hist_create(c->ob_hist_bins, c->ob_hist_min, c->ob_hist_max, &ob->hist) ||
        vmr_orient_hist_create(c->ob_orient_bins, &ob->orient)) {
        vmr_cli_lib_error("histograms", VMR_ERR_INVALID);
        vmr_cli_observers_free(ob);
        return VMR_EXIT_USAGE;
    }
    const char *sub[2] = {ob->frame_strain > 0 ? "frames" : NULL, ob->traj_every > 0 ? "trajectory" : NULL};
    for (int i = 0; i < 2; i++)
        if (sub[i]) {
            char *d = vmr_cli_path(dir, sub[i]);
            int bad = vmr_cli_mkdirs(d);
            free(d);
            if (bad) {
                vmr_cli_error("cannot create %s/%s: %s", dir, sub[i], strerror(errno));
                vmr_cli_observers_free(ob);
                return VMR_EXIT_FAIL;
            }
        }
    ob->hooks.on_row = on_row;
    ob->hooks.save = save_state;
    ob->hooks.load = load_state;
    ob->hooks.user = ob;
    return VMR_EXIT_OK;
}

void vmr_cli_observers_free(vmr_cli_observers *ob)
{
    vmr_hist_free(&ob->hist);
    vmr_orient_hist_free(&ob->orient);
}

int vmr_cli_observers_write(vmr_cli_observers *ob, const char *title)
{
    char *p1 = vmr_cli_path(ob->dir, "stress_hist.csv"), *p2 = vmr_cli_path(ob->dir, "orientation.csv");
    int st = vmr_hist_write_csv(ob->hist, p1);
    if (!st)
        st = vmr_orient_hist_write_csv(ob->orient, p2);
    if (!st && vmr_orient_hist_nskipped(ob->orient) > 0)
        vmr_cli_warn("%s: %ld self-intersecting cell shapes (no axis) were left out of the orientation histogram "
                     "(%ld axes in it)", p2, vmr_orient_hist_nskipped(ob->orient),
                     vmr_orient_hist_nsamples(ob->orient));
    free(p1);
    free(p2);
    if (st || vmr_hist_nsamples(ob->hist) == 0) {
        if (st)
            vmr_cli_lib_error("writing the histograms", st);
        return st;
    }
    int nb = vmr_hist_nbins(ob->hist), no = vmr_orient_hist_nbins(ob->orient);
    double *x = malloc((size_t)(nb + no) * sizeof *x), *y = malloc((size_t)(nb + no) * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return VMR_ERR_NOMEM;
    }
    for (int i = 0; i < nb; i++) {
        double lo, hi;
        vmr_hist_bin_range(ob->hist, i, &lo, &hi);
        x[i] = 0.5 * (lo + hi);
        y[i] = vmr_hist_density(ob->hist, i);
    }
    for (int i = 0; i < no; i++) {
        double lo, hi;
        vmr_orient_hist_bin_range(ob->orient, i, &lo, &hi);
        x[nb + i] = 0.5 * (lo + hi);
        y[nb + i] = vmr_orient_hist_mean_aspect_ratio(ob->orient, i);
    }
    vmr_plot_series a = {x, y, NULL, (size_t)nb, "", VMR_PLOT_LINE | VMR_PLOT_POINTS, 1, 1, NULL};
    vmr_plot_series b = {x + nb, y + nb, NULL, (size_t)no, "", VMR_PLOT_LINE | VMR_PLOT_POINTS, 2, 2, NULL};
    vmr_plot_spec sp;
    vmr_plot_spec_default(&sp);
    sp.title = title;
    sp.xlabel = "cell stress #gs#di#u";
    sp.ylabel = "P(#gs#di#u)";
    sp.legend = VMR_PLOT_LEGEND_NONE;
    char *b1 = vmr_cli_path(ob->dir, "stress_hist"), *b2 = vmr_cli_path(ob->dir, "orientation");
    st = vmr_plot_xy(&sp, &a, 1, b1);
    if (!st) {
        sp.xlabel = "major axis angle to the flow (degrees)";
        sp.ylabel = "mean aspect ratio";
        st = vmr_plot_xy(&sp, &b, 1, b2);
    }
    st = vmr_cli_optional_output(st, "plots of the histograms");
    if (st)
        vmr_cli_lib_error("plotting the histograms", st);
    free(b1);
    free(b2);
    free(x);
    free(y);
    return st;
}
