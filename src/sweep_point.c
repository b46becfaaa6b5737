/* The point runners of a sweep: one (p0, T, seed, value) point from a tissue
 * prepared once per (p0, seed), a steady point or an oscillation point. */
#include "vmrheo/flowcurve.h"
#include "vmrheo/oscillate.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "protocol.h"

static char *point_dir(const char *dir, int index)
{
    char sub[32];
    snprintf(sub, sizeof sub, "points/pt%04d", index);
    return vmr_path_join(dir, sub);
}

int vmr_sweep_point_done(const char *dir, int index, vmr_point_result *r)
{
    char *d = point_dir(dir, index), *p = d ? vmr_path_join(d, "result.json") : NULL;
    vmr_point_result tmp;
    int ok = p && vmr_path_exists(p) && vmr_point_read(p, r ? r : &tmp) == 0;
    free(d);
    free(p);
    return ok;
}

/* The shared tissue of (p0, seed): read when there, else prepared and saved. */
static int prepared_tissue(const char *dir, const vmr_params *p, const vmr_sweep_opts *o, vmr_sim **s)
{
    char name[256];
    if (o->prepared_tag && o->prepared_tag[0])
        snprintf(name, sizeof name, "prepared/p0_%.10g_seed_%llu_%.120s.state", p->p0, (unsigned long long)p->seed,
                 o->prepared_tag);
    else
        snprintf(name, sizeof name, "prepared/p0_%.10g_seed_%llu.state", p->p0, (unsigned long long)p->seed);
    char *pp = vmr_path_join(dir, name);
    if (!pp)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    int st = VMR_OK;
    if (!vmr_path_exists(pp) || vmr_sim_load(pp, s) != 0) {
        vmr_prepare_stats ps;
        st = vmr_prepare(p, &o->prepare, s, &ps);
        if (st) {
            vmr_fail_prefix(st, ps.phase ? ps.phase : "preparation");
        } else {
            char *pd = vmr_path_join(dir, "prepared");
            if (pd)
                vmr_mkdirs(pd);
            free(pd);
            /* not fatal: the next point of this tissue prepares it again */
            int sv = vmr_sim_save(*s, pp);
            if (sv)
                vmr_log(VMR_LOG_WARN, "saving a prepared state: %s (%s)", vmr_error_detail(), vmr_strerror(sv));
        }
    }
    free(pp);
    return st;
}

/* The simulation of a point: from its checkpoint (*resume = 1, *s NULL) or
 * the shared tissue with the point's p0, T and seed, its clock at 0 and its
 * own noise stream. The steady and the oscillation runners share it. */
static int point_sim(const char *pdir, const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *o,
                     vmr_sim **s, int *resume)
{
    vmr_params p = o->params;
    p.p0 = pt->p0;
    p.T = pt->T;
    p.seed = pt->seed;
    *resume = vmr_segment_has_checkpoint(pdir);
    *s = NULL;
    int st = VMR_OK;
    if (!*resume) {
        st = prepared_tissue(dir, &p, o, s);
        if (!st && vmr_sim_prep_status(*s) == VMR_PREP_UNCONVERGED && !o->allow_unconverged)
            st = vmr_fail(VMR_ERR_NOCONV,
                          "the prepared state of p0 = %.10g, seed %llu did not converge in its minimisation "
                          "(prepare.max_iter = %ld, prepare.force_tol = %g): refusing to shear an unminimised "
                          "tissue; raise prepare.max_iter, or set prepare.allow_unconverged = 1 to go on with it "
                          "flagged", pt->p0, (unsigned long long)pt->seed, o->prepare.minimize.max_iter,
                          o->prepare.minimize.ftol);
        if (!st) {
            st = vmr_sim_set_params(*s, &p);
            vmr_sim_reset_clock(*s);
            /* every point draws its own noise */
            vmr_sim_set_noise_stream(*s, (uint32_t)VMR_STREAM_POINT_BASE + (uint32_t)pt->index);
        }
    }
    return st;
}

int vmr_sweep_point_sim(const char *pdir, const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *o,
                        vmr_sim **s, int *resume)
{
    return point_sim(pdir, dir, pt, o, s, resume);
}

int vmr_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *o, vmr_point_result *r)
{
    if (!dir || !pt || !o)
        return vmr_fail(VMR_ERR_INVALID, "vmr_sweep_point_run: NULL argument");
    vmr_point_result local;
    if (!r)
        r = &local;
    memset(r, 0, sizeof *r);
    char *pdir = point_dir(dir, pt->index);
    if (!pdir)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    int resume;
    vmr_sim *s = NULL;
    int st = point_sim(pdir, dir, pt, o, &s, &resume);
    vmr_point_opts po = o->point;
    po.value = pt->value;
    if (!st && o->hooks.begin && o->hooks.begin(pt->index, pdir, &po, o->hooks.user) != 0)
        st = vmr_fail(VMR_ERR_IO, "sweep point %d: its observers cannot start", pt->index);
    if (!st) {
        st = vmr_point_run(&s, pdir, &po, resume, r);
        if (!st) {
            char *rp = vmr_path_join(pdir, "result.json");
            int ws = rp ? vmr_point_write(rp, r) : vmr_fail(VMR_ERR_NOMEM, "out of memory");
            if (ws)
                st = vmr_fail_prefix(ws, "writing a point result");
            free(rp);
        }
        if (o->hooks.end)
            o->hooks.end(pt->index, pdir, st, r, o->hooks.user);
    }
    vmr_sim_free(&s);
    free(pdir);
    return st;
}

/* ---- oscillation points of a sweep (vmrheo/oscillate.h) ---- */

int vmr_oscillate_sweep_point_run(const char *dir, const vmr_sweep_point *pt, const vmr_sweep_opts *so,
                                  const vmr_oscillate_opts *oo, vmr_oscillate_result *r)
{
    if (!dir || !pt || !so || !oo)
        return vmr_fail(VMR_ERR_INVALID, "vmr_oscillate_sweep_point_run: NULL argument");
    vmr_oscillate_result local;
    if (!r)
        r = &local;
    memset(r, 0, sizeof *r);
    char *pdir = point_dir(dir, pt->index);
    if (!pdir)
        return vmr_fail(VMR_ERR_NOMEM, "out of memory");
    int resume;
    vmr_sim *s = NULL;
    int st = point_sim(pdir, dir, pt, so, &s, &resume);
    vmr_oscillate_opts po = *oo;
    po.amplitude = pt->value;
    if (!st) /* vmr_oscillate_run writes result.json */
        st = vmr_oscillate_run(&s, pdir, &po, resume, r);
    vmr_harmonics_result_free(&r->h);
    vmr_sim_free(&s);
    free(pdir);
    return st;
}

int vmr_oscillate_sweep_point_done(const char *dir, int index, vmr_oscillate_result *r)
{
    char *d = point_dir(dir, index), *p = d ? vmr_path_join(d, "result.json") : NULL;
    vmr_oscillate_result tmp;
    int ok = p && vmr_path_exists(p) && vmr_oscillate_read(p, r ? r : &tmp) == 0;
    free(d);
    free(p);
    return ok;
}
