/* Internal declarations shared by the library's source files (not installed). */
#ifndef VMRHEO_INTERNAL_H
#define VMRHEO_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define VMR_INTERNAL __attribute__((visibility("hidden")))
#define VMR_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define VMR_INTERNAL
#define VMR_PRINTF(a, b)
/* params.c: the likely cause of a blow-up under parameters p, naming the
 * keys, for messages (also used by the CLI's time-series checks). */
struct vmr_params;
VMR_INTERNAL void vmr_params_blowup_cause(const struct vmr_params *p, char *buf, size_t n);

#endif

/* Record a detail message for vmr_error_detail() and return status. */
VMR_INTERNAL int vmr_fail(int status, const char *fmt, ...) VMR_PRINTF(2, 3);
VMR_INTERNAL void vmr_clear_error(void);
/* Send a message to the installed log handler, if any. */
VMR_INTERNAL void vmr_log(int level, const char *fmt, ...) VMR_PRINTF(2, 3);

/* Atomic file output: write to path.tmp.PID, fsync, rename to path, fsync dir. */
VMR_INTERNAL int vmr_write_file_atomic(const char *path, const void *data, size_t len);
/* Read a whole file into a malloc'd buffer. */
VMR_INTERNAL int vmr_read_file(const char *path, unsigned char **data, size_t *len);

/* params.c: the likely cause of a blow-up under parameters p, naming the
 * keys, for messages (also used by the CLI's time-series checks). */
struct vmr_params;
VMR_INTERNAL void vmr_params_blowup_cause(const struct vmr_params *p, char *buf, size_t n);

#endif
