/* Internal helpers shared by the protocol sources (prepare.c, segment.c,
 * point.c, flowcurve.c, sweep_point.c): the wall clock, copies of
 * error details, JSON documents. Not installed. */
#ifndef VMRHEO_PROTOCOL_H
#define VMRHEO_PROTOCOL_H
#include <cjson/cJSON.h>
#include "internal.h"
#include "vmrheo/io.h" /* vmr_path_join, vmr_path_exists, vmr_mkdirs */

/* Monotonic wall clock in seconds. */
VMR_INTERNAL double vmr_wall_now(void);
/* vmr_fail(status, "PREFIX: <the current detail>"), the detail copied first
 * (vmr_fail must not format its own buffer into itself); prefix alone when
 * there is no detail. */
VMR_INTERNAL int vmr_fail_prefix(int status, const char *prefix);
/* Write a JSON document atomically as cJSON_Print formats it, every number
 * exact (vmr_json_print_exact), with a final newline (0 or a vmr_status). */
VMR_INTERNAL int vmr_json_write(const char *path, const cJSON *root);
/* Read a JSON document (the bounded reader of vmrheo/io.h): 0 and *out (free
 * with cJSON_Delete), or a status (VMR_ERR_FORMAT: not JSON). */
VMR_INTERNAL int vmr_json_read(const char *path, cJSON **out);
/* The simulation of sweep point pt (src/sweep_point.c): from pdir's
 * checkpoint (*resume = 1, *s NULL) or the tissue shared per (p0, seed) in
 * dir/prepared/ with the point's p0, T and seed, its clock at 0 and the
 * noise stream VMR_STREAM_POINT_BASE + pt->index. Every sweep point runner
 * (steady, oscillation, the rheometer's) starts from it. */
struct vmr_sweep_point;
struct vmr_sweep_opts;
struct vmr_sim;
VMR_INTERNAL int vmr_sweep_point_sim(const char *pdir, const char *dir, const struct vmr_sweep_point *pt,
                                     const struct vmr_sweep_opts *o, struct vmr_sim **s, int *resume);
#endif
