/* Pictures and files of the per-cell fields of a tissue (cellfields.h). */
#define _POSIX_C_SOURCE 200809L
#include "cellfields.h"
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "config.h"
#include "vmrheo/picture.h"
#include "vmrheo/status.h"

void vmr_cli_class_opts(const vmr_cli_config *c, vmr_class_opts *o)
{
    vmr_class_opts_default(o);
    o->perimeter_threshold = c->ob_perim_thr;
    o->stress_threshold = c->ob_stress_thr;
    o->stress_measure = c->ob_measure;
    o->stress_convention = c->p.stress_convention;
}

int vmr_cli_cell_state_load(const char *path, struct vmr_cli_config *c, vmr_sim **s, vmr_class_opts *co)
{
    int st = vmr_sim_load(path, s);
    if (st) {
        vmr_cli_lib_error("cannot read the state", st);
        return VMR_EXIT_USAGE;
    }
    c->p.stress_convention = vmr_sim_params(*s)->stress_convention;
    vmr_cli_class_opts(c, co);
    return VMR_EXIT_OK;
}

int vmr_cli_cell_picture(vmr_sim *s, const vmr_class_opts *co, const char *field, const char *base, int formats,
                         int width, double vmin, double vmax)
{
    int n = vmr_sim_ncells(s);
    double *f = NULL;
    vmr_picture_opts po;
    vmr_picture_opts_default(&po);
    char cap[256];
    vmr_picture_caption(s, cap, sizeof cap);
    po.caption = cap;
    po.formats = formats;
    if (width > 0)
        po.width = width;
    if (field) {
        f = malloc((size_t)n * sizeof *f);
        if (!f)
            return VMR_ERR_NOMEM;
        int st = vmr_sim_cell_field(s, field, co, f);
        if (st) {
            free(f);
            return st;
        }
        po.field = f;
        po.field_label = field;
        po.vmin = vmin;
        po.vmax = vmax;
        if (strstr(field, "_class"))
            po.mode = VMR_PICTURE_CLASSES;
    }
    int st = vmr_sim_picture(s, &po, base);
    free(f);
    return st;
}

int vmr_cli_cell_fields(vmr_sim *s, const vmr_class_opts *co, vmr_field **fields, double **store, int *nfields)
{
    int n = vmr_sim_ncells(s), k = 0;
    while (vmr_sim_cell_field_name(s, k)) /* the fields of its model too (polarity) */
        k++;
    vmr_field *fl = calloc((size_t)k, sizeof *fl);
    double *buf = malloc((size_t)k * (size_t)n * sizeof *buf);
    if (!fl || !buf) {
        free(fl);
        free(buf);
        return VMR_ERR_NOMEM;
    }
    for (int i = 0; i < k; i++) {
        fl[i].name = vmr_sim_cell_field_name(s, i);
        fl[i].data = buf + (size_t)i * n;
        int st = vmr_sim_cell_field(s, fl[i].name, co, buf + (size_t)i * n);
        if (st) {
            free(fl);
            free(buf);
            return st;
        }
    }
    *fields = fl;
    *store = buf;
    *nfields = k;
    return VMR_OK;
}

int vmr_cli_cell_fields_h5(vmr_sim *s, const vmr_field *fields, int nfields, const char *path)
{
    vmr_traj *t = NULL;
    int st = vmr_traj_create(path, &t);
    if (!st)
        st = vmr_traj_append(t, s, fields, nfields);
    if (!st)
        st = vmr_traj_close(&t);
    else if (t)
        vmr_traj_discard(&t);
    return st;
}

int vmr_cli_cell_fields_vtp(vmr_sim *s, const vmr_field *fields, int nfields, const char *path)
{
    vmr_field *vf = malloc((size_t)(nfields > 0 ? nfields : 1) * sizeof *vf);
    if (!vf)
        return VMR_ERR_NOMEM;
    int nv = 0;
    for (int k = 0; k < nfields; k++)
        if (strcmp(fields[k].name, "area") && strcmp(fields[k].name, "perimeter") &&
            strcmp(fields[k].name, "species"))
            vf[nv++] = fields[k];
    int st = vmr_sim_write_vtp(s, vf, nv, path);
    free(vf);
    return st;
}
