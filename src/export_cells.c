/* What the export formats share: flattened cell lists, unwrapped polygons
 * and the checks of field names (src/export_cells.h). In libvmrheo, so that
 * the VTP writer (core) and the HDF5 trajectories (libvmrheo_output) give
 * the same layout. */
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "export_cells.h"

/* Vertex ids of every cell, CCW, in the order of vmr_sim_cell_polygon. */
int vmr_export_cell_lists(vmr_sim *s, int **offsets, int **verts)
{
    const vmr_mesh *m = &s->m;
    int N = m->nc;
    int *off = malloc((size_t)(N + 1) * sizeof *off);
    if (!off)
        return vmr_fail(VMR_ERR_NOMEM, "cell lists of %d cells", N);
    off[0] = 0;
    for (int c = 0; c < N; c++)
        off[c + 1] = off[c] + m->cn[c];
    int *v = malloc((size_t)(off[N] > 0 ? off[N] : 1) * sizeof *v);
    if (!v) {
        free(off);
        return vmr_fail(VMR_ERR_NOMEM, "cell lists of %d cells", N);
    }
    for (int c = 0; c < N; c++)
        for (int k = 0; k < m->cn[c]; k++)
            v[off[c] + k] = vmr_he_start(m, m->che[c * VMR_MS + k]);
    *offsets = off;
    *verts = v;
    return 0;
}

/* Unwrapped polygons of all cells, flattened with the offsets of the cell lists. */
int vmr_export_cell_polygons(vmr_sim *s, const int *off, double **px, double **py)
{
    int N = vmr_sim_ncells(s);
    size_t n = (size_t)(off[N] > 0 ? off[N] : 1);
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return vmr_fail(VMR_ERR_NOMEM, "polygons of %d cells", N);
    }
    for (int c = 0; c < N; c++) {
        int k = vmr_sim_cell_polygon(s, c, x + off[c], y + off[c], off[c + 1] - off[c]);
        if (k != off[c + 1] - off[c]) {
            free(x);
            free(y);
            return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d: polygon has %d sides, list %d", c, k,
                            off[c + 1] - off[c]);
        }
    }
    *px = x;
    *py = y;
    return 0;
}

static const char *const builtin_vtp_names[] = {"cell_id", "species", "area", "perimeter"};

/* Names end up as HDF5 link names and XML attributes, so '/' and the
 * relative names are refused rather than silently rewritten. */
int vmr_export_check_fields(const vmr_field *fields, int nfields, int vtp)
{
    if (nfields < 0 || (nfields > 0 && !fields))
        return vmr_fail(VMR_ERR_INVALID, "fields: %d fields without an array", nfields);
    for (int i = 0; i < nfields; i++) {
        const char *nm = fields[i].name;
        if (!nm || !nm[0] || strlen(nm) > VMR_EXPORT_FIELD_NAME_MAX || strchr(nm, '/') || !strcmp(nm, ".") ||
            !strcmp(nm, ".."))
            return vmr_fail(VMR_ERR_INVALID, "field %d: bad name '%s'", i, nm ? nm : "(null)");
        for (const char *p = nm; *p; p++)
            if ((unsigned char)*p < 0x20)
                return vmr_fail(VMR_ERR_INVALID, "field %d: control character in name", i);
        if (!fields[i].data)
            return vmr_fail(VMR_ERR_INVALID, "field %s: no data", nm);
        for (int j = 0; j < i; j++)
            if (!strcmp(fields[j].name, nm))
                return vmr_fail(VMR_ERR_INVALID, "field %s given twice", nm);
        if (vtp)
            for (size_t j = 0; j < sizeof builtin_vtp_names / sizeof *builtin_vtp_names; j++)
                if (!strcmp(builtin_vtp_names[j], nm))
                    return vmr_fail(VMR_ERR_INVALID, "field %s: name is reserved", nm);
    }
    return 0;
}
