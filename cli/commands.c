/* The command table: what main dispatches on, what 'vmrheo --help' lists,
 * and the two commands that are about the program itself (help, version). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "options.h"
#include "vmrheo/status.h"

const vmr_cli_cmd vmr_cli_cmds[] = {
    {"demo", "the embedded default job (what 'make demo' runs)", vmr_cli_demo, "simulation"},
    {"run", "prepare (or load) a tissue and shear it; writes timeseries, state, run.json", vmr_cli_run,
     "simulation"},
    {"flowcurve", "steady-state flow curve under rate or stress control, with plots", vmr_cli_flowcurve,
     "simulation"},
    {"oscillate", "oscillatory shear: G', G'', harmonics, Lissajous curves; amplitude and frequency sweeps",
     vmr_cli_oscillate, "simulation"},
    {"sweep", "many steady-state points (p0 x T x seeds x values), local pool or MPI", vmr_cli_sweep,
     "simulation"},
    {"relax", "overlap function Q(t), MSD and relaxation time tau without shear", vmr_cli_relax, "simulation"},
    /* the rheometer's transient tests (cli/cmd_rheometer.c) */
    {"creep", "creep and recovery at step stresses: compliance, creep rate, viscosity bifurcation", vmr_cli_creep,
     "simulation"},
    {"startup", "start-up of steady shear at a list of rates: sigma(gamma), the overshoot", vmr_cli_startup,
     "simulation"},
    {"step-strain", "step strain and stress relaxation: G(t) and its plateau", vmr_cli_step_strain, "simulation"},
    {"reversal", "shear reversal: the Bauschinger-like stress transient", vmr_cli_reversal, "simulation"},
    {"prepare", "only prepare a tissue (hot run, quench, FIRE) and save its state", vmr_cli_prepare,
     "simulation"},
    {"snapshot", "picture of a saved state (PNG, SVG), cells coloured by a field", vmr_cli_snapshot, "state"},
    {"export", "a saved state to ParaView (.vtp), HDF5 or a per-cell CSV", vmr_cli_export, "state"},
    {"model", "constitutive model of DST: flow curves, DST boundary, phase diagram", vmr_cli_model, "model"},
    {"fit", "fit the model's parameters to simulation data", vmr_cli_fit, "model"},
    {"plot", "x-y plot (PNG, SVG) of columns of CSV files", vmr_cli_plot, "other"},
    {"config", "print the configuration (--defaults: every key with its default)", vmr_cli_config_cmd, "other"},
    {"version", "print the version", vmr_cli_version, "other"},
    {"help", "this list, or 'help COMMAND': the command's options", vmr_cli_help, "other"},
    {NULL, NULL, NULL, NULL},
};

const vmr_cli_cmd *vmr_cli_cmd_find(const char *name)
{
    for (const vmr_cli_cmd *c = vmr_cli_cmds; c->name; c++)
        if (strcmp(c->name, name) == 0)
            return c;
    return NULL;
}

/* Levenshtein distance of a and b, capped at cap + 1 (names are short). */
static int edits(const char *a, const char *b, int cap)
{
    size_t na = strlen(a), nb = strlen(b);
    if (na > 63 || nb > 63)
        return cap + 1;
    int row[64];
    for (size_t j = 0; j <= nb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= na; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= nb; j++) {
            int up = row[j];
            int best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[nb] > cap ? cap + 1 : row[nb];
}

const vmr_cli_cmd *vmr_cli_cmd_suggest(const char *name)
{
    const vmr_cli_cmd *prefix = NULL, *near = NULL;
    int nprefix = 0, best = 3;
    size_t n = strlen(name);
    for (const vmr_cli_cmd *c = vmr_cli_cmds; c->name; c++) {
        if (n > 0 && strncmp(c->name, name, n) == 0) {
            prefix = c;
            nprefix++;
        }
        int d = edits(name, c->name, 2);
        if (d < best) {
            best = d;
            near = c;
        }
    }
    if (nprefix == 1)
        return prefix;
    /* two edits of a two-letter word are any word */
    return near && (size_t)best < n ? near : NULL;
}

void vmr_cli_usage(FILE *f)
{
    fprintf(f, "usage: vmrheo COMMAND [options]\n"
               "\n"
               "Sheared thermal vertex model of epithelial tissue, and a constitutive model of DST.\n");
    /* one block per group, in the order the groups first appear */
    for (const vmr_cli_cmd *g = vmr_cli_cmds; g->name; g++) {
        int first = 1;
        for (const vmr_cli_cmd *e = vmr_cli_cmds; e < g; e++)
            first &= strcmp(e->group, g->group) != 0;
        if (!first)
            continue;
        fprintf(f, "\n%s commands:\n", g->group);
        for (const vmr_cli_cmd *c = g; c->name; c++)
            if (strcmp(c->group, g->group) == 0)
                fprintf(f, "  %-10s %s\n", c->name, c->summary);
    }
    fprintf(f, "\n'vmrheo COMMAND --help' (or 'vmrheo help COMMAND') describes each command's options.\n");
}

int vmr_cli_version(int argc, char **argv)
{
    vmr_cli_parser p;
    vmr_cli_parser_init(&p, argc, argv, NULL);
    for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;)
        switch (k) {
        case VMR_CLI_OPT_HELP:
            printf("usage: vmrheo version\n"
                   "\n"
                   "Prints 'vmrheo VERSION (kernels: LEVEL)', LEVEL being the SIMD level of the hot\n"
                   "loops on this CPU (avx512f, avx2 or generic). Also 'vmrheo --version'.\n");
            return VMR_EXIT_OK;
        case VMR_CLI_OPT_ARG:
            vmr_cli_error("unexpected argument '%s' (try 'vmrheo version --help')", p.value);
            return VMR_EXIT_USAGE;
        default:
            return VMR_EXIT_USAGE;
        }
    printf("vmrheo %s (kernels: %s)\n", vmr_version(), vmr_simd());
    return VMR_EXIT_OK;
}

/* The message for a name that is no command, with the nearest one. */
static void unknown_command(const char *name)
{
    const vmr_cli_cmd *s = vmr_cli_cmd_suggest(name);
    if (s)
        vmr_cli_error("unknown command '%s'; did you mean '%s'? ('vmrheo --help' lists the commands)", name,
                      s->name);
    else
        vmr_cli_error("unknown command '%s' ('vmrheo --help' lists the commands)", name);
}

int vmr_cli_help(int argc, char **argv)
{
    /* help [COMMAND [SUBCOMMAND...]]: the words up to the first option */
    int words = 1;
    while (words < argc && argv[words][0] != '-')
        words++;
    if (words == 1) {
        vmr_cli_parser p;
        vmr_cli_parser_init(&p, argc, argv, NULL);
        for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;)
            if (k == VMR_CLI_OPT_HELP) {
                printf("usage: vmrheo help [COMMAND [SUBCOMMAND]]\n"
                       "\n"
                       "Without a command: the commands, by group (also 'vmrheo --help'). With one:\n"
                       "its options, as 'vmrheo COMMAND [SUBCOMMAND] --help' prints them.\n");
                return VMR_EXIT_OK;
            } else
                return VMR_EXIT_USAGE;
        vmr_cli_usage(stdout);
        return VMR_EXIT_OK;
    }
    const vmr_cli_cmd *c = vmr_cli_cmd_find(argv[1]);
    if (!c) {
        vmr_cli_set_command(NULL);
        unknown_command(argv[1]);
        return VMR_EXIT_USAGE;
    }
    if (c->run == vmr_cli_help) {
        vmr_cli_usage(stdout);
        return VMR_EXIT_OK;
    }
    /* 'vmrheo help model flowcurve' is 'vmrheo model flowcurve --help' */
    char *av[16];
    int ac = 0;
    for (int i = 1; i < words && ac < 14; i++)
        av[ac++] = argv[i];
    av[ac++] = (char *)"--help";
    av[ac] = NULL;
    vmr_cli_set_command(c->name);
    return c->run(ac, av);
}

int vmr_cli_dispatch(int argc, char **argv)
{
    if (argc < 2) {
        vmr_cli_usage(stderr);
        return VMR_EXIT_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0)
        name = "help";
    else if (strcmp(name, "--version") == 0)
        name = "version";
    const vmr_cli_cmd *c = vmr_cli_cmd_find(name);
    if (!c && name[0] == '-') {
        vmr_cli_error("unknown option '%s' (a command comes first; 'vmrheo --help' lists them)", name);
        return VMR_EXIT_USAGE;
    }
    if (!c) {
        unknown_command(name);
        return VMR_EXIT_USAGE;
    }
    vmr_cli_set_command(c->name);
    char *saved = argv[1];
    argv[1] = (char *)c->name;
    int rc = c->run(argc - 1, argv + 1);
    argv[1] = saved;
    return rc;
}
