/* vmrheo: command-line entry point and subcommand dispatch. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "cli.h"
#include "cli_model.h"
#include "observers.h"
#include "vmrheo/status.h"

/* cmd_plot.c */
int vmr_cli_plot(int argc, char **argv);

/* the first error of the command, for run.json's "reason" */
static char first_error[2048];
/* the command running, for the prefix of every message ("vmrheo run: ...") */
static const char *current_command = NULL;

const char *vmr_cli_first_error(void) { return first_error; }

void vmr_cli_set_command(const char *cmd) { current_command = cmd; }

const char *vmr_cli_command(void) { return current_command; }

/* the one message format of the program: "vmrheo CMD: KIND: text" */
static void vmessage(const char *kind, const char *fmt, va_list ap)
{
    char msg[2048];
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (current_command)
        fprintf(stderr, "vmrheo %s: %s%s%s\n", current_command, kind ? kind : "", kind ? ": " : "", msg);
    else
        fprintf(stderr, "vmrheo: %s%s%s\n", kind ? kind : "", kind ? ": " : "", msg);
    if (kind && strcmp(kind, "error") == 0 && !first_error[0])
        snprintf(first_error, sizeof first_error, "%s", msg);
}

void vmr_cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage("error", fmt, ap);
    va_end(ap);
}

void vmr_cli_warn(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage("warning", fmt, ap);
    va_end(ap);
}

void vmr_cli_note(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage(NULL, fmt, ap);
    va_end(ap);
}

void vmr_cli_lib_error(const char *what, int status)
{
    const char *d = vmr_error_detail();
    if (d && d[0])
        vmr_cli_error("%s: %s (%s)", what, d, vmr_strerror(status));
    else
        vmr_cli_error("%s: %s", what, vmr_strerror(status));
}

int vmr_cli_mkdirs(const char *path)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (mkdir(buf, 0755) != 0 && errno != EEXIST)
                return -1;
            buf[i] = c;
        }
    }
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

double vmr_cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vmrheo COMMAND [options]\n"
            "\n"
            "Sheared thermal vertex model of epithelial tissue, and a constitutive model of DST.\n"
            "\n"
            "commands:\n"
            "  demo       the embedded default job (what 'make demo' runs)\n"
            "  run        prepare (or load) a tissue and shear it; writes timeseries, state, run.json\n"
            "  flowcurve  steady-state flow curve under rate or stress control, with plots\n"
            "  sweep      many steady-state points (p0 x T x seeds x values), local pool or MPI\n"
            "  relax      overlap function Q(t), MSD and relaxation time tau without shear\n"
            "  snapshot   picture of a saved state (PNG, SVG), cells coloured by a field\n"
            "  export     a saved state to ParaView (.vtp), HDF5 or a per-cell CSV\n"
            "  prepare    only prepare a tissue (hot run, quench, FIRE) and save its state\n"
            "  config     print the configuration (--defaults: every key with its default)\n"
            "  model      constitutive model of DST: flow curves, DST boundary, phase diagram\n"
            "  fit        fit the model's parameters to simulation data\n"
            "  plot       x-y plot (PNG, SVG) of columns of CSV files\n"
            "  version    print the version\n"
            "\n"
            "'vmrheo COMMAND --help' describes each command's options.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return VMR_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    vmr_cli_set_command(cmd);
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        usage(stdout);
        return VMR_EXIT_OK;
    }
    if (strcmp(cmd, "version") == 0 || strcmp(cmd, "--version") == 0) {
        printf("vmrheo %s (kernels: %s)\n", vmr_version(), vmr_simd());
        return VMR_EXIT_OK;
    }
    if (strcmp(cmd, "run") == 0)
        return vmr_cli_run(argc - 1, argv + 1);
    if (strcmp(cmd, "demo") == 0)
        return vmr_cli_demo(argc - 1, argv + 1);
    if (strcmp(cmd, "flowcurve") == 0)
        return vmr_cli_flowcurve(argc - 1, argv + 1);
    if (strcmp(cmd, "sweep") == 0)
        return vmr_cli_sweep(argc - 1, argv + 1);
    if (strcmp(cmd, "relax") == 0)
        return vmr_cli_relax(argc - 1, argv + 1);
    if (strcmp(cmd, "snapshot") == 0)
        return vmr_cli_snapshot(argc - 1, argv + 1);
    if (strcmp(cmd, "export") == 0)
        return vmr_cli_export(argc - 1, argv + 1);
    if (strcmp(cmd, "prepare") == 0)
        return vmr_cli_prepare(argc - 1, argv + 1);
    if (strcmp(cmd, "config") == 0)
        return vmr_cli_config_cmd(argc - 1, argv + 1);
    if (strcmp(cmd, "model") == 0)
        return vmr_cli_model(argc - 1, argv + 1);
    if (strcmp(cmd, "fit") == 0)
        return vmr_cli_fit(argc - 1, argv + 1);
    if (strcmp(cmd, "plot") == 0)
        return vmr_cli_plot(argc - 1, argv + 1);
    vmr_cli_set_command(NULL);
    vmr_cli_error("unknown command '%s' (try 'vmrheo --help')", cmd);
    return VMR_EXIT_USAGE;
}
