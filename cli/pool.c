/* Worker pool size and ETA of `vmrheo sweep` (cli/pool.h). */
#define _GNU_SOURCE
#include "pool.h"
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int vmr_cli_cpu_max_cpus(const char *text)
{
    char q[32];
    double period = 0;
    if (!text || sscanf(text, "%31s %lf", q, &period) < 1 || strcmp(q, "max") == 0)
        return 0;
    char *end;
    double quota = strtod(q, &end);
    if (*end || !(quota > 0))
        return 0;
    if (!(period > 0))
        period = 100000; /* the kernel's default period when only the quota is given */
    double c = ceil(quota / period);
    return c < 1 ? 1 : c > 1e6 ? 1000000 : (int)c;
}

int vmr_cli_cfs_cpus(const char *quota, const char *period)
{
    if (!quota || !period)
        return 0;
    char *e1, *e2;
    double q = strtod(quota, &e1), p = strtod(period, &e2);
    if (e1 == quota || e2 == period || !(q > 0) || !(p > 0))
        return 0;
    double c = ceil(q / p);
    return c < 1 ? 1 : c > 1e6 ? 1000000 : (int)c;
}

/* the first line of a small file, or NULL */
static char *read_small(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    char *buf = malloc(256);
    if (buf && !fgets(buf, 256, f)) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

static int tighter(int a, int b) { return a == 0 ? b : b == 0 ? a : a < b ? a : b; }

/* min over DIR/PATH, its parents, ..., DIR of the quota in the file(s) */
static int walk(const char *dir, const char *path, int v2)
{
    size_t n = strlen(dir) + strlen(path) + 32;
    char *p = malloc(n);
    if (!p)
        return 0;
    int best = 0;
    snprintf(p, n, "%s%s%s", dir, path[0] == '/' ? "" : "/", path);
    size_t root_len = strlen(dir);
    for (;;) {
        size_t l = strlen(p);
        while (l > root_len && p[l - 1] == '/')
            p[--l] = '\0';
        char *f = malloc(l + 32);
        if (!f)
            break;
        if (v2) {
            snprintf(f, l + 32, "%s/cpu.max", p);
            char *t = read_small(f);
            best = tighter(best, vmr_cli_cpu_max_cpus(t));
            free(t);
        } else {
            snprintf(f, l + 32, "%s/cpu.cfs_quota_us", p);
            char *q = read_small(f);
            snprintf(f, l + 32, "%s/cpu.cfs_period_us", p);
            char *t = read_small(f);
            best = tighter(best, vmr_cli_cfs_cpus(q, t));
            free(q);
            free(t);
        }
        free(f);
        if (l <= root_len)
            break;
        char *slash = strrchr(p + root_len, '/');
        if (!slash)
            break;
        *slash = '\0';
    }
    free(p);
    return best;
}

int vmr_cli_cgroup_cpus(const char *root, const char *proc_cgroup)
{
    int best = 0;
    const char *line = proc_cgroup;
    while (line && *line) {
        const char *eol = strchr(line, '\n');
        size_t len = eol ? (size_t)(eol - line) : strlen(line);
        char buf[4096];
        if (len < sizeof buf) {
            memcpy(buf, line, len);
            buf[len] = '\0';
            /* ID:CONTROLLERS:PATH */
            char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
            if (c1 && c2) {
                *c2 = '\0';
                const char *ctrl = c1 + 1, *path = c2 + 1;
                char d[4096];
                if (*ctrl == '\0') { /* v2 (unified) hierarchy */
                    snprintf(d, sizeof d, "%s", root);
                    best = tighter(best, walk(d, path, 1));
                    snprintf(d, sizeof d, "%s/unified", root);
                    best = tighter(best, walk(d, path, 1));
                } else {
                    int has_cpu = 0;
                    char cl[256];
                    snprintf(cl, sizeof cl, "%s", ctrl);
                    for (char *sv, *tok = strtok_r(cl, ",", &sv); tok; tok = strtok_r(NULL, ",", &sv))
                        has_cpu |= strcmp(tok, "cpu") == 0;
                    if (has_cpu) {
                        static const char *const mounts[] = {"cpu", "cpu,cpuacct", "cpuacct,cpu"};
                        for (int k = 0; k < 3; k++) {
                            snprintf(d, sizeof d, "%s/%s", root, mounts[k]);
                            best = tighter(best, walk(d, path, 0));
                        }
                    }
                }
            }
        }
        line = eol ? eol + 1 : NULL;
    }
    return best;
}

int vmr_cli_usable_cpus(int *affinity, int *quota)
{
    int aff = 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        aff = CPU_COUNT(&set);
    if (aff <= 0) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        aff = nc > 0 ? (int)nc : 1;
    }
    int q = 0;
    FILE *f = fopen("/proc/self/cgroup", "r");
    if (f) {
        char text[16384];
        size_t k = fread(text, 1, sizeof text - 1, f);
        text[k] = '\0';
        fclose(f);
        q = vmr_cli_cgroup_cpus("/sys/fs/cgroup", text);
    }
    if (affinity)
        *affinity = aff;
    if (quota)
        *quota = q;
    int n = q > 0 && q < aff ? q : aff;
    return n > 0 ? n : 1;
}

double vmr_cli_sweep_eta(const vmr_cli_eta_point *pts, int n, int workers, double now)
{
    /* least squares of the finished points' wall times d = a + b s */
    double k = 0, ss = 0, sd = 0, sss = 0, ssd = 0;
    for (int i = 0; i < n; i++)
        if (pts[i].finished_now) {
            double s = pts[i].steps, d = pts[i].end - pts[i].start;
            k++;
            ss += s;
            sd += d;
            sss += s * s;
            ssd += s * d;
        }
    if (k == 0)
        return -1;
    double a = 0, b = 0, var = k * sss - ss * ss;
    if (var > 1e-9 * k * sss) {
        b = (k * ssd - ss * sd) / var;
        a = (sd - b * ss) / k;
    }
    if (!(var > 1e-9 * k * sss) || a < 0) { /* one step count seen, or no overhead: time per step */
        a = 0;
        b = sss > 0 ? ssd / sss : 0;
    } else if (b < 0) { /* cost does not grow with steps: time per point */
        b = 0;
        a = sd / k;
    }
    double left = 0, longest = 0;
    for (int i = 0; i < n; i++) {
        if (pts[i].state != 0 && pts[i].state != 1)
            continue;
        double t = a + b * pts[i].steps;
        if (pts[i].state == 1)
            t = t > now - pts[i].start ? t - (now - pts[i].start) : 0;
        left += t;
        if (t > longest)
            longest = t;
    }
    double eta = left / (workers > 0 ? workers : 1);
    return eta > longest ? eta : longest;
}
