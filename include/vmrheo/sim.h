/* vmrheo: the sheared thermal vertex model.
 *
 * A vmr_sim holds one periodic tissue (vertices, edges, cells), its
 * Lees-Edwards box and the parameters of the dynamics. One call to
 * vmr_sim_step() advances it by dt through the fixed pipeline
 * forces (every active force term, vmrheo/force.h) -> integrate -> the
 * state of an active model (polarities, active forces; [active]) -> shear
 * clock -> Lees-Edwards wrap -> T1.
 */
#ifndef VMRHEO_SIM_H
#define VMRHEO_SIM_H

#include <stdint.h>
#include "vmrheo/status.h"
#include "vmrheo/stream.h"
#include "vmrheo/params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VMR_MAX_SPECIES 8
#define VMR_MAX_SIDES 24
/* Parameter slots of the force terms beyond area-perimeter (vmrheo/force.h). */
#define VMR_MAX_FORCE_PARAMS 8
/* Sizes of the name fields of vmr_params (terminator included). */
#define VMR_PARAMS_NAME_SIZE 32
#define VMR_PARAMS_NAMES_SIZE 512

/* RATE: constant gdot; STRESS: feedback on gdot towards sigma0; OSCILLATORY:
 * strain gamma0 sin(omega t) (t = step dt, the clock's step count);
 * OSC_STRESS: the feedback towards sigma0 sin(omega t) (docs/protocols.md). */
enum vmr_shear_mode { VMR_SHEAR_RATE = 0, VMR_SHEAR_STRESS = 1, VMR_SHEAR_OSCILLATORY = 2, VMR_SHEAR_OSC_STRESS = 3 };
/* PAPER: cell's own tension (shear part is half the virial); VIRIAL: both cells. */
enum vmr_stress_convention { VMR_STRESS_PAPER = 0, VMR_STRESS_VIRIAL = 1 };
/* Active tissues (docs/physics.md "Active tissues"): none; active Brownian
 * polarity per cell (self-propelled cells); active Ornstein-Uhlenbeck force
 * per vertex (persistent active noise). */
enum vmr_active_model { VMR_ACTIVE_NONE = 0, VMR_ACTIVE_ABP = 1, VMR_ACTIVE_AOUP = 2 };
/* How a cell's self-propulsion reaches its vertices (ABP): CELLS, v_i = (v0/3)
 * sum of the polarities of the vertex's three cells (cellGPU); LENGTH, the
 * edge-length weights w_ci = l_ci / (12 L_Ti) of Hertaeg et al. */
enum vmr_active_distribution { VMR_ACTIVE_CELLS = 0, VMR_ACTIVE_LENGTH = 1 };
/* Whether the active forces enter the tissue stress: PASSIVE, no (the
 * interaction stress of the force terms only); SWIM, the swim stress of the
 * active forces is added (docs/physics.md "Stress of an active tissue"). */
enum vmr_active_stress { VMR_ACTIVE_STRESS_PASSIVE = 0, VMR_ACTIVE_STRESS_SWIM = 1 };
/* The initial tissue of vmr_sim_create (tissue.initial): VORONOI, the periodic
 * Voronoi tessellation of random points (the default); HEXAGONAL, a regular
 * hexagonal lattice of nx x ny cells (vmr_hexagonal_lattice). */
enum vmr_initial_state { VMR_INITIAL_VORONOI = 0, VMR_INITIAL_HEXAGONAL = 1 };

/* All physical and numerical parameters of a simulation. Each field is
 * described once, in the library's parameter table (vmrheo/params.h,
 * src/param_table.c: key, default, range, unit, meaning, state record);
 * docs/config.md lists them. */
typedef struct vmr_params {
    int N;                       /* number of cells */
    double p0;                   /* target shape index P0/sqrt(A0) */
    double KA, KP;               /* area and perimeter moduli (no factor 1/2) */
    int n_species;               /* species are assigned in equal shares */
    double A0[VMR_MAX_SPECIES];  /* preferred area of each species */
    uint64_t seed;               /* keys the tessellation and the noise */
    double T;                    /* temperature of the dynamics */
    double dt;                   /* time step */
    double xi;                   /* friction coefficient */
    double t1_threshold;         /* edges shorter than this undergo a T1 */
    double t1_new_length;        /* length of the new edge, in units of t1_threshold */
    int shear_mode;              /* enum vmr_shear_mode */
    double rate;                 /* imposed shear rate (rate control), initial rate (stress control) */
    double stress;               /* target shear stress sigma0 (stress control) */
    double B;                    /* feedback gain: d gdot/dt = B (sigma0 - sigma) */
    double osc_amplitude;        /* oscillatory: strain amplitude gamma0; osc_stress: stress amplitude sigma0 */
    double osc_frequency;        /* angular frequency omega of the oscillation (rad / time) */
    int stress_convention;       /* enum vmr_stress_convention */
    /* parameters of the registered force terms, one slot each (0: the line
     * tension Lambda of "line_tension"); 0 by default, saved with the state */
    double force_param[VMR_MAX_FORCE_PARAMS];
    /* the integrator by name (dynamics.integrator; "" keeps the current one) */
    char integrator[VMR_PARAMS_NAME_SIZE];
    /* the active force terms, a comma-separated list of names, summed in
     * this order (tissue.forces); "": the terms that their parameters switch
     * on (area_perimeter; line_tension when force_param[0] != 0), vmrheo/force.h */
    char forces[VMR_PARAMS_NAMES_SIZE];
    /* active tissues ([active], docs/physics.md "Active tissues"); the model
     * none (the default) leaves every trajectory as without these fields */
    int active_model;            /* enum vmr_active_model */
    int active_distribution;     /* enum vmr_active_distribution (ABP) */
    double active_v0;            /* self-propulsion speed v0 (ABP) */
    double active_Dr;            /* rotational diffusion constant of the polarity (ABP) */
    double active_T;             /* active temperature T_a (AOUP) */
    double active_tau;           /* persistence time tau_p (AOUP; 0: white noise of temperature T_a) */
    double active_align;         /* co-rotation of the polarity with the imposed flow's rotation -gdot/2 (ABP; 0: off) */
    int active_stress;           /* enum vmr_active_stress: whether the swim stress enters the tissue stress */
    int initial;                 /* enum vmr_initial_state: the tissue vmr_sim_create builds */
    int hex_nx;                  /* cells per row of the hexagonal lattice (0: derived from N) */
    int noise;                   /* thermal noise generator version (dynamics.noise; 1 or 2, docs/physics.md) */
    long renumber_every;         /* renumber vertices and edges before every step that is a multiple (0: never) */
} vmr_params;

/* Fill p with the defaults of the paper (N = 100, p0 = 3.9, A0 = 0.8/1.2, ...),
 * from the parameter table. */
VMR_API void vmr_params_default(vmr_params *p);

/* Check p: every key against its range in the parameter table, then the
 * combinations (T1 threshold against the cell size, the time step against
 * the moduli, ...); on failure the detail names the key. */
VMR_API int vmr_params_check(const vmr_params *p);
/* The likely cause of a numerical blow-up under parameters p, naming the
 * configuration keys (dt against the moduli, the noise, B dt, the strain per
 * step), into buf of n bytes: for the messages of programs that detect one. */
VMR_API void vmr_params_blowup_cause(const vmr_params *p, char *buf, size_t n);

typedef struct vmr_sim vmr_sim;

/* The initial tissue of p->initial: VMR_INITIAL_VORONOI, a disordered tissue,
 * the periodic Voronoi tessellation (qhull) of N random points drawn from
 * p->seed in a square box of area sum(A0); VMR_INITIAL_HEXAGONAL, the regular
 * hexagonal lattice of vmr_hexagonal_lattice (species c % n_species). */
VMR_API int vmr_sim_create(const vmr_params *p, vmr_sim **out);

/* The hexagonal lattice of p (tissue.initial = hexagonal, docs/protocols.md
 * "Hexagonal reference"): ny rows of nx cells, nx ny = N, ny even (rows
 * alternate by half a spacing, so the lattice is periodic with a zero
 * Lees-Edwards offset); nx = p->hex_nx when set, else the factorisation with
 * ny even whose box is closest to square. Cell centres form a triangular
 * lattice of spacing a with a^2 sqrt(3)/2 = mean(A0), so every cell is a
 * regular hexagon of area mean(A0) (side a / sqrt(3)); the box is
 * Lx = nx a by Ly = ny a sqrt(3)/2. Any argument but p may be NULL. 0, or
 * VMR_ERR_INVALID when N has no such factorisation (detail naming the keys). */
VMR_API int vmr_hexagonal_lattice(const vmr_params *p, int *nx, int *ny, double *Lx, double *Ly);

/* The relaxed simple-shear modulus G of the regular hexagonal tissue of p at
 * T = 0 below the shape-index threshold p6 = sqrt(8 sqrt 3) = 3.7224: with
 * only the area-perimeter term, G = KP p6 (p6 - p0) / 2 in the virial
 * convention (VMR_STRESS_VIRIAL) and half of that in the paper's
 * (VMR_STRESS_PAPER); independent of KA and A0 (derivation: docs/protocols.md
 * "Hexagonal reference"). 0 for p0 >= p6 (no rigidity: the lattice is
 * floppy at p0 = p6 and its edges are under compression above). NAN when the
 * reference does not apply: species of different A0, a force term other than
 * area_perimeter switched on (line tension, perimeter contractility, active). */
VMR_API double vmr_hexagonal_shear_modulus(const vmr_params *p, int convention);
/* The shear stress sigma_xy(gamma) of the same lattice under a finite affine
 * simple shear gamma with the vertices relaxed (no T1), in the convention:
 * 2 KP (P - P0) dP/dgamma / A0 (times 1/2 for the paper's), with
 * P(gamma) = p6 sqrt(A0) sqrt(1 + gamma^2 / 4); NAN where the modulus is. */
VMR_API double vmr_hexagonal_shear_stress(const vmr_params *p, int convention, double gamma);

/* Periodic Voronoi tessellation of given points in an Lx x Ly box; point i
 * becomes cell i. Used for lattices (a triangular lattice gives hexagons). */
VMR_API int vmr_sim_create_from_points(const vmr_params *p, int n, const double *x,
                                       const double *y, double Lx, double Ly,
                                       vmr_sim **out);

/* Free s and set *s to NULL. */
VMR_API void vmr_sim_free(vmr_sim **s);

/* Deep copy. */
VMR_API int vmr_sim_copy(const vmr_sim *s, vmr_sim **out);

/* Replace the parameters of s (keeps the geometry; cell species are kept). */
VMR_API int vmr_sim_set_params(vmr_sim *s, const vmr_params *p);
VMR_API const vmr_params *vmr_sim_params(const vmr_sim *s);

/* Advance by one step of dt. */
VMR_API int vmr_sim_step(vmr_sim *s);

/* Advance by n steps (stops early and returns the status on failure). */
VMR_API int vmr_sim_run(vmr_sim *s, long n);

/* FIRE minimisation at T = 0 with T1s enabled, until max |F| < ftol or
 * maxit iterations (VMR_ERR_NOCONV then). *iters receives the iterations.
 * Uses the defaults of vmr_minimize_opts_default for everything else. */
VMR_API int vmr_sim_minimize(vmr_sim *s, double ftol, long maxit, long *iters);

/* Minimisers (docs/physics.md, "Initial state and preparation"). */
enum { VMR_MIN_FIRE = 0, VMR_MIN_FIRE2 = 1 };

typedef struct vmr_minimize_opts {
    int algorithm;       /* VMR_MIN_FIRE: Bitzek et al. 2006; VMR_MIN_FIRE2: FIRE 2.0 of
                          * Guenole et al. 2020 (semi-implicit Euler, N_delay, dt_min,
                          * half-step back-off when the power turns negative) */
    double ftol;         /* converged when max |F| < ftol (and the state is finite) */
    long max_iter;       /* iteration limit over all rounds */
    int t1_max_per_edge; /* an edge flips at most this often in a round (0: no limit): an
                          * edge whose two topologies both shrink it would flip back and
                          * forth for ever (a T1 cycle) and the minimisation never ends */
    int t1_rounds;       /* rounds: after convergence with an edge still below the T1
                          * threshold (a frozen edge), reset the counts and go on, at most
                          * this many rounds in all */
} vmr_minimize_opts;

typedef struct vmr_minimize_stats {
    long iterations;     /* iterations of all rounds */
    long t1_events;      /* T1s during the minimisation */
    long t1_refused;     /* flips not done because the edge had reached t1_max_per_edge */
    int rounds;          /* rounds run */
    int short_edges;     /* edges below the T1 threshold in the final state */
    int fourfold;        /* collapsed frozen edges held as fourfold vertices (final round) */
    double max_force;    /* max |F| of the final state */
    int converged;       /* max |F| < ftol and finite */
} vmr_minimize_stats;

/* The defaults: FIRE, at most 10 flips per edge and round, 3 rounds, ftol
 * 1e-8, 1e6 iterations. */
VMR_API void vmr_minimize_opts_default(vmr_minimize_opts *o);
/* Minimise with options; st (may be NULL) receives the statistics, also on
 * failure. Returns 0, VMR_ERR_NOCONV, VMR_ERR_NUMERIC or VMR_ERR_NOMEM. */
VMR_API int vmr_sim_minimize_opts(vmr_sim *s, const vmr_minimize_opts *o, vmr_minimize_stats *st);

/* How the last minimisation of a state ended; saved with the state, kept by
 * copies and by dynamics (a state sheared from an unconverged preparation
 * stays marked). */
enum { VMR_PREP_UNKNOWN = 0, VMR_PREP_CONVERGED = 1, VMR_PREP_UNCONVERGED = 2 };
VMR_API int vmr_sim_prep_status(const vmr_sim *s);

/* Geometry and forces of the current state. */
VMR_API double vmr_sim_energy(vmr_sim *s);
/* Forces -dH/dr on all vertices (arrays of length vmr_sim_nverts), plus the
 * active force of the step when active.model is not none (the force term
 * "active": the force the integrator moves the vertices with, apart from
 * the thermal noise). The minimiser uses the passive forces alone. */
VMR_API void vmr_sim_forces(vmr_sim *s, double *fx, double *fy);
VMR_API double vmr_sim_max_force(vmr_sim *s);

/* Area-weighted tissue stress {xx, xy, yy} in the given convention. */
VMR_API void vmr_sim_stress(vmr_sim *s, int convention, double sigma[3]);
/* Per-cell stress tensors, 3 numbers {xx, xy, yy} per cell. */
VMR_API void vmr_sim_cell_stress(vmr_sim *s, int convention, double *sigma);

/* Affine deformations of the whole configuration, box included: simple shear
 * x += dgamma * y (Lees-Edwards offset grows by dgamma * Ly) and stretches
 * x *= (1 + ex), y *= (1 + ey). For tests of the stress. */
VMR_API void vmr_sim_affine_shear(vmr_sim *s, double dgamma);
VMR_API void vmr_sim_affine_stretch(vmr_sim *s, double ex, double ey);

/* Topology invariants: 3 neighbours and 3 cells per vertex, V = 2N, E = 3N,
 * edges consistent from both sides, positive areas summing to the box area.
 * Returns VMR_ERR_TOPOLOGY with a detail on failure. */
VMR_API int vmr_sim_check(vmr_sim *s);

/* Number of cells whose boundary crosses itself (two sides that do not share
 * a vertex intersect: a "bow-tie"). The model does not forbid such cells,
 * and vmr_sim_check accepts them; *first (may be NULL) receives the first
 * such cell, or -1. docs/physics.md gives how often they occur. */
VMR_API int vmr_sim_self_intersecting(vmr_sim *s, int *first);

/* Read-only views and counters. */
VMR_API int vmr_sim_ncells(const vmr_sim *s);
VMR_API int vmr_sim_nverts(const vmr_sim *s);
VMR_API int vmr_sim_nedges(const vmr_sim *s);
VMR_API const double *vmr_sim_x(const vmr_sim *s);
VMR_API const double *vmr_sim_y(const vmr_sim *s);
/* Move vertex v to (x, y) given in the frame of its current position (may be
 * outside the box: it is wrapped with the Lees-Edwards rule). */
VMR_API void vmr_sim_move_vertex(vmr_sim *s, int v, double x, double y);
VMR_API void vmr_sim_box(const vmr_sim *s, double *Lx, double *Ly, double *offset);
VMR_API long vmr_sim_step_count(const vmr_sim *s);
VMR_API double vmr_sim_time(const vmr_sim *s);
VMR_API double vmr_sim_strain(const vmr_sim *s);
VMR_API double vmr_sim_shear_rate(const vmr_sim *s);
VMR_API long vmr_sim_t1_count(const vmr_sim *s);
/* T1 attempts refused since the clock was last reset: an edge below the
 * threshold whose flip would leave a cell with fewer than 3 (or more than
 * VMR_MAX_SIDES) sides or join a cell to itself; counted once per step the
 * edge is found short. Saved with the state. */
VMR_API long vmr_sim_t1_refused(const vmr_sim *s);
VMR_API int vmr_sim_cell_species(const vmr_sim *s, int c);
/* Vertices of cell c in counter-clockwise order, unwrapped around the first
 * one: writes up to max points, returns the number of sides. */
VMR_API int vmr_sim_cell_polygon(vmr_sim *s, int c, double *px, double *py, int max);
VMR_API double vmr_sim_cell_area(vmr_sim *s, int c);
VMR_API double vmr_sim_cell_perimeter(vmr_sim *s, int c);
VMR_API double vmr_sim_cell_A0(const vmr_sim *s, int c);

/* Set the clock (step, time, strain, T1 counters) to zero, e.g. after
 * preparation, and the shear rate to shear.rate (rate control; the initial
 * rate of the feedback under stress control) or, under shear.mode =
 * oscillatory, to the rate of the step before step 0. The step is the counter
 * of the thermal noise: a run continued from a saved state must keep it (or
 * change the noise stream or seed), else it draws the same random numbers
 * again. */
VMR_API void vmr_sim_reset_clock(vmr_sim *s);

/* Save the state (geometry, topology, parameters, clock) atomically to path:
 * written to a temporary name, fsync'd and renamed; CRC32-checksummed. */
VMR_API int vmr_sim_save(const vmr_sim *s, const char *path);
/* Load a saved state; bad magic, version, size or checksum are refused. */
VMR_API int vmr_sim_load(const char *path, vmr_sim **out);
/* Serialise to / from memory (same format as the file). */
VMR_API int vmr_sim_serialize(const vmr_sim *s, unsigned char **buf, size_t *len);
VMR_API int vmr_sim_deserialize(const unsigned char *buf, size_t len, vmr_sim **out);

/* Scalar observables of the current state. */
typedef struct vmr_observables {
    double sigma_xx, sigma_xy, sigma_yy; /* tissue stress, the sim's convention */
    double energy;
    double mean_shape_index;             /* mean of P_i / sqrt(A0_i) */
    double mean_area, total_area;
} vmr_observables;

VMR_API void vmr_sim_observe(vmr_sim *s, vmr_observables *o);

/* Philox stream of the thermal noise (default 1; 2 is reserved). Runs that
 * must not share random numbers with an earlier run of the same seed and
 * steps (the hot preparation run, independent points of a flow curve) use
 * other streams. Saved with the state. */
VMR_API int vmr_sim_set_noise_stream(vmr_sim *s, uint32_t stream);
/* (The active draws use the stream ids of vmrheo/stream.h ORed with this
 * stream, so it must lie below VMR_STREAM_ACTIVE_MASK's lowest bit, 2^28.) */
VMR_API uint32_t vmr_sim_noise_stream(const vmr_sim *s);

/* Threads of the step: n >= 1 threads (0: one per CPU this process may run
 * on, capped at 64) share the loops over vertices, edges and cells of every
 * step and force evaluation of s (T1s stay serial). The results are bitwise
 * the same for every n (docs/performance.md "Both cores on one tissue"), so
 * the count is no parameter: not saved, not compared on resume; copied by
 * vmr_sim_copy. Tissues below 2048 vertices run serially whatever n, and
 * the step times itself on the threads and on one thread for a few steps
 * of every 512 and runs the others the faster way (a busy machine may not
 * give the second CPU). Returns VMR_ERR_INVALID for n < 0. The threads are
 * POSIX threads started at the first step that uses them; the child of a
 * fork starts its own. */
VMR_API int vmr_sim_set_threads(vmr_sim *s, int n);
/* The thread count of s: its own if set, else the process default. */
VMR_API int vmr_sim_threads(const vmr_sim *s);
/* The thread count of every simulation not given its own by
 * vmr_sim_set_threads (those the protocols create and load included); 1
 * until set, n as for vmr_sim_set_threads. Returns VMR_ERR_INVALID for n < 0. */
VMR_API int vmr_set_default_threads(int n);
VMR_API int vmr_default_threads(void);

/* A stop callback, polled before every step of vmr_sim_run and every FIRE
 * iteration of vmr_sim_minimize: when it returns nonzero they stop and return
 * VMR_ERR_INTERRUPTED (the state is consistent, between two steps). NULL
 * removes it. Not copied by vmr_sim_copy, not saved. */
VMR_API void vmr_sim_set_stop_callback(vmr_sim *s, int (*fn)(void *user), void *user);

/* Active state (docs/physics.md "Active tissues"): the polarity angles
 * theta_c of the cells (ABP; vmr_sim_ncells values) and the active forces
 * eta_i of the vertices (AOUP; x components of every vertex, then y
 * components: 2 vmr_sim_nverts values); NULL when the model is not that one.
 * Saved with the state, kept by copies. A pointer taken earlier stays
 * readable until vmr_sim_free, also after active.model changes (it then
 * holds the last values of that model). */
VMR_API const double *vmr_sim_polarity(const vmr_sim *s);
VMR_API const double *vmr_sim_active_eta(const vmr_sim *s);

/* Save with an attached metadata text (e.g. JSON: a checkpoint's run
 * progress); vmr_sim_load_meta returns it (malloc'd, NUL-terminated, or NULL
 * when the file has none). */
VMR_API int vmr_sim_save_meta(const vmr_sim *s, const char *path, const char *meta);
VMR_API int vmr_sim_load_meta(const char *path, vmr_sim **out, char **meta);

/* The integrator of s by name (the parameter dynamics.integrator, which
 * vmr_sim_create and vmr_sim_set_params apply and this sets; saved with the
 * state): today "euler_maruyama" (the default) only; an unknown name is
 * refused with VMR_ERR_INVALID and a detail listing the known ones. The
 * force terms: vmrheo/force.h and tissue.forces. */
VMR_API const char *vmr_sim_integrator_name(const vmr_sim *s);
VMR_API int vmr_sim_set_integrator(vmr_sim *s, const char *name);

#ifdef __cplusplus
}
#endif
#endif
