/* Observers of runs and flow-curve points: P(sigma_i) and orientation
 * histograms over the steady state, pictures every given strain, HDF5
 * frames; and the snapshot and export commands. */
#ifndef VMR_CLI_OBSERVERS_H
#define VMR_CLI_OBSERVERS_H
#include "runcommon.h"
#include "vmrheo/observe.h"
#include "cellfields.h" /* vmr_cli_class_opts */

typedef struct vmr_cli_observers {
    vmr_class_opts classes;
    vmr_hist *hist;          /* P(sigma_i), from from_strain on */
    vmr_orient_hist *orient; /* orientation and mean aspect ratio, from from_strain on */
    double from_strain;
    double frame_strain;     /* 0: no frames */
    int frame_field;         /* -1: plain */
    long next_frame;         /* index of the next frame */
    long traj_every;         /* 0: no trajectory */
    int traj_format;         /* VMR_TRAJ_H5, VMR_TRAJ_VTP or VMR_TRAJ_BOTH (observe.trajectory_format) */
    const char *dir;
    vmr_segment_hooks hooks;
} vmr_cli_observers;

/* Set up the observers of a run or point in dir (frames and trajectory
 * only when with_frames); 0 or an exit status. */
int vmr_cli_observers_init(vmr_cli_observers *ob, const vmr_cli_config *c, const char *dir, double from_strain,
                           int with_frames);
/* Write stress_hist.csv, orientation.csv and their plots into the directory. */
int vmr_cli_observers_write(vmr_cli_observers *ob, const char *title);
void vmr_cli_observers_free(vmr_cli_observers *ob);

int vmr_cli_snapshot(int argc, char **argv);
int vmr_cli_export(int argc, char **argv);
#endif
