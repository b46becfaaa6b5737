/* Plots and pictures a command makes as a by-product (the histograms of a
 * run, the flow-curve and relaxation plots, the model plots) are skipped
 * with a warning in a build that left their backend out (VMR_WITH_PLPLOT,
 * VMR_WITH_CAIRO, VMR_WITH_HDF5 = OFF): the tables, the command's result,
 * are still written and the command succeeds. Outputs asked for by name
 * (vmrheo plot, snapshot, pictures and trajectories of a run) still fail. */
#include <string.h>
#include "cli.h"
#include "vmrheo/status.h"

int vmr_cli_optional_output(int status, const char *what)
{
    static char warned[256];
    if (status != VMR_ERR_UNSUPPORTED)
        return status;
    /* one warning per backend and process: the detail ends with the option */
    const char *d = vmr_error_detail(), *opt = strstr(d, "(VMR_WITH_");
    if (!opt)
        opt = d;
    if (!strstr(warned, opt) && strlen(warned) + strlen(opt) + 1 < sizeof warned) {
        vmr_cli_warn("%s skipped: %s", what, opt);
        strcat(warned, opt);
    }
    return VMR_OK;
}
