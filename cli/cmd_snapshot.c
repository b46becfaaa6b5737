/* `vmrheo snapshot STATE`: a picture (PNG, SVG) of a saved tissue, cells
 * coloured by a per-cell field. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cellfields.h"
#include "cli.h"
#include "config.h"
#include "options.h"
#include "vmrheo/picture.h"
#include "vmrheo/status.h"

enum { OPT_FIELD = VMR_CLI_OPT_LONG, OPT_OUT, OPT_PNG, OPT_SVG, OPT_WIDTH, OPT_VMIN, OPT_VMAX, OPT_SET };

static const vmr_cli_option snapshot_options[] = {
    {"field", "NAME", OPT_FIELD, "colour by NAME (default aspect_ratio; 'none' for plain cells); classes\n"
                                 "(perimeter_class, stress_class) in blue (liquid-like) and yellow"},
    {"out", "BASE", OPT_OUT, "writes BASE.png and BASE.svg (default: STATE without .state)"},
    {"png", NULL, OPT_PNG, "only the PNG"},
    {"svg", NULL, OPT_SVG, "only the SVG"},
    {"width", "PIXELS", OPT_WIDTH, "picture width (default 800)"},
    {"vmin", "X", OPT_VMIN, "lower end of the colour range (default: the data's)"},
    {"vmax", "X", OPT_VMAX, "upper end of the colour range (default: the data's)"},
    {"set", "SECTION.KEY=VALUE", OPT_SET, "e.g. observe.stress_threshold=0.01"},
    {NULL, NULL, 0, NULL},
};

static void snapshot_help(void)
{
    printf("usage: vmrheo snapshot STATE [options]\n"
           "\n"
           "Picture of a saved tissue (PNG and SVG): cells coloured by a per-cell field, cells crossing\n"
           "the periodic boundary drawn whole under the Lees-Edwards offset, with a caption.\n"
           "\n"
           "options:\n");
    vmr_cli_options_print(stdout, snapshot_options);
    printf("fields: ");
    for (int i = 0; vmr_cell_field_name(i); i++)
        printf("%s%s", i ? ", " : "", vmr_cell_field_name(i));
    printf("\n");
}

int vmr_cli_snapshot(int argc, char **argv)
{
    const char *state = NULL, *field = "aspect_ratio", *out = NULL;
    int formats = 0, width = 0;
    double vmin = NAN, vmax = NAN;
    long w;
    char err[1024];
    vmr_cli_config c;
    vmr_cli_config_default(&c);
    vmr_cli_parser p;
    vmr_cli_parser_init(&p, argc, argv, snapshot_options);
    for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;) {
        switch (k) {
        case VMR_CLI_OPT_HELP:
            snapshot_help();
            return VMR_EXIT_OK;
        case VMR_CLI_OPT_ARG:
            if (state) {
                vmr_cli_error("unexpected argument '%s': one STATE (try 'vmrheo snapshot --help')", p.value);
                return VMR_EXIT_USAGE;
            }
            state = p.value;
            break;
        case OPT_FIELD:
            field = p.value;
            break;
        case OPT_OUT:
            out = p.value;
            break;
        case OPT_PNG:
            formats = VMR_PICTURE_PNG;
            break;
        case OPT_SVG:
            formats = VMR_PICTURE_SVG;
            break;
        case OPT_WIDTH:
            /* the picture code checks the width's range */
            if (vmr_cli_parser_integer(&p, 1, 1000000, &w))
                return VMR_EXIT_USAGE;
            width = (int)w;
            break;
        case OPT_VMIN:
        case OPT_VMAX:
            if (vmr_cli_parser_number(&p, -HUGE_VAL, HUGE_VAL, k == OPT_VMIN ? &vmin : &vmax))
                return VMR_EXIT_USAGE;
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
        vmr_cli_error("no STATE given (try 'vmrheo snapshot --help')");
        return VMR_EXIT_USAGE;
    }
    vmr_sim *s = NULL;
    vmr_class_opts co;
    int rc = vmr_cli_cell_state_load(state, &c, &s, &co);
    if (rc)
        return rc;
    char base[4096];
    if (out)
        snprintf(base, sizeof base, "%s", out);
    else {
        snprintf(base, sizeof base, "%s", state);
        char *dot = strrchr(base, '.');
        if (dot && strcmp(dot, ".state") == 0)
            *dot = '\0';
    }
    int st = vmr_cli_cell_picture(s, &co, strcmp(field, "none") == 0 ? NULL : field, base, formats, width, vmin,
                                  vmax);
    if (st) {
        vmr_cli_lib_error("drawing the picture", st);
        rc = st == VMR_ERR_NOTFOUND || st == VMR_ERR_INVALID ? VMR_EXIT_USAGE : VMR_EXIT_FAIL;
    } else
        vmr_cli_note("wrote %s.%s", base,
                     formats == VMR_PICTURE_PNG ? "png" : formats == VMR_PICTURE_SVG ? "svg" : "{png,svg}");
    vmr_sim_free(&s);
    return rc;
}
