/* Silencing GSL's error handler in the regions where the library checks
 * GSL's return codes itself (not installed).
 *
 * GSL reports an error by calling one process-wide handler, by default one
 * that prints and aborts. The fits and the model's root finders run GSL
 * routines whose failures (a singular matrix, a bracket without a sign
 * change) they handle, so those regions must not abort. Swapping the
 * process-wide handler in and out, as the library once did, races between
 * threads: one thread's end of a quiet region switches the handler back on
 * under another thread still inside one, and a GSL error there aborts the
 * process. Instead, the library installs one handler, once, that asks a
 * per-thread depth: inside a quiet region of the calling thread it returns
 * (the caller sees GSL's error code), outside it forwards to the handler that
 * was installed before (GSL's default print-and-abort when there was none).
 *
 * A program that installs its own GSL handler after the library's first
 * quiet region replaces the library's; it should install it before. */
#ifndef VMRHEO_GSL_QUIET_H
#define VMRHEO_GSL_QUIET_H

#include "internal.h"

/* Enter a quiet region of the calling thread (nestable). */
VMR_INTERNAL void vmr_gsl_quiet_begin(void);

/* Leave the innermost quiet region of the calling thread. */
VMR_INTERNAL void vmr_gsl_quiet_end(void);

/* 1 when the calling thread is inside a quiet region. */
VMR_INTERNAL int vmr_gsl_quiet_active(void);

#endif
