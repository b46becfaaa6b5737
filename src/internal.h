/* Internal declarations shared by the library's source files (not installed). */
#ifndef VMRHEO_INTERNAL_H
#define VMRHEO_INTERNAL_H

#if defined(__GNUC__)
#define VMR_INTERNAL __attribute__((visibility("hidden")))
#define VMR_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define VMR_INTERNAL
#define VMR_PRINTF(a, b)
#endif

/* Record a detail message for vmr_error_detail() and return status. */
VMR_INTERNAL int vmr_fail(int status, const char *fmt, ...) VMR_PRINTF(2, 3);
VMR_INTERNAL void vmr_clear_error(void);
/* Send a message to the installed log handler, if any. */
VMR_INTERNAL void vmr_log(int level, const char *fmt, ...) VMR_PRINTF(2, 3);

/* File helpers (vmr_write_file_atomic, vmr_read_file_max, ...): public, vmrheo/io.h. */
#include "vmrheo/io.h"

#endif
