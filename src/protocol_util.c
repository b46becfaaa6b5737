/* Paths and directories (vmrheo/io.h), the clock, error details and JSON
 * output of the protocol layer. */
#define _POSIX_C_SOURCE 200809L
#include "protocol.h"
#include <errno.h>
#include <locale.h>
#include <math.h>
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

/* Turn the number c, if its 15 digits do not read back exactly, into raw
 * text of its 17 digits, and -0.0 into "-0.0"; -1 when out of memory. The decimal point is
 * written as '.' whatever the locale, as cJSON itself does. */
static int exact_number(cJSON *c)
{
    if (!cJSON_IsNumber(c))
        return 0;
    double d = c->valuedouble;
    char buf[40];
    if (d == 0.0 && signbit(d)) {
        /* -0.0 equals its int 0, which a cJSON may print without the sign */
        snprintf(buf, sizeof buf, "-0.0");
    } else {
        if (!isfinite(d) || d == (double)c->valueint) /* cJSON prints null or an exact int */
            return 0;
        snprintf(buf, sizeof buf, "%1.15g", d);
        if (strtod(buf, NULL) == d)
            return 0;
        snprintf(buf, sizeof buf, "%1.17g", d);
        char dp = localeconv()->decimal_point[0];
        for (char *q = buf; *q; q++)
            if (*q == dp)
                *q = '.';
    }
    /* the node becomes raw text in place, keeping its key (cJSON_Delete
     * frees valuestring through cJSON's allocator) */
    char *v = cJSON_malloc(strlen(buf) + 1);
    if (!v)
        return -1;
    memcpy(v, buf, strlen(buf) + 1);
    c->type = cJSON_Raw | (c->type & cJSON_StringIsConst);
    c->valuestring = v;
    return 0;
}

/* exact_number on every number below parent; -1 when out of memory. */
static int exact_numbers(cJSON *parent)
{
    for (cJSON *c = parent->child; c; c = c->next) {
        if (c->child && exact_numbers(c) != 0)
            return -1;
        if (exact_number(c) != 0)
            return -1;
    }
    return 0;
}

VMR_API char *vmr_json_print_exact(const struct cJSON *root, int formatted)
{
    if (!root)
        return NULL;
    cJSON *copy = cJSON_Duplicate(root, 1);
    if (!copy)
        return NULL;
    char *txt = NULL;
    /* the root too: a number alone is a JSON document */
    if (exact_number(copy) == 0 && exact_numbers(copy) == 0) {
        char *t = formatted ? cJSON_Print(copy) : cJSON_PrintUnformatted(copy);
        /* the caller frees with free(): cJSON's default hooks are malloc/free,
         * but copy to be independent of them */
        if (t) {
            txt = strdup(t);
            cJSON_free(t);
        }
    }
    cJSON_Delete(copy);
    return txt;
}

int vmr_json_write(const char *path, const cJSON *root)
{
    char *txt = vmr_json_print_exact(root, 1);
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
