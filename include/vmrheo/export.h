/* vmrheo: export of tissue configurations for other tools.
 *
 * VTK XML PolyData (.vtp, ASCII) for ParaView: one polygon per cell with its
 * own unwrapped copy of its vertices, cell fields as CellData. Plain text,
 * in the core library (libvmrheo). The HDF5 trajectories are in
 * vmrheo/trajectory.h (libvmrheo_output), included here for programs written
 * before the split. docs/pictures.md gives both layouts.
 */
#ifndef VMRHEO_EXPORT_H
#define VMRHEO_EXPORT_H

#include <stddef.h>
#include "vmrheo/status.h"
#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A named per-cell field (data holds vmr_sim_ncells values). Names are
 * non-empty, at most 63 bytes, without '/' and not "." or "..". */
typedef struct vmr_field {
    const char *name;
    const double *data; /* one per cell */
} vmr_field;

/* Write s as VTK XML PolyData to path (atomically), with nfields cell fields. */
VMR_API int vmr_sim_write_vtp(vmr_sim *s, const vmr_field *fields, int nfields, const char *path);

#ifdef __cplusplus
}
#endif

/* after the guard's definitions: trajectory.h includes this header back */
#include "vmrheo/trajectory.h"
#endif
