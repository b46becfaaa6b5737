/* One run segment: shear a simulation to a stop condition, streaming the
 * time series, writing checkpoints, and resuming from them bit for bit. */
#ifndef VMR_CLI_SEGMENT_H
#define VMR_CLI_SEGMENT_H
#include <signal.h>
#include "vmrheo/sim.h"
#include "vmrheo/observe.h"

/* Observers of a segment: on_row runs at every time-series row written by
 * this invocation; save/load carry their state through checkpoints. */
typedef struct vmr_segment_hooks {
    int (*on_row)(vmr_sim *s, double strain, void *user);
    char *(*save)(void *user);
    int (*load)(void *user, const char *text);
    void *user;
} vmr_segment_hooks;

typedef struct vmr_segment_opts {
    long steps;            /* stop after this many steps of the segment (0: not set) */
    double strain;         /* stop when |strain since the start| reaches this (0: not set) */
    long output_every;     /* steps between time-series rows */
    long ckpt_steps;       /* checkpoint every this many steps (0: never) */
    double ckpt_wall;      /* checkpoint every this many seconds (0: never) */
    long check_every;      /* invariant check every this many steps (0: never) */
    double progress_every; /* seconds between progress lines */
    int show_progress;
    const char *label;     /* progress line prefix (may be NULL) */
    const char *meta;      /* text stored with every checkpoint (the resolved config) */
    const char *origin;    /* JSON text stored with every checkpoint: where the run came from
                            * (its --from state, preparation), for the run.json of a resume; may be NULL */
    const vmr_class_opts *classes; /* cell classes of the solid fractions (NULL: defaults) */
    const vmr_segment_hooks *hooks; /* may be NULL */
} vmr_segment_opts;

typedef struct vmr_segment_result {
    long steps;            /* steps of this invocation */
    double wall_dyn;       /* seconds spent stepping */
    int interrupted;       /* a signal stopped the segment (checkpoint written) */
    int resumed;
    long step0;            /* absolute step at the segment start */
    double strain0, time0;
    long t1_0;
    long t1r_0;            /* refused T1s at the segment start */
    int n, cap;            /* the time series, for the steady-state estimator */
    double *strain, *sigma, *gdot;
    double *fperim, *fstress; /* fractions of solid-like cells (perimeter, stress) */
    vmr_observables last;
    /* invariant checks of this invocation, and the self-intersecting
     * ("bow-tie") cells they saw, which the model allows */
    long checks, bowtie_checks, bowtie_first_step;
    int bowtie_max;
} vmr_segment_result;

/* Set by SIGINT / SIGTERM: the running segment checkpoints and returns. */
extern volatile sig_atomic_t vmr_cli_stop_signal;
void vmr_cli_install_signals(void);

/* Run a segment in dir. With resume, *s must be NULL: the segment restarts
 * from dir's newest valid checkpoint (falling back to the previous one) and
 * *s receives the simulation; *meta_out (if not NULL) its stored meta text.
 * Returns 0, or an exit status after printing the error. */
int vmr_segment_run(vmr_sim **s, const char *dir, const vmr_segment_opts *o, int resume, char **meta_out,
                    vmr_segment_result *r);

/* Load dir's newest valid checkpoint (or the previous one) without running;
 * *origin (if not NULL) receives its origin text (NULL when it has none). */
int vmr_segment_load_checkpoint(const char *dir, vmr_sim **s, char **user_meta, char **origin, int quiet);

void vmr_segment_result_free(vmr_segment_result *r);

/* path_in(dir, name): malloc'd "dir/name". */
char *vmr_cli_path(const char *dir, const char *name);
int vmr_cli_file_exists(const char *path);
#endif
