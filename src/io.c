/* Whole-file input and atomic output. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "internal.h"
#include "vmrheo/status.h"

/* Write to "path.tmp.PID", fsync it, rename over path, fsync the directory:
 * a crash leaves either the old file or the new one, never a mix. */
int vmr_write_file_atomic(const char *path, const void *data, size_t len)
{
    size_t pl = strlen(path);
    char *tmp = malloc(pl + 32);
    if (!tmp)
        return vmr_fail(VMR_ERR_NOMEM, "%s", path);
    snprintf(tmp, pl + 32, "%s.tmp.%ld", path, (long)getpid());
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) {
        int err = errno;
        free(tmp);
        return vmr_fail(VMR_ERR_IO, "cannot create %s: %s", path, strerror(err));
    }
    const unsigned char *p = data;
    size_t left = len;
    while (left > 0) {
        ssize_t w = write(fd, p, left);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            int err = errno;
            close(fd);
            unlink(tmp);
            free(tmp);
            return vmr_fail(VMR_ERR_IO, "cannot write %s: %s", path, strerror(err));
        }
        p += w;
        left -= (size_t)w;
    }
    int err = fsync(fd) != 0 ? errno : 0;
    /* close even when fsync failed: the descriptor must not leak */
    if (close(fd) != 0 && !err)
        err = errno;
    if (err) {
        unlink(tmp);
        free(tmp);
        return vmr_fail(VMR_ERR_IO, "cannot sync %s: %s", path, strerror(err));
    }
    if (rename(tmp, path) != 0) {
        err = errno;
        unlink(tmp);
        free(tmp);
        return vmr_fail(VMR_ERR_IO, "cannot rename onto %s: %s", path, strerror(err));
    }
    free(tmp);
    char *dcopy = strdup(path);
    if (dcopy) {
        int dfd = open(dirname(dcopy), O_RDONLY);
        if (dfd >= 0) {
            fsync(dfd);
            close(dfd);
        }
        free(dcopy);
    }
    return VMR_OK;
}

int vmr_read_file(const char *path, unsigned char **data, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return vmr_fail(VMR_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return vmr_fail(VMR_ERR_NOMEM, "%s", path);
    }
    for (;;) {
        if (n == cap) {
            unsigned char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                fclose(f);
                return vmr_fail(VMR_ERR_NOMEM, "%s", path);
            }
            buf = nb;
            cap *= 2;
        }
        size_t r = fread(buf + n, 1, cap - n, f);
        n += r;
        if (r == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return vmr_fail(VMR_ERR_IO, "error reading %s", path);
    }
    *data = buf;
    *len = n;
    return VMR_OK;
}
