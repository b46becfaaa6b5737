#!/usr/bin/env bash
# The validation campaign at the paper's protocol (issue 17; validation/README.md): resumable
# over sessions and machines. Each part is a `vmrheo sweep` in validation/runs/PART (states,
# time series; not committed); its results (manifest.json, every finished point's result.json,
# sweep.csv) are copied to validation/results/PART (committed). On a machine without the run
# directory the committed results are put back first, so the sweep skips the finished points
# and runs only the others. Run it again to continue; Ctrl-C (or the end of a session) stops the
# running points at a checkpoint (kept in runs/, local to the machine).
#
#   validation/run.sh PART... [--workers K] [--vmrheo PATH] [--smoke] [--root DIR]
#   PART: jump (item 2), size (item 3: N = 100, 400), size1600 (item 3: N = 1600, one seed),
#         size100b (N = 100, seeds 3-8), size1600b (N = 1600, seed 2),
#         scurve390, scurve388, scurve396 (item 1: stress-controlled up/down ramps at N = 400,
#         a `vmrheo flowcurve`, then validation/stickslip.py), pstar (item 4: T = 0 flow curves
#         at p0 = 3.95 .. 4.15), solid (item 4: the solid branch at T = 2e-4, five rates per decade),
#         tau (item 4: tau(p0) at 4.00-4.10, one `vmrheo relax` per p0), scurve390s2 (item 1, seed 2),
#         list (the parts and their state)
#   --smoke: tiny points into runs-smoke/ and results-smoke/ (tests the driver only)
#   --root DIR: runs/ and results/ under DIR instead of validation/ (tests)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
vm=""
workers=0
smoke=0
root=""
parts=()
while [ $# -gt 0 ]; do
    case "$1" in
    --workers) workers=${2:?}; shift 2 ;;
    --vmrheo) vm=${2:?}; shift 2 ;;
    --smoke) smoke=1; shift ;;
    --root) root=${2:?}; shift 2 ;;
    -h | --help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) parts+=("$1"); shift ;;
    esac
done
[ ${#parts[@]} -gt 0 ] || { echo "run.sh: name a part (jump, size, size1600, scurve390, pstar, list, ...)" >&2; exit 2; }
if [ -z "$vm" ]; then
    for c in "$here/../build/vmrheo" "$(command -v vmrheo 2>/dev/null || true)"; do
        if [ -n "$c" ] && [ -x "$c" ]; then vm=$c; break; fi
    done
fi
[ -n "$vm" ] && [ -x "$vm" ] || { echo "run.sh: no vmrheo program (--vmrheo PATH)" >&2; exit 2; }
base=${root:-$here}
runs=$base/runs
res=$base/results
SM=()
SMF=()
SMR=()
if [ "$smoke" = 1 ]; then
    runs=$base/runs-smoke
    res=$base/results-smoke
    SM=(--set tissue.N=16 --set prepare.time_hot=2 --set flowcurve.point_strain=0.3 --set flowcurve.transient_strain=0.1
        --set flowcurve.points=2 --set flowcurve.min=1e-2 --set sweep.seeds=1 --set sweep.p0=3.9,3.96)
    # a flow curve part: 2 stresses up and down, a few hundred steps each
    SMF=(--set tissue.N=16 --set prepare.time_hot=2 --set flowcurve.point_steps=300 --set flowcurve.values=1e-3,4e-2)
    # a relax part: two short runs per p0
    SMR=(--set tissue.N=16 --set prepare.time_hot=2 --set relax.runs=2 --set relax.time=60 --set relax.equilibrate=5 --set relax.sample_every=10)
fi
ALL=(jump size size1600 size100b size1600b scurve390 scurve388 scurve396 scurve390s2 pstar solid tau)
# the parts: configuration file and its --set overrides
part_args() { # PART -> ini and overrides on stdout, one per line
    case "$1" in
    jump) echo jump_points.ini ;;
    size) echo finite_size.ini ;;
    size1600) printf '%s\n' finite_size.ini --set sweep.key_values=1600 --set sweep.seeds=1 ;;
    size100b) printf '%s\n' finite_size.ini --set sweep.key_values=100 --set sweep.seeds=3,4,5,6,7,8 ;;
    size1600b) printf '%s\n' finite_size.ini --set sweep.key_values=1600 --set sweep.seeds=2 ;;
    scurve390) echo scurve.ini ;;
    scurve388) printf '%s\n' scurve.ini --set tissue.p0=3.88 ;;
    scurve396) printf '%s\n' scurve.ini --set tissue.p0=3.96 ;;
    scurve390s2) printf '%s\n' scurve.ini --set tissue.seed=2 ;;
    tau) echo tau_relax.ini ;;
    pstar) echo pstar_T0.ini ;;
    solid) echo solid_branch.ini ;;
    *) return 1 ;;
    esac
}
part_kind() { # PART -> the command: sweep, or flowcurve (points continuing from each other)
    case "$1" in scurve*) echo flowcurve ;; tau) echo relax ;; *) echo sweep ;; esac
}
log() { printf '[validation] %s\n' "$1" >&2; }

save_results() { # PART: the run's results into results/PART (atomically per file)
    local p=$1 d=$runs/$1 r=$res/$1
    mkdir -p "$r/points"
    local n=0 f
    for f in manifest.json sweep.csv flowcurve.json flowcurve.csv; do
        [ -f "$d/$f" ] && cp "$d/$f" "$r/$f.tmp" && mv "$r/$f.tmp" "$r/$f"
    done
    for f in "$d"/p*/relax.csv; do # a relax part: relax.csv and overlap.csv per p0 directory
        [ -f "$f" ] || continue
        local q; q=$(basename "$(dirname "$f")")
        mkdir -p "$r/$q"
        for g in relax.csv overlap.csv; do
            [ -f "$d/$q/$g" ] && cp "$d/$q/$g" "$r/$q/$g.tmp" && mv "$r/$q/$g.tmp" "$r/$q/$g"
        done
        n=$((n + 1))
    done
    for f in "$d"/points/*/result.json; do
        [ -f "$f" ] || continue
        local pt; pt=$(basename "$(dirname "$f")")
        mkdir -p "$r/points/$pt"
        cmp -s "$f" "$r/points/$pt/result.json" || { cp "$f" "$r/points/$pt/result.json.tmp" && mv "$r/points/$pt/result.json.tmp" "$r/points/$pt/result.json"; }
        n=$((n + 1))
    done
    log "$p: $n finished points in ${r#"$base"/}"
}

restore_results() { # PART: a run directory made from the committed results (another machine)
    local d=$runs/$1 r=$res/$1 f
    if [ "$(part_kind "$1")" = flowcurve ]; then
        # each point starts from the previous point's final state, which is not committed: a
        # flow curve part without its run directory starts over (bitwise the same points)
        [ -d "$d" ] || [ ! -f "$r/flowcurve.json" ] || log "$1: no run directory here; a flow curve part starts over (the points continue from each other's states, which are not committed)"
        return 0
    fi
    if [ "$(part_kind "$1")" = relax ]; then # the finished p0 (relax.csv) are not run again
        [ -d "$d" ] || [ ! -d "$r" ] || {
            log "$1: no run directory here; starting from the committed results"
            for f in "$r"/p*/relax.csv; do
                [ -f "$f" ] || continue
                mkdir -p "$d/$(basename "$(dirname "$f")")"
                cp "$(dirname "$f")"/*.csv "$d/$(basename "$(dirname "$f")")/"
            done
        }
        return 0
    fi
    [ -d "$d" ] || [ ! -f "$r/manifest.json" ] || {
        log "$1: no run directory here; starting from the committed results"
        mkdir -p "$d/points"
        cp "$r/manifest.json" "$d/manifest.json"
        for f in "$r"/points/*/result.json; do
            [ -f "$f" ] || continue
            mkdir -p "$d/points/$(basename "$(dirname "$f")")"
            cp "$f" "$d/points/$(basename "$(dirname "$f")")/result.json"
        done
    }
}

for p in "${parts[@]}"; do
    if [ "$p" = list ]; then
        for q in "${ALL[@]}"; do
            if [ -f "$res/$q/manifest.json" ]; then
                echo "$q: $(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['summary'])" "$res/$q/manifest.json" 2>/dev/null || echo '?')"
            elif [ "$(part_kind "$q")" = relax ] && [ -d "$res/$q" ]; then
                echo "$q: $(ls "$res/$q"/p*/relax.csv 2>/dev/null | wc -l) p0 done"
            elif [ -f "$res/$q/flowcurve.json" ]; then
                echo "$q: $(python3 -c "import json,sys,collections; print(dict(collections.Counter(p['state'] for p in json.load(open(sys.argv[1]))['points'])))" "$res/$q/flowcurve.json" 2>/dev/null || echo '?')"
            else echo "$q: not started"; fi
        done
        continue
    fi
    mapfile -t A < <(part_args "$p") || { echo "run.sh: unknown part '$p'" >&2; exit 2; }
    [ ${#A[@]} -gt 0 ] || { echo "run.sh: unknown part '$p'" >&2; exit 2; }
    ini=$here/${A[0]}
    mkdir -p "$runs"
    restore_results "$p"
    kind=$(part_kind "$p")
    log "$p: vmrheo $kind ${A[0]} ${A[*]:1} (workers ${workers})"
    rc=0
    if [ "$kind" = relax ]; then
        # one `vmrheo relax` per p0 of [relax] p0 into runs/PART/pP0 (no checkpoints: an
        # interrupted p0 starts over, a finished one, with its relax.csv, is skipped)
        mapfile -t P0S < <("$vm" config "$ini" "${A[@]:1}" | sed -n '/^\[relax\]/,/^\[/s/^p0 = //p' | tr ',' '\n' | tr -d ' ')
        for x in "${P0S[@]}"; do
            [ -n "$x" ] || continue
            [ -f "$runs/$p/p$x/relax.csv" ] && continue
            mkdir -p "$runs/$p"
            "$vm" relax "$ini" "${A[@]:1}" ${SMR[@]+"${SMR[@]}"} --set relax.p0="$x" --quiet --force --out "$runs/$p/p$x" || { rc=$?; break; }
        done
    elif [ "$kind" = flowcurve ]; then
        # one chain of points: no workers (flowcurve.workers serves prepared starts only)
        "$vm" flowcurve "$ini" "${A[@]:1}" ${SMF[@]+"${SMF[@]}"} --quiet --out "$runs/$p" || rc=$?
    else
        "$vm" sweep "$ini" "${A[@]:1}" ${SM[@]+"${SM[@]}"} --workers "$workers" --quiet --out "$runs/$p" || rc=$?
    fi
    save_results "$p"
    if [ "$kind" = flowcurve ] && [ -f "$here/stickslip.py" ]; then
        # per-point stick-slip statistics and window means from the time series into results/PART
        /usr/bin/python3 "$here/stickslip.py" "$runs/$p" "$res/$p" || log "$p: stickslip.py failed (rc $?)"
    fi
    # exit 1: some points failed (manifest.json says which): kept, the others go on; 130: stopped
    [ "$rc" -eq 0 ] || [ "$rc" -eq 1 ] || exit "$rc"
done
