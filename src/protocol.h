/* Internal helpers shared by the protocol sources (prepare.c, segment.c,
 * point.c, flowcurve.c, sweep_point.c): paths, the wall clock, copies of
 * error details, JSON documents. Not installed. */
#ifndef VMRHEO_PROTOCOL_H
#define VMRHEO_PROTOCOL_H
#include <cjson/cJSON.h>
#include "internal.h"

/* malloc'd "dir/name" (NULL when out of memory). */
VMR_INTERNAL char *vmr_path_join(const char *dir, const char *name);
/* 1 when path exists (any kind of file). */
VMR_INTERNAL int vmr_path_exists(const char *path);
/* mkdir -p; 0 or -1 with errno set. */
VMR_INTERNAL int vmr_mkdirs(const char *path);
/* Monotonic wall clock in seconds. */
VMR_INTERNAL double vmr_wall_now(void);
/* vmr_fail(status, "PREFIX: <the current detail>"), the detail copied first
 * (vmr_fail must not format its own buffer into itself); prefix alone when
 * there is no detail. */
VMR_INTERNAL int vmr_fail_prefix(int status, const char *prefix);
/* Write a JSON document atomically as cJSON_Print formats it, with a final
 * newline (0 or a vmr_status). */
VMR_INTERNAL int vmr_json_write(const char *path, const cJSON *root);
#endif
