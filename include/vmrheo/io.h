/* File input and output as vmrheo does it: atomic writes and bounded reads
 * of regular files. Public so that programs built on the library (the CLI
 * among them) write and read the way the library does. */
#ifndef VMRHEO_IO_H
#define VMRHEO_IO_H
#include <stddef.h>
#include <sys/types.h>
#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest tables (CSV) and JSON files read: 1 GiB. */
#define VMR_READ_MAX_DEFAULT ((size_t)1 << 30)
/* Largest configuration (INI) file: 1 MiB (a complete one is about 4 kB). */
#define VMR_READ_MAX_CONFIG ((size_t)1 << 20)
/* Largest state file: 256 bytes per cell (232 are used: 2 vertices, 3 edges
 * and a cell of 24 half-edge codes per cell) at the 5e7 cells
 * vmr_params_check accepts, plus 64 MiB for the records of parameters and
 * the metadata of a checkpoint. */
#define VMR_READ_MAX_STATE ((size_t)256 * 50000000 + ((size_t)64 << 20))

/* Atomic file output: write to path.tmp.PID, fsync, rename to path, fsync
 * the directory. 0 or a vmr_status (detail in vmr_error_detail()). */
VMR_API int vmr_write_file_atomic(const char *path, const void *data, size_t len);
/* Read a whole regular file into a malloc'd buffer of at most max bytes.
 * Directories, FIFOs, devices and sockets are refused (naming the path and
 * what it is) without blocking, as is a file larger than max. The limits of
 * each format are listed in docs/formats.md ("Size limits"). */
VMR_API int vmr_read_file_max(const char *path, size_t max, unsigned char **data, size_t *len);
/* vmr_read_file_max with VMR_READ_MAX_DEFAULT: tables and JSON files. */
VMR_API int vmr_read_file(const char *path, unsigned char **data, size_t *len);
/* "a directory", "a FIFO", ... for a message about a non-regular file. */
VMR_API const char *vmr_file_kind(mode_t mode);

/* Paths and directories, for the protocols' output directories and for
 * programs that lay out their own. malloc'd "dir/name" (NULL when out of
 * memory). */
VMR_API char *vmr_path_join(const char *dir, const char *name);
/* 1 when path exists (any kind of file), else 0. */
VMR_API int vmr_path_exists(const char *path);
/* mkdir -p with mode 0755: 0, or -1 with errno set (ENOTDIR when path ends
 * in something that is not a directory). */
VMR_API int vmr_mkdirs(const char *path);
/* Write text and a final newline atomically (vmr_write_file_atomic): the form
 * of every JSON document vmrheo writes (0 or a vmr_status). */
VMR_API int vmr_write_text_line_atomic(const char *path, const char *text);
/* A cJSON document as text (formatted: cJSON_Print, else
 * cJSON_PrintUnformatted) in which every finite number reads back as the
 * same double: cJSON prints 15 significant digits whenever they come back
 * within a relative DBL_EPSILON, which is one ulp off for about one double
 * in ten; such numbers are printed with 17. NULL when out of memory; free
 * the text with free(). The document itself is not changed. */
struct cJSON;
VMR_API char *vmr_json_print_exact(const struct cJSON *root, int formatted);

#ifdef __cplusplus
}
#endif
#endif
