/* One steady-state point of a flow curve or a sweep: shear at a fixed rate
 * or stress, then average the time series (vmrheo/steady.h). */
#ifndef VMR_CLI_POINT_H
#define VMR_CLI_POINT_H
#include <stdint.h>
#include <stdio.h>
#include "runcommon.h"

typedef struct vmr_point_result {
    int control;            /* 0 rate, 1 stress */
    char direction[8];      /* up, down or "" */
    double target;          /* imposed rate or stress */
    double sigma, sigma_err, gdot, gdot_err, eta, eta_err;
    double strain;          /* strain of the whole point */
    long steps;
    int steady, reason, n_blocks;
    int plateau;            /* the blocking error reached a plateau (else it is a lower bound) */
    double drift;           /* largest drift statistic of the averaged series */
    double t1_rate;         /* T1 events per cell per unit time */
    double fsolid_p, fsolid_p_err; /* fraction of solid-like cells by perimeter, steady average */
    double fsolid_s, fsolid_s_err; /* ... by stress */
    double p0, T;
    uint64_t seed;
    long checks, bowtie_checks; /* invariant checks of the last invocation, those that saw
                                 * self-intersecting cells (-1: not recorded, older result.json) */
    long t1_refused;        /* T1 flips refused over the point (a cell would keep < 3 sides);
                             * -1: not recorded (older result.json) */
    int prep_converged;     /* the minimisation of the starting state converged: 1, 0, -1 unknown
                             * (a state that does not record it, older result.json) */
} vmr_point_result;

/* The parameters of one point: p with the control (0 rate, 1 stress) and its value. */
void vmr_cli_point_params(vmr_params *p, int control, double value);
/* Check a point's parameters (base with the control value) before any work,
 * so that a flow curve or sweep is not refused at its last point: 0, or 2
 * after a message naming the command, the value and the key. */
int vmr_cli_point_check(const vmr_params *base, int control, double value, const char *cmd);
/* Shear *s in pdir at one control value (resume: from pdir's checkpoint,
 * *s is then replaced) and average it; returns an exit status. */
int vmr_cli_point_run(vmr_sim **s, const char *pdir, const run_opts *o, int control, double value, int resume,
                      const char *label, vmr_point_result *r);
int vmr_cli_point_write(const char *path, const vmr_point_result *r);
int vmr_cli_point_read(const char *path, vmr_point_result *r);
/* Largest relative error of a point's measured response (the rate under
 * stress control, the stress under rate control) for which the point counts
 * as precise: column `precise` of flowcurve.csv and sweep.csv (docs/formats.md). */
#define VMR_CLI_PRECISE_REL 0.2
/* 1 when the response's error is at most VMR_CLI_PRECISE_REL of its value. */
int vmr_cli_point_precise(const vmr_point_result *r);
/* CSV of results, written atomically to path. */
int vmr_cli_points_csv(const char *path, const vmr_point_result *r, int n);
/* log-log plots of sigma and eta against gdot: base_sigma.{png,svg}, base_eta.{png,svg}. */
int vmr_cli_points_plot(const char *base, const vmr_point_result *r, int n, const char *title);
/* Control values of [flowcurve] in the order they are run, with their ramp
 * direction ("up"/"down"); returns how many. */
int vmr_cli_flowcurve_values(const vmr_cli_config *c, double *vals, char (*dir)[8], int max);
#endif
