/* Output directories: one writer at a time (flock on DIR/.lock) and no
 * outputs of an earlier run left beside a new one. See cli/outdir.h. */
#define _GNU_SOURCE
#include "outdir.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "vmrheo/io.h"

/* What vmrheo writes into an output directory (run, prepare, flowcurve,
 * sweep, relax, and the point directories of flowcurve and sweep, which are
 * laid out like a run's). docs/cli.md lists the same names: keep both in step. */
static const char *const top_files[] = {
    "run.json", "timeseries.csv", "timeseries.csv.partial", "final.state", "prepared.state", "prepare.json",
    "checkpoint.state", "checkpoint.prev.state", "result.json", "stress_hist.csv", "stress_hist.png",
    "stress_hist.svg", "orientation.csv", "orientation.png", "orientation.svg", "flowcurve.json", "flowcurve.csv",
    "flowcurve_sigma.png", "flowcurve_sigma.svg", "flowcurve_eta.png", "flowcurve_eta.svg", "manifest.json",
    "sweep.csv", "relax.csv", "overlap.csv", "overlap.png", "overlap.svg", "msd.png", "msd.svg",
    /* the rheometer's transient tests (cli/cmd_rheometer.c): summaries, plots, each point's series */
    "creep.csv", "creep_summary.csv", "creep_compliance.png", "creep_compliance.svg", "creep_viscosity.png",
    "creep_viscosity.svg", "startup.csv", "startup_summary.csv", "startup_stress.png", "startup_stress.svg",
    "startup_overshoot.png", "startup_overshoot.svg", "step_strain.csv", "step_strain_summary.csv",
    "step_strain_modulus.png", "step_strain_modulus.svg", "reversal.csv", "reversal_summary.csv",
    "reversal_stress.png", "reversal_stress.svg", NULL};
/* subdirectories and the names vmrheo writes in each; "points" holds point
 * directories, which are cleared like the top level */
static const char *const frames_files[] = {"frame_[0-9]*.png", "frame_[0-9]*.svg", NULL};
static const char *const traj_files[] = {"frame_[0-9]*.h5", "frame_[0-9]*.vtp", "trajectory.pvd", NULL};
static const char *const prepared_files[] = {"p0_*_seed_*.state", NULL};
static const char *const point_dirs[] = {"p[0-9][0-9][0-9]*", "pt[0-9][0-9][0-9][0-9]*", NULL};
static const struct {
    const char *name;
    const char *const *files;
} subdirs[] = {{"frames", frames_files}, {"trajectory", traj_files}, {"prepared", prepared_files}, {"points", NULL},
               /* the phases of the rheometer's tests, in their point directories: segments */
               {"creep", top_files}, {"recovery", top_files}, {"startup", top_files}, {"relax", top_files},
               {"forward", top_files}, {"reverse", top_files}};
enum { NSUB = sizeof subdirs / sizeof subdirs[0] };

static int match(const char *const *pats, const char *name)
{
    for (int i = 0; pats[i]; i++)
        if (fnmatch(pats[i], name, FNM_PERIOD) == 0)
            return 1;
    return 0;
}

/* NAME.tmp.PID or NAME.tmp.PID.N (src/io.c, src/plot.c): the length of NAME,
 * else 0 */
static size_t tmp_base(const char *name)
{
    const char *t = strstr(name, ".tmp.");
    if (!t || t == name)
        return 0;
    const char *p = t + 5;
    if (*p < '0' || *p > '9')
        return 0;
    while (*p >= '0' && *p <= '9')
        p++;
    if (*p == '.') {
        p++;
        if (*p < '0' || *p > '9')
            return 0;
        while (*p >= '0' && *p <= '9')
            p++;
    }
    return *p ? 0 : (size_t)(t - name);
}

/* NAME, or the NAME of a temporary NAME.tmp.PID, matches pats */
static int match_file(const char *const *pats, const char *name)
{
    if (match(pats, name))
        return 1;
    size_t b = tmp_base(name);
    if (!b)
        return 0;
    char base[256];
    if (b >= sizeof base)
        return 0;
    memcpy(base, name, b);
    base[b] = '\0';
    return match(pats, base);
}

int vmr_cli_outdir_known(const char *name)
{
    if (match_file(top_files, name))
        return 1;
    for (int i = 0; i < NSUB; i++)
        if (strcmp(name, subdirs[i].name) == 0)
            return 1;
    return 0;
}

static char *join(const char *a, const char *b);

int vmr_cli_outdir_holds(const char *dir, const char *given)
{
    /* the file itself, not a symbolic link to it elsewhere (nor a path
     * through one): --force would delete what the link points to */
    char *real = realpath(given, NULL);
    const char *path = real ? real : given;
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    if (!match_file(top_files, base))
        return 0;
    char *parent = slash ? strndup(path, (size_t)(slash - path)) : strdup(".");
    if (parent && !parent[0]) {
        free(parent);
        parent = strdup("/");
    }
    struct stat a, b;
    int same = parent && stat(parent, &a) == 0 && stat(dir, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
    if (!same && parent) {
        /* DIR/points/NAME/file */
        const char *s2 = strrchr(parent, '/');
        const char *pname = s2 ? s2 + 1 : parent;
        if (match(point_dirs, pname)) {
            char *up = s2 ? strndup(parent, (size_t)(s2 - parent)) : strdup(".");
            const char *s3 = up ? strrchr(up, '/') : NULL;
            if (up && !strcmp(s3 ? s3 + 1 : up, "points")) {
                char *top = s3 ? strndup(up, (size_t)(s3 - up)) : strdup(".");
                same = top && stat(top, &a) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
                free(top);
            }
            free(up);
        }
    }
    free(parent);
    free(real);
    return same;
}

static char *join(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    char *p = malloc(la + lb + 2);
    if (p) {
        memcpy(p, a, la);
        p[la] = '/';
        memcpy(p + la + 1, b, lb + 1);
    }
    return p;
}

typedef struct {
    long removed, kept;
    char *first;
    size_t first_len;
    int err;
} clear_ctx;

static void keep(clear_ctx *c, const char *path)
{
    if (c->kept++ == 0 && c->first && c->first_len)
        snprintf(c->first, c->first_len, "%s", path);
}

static void unlink_counted(clear_ctx *c, const char *path)
{
    if (unlink(path) == 0)
        c->removed++;
    else if (errno != ENOENT) {
        c->err = errno;
        keep(c, path);
    }
}

static void clear_level(const char *dir, const char *const *files, clear_ctx *c);

/* The entries of d but . and .. (and .lock with skip_lock), then closedir:
 * collected first, as removing while reading a directory may skip entries. */
static char **read_names(DIR *d, int skip_lock, size_t *count)
{
    char **names = NULL;
    size_t n = 0, cap = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || (skip_lock && !strcmp(e->d_name, ".lock")))
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **nn = realloc(names, cap * sizeof *nn);
            if (!nn)
                break;
            names = nn;
        }
        if ((names[n] = strdup(e->d_name)) != NULL)
            n++;
    }
    closedir(d);
    *count = n;
    return names;
}

/* A known subdirectory: its known files (or, for points/, its point
 * directories), then the directory itself if nothing else is left in it. */
static void clear_subdir(const char *path, int k, clear_ctx *c)
{
    struct stat sb;
    if (lstat(path, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        keep(c, path); /* a file or symbolic link of that name is not ours */
        return;
    }
    DIR *d = opendir(path);
    if (!d) {
        c->err = errno;
        keep(c, path);
        return;
    }
    size_t n = 0;
    char **names = read_names(d, 0, &n);
    for (size_t i = 0; i < n; i++) {
        char *p = join(path, names[i]);
        if (p && subdirs[k].files) {
            if (match_file(subdirs[k].files, names[i]) && lstat(p, &sb) == 0 && !S_ISDIR(sb.st_mode))
                unlink_counted(c, p);
            else
                keep(c, p);
        } else if (p) {
            if (match(point_dirs, names[i]) && lstat(p, &sb) == 0 && S_ISDIR(sb.st_mode)) {
                clear_level(p, top_files, c);
                rmdir(p);
            } else
                keep(c, p);
        }
        free(p);
        free(names[i]);
    }
    free(names);
    rmdir(path); /* fails, as it should, when something else is in it */
}

static void clear_level(const char *dir, const char *const *files, clear_ctx *c)
{
    DIR *d = opendir(dir);
    if (!d) {
        if (errno != ENOENT)
            c->err = errno;
        return;
    }
    size_t n = 0;
    char **names = read_names(d, 1, &n);
    for (size_t i = 0; i < n; i++) {
        char *p = join(dir, names[i]);
        struct stat sb;
        int k = -1;
        for (int j = 0; j < NSUB; j++)
            if (!strcmp(names[i], subdirs[j].name))
                k = j;
        if (!p)
            c->err = ENOMEM;
        else if (k >= 0)
            clear_subdir(p, k, c);
        else if (match_file(files, names[i]) && lstat(p, &sb) == 0 && !S_ISDIR(sb.st_mode))
            unlink_counted(c, p);
        else
            keep(c, p);
        free(p);
        free(names[i]);
    }
    free(names);
}

int vmr_cli_outdir_clear(const char *dir, long *removed, long *kept, char *first_kept, size_t kept_len)
{
    clear_ctx c = {0, 0, first_kept, kept_len, 0};
    if (first_kept && kept_len)
        first_kept[0] = '\0';
    clear_level(dir, top_files, &c);
    if (removed)
        *removed = c.removed;
    if (kept)
        *kept = c.kept;
    if (c.err) {
        errno = c.err;
        return -1;
    }
    return 0;
}

/* The lock descriptors, open until the process exits (the kernel releases
 * the locks then, however it ends). Forked sweep workers inherit them: the
 * lock is held while any of them still writes. */
static int lock_fds[8], nlock;

/* Take DIR/.lock: VMR_EXIT_OK, or VMR_EXIT_USAGE after naming the holder,
 * or VMR_EXIT_FAIL. */
static int take_lock(const char *dir, int argc, char **argv)
{
    char *lp = join(dir, ".lock");
    if (!lp) {
        vmr_cli_error("out of memory");
        return VMR_EXIT_FAIL;
    }
    int fd = open(lp, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
        vmr_cli_error("cannot open the lock file %s: %s", lp, strerror(errno));
        free(lp);
        return VMR_EXIT_FAIL;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        if (e == ENOSYS || e == EOPNOTSUPP || e == ENOLCK || e == EINVAL) {
            /* e.g. Lustre mounted without -o flock: refusing would make the
             * directory unusable, so go on and say what is not guarded */
            vmr_cli_warn("cannot lock %s (%s): a second command writing into %s at the same time will not be "
                         "detected", lp, strerror(e), dir);
            close(fd);
            free(lp);
            return VMR_EXIT_OK;
        }
        char who[1024] = "";
        /* the holder writes its line right after taking the lock: give it a moment */
        for (int tries = 0; e == EWOULDBLOCK && tries < 20; tries++) {
            ssize_t k = pread(fd, who, sizeof who - 1, 0);
            who[k > 0 ? k : 0] = '\0';
            if (k > 0 && who[k - 1] == '\n')
                break;
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
        }
        size_t wl = strlen(who);
        while (wl && (who[wl - 1] == '\n' || who[wl - 1] == ' '))
            who[--wl] = '\0';
        close(fd);
        if (e == EWOULDBLOCK)
            vmr_cli_error("%s is in use by another vmrheo process (%s); one directory has one writer: wait "
                          "for it to finish or choose another --out",
                          dir, wl ? who : "holder not recorded");
        else
            vmr_cli_error("cannot lock %s: %s", lp, strerror(e));
        free(lp);
        return e == EWOULDBLOCK ? VMR_EXIT_USAGE : VMR_EXIT_FAIL;
    }
    /* the holder, for the message above: pid, host, start time, command */
    char host[256] = "?", when[64] = "?", rec[2048];
    gethostname(host, sizeof host - 1);
    host[sizeof host - 1] = '\0';
    time_t now = time(NULL);
    struct tm tm;
    if (gmtime_r(&now, &tm))
        strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    int len = snprintf(rec, sizeof rec, "pid %ld on %s since %s: vmrheo", (long)getpid(), host, when);
    for (int i = 0; i < argc && len > 0 && (size_t)len < sizeof rec - 1; i++)
        len += snprintf(rec + len, sizeof rec - (size_t)len, " %s", argv[i]);
    if (len < 0 || (size_t)len >= sizeof rec - 1)
        len = (int)sizeof rec - 2;
    rec[len++] = '\n';
    /* overwrite, then cut to length: the file is never empty in between */
    if (pwrite(fd, rec, (size_t)len, 0) != len || ftruncate(fd, len) != 0) {
        /* only the message to a second writer would lack the holder */
    }
    if (nlock < (int)(sizeof lock_fds / sizeof lock_fds[0]))
        lock_fds[nlock++] = fd;
    free(lp);
    return VMR_EXIT_OK;
}

int vmr_cli_outdir_open(const char *dir, int mode, int force, const char *const *own, int argc, char **argv)
{
    if (vmr_cli_mkdirs(dir) != 0) {
        vmr_cli_error("cannot create output directory %s: %s", dir, strerror(errno));
        return VMR_EXIT_FAIL;
    }
    if (access(dir, W_OK) != 0) {
        vmr_cli_error("output directory %s is not writable: %s", dir, strerror(errno));
        return VMR_EXIT_FAIL;
    }
    int r = take_lock(dir, argc, argv);
    if (r)
        return r;
    if (mode == VMR_OUTDIR_RESUME)
        return VMR_EXIT_OK;
    if (force) {
        long removed = 0, kept = 0;
        char first[1024];
        if (vmr_cli_outdir_clear(dir, &removed, &kept, first, sizeof first) != 0) {
            vmr_cli_error("--force: cannot remove the earlier outputs in %s (%s): %s", dir, first, strerror(errno));
            return VMR_EXIT_FAIL;
        }
        if (removed)
            vmr_cli_note("--force: removed %ld earlier output file%s from %s", removed, removed == 1 ? "" : "s",
                         dir);
        if (kept)
            vmr_cli_note("kept %ld file%s in %s that vmrheo did not write (e.g. %s)", kept, kept == 1 ? "" : "s",
                         dir, first);
        return VMR_EXIT_OK;
    }
    DIR *d = opendir(dir);
    if (!d) {
        vmr_cli_error("cannot read output directory %s: %s", dir, strerror(errno));
        return VMR_EXIT_FAIL;
    }
    char found[512] = "";
    int nfound = 0, ckpt = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const char *nm = e->d_name;
        if (!vmr_cli_outdir_known(nm) || (mode == VMR_OUTDIR_CONTINUE && own && match_file(own, nm)))
            continue;
        ckpt |= !strncmp(nm, "checkpoint", 10);
        if (nfound < 4) {
            size_t l = strlen(found);
            snprintf(found + l, sizeof found - l, "%s%s", nfound ? ", " : "", nfound < 3 ? nm : "...");
        }
        nfound++;
    }
    closedir(d);
    if (!nfound)
        return VMR_EXIT_OK;
    if (mode == VMR_OUTDIR_CONTINUE)
        vmr_cli_error("%s holds the outputs of another vmrheo command (%s); nothing was changed. Choose "
                      "another --out, or --force to delete vmrheo's outputs there and start over",
                      dir, found);
    else
        vmr_cli_error("%s holds the outputs of an earlier vmrheo run (%s); nothing was changed. %s%s%s"
                      "--force deletes vmrheo's outputs there and starts over, or choose another --out",
                      dir, found, ckpt ? "To continue its interrupted run: vmrheo run --resume " : "",
                      ckpt ? dir : "", ckpt ? "; " : "");
    return VMR_EXIT_USAGE;
}

int vmr_cli_mkdirs(const char *path) { return vmr_mkdirs(path); }
