/* Whole-file input and atomic output. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "buf.h"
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

const char *vmr_file_kind(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a regular file";
}

/* The one reader of input files. O_NONBLOCK: opening a FIFO must not wait
 * for a writer (it would block forever); fstat on the descriptor (not stat
 * on the name, which could change in between) then refuses everything but a
 * regular file: a directory reads as empty (a configuration of defaults), a
 * FIFO blocks, /dev/zero never ends. The size is checked against max before
 * anything is allocated, and the read stops at max + 1 bytes in case the
 * file grows while it is read. */
int vmr_read_file_max(const char *path, size_t max, unsigned char **data, size_t *len)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return vmr_fail(VMR_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int err = errno;
        close(fd);
        return vmr_fail(VMR_ERR_IO, "cannot stat %s: %s", path, strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return vmr_fail(VMR_ERR_IO, "%s is %s, not a regular file", path, vmr_file_kind(st.st_mode));
    }
    if (st.st_size < 0 || (uint64_t)st.st_size > (uint64_t)max) {
        close(fd);
        return vmr_fail(VMR_ERR_FORMAT, "%s: %lld bytes, more than the %zu bytes such a file can have", path,
                        (long long)st.st_size, max);
    }
    /* one byte beyond the size, so that a file that grew is seen at once */
    vmr_buf b = {0};
    if (vmr_buf_reserve(&b, (size_t)st.st_size + 1)) {
        close(fd);
        return vmr_fail(VMR_ERR_NOMEM, "%s", path);
    }
    for (;;) {
        if (b.len == b.cap) {
            if (b.len > max) {
                vmr_buf_free(&b);
                close(fd);
                return vmr_fail(VMR_ERR_FORMAT, "%s: grew beyond the %zu bytes such a file can have", path, max);
            }
            if (vmr_buf_reserve(&b, 1)) {
                vmr_buf_free(&b);
                close(fd);
                return vmr_fail(VMR_ERR_NOMEM, "%s", path);
            }
        }
        ssize_t r = read(fd, b.data + b.len, b.cap - b.len);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            int err = errno;
            vmr_buf_free(&b);
            close(fd);
            return vmr_fail(VMR_ERR_IO, "error reading %s: %s", path, strerror(err));
        }
        if (r == 0)
            break;
        b.len += (size_t)r;
    }
    close(fd);
    if (b.len > max) {
        vmr_buf_free(&b);
        return vmr_fail(VMR_ERR_FORMAT, "%s: grew beyond the %zu bytes such a file can have", path, max);
    }
    *data = b.data;
    *len = b.len;
    return VMR_OK;
}

int vmr_read_file(const char *path, unsigned char **data, size_t *len)
{
    return vmr_read_file_max(path, VMR_READ_MAX_DEFAULT, data, len);
}
