/* `vmrheo export STATE`: a saved tissue with every per-cell field, to
 * ParaView (.vtp), a one-frame HDF5 trajectory and/or a per-cell CSV. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include "cellfields.h"
#include "cli.h"
#include "config.h"
#include "options.h"
#include "vmrheo/io.h"
#include "vmrheo/status.h"

enum { OPT_VTP = VMR_CLI_OPT_LONG, OPT_H5, OPT_CELLS, OPT_SET };

static const vmr_cli_option export_options[] = {
    {"vtp", "FILE", OPT_VTP, "VTK PolyData (.vtp), cell fields as CellData"},
    {"h5", "FILE", OPT_H5, "HDF5 frame in the trajectory layout of docs/pictures.md"},
    {"cells", "FILE", OPT_CELLS, "CSV: cell, then one column per field"},
    {"set", "SECTION.KEY=VALUE", OPT_SET, "e.g. observe.stress_measure=shear_magnitude"},
    {NULL, NULL, 0, NULL},
};

static void export_help(void)
{
    printf("usage: vmrheo export STATE [--vtp FILE] [--h5 FILE] [--cells FILE] [--set SECTION.KEY=VALUE]...\n"
           "\n"
           "Export a saved tissue with every per-cell field: VTK XML PolyData for ParaView (--vtp),\n"
           "a one-frame HDF5 trajectory (--h5), and/or a CSV with one row per cell (--cells).\n"
           "\n"
           "options:\n");
    vmr_cli_options_print(stdout, export_options);
}

/* The CSV of --cells: cell, then one column per field. A vmr_status. */
static int write_cells_csv(vmr_sim *s, const vmr_field *fl, int nf, const char *path)
{
    char *txt = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&txt, &len);
    if (!f)
        return VMR_ERR_NOMEM;
    fprintf(f, "cell");
    for (int k = 0; k < nf; k++)
        fprintf(f, ",%s", fl[k].name);
    fputc('\n', f);
    for (int i = 0; i < vmr_sim_ncells(s); i++) {
        fprintf(f, "%d", i);
        for (int k = 0; k < nf; k++)
            fprintf(f, ",%.10g", fl[k].data[i]);
        fputc('\n', f);
    }
    int st = fclose(f) == 0 ? vmr_write_file_atomic(path, txt, len) : VMR_ERR_NOMEM;
    free(txt);
    return st;
}

int vmr_cli_export(int argc, char **argv)
{
    const char *state = NULL, *vtp = NULL, *h5 = NULL, *cells = NULL;
    char err[1024];
    vmr_cli_config c;
    vmr_cli_config_default(&c);
    vmr_cli_parser p;
    vmr_cli_parser_init(&p, argc, argv, export_options);
    for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;) {
        switch (k) {
        case VMR_CLI_OPT_HELP:
            export_help();
            return VMR_EXIT_OK;
        case VMR_CLI_OPT_ARG:
            if (state) {
                vmr_cli_error("unexpected argument '%s': one STATE (try 'vmrheo export --help')", p.value);
                return VMR_EXIT_USAGE;
            }
            state = p.value;
            break;
        case OPT_VTP:
            vtp = p.value;
            break;
        case OPT_H5:
            h5 = p.value;
            break;
        case OPT_CELLS:
            cells = p.value;
            break;
        case OPT_SET:
            if (vmr_cli_config_override(&c, p.value, err, sizeof err) != 0) {
                vmr_cli_error("%s", err);
                return VMR_EXIT_USAGE;
            }
            break;
        default:
            return VMR_EXIT_USAGE;
        }
    }
    if (!state) {
        vmr_cli_error("no STATE given (try 'vmrheo export --help')");
        return VMR_EXIT_USAGE;
    }
    if (!vtp && !h5 && !cells) {
        vmr_cli_error("give --vtp, --h5 and/or --cells");
        return VMR_EXIT_USAGE;
    }
    vmr_sim *s = NULL;
    vmr_class_opts co;
    int rc = vmr_cli_cell_state_load(state, &c, &s, &co);
    if (rc)
        return rc;
    vmr_field *fl = NULL;
    double *buf = NULL;
    int nf = 0, st = vmr_cli_cell_fields(s, &co, &fl, &buf, &nf);
    if (!st && vtp)
        st = vmr_cli_cell_fields_vtp(s, fl, nf, vtp);
    if (!st && h5)
        st = vmr_cli_cell_fields_h5(s, fl, nf, h5);
    if (!st && cells)
        st = write_cells_csv(s, fl, nf, cells);
    if (st) {
        vmr_cli_lib_error("writing the export", st);
        rc = VMR_EXIT_FAIL;
    }
    free(fl);
    free(buf);
    vmr_sim_free(&s);
    return rc;
}
