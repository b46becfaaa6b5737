/* The parameter table's internal side: the registry checks of the name
 * parameters and the step that applies them to a simulation. */
#ifndef VMRHEO_PARAM_TABLE_H
#define VMRHEO_PARAM_TABLE_H

#include "core.h"

/* forces.c: parse a comma-separated list of registered force term names
 * into list (at most VMR_MAX_FORCE_TERMS): 0, or VMR_ERR_INVALID with a
 * detail ("unknown force term 'x' (known: ...)", a name twice, empty). */
VMR_INTERNAL int vmr_force_parse_terms(const char *names, const vmr_force_term **list, int *n);
/* forces.c: set the active terms of s from such a list, leaving s->p.forces */
VMR_INTERNAL int vmr_force_set_terms(struct vmr_sim *s, const char *names);
/* integrator.c: "unknown integrator 'x' (known: ...)" unless name is registered */
VMR_INTERNAL int vmr_integrator_check_name(const char *name);
/* params.c: make the integrator and the force terms of s follow s->p
 * (dynamics.integrator, tissue.forces; "" keeps the integrator, and lets
 * the terms follow their parameters); fresh: s was just created */
VMR_INTERNAL int vmr_params_apply_names(struct vmr_sim *s, int fresh);

#endif
