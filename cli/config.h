/* Run configuration of the CLI: every key of the INI file, with defaults. */
#ifndef VMR_CLI_CONFIG_H
#define VMR_CLI_CONFIG_H

#include <stdio.h>
#include "vmrheo/sim.h"
#include "vmrheo/params.h"
#include "vmrheo/observe.h"
#include "vmrheo/relax.h"

#define VMR_CLI_MAXLIST 64

/* Choices of the program's own keys (the values the configuration maps the
 * names to; the physics keys' choices are the library's enums). */
enum vmr_cli_ramp { VMR_RAMP_UP = 0, VMR_RAMP_DOWN = 1, VMR_RAMP_UPDOWN = 2 };        /* flowcurve.ramp */
enum vmr_cli_start { VMR_START_PREVIOUS = 0, VMR_START_PREPARED = 1 };               /* flowcurve.start */
enum vmr_cli_sweep_protocol { VMR_SWEEP_STEADY = 0, VMR_SWEEP_OSCILLATE = 1, VMR_SWEEP_STARTUP = 2, VMR_SWEEP_CREEP = 3,
                               VMR_SWEEP_STEP_STRAIN = 4 };        /* sweep.protocol */
enum vmr_cli_traj_format { VMR_TRAJ_H5 = 0, VMR_TRAJ_VTP = 1, VMR_TRAJ_BOTH = 2 };   /* observe.trajectory_format */
enum vmr_cli_frame_field {                                                          /* observe.frame_field */
    VMR_FRAME_NONE = -1,
    VMR_FRAME_ASPECT_RATIO = 0,
    VMR_FRAME_PERIMETER_CLASS,
    VMR_FRAME_STRESS_CLASS,
    VMR_FRAME_SHAPE_INDEX,
    VMR_FRAME_SIGMA_XY,
    VMR_FRAME_SPECIES
};

typedef struct vmr_cli_list {
    int n;
    double v[VMR_CLI_MAXLIST];
} vmr_cli_list;

typedef struct vmr_cli_config {
    vmr_params p;
    /* [prepare] */
    double T_hot, time_hot, force_tol;
    long max_iter;
    int prep_minimizer; /* VMR_MIN_FIRE, VMR_MIN_FIRE2 */
    int prep_t1_max_per_edge, prep_t1_rounds, prep_allow_unconverged;
    /* [run] */
    long steps;
    double strain;
    long output_every;
    double progress_every; /* seconds between progress lines */
    long checkpoint_every; /* steps between checkpoints (0: none) */
    double checkpoint_wall; /* seconds between checkpoints (0: none) */
    long check_every;       /* steps between invariant checks (0: none) */
    int threads;            /* threads of the step of one tissue (0: every usable CPU); not in the config text */
    /* [flowcurve] */
    int fc_control;         /* VMR_SHEAR_RATE or VMR_SHEAR_STRESS */
    vmr_cli_list fc_values;
    double fc_min, fc_max;
    int fc_points;
    int fc_start;           /* enum vmr_cli_start */
    int fc_ramp;            /* enum vmr_cli_ramp */
    double fc_point_strain;
    long fc_point_steps;
    double fc_transient;
    int fc_min_blocks;
    double fc_drift;
    double fc_target_rel_err, fc_min_point_strain, fc_stop_confidence;
    int fc_workers;
    /* [oscillate] (vmrheo oscillate; docs/protocols.md "Oscillatory shear") */
    int os_control;         /* VMR_SHEAR_OSCILLATORY (strain) or VMR_SHEAR_OSC_STRESS (stress) */
    int os_cycles, os_transient, os_samples, os_harmonics;
    vmr_cli_list os_amplitudes, os_frequencies;
    /* [relax] */
    vmr_cli_list rx_p0;
    int rx_runs;
    double rx_time, rx_equilibrate, rx_cutoff;
    long rx_sample_every;
    int rx_samples, rx_centre /* VMR_CENTRE_* */, rx_lags, rx_origins;
    /* [creep], [startup], [step_strain], [reversal] (cli/cmd_rheometer.c, docs/protocols.md) */
    vmr_cli_list cr_stress;
    double cr_time, cr_recovery, cr_B, cr_late, cr_flow_strain;
    vmr_cli_list su_rates;
    double su_strain, su_linear, su_late;
    int su_window;
    double ss_gamma0, ss_time, ss_late;
    double rv_rate, rv_forward, rv_reverse, rv_late, rv_recover;
    /* [observe] */
    double ob_perim_thr, ob_stress_thr;
    int ob_measure;         /* enum vmr_class_measure */
    int ob_hist_bins, ob_orient_bins;
    double ob_hist_min, ob_hist_max, ob_from_strain;
    double ob_frame_strain;
    int ob_frame_field;     /* enum vmr_cli_frame_field */
    long ob_traj_every;
    int ob_traj_format;     /* enum vmr_cli_traj_format */
    /* [sweep] */
    vmr_cli_list sw_p0, sw_T, sw_seeds, sw_values;
    int sw_workers;
    char sw_key[64];           /* sweep.key: a numeric key swept over sw_key_values ("" : none) */
    vmr_cli_list sw_key_values;
    int sw_protocol;           /* sweep.protocol: what a point runs (enum vmr_cli_sweep_protocol) */
} vmr_cli_config;

/* Fill with the defaults: the library's table for the physics (vmr_params),
 * the program's table (cli/config.c) for the rest. */
void vmr_cli_config_default(vmr_cli_config *c);

/* Every key of the configuration in order: the library's descriptors (over
 * c->p) and the program's (over c), by section. *n receives the count. */
typedef struct vmr_cli_key {
    const vmr_param *d;
    int lib; /* 1: a vmr_params key (base &c->p), 0: the program's (base c) */
} vmr_cli_key;
const vmr_cli_key *vmr_cli_config_keys(int *n);
/* The struct a key's offsets are relative to. */
void *vmr_cli_key_base(const vmr_cli_key *k, vmr_cli_config *c);
const void *vmr_cli_key_cbase(const vmr_cli_key *k, const vmr_cli_config *c);
/* The descriptor of "section.key", or NULL. */
const vmr_cli_key *vmr_cli_config_find(const char *name);
/* Name of the choice of a choice key for an enum value (NULL if none). */
const char *vmr_cli_config_choice_name(const char *name, int value);

/* The configuration as a typed JSON object text is built by the caller
 * from vmr_cli_config_visit: fn(section, descriptor, typed value). */
void vmr_cli_config_visit(const vmr_cli_config *c,
                          void (*fn)(const char *sec, const vmr_param *d, const vmr_param_value *v, void *u),
                          void *user);

/* The configuration as run.json's typed "config" object, by section, from
 * the descriptors' types: numbers as JSON numbers (integers as integers),
 * lists as arrays (an empty one as "", as before), choices and names as
 * strings, a uint64 as a string of digits. NULL when out of memory. */
struct cJSON;
struct cJSON *vmr_cli_config_json(const vmr_cli_config *c);

/* docs/config.md (markdown) and tests/fuzz/config.dict (libFuzzer
 * dictionary), both from the tables. */
void vmr_cli_config_doc(FILE *f);
void vmr_cli_config_dict(FILE *f);

/* Apply one key (section.key = value); on failure writes a message to err
 * naming the key and returns non-zero. */
int vmr_cli_config_set(vmr_cli_config *c, const char *section, const char *key, const char *value,
                       char *err, size_t errlen);

/* Parse an INI file over c. Returns 0, or non-zero with err naming the file,
 * line and key. */
int vmr_cli_config_load(vmr_cli_config *c, const char *path, char *err, size_t errlen);

/* Strict numbers, one helper for the configuration and every numeric
 * command-line option: the whole text must be the number (blanks after it
 * allowed), and underflow or overflow (strtod's ERANGE) is "out of range",
 * not "not a number". */
enum { VMR_CLI_NUM_OK = 0, VMR_CLI_NUM_NAN, VMR_CLI_NUM_RANGE, VMR_CLI_NUM_INF };
int vmr_cli_strtod(const char *text, double *out);
/* " is not a number" ... for a VMR_CLI_NUM_* code. */
const char *vmr_cli_num_problem(int code);
/* Option parsers: 0, or 2 after "vmrheo CMD: OPT: ..." on stderr. */
int vmr_cli_option_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out);
int vmr_cli_option_integer(const char *cmd, const char *opt, const char *text, long lo, long hi, long *out);

/* Keys seen in one INI text: a key set twice, or continued by an indented
 * line (inih's multi-line values), is refused (config.c explains). */
typedef struct vmr_cli_ini_seen {
    size_t n, cap;
    char **key; /* "section.name" */
    int *line;
} vmr_cli_ini_seen;

/* 0 if section.name was not seen yet (and remember it at line); otherwise
 * -1 with msg saying whether line continues it (indented) or repeats it. */
int vmr_cli_ini_check_key(vmr_cli_ini_seen *s, const char *section, const char *name, int line, int indented,
                          char *msg, size_t len);
void vmr_cli_ini_seen_free(vmr_cli_ini_seen *s);

/* Shortest of %.15g / %.17g that reads back as the same double (the text of
 * a value in the resolved configuration and in messages). */
void vmr_cli_fmt_double(double d, char *buf, size_t n);

/* Read the INI file path (a regular file of at most VMR_READ_MAX_CONFIG
 * bytes, no NUL byte) into a malloc'd NUL-terminated *out, for the
 * configuration and the model's parameter files: 0, or with err -1 (cannot
 * be read: vmr_error_detail, naming the path), -2 (out of memory), -3 (a NUL
 * byte: "path:LINE: ..."). */
int vmr_cli_ini_read(const char *path, char **out, char *err, size_t errlen);

/* -1 with err "what:LINE: a NUL byte..." if data holds a NUL byte. */
int vmr_cli_ini_text_check(const char *what, const unsigned char *data, size_t len, char *err, size_t errlen);

/* Parse INI text (e.g. the config stored in a checkpoint) over c. */
int vmr_cli_config_load_string(vmr_cli_config *c, const char *text, const char *what, char *err,
                               size_t errlen);

/* The whole configuration as INI text (malloc'd). */
char *vmr_cli_config_text(const vmr_cli_config *c);

/* Apply an override "section.key=value". */
int vmr_cli_config_override(vmr_cli_config *c, const char *assignment, char *err, size_t errlen);

/* Cross-key checks after all sources were applied (library checks included). */
int vmr_cli_config_validate(const vmr_cli_config *c, char *err, size_t errlen);
/* The checks of run.steps and run.strain, for `vmrheo run` only (the other
 * commands set their segments' lengths): 0, or -1 with the message in err. */
int vmr_cli_config_validate_run_length(const vmr_cli_config *c, char *err, size_t errlen);

/* sweep.key: 0 when empty or a numeric key that the sweep may set, each of
 * sweep.key_values valid for it (with every check between keys); else -1
 * with err naming the key. */
int vmr_cli_sweep_key_check(const vmr_cli_config *c, char *err, size_t errlen);
/* Set sweep.key to value in c: 0, or -1 with err. */
int vmr_cli_sweep_key_apply(vmr_cli_config *c, double value, char *err, size_t errlen);

/* Visit every key: fn(section, key, value_as_text, user). */
void vmr_cli_config_foreach(const vmr_cli_config *c,
                            void (*fn)(const char *sec, const char *key, const char *val, void *u),
                            void *user);

/* Print a complete, commented INI file of c (with_docs: comments). */
void vmr_cli_config_print(const vmr_cli_config *c, FILE *f, int with_docs);

#endif
