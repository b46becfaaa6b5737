#!/usr/bin/env bash
# Golden outputs: record what a fixed set of small vmrheo commands writes, and
# compare two recordings (docs/redesign.md). For a redesign that must keep
# every number: record with the binary before and after, then compare.
#
#   scripts/golden.sh record DIR [VMRHEO]   run the commands with VMRHEO (default:
#                                           build/vmrheo of this checkout) into DIR
#   scripts/golden.sh compare DIR_A DIR_B [--allow-state-format]
#                                           B must reproduce A (rules: docs/redesign.md)
#
# record runs about 60 commands (run and flowcurve in rate and stress control
# with T1s, flow curves of 3-4 points, a 4-point sweep, relax, export, model,
# fit) on N = 36 tissues in 11-15 s on one core, writes their outputs
# to DIR/out/, each command's stdout/stderr/exit status to DIR/log/, the
# per-cell fields and vertices of every saved state to DIR/states/ (through
# `vmrheo export`), and DIR/MANIFEST (sha256 of every file) last. DIR must
# not exist or be empty. Exit 0 when every command ran (each command's own
# exit status is part of the recording, and compared), 2 on bad usage.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
PY=${PYTHON:-python3}

record() {
    local dir=$1 V=${2:-$here/build/vmrheo}
    [ -x "$V" ] || { echo "golden: no executable $V (build first)" >&2; exit 2; }
    V=$(cd "$(dirname "$V")" && pwd)/$(basename "$V")
    if [ -e "$dir" ] && [ -n "$(ls -A "$dir" 2>/dev/null)" ]; then
        echo "golden: $dir exists and is not empty" >&2; exit 2
    fi
    mkdir -p "$dir/out" "$dir/log" "$dir/states" || exit 1
    dir=$(cd "$dir" && pwd)
    : >"$dir/log/commands.tsv"
    cd "$dir/out" || exit 1
    # Every command runs in DIR/out with relative paths, so that no output
    # depends on where DIR is. Exit statuses are recorded, not judged.
    local n=0
    cmd() { # NAME ARGS...: one command of the set
        local name=$1; shift
        n=$((n + 1))
        "$V" "$@" >"$dir/log/$name.stdout" 2>"$dir/log/$name.stderr"
        local rc=$?
        printf '%s\t%d\t%s\n' "$name" "$rc" "$*" >>"$dir/log/commands.tsv"
    }
    local C=(--quiet --set tissue.N=36 --set prepare.time_hot=5)
    local SOLID=(--set tissue.p0=4.0 --set dynamics.T=2e-3)
    local FLUID=(--set tissue.p0=4.2 --set dynamics.T=2e-2)
    local STEPS=(--set run.strain=0 --set run.output_every=100)

    cmd config_defaults config --defaults
    cmd prepare prepare "${C[@]}" "${SOLID[@]}" --out prep
    # rate control, T1s from the shear, histograms from strain 0.02
    cmd run_rate run "${C[@]}" "${SOLID[@]}" "${STEPS[@]}" --set run.steps=4000 --set shear.rate=2e-2 \
        --set observe.from_strain=0.02 --out run_rate
    # stress control in a fluid: the feedback drives the rate from 0
    cmd run_stress run "${C[@]}" "${FLUID[@]}" "${STEPS[@]}" --set run.steps=4000 --set shear.mode=stress \
        --set shear.stress=0.01 --set shear.rate=0 --set observe.from_strain=0 --out run_stress
    cmd run_stress_virial run "${C[@]}" "${FLUID[@]}" "${STEPS[@]}" --set run.steps=2000 --set shear.mode=stress \
        --set shear.stress=-0.01 --set shear.rate=0 --set stress.convention=virial --set shear.B=2 --out run_stress_virial
    # --from a prepared state, and the continuation of its final state
    cmd run_from run "${C[@]}" "${SOLID[@]}" "${STEPS[@]}" --set run.steps=1500 --set shear.rate=1e-2 \
        --from prep/prepared.state --out run_from
    cmd run_cont run "${C[@]}" "${SOLID[@]}" "${STEPS[@]}" --set run.steps=1500 --set shear.rate=1e-2 \
        --from run_from/final.state --out run_cont
    # flow curves: 4 rates continuing from point to point (solid); 3 rates of a fluid, each
    # from the prepared state; 3 stresses from the prepared state
    cmd fc_rate flowcurve "${C[@]}" "${SOLID[@]}" --set flowcurve.values=5e-3,1e-2,2e-2,4e-2 \
        --set flowcurve.point_strain=0.4 --set flowcurve.transient_strain=0.1 --set flowcurve.min_blocks=4 \
        --from prep/prepared.state --out fc_rate
    cmd fc_fluid flowcurve "${C[@]}" "${FLUID[@]}" --set flowcurve.min=1e-2 --set flowcurve.max=4e-2 \
        --set flowcurve.points=3 --set flowcurve.start=prepared --set flowcurve.point_strain=1 \
        --set flowcurve.transient_strain=0.1 --set flowcurve.min_blocks=4 --out fc_fluid
    cmd fc_stress flowcurve "${C[@]}" "${FLUID[@]}" --set flowcurve.control=stress \
        --set flowcurve.values=3e-3,6e-3,1.2e-2 --set flowcurve.start=prepared --set flowcurve.point_steps=4000 \
        --set flowcurve.point_strain=0 --set flowcurve.transient_strain=0.05 --set flowcurve.min_blocks=4 \
        --set shear.rate=1e-3 --out fc_stress
    # a sweep of 2 p0 x 2 rates, one worker
    cat >sweep.ini <<'EOF'
[tissue]
N = 36
[prepare]
time_hot = 5
[dynamics]
T = 2e-3
[flowcurve]
point_strain = 0.3
transient_strain = 0.1
min_blocks = 4
[sweep]
p0 = 3.95, 4.1
values = 1e-2, 3e-2
workers = 1
EOF
    cmd sweep sweep sweep.ini --quiet --out sweep
    # relaxation: 3 p0 x 2 runs, short
    cmd relax relax "${C[@]}" --set dynamics.T=2e-2 --set relax.p0=4.1,4.2,4.3 --set relax.runs=2 \
        --set relax.time=40 --set relax.equilibrate=5 --set relax.lags=12 --set relax.origins=8 --out relax
    # per-cell fields of a state (the CSV; --vtp of every state is done below)
    cmd export_cells export run_rate/final.state --cells run_rate_cells.csv \
        --set observe.stress_measure=shear_magnitude
    cmd snapshot snapshot run_stress/final.state --png --width 200 --out snapshot
    # the constitutive model
    mkdir -p model fit
    cmd model_flowcurve model flowcurve --p0 3.85,3.95 --T 2e-4,1e-3 --points 40 --out model/flowcurve.csv --no-plot
    cmd model_ratecurve model ratecurve --p0 3.88 --points 30 --out model/ratecurve.csv --no-plot
    cmd model_dst model dst --points 12 --out model/dst.csv --no-plot
    cmd model_phase model phase --nT 8 --np0 8 --out model/phase.csv --no-plot
    cmd model_tc model tc
    cmd model_tc_set model tc --set model.a=0.01
    cmd model_tc_fixed model tc --set model.pstar=4.05
    cmd model_params model params --set model.kappa=3e4 --out model/params.ini
    # fits on the recorded simulation tables and on the model's curves
    cmd fit_hb_sim fit hb fc_rate/flowcurve.csv sweep/sweep.csv --include-unsteady --out fit/hb_sim.ini --no-plot
    cmd fit_hb_model fit hb model/flowcurve.csv --gdot-min 1e-4 --out fit/hb_model.ini --no-plot
    cmd fit_liquid fit liquid fc_fluid/flowcurve.csv --include-unsteady --fix-p0m 3.823 --fix-alpha 1.5 \
        --eta-tol 0.6 --out fit/liquid.ini --no-plot
    cmd fit_fstar fit fstar fc_stress/flowcurve.csv --include-unsteady --set model.pstar=4.3 \
        --out fit/fstar.ini --no-plot
    cmd fit_fstar_model fit fstar model/flowcurve.csv --control any --out fit/fstar_model.ini --no-plot
    cmd fit_tau fit tau relax/relax.csv --flowcurves fc_rate/flowcurve.csv --fix-p0m 3.9 --fix-alpha 1 \
        --out fit/tau.ini --no-plot
    cat >pstar.csv <<'EOF'
T,pstar,pstar_err
1e-4,4.020,0.004
3e-4,4.011,0.004
1e-3,3.992,0.005
3e-3,3.961,0.005
1e-2,3.915,0.006
EOF
    cmd fit_pstar fit pstar pstar.csv --out fit/pstar.ini --no-plot
    cmd fit_classify fit classify sweep/sweep.csv fc_rate/flowcurve.csv fc_stress/flowcurve.csv \
        model/flowcurve.csv --out fit/classes.csv
    cmd fit_all fit all fc_rate/flowcurve.csv fc_fluid/flowcurve.csv fc_stress/flowcurve.csv --include-unsteady \
        --set model.pstar=4.3 --fix-p0m 3.823 --fix-alpha 1.5 --eta-tol 0.6 --relax relax/relax.csv --out fit/all.ini --no-plot
    cmd fit_all_none fit all sweep/sweep.csv --out fit/all_none.ini --no-plot
    # every saved state, through export (compare --allow-state-format uses these)
    local st rel
    while IFS= read -r st; do
        rel=${st#./}
        mkdir -p "$dir/states/$(dirname "$rel")"
        cmd "export_state_$(echo "$rel" | tr '/.' '__')" export "$rel" --vtp "../states/$rel.vtp" \
            --cells "../states/$rel.cells.csv"
    done < <(find . -name '*.state' | LC_ALL=C sort)
    cd "$dir" || exit 1
    "$PY" "$here/scripts/golden_compare.py" manifest "$dir" || exit 1
    echo "golden: recorded $n commands with $V into $dir"
}

[ $# -ge 1 ] || usage
case $1 in
    record) [ $# -ge 2 ] && [ $# -le 3 ] || usage; shift; record "$@" ;;
    compare) [ $# -ge 3 ] || usage; shift; exec "$PY" "$here/scripts/golden_compare.py" compare "$@" ;;
    *) usage ;;
esac
