/* The CLI's configuration: every key is a parameter descriptor
 * (vmrheo/params.h). The physics keys are the library's table of vmr_params
 * (src/param_table.c); the program's own keys (prepare, run, flowcurve,
 * relax, observe, sweep) are the table below, of the same type over
 * vmr_cli_config. Defaults, parsing (inih), overrides, printing, run.json,
 * docs/config.md and the fuzz dictionary are all driven by the two tables. */
#define _POSIX_C_SOURCE 200809L
#include "config.h"
#include "cli.h"
#include "vmrheo/io.h"
#include "vmrheo/force.h"
#include <errno.h>
#include <cjson/cJSON.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const vmr_param_choice minimizers[] = {{"fire", VMR_MIN_FIRE}, {"fire2", VMR_MIN_FIRE2}, {NULL, 0}};
static const vmr_param_choice controls[] = {{"rate", VMR_SHEAR_RATE}, {"stress", VMR_SHEAR_STRESS}, {NULL, 0}};
static const vmr_param_choice osc_controls[] = {
    {"strain", VMR_SHEAR_OSCILLATORY}, {"stress", VMR_SHEAR_OSC_STRESS}, {NULL, 0}};
static const vmr_param_choice sweep_protocols[] = {
    {"steady", VMR_SWEEP_STEADY}, {"oscillate", VMR_SWEEP_OSCILLATE}, {"startup", VMR_SWEEP_STARTUP},
    {"creep", VMR_SWEEP_CREEP}, {"step_strain", VMR_SWEEP_STEP_STRAIN}, {NULL, 0}};
static const vmr_param_choice starts[] = {
    {"previous", VMR_START_PREVIOUS}, {"prepared", VMR_START_PREPARED}, {NULL, 0}};
static const vmr_param_choice ramps[] = {
    {"up", VMR_RAMP_UP}, {"down", VMR_RAMP_DOWN}, {"updown", VMR_RAMP_UPDOWN}, {NULL, 0}};
static const vmr_param_choice centres[] = {
    {"vertices", VMR_CENTRE_VERTICES}, {"centroid", VMR_CENTRE_CENTROID}, {NULL, 0}};
static const vmr_param_choice measures[] = {{"sigma_xy", VMR_CLASS_SIGMA_XY},
                                            {"shear_magnitude", VMR_CLASS_SHEAR_MAGNITUDE},
                                            {"deviatoric_norm", VMR_CLASS_DEVIATORIC_NORM},
                                            {NULL, 0}};
static const vmr_param_choice frame_fields[] = {
    {"aspect_ratio", VMR_FRAME_ASPECT_RATIO}, {"perimeter_class", VMR_FRAME_PERIMETER_CLASS},
    {"stress_class", VMR_FRAME_STRESS_CLASS}, {"shape_index", VMR_FRAME_SHAPE_INDEX},
    {"sigma_xy", VMR_FRAME_SIGMA_XY},         {"species", VMR_FRAME_SPECIES},
    {"none", VMR_FRAME_NONE},                 {NULL, 0}};
static const vmr_param_choice traj_formats[] = {
    {"h5", VMR_TRAJ_H5}, {"vtp", VMR_TRAJ_VTP}, {"both", VMR_TRAJ_BOTH}, {NULL, 0}};

#define C(f) offsetof(vmr_cli_config, f)
/* a number: section, key, type, field, default, lo, hi, unit, doc */
#define N(sec, key, type, f, def, lo, hi, unit, doc)                                                             \
    {sec, key, type, C(f), def, NULL, lo, hi, 0, unit, doc, NULL, 0, 0, 0, 0, NULL, NULL, NULL, 0}
#define I(sec, key, f, def, lo, hi, unit, doc) N(sec, key, VMR_PARAM_INT, f, def, lo, hi, unit, doc)
#define L(sec, key, f, def, lo, hi, unit, doc) N(sec, key, VMR_PARAM_LONG, f, def, lo, hi, unit, doc)
#define D(sec, key, f, def, lo, hi, unit, doc) N(sec, key, VMR_PARAM_DOUBLE, f, def, lo, hi, unit, doc)
/* a choice: section, key, field, default value, choices, doc */
#define CH(sec, key, f, def, ch, doc)                                                                            \
    {sec, key, VMR_PARAM_CHOICE, C(f), def, NULL, 0, 0, 0, "-", doc, ch, 0, 0, 0, 0, NULL, NULL, NULL, 0}
/* a list of 0 to VMR_CLI_MAXLIST numbers (empty by default) */
#define LS(sec, key, f, lo, hi, unit, doc)                                                                       \
    {sec, key, VMR_PARAM_LIST, C(f.v), 0, "", lo, hi, 0, unit, doc, NULL, C(f.n), 0, VMR_CLI_MAXLIST, 0, NULL,  \
     NULL, NULL, 0}

static const vmr_param cli_table[] = {
    D("prepare", "T_hot", T_hot, 0.1, 0, 1e3, "energy", "temperature of the hot run before the quench"),
    D("prepare", "time_hot", time_hot, 100.0, 0, 1e9, "time", "duration of the hot run (time units)"),
    D("prepare", "force_tol", force_tol, 1e-8, 1e-14, 1e3, "energy / length", "FIRE stops when max |F| is below this"),
    L("prepare", "max_iter", max_iter, 1000000, 1, 1e12, "iterations", "FIRE iteration limit"),
    CH("prepare", "minimizer", prep_minimizer, VMR_MIN_FIRE, minimizers,
       "fire: FIRE of Bitzek et al. 2006; fire2: FIRE 2.0 of Guenole et al. 2020"),
    I("prepare", "t1_max_per_edge", prep_t1_max_per_edge, 10, 0, 1e6, "T1s",
      "flips of one edge per minimisation round; stops T1 cycles (0: no limit). A frozen edge that collapses "
      "below 0.5 t1.threshold is held as a fourfold vertex (docs/physics.md)."),
    I("prepare", "t1_rounds", prep_t1_rounds, 3, 1, 1e6, "-",
      "minimisation rounds: a converged state with a frozen edge below the T1 threshold starts another"),
    I("prepare", "allow_unconverged", prep_allow_unconverged, 0, 0, 1, "-",
      "1: go on from a prepared state that did not converge (flagged); 0: refuse (exit 2). Without it `prepare` "
      "exits 1 and `run`, `flowcurve` and `sweep` refuse (exit 2) a state whose minimisation did not converge; "
      "with it they go on and the tables say `prepared_converged = 0`."),
    L("run", "steps", steps, 0, 0, 1e15, "steps",
      "stop after this many steps (0: not set). `run.steps` and `run.strain` must not both be 0."),
    D("run", "strain", strain, 1.0, 0, 1e9, "strain",
      "stop when |strain| reaches this (0: not set). Must not be the only stop when the rate is 0 under rate "
      "control."),
    L("run", "output_every", output_every, 100, 1, 1e15, "steps", "steps between rows of timeseries.csv"),
    D("run", "progress_every", progress_every, 1.0, 0.05, 1e6, "s (wall clock)", "seconds between progress lines"),
    L("run", "checkpoint_every", checkpoint_every, 0, 0, 1e15, "steps",
      "steps between checkpoints (0: none; checkpoints fall on output rows)"),
    D("run", "checkpoint_wall", checkpoint_wall, 600.0, 0, 1e9, "s (wall clock)",
      "seconds between checkpoints (0: none)"),
    L("run", "check_every", check_every, 10000, 0, 1e15, "steps",
      "steps between checks of the invariants (finite positions, positive areas summing to the box, topology); "
      "0: none"),
    I("run", "threads", threads, 1, 0, 64, "threads",
      "threads that share the step of one tissue of at least 1024 cells (0: one per usable CPU), in every "
      "command. The results are bitwise the same for every count, so it is not part of the configuration that "
      "reruns and resumes compare (a rerun or --resume may change it). Keep 1 when sweep.workers or "
      "flowcurve.workers already use the CPUs. docs/performance.md \"Both cores on one tissue\""),
    CH("flowcurve", "control", fc_control, VMR_SHEAR_RATE, controls,
       "rate: impose shear rates; stress: impose stresses"),
    LS("flowcurve", "values", fc_values, -1e6, 1e6, "1 / time (rate) or energy / length^2 (stress)",
       "control values (comma list); empty: a log range from min to max. `vmrheo flowcurve` refuses entries <= 0."),
    D("flowcurve", "min", fc_min, 1e-4, 1e-12, 1e6, "as flowcurve.values",
      "smallest control value of the log range. Must not exceed `flowcurve.max`."),
    D("flowcurve", "max", fc_max, 1e-1, 1e-12, 1e6, "as flowcurve.values", "largest control value of the log range"),
    I("flowcurve", "points", fc_points, 7, 1, VMR_CLI_MAXLIST, "-", "number of values of the log range"),
    CH("flowcurve", "start", fc_start, VMR_START_PREVIOUS, starts,
       "previous: each point continues from the last one; prepared: each starts afresh"),
    CH("flowcurve", "ramp", fc_ramp, VMR_RAMP_UP, ramps, "order of the values: up, down, or up then down"),
    D("flowcurve", "point_strain", fc_point_strain, 3.0, 0, 1e9, "strain", "strain run at each point (0: not set)"),
    L("flowcurve", "point_steps", fc_point_steps, 0, 0, 1e15, "steps",
      "steps run at each point (0: not set); needed under stress control. `point_strain` and `point_steps` must "
      "not both be 0."),
    D("flowcurve", "transient_strain", fc_transient, 1.0, 0, 1e9, "strain",
      "strain cut from the start of each point before averaging"),
    I("flowcurve", "min_blocks", fc_min_blocks, 8, 4, 1e6, "blocks", "fewest independent blocks a steady average needs"),
    D("flowcurve", "drift_threshold", fc_drift, 3.0, 0, 1e6, "standard errors",
      "largest |mean(2nd half) - mean(1st half)| / error of a steady point"),
    I("flowcurve", "workers", fc_workers, 0, 0, 4096, "processes",
      "with flowcurve.start = prepared: points run at once in worker processes (0: one per usable CPU, as "
      "sweep.workers); the results do not depend on it. Points that continue from the previous one run one "
      "after another"),
    D("flowcurve", "target_rel_err", fc_target_rel_err, 0, 0, 0.99, "-",
      "stop a point early once its measured response (stress under rate control, rate under stress control) is "
      "steady with a plateaued blocking error at most this fraction of its value; point_strain / point_steps stay "
      "the maximum (0: off). docs/steady.md \"Stopping on precision\""),
    D("flowcurve", "min_point_strain", fc_min_point_strain, 0, 0, 1e9, "strain",
      "with target_rel_err: the least strain of a point before it may stop early"),
    D("flowcurve", "stop_confidence", fc_stop_confidence, 2.0, 0, 100, "-",
      "with target_rel_err: k of the error bound SE (1 + k / sqrt(2 (blocks - 1))), the largest over the blocking "
      "levels, that the stop is judged on and a stopped point reports as its error. docs/steady.md \"Stopping on "
      "precision\""),
    CH("oscillate", "control", os_control, VMR_SHEAR_OSCILLATORY, osc_controls,
       "strain: gamma(t) = shear.amplitude sin(shear.frequency t); stress: the stress feedback towards "
       "shear.amplitude sin(shear.frequency t) (docs/protocols.md)"),
    I("oscillate", "cycles", os_cycles, 8, 1, 1e6, "cycles", "cycles analysed per point, after the transient ones"),
    I("oscillate", "transient_cycles", os_transient, 2, 0, 1e6, "cycles",
      "cycles run first at each point and left out of the analysis"),
    I("oscillate", "samples_per_cycle", os_samples, 64, 4, 1e7, "samples",
      "time-series rows per cycle at least (rows every floor(period / (dt samples)) steps, at least 1). Must be "
      "at least 2 `oscillate.harmonics` + 2."),
    I("oscillate", "harmonics", os_harmonics, 7, 1, 15, "-",
      "highest harmonic fitted per cycle (I5/I1 needs 5)"),
    LS("oscillate", "amplitudes", os_amplitudes, 0, 1e6, "as shear.amplitude",
       "amplitude sweep: these amplitudes (comma list) at shear.frequency; empty: shear.amplitude alone. Not "
       "with `oscillate.frequencies`."),
    LS("oscillate", "frequencies", os_frequencies, 0, 1e6, "rad / time",
       "frequency sweep: these angular frequencies (comma list) at shear.amplitude; empty: shear.frequency "
       "alone"),
    LS("relax", "p0", rx_p0, 1e-6, 100, "-", "shape indices (comma list; empty: tissue.p0)"),
    I("relax", "runs", rx_runs, 4, 1, 10000, "runs", "independent runs per p0 (seeds tissue.seed, tissue.seed + 1, ...)"),
    D("relax", "time", rx_time, 1000, 1e-9, 1e12, "time", "measured time of each run"),
    D("relax", "equilibrate", rx_equilibrate, 100, 0, 1e12, "time", "time at dynamics.T before the measurement starts"),
    L("relax", "sample_every", rx_sample_every, 10, 1, 1e12, "steps", "steps between samples of the centres"),
    I("relax", "samples", rx_samples, 20000, 16, 1e7, "samples",
      "most samples kept per run (the interval grows for long runs)"),
    D("relax", "cutoff", rx_cutoff, 0.3, 1e-9, 1e6, "length", "overlap cutoff a: w = 1 when |d| < a"),
    CH("relax", "centre", rx_centre, VMR_CENTRE_VERTICES, centres,
       "cell centre: mean of its vertices, or area centroid"),
    I("relax", "lags", rx_lags, 40, 4, 10000, "-", "points of the logarithmic lag grid"),
    I("relax", "origins", rx_origins, 64, 1, 1e7, "-", "most time origins averaged per lag"),
    /* the rheometer's transient tests (cli/cmd_rheometer.c, docs/protocols.md) */
    LS("creep", "stress", cr_stress, -1e6, 1e6, "energy / length^2",
       "step stresses sigma0 of `vmrheo creep` (comma list, one test each from the same tissue; empty: "
       "shear.stress). Entries must be nonzero."),
    D("creep", "time", cr_time, 500, 1e-9, 1e12, "time", "creep time t1 at sigma0"),
    D("creep", "recovery_time", cr_recovery, 500, 0, 1e12, "time", "recovery time t2 at sigma = 0 after it (0: none)"),
    D("creep", "B", cr_B, 0, 0, 1e9, "1 / (stress time^2)",
      "feedback gain of the creep (0: shear.B); the response time: docs/protocols.md \"Creep and recovery\""),
    D("creep", "late_fraction", cr_late, 0.5, 1e-6, 1, "-",
      "the creep rate and viscosity are averaged over this last fraction of the creep"),
    D("creep", "flow_strain", cr_flow_strain, 0.02, 0, 1e9, "strain",
      "a test flows when its late creep rate exceeds 3 standard errors and carries at least this strain"),
    LS("startup", "rates", su_rates, -1e6, 1e6, "1 / time",
       "shear rates of `vmrheo startup` (comma list, one start-up each from the same tissue; empty: shear.rate). "
       "Entries must be nonzero."),
    D("startup", "strain", su_strain, 2, 1e-9, 1e9, "strain", "strain of each start-up"),
    D("startup", "linear_strain", su_linear, 0.02, 1e-9, 1e9, "strain",
      "the start-up modulus is the slope of sigma - sigma(0) against gamma up to this strain"),
    I("startup", "peak_window", su_window, 11, 1, 100001, "rows",
      "the overshoot's peak is taken on a centred moving average of this many time-series rows (odd)"),
    D("startup", "late_fraction", su_late, 0.5, 1e-6, 1, "-", "the steady stress is averaged over this last fraction"),
    D("step_strain", "gamma0", ss_gamma0, 0.01, -1, 1, "strain",
      "the step of `vmrheo step-strain`: every vertex and the box sheared affinely by gamma0 (nonzero)"),
    D("step_strain", "time", ss_time, 200, 1e-9, 1e12, "time", "relaxation time at fixed strain after the step"),
    D("step_strain", "late_fraction", ss_late, 0.5, 1e-6, 1, "-",
      "the plateau of G(t) is averaged over this last fraction of the time"),
    D("reversal", "rate", rv_rate, 0, 0, 1e6, "1 / time", "|gdot| of `vmrheo reversal` (0: shear.rate, which must be positive)"),
    D("reversal", "strain_forward", rv_forward, 2, 1e-9, 1e9, "strain", "strain at +rate before the reversal"),
    D("reversal", "strain_reverse", rv_reverse, 2, 1e-9, 1e9, "strain", "strain at -rate after it"),
    D("reversal", "late_fraction", rv_late, 0.5, 1e-6, 1, "-", "steady stresses over this last fraction of each phase"),
    D("reversal", "recover_fraction", rv_recover, 0.9, 1e-6, 1, "-",
      "the recovery strain is where the stress after the reversal reaches this fraction of its steady value"),
    D("observe", "perimeter_threshold", ob_perim_thr, 0.02, 0, 1e6, "- (shape index)",
      "a cell is solid-like when |P/sqrt(A0) - p0| exceeds this"),
    D("observe", "stress_threshold", ob_stress_thr, 0.02, 0, 1e6, "energy / length^2",
      "a cell is solid-like when its stress measure exceeds this in magnitude"),
    CH("observe", "stress_measure", ob_measure, VMR_CLASS_SIGMA_XY, measures,
       "cell stress measure of the classes: sigma_xy, shear_magnitude or deviatoric_norm"),
    I("observe", "hist_bins", ob_hist_bins, 80, 1, 100000, "-", "bins of P(sigma_i)"),
    D("observe", "hist_min", ob_hist_min, -0.1, -1e6, 1e6, "energy / length^2",
      "lower end of P(sigma_i). Must be below `observe.hist_max`."),
    D("observe", "hist_max", ob_hist_max, 0.3, -1e6, 1e6, "energy / length^2", "upper end of P(sigma_i)"),
    I("observe", "orient_bins", ob_orient_bins, 18, 1, 3600, "-", "angular bins of the orientation histogram"),
    D("observe", "from_strain", ob_from_strain, 1.0, 0, 1e9, "strain",
      "run: histograms accumulate from this strain on (flow-curve points: flowcurve.transient_strain)"),
    D("observe", "frame_every_strain", ob_frame_strain, 0, 0, 1e9, "strain",
      "run: a picture of the tissue every this much strain (0: none), in DIR/frames"),
    CH("observe", "frame_field", ob_frame_field, VMR_FRAME_ASPECT_RATIO, frame_fields,
       "field that colours the frames"),
    L("observe", "trajectory_every", ob_traj_every, 0, 0, 1e15, "steps",
      "run: a trajectory frame every this many steps (0: none), in DIR/trajectory. Must be a multiple of "
      "`run.output_every`."),
    CH("observe", "trajectory_format", ob_traj_format, VMR_TRAJ_H5, traj_formats,
       "trajectory frames as HDF5 files, as VTK PolyData with a ParaView collection trajectory.pvd, or both"),
    LS("sweep", "p0", sw_p0, 1e-6, 100, "-", "shape indices (comma list; empty: tissue.p0)"),
    LS("sweep", "T", sw_T, 0, 1e3, "energy", "temperatures (comma list; empty: dynamics.T)"),
    LS("sweep", "seeds", sw_seeds, 0, 9007199254740992.0, "-",
       "seeds (comma list of integers; empty: tissue.seed). Entries must be non-negative integers."),
    LS("sweep", "values", sw_values, -1e6, 1e6, "as flowcurve.values",
       "control values (comma list; empty: those of [flowcurve])"),
    I("sweep", "workers", sw_workers, 0, 0, 4096, "processes",
      "local worker processes (0: one per usable CPU, docs/cluster.md)"),
    {"sweep", "key", VMR_PARAM_NAMES, C(sw_key), 0, "", 0, 0, 0, "-",
     "a numeric key of the configuration (section.key, e.g. active.v0) swept over sweep.key_values, one more "
     "axis of the product, outermost; sweep.csv gets a column named by the key (empty: no such axis). Not a "
     "[sweep] key, nor tissue.p0, dynamics.T, tissue.seed, shear.rate, shear.stress or shear.mode (the other "
     "axes set those). Each point's tissue is prepared with its own value.",
     NULL, 0, 0, 1, sizeof(((vmr_cli_config *)0)->sw_key), NULL, NULL, NULL, 0},
    LS("sweep", "key_values", sw_key_values, -HUGE_VAL, HUGE_VAL, "as sweep.key",
       "the values of sweep.key (comma list; each is checked as that key's value, with the other keys)"),
    CH("sweep", "protocol", sw_protocol, VMR_SWEEP_STEADY, sweep_protocols,
       "what each point runs: steady (a steady-state point of [flowcurve], sweep.values the rates or stresses) "
       "or oscillate (an oscillation of [oscillate] at shear.frequency, sweep.values the amplitudes, empty: "
       "shear.amplitude; a frequency axis is sweep.key = shear.frequency), startup (a start-up of [startup], "
       "sweep.values the shear rates, empty: startup.rates or shear.rate), creep (a creep and recovery of [creep], "
       "sweep.values the stresses sigma0, empty: creep.stress or shear.stress) or step_strain (a step strain of "
       "[step_strain], sweep.values the strains gamma0, empty: step_strain.gamma0); sweep.csv has that protocol's "
       "columns"),
};
#define NCLI ((int)(sizeof cli_table / sizeof cli_table[0]))

/* The sections in the order of the configuration, with what they hold (docs/config.md). */
static const struct {
    const char *name, *text;
} sections[] = {
    {"tissue", "The tissue and its energy H = sum_i [KA (A_i - A0_i)^2 + KP (P_i - P0_i)^2], P0_i = p0 sqrt(A0_i) "
               "(docs/physics.md), and the force terms that make it up."},
    {"prepare", "The preparation protocol: hot run, quench to T = 0, FIRE minimisation (`run`, `prepare`, "
                "`flowcurve`, `sweep`, `relax`)."},
    {"dynamics", "Overdamped Langevin dynamics of the vertices."},
    {"t1", "T1 transitions."},
    {"shear", "Simple shear with Lees-Edwards boundaries, under rate or stress control or oscillatory (`run`, "
              "`oscillate`)."},
    {"stress", "The stress reported in the outputs."},
    {"run", "Length, output and checkpoints of a run (also of each flow-curve and sweep point)."},
    {"flowcurve", "The points of `vmrheo flowcurve` (and the values, point length and averaging of `vmrheo "
                  "sweep`; docs/steady.md)."},
    {"oscillate", "`vmrheo oscillate`: oscillatory shear at shear.amplitude and shear.frequency, cycles, "
                  "sampling, harmonics, amplitude and frequency sweeps (docs/protocols.md)."},
    {"relax", "`vmrheo relax`: the overlap function Q(t), the MSD and tau."},
    {"creep", "`vmrheo creep`: creep and recovery under the stress feedback (docs/protocols.md)."},
    {"startup", "`vmrheo startup`: start-up of steady shear, the stress overshoot (docs/protocols.md)."},
    {"step_strain", "`vmrheo step-strain`: step strain and stress relaxation, G(t) (docs/protocols.md)."},
    {"reversal", "`vmrheo reversal`: shear reversal, the Bauschinger-like transient (docs/protocols.md)."},
    {"observe", "Observers of runs and flow-curve points: solid-like cell classes, histograms, frames, "
                "trajectories (docs/observables.md, docs/pictures.md)."},
    {"sweep", "`vmrheo sweep`: the lists whose product gives the points."},
};
#define NSECTIONS ((int)(sizeof sections / sizeof sections[0]))

/* Every key, both tables, ordered by section (a library section the list
 * lacks comes last, so that a new one is never lost). */
#define MAXKEYS 256
static vmr_cli_key all_keys[MAXKEYS];
static int nall;

static void add_section_keys(const char *sec)
{
    int nl;
    const vmr_param *lt = vmr_params_table(&nl);
    for (int i = 0; i < nl && nall < MAXKEYS; i++)
        if (strcmp(lt[i].section, sec) == 0)
            all_keys[nall++] = (vmr_cli_key){lt + i, 1};
    for (int i = 0; i < NCLI && nall < MAXKEYS; i++)
        if (strcmp(cli_table[i].section, sec) == 0)
            all_keys[nall++] = (vmr_cli_key){cli_table + i, 0};
}

const vmr_cli_key *vmr_cli_config_keys(int *n)
{
    if (!nall) {
        for (int s = 0; s < NSECTIONS; s++)
            add_section_keys(sections[s].name);
        int nl;
        const vmr_param *lt = vmr_params_table(&nl);
        for (int i = 0; i < nl; i++) {
            int known = 0;
            for (int s = 0; s < NSECTIONS; s++)
                known |= strcmp(lt[i].section, sections[s].name) == 0;
            if (!known && nall < MAXKEYS)
                all_keys[nall++] = (vmr_cli_key){lt + i, 1};
        }
    }
    if (n)
        *n = nall;
    return all_keys;
}

void *vmr_cli_key_base(const vmr_cli_key *k, vmr_cli_config *c) { return k->lib ? (void *)&c->p : (void *)c; }

const void *vmr_cli_key_cbase(const vmr_cli_key *k, const vmr_cli_config *c)
{
    return k->lib ? (const void *)&c->p : (const void *)c;
}

const vmr_cli_key *vmr_cli_config_find(const char *name)
{
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    const char *dot = name ? strchr(name, '.') : NULL;
    if (!dot)
        return NULL;
    size_t ls = (size_t)(dot - name);
    for (int i = 0; i < n; i++)
        if (strlen(k[i].d->section) == ls && strncmp(k[i].d->section, name, ls) == 0 &&
            strcmp(k[i].d->key, dot + 1) == 0)
            return k + i;
    return NULL;
}

const char *vmr_cli_config_choice_name(const char *name, int value)
{
    const vmr_cli_key *k = vmr_cli_config_find(name);
    return k ? vmr_param_choice_name(k->d, value) : NULL;
}

/* Longest value text: a full list of numbers printed with 17 digits. */
#define VALUE_TEXT_MAX (VMR_CLI_MAXLIST * 32)

void vmr_cli_config_default(vmr_cli_config *c)
{
    memset(c, 0, sizeof *c);
    vmr_params_default(&c->p);
    vmr_param_table_defaults(cli_table, NCLI, c);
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
    (void)cmd; /* the message names the command set by vmr_cli_set_command */
    double d = 0;
    int r = vmr_cli_strtod(text, &d);
    if (r != VMR_CLI_NUM_OK) {
        vmr_cli_error("%s: '%s' %s", opt, text, vmr_cli_num_problem(r));
        return VMR_EXIT_USAGE;
    }
    if (d < lo || d > hi) {
        vmr_cli_error("%s = %s is out of range [%g, %g]", opt, text, lo, hi);
        return VMR_EXIT_USAGE;
    }
    *out = d;
    return 0;
}

int vmr_cli_option_integer(const char *cmd, const char *opt, const char *text, long lo, long hi, long *out)
{
    (void)cmd;
    char *end;
    errno = 0;
    long long x = strtoll(text, &end, 10);
    if (end == text || *end != '\0') {
        double d;
        if (vmr_cli_strtod(text, &d) == VMR_CLI_NUM_OK)
            vmr_cli_error("%s: '%s' is not an integer", opt, text);
        else
            vmr_cli_error("%s: '%s' is not a number", opt, text);
        return VMR_EXIT_USAGE;
    }
    if (errno == ERANGE || x < lo || x > hi) {
        vmr_cli_error("%s = %s is out of range [%ld, %ld]", opt, text, lo, hi);
        return VMR_EXIT_USAGE;
    }
    *out = (long)x;
    return 0;
}

int vmr_cli_config_set(vmr_cli_config *c, const char *section, const char *key, const char *value,
                       char *err, size_t errlen)
{
    char name[160];
    snprintf(name, sizeof name, "%s.%s", section, key);
    const vmr_cli_key *k = vmr_cli_config_find(name);
    if (!k) {
        snprintf(err, errlen, "unknown key '%s.%s' (see 'vmrheo config --defaults')", section, key);
        return -1;
    }
    if (vmr_param_set_text(k->d, vmr_cli_key_base(k, c), value) != 0) {
        snprintf(err, errlen, "%s", vmr_error_detail());
        return -1;
    }
    return 0;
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
    /* run.threads never changes a result: the text that reruns and resumes
     * compare (and checkpoints store) holds its default */
    vmr_cli_config k = *c;
    k.threads = 1;
    vmr_cli_config_print(&k, f, 0);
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

/* The keys that sweep.key may not name: the sweep's own axes set them. */
static const char *const sweep_key_taken[] = {"tissue.p0", "dynamics.T", "tissue.seed", "shear.rate",
                                               "shear.stress", "shear.mode", NULL};

int vmr_cli_sweep_key_apply(vmr_cli_config *c, double value, char *err, size_t errlen)
{
    const vmr_cli_key *k = vmr_cli_config_find(c->sw_key);
    if (!k) {
        snprintf(err, errlen, "sweep.key: unknown key '%s' (see 'vmrheo config --defaults')", c->sw_key);
        return -1;
    }
    char t[40];
    if (k->d->type == VMR_PARAM_DOUBLE)
        vmr_cli_fmt_double(value, t, sizeof t);
    else if (value == floor(value) && fabs(value) < 9.2e18)
        snprintf(t, sizeof t, "%.0f", value);
    else {
        snprintf(err, errlen, "%g is not an integer, as %s needs", value, c->sw_key);
        return -1;
    }
    if (vmr_param_set_text(k->d, vmr_cli_key_base(k, c), t) != 0) {
        snprintf(err, errlen, "%s", vmr_error_detail());
        return -1;
    }
    return 0;
}

int vmr_cli_sweep_key_check(const vmr_cli_config *c, char *err, size_t errlen)
{
    if (!c->sw_key[0]) {
        if (c->sw_key_values.n > 0) {
            snprintf(err, errlen, "sweep.key_values is set but sweep.key is empty: name the key it sweeps");
            return -1;
        }
        return 0;
    }
    const vmr_cli_key *k = vmr_cli_config_find(c->sw_key);
    if (!k) {
        snprintf(err, errlen, "sweep.key: unknown key '%s' (see 'vmrheo config --defaults')", c->sw_key);
        return -1;
    }
    if (strcmp(k->d->section, "sweep") == 0) {
        snprintf(err, errlen, "sweep.key = %s: a [sweep] key cannot be swept", c->sw_key);
        return -1;
    }
    for (int i = 0; sweep_key_taken[i]; i++)
        if (strcmp(c->sw_key, sweep_key_taken[i]) == 0) {
            snprintf(err, errlen, "sweep.key = %s: the sweep sets it already (use sweep.p0, sweep.T, sweep.seeds or "
                                  "sweep.values / flowcurve.control)", c->sw_key);
            return -1;
        }
    int ty = k->d->type;
    if (ty != VMR_PARAM_DOUBLE && ty != VMR_PARAM_INT && ty != VMR_PARAM_LONG && ty != VMR_PARAM_UINT64) {
        snprintf(err, errlen, "sweep.key = %s: not a numeric key (only numbers can be swept)", c->sw_key);
        return -1;
    }
    if (c->sw_key_values.n == 0) {
        snprintf(err, errlen, "sweep.key = %s but sweep.key_values is empty: give its values", c->sw_key);
        return -1;
    }
    /* every value as that key's value, with all the checks between keys */
    vmr_cli_config *t = malloc(sizeof *t);
    if (!t) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int r = 0;
    for (int i = 0; i < c->sw_key_values.n && r == 0; i++) {
        *t = *c;
        char e[512];
        int bad = vmr_cli_sweep_key_apply(t, c->sw_key_values.v[i], e, sizeof e) != 0;
        t->sw_key[0] = '\0';
        t->sw_key_values.n = 0;
        if (bad || vmr_cli_config_validate(t, e, sizeof e) != 0) {
            char v[40];
            vmr_cli_fmt_double(c->sw_key_values.v[i], v, sizeof v);
            snprintf(err, errlen, "sweep.key_values: %s = %s: %s", c->sw_key, v, e);
            r = -1;
        }
    }
    free(t);
    return r;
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
    if (vmr_cli_sweep_key_check(c, err, errlen) != 0)
        return -1;
    for (int i = 0; i < c->sw_seeds.n; i++)
        if (c->sw_seeds.v[i] != floor(c->sw_seeds.v[i]) || c->sw_seeds.v[i] < 0) {
            snprintf(err, errlen, "sweep.seeds: %g is not a non-negative integer", c->sw_seeds.v[i]);
            return -1;
        }
    return 0;
}

/* The length of `vmrheo run` (run.steps, run.strain against the shear): the
 * other commands set the lengths of their segments themselves. */
int vmr_cli_config_validate_run_length(const vmr_cli_config *c, char *err, size_t errlen)
{
    if (c->steps <= 0 && c->strain <= 0) {
        snprintf(err, errlen, "run.steps and run.strain are both 0: set one of them");
        return -1;
    }
    if (c->steps <= 0 && (c->p.shear_mode == VMR_SHEAR_OSCILLATORY || c->p.shear_mode == VMR_SHEAR_OSC_STRESS)) {
        snprintf(err, errlen, "shear.mode = %s needs run.steps: run.strain measures no oscillation (|strain| "
                 "stays within the amplitude); `vmrheo oscillate` sets the mode itself, leave shear.mode out", c->p.shear_mode == VMR_SHEAR_OSCILLATORY ? "oscillatory"
                                                                                          : "oscillatory_stress");
        return -1;
    }
    if (c->strain > 0 && c->steps <= 0 && c->p.shear_mode == VMR_SHEAR_RATE && c->p.rate == 0.0) {
        snprintf(err, errlen, "run.strain = %g can never be reached with shear.rate = 0; set run.steps",
                 c->strain);
        return -1;
    }
    return 0;
}

void vmr_cli_fmt_double(double d, char *buf, size_t n) { vmr_param_fmt_double(d, buf, n); }

void vmr_cli_config_foreach(const vmr_cli_config *c,
                            void (*fn)(const char *sec, const char *key, const char *val, void *u), void *user)
{
    char buf[VALUE_TEXT_MAX];
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    for (int i = 0; i < n; i++) {
        vmr_param_get_text(k[i].d, vmr_cli_key_cbase(k + i, c), buf, sizeof buf);
        fn(k[i].d->section, k[i].d->key, buf, user);
    }
}

void vmr_cli_config_visit(const vmr_cli_config *c,
                          void (*fn)(const char *sec, const vmr_param *d, const vmr_param_value *v, void *u),
                          void *user)
{
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    for (int i = 0; i < n; i++) {
        vmr_param_value v;
        vmr_param_value_of(k[i].d, vmr_cli_key_cbase(k + i, c), &v);
        fn(k[i].d->section, k[i].d, &v, user);
    }
}

void vmr_cli_config_print(const vmr_cli_config *c, FILE *f, int with_docs)
{
    const char *sec = "";
    char buf[VALUE_TEXT_MAX];
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    if (with_docs)
        fprintf(f, "# vmrheo configuration: every key with its default.\n"
                   "# Override any key on the command line with --set section.key=value.\n");
    for (int i = 0; i < n; i++) {
        if (strcmp(sec, k[i].d->section) != 0) {
            sec = k[i].d->section;
            fprintf(f, "\n[%s]\n", sec);
        }
        vmr_param_get_text(k[i].d, vmr_cli_key_cbase(k + i, c), buf, sizeof buf);
        if (with_docs)
            fprintf(f, "# %s\n", k[i].d->doc);
        fprintf(f, "%s = %s\n", k[i].d->key, buf);
    }
}

/* ---------------------------------------------------------------- docs/config.md and the fuzz dictionary */

static const char *doc_header[] = {
    "# Configuration keys",
    "",
    "<!-- Generated by the program: `vmrheo config --doc > docs/config.md`, from the parameter",
    "     descriptors (the library's table of vmr_params in src/param_table.c and the program's",
    "     table in cli/config.c); do not edit by hand. The test cli_config_doc checks that this",
    "     page is the program's output. -->",
    "",
    "A configuration is an INI file (parsed with inih): `[section]` headers, `key = value`,",
    "comments on their own lines starting with `#` or `;`. Every key is optional; a missing key",
    "keeps its default. `--set SECTION.KEY=VALUE` overrides a key after the file. Unknown sections",
    "or keys, values that are not numbers, NaN, infinities, non-integers for integer keys and",
    "out-of-range values are rejected with the file, line and key (exit status 2); so are the",
    "combinations that the notes below exclude, before a run starts. A key may appear once per",
    "file (a second `key = value` is refused, naming both lines), and a line may not start with a",
    "blank after a key: inih would take it as a continuation that replaces the key's value, so",
    "it is refused too (`--set` may repeat a key: the last one wins). Values beyond a double",
    "(`1e400`, `1e-310`) are \"out of range\". The file must be a regular file of at most 1 MiB.",
    "Choices are case-insensitive;",
    "lists are comma-separated and may be empty. `vmrheo config --defaults` prints every key with",
    "its default and a comment (a valid configuration file), `vmrheo config CONFIG` the resolved",
    "configuration; `run.json` and checkpoints store the resolved configuration (in run.json",
    "`config` is typed: numbers are JSON numbers, integers integers, lists arrays, an empty list",
    "`\"\"` as in earlier versions, choices and names strings, and `tissue.seed` a string of digits,",
    "since a 64-bit integer does not survive JSON readers that hold numbers as doubles).",
    "",
    "Every key is one parameter descriptor (`vmr_param`, include/vmrheo/params.h): key, C type,",
    "place in its struct, default, range (`[a, b]` inclusive, `(a, b)` exclusive, `inf`",
    "unbounded), unit, meaning, the names of a choice mapped to enum values, and its record in the",
    "state file. The physics keys (`tissue`, `dynamics`, `t1`, `shear`, `stress`) are the library's",
    "table of `vmr_params` (src/param_table.c), whose defaults, ranges and state records C programs",
    "use too (`vmr_params_table`, `vmr_params_set`, `vmr_params_get`, `vmr_params_visit`); the",
    "program's own keys are a table of the same type (cli/config.c). A range here is the only range",
    "of a key; the checks between keys are in the notes.",
    "",
    "Units are the simulation units of [physics.md](physics.md): lengths in sqrt(<A0>), time in",
    "1/(xi KA <A0>), energies (and temperatures, k_B = 1) in KA <A0>^2; stresses are 2D stresses",
    "(energy / length^2). \"-\" marks numbers, counts and names without units.",
    "",
    "`tests/cli_help_docs.sh` checks that this page has exactly the keys, and the defaults, that",
    "`vmrheo config --defaults` prints.",
};

static void md_cell(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', f);
        fputc(*s, f);
    }
}

void vmr_cli_config_doc(FILE *f)
{
    vmr_cli_config c;
    vmr_cli_config_default(&c);
    for (size_t i = 0; i < sizeof doc_header / sizeof doc_header[0]; i++)
        fprintf(f, "%s\n", doc_header[i]);
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    const char *sec = "";
    char val[VALUE_TEXT_MAX], range[600];
    for (int i = 0; i < n; i++) {
        const vmr_param *d = k[i].d;
        if (strcmp(sec, d->section) != 0) {
            sec = d->section;
            fprintf(f, "\n## [%s]\n", sec);
            for (int s = 0; s < NSECTIONS; s++)
                if (strcmp(sections[s].name, sec) == 0)
                    fprintf(f, "%s\n", sections[s].text);
            fprintf(f, "\n| key | type and allowed values | default | meaning | units |\n|---|---|---|---|---|\n");
        }
        vmr_param_get_text(d, vmr_cli_key_cbase(k + i, &c), val, sizeof val);
        if (d->type == VMR_PARAM_CHOICE) {
            size_t len = (size_t)snprintf(range, sizeof range, "one of ");
            for (const vmr_param_choice *ch = d->choices; ch->name && len < sizeof range; ch++)
                len += (size_t)snprintf(range + len, sizeof range - len, "%s`%s`", ch == d->choices ? "" : ", ",
                                        ch->name);
        } else {
            vmr_param_range_text(d, range, sizeof range);
        }
        fprintf(f, "| `%s.%s` | ", d->section, d->key);
        md_cell(f, range);
        fprintf(f, " | ");
        if (val[0]) {
            fputc('`', f);
            md_cell(f, val);
            fputc('`', f);
        } else {
            fprintf(f, "(empty)");
        }
        fprintf(f, " | ");
        md_cell(f, d->doc);
        fprintf(f, " | ");
        md_cell(f, d->unit ? d->unit : "");
        fprintf(f, " |\n");
    }
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(const char *const *)a, *(const char *const *)b); }

void vmr_cli_config_dict(FILE *f)
{
    int n;
    const vmr_cli_key *k = vmr_cli_config_keys(&n);
    fprintf(f, "# libFuzzer dictionary of the INI configuration (tests/fuzz/fuzz_config.c);\n"
               "# generated by `vmrheo config --dict` from the parameter tables\n");
    const char *secs[MAXKEYS], *names[MAXKEYS * 4];
    int ns = 0, nn = 0;
    for (int i = 0; i < n; i++) {
        int seen = 0;
        for (int j = 0; j < ns; j++)
            seen |= strcmp(secs[j], k[i].d->section) == 0;
        if (!seen)
            secs[ns++] = k[i].d->section;
    }
    qsort(secs, (size_t)ns, sizeof *secs, cmp_str);
    for (int j = 0; j < ns; j++)
        fprintf(f, "sec_%s=\"[%s]\"\n", secs[j], secs[j]);
    for (int i = 0; i < n; i++) {
        const vmr_param *d = k[i].d;
        fprintf(f, "key_%s_%s=\"%s = \"\nset_%s_%s=\"%s.%s=\"\n", d->section, d->key, d->key, d->section, d->key,
                d->section, d->key);
        for (const vmr_param_choice *ch = d->choices; ch && ch->name && nn < MAXKEYS * 4; ch++)
            names[nn++] = ch->name;
    }
    qsort(names, (size_t)nn, sizeof *names, cmp_str);
    for (int j = 0; j < nn; j++)
        if (j == 0 || strcmp(names[j], names[j - 1]) != 0)
            fprintf(f, "choice_%s=\"%s\"\n", names[j], names[j]);
    /* the names of the name keys: the registered force terms, the default integrator */
    const char *reg[VMR_MAX_FORCE_TERMS + 1];
    int nr = 0;
    for (int j = 0; j < vmr_force_term_count() && nr < VMR_MAX_FORCE_TERMS; j++)
        reg[nr++] = vmr_force_term_at(j)->name;
    const vmr_param *ig = vmr_params_find("dynamics.integrator");
    if (ig && ig->def_text && ig->def_text[0])
        reg[nr++] = ig->def_text;
    qsort(reg, (size_t)nr, sizeof *reg, cmp_str);
    for (int j = 0; j < nr; j++)
        fprintf(f, "name_%s=\"%s\"\n", reg[j], reg[j]);
    static const char *const toks[] = {"=", ":", ";", "#", ", ", "\\x0d\\x0a", "nan", "inf", "1e308", "0x10", "-0",
                                       "1.0000001", "\\xef\\xbb\\xbf"};
    for (size_t j = 0; j < sizeof toks / sizeof toks[0]; j++)
        fprintf(f, "tok%zu=\"%s\"\n", j, toks[j]);
}

/* ---------------------------------------------------------------- run.json */

static void json_value(const char *sec, const vmr_param *d, const vmr_param_value *v, void *u)
{
    cJSON *root = u;
    cJSON *s = cJSON_GetObjectItemCaseSensitive(root, sec);
    if (!s)
        s = cJSON_AddObjectToObject(root, sec);
    char t[40];
    switch (v->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
        cJSON_AddNumberToObject(s, d->key, (double)v->i);
        break;
    case VMR_PARAM_DOUBLE:
        cJSON_AddNumberToObject(s, d->key, v->d);
        break;
    case VMR_PARAM_UINT64:
        /* digits: a JSON reader holding numbers as doubles would change a
         * seed beyond 2^53 */
        snprintf(t, sizeof t, "%llu", (unsigned long long)v->u);
        cJSON_AddStringToObject(s, d->key, t);
        break;
    case VMR_PARAM_LIST:
        if (v->count == 0) {
            cJSON_AddStringToObject(s, d->key, ""); /* as run.json has always written an empty list */
        } else {
            cJSON *arr = cJSON_AddArrayToObject(s, d->key);
            for (int i = 0; i < v->count; i++)
                cJSON_AddItemToArray(arr, cJSON_CreateNumber(v->list[i]));
        }
        break;
    case VMR_PARAM_CHOICE:
    case VMR_PARAM_NAMES:
        cJSON_AddStringToObject(s, d->key, v->text ? v->text : "?");
        break;
    }
}

cJSON *vmr_cli_config_json(const vmr_cli_config *c)
{
    cJSON *cfg = cJSON_CreateObject();
    if (cfg)
        vmr_cli_config_visit(c, json_value, cfg);
    return cfg;
}
