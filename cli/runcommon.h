/* Pieces shared by the commands that prepare and shear tissues
 * (run, prepare, flowcurve, sweep). */
#ifndef VMR_CLI_RUNCOMMON_H
#define VMR_CLI_RUNCOMMON_H
#include <stdio.h>
#include <cjson/cJSON.h>
#include "config.h"
#include "segment.h"
#include "vmrheo/prepare.h"
#include "vmrheo/point.h"
#include "vmrheo/rheometer.h"

/* Most --set options of one command. */
#define VMR_CLI_MAX_SETS 512

typedef struct {
    vmr_cli_config cfg;
    const char *config_path;
    const char *out;
    const char *from;
    const char *resume;
    int quiet;
    int force; /* --force: delete vmrheo's earlier outputs in out first */
    int workers; /* --workers K (sweep), -1 when not given */
    int nsets;   /* the --set overrides, in the order given */
    const char *sets[VMR_CLI_MAX_SETS];
    int argc;
    char **argv;
} run_opts;

/* Options a command accepts besides [CONFIG] --set --out --force --quiet --help. */
enum { VMR_CLI_OPT_FROM = 1, VMR_CLI_OPT_RESUME = 2, VMR_CLI_OPT_WORKERS = 4 };

/* What the preparation did (vmrheo/prepare.h), for prepare.json and run.json. */
typedef vmr_prepare_stats prep_info;

/* [CONFIG] --set --out --force --quiet --help and the options of allow (an
 * OR of VMR_CLI_OPT_*) with getopt_long; -1 when the command should go on,
 * else its exit status. help prints the command's usage (NULL: the run /
 * prepare text). */
int vmr_cli_opts_parse(int argc, char **argv, run_opts *o, int allow, void (*help)(void));
/* Apply CONFIG and the --set overrides over o->cfg and validate. */
int vmr_cli_opts_resolve(run_opts *o);
void vmr_cli_run_help(FILE *f, const char *cmd);
/* Create and lock the output directory and apply the previous-outputs rule
 * (cli/outdir.h: mode VMR_OUTDIR_NEW, _RESUME or _CONTINUE with the
 * command's own names); 0 or an exit status. */
int vmr_cli_open_out(const run_opts *o, int mode, const char *const *own);
/* Start a production run from s (vmr_prepare_start_run: the configuration's
 * parameters, the clock at 0, VMR_STREAM_RUN); 0 or a vmr_status, reported. */
int vmr_cli_sim_start(vmr_sim *s, const vmr_params *p);
/* Load --from STATE, check tissue.N and start it (0 or an exit status). */
int vmr_cli_load_from(const run_opts *o, vmr_sim **out);
/* The [prepare] keys as the library's preparation options. */
void vmr_cli_prepare_opts(const vmr_cli_config *c, vmr_prepare_opts *po);
/* The preparation protocol (vmr_prepare) with the configuration's options,
 * its messages printed: 0 or a vmr_status. */
int vmr_cli_prepare_sim(const run_opts *o, vmr_sim **out, prep_info *pi);
/* Refuse to start from s when its preparation did not converge, unless
 * prepare.allow_unconverged = 1 (then a warning): 0 or VMR_EXIT_USAGE. */
int vmr_cli_check_prepared(const run_opts *o, const vmr_sim *s, const char *what);
/* The starting state of a command that keeps it as DIR's prepared.state (prep):
 * that file when an earlier invocation wrote it (*loaded = 1), else --from or
 * a fresh preparation (*fresh = 1, pi filled when not NULL), saved to prep;
 * then vmr_cli_check_prepared. loaded and fresh may be NULL. Returns 0 or an
 * exit status (messages printed). */
int vmr_cli_starting_state(const run_opts *o, const char *prep, vmr_sim **base, prep_info *pi, int *loaded,
                           int *fresh);
/* Whether the JSON manifest at path (flowcurve.json, run.json, ...) was
 * written for cfgtext (its "config_text") and, when command is not NULL, by
 * that command (its "command"): 0 no such file, 1 the same, -1 another or
 * unreadable. */
int vmr_cli_same_config(const char *path, const char *cfgtext, const char *command);
/* The [startup], [creep] and [step_strain] keys onto the library's options
 * with the segment seg (the value itself, rate, sigma0 or gamma0, is the
 * caller's): one mapping for the commands and the sweep's rows. */
void vmr_cli_startup_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_startup_opts *so);
void vmr_cli_creep_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_creep_opts *co);
void vmr_cli_step_strain_opts(const vmr_cli_config *c, const vmr_segment_opts *seg, vmr_step_strain_opts *so);
/* Before any work: each phase of a test at value (start-up, reversal: the
 * rate; creep, step strain: unused) lasts at least one step of p->dt, as the
 * library counts them (vmr_*_run refuses it only after the preparation):
 * VMR_EXIT_OK, or VMR_EXIT_USAGE after a message that names the key. */
int vmr_cli_creep_length_check(const vmr_cli_config *c, const vmr_params *p, const char *cmd);
int vmr_cli_startup_length_check(const vmr_cli_config *c, const vmr_params *p, double rate, const char *cmd);
int vmr_cli_step_strain_length_check(const vmr_cli_config *c, const vmr_params *p, const char *cmd);
int vmr_cli_reversal_length_check(const vmr_cli_config *c, const vmr_params *p, double rate, const char *cmd);
cJSON *vmr_cli_json_header(const run_opts *o, const char *command);
void vmr_cli_add_prep_json(cJSON *root, const prep_info *pi);
/* Write a JSON document atomically (0 or a vmr_status). */
int vmr_cli_write_json(const char *path, cJSON *root);
/* The [run] keys as the library's segment options, meta stored with every
 * checkpoint. */
/* The tissue keys on which the state of --from and the configuration differ
 * (set by vmr_cli_load_from; NULL when none), for run.json. */
const cJSON *vmr_cli_from_changes(void);
/* 1 while the preparation of run / prepare should stop at SIGINT / SIGTERM
 * (exit 130, nothing saved); 0: the segment after it stops with a checkpoint. */
extern int vmr_cli_prep_stops_on_signal;
vmr_segment_opts vmr_cli_segment_opts(const run_opts *o, const char *meta);
/* The progress line is shown: not --quiet and stderr is a terminal. */
int vmr_cli_show_progress(const run_opts *o);
/* The [flowcurve] point keys (control, length, averaging) as the library's
 * point options for the control value (segment options of the run's keys). */
void vmr_cli_point_opts(const run_opts *o, double value, const char *meta, vmr_point_opts *po);
#endif
