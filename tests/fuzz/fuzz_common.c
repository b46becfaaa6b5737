/* Helpers shared by the fuzz targets: a per-process scratch file for the
 * readers that take a path, and the property-failure report. */
#define _POSIX_C_SOURCE 200809L
#include "fuzz.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static char scratch_path[4096];
static int scratch_fd = -1;

static void scratch_remove(void)
{
    if (scratch_fd >= 0) {
        close(scratch_fd);
        unlink(scratch_path);
        scratch_fd = -1;
    }
}

const char *fuzz_scratch_file(const uint8_t *data, size_t size)
{
    if (scratch_fd < 0) {
        const char *dir = getenv("TMPDIR");
        if (!dir || !*dir)
            dir = "/tmp";
        snprintf(scratch_path, sizeof scratch_path, "%s/vmr_fuzz.XXXXXX", dir);
        scratch_fd = mkstemp(scratch_path);
        if (scratch_fd < 0)
            return NULL;
        atexit(scratch_remove);
    }
    if (ftruncate(scratch_fd, 0) != 0)
        return NULL;
    size_t done = 0;
    while (done < size) {
        ssize_t w = pwrite(scratch_fd, data + done, size - done, (off_t)done);
        if (w <= 0)
            return NULL;
        done += (size_t)w;
    }
    return scratch_path;
}

_Noreturn void fuzz_fail(const char *what)
{
    fprintf(stderr, "fuzz property violated: %s\n", what);
    fflush(stderr);
    abort();
}
