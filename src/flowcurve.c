/* Flow curves: the values and their ramps, the start rule, one directory per
 * point, and continuing an interrupted curve. */
#include "vmrheo/flowcurve.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "protocol.h"

void vmr_flowcurve_opts_default(vmr_flowcurve_opts *o)
{
    memset(o, 0, sizeof *o);
    o->min = 1e-4;
    o->max = 1e-1;
    o->points = 7;
    o->ramp = VMR_FLOWCURVE_UP;
    o->start = VMR_FLOWCURVE_FROM_PREVIOUS;
    o->only = -1;
    vmr_point_opts_default(&o->point);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int vmr_flowcurve_values(const vmr_flowcurve_opts *o, double *vals, enum vmr_point_direction *dirs, int max)
{
    int n = o->values && o->n_values > 0 ? o->n_values : o->points;
    if (n <= 0 || max <= 0)
        return 0;
    double *base = malloc((size_t)n * sizeof *base);
    if (!base)
        return 0;
    if (o->values && o->n_values > 0) {
        memcpy(base, o->values, (size_t)n * sizeof *base);
        /* sorted increasing, so that "up" means increasing */
        qsort(base, (size_t)n, sizeof *base, cmp_double);
    } else {
        for (int i = 0; i < n; i++)
            base[i] = n == 1 ? o->min : o->min * pow(o->max / o->min, (double)i / (n - 1));
    }
    int k = 0;
    if (o->ramp == VMR_FLOWCURVE_UP || o->ramp == VMR_FLOWCURVE_UPDOWN)
        for (int i = 0; i < n && k < max; i++) {
            if (dirs)
                dirs[k] = VMR_POINT_UP;
            vals[k++] = base[i];
        }
    if (o->ramp == VMR_FLOWCURVE_DOWN)
        for (int i = n - 1; i >= 0 && k < max; i--) {
            if (dirs)
                dirs[k] = VMR_POINT_DOWN;
            vals[k++] = base[i];
        }
    if (o->ramp == VMR_FLOWCURVE_UPDOWN)
        for (int i = n - 2; i >= 0 && k < max; i--) {
            if (dirs)
                dirs[k] = VMR_POINT_DOWN;
            vals[k++] = base[i];
        }
    free(base);
    return k;
}

int vmr_flowcurve_run(const vmr_sim *start, const char *dir, const vmr_flowcurve_opts *o, vmr_point_result *res,
                      int *state, int n)
{
    if (!start || !dir || !o || !res || !state || n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_flowcurve_run: NULL argument");
    double *vals = malloc((size_t)(n > 0 ? n : 1) * sizeof *vals);
    enum vmr_point_direction *dirs = malloc((size_t)(n > 0 ? n : 1) * sizeof *dirs);
    if (!vals || !dirs) {
        free(vals);
        free(dirs);
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    }
    if (vmr_flowcurve_values(o, vals, dirs, n) != n) {
        free(vals);
        free(dirs);
        return vmr_fail(VMR_ERR_INVALID, "vmr_flowcurve_run: %d points given, the options make another number", n);
    }
    if (o->only >= 0 && (o->start != VMR_FLOWCURVE_FROM_PREPARED || o->only >= n)) {
        free(vals);
        free(dirs);
        return vmr_fail(VMR_ERR_INVALID, "vmr_flowcurve_run: only = %d needs points that start from the prepared "
                        "state and an index below %d", o->only, n);
    }
    for (int i = 0; i < n; i++)
        state[i] = VMR_POINT_PENDING;
    vmr_sim *cur = NULL;
    int rc = VMR_OK;
    for (int i = 0; i < n && rc == VMR_OK; i++) {
        char sub[32];
        snprintf(sub, sizeof sub, "points/p%03d", i);
        char *pdir = vmr_path_join(dir, sub);
        char *pres = pdir ? vmr_path_join(pdir, "result.json") : NULL;
        char *pfin = pdir ? vmr_path_join(pdir, "final.state") : NULL;
        if (!pdir || !pres || !pfin) {
            rc = vmr_fail(VMR_ERR_NOMEM, "out of memory");
        } else if (vmr_path_exists(pres) && vmr_point_read(pres, &res[i]) == 0) {
            state[i] = VMR_POINT_DONE;
            if (o->start == VMR_FLOWCURVE_FROM_PREVIOUS) {
                vmr_sim_free(&cur);
                int st = vmr_sim_load(pfin, &cur);
                if (st)
                    rc = vmr_fail_prefix(st, "cannot continue from the finished point");
            }
        } else if (o->only >= 0 && i != o->only) {
            /* another process's point: left pending */
        } else {
            int resume = vmr_segment_has_checkpoint(pdir);
            if (resume) {
                vmr_sim_free(&cur);
            } else if (o->start == VMR_FLOWCURVE_FROM_PREPARED || !cur) {
                vmr_sim_free(&cur);
                rc = vmr_sim_copy(start, &cur);
                /* a start state with a running clock (a run's final.state)
                 * keeps it: restarting its noise counter would replay the
                 * noise that run drew (docs/physics.md, "Continuing a run") */
                if (!rc && vmr_sim_step_count(cur) == 0)
                    vmr_sim_reset_clock(cur);
                /* independent points draw independent noise */
                if (!rc && (o->start == VMR_FLOWCURVE_FROM_PREPARED || vmr_sim_step_count(cur) == 0))
                    vmr_sim_set_noise_stream(cur, o->start == VMR_FLOWCURVE_FROM_PREPARED
                                                      ? (uint32_t)VMR_STREAM_POINT_BASE + (uint32_t)i
                                                      : (uint32_t)VMR_STREAM_RUN);
            }
            vmr_point_opts po = o->point;
            po.value = vals[i];
            state[i] = VMR_POINT_RUNNING;
            if (!rc && o->hooks.begin && o->hooks.begin(i, pdir, &po, o->hooks.user) != 0)
                rc = vmr_fail(VMR_ERR_IO, "point %d of the flow curve in %s: its observers cannot start", i, dir);
            if (!rc) {
                rc = vmr_point_run(&cur, pdir, &po, resume, &res[i]);
                if (rc == VMR_OK) {
                    res[i].direction = dirs[i];
                    int st = vmr_point_write(pres, &res[i]);
                    if (st)
                        rc = vmr_fail_prefix(st, "writing a point result");
                }
            }
            state[i] = rc == VMR_OK ? VMR_POINT_DONE : rc == VMR_ERR_INTERRUPTED ? VMR_POINT_RUNNING : VMR_POINT_FAILED;
            if (o->hooks.end)
                o->hooks.end(i, pdir, rc, &res[i], o->hooks.user);
        }
        free(pdir);
        free(pres);
        free(pfin);
    }
    vmr_sim_free(&cur);
    free(vals);
    free(dirs);
    return rc;
}
