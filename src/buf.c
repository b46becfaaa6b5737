/* Growable byte buffer (src/buf.h). */
#include "buf.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmrheo/status.h"

int vmr_buf_reserve(vmr_buf *b, size_t extra)
{
    if (b->failed)
        return VMR_ERR_NOMEM;
    if (extra <= b->cap - b->len)
        return VMR_OK;
    if (extra > SIZE_MAX - b->len) {
        b->failed = 1;
        return vmr_fail(VMR_ERR_NOMEM, "buffer: %zu + %zu bytes overflow the size type", b->len, extra);
    }
    /* the first reservation is exact (a file read to its known size), later
     * ones double, so n appends cost O(n) copies */
    size_t need = b->len + extra, cap = b->cap ? b->cap : (need < 256 ? 256 : need);
    while (cap < need)
        cap = cap > SIZE_MAX / 2 ? need : cap * 2;
    unsigned char *d = realloc(b->data, cap);
    if (!d) {
        b->failed = 1;
        return vmr_fail(VMR_ERR_NOMEM, "buffer of %zu bytes", cap);
    }
    b->data = d;
    b->cap = cap;
    return VMR_OK;
}

int vmr_buf_append(vmr_buf *b, const void *p, size_t n)
{
    if (vmr_buf_reserve(b, n))
        return VMR_ERR_NOMEM;
    if (n)
        memcpy(b->data + b->len, p, n);
    b->len += n;
    return VMR_OK;
}

int vmr_buf_printf(vmr_buf *b, const char *fmt, ...)
{
    if (b->failed)
        return VMR_ERR_NOMEM;
    for (;;) {
        size_t room = b->cap - b->len;
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->data ? (char *)b->data + b->len : NULL, b->data ? room : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->failed = 1;
            return vmr_fail(VMR_ERR_NOMEM, "buffer: formatting failed");
        }
        if (b->data && (size_t)k < room) {
            b->len += (size_t)k;
            return VMR_OK;
        }
        if (vmr_buf_reserve(b, (size_t)k + 1))
            return VMR_ERR_NOMEM;
    }
}

void vmr_buf_free(vmr_buf *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}
