/* A growable byte buffer for the writers that build a file in memory before
 * writing it atomically (VTP, CSV, the state file, PNG/SVG data).
 *
 * Errors are sticky: after a failed reserve, append or printf the buffer
 * keeps what it had, sets failed and ignores further calls, so a writer
 * formats everything and checks once at the end. Sizes are checked for
 * overflow before they are added or doubled. Not installed: shared by
 * libvmrheo and libvmrheo_output (docs/architecture.md, "Layers and libraries"). */
#ifndef VMRHEO_BUF_H
#define VMRHEO_BUF_H

#include <stddef.h>
#include "internal.h"

typedef struct vmr_buf {
    unsigned char *data; /* len bytes, then a NUL when the last call was vmr_buf_printf */
    size_t len, cap;
    int failed;          /* a reserve failed: out of memory or a size overflow */
} vmr_buf;

/* Make room for extra more bytes (the first reservation is exact, at least
 * 256 bytes; later ones double the capacity); 0 or VMR_ERR_NOMEM (also for
 * sizes beyond SIZE_MAX). */
VMR_PRIVATE_API int vmr_buf_reserve(vmr_buf *b, size_t extra);
/* Append n bytes; 0 or VMR_ERR_NOMEM. */
VMR_PRIVATE_API int vmr_buf_append(vmr_buf *b, const void *p, size_t n);
/* Append formatted text (NUL kept after len, not counted); 0 or VMR_ERR_NOMEM. */
VMR_PRIVATE_API int vmr_buf_printf(vmr_buf *b, const char *fmt, ...) VMR_PRINTF(2, 3);
/* Free the data and zero b. */
VMR_PRIVATE_API void vmr_buf_free(vmr_buf *b);

#endif
