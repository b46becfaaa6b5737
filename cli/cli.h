/* Shared pieces of the command-line program. */
#ifndef VMR_CLI_H
#define VMR_CLI_H
#include <stdio.h>

/* Exit statuses of every command. */
enum { VMR_EXIT_OK = 0, VMR_EXIT_FAIL = 1, VMR_EXIT_USAGE = 2, VMR_EXIT_INTERRUPTED = 130 };

int vmr_cli_run(int argc, char **argv);
int vmr_cli_prepare(int argc, char **argv);
int vmr_cli_demo(int argc, char **argv);
int vmr_cli_flowcurve(int argc, char **argv);
int vmr_cli_sweep(int argc, char **argv);
int vmr_cli_relax(int argc, char **argv);
int vmr_cli_config_cmd(int argc, char **argv);

/* The program's one message format, on stderr: "vmrheo CMD: error: ...",
 * "vmrheo CMD: warning: ..." and "vmrheo CMD: ..." (a note), CMD being the
 * command set by main (vmr_cli_set_command). */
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
/* mkdir -p; returns 0 or -1 with errno set. */
int vmr_cli_mkdirs(const char *path);
/* Wall clock in seconds. */
double vmr_cli_now(void);
#endif
