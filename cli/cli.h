/* Shared pieces of the command-line program: exit statuses, the message
 * format, the command table and a few helpers every command uses.
 *
 * It includes no other header of cli/ and none of them includes it: every .c
 * file of the program includes it itself (docs/architecture.md, "The program"). */
#ifndef VMR_CLI_H
#define VMR_CLI_H
#include <stdio.h>

/* Exit statuses of every command: 0 done, 1 failed (I/O, numerics), 2 bad
 * input (options, configuration, files), 130 interrupted (SIGINT/SIGTERM,
 * after a checkpoint). */
enum { VMR_EXIT_OK = 0, VMR_EXIT_FAIL = 1, VMR_EXIT_USAGE = 2, VMR_EXIT_INTERRUPTED = 130 };

/* A command's entry point: argv[0] is the command's name; returns a VMR_EXIT_*. */
typedef int (*vmr_cli_handler)(int argc, char **argv);

/* One command of the program (cli/commands.c holds the table). */
typedef struct vmr_cli_cmd {
    const char *name;
    const char *summary; /* one line for 'vmrheo --help' */
    vmr_cli_handler run;
    const char *group;   /* heading it is listed under ("simulation", ...) */
} vmr_cli_cmd;

/* The command table, in the order of 'vmrheo --help', ended by a NULL name. */
extern const vmr_cli_cmd vmr_cli_cmds[];
/* The command called name, or NULL. */
const vmr_cli_cmd *vmr_cli_cmd_find(const char *name);
/* The command whose name is nearest to a mistyped one (a prefix of only one
 * command, or at most two edits away), or NULL. */
const vmr_cli_cmd *vmr_cli_cmd_suggest(const char *name);
/* The top-level usage, generated from the table. */
void vmr_cli_usage(FILE *f);
/* Run the command argv[1] names (or --help, --version) with argv + 1;
 * an unknown one is reported with the nearest name. A VMR_EXIT_*. */
int vmr_cli_dispatch(int argc, char **argv);

/* The commands' entry points (argv[0] is the command's name). */
int vmr_cli_demo(int argc, char **argv);      /* cmd_run.c */
int vmr_cli_run(int argc, char **argv);       /* cmd_run.c */
int vmr_cli_prepare(int argc, char **argv);   /* cmd_run.c */
int vmr_cli_config_cmd(int argc, char **argv); /* cmd_run.c */
int vmr_cli_flowcurve(int argc, char **argv); /* cmd_flowcurve.c */
int vmr_cli_oscillate(int argc, char **argv); /* cmd_oscillate.c */
int vmr_cli_sweep(int argc, char **argv);     /* cmd_sweep.c */
int vmr_cli_relax(int argc, char **argv);     /* cmd_relax.c */
/* cmd_rheometer.c: the rheometer's transient tests */
int vmr_cli_creep(int argc, char **argv);
int vmr_cli_startup(int argc, char **argv);
int vmr_cli_step_strain(int argc, char **argv);
int vmr_cli_reversal(int argc, char **argv);
int vmr_cli_snapshot(int argc, char **argv);  /* cmd_snapshot.c */
int vmr_cli_export(int argc, char **argv);    /* cmd_export.c */
int vmr_cli_model(int argc, char **argv);     /* cmd_model.c */
int vmr_cli_fit(int argc, char **argv);       /* cmd_fit.c */
int vmr_cli_plot(int argc, char **argv);      /* cmd_plot.c */
int vmr_cli_version(int argc, char **argv);   /* commands.c */
int vmr_cli_help(int argc, char **argv);      /* commands.c */

/* The program's one message format (messages.c), on stderr: "vmrheo CMD: error: ...",
 * "vmrheo CMD: warning: ..." and "vmrheo CMD: ..." (a note), CMD being the
 * command set by main (vmr_cli_set_command); "vmrheo: ..." before. */
void vmr_cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void vmr_cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void vmr_cli_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void vmr_cli_set_command(const char *cmd);
/* The command set by vmr_cli_set_command (NULL before). */
const char *vmr_cli_command(void);
/* The first error printed by this command ("" if none), for run.json. */
const char *vmr_cli_first_error(void);
/* Print the library's status and detail as an error. */
void vmr_cli_lib_error(const char *what, int status);
/* status, or 0 with a warning when it is VMR_ERR_UNSUPPORTED: a by-product
 * output (what) whose backend this build left out (cli/optional_output.c). */
int vmr_cli_optional_output(int status, const char *what);
/* mkdir -p (outdir.c); returns 0 or -1 with errno set. */
int vmr_cli_mkdirs(const char *path);
/* Monotonic wall clock in seconds (clock.c). */
double vmr_cli_now(void);
#endif
