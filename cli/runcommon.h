/* Pieces shared by the commands that prepare and shear tissues
 * (run, prepare, flowcurve, sweep). */
#ifndef VMR_CLI_RUNCOMMON_H
#define VMR_CLI_RUNCOMMON_H
#include <stdio.h>
#include <cjson/cJSON.h>
#include "config.h"
#include "segment.h"

typedef struct {
    vmr_cli_config cfg;
    const char *config_path;
    const char *out;
    const char *from;
    const char *resume;
    int quiet;
    int force; /* --force: delete vmrheo's earlier outputs in out first */
    int argc;
    char **argv;
} run_opts;

typedef struct {
    long hot_steps, fire_iterations;
    int converged;
    double max_force, energy, wall;
    long t1_events;
    /* the minimisation alone (vmr_minimize_stats) */
    long fire_t1_events, fire_t1_refused;
    int fire_rounds, short_edges, fourfold;
    double max_force_vertex; /* max |F| over single vertices (a fourfold vertex's pair carries its edge's tension) */
} prep_info;

/* [CONFIG] --set --out --from --resume --force --quiet --help; -1 when the command
 * should go on, else its exit status. allow_from also allows --resume. */
int vmr_cli_opts_parse(int argc, char **argv, run_opts *o, int allow_from);
/* Apply CONFIG and the --set overrides over o->cfg and validate. */
int vmr_cli_opts_resolve(run_opts *o);
void vmr_cli_run_help(FILE *f, const char *cmd);
/* Create and lock the output directory and apply the previous-outputs rule
 * (cli/outdir.h: mode VMR_OUTDIR_NEW, _RESUME or _CONTINUE with the
 * command's own names); 0 or an exit status. */
int vmr_cli_open_out(const run_opts *o, int mode, const char *const *own);
/* Start a production run from s: the configuration's parameters, the clock
 * at 0 and noise stream 1 (0 or a vmr_status, reported). */
int vmr_cli_sim_start(vmr_sim *s, const vmr_params *p);
/* Load --from STATE, check tissue.N and start it (0 or an exit status). */
int vmr_cli_load_from(const run_opts *o, vmr_sim **out);
/* The preparation protocol: tessellation, hot run, quench, FIRE. */
int vmr_cli_prepare_sim(const run_opts *o, vmr_sim **out, prep_info *pi);
/* Refuse to start from s when its preparation did not converge, unless
 * prepare.allow_unconverged = 1 (then a warning): 0 or VMR_EXIT_USAGE. */
int vmr_cli_check_prepared(const run_opts *o, const vmr_sim *s, const char *what);
cJSON *vmr_cli_json_header(const run_opts *o, const char *command);
void vmr_cli_add_prep_json(cJSON *root, const prep_info *pi);
/* Write a JSON document atomically (0 or a vmr_status). */
int vmr_cli_write_json(const char *path, cJSON *root);
vmr_segment_opts vmr_cli_segment_opts(const run_opts *o, const char *meta);
#endif
