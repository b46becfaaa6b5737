/* The preparation protocol: tessellation, hot run, quench, minimisation. */
#include "vmrheo/prepare.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "core.h"
#include "protocol.h"

void vmr_prepare_opts_default(vmr_prepare_opts *o)
{
    memset(o, 0, sizeof *o);
    o->T_hot = 0.1;
    o->time_hot = 100.0;
    vmr_minimize_opts_default(&o->minimize);
    o->progress_every = 1.0;
}

/* The preparation's poll, installed as the simulation's stop callback: the
 * caller's stop, and the progress report when progress_every has passed
 * (the clock is read every 16 polls: a small tissue's step takes
 * microseconds). */
typedef struct prep_poll {
    const vmr_prepare_opts *o;
    vmr_sim *s;
    const char *phase;
    long total;
    double t0, last, phase_t0;
    long phase_step0;
    unsigned calls;
} prep_poll;

static void prep_report(prep_poll *pp, double now)
{
    vmr_prepare_progress pr;
    pr.phase = pp->phase;
    pr.wall = now - pp->t0;
    pr.eta_seconds = -1.0;
    if (strcmp(pp->phase, "hot run") == 0) {
        pr.done = pp->s->step;
        pr.total = pp->total;
        pr.max_force = NAN;
        pr.ftol = NAN;
        long d = pr.done - pp->phase_step0;
        if (d > 0)
            pr.eta_seconds = (now - pp->phase_t0) / (double)d * (double)(pr.total - pr.done);
    } else {
        pr.done = pp->s->min_iter;
        pr.total = pp->o->minimize.max_iter;
        pr.max_force = pp->s->min_fmax;
        pr.ftol = pp->o->minimize.ftol;
    }
    pp->o->progress(&pr, pp->o->progress_user);
}

static int prep_poll_fn(void *user)
{
    prep_poll *pp = user;
    const vmr_prepare_opts *o = pp->o;
    if (o->stop && o->stop(o->stop_user))
        return 1;
    if (o->progress && (pp->calls++ & 15u) == 0) {
        double now = vmr_wall_now();
        if (now - pp->last >= o->progress_every) {
            pp->last = now;
            prep_report(pp, now);
        }
    }
    return 0;
}

int vmr_prepare_start_run(vmr_sim *s, const vmr_params *p)
{
    int st = vmr_sim_set_params(s, p);
    if (st)
        return st;
    vmr_sim_reset_clock(s);
    vmr_sim_set_noise_stream(s, VMR_STREAM_RUN);
    return VMR_OK;
}

int vmr_prepare(const vmr_params *p, const vmr_prepare_opts *o, vmr_sim **out, vmr_prepare_stats *stp)
{
    vmr_prepare_opts def;
    if (!o) {
        vmr_prepare_opts_default(&def);
        o = &def;
    }
    vmr_prepare_stats local;
    vmr_prepare_stats *pi = stp ? stp : &local;
    if (!p || !out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_prepare: NULL parameters or output");
    double t0 = vmr_wall_now();
    memset(pi, 0, sizeof *pi);
    pi->phase = "tessellation";
    vmr_params hot = *p;
    hot.T = o->T_hot;
    hot.rate = 0.0;
    hot.shear_mode = VMR_SHEAR_RATE;
    vmr_sim *s = NULL;
    int st = vmr_sim_create(&hot, &s);
    if (st)
        return st;
    /* the hot run draws from its own noise stream: the production run starts
     * again at step 0 and must not reuse its random numbers */
    vmr_sim_set_noise_stream(s, VMR_STREAM_PREPARE);
    prep_poll pp = {o, s, "hot run", 0, t0, t0, t0, 0, 0u};
    if (o->stop || o->progress)
        vmr_sim_set_stop_callback(s, prep_poll_fn, &pp);
    pi->phase = "hot run";
    /* a hexagonal lattice is already a minimum (a binary mixture on it relaxes
     * in the minimisation): the hot run would melt it */
    pi->hot_steps = p->initial == VMR_INITIAL_HEXAGONAL ? 0 : (long)llround(o->time_hot / hot.dt);
    pp.total = pi->hot_steps;
    st = vmr_sim_run(s, pi->hot_steps);
    if (st) {
        vmr_sim_free(&s);
        return st;
    }
    pi->phase = "FIRE minimisation";
    pp.phase = pi->phase;
    pi->hot_wall = vmr_wall_now() - t0;
    vmr_minimize_stats ms;
    st = vmr_sim_minimize_opts(s, &o->minimize, &ms);
    pi->fire_iterations = ms.iterations;
    pi->fire_t1_events = ms.t1_events;
    pi->fire_t1_refused = ms.t1_refused;
    pi->fire_rounds = ms.rounds;
    pi->short_edges = ms.short_edges;
    pi->converged = st == VMR_OK;
    vmr_sim_set_stop_callback(s, NULL, NULL);
    if (st && st != VMR_ERR_NOCONV) {
        vmr_sim_free(&s);
        return st;
    }
    if (st == VMR_ERR_NOCONV)
        snprintf(pi->noconv_detail, sizeof pi->noconv_detail, "%s", vmr_error_detail());
    pi->fourfold = ms.fourfold;
    pi->max_force = ms.max_force;
    pi->max_force_vertex = vmr_sim_passive_max_force(s); /* the minimised energy's, no active force */
    pi->energy = vmr_sim_energy(s);
    pi->t1_events = vmr_sim_t1_count(s);
    /* a prepared state must be finite to be used or written (the state writer
     * refuses it too): a NaN energy must not pass as "converged" */
    if (!isfinite(pi->max_force) || !isfinite(pi->energy)) {
        vmr_sim_free(&s);
        return vmr_fail(VMR_ERR_BLOWUP,
                        "numerical blow-up in the preparation: the prepared tissue has energy %g and max |F| = "
                        "%g; nothing is written. Likely cause: dynamics.dt = %g too large for the hot run at "
                        "prepare.T_hot = %g", pi->energy, pi->max_force, hot.dt, hot.T);
    }
    pi->phase = "production start";
    st = vmr_prepare_start_run(s, p);
    if (st) {
        vmr_sim_free(&s);
        return st;
    }
    pi->wall = vmr_wall_now() - t0;
    if (o->progress) { /* the last word: where it ended */
        pp.last = t0 + pi->wall;
        prep_report(&pp, pp.last);
    }
    *out = s;
    return VMR_OK;
}
