/* `vmrheo model ...` and `vmrheo fit ...`: entry points and shared helpers. */
#ifndef VMRHEO_CLI_MODEL_H
#define VMRHEO_CLI_MODEL_H

#include <stddef.h>
#include "vmrheo/model.h"
#include "vmrheo/plot.h"

/* argv[0] is "model"; returns the process exit status (0 ok, 1 failure, 2 bad input). */
int vmr_cli_model(int argc, char **argv);

/* argv[0] is "fit"; returns the process exit status (0 ok, 1 failure, 2 bad input). */
int vmr_cli_fit(int argc, char **argv);

/* ---- helpers shared by cmd_model.c and cmd_fit.c (defined in model_common.c) ---- */

/* Print "vmrheo CMD: message" (printf-style, bad input) and return the exit status 2. */
int vmr_cli_model_usage(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* 1 when a command group was called without a command or with help (-h, --help, help). */
int vmr_cli_model_wants_help(int argc, char **argv);

/* If argv[*i] is option name (as "--name V" or "--name=V"), set *val, advance *i
 * past it and return 1; return -1 (after a message) when the value is missing. */
int vmr_cli_model_option(const char *cmd, int argc, char **argv, int *i, const char *name,
                         const char **val);

/* Finite number from text; prints a message naming cmd and opt on failure (returns 2). */
int vmr_cli_model_number(const char *cmd, const char *opt, const char *text, double *v);

/* Count >= min from text; prints a message on failure (returns 2). */
int vmr_cli_model_count(const char *cmd, const char *opt, const char *text, size_t min,
                        size_t *v);

/* Comma-separated finite numbers (at most max); prints a message on failure (returns 2). */
int vmr_cli_model_list(const char *cmd, const char *opt, const char *text, double *v,
                       size_t max, size_t *n);

/* Kinds of the options of a table (vmr_cli_model_optdef). */
enum {
    VMR_CLI_MODEL_NUMBER, /* finite number into double *val */
    VMR_CLI_MODEL_COUNT,  /* count >= arg into size_t *val */
    VMR_CLI_MODEL_LIST,   /* up to arg numbers into double val[], how many into *n */
    VMR_CLI_MODEL_TEXT,   /* the text itself into const char **val */
    VMR_CLI_MODEL_FLAG    /* no value: sets int *val to 1 */
};

/* One option of a command. */
typedef struct vmr_cli_model_optdef {
    const char *name; /* "--name" (values also as "--name=V") */
    int kind;         /* VMR_CLI_MODEL_* */
    void *val;
    size_t arg; /* COUNT: smallest value; LIST: capacity of val */
    size_t *n;  /* LIST: number of values read */
} vmr_cli_model_optdef;

/* If argv[*i] is one of the n options of defs, store its value, advance *i past
 * it and return 1; 0 if it is none of them; -1 after a message for a bad value. */
int vmr_cli_model_options(const char *cmd, int argc, char **argv, int *i,
                          const vmr_cli_model_optdef *defs, size_t n);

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

/* If argv[*i] is --params or --set, record it in src, advance *i and return 1;
 * 0 if it is neither; -1 after a message. */
int vmr_cli_model_source_option(const char *cmd, int argc, char **argv, int *i,
                                vmr_cli_model_sources *src);

/* Defaults, then the --params files in order, then every --set in order, then
 * the check of every constant; 0, or 2 after a message. */
int vmr_cli_model_load(const char *cmd, const vmr_cli_model_sources *src, vmr_model_params *p);

/* Read the [model] section of an INI file into p (other sections are ignored). */
int vmr_cli_model_read_params(const char *cmd, const char *path, vmr_model_params *p);

/* Apply one --set model.KEY=VALUE. */
int vmr_cli_model_apply_set(const char *cmd, const char *assignment, vmr_model_params *p);

/* Exit status for a library status: 2 for bad input, 1 otherwise. */
int vmr_cli_model_exit(int status);

/* Print "vmrheo CMD: WHAT: detail" for a failed library call; returns the exit status. */
int vmr_cli_model_report(const char *cmd, const char *what, int status);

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
int vmr_cli_model_plot(const char *cmd, const char *base, const char *suffix,
                       const vmr_plot_spec *sp, const vmr_plot_series *ser, size_t n);

#endif
