/* The program's side of a run segment (vmrheo/segment.h): signals, the
 * progress line, and the messages and exit statuses of a segment. */
#ifndef VMR_CLI_SEGMENT_H
#define VMR_CLI_SEGMENT_H
#include <signal.h>
#include "vmrheo/sim.h"
#include "vmrheo/segment.h"

/* Set by SIGINT / SIGTERM: the running segment checkpoints and returns. */
extern volatile sig_atomic_t vmr_cli_stop_signal;
void vmr_cli_install_signals(void);
/* Stop callback of the library's protocols: 1 once a signal has arrived. */
int vmr_cli_stop_requested(void *user);
/* Send the library's log messages (a checkpoint refused and the previous one
 * used, ...) to stderr as warnings, notes unless quiet. */
void vmr_cli_install_log(int quiet);

/* The signal flag as o's stop request and, when show_progress, the progress
 * line prefixed by label (may be NULL) as its progress callback. */
void vmr_cli_segment_callbacks(vmr_segment_opts *o, int show_progress, const char *label);
/* The exit status of a protocol's status st (refused: a refused resume),
 * printing the library's detail unless it is a success or a stop. */
int vmr_cli_segment_status(int st, int refused);
/* Run a segment in dir (vmr_segment_run) with the signal flag as its stop
 * request and, when show_progress, a progress line prefixed by label (may be
 * NULL). Returns an exit status: VMR_EXIT_OK, VMR_EXIT_INTERRUPTED,
 * VMR_EXIT_USAGE (a refused resume) or VMR_EXIT_FAIL, after printing the
 * error. */
int vmr_cli_segment_run(vmr_sim **s, const char *dir, vmr_segment_opts *o, int show_progress, const char *label,
                        int resume, char **meta_out, vmr_segment_result *r);

/* malloc'd "dir/name". */
char *vmr_cli_path(const char *dir, const char *name);
int vmr_cli_file_exists(const char *path);
#endif
