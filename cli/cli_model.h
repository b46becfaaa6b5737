/* `vmrheo model ...` and `vmrheo fit ...`: entry points and shared helpers. */
#ifndef VMRHEO_CLI_MODEL_H
#define VMRHEO_CLI_MODEL_H

#include <stddef.h>
#include "vmrheo/model.h"
#include "vmrheo/plot.h"

/* argv[0] is "model"; returns a VMR_EXIT_* status (cli/cli.h). */
int vmr_cli_model(int argc, char **argv);

/* argv[0] is "fit"; returns a VMR_EXIT_* status (cli/cli.h). */
int vmr_cli_fit(int argc, char **argv);

/* ---- helpers shared by cmd_model.c and cmd_fit.c (defined in model_common.c) ---- */

/* Print an error ("vmrheo CMD: error: ...", vmr_cli_error) about bad input
 * and return VMR_EXIT_USAGE. */
int vmr_cli_model_bad_input(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;


/* 1 when a command group was called without a command or with help (-h, --help, help). */
int vmr_cli_model_wants_help(int argc, char **argv);

/* Kinds of the options of a table (vmr_cli_model_optdef). */
enum {
    VMR_CLI_MODEL_NUMBER, /* finite number into double *val */
    VMR_CLI_MODEL_COUNT,  /* count >= arg into size_t *val */
    VMR_CLI_MODEL_LIST,   /* up to arg numbers into double val[], how many into *n */
    VMR_CLI_MODEL_TEXT,   /* the text itself into const char **val */
    VMR_CLI_MODEL_FLAG,   /* no value: sets int *val to 1 */
    VMR_CLI_MODEL_FILES   /* no value: the arguments after it, up to the next option, go to
                           * the vmr_cli_model_files *val instead of the positional list */
};

/* A list of file arguments. */
typedef struct vmr_cli_model_files {
    const char **v;
    size_t n, max;
} vmr_cli_model_files;

/* One option of a command. */
typedef struct vmr_cli_model_optdef {
    const char *name; /* "--name" (values as "--name V" or "--name=V") */
    int kind;         /* VMR_CLI_MODEL_* */
    void *val;
    size_t arg; /* COUNT: smallest value; LIST: capacity of val */
    size_t *n;  /* LIST: number of values read */
} vmr_cli_model_optdef;

#define VMR_CLI_MODEL_MAX_PARAMS 8
#define VMR_CLI_MODEL_MAX_SETS 64

/* Where the constants of a command come from: --params files and --set
 * assignments, each in command-line order. */
typedef struct vmr_cli_model_sources {
    const char *params[VMR_CLI_MODEL_MAX_PARAMS];
    size_t nparams;
    const char *sets[VMR_CLI_MODEL_MAX_SETS];
    size_t nsets;
} vmr_cli_model_sources;

/* Parse argv[1..] with getopt_long: the n options of defs, --params and --set
 * (into src), -h as --help (defs must hold a FLAG named "--help"), and the
 * other arguments, in order, into positional (NULL: arguments are refused).
 * Returns 0, or VMR_EXIT_USAGE after a message. */
int vmr_cli_model_parse(int argc, char **argv, const vmr_cli_model_optdef *defs, size_t n,
                        vmr_cli_model_sources *src, vmr_cli_model_files *positional);

/* Defaults, then the --params files in order, then every --set in order, then
 * the check of every constant; VMR_EXIT_OK, or another status after a message. */
int vmr_cli_model_load(const vmr_cli_model_sources *src, vmr_model_params *p);

/* Read the [model] section of an INI file into p (other sections are ignored). */
int vmr_cli_model_read_params(const char *path, vmr_model_params *p);

/* Apply one --set model.KEY=VALUE. */
int vmr_cli_model_apply_set(const char *assignment, vmr_model_params *p);

/* Exit status for a library status: VMR_EXIT_USAGE for bad input, VMR_EXIT_FAIL otherwise. */
int vmr_cli_model_exit(int status);

/* Print "vmrheo CMD: error: WHAT: detail" for a failed library call; returns the exit status. */
int vmr_cli_model_report(const char *what, int status);

/* Base name for plots next to a CSV file (FILE.csv -> FILE). */
void vmr_cli_model_plot_base(const char *csv, char *base, size_t len);

/* Legend text of the curve at (p0, T). */
void vmr_cli_model_curve_label(char *buf, size_t len, double p0, double T);

/* Default spec with these axes (log or not), labels, title and legend place. */
void vmr_cli_model_spec(vmr_plot_spec *sp, int xlog, int ylog, const char *xlabel,
                        const char *ylabel, const char *title, int legend);

/* Default spec with log-log axes of shear rate and shear stress, and title. */
void vmr_cli_model_flow_spec(vmr_plot_spec *sp, const char *title);

/* Plot n series to BASE+SUFFIX.png/.svg; returns the exit status (after a message). */
int vmr_cli_model_plot(const char *base, const char *suffix, const vmr_plot_spec *sp,
                       const vmr_plot_series *ser, size_t n);

#endif
