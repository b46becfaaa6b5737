/* The per-cell fields of a tissue as the snapshot and export commands write
 * them: a picture coloured by one field, every field into VTP and HDF5.
 * the frames and trajectories of cli/observers.c use the same functions. */
#ifndef VMR_CLI_CELLFIELDS_H
#define VMR_CLI_CELLFIELDS_H
#include "vmrheo/export.h"
#include "vmrheo/observe.h"
#include "vmrheo/sim.h"

struct vmr_cli_config;

/* The cell classes of the configuration c (observe.* keys, the run's stress
 * convention). */
void vmr_cli_class_opts(const struct vmr_cli_config *c, vmr_class_opts *o);

/* Load the state file at path for snapshot and export: the class options
 * from c (defaults and --set overrides) under the stress convention the
 * state was run with. 0, or VMR_EXIT_USAGE after a message. */
int vmr_cli_cell_state_load(const char *path, struct vmr_cli_config *c, vmr_sim **s, vmr_class_opts *co);
/* PNG and/or SVG (formats: VMR_PICTURE_* or 0 for both) of s at BASE.png,
 * BASE.svg, cells coloured by the named field (NULL: plain; a *_class field
 * in two colours), width 0 and vmin = vmax = NaN for the defaults. A vmr_status. */
int vmr_cli_cell_picture(vmr_sim *s, const vmr_class_opts *co, const char *field, const char *base, int formats,
                         int width, double vmin, double vmax);
/* Every per-cell field of s (vmr_cell_field_name order): *fields points into
 * *store; free both. A vmr_status. */
int vmr_cli_cell_fields(vmr_sim *s, const vmr_class_opts *co, vmr_field **fields, double **store, int *nfields);
/* A one-frame HDF5 trajectory of s with the fields. A vmr_status. */
int vmr_cli_cell_fields_h5(vmr_sim *s, const vmr_field *fields, int nfields, const char *path);
/* The .vtp of s with the fields, less those the VTP writer adds itself
 * (species, area, perimeter). A vmr_status. */
int vmr_cli_cell_fields_vtp(vmr_sim *s, const vmr_field *fields, int nfields, const char *path);
#endif
