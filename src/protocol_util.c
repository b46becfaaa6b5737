/* Paths and directories (vmrheo/io.h), the clock, error details and JSON
 * output of the protocol layer. */
#define _POSIX_C_SOURCE 200809L
#include "protocol.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "vmrheo/status.h"

VMR_API char *vmr_path_join(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s/%s", dir, name);
    return p;
}

VMR_API int vmr_path_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

VMR_API int vmr_mkdirs(const char *path)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        char c = buf[i];
        buf[i] = '\0';
        if (mkdir(buf, 0755) != 0 && errno != EEXIST)
            return -1;
        buf[i] = c;
    }
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

double vmr_wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int vmr_fail_prefix(int status, const char *prefix)
{
    char d[1024];
    snprintf(d, sizeof d, "%s", vmr_error_detail());
    if (d[0])
        return vmr_fail(status, "%s: %s", prefix, d);
    return vmr_fail(status, "%s: %s", prefix, vmr_strerror(status));
}

VMR_API int vmr_write_text_line_atomic(const char *path, const char *text)
{
    size_t n = strlen(text);
    char *buf = malloc(n + 2);
    if (!buf)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory", path);
    memcpy(buf, text, n);
    buf[n] = '\n';
    int st = vmr_write_file_atomic(path, buf, n + 1);
    free(buf);
    return st;
}

int vmr_json_write(const char *path, const cJSON *root)
{
    char *txt = cJSON_Print(root);
    if (!txt)
        return vmr_fail(VMR_ERR_NOMEM, "%s: out of memory formatting JSON", path);
    int st = vmr_write_text_line_atomic(path, txt);
    free(txt);
    return st;
}

int vmr_json_read(const char *path, cJSON **out)
{
    *out = NULL;
    unsigned char *buf;
    size_t len;
    int st = vmr_read_file(path, &buf, &len);
    if (st)
        return st;
    *out = cJSON_ParseWithLength((const char *)buf, len);
    free(buf);
    return *out ? VMR_OK : vmr_fail(VMR_ERR_FORMAT, "%s: not JSON", path);
}
