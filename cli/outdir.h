/* One writer per output directory, and no stale files (docs/reliability.md,
 * "One writer per directory").
 *
 * Every command that writes a directory opens it here: the directory is
 * created, locked (flock on DIR/.lock, held until the process exits, so a
 * killed run never leaves a stale lock) and checked for the outputs of an
 * earlier vmrheo command. */
#ifndef VMR_CLI_OUTDIR_H
#define VMR_CLI_OUTDIR_H
#include <stddef.h>

enum {
    /* a new run: refused if DIR holds any vmrheo output (unless force) */
    VMR_OUTDIR_NEW = 0,
    /* run --resume: continue what is there */
    VMR_OUTDIR_RESUME = 1,
    /* flowcurve, sweep: running the command again continues it, so DIR may
     * hold the command's own outputs (the `own` names), but no others */
    VMR_OUTDIR_CONTINUE = 2
};

/* Create DIR, take its lock and apply the previous-outputs rule; with force,
 * vmrheo's own outputs in DIR are removed first (vmr_cli_outdir_clear).
 * `own` is a NULL-terminated list of top-level names (CONTINUE only).
 * `argc, argv` (the command's) go into DIR/.lock for the message another
 * writer gets. Returns VMR_EXIT_OK or, after printing the reason,
 * VMR_EXIT_USAGE when DIR is locked by another process or holds earlier
 * outputs, VMR_EXIT_FAIL when it cannot be created or written (cli.h). */
int vmr_cli_outdir_open(const char *dir, int mode, int force, const char *const *own, int argc, char **argv);

/* Remove the files vmrheo writes (the list in docs/cli.md, "Output
 * directories") from DIR and its known subdirectories, and those
 * subdirectories when they are left empty; any other file stays. Counts what
 * was removed and kept; the first kept path goes into first_kept. 0 or -1
 * (errno) when a known file could not be removed. */
int vmr_cli_outdir_clear(const char *dir, long *removed, long *kept, char *first_kept, size_t kept_len);

/* Whether PATH is one of the files vmr_cli_outdir_clear would remove from
 * DIR (in DIR itself or one of its point directories), compared by inode. */
int vmr_cli_outdir_holds(const char *dir, const char *path);

/* Whether NAME (an entry of an output directory) is one of vmrheo's outputs,
 * a temporary of one, or one of its output subdirectories. */
int vmr_cli_outdir_known(const char *name);
#endif
