/* Run segments with streamed time series, checkpoints and bitwise resume. */
#define _POSIX_C_SOURCE 200809L
#include "vmrheo/segment.h"
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>
#include "vmrheo/table.h"
#include "protocol.h"

void vmr_segment_result_free(vmr_segment_result *r)
{
    free(r->strain);
    free(r->sigma);
    free(r->gdot);
    free(r->fperim);
    free(r->fstress);
    r->strain = r->sigma = r->gdot = r->fperim = r->fstress = NULL;
    r->n = r->cap = 0;
}

/* Append one row's (strain, sigma, gdot, fperim, fstress). */
static int push(vmr_segment_result *r, const double v[5])
{
    double **cols[5] = {&r->strain, &r->sigma, &r->gdot, &r->fperim, &r->fstress};
    if (r->n == r->cap) {
        int nc = r->cap ? 2 * r->cap : 1024;
        for (int k = 0; k < 5; k++) {
            double *a = realloc(*cols[k], (size_t)nc * sizeof *a);
            if (!a)
                return -1;
            *cols[k] = a;
        }
        r->cap = nc;
    }
    for (int k = 0; k < 5; k++)
        (*cols[k])[r->n] = v[k];
    r->n++;
    return 0;
}

static const char *TS_HEADER = "step,time,strain,shear_rate,sigma_xy,sigma_xx,sigma_yy,energy,mean_shape_index,"
                               "t1_events,frac_solid_perimeter,frac_solid_stress,t1_refused\n";

/* Write one row; out receives (strain, sigma_xy, shear_rate, the two solid
 * fractions) as printed, so that the averages depend only on the file (and a
 * resumed run, which reads them back, averages exactly the same numbers).
 * A row with a non-finite number is not written: -2, after naming the step
 * and the quantity (the run has blown up; docs/reliability.md). */
static int write_row(FILE *ts, vmr_sim *s, const vmr_segment_result *r, const vmr_class_opts *co,
                     vmr_observables *ob, double out[5])
{
    vmr_sim_observe(s, ob);
    double fp = 0, fs = 0;
    if (vmr_sim_cell_classes(s, co, NULL, NULL, &fp, &fs) != 0)
        fp = fs = NAN;
    const char *names[] = {"time", "strain", "shear_rate", "sigma_xy", "sigma_xx", "sigma_yy", "energy",
                           "mean_shape_index", "frac_solid_perimeter", "frac_solid_stress"};
    const double vals[] = {vmr_sim_time(s) - r->time0, vmr_sim_strain(s) - r->strain0, vmr_sim_shear_rate(s),
                           ob->sigma_xy, ob->sigma_xx, ob->sigma_yy, ob->energy, ob->mean_shape_index, fp, fs};
    for (size_t k = 0; k < sizeof vals / sizeof vals[0]; k++)
        if (!isfinite(vals[k])) {
            char cause[512];
            vmr_params_blowup_cause(vmr_sim_params(s), cause, sizeof cause);
            vmr_fail(VMR_ERR_BLOWUP, "numerical blow-up at step %ld (time %g): %s = %g in the time-series row. "
                     "Likely cause: %s", vmr_sim_step_count(s), vmr_sim_time(s), names[k], vals[k], cause);
            return -2;
        }
    char a[32], b[32], g[32], c[32], d[32];
    snprintf(a, sizeof a, "%.10g", vmr_sim_strain(s) - r->strain0);
    snprintf(b, sizeof b, "%.10g", ob->sigma_xy);
    snprintf(g, sizeof g, "%.10g", vmr_sim_shear_rate(s));
    snprintf(c, sizeof c, "%.10g", fp);
    snprintf(d, sizeof d, "%.10g", fs);
    out[0] = strtod(a, NULL);
    out[1] = strtod(b, NULL);
    out[2] = strtod(g, NULL);
    out[3] = strtod(c, NULL);
    out[4] = strtod(d, NULL);
    return fprintf(ts, "%ld,%.10g,%s,%s,%s,%.10g,%.10g,%.10g,%.10g,%ld,%s,%s,%ld\n", vmr_sim_step_count(s) - r->step0,
                   vmr_sim_time(s) - r->time0, a, g, b, ob->sigma_xx, ob->sigma_yy, ob->energy,
                   ob->mean_shape_index, vmr_sim_t1_count(s) - r->t1_0, c, d,
                   vmr_sim_t1_refused(s) - r->t1r_0) < 0
               ? -1
               : 0;
}

/* The end of the message of a run stopped by a bad state: whether a
 * checkpoint to fall back to is there. */
static const char *kept_note(const char *dir)
{
    char *ck = vmr_path_join(dir, "checkpoint.state");
    int have = ck && vmr_path_exists(ck);
    free(ck);
    return have ? "; the state is not saved, the last good checkpoint is kept" : "; the state is not saved";
}

/* After vmr_sim_check failed with st: the step, what broke, the likely
 * cause, as the detail; returns st. */
static int report_invariant(vmr_sim *s, const char *dir, int st)
{
    char d[600];
    snprintf(d, sizeof d, "%s", vmr_error_detail());
    char cause[300];
    vmr_params_blowup_cause(vmr_sim_params(s), cause, sizeof cause);
    return vmr_fail(st, "invariant violated at step %ld (time %g): %s%s. "
                    "Likely cause: %s, or a temperature too high for the T1 threshold",
                    vmr_sim_step_count(s), vmr_sim_time(s), d, kept_note(dir), cause);
}


/* Version of the checkpoint metadata. 2: the time series' CRC32, the refused
 * T1 origin, and every double of the observers as exact text. Earlier
 * checkpoints are refused: their histogram sums went through cJSON's number
 * printing, which keeps 15 digits whenever they read back within an ulp, so
 * they cannot be resumed exactly. */
#define CKPT_FORMAT 2

/* CRC32 (zlib) of bytes [from, to) of the open file fd, continuing crc. */
static int crc_range(int fd, long from, long to, uLong *crc)
{
    unsigned char buf[65536];
    while (from < to) {
        size_t want = (size_t)(to - from) < sizeof buf ? (size_t)(to - from) : sizeof buf;
        ssize_t got = pread(fd, buf, want, (off_t)from);
        if (got <= 0) {
            if (got < 0 && errno == EINTR)
                continue;
            if (got == 0)
                errno = EIO;
            return -1;
        }
        *crc = crc32(*crc, buf, (uInt)got);
        from += got;
    }
    return 0;
}

/* The CRC32 of the series written so far, brought up to date incrementally
 * at each checkpoint (each byte is read back once). */
typedef struct ts_sum {
    long bytes;
    uLong crc;
} ts_sum;

/* Checkpoint: flush and sync the time series, then save the state with the
 * series length and CRC32 and the segment origin; the previous checkpoint is
 * kept as checkpoint.prev.state. 0, or a status with its detail. */
static int write_checkpoint(vmr_sim *s, const char *dir, FILE *ts, ts_sum *sum, const vmr_segment_result *r,
                            const char *user_meta, const char *origin, const vmr_segment_hooks *hk)
{
    /* a state the reader would refuse (vmr_sim_check) must not become the
     * checkpoint a resume falls back to: -2, the run stops */
    int ck = vmr_sim_check(s);
    if (ck != 0)
        return report_invariant(s, dir, VMR_ERR_NUMERIC);
    if (fflush(ts) != 0 || fsync(fileno(ts)) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot sync the time series %s/timeseries.csv.partial: %s", dir,
                        strerror(errno));
    long bytes = ftell(ts);
    if (bytes < sum->bytes || crc_range(fileno(ts), sum->bytes, bytes, &sum->crc) != 0)
        return vmr_fail(VMR_ERR_IO, "cannot read back the time series %s/timeseries.csv.partial: %s", dir,
                        strerror(errno));
    sum->bytes = bytes;
    cJSON *m = cJSON_CreateObject();
    cJSON_AddNumberToObject(m, "format", CKPT_FORMAT);
    cJSON_AddNumberToObject(m, "ts_bytes", (double)bytes);
    cJSON_AddNumberToObject(m, "ts_crc32", (double)sum->crc);
    cJSON_AddNumberToObject(m, "step0", (double)r->step0);
    cJSON_AddNumberToObject(m, "t1_0", (double)r->t1_0);
    cJSON_AddNumberToObject(m, "t1_refused_0", (double)r->t1r_0);
    /* doubles as text with 17 digits: exact */
    char buf[64];
    snprintf(buf, sizeof buf, "%.17g", r->strain0);
    cJSON_AddStringToObject(m, "strain0", buf);
    snprintf(buf, sizeof buf, "%.17g", r->time0);
    cJSON_AddStringToObject(m, "time0", buf);
    cJSON_AddStringToObject(m, "user", user_meta ? user_meta : "");
    if (origin)
        cJSON_AddStringToObject(m, "origin", origin);
    if (hk && hk->save) {
        char *h = hk->save(hk->user);
        cJSON_AddStringToObject(m, "hooks", h ? h : "");
        free(h);
    }
    char *txt = cJSON_PrintUnformatted(m);
    cJSON_Delete(m);
    char *cur = vmr_path_join(dir, "checkpoint.state"), *prev = vmr_path_join(dir, "checkpoint.prev.state");
    int rc = 0;
    if (!txt || !cur || !prev) {
        rc = vmr_fail(VMR_ERR_NOMEM, "out of memory writing a checkpoint in %s", dir);
    } else {
        if (vmr_path_exists(cur) && rename(cur, prev) != 0) {
            rc = vmr_fail(VMR_ERR_IO, "cannot keep the previous checkpoint %s: %s", prev, strerror(errno));
        } else {
            int st = vmr_sim_save_meta(s, cur, txt);
            if (st)
                rc = vmr_fail_prefix(st, "writing a checkpoint");
        }
    }
    free(txt);
    free(cur);
    free(prev);
    return rc;
}

/* 0, -1 (missing or malformed) or -2 (an earlier format, see CKPT_FORMAT). */
static int parse_meta(const char *meta, ts_sum *sum, vmr_segment_result *r, char **user, char **hooks,
                      char **origin)
{
    cJSON *m = cJSON_Parse(meta ? meta : "");
    if (!m)
        return -1;
    cJSON *a = cJSON_GetObjectItem(m, "ts_bytes"), *b = cJSON_GetObjectItem(m, "step0");
    cJSON *c = cJSON_GetObjectItem(m, "strain0"), *d = cJSON_GetObjectItem(m, "time0");
    cJSON *e = cJSON_GetObjectItem(m, "t1_0"), *u = cJSON_GetObjectItem(m, "user");
    cJSON *fm = cJSON_GetObjectItem(m, "format"), *x = cJSON_GetObjectItem(m, "ts_crc32");
    cJSON *rf = cJSON_GetObjectItem(m, "t1_refused_0");
    int ok = cJSON_IsNumber(a) && cJSON_IsNumber(b) && cJSON_IsString(c) && cJSON_IsString(d) &&
             cJSON_IsNumber(e) && cJSON_IsString(u);
    if (ok && !(cJSON_IsNumber(fm) && fm->valuedouble == CKPT_FORMAT)) {
        cJSON_Delete(m);
        return -2;
    }
    ok = ok && cJSON_IsNumber(x) && x->valuedouble >= 0 && x->valuedouble <= 4294967295.0 &&
         cJSON_IsNumber(rf) && a->valuedouble >= 0;
    if (ok) {
        sum->bytes = (long)a->valuedouble;
        sum->crc = (uLong)x->valuedouble;
        r->t1r_0 = (long)rf->valuedouble;
        r->step0 = (long)b->valuedouble;
        r->strain0 = strtod(c->valuestring, NULL);
        r->time0 = strtod(d->valuestring, NULL);
        r->t1_0 = (long)e->valuedouble;
        if (user)
            *user = strdup(u->valuestring);
        cJSON *h = cJSON_GetObjectItem(m, "hooks");
        if (hooks)
            *hooks = cJSON_IsString(h) ? strdup(h->valuestring) : NULL;
        cJSON *og = cJSON_GetObjectItem(m, "origin"); /* optional */
        if (origin)
            *origin = cJSON_IsString(og) ? strdup(og->valuestring) : NULL;
    }
    cJSON_Delete(m);
    return ok ? 0 : -1;
}

/* Newest valid checkpoint, else the previous one. When one is refused and
 * the previous one is used, the reason goes to the log handler as a
 * warning; when none is valid, VMR_ERR_NOTFOUND with every reason. */
static int load_ckpt(const char *dir, vmr_sim **s, ts_sum *sum, vmr_segment_result *r, char **user,
                     char **hooks, char **origin)
{
    const char *names[2] = {"checkpoint.state", "checkpoint.prev.state"};
    char why[1024] = "";
    size_t used = 0;
    for (int i = 0; i < 2; i++) {
        char *p = vmr_path_join(dir, names[i]);
        if (!p)
            return vmr_fail(VMR_ERR_NOMEM, "out of memory");
        if (!vmr_path_exists(p)) {
            free(p);
            continue;
        }
        char *meta = NULL;
        char reason[900] = "";
        int st = vmr_sim_load_meta(p, s, &meta);
        if (st) {
            snprintf(reason, sizeof reason, "refusing checkpoint: %s (%s)", vmr_error_detail(), vmr_strerror(st));
        } else if ((st = parse_meta(meta, sum, r, user, hooks, origin)) != 0) {
            if (st == -2)
                snprintf(reason, sizeof reason,
                         "refusing checkpoint %s: written by an earlier vmrheo (checkpoint format < %d: no "
                         "checksum of the time series, histogram sums not stored exactly), so it cannot be "
                         "resumed exactly; continue it with that version, or start a new run from it with "
                         "'vmrheo run --from %s'", p, CKPT_FORMAT, p);
            else
                snprintf(reason, sizeof reason, "refusing checkpoint %s: its run metadata is missing or malformed",
                         p);
            vmr_sim_free(s);
        } else {
            if (i == 1) {
                if (why[0])
                    vmr_log(VMR_LOG_WARN, "%s", why);
                vmr_log(VMR_LOG_INFO, "resuming from the previous checkpoint %s", p);
            }
            free(meta);
            free(p);
            return 0;
        }
        if (used < sizeof why)
            used += (size_t)snprintf(why + used, sizeof why - used, "%s%s", used ? "; " : "", reason);
        free(meta);
        free(p);
    }
    if (why[0])
        return vmr_fail(VMR_ERR_NOTFOUND, "no valid checkpoint to resume in %s: %s", dir, why);
    return vmr_fail(VMR_ERR_NOTFOUND, "no valid checkpoint to resume in %s", dir);
}

int vmr_segment_load_checkpoint(const char *dir, vmr_sim **s, char **user_meta, char **origin)
{
    vmr_segment_result r;
    memset(&r, 0, sizeof r);
    ts_sum b;
    return load_ckpt(dir, s, &b, &r, user_meta, NULL, origin);
}

int vmr_segment_has_checkpoint(const char *dir)
{
    char *a = vmr_path_join(dir, "checkpoint.state"), *b = vmr_path_join(dir, "checkpoint.prev.state");
    int have = (a && vmr_path_exists(a)) || (b && vmr_path_exists(b));
    free(a);
    free(b);
    return have;
}

/* Re-read the kept rows of the time series for the steady-state estimator,
 * by column name (the library's CSV table reader): a column added to the
 * series must not shift the others. */
static int reload_series(const char *path, vmr_segment_result *r)
{
    static const char *names[5] = {"strain", "sigma_xy", "shear_rate", "frac_solid_perimeter",
                                   "frac_solid_stress"};
    vmr_table *t = NULL;
    int st = vmr_table_read(path, &t);
    if (st)
        return vmr_fail_prefix(st, "re-reading the time series");
    int col[5];
    for (int k = 0; k < 5; k++)
        if ((col[k] = vmr_table_column(t, names[k])) < 0) {
            vmr_table_free(&t);
            return vmr_fail(VMR_ERR_FORMAT, "%s has no column '%s'", path, names[k]);
        }
    size_t n = vmr_table_rows(t);
    for (size_t i = 0; i < n && !st; i++) {
        double row[5];
        /* the solid fractions are "nan" where the classes were undefined */
        for (int k = 0; k < 5 && !st; k++)
            st = vmr_table_number(t, i, col[k], k >= 3, &row[k]);
        if (st)
            vmr_fail_prefix(st, "re-reading the time series");
        else if (push(r, row) != 0)
            st = vmr_fail(VMR_ERR_NOMEM, "out of memory re-reading the time series %s", path);
    }
    vmr_table_free(&t);
    return st;
}

/* The series a checkpoint continues must hold at least the bytes it counted,
 * with the same CRC32; else rows were lost or changed (truncate() would pad a
 * short file with NUL bytes). 0, or a status after the detail (*refused set
 * when the series does not match); the file is not touched. */
static int verify_series(const char *path, const char *dir, const ts_sum *sum, int *refused)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        *refused = 1;
        return vmr_fail(VMR_ERR_IO, "cannot resume in %s: cannot read the time series %s: %s", dir, path,
                        strerror(errno));
    }
    struct stat st;
    uLong crc = crc32(0L, Z_NULL, 0);
    int rc = 0;
    if (fstat(fd, &st) != 0 || crc_range(fd, 0, st.st_size < sum->bytes ? 0 : sum->bytes, &crc) != 0) {
        rc = vmr_fail(VMR_ERR_IO, "cannot read the time series %s: %s", path, strerror(errno));
    } else if ((long)st.st_size < sum->bytes) {
        *refused = 1;
        rc = vmr_fail(VMR_ERR_TRUNCATED, "refusing to resume in %s: the time series %s has %ld bytes but the "
                      "checkpoint counted %ld: rows were lost; the file is left as it is", dir, path,
                      (long)st.st_size, sum->bytes);
    } else if (crc != sum->crc) {
        *refused = 1;
        rc = vmr_fail(VMR_ERR_CHECKSUM, "refusing to resume in %s: the first %ld bytes of the time series %s have "
                      "CRC32 %08lx, the checkpoint recorded %08lx: the file was changed; it is left as it is", dir,
                      sum->bytes, path, (unsigned long)crc, (unsigned long)sum->crc);
    }
    close(fd);
    return rc;
}

void vmr_segment_remove_checkpoints(const char *dir)
{
    char *c1 = vmr_path_join(dir, "checkpoint.state"), *c2 = vmr_path_join(dir, "checkpoint.prev.state");
    if (c1)
        unlink(c1);
    if (c2)
        unlink(c2);
    free(c1);
    free(c2);
}

/* Temporary files NAME.tmp.PID (src/io.c) and NAME.tmp.PID.N (src/plot.c) of
 * writers killed mid-write are never read again, but a stale checkpoint can be
 * as large as the state and repeated kills would pile them up: remove those
 * whose process is gone. */
static int writer_gone(long pid)
{
    if (kill((pid_t)pid, 0) != 0)
        return errno == ESRCH;
    /* a writer killed together with its parent stays a zombie until init
     * reaps it, which can take a while */
    char path[64], buf[512];
    snprintf(path, sizeof path, "/proc/%ld/stat", pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    const char *rp = strrchr(buf, ')');
    return rp && rp[1] == ' ' && (rp[2] == 'Z' || rp[2] == 'X');
}

void vmr_segment_remove_stale_temps(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        const char *t = strstr(e->d_name, ".tmp.");
        if (!t || !t[5])
            continue;
        char *end;
        long pid = strtol(t + 5, &end, 10);
        if (*end == '.' && end[1] >= '0' && end[1] <= '9')
            strtol(end + 1, &end, 10);
        if (*end || pid <= 0 || pid == (long)getpid() || !writer_gone(pid))
            continue;
        char *p = vmr_path_join(dir, e->d_name);
        if (p)
            unlink(p);
        free(p);
    }
    closedir(d);
}

void vmr_segment_opts_default(vmr_segment_opts *o)
{
    memset(o, 0, sizeof *o);
    o->output_every = 100;
    o->checkpoint_wall = 600.0;
    o->check_every = 10000;
    o->progress_every = 1.0;
}

static int reached(const vmr_segment_opts *o, long step, double strain)
{
    return (o->steps > 0 && step >= o->steps) || (o->strain > 0 && strain >= o->strain * (1 - 1e-9));
}

static void report_progress(const vmr_segment_opts *o, vmr_sim *s, const vmr_segment_result *r, long step,
                            double strain, double elapsed)
{
    vmr_segment_progress pg;
    memset(&pg, 0, sizeof pg);
    pg.step = step;
    pg.strain = strain;
    double frac = 0;
    if (o->strain > 0) {
        frac = strain / o->strain;
        pg.by_strain = 1;
    }
    if (o->steps > 0) {
        double fs = (double)step / (double)o->steps;
        if (fs > frac) {
            frac = fs;
            pg.by_strain = 0;
        }
    }
    pg.fraction = frac;
    pg.steps_per_second = r->steps / (r->wall_dyn > 0 ? r->wall_dyn : 1e-9);
    pg.t1_events = vmr_sim_t1_count(s) - r->t1_0;
    pg.eta_seconds = frac > 0 ? elapsed * (1 - frac) / frac : -1;
    o->progress(&pg, o->progress_user);
}

int vmr_segment_run(vmr_sim **sp, const char *dir, const vmr_segment_opts *o, int resume, char **meta_out,
                    vmr_segment_result *r)
{
    memset(r, 0, sizeof *r);
    r->bowtie_first_step = -1;
    if (meta_out)
        *meta_out = NULL;
    if (!sp || !dir || !o || (resume ? *sp != NULL : *sp == NULL) || o->output_every <= 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_segment_run: %s",
                        !sp || !dir || !o ? "NULL argument"
                        : o->output_every <= 0 ? "output_every must be positive"
                        : resume ? "*s must be NULL with resume" : "*s is NULL");
    char *tsp = vmr_path_join(dir, "timeseries.csv"), *tsq = vmr_path_join(dir, "timeseries.csv.partial");
    char *fin = vmr_path_join(dir, "final.state");
    FILE *ts = NULL;
    int rc = VMR_ERR_NOMEM;
    char *user = NULL;
    if (!tsp || !tsq || !fin) {
        vmr_fail(rc, "out of memory");
        goto out;
    }
    vmr_segment_remove_stale_temps(dir);
    ts_sum sum = {0, crc32(0L, Z_NULL, 0)};
    if (resume) {
        char *htxt = NULL;
        if ((rc = load_ckpt(dir, sp, &sum, r, &user, &htxt, NULL)) != 0) {
            r->refused = 1;
            goto out;
        }
        if (o->hooks && o->hooks->load && o->hooks->load(o->hooks->user, htxt ? htxt : "") != 0) {
            rc = vmr_fail(VMR_ERR_FORMAT, "cannot restore the accumulated observables of the checkpoint in %s",
                          dir);
            r->refused = 1;
            free(htxt);
            vmr_sim_free(sp);
            goto out;
        }
        free(htxt);
        r->resumed = 1;
        /* stopped after the complete series was renamed but before the
         * checkpoints were removed: that series starts with the checkpoint's
         * bytes, so take it back and rewind it like the partial one */
        int complete = !vmr_path_exists(tsq) && vmr_path_exists(tsp);
        if ((rc = verify_series(complete ? tsp : tsq, dir, &sum, &r->refused)) != 0) {
            vmr_sim_free(sp); /* refused: the caller gets no simulation */
            goto out;
        }
        rc = VMR_ERR_IO;
        if (complete && rename(tsp, tsq) != 0) {
            vmr_fail(rc, "cannot reopen %s to resume: %s", tsp, strerror(errno));
            goto out;
        }
        if (truncate(tsq, sum.bytes) != 0) {
            vmr_fail(rc, "cannot rewind %s to the checkpoint: %s", tsq, strerror(errno));
            goto out;
        }
        if ((rc = reload_series(tsq, r)) != 0)
            goto out;
        rc = VMR_ERR_IO;
        /* read and write: each checkpoint reads the new rows back for the CRC32 */
        ts = fopen(tsq, "a+");
        if (ts && fseek(ts, 0, SEEK_END) != 0) {
            fclose(ts);
            ts = NULL;
        }
    } else {
        rc = VMR_ERR_IO;
        r->step0 = vmr_sim_step_count(*sp);
        r->strain0 = vmr_sim_strain(*sp);
        r->time0 = vmr_sim_time(*sp);
        r->t1_0 = vmr_sim_t1_count(*sp);
        r->t1r_0 = vmr_sim_t1_refused(*sp);
        /* checkpoints left in dir by an earlier, unfinished run describe a
         * series that "w" is about to truncate: resuming one of them later
         * would splice that run onto this one */
        vmr_segment_remove_checkpoints(dir);
        ts = fopen(tsq, "w+");
        if (ts)
            fputs(TS_HEADER, ts);
    }
    if (!ts) {
        vmr_fail(rc, "cannot write %s: %s", tsq, strerror(errno));
        goto out;
    }
    vmr_sim *s = *sp;
    vmr_observables ob;
    memset(&ob, 0, sizeof ob);
    const double wall0 = vmr_wall_now();
    double last_prog = wall0, last_ckpt = wall0;
    long since_ckpt = 0;
    int st = VMR_OK;
    const vmr_segment_hooks *hk = o->hooks;
    if (!resume) {
        double v[5];
        int wr = write_row(ts, s, r, o->classes, &ob, v);
        if (wr != 0 || push(r, v) != 0) {
            rc = wr == -2 ? VMR_ERR_BLOWUP : vmr_fail(VMR_ERR_IO, "cannot write %s: %s", tsq, strerror(errno));
            goto out;
        }
        if (hk && hk->on_row && hk->on_row(s, v[0], hk->user) != 0) {
            rc = vmr_fail(VMR_ERR_IO, "an observer of the segment in %s failed at step 0", dir);
            goto out;
        }
    }
    for (;;) {
        long step = vmr_sim_step_count(s) - r->step0;
        double strain = fabs(vmr_sim_strain(s) - r->strain0);
        if (reached(o, step, strain))
            break;
        if (o->stop && o->stop(o->stop_user)) {
            r->interrupted = 1;
            break;
        }
        double t0 = vmr_wall_now();
        st = vmr_sim_step(s);
        r->wall_dyn += vmr_wall_now() - t0;
        r->steps++;
        since_ckpt++;
        if (!st && o->check_every > 0 && (step + 1) % o->check_every == 0) {
            st = vmr_sim_check(s);
            if (!st) {
                int nb = vmr_sim_self_intersecting(s, NULL);
                r->checks++;
                if (nb > 0 && r->bowtie_checks++ == 0)
                    r->bowtie_first_step = vmr_sim_step_count(s) - r->step0;
                if (nb > r->bowtie_max)
                    r->bowtie_max = nb;
            }
            if (st) {
                report_invariant(s, dir, st);
                break;
            }
        }
        if (st == VMR_ERR_BLOWUP) {
            /* the library's detail names the step, the quantity and the cause */
            char d[900];
            snprintf(d, sizeof d, "%s", vmr_error_detail());
            vmr_fail(st, "%s%s", d, kept_note(dir));
            break;
        }
        if (st) {
            vmr_fail_prefix(st, "during the run");
            break;
        }
        step++;
        strain = fabs(vmr_sim_strain(s) - r->strain0);
        int last = reached(o, step, strain);
        if (step % o->output_every == 0 || last) {
            double v[5];
            int wr = write_row(ts, s, r, o->classes, &ob, v);
            if (wr != 0 || push(r, v) != 0) {
                if (wr == -2) {
                    st = VMR_ERR_BLOWUP;
                    char d[900];
                    snprintf(d, sizeof d, "%s", vmr_error_detail());
                    vmr_fail(st, "%s%s", d, kept_note(dir));
                    break;
                }
                st = vmr_fail(VMR_ERR_IO, "cannot write %s: %s", tsq, strerror(errno));
                break;
            }
            if (hk && hk->on_row && hk->on_row(s, v[0], hk->user) != 0) {
                st = vmr_fail(VMR_ERR_IO, "an observer of the segment in %s failed at step %ld", dir, step);
                break;
            }
            if (!last && o->done && r->n % (r->n / 50 > 10 ? r->n / 50 : 10) == 0 && o->done(r, o->done_user)) {
                r->done_early = 1;
                break;
            }
            double now = vmr_wall_now();
            if (!last && ((o->checkpoint_steps > 0 && since_ckpt >= o->checkpoint_steps) ||
                          (o->checkpoint_wall > 0 && now - last_ckpt >= o->checkpoint_wall))) {
                int wc = write_checkpoint(s, dir, ts, &sum, r, o->meta, o->origin, hk);
                if (wc != 0) {
                    st = wc;
                    break;
                }
                since_ckpt = 0;
                last_ckpt = now;
            }
            if (o->progress && now - last_prog >= o->progress_every) {
                last_prog = now;
                report_progress(o, s, r, step, strain, now - wall0);
            }
        }
    }
    r->last = ob;
    if (st) {
        fclose(ts);
        ts = NULL;
        rc = st;
        goto out;
    }
    if (r->interrupted) {
        /* the last row may be mid-interval: the checkpoint records the series up to here */
        rc = write_checkpoint(s, dir, ts, &sum, r, o->meta, o->origin, hk);
        fclose(ts);
        ts = NULL;
        if (rc == 0)
            rc = vmr_fail(VMR_ERR_INTERRUPTED, "the segment in %s was stopped; its checkpoint is written", dir);
        goto out;
    }
    int ok = fflush(ts) == 0 && fsync(fileno(ts)) == 0;
    ok = fclose(ts) == 0 && ok;
    ts = NULL;
    /* the final state must read back (vmr_sim_check is the reader's check),
     * and the series is complete only with it */
    if (ok && (st = vmr_sim_check(s)) != 0) {
        rc = report_invariant(s, dir, st);
        goto out;
    }
    if (!ok || rename(tsq, tsp) != 0) {
        rc = vmr_fail(VMR_ERR_IO, "cannot complete %s: %s", tsp, strerror(errno));
        goto out;
    }
    st = vmr_sim_save(s, fin);
    if (st) {
        rc = vmr_fail_prefix(st, "saving the final state");
        goto out;
    }
    /* again at the end: a writer killed just before this segment started may
     * have been still exiting then */
    vmr_segment_remove_stale_temps(dir);
    /* the run is complete: its checkpoints are no longer needed */
    if (!o->keep_checkpoints)
        vmr_segment_remove_checkpoints(dir);
    rc = VMR_OK;
out:
    if (ts)
        fclose(ts);
    if (meta_out)
        *meta_out = user;
    else
        free(user);
    free(tsp);
    free(tsq);
    free(fin);
    return rc;
}
