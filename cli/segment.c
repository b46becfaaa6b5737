/* Signals, progress line and messages of the program's run segments. */
#define _POSIX_C_SOURCE 200809L
#include "segment.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "cli.h"
#include "vmrheo/io.h"

volatile sig_atomic_t vmr_cli_stop_signal = 0;

static void on_signal(int sig) { vmr_cli_stop_signal = sig; }

void vmr_cli_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

int vmr_cli_stop_requested(void *user)
{
    (void)user;
    return vmr_cli_stop_signal != 0;
}

static int log_quiet;

static void on_log(int level, const char *message, void *user)
{
    (void)user;
    if (level <= VMR_LOG_WARN)
        vmr_cli_warn("%s", message);
    else if (level == VMR_LOG_INFO && !log_quiet)
        vmr_cli_note("%s", message);
}

void vmr_cli_install_log(int quiet)
{
    log_quiet = quiet;
    vmr_set_log_handler(on_log, NULL);
}

char *vmr_cli_path(const char *dir, const char *name) { return vmr_path_join(dir, name); }

int vmr_cli_file_exists(const char *path) { return vmr_path_exists(path); }

typedef struct progress_line {
    const char *label;
    long steps;
    double strain;
} progress_line;

static void fmt_eta(double s, char *buf, size_t n)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, n, "--:--:--");
        return;
    }
    long t = (long)(s + 0.5);
    snprintf(buf, n, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

static void on_progress(const vmr_segment_progress *p, void *user)
{
    const progress_line *pl = user;
    char target[96] = "", eta[32];
    if (p->by_strain)
        snprintf(target, sizeof target, "strain %.4g/%.4g", p->strain, pl->strain);
    else if (pl->steps > 0)
        snprintf(target, sizeof target, "step %ld/%ld", p->step, pl->steps);
    fmt_eta(p->eta_seconds, eta, sizeof eta);
    fprintf(stderr, "\r%s%s%s | %.3g steps/s | T1 %ld | ETA %s   ", pl->label ? pl->label : "",
            pl->label ? " " : "", target, p->steps_per_second, p->t1_events, eta);
}

/* one segment runs at a time in a process: its progress line */
static progress_line the_line;
static char the_label[128];

void vmr_cli_segment_callbacks(vmr_segment_opts *o, int show_progress, const char *label)
{
    snprintf(the_label, sizeof the_label, "%s", label ? label : "");
    the_line.label = label ? the_label : NULL;
    the_line.steps = o->steps;
    the_line.strain = o->strain;
    o->stop = vmr_cli_stop_requested;
    o->stop_user = NULL;
    o->progress = show_progress ? on_progress : NULL;
    o->progress_user = &the_line;
}

int vmr_cli_segment_status(int st, int refused)
{
    if (st == VMR_OK)
        return VMR_EXIT_OK;
    if (st == VMR_ERR_INTERRUPTED)
        return VMR_EXIT_INTERRUPTED;
    vmr_cli_error("%s", vmr_error_detail());
    return refused ? VMR_EXIT_USAGE : VMR_EXIT_FAIL;
}

int vmr_cli_segment_run(vmr_sim **s, const char *dir, vmr_segment_opts *o, int show_progress, const char *label,
                        int resume, char **meta_out, vmr_segment_result *r)
{
    vmr_cli_segment_callbacks(o, show_progress, label);
    int st = vmr_segment_run(s, dir, o, resume, meta_out, r);
    if (show_progress)
        fputc('\n', stderr);
    return vmr_cli_segment_status(st, r->refused);
}
