/* `vmrheo model ...` and `vmrheo fit ...`: entry points and shared helpers. */
#ifndef VMRHEO_CLI_MODEL_H
#define VMRHEO_CLI_MODEL_H

#include <stddef.h>
#include "vmrheo/model.h"

/* argv[0] is "model"; returns the process exit status (0 ok, 1 failure, 2 bad input). */
int vmr_cli_model(int argc, char **argv);

/* argv[0] is "fit"; returns the process exit status (0 ok, 1 failure, 2 bad input). */
int vmr_cli_fit(int argc, char **argv);

/* ---- helpers shared by cmd_model.c and cmd_fit.c (defined in cmd_model.c) ---- */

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

#endif
