/* The library's one GSL error handler: quiet inside the calling thread's
 * quiet regions, the previous handler outside them (src/gsl_quiet.h). */
#define _POSIX_C_SOURCE 200809L
#include "gsl_quiet.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>

static pthread_once_t quiet_once = PTHREAD_ONCE_INIT;
/* The handler installed before the library's (NULL: GSL's default). Written
 * once under pthread_once, read-only afterwards. */
static gsl_error_handler_t *previous_handler;
/* Depth of the calling thread's nested quiet regions. */
static _Thread_local int quiet_depth;

static void quiet_handler(const char *reason, const char *file, int line, int gsl_errno)
{
    if (quiet_depth > 0)
        return; /* the caller checks GSL's return code */
    if (previous_handler) {
        previous_handler(reason, file, line, gsl_errno);
        return;
    }
    /* What GSL's default handler does: its message on its stream, then abort. */
    gsl_stream_printf("ERROR", file, line, reason);
    abort();
}

static void install_handler(void)
{
    previous_handler = gsl_set_error_handler(quiet_handler);
}

void vmr_gsl_quiet_begin(void)
{
    pthread_once(&quiet_once, install_handler);
    quiet_depth++;
}

void vmr_gsl_quiet_end(void)
{
    if (quiet_depth > 0)
        quiet_depth--;
}

int vmr_gsl_quiet_active(void)
{
    return quiet_depth > 0;
}
