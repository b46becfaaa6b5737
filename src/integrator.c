/* Integrators: overdamped Euler-Maruyama with affine shear flow. The FIRE
 * minimiser lives in minimize.c. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "param_table.h"
#include "parallel.h"

/* One Euler-Maruyama move of n vertices (amp = 0: no noise, gx, gy unread).
 * Returns bit 0: a vertex left [0, Lx) x [0, Ly); bit 1: the blow-up guard,
 * a force displacement mob |F| beyond dmax in x or y, or a non-finite one
 * (NaN fails every comparison). The guard reuses the products of the move and
 * costs a compare per coordinate in the vectorised loop; it does not change
 * the numbers of the move. */
VMR_ALWAYS_INLINE long em_move_body(int n, double *restrict x, double *restrict y, const double *restrict fx,
                                    const double *restrict fy, const double *restrict gx,
                                    const double *restrict gy, double mob, double gdt, double amp, double Lx,
                                    double Ly, double dmax)
{
    long out = 0, bad = 0; /* 64-bit like the doubles, so the tests vectorise */
    if (amp > 0.0) {
        for (int v = 0; v < n; v++) {
            double yv = y[v], ux = mob * fx[v], uy = mob * fy[v];
            double xn = x[v] + ux + gdt * yv + amp * gx[v];
            double yn = yv + uy + amp * gy[v];
            x[v] = xn;
            y[v] = yn;
            out |= (long)(xn < 0.0) | (long)(xn >= Lx) | (long)(yn < 0.0) | (long)(yn >= Ly);
            bad |= (long)!(fabs(ux) <= dmax) | (long)!(fabs(uy) <= dmax);
        }
    } else {
        for (int v = 0; v < n; v++) {
            double yv = y[v], ux = mob * fx[v], uy = mob * fy[v];
            double xn = x[v] + ux + gdt * yv;
            double yn = yv + uy;
            x[v] = xn;
            y[v] = yn;
            out |= (long)(xn < 0.0) | (long)(xn >= Lx) | (long)(yn < 0.0) | (long)(yn >= Ly);
            bad |= (long)!(fabs(ux) <= dmax) | (long)!(fabs(uy) <= dmax);
        }
    }
    return out | (bad << 1);
}
VMR_SIMD_KERNEL(long, em_move,
                (int n, double *restrict x, double *restrict y, const double *restrict fx, const double *restrict fy,
                 const double *restrict gx, const double *restrict gy, double mob, double gdt, double amp,
                 double Lx, double Ly, double dmax),
                (n, x, y, fx, fy, gx, gy, mob, gdt, amp, Lx, Ly, dmax))

/* Largest displacement by the forces in one step that a stable run can make:
 * the size of the largest cell, sqrt(max A0). A stable overdamped step moves
 * a vertex by at most about twice its distance from the local minimum
 * (dt lambda / xi < 2), which is far below a cell size except in a blow-up;
 * the noise is not counted (it is bounded by construction). */
static double move_bound(const vmr_params *p)
{
    double amax = p->A0[0];
    for (int i = 1; i < p->n_species; i++)
        amax = p->A0[i] > amax ? p->A0[i] : amax;
    return sqrt(amax);
}

/* The first vertex the guard flagged, with its step, force and cause. */
static int blowup(struct vmr_sim *s, double mob, double dmax)
{
    const vmr_mesh *m = &s->m;
    int v = 0;
    while (v < m->nv - 1 && fabs(mob * m->fx[v]) <= dmax && fabs(mob * m->fy[v]) <= dmax)
        v++;
    char cause[512];
    vmr_params_blowup_cause(&s->p, cause, sizeof cause);
    return vmr_fail(VMR_ERR_BLOWUP,
                    "numerical blow-up at step %ld (time %g): the force on vertex %d is (%g, %g) and would move it "
                    "by %g in one step (bound: a cell size, %g). Likely cause: %s",
                    s->step + 1, s->time + s->p.dt, v, m->fx[v], m->fy[v],
                    mob * sqrt(m->fx[v] * m->fx[v] + m->fy[v] * m->fy[v]), dmax, cause);
}

/* The noise and the move of vertices [lo, hi), one part of the step's
 * threads (src/parallel.h): the ranges start at multiples of the noise's
 * blocks, so each vertex draws the numbers it draws alone. */
typedef struct {
    struct vmr_sim *s;
    double mob, gdt, amp, dmax;
    vmr_par_flag r[VMR_PAR_MAX_CHUNKS];
} move_job;

/* Vertices per block of the noise and the move (a multiple of the noise's
 * alignment): the move reads the numbers while they are in the L1 cache. */
#define MOVE_BLOCK (8 * VMR_RNG_GAUSS_ALIGN)
_Static_assert(VMR_RNG_GAUSS_ALIGN % VMR_WRAP_GROUP == 0, "a wrap group lies in one range of the threaded step");

static void move_part(void *ctx, int part, int lo, int hi)
{
    move_job *j = ctx;
    struct vmr_sim *s = j->s;
    vmr_mesh *m = &s->m;
    long r = 0;
    /* the block's numbers, on this thread's stack: never written to memory */
    double gx[MOVE_BLOCK], gy[MOVE_BLOCK];
    for (int b = lo; b < hi; b += MOVE_BLOCK) {
        int e = b + MOVE_BLOCK < hi ? b + MOVE_BLOCK : hi;
        if (j->amp > 0.0)
            /* the generator of dynamics.noise (1: the original one, 2: src/rng.c "version 2") */
            vmr_rng_gauss_pairs_range(s->p.noise, s->p.seed, s->noise_stream, (uint64_t)s->step, b, e, gx, gy);
        /* by groups, each flagged for the wrap if one of its vertices left the box */
        for (int g = b; g < e; g += VMR_WRAP_GROUP) {
            int ge = g + VMR_WRAP_GROUP < e ? g + VMR_WRAP_GROUP : e;
            long rg = em_move(ge - g, m->x + g, m->y + g, m->fx + g, m->fy + g, gx + (g - b), gy + (g - b), j->mob,
                              j->gdt, j->amp, m->Lx, m->Ly, j->dmax);
            s->wrap_group[g / VMR_WRAP_GROUP] = (unsigned char)(rg & 1);
            r |= rg;
        }
    }
    j->r[part].v = r;
}

/* xi (dr/dt - gdot y e_x) = F + f, <f f> = 2 xi T delta: D = T / xi.
 * Explicit Euler-Maruyama; y is the stored coordinate in [0, Ly), which with
 * the Lees-Edwards offset growing at gdot Ly is the consistent flow field. */
static int euler_maruyama_step(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    const double dt = s->p.dt, mob = dt / s->p.xi, gdt = s->gdot * dt;
    double amp = 0.0;
    s->geom_fresh = 0;
    /* the AOUP active force with tau_p = 0 is white noise of temperature
     * T_a: the same draws as the thermal noise, of temperature T + T_a
     * (src/active.c); otherwise T itself, untouched */
    double T = s->p.T;
    if (vmr_active_white(&s->p))
        T = T + s->p.active_T;
    if (T > 0.0)
        amp = sqrt(2.0 * T * dt / s->p.xi);
    /* the wrap stage only scans the vertices when one has left the box */
    const double dmax = move_bound(&s->p);
    move_job j;
    j.s = s;
    j.mob = mob;
    j.gdt = gdt;
    j.amp = amp;
    j.dmax = dmax;
    int parts = vmr_par_parts(s);
    for (int k = 0; k < parts; k++)
        j.r[k].v = 0;
    vmr_par_for(s, m->nv, VMR_RNG_GAUSS_ALIGN, move_part, &j); /* noise (amp > 0) and move, per range */
    long r = 0;
    for (int k = 0; k < parts; k++)
        r |= j.r[k].v;
    s->needs_wrap = (r & 1) != 0;
    if (r & 2)
        return blowup(s, mob, dmax);
    return VMR_OK;
}

const vmr_integrator vmr_integrator_euler_maruyama = {"euler_maruyama", euler_maruyama_step};

/* The integrators by name; a state file records the name of its own. */
static const vmr_integrator *const integrators[] = {&vmr_integrator_euler_maruyama};
#define NINTEGRATORS ((int)(sizeof integrators / sizeof integrators[0]))

const vmr_integrator *vmr_integrator_find(const char *name)
{
    for (int i = 0; i < NINTEGRATORS; i++)
        if (strcmp(integrators[i]->name, name) == 0)
            return integrators[i];
    return NULL;
}

int vmr_integrator_check_name(const char *name)
{
    if (vmr_integrator_find(name ? name : ""))
        return VMR_OK;
    char known[256];
    size_t len = 0;
    known[0] = '\0';
    for (int i = 0; i < NINTEGRATORS && len < sizeof known; i++)
        len += (size_t)snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", integrators[i]->name);
    return vmr_fail(VMR_ERR_INVALID, "unknown integrator '%s' (known: %s)", name ? name : "", known);
}

int vmr_sim_set_integrator(vmr_sim *s, const char *name)
{
    int st = vmr_integrator_check_name(name);
    if (st)
        return st;
    s->integrator = vmr_integrator_find(name);
    /* the parameters name it (dynamics.integrator), and the state file records it */
    memset(s->p.integrator, 0, sizeof s->p.integrator);
    snprintf(s->p.integrator, sizeof s->p.integrator, "%s", s->integrator->name);
    return VMR_OK;
}
