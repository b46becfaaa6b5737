/* Standalone driver of the fuzz targets, for builds without libFuzzer (gcc).
 *
 *   fuzz_replay_TARGET [-n ITERATIONS] [-s SEED] [-t SECONDS] [-o CRASHFILE] PATH...
 *
 * Feeds every file of the PATHs (files, or directories: their regular files
 * in name order) to LLVMFuzzerTestOneInput, then ITERATIONS inputs made by
 * random mutations of them (bit flips, byte and integer overwrites, deleted,
 * duplicated and inserted ranges, truncation, splices of two files, text
 * tokens) from a fixed SEED, so that a run is reproducible. -t caps the run
 * time (the mutations stop early, which is reported). Exits 1 when a target
 * returns non-zero; a target that aborts or crashes kills the process (under
 * the sanitizers too), after the offending input was written to CRASHFILE
 * (default fuzz-replay-crash.bin) so that it can be replayed alone.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fuzz.h"

#if defined(__SANITIZE_ADDRESS__)
#define VMR_REPLAY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VMR_REPLAY_ASAN 1
#endif
#endif
#ifdef VMR_REPLAY_ASAN
#include <sanitizer/common_interface_defs.h>
#endif

#define MAX_INPUT (64 * 1024)

typedef struct {
    unsigned char *data;
    size_t len;
    char *name;
} input;

static input *inputs;
static size_t ninputs, cap_inputs;

/* The input being run, for the crash report. */
static const unsigned char *cur_data;
static size_t cur_len;
static const char *crash_path = "fuzz-replay-crash.bin";
static char cur_label[600];

static void dump_current(void)
{
    if (!cur_data)
        return;
    int fd = open(crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
        size_t done = 0;
        while (done < cur_len) {
            ssize_t w = write(fd, cur_data + done, cur_len - done);
            if (w <= 0)
                break;
            done += (size_t)w;
        }
        close(fd);
    }
    const char *msg = "fuzz_replay: the failing input was written to ";
    ssize_t ignored = write(2, msg, strlen(msg));
    ignored = write(2, crash_path, strlen(crash_path));
    ignored = write(2, " (", 2);
    ignored = write(2, cur_label, strlen(cur_label));
    ignored = write(2, ")\n", 2);
    (void)ignored;
}

static void on_signal(int sig)
{
    dump_current();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* splitmix64: small, fast, and the same everywhere */
static uint64_t rng_state;
static uint64_t rnd(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static size_t below(size_t n) { return n ? (size_t)(rnd() % n) : 0; }

static int add_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fuzz_replay: cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    unsigned char *buf = malloc(MAX_INPUT);
    size_t n = buf ? fread(buf, 1, MAX_INPUT, f) : 0;
    fclose(f);
    if (!buf)
        return -1;
    if (ninputs == cap_inputs) {
        size_t nc = cap_inputs ? 2 * cap_inputs : 64;
        input *ni = realloc(inputs, nc * sizeof *ni);
        if (!ni) {
            free(buf);
            return -1;
        }
        inputs = ni;
        cap_inputs = nc;
    }
    inputs[ninputs].data = buf;
    inputs[ninputs].len = n;
    inputs[ninputs].name = strdup(path);
    ninputs++;
    return 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int add_path(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "fuzz_replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode))
        return add_file(path);
    DIR *d = opendir(path);
    if (!d) {
        fprintf(stderr, "fuzz_replay: cannot read %s: %s\n", path, strerror(errno));
        return -1;
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        size_t l = strlen(path) + strlen(e->d_name) + 2;
        char *full = malloc(l);
        if (!full) {
            rc = -1;
            break;
        }
        snprintf(full, l, "%s/%s", path, e->d_name);
        if (stat(full, &st) != 0 || !S_ISREG(st.st_mode)) {
            free(full);
            continue;
        }
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **nn = realloc(names, cap * sizeof *nn);
            if (!nn) {
                free(full);
                rc = -1;
                break;
            }
            names = nn;
        }
        names[n++] = full;
    }
    closedir(d);
    if (n > 1)
        qsort(names, n, sizeof *names, cmp_str);
    for (size_t i = 0; i < n; i++) {
        if (rc == 0)
            rc = add_file(names[i]);
        free(names[i]);
    }
    free(names);
    return rc;
}

static const char *const tokens[] = {
    ",", "\n", "\r\n", "=", "[", "]", "#", ";", " ", "\t", "\"", ".", "-", "+", "e", "E",
    "0", "1", "9", "nan", "inf", "1e308", "-1e-320", "0x1p-1074", "4294967296", ", ,",
    "[tissue]", "[run]", "[flowcurve]", "[sweep]", "N = ", "values = ", "A0 = ", "seed = ",
    "sigma", "gdot", "steady", "control", "counts", "meta", "VMRSTATE",
};

static int run_one(const unsigned char *d, size_t n)
{
    cur_data = d;
    cur_len = n;
    return LLVMFuzzerTestOneInput(d, n);
}

/* One to four mutations of buf (length *len, capacity MAX_INPUT). */
static void mutate(unsigned char *buf, size_t *len)
{
    int k = 1 + (int)below(4);
    for (int m = 0; m < k; m++) {
        size_t n = *len;
        switch (below(10)) {
        case 0: /* flip a bit */
            if (n)
                buf[below(n)] ^= (unsigned char)(1u << below(8));
            break;
        case 1: /* random byte */
            if (n)
                buf[below(n)] = (unsigned char)rnd();
            break;
        case 2: { /* interesting byte */
            static const unsigned char v[] = {0, 1, 0x7f, 0x80, 0xff, '\n', ',', '0'};
            if (n)
                buf[below(n)] = v[below(sizeof v)];
            break;
        }
        case 3: { /* interesting little-endian integer (4 or 8 bytes) */
            static const uint64_t v[] = {0, 1, 3, 4, 16, 0x7fffffff, 0x80000000, 0xffffffff,
                                         0x100000000ull, 0x7fffffffffffffffull, ~0ull, 10001};
            size_t w = below(2) ? 8 : 4;
            if (n >= w) {
                uint64_t x = v[below(sizeof v / sizeof v[0])];
                memcpy(buf + below(n - w + 1), &x, w);
            }
            break;
        }
        case 4: { /* delete a range */
            if (n) {
                size_t a = below(n), l = 1 + below(n - a < 64 ? n - a : 64);
                memmove(buf + a, buf + a + l, n - a - l);
                *len = n - l;
            }
            break;
        }
        case 5: { /* duplicate a range */
            if (n) {
                size_t a = below(n), l = 1 + below(n - a < 256 ? n - a : 256);
                if (n + l <= MAX_INPUT) {
                    size_t at = below(n + 1);
                    unsigned char tmp[256];
                    memcpy(tmp, buf + a, l);
                    memmove(buf + at + l, buf + at, n - at);
                    memcpy(buf + at, tmp, l);
                    *len = n + l;
                }
            }
            break;
        }
        case 6: /* truncate */
            *len = below(n + 1);
            break;
        case 7: { /* splice: the tail of another input */
            const input *o = &inputs[below(ninputs)];
            size_t at = below(n + 1), from = below(o->len + 1), l = o->len - from;
            if (at + l > MAX_INPUT)
                l = MAX_INPUT - at;
            memcpy(buf + at, o->data + from, l);
            *len = at + l;
            break;
        }
        default: { /* insert a token of the text formats */
            const char *t = tokens[below(sizeof tokens / sizeof tokens[0])];
            size_t l = strlen(t), at = below(n + 1);
            if (n + l <= MAX_INPUT) {
                memmove(buf + at + l, buf + at, n - at);
                memcpy(buf + at, t, l);
                *len = n + l;
            }
            break;
        }
        }
    }
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    long iterations = 1000;
    unsigned long long seed = 1;
    double max_seconds = 0;
    int opt;
    while ((opt = getopt(argc, argv, "n:s:t:o:")) != -1) {
        switch (opt) {
        case 'n':
            iterations = strtol(optarg, NULL, 10);
            break;
        case 's':
            seed = strtoull(optarg, NULL, 0);
            break;
        case 't':
            max_seconds = strtod(optarg, NULL);
            break;
        case 'o':
            crash_path = optarg;
            break;
        default:
            fprintf(stderr, "usage: %s [-n ITERATIONS] [-s SEED] [-t SECONDS] [-o CRASHFILE] PATH...\n",
                    argv[0]);
            return 2;
        }
    }
    if (optind >= argc) {
        fprintf(stderr, "usage: %s [-n ITERATIONS] [-s SEED] [-t SECONDS] [-o CRASHFILE] PATH...\n", argv[0]);
        return 2;
    }
    for (int i = optind; i < argc; i++)
        if (add_path(argv[i]) != 0)
            return 2;
    if (ninputs == 0) {
        fprintf(stderr, "fuzz_replay: no input files\n");
        return 2;
    }
    signal(SIGSEGV, on_signal);
    signal(SIGABRT, on_signal);
    signal(SIGBUS, on_signal);
    signal(SIGFPE, on_signal);
    signal(SIGILL, on_signal);
#ifdef VMR_REPLAY_ASAN
    __sanitizer_set_death_callback(dump_current);
#endif
    double t0 = now();
    for (size_t i = 0; i < ninputs; i++) {
        snprintf(cur_label, sizeof cur_label, "file %s", inputs[i].name);
        if (run_one(inputs[i].data, inputs[i].len) != 0) {
            fprintf(stderr, "fuzz_replay: the target returned non-zero on %s\n", inputs[i].name);
            return 1;
        }
    }
    rng_state = seed;
    unsigned char *buf = malloc(MAX_INPUT);
    if (!buf)
        return 2;
    long done = 0;
    for (; done < iterations; done++) {
        if (max_seconds > 0 && (done & 15) == 0 && now() - t0 > max_seconds)
            break;
        const input *base = &inputs[below(ninputs)];
        size_t len = base->len;
        memcpy(buf, base->data, len);
        mutate(buf, &len);
        snprintf(cur_label, sizeof cur_label, "seed %llu, mutation %ld of %s", seed, done, base->name);
        if (run_one(buf, len) != 0) {
            fprintf(stderr, "fuzz_replay: the target returned non-zero (%s)\n", cur_label);
            dump_current();
            return 1;
        }
    }
    free(buf);
    printf("fuzz_replay: %zu files and %ld mutations (seed %llu) in %.2f s%s: no failure\n", ninputs, done, seed,
           now() - t0, done < iterations ? ", stopped early by -t" : "");
    for (size_t i = 0; i < ninputs; i++) {
        free(inputs[i].data);
        free(inputs[i].name);
    }
    free(inputs);
    return 0;
}
