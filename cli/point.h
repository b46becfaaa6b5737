/* The program's side of steady-state points and flow curves
 * (vmrheo/point.h, vmrheo/flowcurve.h): observers of each point, plots,
 * and the [flowcurve] keys as the library's options. */
#ifndef VMR_CLI_POINT_H
#define VMR_CLI_POINT_H
#include <stdio.h>
#include "runcommon.h"
#include "observers.h"
#include "vmrheo/flowcurve.h"

/* The observers of the point that is running (histograms of its steady
 * state, in its directory): hooks of vmr_flowcurve_run and
 * vmr_sweep_point_run. */
typedef struct vmr_cli_point_ctx {
    const run_opts *o;
    int n;                  /* points of the flow curve (labels), 0: no label */
    const double *vals;
    const enum vmr_point_direction *dirs;
    int show_progress;
    vmr_cli_observers obs;
    int active;
    /* called by begin once the point's state is set (the flow curve's manifest) */
    void (*on_begin)(void *user);
    void *on_begin_user;
} vmr_cli_point_ctx;
int vmr_cli_point_begin(int index, const char *pdir, vmr_point_opts *po, void *user);
void vmr_cli_point_end(int index, const char *pdir, int status, const vmr_point_result *r, void *user);

/* Check a point's parameters before any work: 0, or VMR_EXIT_USAGE after a
 * message naming the command, the value and the key. */
int vmr_cli_point_check(const vmr_params *base, int control, double value, const char *cmd);
/* The [flowcurve] keys as the library's flow-curve options (values points
 * into c); meta is stored with every checkpoint. */
void vmr_cli_flowcurve_opts(const run_opts *o, const char *meta, vmr_flowcurve_opts *fo);
/* log-log plots of sigma and eta against gdot: base_sigma.{png,svg}, base_eta.{png,svg}. */
int vmr_cli_points_plot(const char *base, const vmr_point_result *r, int n, const char *title);
#endif
