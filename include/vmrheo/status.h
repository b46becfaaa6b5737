/* vmrheo: status codes, error details and the log callback. */
#ifndef VMRHEO_STATUS_H
#define VMRHEO_STATUS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define VMR_API __attribute__((visibility("default")))
#else
#define VMR_API
#endif

/* Every library call that can fail returns one of these; 0 means success. */
typedef enum vmr_status {
    VMR_OK = 0,
    VMR_ERR_NOMEM = 1,      /* allocation failed */
    VMR_ERR_INVALID = 2,    /* a parameter or argument is out of range */
    VMR_ERR_IO = 3,         /* a file could not be opened, written or synced */
    VMR_ERR_FORMAT = 4,     /* a file is not a vmrheo file (bad magic, bad record) */
    VMR_ERR_VERSION = 5,    /* a file has an unsupported format version */
    VMR_ERR_CHECKSUM = 6,   /* a file's checksum does not match its contents */
    VMR_ERR_TRUNCATED = 7,  /* a file ends before its declared size */
    VMR_ERR_NUMERIC = 8,    /* non-finite numbers or a broken geometry during a run */
    VMR_ERR_TOPOLOGY = 9,   /* the cell network violates an invariant */
    VMR_ERR_GEOMETRY = 10,  /* the initial tessellation could not be built */
    VMR_ERR_NOCONV = 11,    /* an iterative method did not converge */
    VMR_ERR_INTERRUPTED = 12, /* a run was stopped by a callback or a signal */
    VMR_ERR_NOTFOUND = 13,  /* a named item (integrator, form, column) is unknown */
    VMR_ERR_BLOWUP = 14,    /* the dynamics blew up: a non-finite or out-of-bounds move, rate or state
                             * (the detail names the step, the quantity and the likely cause) */
    VMR_ERR_UNSUPPORTED = 15 /* this build left the needed backend out (PLplot, cairo or HDF5:
                              * the CMake options VMR_WITH_*; the detail names it) */
} vmr_status;

/* Short, static description of a status code. */
VMR_API const char *vmr_strerror(int status);

/* Detail of the most recent failure in this thread (names the key, file or
 * value concerned); empty when there is none. */
VMR_API const char *vmr_error_detail(void);

/* Log levels passed to the log handler. */
enum { VMR_LOG_ERROR = 0, VMR_LOG_WARN = 1, VMR_LOG_INFO = 2, VMR_LOG_DEBUG = 3 };

typedef void (*vmr_log_fn)(int level, const char *message, void *user);

/* Install a process-wide log handler (NULL silences the library, the default). */
VMR_API void vmr_set_log_handler(vmr_log_fn fn, void *user);

/* Library version as "MAJOR.MINOR.PATCH". */
VMR_API const char *vmr_version(void);

/* SIMD level the hot kernels run at on this CPU: "avx512f", "avx2" or
 * "generic". The environment variable VMR_SIMD=generic|avx2 lowers it;
 * every level gives bitwise the same results. */
VMR_API const char *vmr_simd(void);

#ifdef __cplusplus
}
#endif
#endif
