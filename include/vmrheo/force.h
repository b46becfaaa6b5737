/* vmrheo: force terms, the extension point of the energy.
 *
 * The tissue energy is a sum of force terms. A term is a table of functions
 * (vmr_force_term) registered under a unique name; a simulation holds a list
 * of active terms, chosen by name, and the state file records that list.
 * Built in: "area_perimeter" (H = sum_c KA (A_c - A0_c)^2 + KP (P_c - P0_c)^2,
 * always active by default), "line_tension" (H = Lambda sum_e l_e, active
 * when force_param[0] = tissue.line_tension is nonzero) and
 * "perimeter_contractility" (H = Gamma/2 sum_c P_c^2, active when
 * force_param[1] is nonzero) and "active" (the self-propulsion or active
 * Ornstein-Uhlenbeck force of active.model, on when the model is not none;
 * not conservative: no energy, no stress; docs/physics.md "Active tissues").
 * docs/architecture.md "How to add a force term" says what a term must give;
 * tests/test_forceterms.c checks every registered term against finite
 * differences of its own energy.
 */
#ifndef VMRHEO_FORCE_H
#define VMRHEO_FORCE_H

#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read-only view of the geometry of the last force evaluation, for a term's
 * hooks (vmr_sim_geometry). Edge e joins ea[e] -> eb[e], its vector across
 * the Lees-Edwards images is (ex[e], ey[e]), length el[e], 1/length eil[e];
 * cell ecl[e] lies on its left, ecr[e] on its right. Cell c has cn[c] sides,
 * listed counter-clockwise from c * VMR_MAX_SIDES in cse (edge) and css
 * (+1: traversed ea->eb, -1: reversed). Vertex v has three outgoing
 * half-edges vhe[3v+k] with sign vhs[3v+k] (the outgoing vector is
 * vhs * (ex, ey)). fx, fy are the forces being summed: add_forces adds to
 * them. The view is valid during the hook that took it: a step that
 * renumbers the mesh (dynamics.renumber_every) moves these arrays (only
 * vmr_sim_x and vmr_sim_y keep their place). */
typedef struct vmr_geometry {
    int nv, ne, nc;
    double Lx, Ly, off;
    const double *x, *y;
    const int *ea, *eb, *ecl, *ecr;
    const double *ex, *ey, *el, *eil;
    const int *cn, *cse;
    const double *css;
    const int *vhe;
    const double *vhs;
    const double *area, *perim;
    double *fx, *fy;
} vmr_geometry;

/* A force term. Every hook reads the geometry of the current evaluation
 * (vmr_sim_geometry, or the internals for a built-in term) and the
 * parameters (vmr_sim_params); none may change the tissue.
 *   add_forces:      add -dE/dr to the force arrays
 *   energy:          the term's energy E
 *   add_virial:      add the term's virial sums: vir_t[0..2] += sum_e T_e l_e (x) l_e / |l_e|
 *                    (xx, xy, yy; only xy when shear_only) for edge tensions T_e = dE/dl_e, and,
 *                    unless shear_only, *vir_p += the isotropic part (sum_c Pi_c A_c for a
 *                    pressure -Pi_c = dE/dA_c); the tissue stress is (vir_p I + f vir_t) / A,
 *                    f = 1 (virial convention) or 1/2 (paper)
 *   add_cell_stress: add the term's stress of each cell, 3 numbers {xx, xy, yy} per cell, such
 *                    that sum_c A_c sigma_c / sum_c A_c is the term's tissue stress in that
 *                    convention (an edge's tension is shared by its two cells: all of it to
 *                    each in the virial convention, half in the paper convention)
 *   check:           NULL, or refuse parameters the term cannot use (return vmr_status,
 *                    detail naming the key)
 *   enabled:         NULL (active only when chosen by name), or whether the parameters switch
 *                    the term on: such terms make up the default list, in registry order */
typedef struct vmr_force_term {
    const char *name;
    void (*add_forces)(vmr_sim *s);
    double (*energy)(vmr_sim *s);
    void (*add_virial)(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p);
    void (*add_cell_stress)(vmr_sim *s, int convention, double *sigma);
    int (*check)(const vmr_params *p);
    int (*enabled)(const vmr_params *p);
} vmr_force_term;

/* Most terms registered and active at once. */
#define VMR_MAX_FORCE_TERMS 16
/* Longest term name. */
#define VMR_FORCE_NAME_MAX 31

/* Register a term from outside the library (the table must outlive every
 * simulation using it). Refused: a missing hook (all of add_forces, energy,
 * add_virial, add_cell_stress are required), an empty, too long or
 * duplicate name (letters, digits, '_' only), a full registry. Not
 * thread-safe: register before creating simulations. */
VMR_API int vmr_force_term_register(const vmr_force_term *t);
/* Registered terms: count, the i-th in registry order, lookup by name (NULL if unknown). */
VMR_API int vmr_force_term_count(void);
VMR_API const vmr_force_term *vmr_force_term_at(int i);
VMR_API const vmr_force_term *vmr_force_term_find(const char *name);

/* Set the active terms of s by name: a comma-separated list ("area_perimeter,line_tension"),
 * each registered, none twice; they are summed in this order. An unknown name is refused with
 * VMR_ERR_INVALID and a detail listing the known names; s is then unchanged. vmr_sim_create
 * starts from the default list (the terms whose enabled hook is true); vmr_sim_set_params
 * re-applies the enabled hooks (a term with one follows its parameters, a term without stays).
 * The list is also the parameter tissue.forces (vmr_params.forces, set here): a non-empty
 * tissue.forces given to vmr_sim_create or vmr_sim_set_params chooses the list the same way. */
VMR_API int vmr_sim_set_force_terms(vmr_sim *s, const char *names);
/* The active terms as a comma-separated list into buf (size n); returns its length. */
VMR_API int vmr_sim_force_terms(const vmr_sim *s, char *buf, size_t n);

/* The geometry of the current positions (computed if stale), for a term's hooks. */
VMR_API void vmr_sim_geometry(vmr_sim *s, vmr_geometry *g);

#ifdef __cplusplus
}
#endif
#endif
