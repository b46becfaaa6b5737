#!/usr/bin/env bash
# A numerical blow-up never ends as success (docs/reliability.md "Numerical
# blow-up"): each trigger of issue 11 (short runs, small N) either is refused
# before any work (exit 2, the keys named, no output directory) or stops the
# run with exit 1 and a message naming the step, the quantity and the likely
# cause, with nothing under a final name claiming success: no final.state, no
# timeseries.csv, no NaN or inf in any time series, run.json (if any) says
# "failed" with the reason, and every state left behind loads.
# usage: cli_blowup.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_cli_blowup.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

# nothing under a final name claims success; every state left there loads
no_success() { # dir
  local d=$1 ok=0
  [ -e "$d/final.state" ] && ok=1
  [ -e "$d/timeseries.csv" ] && ok=1
  if [ -e "$d/run.json" ]; then
    python3 -c "import json,sys; d=json.load(open('$d/run.json')); sys.exit(0 if d['status']=='failed' and 'numerical blow-up' in (d['reason'] or '') else 1)" || ok=1
  fi
  if ls "$d"/timeseries* >/dev/null 2>&1 && grep -qi 'nan\|inf' "$d"/timeseries*; then ok=1; fi
  for s in "$d"/*.state; do
    [ -e "$s" ] || continue
    "$V" export "$s" --cells "$T/cells.csv" >/dev/null 2>&1 || ok=1
  done
  return $ok
}

# trigger: exit 1, "numerical blow-up at step N", the quantity and the cause
blowup() { # label pattern --set ... (the rest: arguments of vmrheo run)
  local label=$1 pat=$2; shift 2
  local out="$T/$(echo "$label" | tr -c 'a-zA-Z0-9\n' '_')"
  err=$("$V" run "$@" --out "$out" 2>&1); rc=$?
  check "$label: exit 1" "[ $rc -eq 1 ]"
  check "$label: message names step, quantity and cause" \
    "echo \"\$err\" | grep -q 'numerical blow-up at step [0-9]* (time [0-9.e+-]*): ' && echo \"\$err\" | grep -q 'Likely cause: ' && echo \"\$err\" | grep -q '$pat'"
  check "$label: nothing under a final name claims success" "no_success '$out'"
}

# refusal: exit 2 naming the keys, no output directory
refused() { # label keys-pattern --set ...
  local label=$1 pat=$2; shift 2
  local out="$T/$(echo "$label" | tr -c 'a-zA-Z0-9\n' '_')"
  err=$("$V" run "$@" --out "$out" 2>&1); rc=$?
  check "$label: refused, exit 2, keys named, nothing written" \
    "[ $rc -eq 2 ] && echo \"\$err\" | grep -q '$pat' && [ ! -e '$out' ]"
}

ISSUE=(--quiet --set tissue.N=64 --set run.steps=3000 --set run.strain=0)
# the production-run triggers start from one prepared tissue
"$V" prepare --quiet --set tissue.N=36 --set prepare.time_hot=2 --out "$T/p" || { echo "FAIL prepare"; exit 1; }
SHORT=(--quiet --set tissue.N=36 --set run.steps=3000 --set run.strain=0 --from "$T/p/prepared.state")

# the issue's command and the other dt of its range: stopped in the hot run
# at once, or refused (dt > 2x the stability limit, docs/physics.md)
blowup "dt=0.1" "the force on vertex [0-9]* is .*dynamics.dt = 0.1 is too large" "${ISSUE[@]}" --set dynamics.dt=0.1
blowup "dt=0.09" "the force on vertex" "${ISSUE[@]}" --set dynamics.dt=0.09
blowup "dt=0.15" "the force on vertex" "${ISSUE[@]}" --set dynamics.dt=0.15
refused "dt=0.2" "dynamics.dt = 0.2 is unstable for tissue.KA = 1, tissue.KP = 1, dynamics.xi = 1" \
  "${ISSUE[@]}" --set dynamics.dt=0.2
# in the production run, after a valid preparation
blowup "T=1000" "the force on vertex.*dynamics.T = 1000 is too high" "${SHORT[@]}" --set dynamics.T=1000
blowup "p0=100" "the force on vertex" "${SHORT[@]}" --set tissue.p0=100
refused "KP=1e6" "tissue.KP = 1e+06" "${SHORT[@]}" --set tissue.KP=1e6
refused "KA=1e6" "tissue.KA = 1e+06" "${SHORT[@]}" --set tissue.KA=1e6
refused "xi=1e-12" "dynamics.xi = 1e-12" "${SHORT[@]}" --set dynamics.xi=1e-12
refused "rate=1e6" "shear.rate = 1e+06 with dynamics.dt = 0.01" "${SHORT[@]}" --set shear.rate=1e6
blowup "rate=50" "the force on vertex.*shear.rate = 50 is too high" "${SHORT[@]}" --set shear.rate=50
# stress control: a huge gain is refused, a large one and a huge target
# stress stop when the strain per step passes 1 (before the box arithmetic
# of src/box.c could overflow its image counts)
refused "stress B=1e9" "shear.B = 1e+09 is unstable with dynamics.dt = 0.01 and dynamics.xi = 1" \
  "${SHORT[@]}" --set shear.mode=stress --set shear.B=1e9
blowup "stress B=2e4" "the shear rate is .*a strain of .* per step (at most 1).*shear.B = 20000" \
  "${SHORT[@]}" --set shear.mode=stress --set shear.B=2e4
blowup "stress sigma0=1e6" "the shear rate is .*a strain of .* per step" \
  "${SHORT[@]}" --set shear.mode=stress --set shear.stress=1e6

# a blow-up after checkpoints: the message names the kept checkpoint, which
# loads (a checkpoint is written only of a state that passes the reader's
# checks, vmr_sim_check)
blowup "B=2e4 with checkpoints" "the shear rate is .*the last good checkpoint is kept" \
  "${SHORT[@]}" --set shear.mode=stress --set shear.B=2e4 --set run.output_every=1 --set run.checkpoint_every=2 \
  --set run.checkpoint_wall=0
check "B=2e4 with checkpoints: a checkpoint is kept" "[ -e '$T/B_2e4_with_checkpoints/checkpoint.state' ]"
# noise too strong for the tissue: finite but broken before the force guard
# fires; the checkpoint writer's check stops it instead
err=$("$V" run "${SHORT[@]}" --set dynamics.T=30 --set run.output_every=1 --set run.checkpoint_every=2 \
  --set run.checkpoint_wall=0 --out "$T/T30" 2>&1); rc=$?
check "T=30 with checkpoints: exit 1, step and cause named, nothing claims success" \
  "[ $rc -eq 1 ] && echo \"\$err\" | grep -q '\(numerical blow-up\|invariant violated\) at step [0-9]* (time' && echo \"\$err\" | grep -q 'Likely cause' && [ ! -e '$T/T30/final.state' ] && [ ! -e '$T/T30/timeseries.csv' ] && grep -q '\"status\":[[:space:]]*\"failed\"' '$T/T30/run.json'"
for s in "$T"/T30/*.state; do
  [ -e "$s" ] || continue
  check "T=30 with checkpoints: $(basename "$s") loads" "'$V' export '$s' --cells '$T/cells.csv' >/dev/null 2>&1"
done

# prepare: a hot run that blows up leaves no prepared state and no
# "converged": true (FIRE converges only on finite forces)
err=$("$V" prepare --quiet --set tissue.N=64 --set dynamics.dt=0.05 --out "$T/prep" 2>&1); rc=$?
check "prepare dt=0.05: exit 1, step and cause named" \
  "[ $rc -eq 1 ] && echo \"\$err\" | grep -q 'hot run: numerical blow-up at step [0-9]* .*Likely cause: '"
check "prepare dt=0.05: no prepared.state, no prepare.json saying converged" \
  "[ ! -e '$T/prep/prepared.state' ] && ! grep -qs '\"converged\":[[:space:]]*true' '$T/prep/prepare.json'"

# a flow curve or sweep whose last point would be refused (shear.rate dt > 1)
# is refused before any work: exit 2, the key and value named, nothing run
# (main ran the first points, then exited 2 at the refused one)
for cmd in flowcurve sweep; do
  err=$("$V" $cmd --quiet --set tissue.N=16 --set prepare.time_hot=0.1 --set flowcurve.min=1 \
    --set flowcurve.max=200 --set flowcurve.points=2 --set flowcurve.point_strain=0.5 \
    --set flowcurve.transient_strain=0.1 --out "$T/late_$cmd" 2>&1); rc=$?
  check "$cmd with a refused last point: exit 2 before any work, shear.rate = 200 named" \
    "[ $rc -eq 2 ] && echo \"\$err\" | grep -q 'point at shear.rate = 200 is refused' && [ ! -e '$T/late_$cmd' ]"
done

# a stable run is untouched: completed, finite, reason null
"$V" run --quiet --set tissue.N=36 --set prepare.time_hot=2 --set run.steps=200 --set run.strain=0 \
  --out "$T/good"; rc=$?
check "stable run: completed, finite rows, reason null" \
  "[ $rc -eq 0 ] && [ -s '$T/good/final.state' ] && ! grep -qi 'nan\|inf' '$T/good/timeseries.csv' && python3 -c \"import json,sys; d=json.load(open('$T/good/run.json')); sys.exit(0 if d['status']=='completed' and d['reason'] is None else 1)\""

[ $fail -eq 0 ] && echo "cli_blowup: passed" || echo "cli_blowup: FAILED"
exit $fail
