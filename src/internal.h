/* Internal declarations shared by the library's source files (not installed). */
#ifndef VMRHEO_INTERNAL_H
#define VMRHEO_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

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

/* Atomic file output: write to path.tmp.PID, fsync, rename to path, fsync dir. */
VMR_INTERNAL int vmr_write_file_atomic(const char *path, const void *data, size_t len);
/* Read a whole regular file into a malloc'd buffer of at most max bytes.
 * Directories, FIFOs, devices and sockets are refused (naming the path and
 * what it is) without blocking, as is a file larger than max. The limits of
 * each format are listed in docs/formats.md ("Size limits"). */
VMR_INTERNAL int vmr_read_file_max(const char *path, size_t max, unsigned char **data, size_t *len);
/* vmr_read_file_max with VMR_READ_MAX_DEFAULT: tables and JSON files. */
VMR_INTERNAL int vmr_read_file(const char *path, unsigned char **data, size_t *len);
/* "a directory", "a FIFO", ... for a message about a non-regular file. */
VMR_INTERNAL const char *vmr_file_kind(mode_t mode);
/* Largest tables (CSV) and JSON files read: 1 GiB. */
#define VMR_READ_MAX_DEFAULT ((size_t)1 << 30)
/* Largest configuration (INI) file: 1 MiB (a complete one is about 4 kB). */
#define VMR_READ_MAX_CONFIG ((size_t)1 << 20)
/* Largest state file: 256 bytes per cell (232 are used: 2 vertices, 3 edges
 * and a cell of 24 half-edge codes per cell) at the 5e7 cells
 * vmr_params_check accepts, plus 64 MiB for the records of parameters and
 * the metadata of a checkpoint. */
#define VMR_READ_MAX_STATE ((size_t)256 * 50000000 + ((size_t)64 << 20))

/* params.c: the likely cause of a blow-up under parameters p, naming the
 * keys, for messages (also used by the CLI's time-series checks). */
struct vmr_params;
VMR_INTERNAL void vmr_params_blowup_cause(const struct vmr_params *p, char *buf, size_t n);

#endif
