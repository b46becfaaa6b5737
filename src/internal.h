/* Internal declarations shared by the library's source files (not installed). */
#ifndef VMRHEO_INTERNAL_H
#define VMRHEO_INTERNAL_H

#if defined(__GNUC__)
#define VMR_INTERNAL __attribute__((visibility("hidden")))
#define VMR_PRINTF(a, b) __attribute__((format(printf, a, b)))
/* Exported from libvmrheo for libvmrheo_output only (its error details and
 * buffers); declared in no installed header, no ABI promise. */
#define VMR_PRIVATE_API __attribute__((visibility("default")))
#else
#define VMR_PRIVATE_API
#define VMR_INTERNAL
#define VMR_PRINTF(a, b)
#endif

/* Record a detail message for vmr_error_detail() and return status. */
VMR_PRIVATE_API int vmr_fail(int status, const char *fmt, ...) VMR_PRINTF(2, 3);
VMR_PRIVATE_API void vmr_clear_error(void);
/* Send a message to the installed log handler, if any. */
VMR_PRIVATE_API void vmr_log(int level, const char *fmt, ...) VMR_PRINTF(2, 3);

/* max |F| of the passive forces alone (no active term), for the protocols'
 * reports of a minimised state (src/sim.c). */
struct vmr_sim;
VMR_INTERNAL double vmr_sim_passive_max_force(struct vmr_sim *s);

/* File helpers (vmr_write_file_atomic, vmr_read_file_max, ...): public, vmrheo/io.h. */
#include "vmrheo/io.h"

#endif
