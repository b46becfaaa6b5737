/* Status strings, per-thread error detail and the log callback. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "vmrheo/status.h"
#include "internal.h"

static const char *const vmr_status_names[] = {
    "success",
    "out of memory",
    "invalid argument",
    "input/output error",
    "not a valid vmrheo file",
    "unsupported file format version",
    "checksum mismatch",
    "file truncated",
    "numerical failure",
    "topology invariant violated",
    "tessellation failed",
    "no convergence",
    "interrupted",
    "not found",
    "numerical blow-up",
    "not supported by this build",
};

const char *vmr_strerror(int status)
{
    int n = (int)(sizeof vmr_status_names / sizeof vmr_status_names[0]);
    if (status < 0 || status >= n)
        return "unknown status";
    return vmr_status_names[status];
}

static _Thread_local char vmr_detail[1024];

const char *vmr_error_detail(void) { return vmr_detail; }

int vmr_fail(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(vmr_detail, sizeof vmr_detail, fmt, ap);
    va_end(ap);
    return status;
}

void vmr_clear_error(void) { vmr_detail[0] = '\0'; }

static vmr_log_fn vmr_log_handler;
static void *vmr_log_user;

void vmr_set_log_handler(vmr_log_fn fn, void *user)
{
    vmr_log_handler = fn;
    vmr_log_user = user;
}

void vmr_log(int level, const char *fmt, ...)
{
    if (!vmr_log_handler)
        return;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    vmr_log_handler(level, buf, vmr_log_user);
}

#ifndef VMR_VERSION_STRING
#define VMR_VERSION_STRING "0.0.0"
#endif
const char *vmr_version(void) { return VMR_VERSION_STRING; }
