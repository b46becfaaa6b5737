/* The program's one message format (cli.h): "vmrheo CMD: error: ...",
 * "vmrheo CMD: warning: ...", "vmrheo CMD: ...", on stderr; the command
 * running and its first error (run.json's "reason"). The only file of cli/
 * that writes "vmrheo ..." to stderr itself (tests/cli_dialect.sh). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "vmrheo/status.h"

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
