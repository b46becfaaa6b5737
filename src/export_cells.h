/* Shared pieces of the export formats (VTP in libvmrheo, HDF5 trajectories
 * in libvmrheo_output): not installed. */
#ifndef VMRHEO_EXPORT_CELLS_H
#define VMRHEO_EXPORT_CELLS_H

#include "internal.h"
#include "vmrheo/export.h"

#define VMR_EXPORT_FIELD_NAME_MAX 63

/* Vertex ids of every cell, CCW, in the order of vmr_sim_cell_polygon:
 * offsets (N + 1) and ids, both malloc'd. */
VMR_PRIVATE_API int vmr_export_cell_lists(vmr_sim *s, int **offsets, int **verts);
/* Unwrapped polygons of all cells, flattened with the offsets above (malloc'd). */
VMR_PRIVATE_API int vmr_export_cell_polygons(vmr_sim *s, const int *off, double **px, double **py);
/* Check field names and data (vtp: the built-in VTP names are reserved). */
VMR_PRIVATE_API int vmr_export_check_fields(const vmr_field *fields, int nfields, int vtp);

#endif
