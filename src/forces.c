/* The force-term registry, the active list of a simulation and the sums over
 * it (forces, energy, virial, per-cell stress).
 *
 * Built-in terms are listed in `builtin` below (adding one is its own file,
 * two lines here and its configuration key, docs/architecture.md "How to
 * add a force term");
 * terms from outside the library are appended by vmr_force_term_register.
 * A simulation sums its active terms in list order, so the list is part of
 * its state (saved as the record "terms").
 */
#include <stdio.h>
#include <string.h>
#include "param_table.h"
#include "parallel.h"

/* The built-in terms, each in its own file src/force_NAME.c; the order of
 * the table is the summation order. */
VMR_INTERNAL extern const vmr_force_term vmr_force_area_perimeter;
VMR_INTERNAL extern const vmr_force_term vmr_force_line_tension;
VMR_INTERNAL extern const vmr_force_term vmr_force_perimeter_contractility;
VMR_INTERNAL extern const vmr_force_term vmr_force_active;
static const vmr_force_term *const builtin[] = {
    &vmr_force_area_perimeter,
    &vmr_force_line_tension,
    &vmr_force_perimeter_contractility,
    &vmr_force_active, /* src/active.c: not conservative, last so the passive sums keep their bits */
};
#define NBUILTIN ((int)(sizeof builtin / sizeof builtin[0]))

/* Registered from outside, after the built-in terms. */
static const vmr_force_term *extra[VMR_MAX_FORCE_TERMS];
static int nextra;

int vmr_force_term_count(void) { return NBUILTIN + nextra; }

const vmr_force_term *vmr_force_term_at(int i)
{
    if (i < 0 || i >= NBUILTIN + nextra)
        return NULL;
    return i < NBUILTIN ? builtin[i] : extra[i - NBUILTIN];
}

const vmr_force_term *vmr_force_term_find(const char *name)
{
    for (int i = 0; name && i < vmr_force_term_count(); i++)
        if (strcmp(vmr_force_term_at(i)->name, name) == 0)
            return vmr_force_term_at(i);
    return NULL;
}

static int valid_name(const char *n)
{
    size_t len = n ? strlen(n) : 0;
    if (len == 0 || len > VMR_FORCE_NAME_MAX)
        return 0;
    for (size_t i = 0; i < len; i++)
        if (!((n[i] >= 'a' && n[i] <= 'z') || (n[i] >= 'A' && n[i] <= 'Z') || (n[i] >= '0' && n[i] <= '9') ||
              n[i] == '_'))
            return 0;
    return 1;
}

int vmr_force_term_register(const vmr_force_term *t)
{
    vmr_clear_error();
    if (!t || !valid_name(t->name))
        return vmr_fail(VMR_ERR_INVALID, "force term name must be 1 to %d letters, digits or '_' (got '%s')",
                        VMR_FORCE_NAME_MAX, t && t->name ? t->name : "");
    if (!t->add_forces || !t->energy || !t->add_virial || !t->add_cell_stress)
        return vmr_fail(VMR_ERR_INVALID, "force term '%s' lacks a hook (add_forces, energy, add_virial and "
                        "add_cell_stress are required)", t->name);
    if (vmr_force_term_find(t->name))
        return vmr_fail(VMR_ERR_INVALID, "force term '%s' is already registered", t->name);
    if (NBUILTIN + nextra >= VMR_MAX_FORCE_TERMS)
        return vmr_fail(VMR_ERR_INVALID, "force term registry full (%d terms)", VMR_MAX_FORCE_TERMS);
    extra[nextra++] = t;
    return VMR_OK;
}

int vmr_force_params_check(const vmr_params *p)
{
    for (int i = 0; i < vmr_force_term_count(); i++) {
        const vmr_force_term *t = vmr_force_term_at(i);
        if (t->check) {
            int st = t->check(p);
            if (st)
                return st;
        }
    }
    return VMR_OK;
}

void vmr_force_default_terms(struct vmr_sim *s)
{
    s->nterms = 0;
    for (int i = 0; i < vmr_force_term_count(); i++) {
        const vmr_force_term *t = vmr_force_term_at(i);
        if (t->enabled && t->enabled(&s->p))
            s->terms[s->nterms++] = t;
    }
}

void vmr_force_update_terms(struct vmr_sim *s)
{
    const vmr_force_term *named[VMR_MAX_FORCE_TERMS];
    int nn = 0;
    for (int i = 0; i < s->nterms; i++)
        if (!s->terms[i]->enabled)
            named[nn++] = s->terms[i];
    vmr_force_default_terms(s);
    for (int i = 0; i < nn; i++)
        s->terms[s->nterms++] = named[i];
}

static void known_names(char *buf, size_t n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int i = 0; i < vmr_force_term_count() && len < n; i++)
        len += (size_t)snprintf(buf + len, n - len, "%s%s", i ? ", " : "", vmr_force_term_at(i)->name);
}

int vmr_force_parse_terms(const char *names, const vmr_force_term **list, int *nout)
{
    int n = 0;
    *nout = 0;
    const char *p = names ? names : "";
    for (;;) {
        while (*p == ' ')
            p++;
        size_t len = strcspn(p, ", ");
        if (len > 0) {
            char name[VMR_FORCE_NAME_MAX + 2];
            snprintf(name, sizeof name, "%.*s", (int)(len > VMR_FORCE_NAME_MAX ? VMR_FORCE_NAME_MAX + 1 : len), p);
            const vmr_force_term *t = vmr_force_term_find(name);
            if (!t) {
                char known[512];
                known_names(known, sizeof known);
                return vmr_fail(VMR_ERR_INVALID, "unknown force term '%.*s' (known: %s)", (int)len, p, known);
            }
            for (int i = 0; i < n; i++)
                if (list[i] == t)
                    return vmr_fail(VMR_ERR_INVALID, "force term '%s' listed twice", name);
            if (n >= VMR_MAX_FORCE_TERMS)
                return vmr_fail(VMR_ERR_INVALID, "more than %d force terms", VMR_MAX_FORCE_TERMS);
            list[n++] = t;
        }
        p += len;
        while (*p == ' ')
            p++;
        if (*p != ',')
            break;
        p++;
    }
    if (*p != '\0')
        return vmr_fail(VMR_ERR_INVALID, "force term list '%s' is not a comma-separated list of names", names);
    if (n == 0)
        return vmr_fail(VMR_ERR_INVALID, "empty force term list");
    *nout = n;
    return VMR_OK;
}

/* Set the list without marking it chosen (the state file's record "terms"). */
int vmr_force_set_terms(struct vmr_sim *s, const char *names)
{
    const vmr_force_term *list[VMR_MAX_FORCE_TERMS];
    int n;
    int st = vmr_force_parse_terms(names, list, &n);
    if (st)
        return st;
    memcpy(s->terms, list, (size_t)n * sizeof *list);
    s->nterms = n;
    return VMR_OK;
}

int vmr_sim_set_force_terms(vmr_sim *s, const char *names)
{
    vmr_clear_error();
    const vmr_force_term *old[VMR_MAX_FORCE_TERMS];
    int nold = s->nterms;
    memcpy(old, s->terms, (size_t)nold * sizeof *old);
    int st = vmr_force_set_terms(s, names);
    if (st)
        return st;
    /* chosen by name: the parameters say so (tissue.forces), and the state file records it */
    char buf[VMR_PARAMS_NAMES_SIZE] = {0}; /* zeros after the text: params compare as bytes */
    vmr_sim_force_terms(s, buf, sizeof buf);
    vmr_params p = s->p;
    memcpy(p.forces, buf, sizeof buf);
    /* the terms' checks of the new list (an active model needs the term active), else s is unchanged */
    st = vmr_force_params_check(&p);
    if (st) {
        memcpy(s->terms, old, (size_t)nold * sizeof *old);
        s->nterms = nold;
        return st;
    }
    memcpy(s->p.forces, buf, sizeof buf);
    return VMR_OK;
}

int vmr_sim_force_terms(const vmr_sim *s, char *buf, size_t n)
{
    size_t len = 0;
    if (n)
        buf[0] = '\0';
    for (int i = 0; i < s->nterms; i++) {
        int w = snprintf(n > len ? buf + len : NULL, n > len ? n - len : 0, "%s%s", i ? "," : "", s->terms[i]->name);
        len += (size_t)w;
    }
    return (int)len;
}

void vmr_sim_geometry(vmr_sim *s, vmr_geometry *g)
{
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    vmr_mesh *m = &s->m;
    *g = (vmr_geometry){m->nv, m->ne, m->nc, m->Lx, m->Ly, m->off, m->x, m->y, m->ea, m->eb, m->ecl, m->ecr,
                        m->ex, m->ey, m->el, m->eil, m->cn, m->cse, m->css, m->vhe, m->vhs, m->area, m->perim,
                        m->fx, m->fy};
}

/* Virial sums of every active term, from the last force evaluation (vir_p
 * only when the whole tensor is asked for). */
void vmr_sim_virial(struct vmr_sim *s, int shear_only)
{
    s->vir_t[0] = s->vir_t[1] = s->vir_t[2] = 0.0;
    s->vir_p = 0.0;
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_virial(s, shear_only, s->vir_t, &s->vir_p);
}

/* Energy of every active term, from the last force evaluation. */
double vmr_sim_terms_energy(struct vmr_sim *s)
{
    double e = 0.0;
    for (int i = 0; i < s->nterms; i++)
        e += s->terms[i]->energy(s);
    return e;
}

static void zero_forces_part(void *ctx, int part, int lo, int hi)
{
    (void)part;
    vmr_mesh *m = ctx;
    memset(m->fx + lo, 0, (size_t)(hi - lo) * sizeof *m->fx);
    memset(m->fy + lo, 0, (size_t)(hi - lo) * sizeof *m->fy);
}

/* Forces stage of the pipeline: geometry, then every active term (the
 * zeroing and the built-in area-perimeter term on the step's threads). */
void vmr_sim_compute_forces(struct vmr_sim *s)
{
    vmr_mesh *m = &s->m;
    if (!s->geom_fresh)
        vmr_energy_geometry(s);
    /* the built-in area-perimeter term first writes the forces itself
     * (0.0 + F, the same bits), which saves a pass over memory */
    s->forces_assign = s->nterms > 0 && s->terms[0] == &vmr_force_area_perimeter;
    if (!s->forces_assign)
        vmr_par_for(s, m->nv, 8, zero_forces_part, m);
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_forces(s);
}

/* Per-cell stress: the sum of every active term's contribution. */
void vmr_sim_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    vmr_sim_compute_forces(s);
    memset(sigma, 0, (size_t)s->m.nc * 3 * sizeof *sigma);
    for (int i = 0; i < s->nterms; i++)
        s->terms[i]->add_cell_stress(s, convention, sigma);
}
