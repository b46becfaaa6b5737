/* vmrheo: HDF5 trajectories of tissue configurations, readable with h5py
 * (in libvmrheo_output; pkg-config vmrheo-output, CMake vmrheo::output).
 *
 * One group per frame. The file is written under PATH.partial and renamed
 * to PATH on vmr_traj_close, so a file under its final name is always
 * complete. docs/pictures.md gives the layout. The serial HDF5 library is
 * not thread-safe: use these functions from one thread at a time. A build
 * without HDF5 (VMR_WITH_HDF5=OFF) has them all fail with
 * VMR_ERR_UNSUPPORTED.
 */
#ifndef VMRHEO_TRAJECTORY_H
#define VMRHEO_TRAJECTORY_H

#include "vmrheo/status.h"
#include "vmrheo/sim.h"
#include "vmrheo/export.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vmr_traj vmr_traj;

/* Start an HDF5 trajectory: writes path.partial until vmr_traj_close renames it to path. */
VMR_API int vmr_traj_create(const char *path, vmr_traj **out);

/* Append the current state of s as the next frame, with nfields cell fields. */
VMR_API int vmr_traj_append(vmr_traj *t, vmr_sim *s, const vmr_field *fields, int nfields);

/* Number of frames appended so far. */
VMR_API int vmr_traj_frames(const vmr_traj *t);

/* Flush, fsync and rename to the final name; frees *t and sets it to NULL. */
VMR_API int vmr_traj_close(vmr_traj **t);

/* Close without keeping anything: the .partial file is removed; frees *t. */
VMR_API void vmr_traj_discard(vmr_traj **t);

/* Number of frames, cells and vertices of a closed trajectory file. */
VMR_API int vmr_traj_info(const char *path, int *nframes, int *ncells, int *nverts);

/* One frame read back from a trajectory; arrays are malloc'd. */
typedef struct vmr_traj_frame {
    int ncells, nverts;
    long step;
    double time, strain, shear_rate;
    double box[3];            /* Lx, Ly, Lees-Edwards offset */
    double *x, *y;            /* nverts vertex positions, as stored by the sim */
    int *cell_offsets;        /* ncells + 1 */
    int *cell_vertices;       /* cell_offsets[ncells] vertex ids, CCW per cell */
    double *polygon_x, *polygon_y; /* unwrapped polygons, same offsets */
    int *species;             /* ncells */
} vmr_traj_frame;

/* Read frame number frame (0-based) of the trajectory at path into *f. */
VMR_API int vmr_traj_read_frame(const char *path, int frame, vmr_traj_frame *f);

/* Read the cell field name of a frame into out (ncells values). */
VMR_API int vmr_traj_read_field(const char *path, int frame, const char *name, double *out, int ncells);

/* Free the arrays of f and zero it. */
VMR_API void vmr_traj_frame_free(vmr_traj_frame *f);

#ifdef __cplusplus
}
#endif
#endif
