/* The CLI's configuration: one table describes every key (type, default,
 * range, documentation); parsing (inih), overrides, printing and run.json
 * are all driven by it. */
#define _POSIX_C_SOURCE 200809L
#include "config.h"
#include "vmrheo/io.h"
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef enum { K_INT, K_LONG, K_DBL, K_U64, K_A0, K_CHOICE, K_LIST } ktype;

typedef struct {
    const char *section, *key;
    ktype type;
    size_t off;
    double lo, hi;       /* inclusive range for numbers (list entries too) */
    const char *doc;
    const char *choices; /* K_CHOICE: "a|b|c", stored as the index */
} cfg_key;

#define P(f) offsetof(vmr_cli_config, p.f)
#define C(f) offsetof(vmr_cli_config, f)
static const cfg_key keys[] = {
    {"tissue", "N", K_INT, P(N), 4, 5e7, "number of cells", NULL},
    {"tissue", "p0", K_DBL, P(p0), 1e-6, 100, "target shape index P0 / sqrt(A0)", NULL},
    {"tissue", "KA", K_DBL, P(KA), 0, 1e6, "area modulus (H = KA (A - A0)^2 + KP (P - P0)^2)", NULL},
    {"tissue", "KP", K_DBL, P(KP), 0, 1e6, "perimeter modulus", NULL},
    {"tissue", "line_tension", K_DBL, P(force_param[0]), -1e6, 1e6,
     "uniform tension Lambda of every edge, H += Lambda sum_e l_e (force term line_tension, active when nonzero)",
     NULL},
    {"tissue", "A0", K_A0, P(A0), 1e-9, 1e9, "preferred areas of the species, equal shares (comma list)", NULL},
    {"tissue", "seed", K_U64, P(seed), 0, 0, "seed of the tessellation and of the noise", NULL},
    {"prepare", "T_hot", K_DBL, C(T_hot), 0, 1e3, "temperature of the hot run before the quench", NULL},
    {"prepare", "time_hot", K_DBL, C(time_hot), 0, 1e9, "duration of the hot run (time units)", NULL},
    {"prepare", "force_tol", K_DBL, C(force_tol), 1e-14, 1e3, "FIRE stops when max |F| is below this", NULL},
    {"prepare", "max_iter", K_LONG, C(max_iter), 1, 1e12, "FIRE iteration limit", NULL},
    {"prepare", "minimizer", K_CHOICE, C(prep_minimizer), 0, 0,
     "fire: FIRE of Bitzek et al. 2006; fire2: FIRE 2.0 of Guenole et al. 2020", "fire|fire2"},
    {"prepare", "t1_max_per_edge", K_INT, C(prep_t1_max_per_edge), 0, 1e6,
     "flips of one edge per minimisation round; stops T1 cycles (0: no limit)", NULL},
    {"prepare", "t1_rounds", K_INT, C(prep_t1_rounds), 1, 1e6,
     "minimisation rounds: a converged state with a frozen edge below the T1 threshold starts another", NULL},
    {"prepare", "allow_unconverged", K_INT, C(prep_allow_unconverged), 0, 1,
     "1: go on from a prepared state that did not converge (flagged); 0: refuse (exit 2)", NULL},
    {"dynamics", "T", K_DBL, P(T), 0, 1e3, "temperature: <f f> = 2 xi T delta", NULL},
    {"dynamics", "dt", K_DBL, P(dt), 1e-12, 10, "time step", NULL},
    {"dynamics", "xi", K_DBL, P(xi), 1e-12, 1e12, "friction coefficient", NULL},
    {"t1", "threshold", K_DBL, P(t1_threshold), 0, 10, "edges shorter than this undergo a T1", NULL},
    {"t1", "new_length", K_DBL, P(t1_new_length), 1.0000001, 20,
     "length of the new edge after a T1, in thresholds", NULL},
    {"shear", "mode", K_CHOICE, P(shear_mode), 0, 0, "rate (constant gdot) or stress (feedback on gdot)",
     "rate|stress"},
    {"shear", "rate", K_DBL, P(rate), -1e6, 1e6, "shear rate gdot (initial rate under stress control)", NULL},
    {"shear", "stress", K_DBL, P(stress), -1e6, 1e6, "target shear stress sigma0 (stress control)", NULL},
    {"shear", "B", K_DBL, P(B), 0, 1e9, "feedback gain: d gdot/dt = B (sigma0 - sigma)", NULL},
    {"stress", "convention", K_CHOICE, P(stress_convention), 0, 0,
     "paper (own-cell tension, half the virial shear) or virial", "paper|virial"},
    {"run", "steps", K_LONG, C(steps), 0, 1e15, "stop after this many steps (0: not set)", NULL},
    {"run", "strain", K_DBL, C(strain), 0, 1e9, "stop when |strain| reaches this (0: not set)", NULL},
    {"run", "output_every", K_LONG, C(output_every), 1, 1e15, "steps between rows of timeseries.csv", NULL},
    {"run", "progress_every", K_DBL, C(progress_every), 0.05, 1e6, "seconds between progress lines", NULL},
    {"run", "checkpoint_every", K_LONG, C(checkpoint_every), 0, 1e15,
     "steps between checkpoints (0: none; checkpoints fall on output rows)", NULL},
    {"run", "checkpoint_wall", K_DBL, C(checkpoint_wall), 0, 1e9,
     "seconds between checkpoints (0: none)", NULL},
    {"run", "check_every", K_LONG, C(check_every), 0, 1e15,
     "steps between checks of the invariants (finite positions, positive areas summing to the box, "
     "topology); 0: none", NULL},
    {"flowcurve", "control", K_CHOICE, C(fc_control), 0, 0, "rate: impose shear rates; stress: impose stresses",
     "rate|stress"},
    {"flowcurve", "values", K_LIST, C(fc_values), -1e6, 1e6,
     "control values (comma list); empty: a log range from min to max", NULL},
    {"flowcurve", "min", K_DBL, C(fc_min), 1e-12, 1e6, "smallest control value of the log range", NULL},
    {"flowcurve", "max", K_DBL, C(fc_max), 1e-12, 1e6, "largest control value of the log range", NULL},
    {"flowcurve", "points", K_INT, C(fc_points), 1, VMR_CLI_MAXLIST, "number of values of the log range", NULL},
    {"flowcurve", "start", K_CHOICE, C(fc_start), 0, 0,
     "previous: each point continues from the last one; prepared: each starts afresh", "previous|prepared"},
    {"flowcurve", "ramp", K_CHOICE, C(fc_ramp), 0, 0, "order of the values: up, down, or up then down",
     "up|down|updown"},
    {"flowcurve", "point_strain", K_DBL, C(fc_point_strain), 0, 1e9,
     "strain run at each point (0: not set)", NULL},
    {"flowcurve", "point_steps", K_LONG, C(fc_point_steps), 0, 1e15,
     "steps run at each point (0: not set); needed under stress control", NULL},
    {"flowcurve", "transient_strain", K_DBL, C(fc_transient), 0, 1e9,
     "strain cut from the start of each point before averaging", NULL},
    {"flowcurve", "min_blocks", K_INT, C(fc_min_blocks), 4, 1e6,
     "fewest independent blocks a steady average needs", NULL},
    {"flowcurve", "drift_threshold", K_DBL, C(fc_drift), 0, 1e6,
     "largest |mean(2nd half) - mean(1st half)| / error of a steady point", NULL},
    {"relax", "p0", K_LIST, C(rx_p0), 1e-6, 100, "shape indices (comma list; empty: tissue.p0)", NULL},
    {"relax", "runs", K_INT, C(rx_runs), 1, 10000,
     "independent runs per p0 (seeds tissue.seed, tissue.seed + 1, ...)", NULL},
    {"relax", "time", K_DBL, C(rx_time), 1e-9, 1e12, "measured time of each run", NULL},
    {"relax", "equilibrate", K_DBL, C(rx_equilibrate), 0, 1e12,
     "time at dynamics.T before the measurement starts", NULL},
    {"relax", "sample_every", K_LONG, C(rx_sample_every), 1, 1e12, "steps between samples of the centres", NULL},
    {"relax", "samples", K_INT, C(rx_samples), 16, 1e7,
     "most samples kept per run (the interval grows for long runs)", NULL},
    {"relax", "cutoff", K_DBL, C(rx_cutoff), 1e-9, 1e6, "overlap cutoff a: w = 1 when |d| < a", NULL},
    {"relax", "centre", K_CHOICE, C(rx_centre), 0, 0, "cell centre: mean of its vertices, or area centroid",
     "vertices|centroid"},
    {"relax", "lags", K_INT, C(rx_lags), 4, 10000, "points of the logarithmic lag grid", NULL},
    {"relax", "origins", K_INT, C(rx_origins), 1, 1e7, "most time origins averaged per lag", NULL},
    {"observe", "perimeter_threshold", K_DBL, C(ob_perim_thr), 0, 1e6,
     "a cell is solid-like when |P/sqrt(A0) - p0| exceeds this", NULL},
    {"observe", "stress_threshold", K_DBL, C(ob_stress_thr), 0, 1e6,
     "a cell is solid-like when its stress measure exceeds this in magnitude", NULL},
    {"observe", "stress_measure", K_CHOICE, C(ob_measure), 0, 0,
     "cell stress measure of the classes: sigma_xy, shear_magnitude or deviatoric_norm",
     "sigma_xy|shear_magnitude|deviatoric_norm"},
    {"observe", "hist_bins", K_INT, C(ob_hist_bins), 1, 100000, "bins of P(sigma_i)", NULL},
    {"observe", "hist_min", K_DBL, C(ob_hist_min), -1e6, 1e6, "lower end of P(sigma_i)", NULL},
    {"observe", "hist_max", K_DBL, C(ob_hist_max), -1e6, 1e6, "upper end of P(sigma_i)", NULL},
    {"observe", "orient_bins", K_INT, C(ob_orient_bins), 1, 3600, "angular bins of the orientation histogram", NULL},
    {"observe", "from_strain", K_DBL, C(ob_from_strain), 0, 1e9,
     "run: histograms accumulate from this strain on (flow-curve points: flowcurve.transient_strain)", NULL},
    {"observe", "frame_every_strain", K_DBL, C(ob_frame_strain), 0, 1e9,
     "run: a picture of the tissue every this much strain (0: none), in DIR/frames", NULL},
    {"observe", "frame_field", K_CHOICE, C(ob_frame_field), 0, 0, "field that colours the frames",
     "aspect_ratio|perimeter_class|stress_class|shape_index|sigma_xy|species|none"},
    {"observe", "trajectory_every", K_LONG, C(ob_traj_every), 0, 1e15,
     "run: a trajectory frame every this many steps (0: none), in DIR/trajectory", NULL},
    {"observe", "trajectory_format", K_CHOICE, C(ob_traj_format), 0, 0,
     "trajectory frames as HDF5 files, as VTK PolyData with a ParaView collection trajectory.pvd, or both",
     "h5|vtp|both"},
    {"sweep", "p0", K_LIST, C(sw_p0), 1e-6, 100, "shape indices (comma list; empty: tissue.p0)", NULL},
    {"sweep", "T", K_LIST, C(sw_T), 0, 1e3, "temperatures (comma list; empty: dynamics.T)", NULL},
    {"sweep", "seeds", K_LIST, C(sw_seeds), 0, 9007199254740992.0,
     "seeds (comma list of integers; empty: tissue.seed)", NULL},
    {"sweep", "values", K_LIST, C(sw_values), -1e6, 1e6,
     "control values (comma list; empty: those of [flowcurve])", NULL},
    {"sweep", "workers", K_INT, C(sw_workers), 0, 4096, "local worker processes (0: one per usable CPU, docs/cluster.md)", NULL},
};
#define NKEYS (sizeof keys / sizeof keys[0])

static int parse_double(const char *v, double *out);

/* Longest value text: a full list of numbers printed with 17 digits. */
#define VALUE_TEXT_MAX (VMR_CLI_MAXLIST * 32)

void vmr_cli_config_default(vmr_cli_config *c)
{
    memset(c, 0, sizeof *c);
    vmr_params_default(&c->p);
    c->T_hot = 0.1;
    c->time_hot = 100.0;
    c->force_tol = 1e-8;
    c->max_iter = 1000000;
    c->prep_minimizer = VMR_MIN_FIRE;
    c->prep_t1_max_per_edge = 10;
    c->prep_t1_rounds = 3;
    c->prep_allow_unconverged = 0;
    c->steps = 0;
    c->strain = 1.0;
    c->output_every = 100;
    c->progress_every = 1.0;
    c->checkpoint_every = 0;
    c->checkpoint_wall = 600.0;
    c->check_every = 10000;
    c->fc_control = 0;
    c->fc_values.n = 0;
    c->fc_min = 1e-4;
    c->fc_max = 1e-1;
    c->fc_points = 7;
    c->fc_start = 0;
    c->fc_ramp = 0;
    c->fc_point_strain = 3.0;
    c->fc_point_steps = 0;
    c->fc_transient = 1.0;
    c->fc_min_blocks = 8;
    c->fc_drift = 3.0;
    c->sw_workers = 0;
    c->ob_perim_thr = 0.02;
    c->ob_stress_thr = 0.02;
    c->ob_measure = 0;
    c->ob_hist_bins = 80;
    c->ob_hist_min = -0.1;
    c->ob_hist_max = 0.3;
    c->ob_orient_bins = 18;
    c->ob_from_strain = 1.0;
    c->ob_frame_strain = 0;
    c->ob_frame_field = 0;
    c->ob_traj_every = 0;
    c->ob_traj_format = 0;
    c->rx_p0.n = 0;
    c->rx_runs = 4;
    c->rx_time = 1000;
    c->rx_equilibrate = 100;
    c->rx_sample_every = 10;
    c->rx_samples = 20000;
    c->rx_cutoff = 0.3;
    c->rx_centre = 0;
    c->rx_lags = 40;
    c->rx_origins = 64;
}

/* Parse "a, b, c" into at most max finite numbers in [lo, hi]. */
static int parse_list(const char *value, double lo, double hi, int max, double *vals, int *n)
{
    char *copy = strdup(value), *save = NULL;
    if (!copy)
        return -1;
    *n = 0;
    for (char *t = strtok_r(copy, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        while (*t == ' ' || *t == '\t')
            t++;
        if (*t == '\0')
            continue;
        double d;
        if (*n == max || parse_double(t, &d) != 0 || !isfinite(d) || d < lo || d > hi) {
            free(copy);
            return -1;
        }
        vals[(*n)++] = d;
    }
    free(copy);
    return 0;
}

int vmr_cli_strtod(const char *text, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(text, &end);
    if (end == text)
        return VMR_CLI_NUM_NAN;
    while (*end == ' ' || *end == '\t')
        end++;
    if (*end != '\0')
        return VMR_CLI_NUM_NAN;
    /* ERANGE: beyond the largest double (+-HUGE_VAL) or below the smallest
     * normal one (1e-310): a number, but not one a double holds */
    if (errno == ERANGE)
        return VMR_CLI_NUM_RANGE;
    if (!isfinite(d))
        return VMR_CLI_NUM_INF;
    *out = d;
    return VMR_CLI_NUM_OK;
}

const char *vmr_cli_num_problem(int code)
{
    switch (code) {
    case VMR_CLI_NUM_NAN: return "is not a number";
    case VMR_CLI_NUM_RANGE: return "is out of range (beyond what a double holds, about 2.2e-308 to 1.8e308 in magnitude)";
    case VMR_CLI_NUM_INF: return "is not a finite number";
    default: return "is valid";
    }
}

int vmr_cli_option_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out)
{
    double d = 0;
    int r = vmr_cli_strtod(text, &d);
    if (r != VMR_CLI_NUM_OK) {
        fprintf(stderr, "vmrheo %s: %s: '%s' %s\n", cmd, opt, text, vmr_cli_num_problem(r));
        return 2;
    }
    if (d < lo || d > hi) {
        fprintf(stderr, "vmrheo %s: %s = %s is out of range [%g, %g]\n", cmd, opt, text, lo, hi);
        return 2;
    }
    *out = d;
    return 0;
}

int vmr_cli_option_integer(const char *cmd, const char *opt, const char *text, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long long x = strtoll(text, &end, 10);
    if (end == text || *end != '\0') {
        double d;
        if (vmr_cli_strtod(text, &d) == VMR_CLI_NUM_OK)
            fprintf(stderr, "vmrheo %s: %s: '%s' is not an integer\n", cmd, opt, text);
        else
            fprintf(stderr, "vmrheo %s: %s: '%s' is not a number\n", cmd, opt, text);
        return 2;
    }
    if (errno == ERANGE || x < lo || x > hi) {
        fprintf(stderr, "vmrheo %s: %s = %s is out of range [%ld, %ld]\n", cmd, opt, text, lo, hi);
        return 2;
    }
    *out = (long)x;
    return 0;
}

static int parse_double(const char *v, double *out)
{
    return vmr_cli_strtod(v, out) == VMR_CLI_NUM_OK ? 0 : -1;
}

int vmr_cli_config_set(vmr_cli_config *c, const char *section, const char *key, const char *value,
                       char *err, size_t errlen)
{
    const cfg_key *k = NULL;
    for (size_t i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
            k = keys + i;
    if (!k) {
        snprintf(err, errlen, "unknown key '%s.%s' (see 'vmrheo config --defaults')", section, key);
        return -1;
    }
    char *base = (char *)c + k->off;
    double d;
    int nr;
    switch (k->type) {
    case K_INT:
    case K_LONG:
    case K_DBL:
        nr = vmr_cli_strtod(value, &d);
        if (nr == VMR_CLI_NUM_RANGE) {
            snprintf(err, errlen, "%s.%s = %s is out of range [%g, %g]", section, key, value, k->lo, k->hi);
            return -1;
        }
        if (nr != VMR_CLI_NUM_OK) {
            snprintf(err, errlen, "%s.%s: '%s' %s", section, key, value, vmr_cli_num_problem(nr));
            return -1;
        }
        if (d < k->lo || d > k->hi) {
            snprintf(err, errlen, "%s.%s = %s is out of range [%g, %g]", section, key, value, k->lo, k->hi);
            return -1;
        }
        if (k->type != K_DBL && d != floor(d)) {
            snprintf(err, errlen, "%s.%s: '%s' is not an integer", section, key, value);
            return -1;
        }
        if (k->type == K_INT)
            *(int *)base = (int)d;
        else if (k->type == K_LONG)
            *(long *)base = (long)d;
        else
            *(double *)base = d;
        return 0;
    case K_U64: {
        char *end;
        errno = 0;
        const char *digits = value;
        while (*digits == ' ' || *digits == '\t')
            digits++; /* strtoull skips blanks, then takes "-1" as 2^64 - 1 */
        if (digits[0] == '-') {
            snprintf(err, errlen, "%s.%s: '%s' must be a non-negative integer", section, key, value);
            return -1;
        }
        unsigned long long u = strtoull(value, &end, 0);
        if (end != value && *end == '\0' && errno == ERANGE) {
            snprintf(err, errlen, "%s.%s = %s is out of range [0, %llu]", section, key, value,
                     (unsigned long long)UINT64_MAX);
            return -1;
        }
        if (end == value || *end != '\0' || errno == ERANGE) {
            snprintf(err, errlen, "%s.%s: '%s' is not a non-negative integer", section, key, value);
            return -1;
        }
        *(uint64_t *)base = (uint64_t)u;
        return 0;
    }
    case K_A0: {
        double vals[VMR_MAX_SPECIES];
        int n = 0;
        if (parse_list(value, k->lo, k->hi, VMR_MAX_SPECIES, vals, &n) != 0 || n == 0) {
            snprintf(err, errlen, "%s.%s: '%s' must be a list of 1 to %d positive numbers", section, key, value,
                     VMR_MAX_SPECIES);
            return -1;
        }
        c->p.n_species = n;
        for (int i = 0; i < VMR_MAX_SPECIES; i++)
            c->p.A0[i] = i < n ? vals[i] : 0.0;
        return 0;
    }
    case K_LIST: {
        vmr_cli_list *l = (vmr_cli_list *)base;
        int n = 0;
        if (parse_list(value, k->lo, k->hi, VMR_CLI_MAXLIST, l->v, &n) != 0) {
            snprintf(err, errlen, "%s.%s: '%s' must be a list of at most %d numbers in [%g, %g]", section, key,
                     value, VMR_CLI_MAXLIST, k->lo, k->hi);
            return -1;
        }
        l->n = n;
        return 0;
    }
    case K_CHOICE: {
        const char *ch = k->choices;
        int idx = 0;
        size_t vl = strlen(value);
        while (ch && *ch) {
            const char *bar = strchr(ch, '|');
            size_t len = bar ? (size_t)(bar - ch) : strlen(ch);
            if (len == vl && strncasecmp(ch, value, len) == 0) {
                *(int *)base = idx;
                return 0;
            }
            idx++;
            ch = bar ? bar + 1 : NULL;
        }
        snprintf(err, errlen, "%s.%s: '%s' must be one of %s", section, key, value, k->choices);
        return -1;
    }
    }
    return -1;
}

/* Lines are read here and handed to inih (ini_parse_stream), which cuts a
 * line longer than its buffer (INI_MAX_LINE, 200 bytes): it would pass the
 * handler the first part of the value (a list silently losing its tail) and
 * report an error, while vmrheo itself writes longer lines (lists of up to
 * VMR_CLI_MAXLIST numbers, e.g. in checkpoints). A long "name = value" line
 * reaches inih as "name=<LONG_MARK>" and the handler takes the value from
 * here, trimmed as inih trims values; other long lines (sections, lines
 * without '=' or ':', huge names) become a line that inih reports as an error. */
#define LONG_MARK "\x01"

typedef struct {
    vmr_cli_config *c;
    char *err;
    size_t errlen;
    int failed;
    const char *text; /* source: the rest of the text */
    char *longval;    /* value of the long line just read, or NULL */
    int lineno;       /* line just read (1-based) */
    int indented;     /* it starts with a blank */
    int fail_line;    /* line of the message in err */
    vmr_cli_ini_seen seen;
} load_ctx;

static int cfg_ini_handler(void *user, const char *section, const char *name, const char *value)
{
    load_ctx *lc = user;
    if (lc->failed)
        return 0;
    if (lc->longval && strcmp(value, LONG_MARK) == 0)
        value = lc->longval;
    if (vmr_cli_ini_check_key(&lc->seen, section, name, lc->lineno, lc->indented, lc->err, lc->errlen) != 0 ||
        vmr_cli_config_set(lc->c, section, name, value, lc->err, lc->errlen) != 0) {
        lc->failed = 1;
        lc->fail_line = lc->lineno;
        return 0;
    }
    return 1;
}

static int is_blank(char ch) { return ch == ' ' || (ch >= '\t' && ch <= '\r'); }

/* ini_reader: the next line, always ending in '\n' and shorter than num. */
static char *cfg_read_line(char *out, int num, void *stream)
{
    load_ctx *lc = stream;
    free(lc->longval);
    lc->longval = NULL;
    if (!*lc->text)
        return NULL;
    const char *eol = strchr(lc->text, '\n');
    const char *line = lc->text;
    size_t len = eol ? (size_t)(eol - line) : strlen(line);
    lc->text = eol ? eol + 1 : line + len;
    lc->lineno++;
    lc->indented = len > 0 && is_blank(line[0]);
    size_t max = (size_t)num - 2; /* room for "\n" and the terminator */
    if (len <= max) {
        memcpy(out, line, len);
        memcpy(out + len, "\n", 2);
        return out;
    }
    const char *s = line, *end = line + len;
    while (s < end && is_blank(*s))
        s++;
    const char *d = s;
    while (d < end && *d != '=' && *d != ':')
        d++;
    size_t nl = (size_t)(d - s), lead = s > line;
    if (s == end || *s == ';' || *s == '#') {
        memcpy(out, "\n", 2); /* blank, or a comment */
        return out;
    }
    if (*s == '[' || d == end || lead + nl + strlen("=" LONG_MARK "\n") > max) {
        memcpy(out, LONG_MARK "\n", sizeof LONG_MARK "\n"); /* an error at this line */
        return out;
    }
    /* the value as inih takes it: up to an inline comment (';' after a blank), trimmed */
    const char *v = d + 1, *ve = v;
    while (ve < end && !(*ve == ';' && ve > v && is_blank(ve[-1])))
        ve++;
    while (v < ve && is_blank(*v))
        v++;
    while (ve > v && is_blank(ve[-1]))
        ve--;
    lc->longval = malloc((size_t)(ve - v) + 1);
    if (!lc->longval) {
        memcpy(out, LONG_MARK "\n", sizeof LONG_MARK "\n");
        return out;
    }
    memcpy(lc->longval, v, (size_t)(ve - v));
    lc->longval[ve - v] = '\0';
    snprintf(out, (size_t)num, "%s%.*s=" LONG_MARK "\n", lead ? " " : "", (int)nl, s);
    return out;
}

static int cfg_parse(load_ctx *lc)
{
    int r = ini_parse_stream(cfg_read_line, lc, cfg_ini_handler, lc);
    free(lc->longval);
    lc->longval = NULL;
    vmr_cli_ini_seen_free(&lc->seen);
    return r;
}

/* inih returns the line of the first error; msg is the handler's, which can
 * be about a later line when the first error was a syntax error */
static void cfg_error(const char *what, int r, const char *msg, int msg_line, char *err, size_t errlen)
{
    if (r == -2)
        snprintf(err, errlen, "out of memory reading %s", what);
    else if (msg[0] && msg_line == r)
        snprintf(err, errlen, "%s:%d: %s", what, r, msg);
    else
        snprintf(err, errlen, "%s:%d: syntax error (expected [section] or key = value)", what, r);
}

int vmr_cli_ini_text_check(const char *what, const unsigned char *data, size_t len, char *err, size_t errlen)
{
    const unsigned char *z = memchr(data, '\0', len);
    if (z) {
        int line = 1;
        for (const unsigned char *q = data; q < z; q++)
            line += *q == '\n';
        snprintf(err, errlen, "%s:%d: a NUL byte: not a text file", what, line);
        return -1;
    }
    return 0;
}

int vmr_cli_ini_read(const char *path, char **out, char *err, size_t errlen)
{
    unsigned char *data = NULL;
    size_t len = 0;
    *out = NULL;
    /* bounded reader of regular files: a directory, a FIFO or /dev/zero is
     * refused instead of read as empty, waited on or read forever */
    if (vmr_read_file_max(path, VMR_READ_MAX_CONFIG, &data, &len) != 0) {
        snprintf(err, errlen, "%s", vmr_error_detail());
        return -1;
    }
    char *text = realloc(data, len + 1);
    if (!text) {
        free(data);
        snprintf(err, errlen, "out of memory reading %s", path);
        return -2;
    }
    text[len] = '\0';
    if (vmr_cli_ini_text_check(path, (const unsigned char *)text, len, err, errlen) != 0) {
        free(text);
        return -3;
    }
    *out = text;
    return 0;
}

int vmr_cli_config_load(vmr_cli_config *c, const char *path, char *err, size_t errlen)
{
    char *text = NULL;
    char rerr[1024];
    int rr = vmr_cli_ini_read(path, &text, rerr, sizeof rerr);
    if (rr != 0) {
        snprintf(err, errlen, "%s%s", rr == -1 ? "config file: " : "", rerr);
        return -1;
    }
    char msg[512] = "";
    load_ctx lc = {c, msg, sizeof msg, 0, text, NULL, 0, 0, 0, {0}};
    int r = cfg_parse(&lc);
    free(text);
    if (r != 0) {
        cfg_error(path, r, msg, lc.fail_line, err, errlen);
        return -1;
    }
    return 0;
}

int vmr_cli_config_load_string(vmr_cli_config *c, const char *text, const char *what, char *err,
                               size_t errlen)
{
    char msg[512] = "";
    load_ctx lc = {c, msg, sizeof msg, 0, text, NULL, 0, 0, 0, {0}};
    int r = cfg_parse(&lc);
    if (r != 0) {
        cfg_error(what, r, msg, lc.fail_line, err, errlen);
        return -1;
    }
    return 0;
}

void vmr_cli_ini_seen_free(vmr_cli_ini_seen *s)
{
    for (size_t i = 0; i < s->n; i++)
        free(s->key[i]);
    free(s->key);
    free(s->line);
    memset(s, 0, sizeof *s);
}

/* inih (Debian's build has INI_ALLOW_MULTILINE) takes a line that starts
 * with a blank, after a key of the same section, as a continuation of that
 * key and calls the handler again with the same name and the line's text:
 * with one value per key the second call replaces the first, so an indented
 * "1.2" under "A0 = 0.8," silently makes A0 = 1.2. inih gives no way to
 * switch this off at run time, hence this check: a second call for one
 * section.key is refused, as a continuation when the line is indented and as
 * a duplicate otherwise. */
int vmr_cli_ini_check_key(vmr_cli_ini_seen *s, const char *section, const char *name, int line, int indented,
                          char *msg, size_t len)
{
    size_t ls = strlen(section), ln = strlen(name);
    for (size_t i = 0; i < s->n; i++) {
        const char *k = s->key[i];
        if (strncmp(k, section, ls) == 0 && k[ls] == '.' && strcmp(k + ls + 1, name) == 0) {
            if (indented)
                snprintf(msg, len,
                         "an indented line continues the value of %s.%s (line %d): such a line would replace "
                         "the value; write each value on one line that does not start with a blank",
                         section, name, s->line[i]);
            else
                snprintf(msg, len, "%s.%s is set twice (first at line %d); keep one", section, name, s->line[i]);
            return -1;
        }
    }
    if (s->n == s->cap) {
        size_t nc = s->cap ? 2 * s->cap : 32;
        char **nk = realloc(s->key, nc * sizeof *nk);
        if (!nk) {
            snprintf(msg, len, "out of memory");
            return -1;
        }
        s->key = nk;
        int *nl = realloc(s->line, nc * sizeof *nl);
        if (!nl) {
            snprintf(msg, len, "out of memory");
            return -1;
        }
        s->line = nl;
        s->cap = nc;
    }
    char *k = malloc(ls + ln + 2);
    if (!k) {
        snprintf(msg, len, "out of memory");
        return -1;
    }
    memcpy(k, section, ls);
    k[ls] = '.';
    memcpy(k + ls + 1, name, ln + 1);
    s->key[s->n] = k;
    s->line[s->n] = line;
    s->n++;
    return 0;
}

char *vmr_cli_config_text(const vmr_cli_config *c)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return NULL;
    vmr_cli_config_print(c, f, 0);
    fclose(f);
    return buf;
}

int vmr_cli_config_override(vmr_cli_config *c, const char *a, char *err, size_t errlen)
{
    const char *eq = strchr(a, '=');
    const char *dot = strchr(a, '.');
    if (!eq || !dot || dot > eq) {
        snprintf(err, errlen, "--set '%s': expected section.key=value", a);
        return -1;
    }
    char sec[64], key[64];
    size_t ls = (size_t)(dot - a), lk = (size_t)(eq - dot - 1);
    if (ls == 0 || lk == 0 || ls >= sizeof sec || lk >= sizeof key) {
        snprintf(err, errlen, "--set '%s': expected section.key=value", a);
        return -1;
    }
    memcpy(sec, a, ls);
    sec[ls] = 0;
    memcpy(key, dot + 1, lk);
    key[lk] = 0;
    return vmr_cli_config_set(c, sec, key, eq + 1, err, errlen);
}

int vmr_cli_config_validate(const vmr_cli_config *c, char *err, size_t errlen)
{
    if (vmr_params_check(&c->p) != 0) {
        snprintf(err, errlen, "%s", vmr_error_detail());
        return -1;
    }
    if (!(c->ob_hist_min < c->ob_hist_max)) {
        snprintf(err, errlen, "observe.hist_min = %g must be below observe.hist_max = %g", c->ob_hist_min,
                 c->ob_hist_max);
        return -1;
    }
    if (c->ob_traj_every > 0 && c->ob_traj_every % c->output_every != 0) {
        snprintf(err, errlen, "observe.trajectory_every = %ld must be a multiple of run.output_every = %ld",
                 c->ob_traj_every, c->output_every);
        return -1;
    }
    if (c->fc_min > c->fc_max) {
        snprintf(err, errlen, "flowcurve.min = %g is larger than flowcurve.max = %g", c->fc_min, c->fc_max);
        return -1;
    }
    for (int i = 0; i < c->sw_seeds.n; i++)
        if (c->sw_seeds.v[i] != floor(c->sw_seeds.v[i]) || c->sw_seeds.v[i] < 0) {
            snprintf(err, errlen, "sweep.seeds: %g is not a non-negative integer", c->sw_seeds.v[i]);
            return -1;
        }
    if (c->steps <= 0 && c->strain <= 0) {
        snprintf(err, errlen, "run.steps and run.strain are both 0: set one of them");
        return -1;
    }
    if (c->strain > 0 && c->steps <= 0 && c->p.shear_mode == VMR_SHEAR_RATE && c->p.rate == 0.0) {
        snprintf(err, errlen, "run.strain = %g can never be reached with shear.rate = 0; set run.steps",
                 c->strain);
        return -1;
    }
    return 0;
}

void vmr_cli_fmt_double(double d, char *buf, size_t n)
{
    snprintf(buf, n, "%.15g", d);
    if (strtod(buf, NULL) != d)
        snprintf(buf, n, "%.17g", d);
}

static void value_text(const vmr_cli_config *c, const cfg_key *k, char *buf, size_t n)
{
    const char *base = (const char *)c + k->off;
    switch (k->type) {
    case K_INT:
        snprintf(buf, n, "%d", *(const int *)base);
        break;
    case K_LONG:
        snprintf(buf, n, "%ld", *(const long *)base);
        break;
    case K_DBL:
        vmr_cli_fmt_double(*(const double *)base, buf, n);
        break;
    case K_U64:
        snprintf(buf, n, "%llu", (unsigned long long)*(const uint64_t *)base);
        break;
    case K_A0: {
        size_t used = 0;
        buf[0] = 0;
        for (int i = 0; i < c->p.n_species; i++) {
            char t[64];
            vmr_cli_fmt_double(c->p.A0[i], t, sizeof t);
            used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", t);
        }
        break;
    }
    case K_LIST: {
        const vmr_cli_list *l = (const vmr_cli_list *)base;
        size_t used = 0;
        buf[0] = 0;
        for (int i = 0; i < l->n && used < n; i++) {
            char t[64];
            vmr_cli_fmt_double(l->v[i], t, sizeof t);
            used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", t);
        }
        break;
    }
    case K_CHOICE: {
        int idx = *(const int *)base;
        const char *ch = k->choices;
        for (int i = 0; i < idx && ch; i++) {
            ch = strchr(ch, '|');
            if (ch)
                ch++;
        }
        const char *bar = ch ? strchr(ch, '|') : NULL;
        snprintf(buf, n, "%.*s", ch ? (int)(bar ? (size_t)(bar - ch) : strlen(ch)) : 1, ch ? ch : "?");
        break;
    }
    }
}

void vmr_cli_config_foreach(const vmr_cli_config *c,
                            void (*fn)(const char *sec, const char *key, const char *val, void *u), void *user)
{
    char buf[VALUE_TEXT_MAX];
    for (size_t i = 0; i < NKEYS; i++) {
        value_text(c, keys + i, buf, sizeof buf);
        fn(keys[i].section, keys[i].key, buf, user);
    }
}

void vmr_cli_config_print(const vmr_cli_config *c, FILE *f, int with_docs)
{
    const char *sec = "";
    char buf[VALUE_TEXT_MAX];
    if (with_docs)
        fprintf(f, "# vmrheo configuration: every key with its default.\n"
                   "# Override any key on the command line with --set section.key=value.\n");
    for (size_t i = 0; i < NKEYS; i++) {
        if (strcmp(sec, keys[i].section) != 0) {
            sec = keys[i].section;
            fprintf(f, "\n[%s]\n", sec);
        }
        value_text(c, keys + i, buf, sizeof buf);
        if (with_docs)
            fprintf(f, "# %s\n", keys[i].doc);
        fprintf(f, "%s = %s\n", keys[i].key, buf);
    }
}
