#!/usr/bin/env bash
# Kill trials: runs and sweeps are SIGKILLed at random moments (bash $RANDOM,
# seeded deterministically), then continued ('vmrheo run --resume DIR'; for a
# sweep the same command again). Every continuation must complete and give the
# uninterrupted reference byte for byte: every output file of runs (run.json:
# its final block; odd trials accumulate non-empty histograms and plot them),
# sweep.csv and every file of every point of sweeps. Right after each kill, no file under
# a final name may be half-written (final.state and timeseries.csv, when
# present, already equal the reference; run.json, manifest.json parse).
# A run killed before its first checkpoint has nothing to resume: --resume
# exits 2 with "no valid checkpoint" and the trial restarts it from scratch.
# Some trials kill the continuation too before continuing once more.
#
# Environment: VMR_KILL_RUNS (default 24), VMR_KILL_SWEEPS (default 8),
# VMR_KILL_SEED (default 20240611), VMR_KILL_KEEP=1 keeps the work directory.
# scripts/kill_trials.sh runs a longer campaign with the same script.
set -u
V=$1; B=$2; S=$3
NRUN=${VMR_KILL_RUNS:-24}
NSWEEP=${VMR_KILL_SWEEPS:-8}
SEED=${VMR_KILL_SEED:-20240611}
RANDOM=$SEED
T=$(mktemp -d "$B/testtmp_kill.XXXXXX")
fail=0
BGPID=
cleanup() {
  if [ -n "$BGPID" ]; then kill -9 -- "-$BGPID" 2>/dev/null; wait "$BGPID" 2>/dev/null; fi
  [ "${VMR_KILL_KEEP:-0}" = 1 ] && echo "work directory kept: $T" || rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 143' TERM INT
check() { if eval "$2"; then [ "${VERBOSE:-0}" = 1 ] && echo "ok   $1"; return 0; else echo "FAIL $1"; fail=1; return 1; fi; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
json_ok() { python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$1" 2>/dev/null; }

# Start "$@" in its own process group (setsid: the pid is the group id, so the
# whole group, sweep workers included, is killed at once), sleep a random
# moment in [lo_ms, hi_ms) ms, then SIGKILL the group. Sets KILLED=1 when the
# process was still running at the kill, else 0 (it finished first).
kill_at_random() { # lo_ms hi_ms cmd...
  local lo=$1 hi=$2; shift 2
  local ms=$(( lo + (RANDOM * 32768 + RANDOM) % (hi - lo) ))
  setsid "$@" >"$T/bg.log" 2>&1 &
  BGPID=$!
  sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
  if kill -0 "$BGPID" 2>/dev/null && kill -9 -- "-$BGPID" 2>/dev/null; then KILLED=1; else KILLED=0; fi
  wait "$BGPID" 2>/dev/null
  BGRC=$?
  BGPID=
  KILL_MS=$ms
}

# ---------------------------------------------------------------- runs
COMMON=(--set tissue.N=64 --set prepare.time_hot=2 --set prepare.max_iter=20000 --set run.strain=0
        --set run.steps=5000 --set run.output_every=100 --set run.checkpoint_every=500
        --set run.checkpoint_wall=0 --set shear.rate=0.01 --set dynamics.T=1e-3 --quiet)
# odd trials: non-empty histograms, whose sums go through the checkpoints (and
# whose plots, written after final.state, take longer than the dynamics)
HIST=(--set observe.from_strain=0.05)
"$V" prepare "${COMMON[@]}" --out "$T/prep" || { echo "FAIL prepare"; exit 1; }
P="$T/prep/prepared.state"
"$V" run "${COMMON[@]}" --from "$P" --out "$T/ref"; rc=$?
[ $rc -eq 0 ] && [ -s "$T/ref/final.state" ] || { echo "FAIL reference run (exit $rc)"; exit 1; }
"$V" run "${COMMON[@]}" "${HIST[@]}" --from "$P" --out "$T/refh"; rc=$?
[ $rc -eq 0 ] && [ -s "$T/refh/orientation.png" ] || { echo "FAIL reference run with histograms (exit $rc)"; exit 1; }
# duration of a run (fsync-bound, so noisy): the shortest of three
RUN_MS=1000000
for k in 1 2 3; do
  t0=$(now_ms); "$V" run "${COMMON[@]}" --from "$P" --out "$T/timing"; ms=$(( $(now_ms) - t0 ))
  [ $ms -lt $RUN_MS ] && RUN_MS=$ms; rm -rf "$T/timing"
done
[ $RUN_MS -lt 20 ] && RUN_MS=20
echo "reference run: 5000 steps, 9 checkpoints, ${RUN_MS} ms"
# every output file, byte for byte (run.json holds wall-clock times: its final block)
mapfile -t OUT_PLAIN < <(cd "$T/ref" && ls | grep -v '^run\.json$')
mapfile -t OUT_HIST < <(cd "$T/refh" && ls | grep -v '^run\.json$')
R="$T/ref"; REF_OUT=("${OUT_PLAIN[@]}"); ARGS=("${COMMON[@]}")
final_of() { python3 -c "import json,sys; print(json.dumps(json.load(open(sys.argv[1]))['final'], sort_keys=True))" "$1" 2>/dev/null; }

# What a kill left behind (the phase it reached) and whether it is sound.
has_ckpt() { [ -e "$1/checkpoint.state" ] || [ -e "$1/checkpoint.prev.state" ]; }
inspect_run() { # dir -> prints the phase; returns 1 on a half-written file under a final name
  local d=$1 ok=0 ph
  for f in "${REF_OUT[@]}"; do
    if [ -e "$d/$f" ] && ! cmp -s "$d/$f" "$R/$f"; then echo "FAIL $d/$f exists but differs from the reference" >&2; ok=1; fi
  done
  if [ -e "$d/run.json" ] && ! json_ok "$d/run.json"; then echo "FAIL $d/run.json does not parse" >&2; ok=1; fi
  if [ -e "$d/run.json" ]; then has_ckpt "$d" && ph=7_run_json_written || ph=8_completed
  elif [ -e "$d/final.state" ]; then ph=6_final_state_written
  elif [ -e "$d/timeseries.csv" ]; then ph=5_series_renamed
  elif [ -e "$d/checkpoint.state" ] && [ -e "$d/checkpoint.prev.state" ]; then ph=4_two_checkpoints
  elif [ -e "$d/checkpoint.state" ]; then ph=3_first_checkpoint
  elif [ -e "$d/checkpoint.prev.state" ]; then ph=2_during_checkpoint_write
  else ph=1_before_first_checkpoint; fi
  echo "$ph"
  return $ok
}
no_tmp() { ! ls -A "$1" 2>/dev/null | grep -q '\.tmp\.'; }

declare -A PHASE
n_kill=0 n_resumed=0 n_restart=0 n_finished_first=0 n_double=0 n_tmp_left=0 n_done_at_kill=0
for i in $(seq 1 "$NRUN"); do
  D="$T/run$i"
  if [ $((i % 2)) -eq 1 ]; then R="$T/refh"; REF_OUT=("${OUT_HIST[@]}"); ARGS=("${COMMON[@]}" "${HIST[@]}")
  else R="$T/ref"; REF_OUT=("${OUT_PLAIN[@]}"); ARGS=("${COMMON[@]}"); fi
  # up to 6 attempts: a run that finishes before its kill is checked, and the
  # duration estimate shrinks (fsync times vary a lot from disk to disk)
  for attempt in 1 2 3 4 5 6; do
    # every third trial aims at the last fifth of the run: completion and outputs
    # (RUN_MS is the duration of a run without plots: the dynamics and outputs
    # of a run with histograms too, before its plots)
    if [ $((i % 3)) -eq 0 ]; then lo=$((RUN_MS * 4 / 5)); else lo=0; fi
    kill_at_random $lo "$RUN_MS" "$V" run "${ARGS[@]}" --from "$P" --out "$D"
    [ $KILLED -eq 1 ] && { RUN_MS=$((RUN_MS * 21 / 20)); break; }
    n_finished_first=$((n_finished_first + 1))
    for f in "${REF_OUT[@]}"; do check "run $i (not killed): $f" "cmp -s '$R/$f' '$D/$f'"; done
    rm -rf "$D"
    RUN_MS=$((RUN_MS * 3 / 4)); [ $RUN_MS -lt 20 ] && RUN_MS=20
  done
  [ $KILLED -eq 1 ] || continue
  n_kill=$((n_kill + 1))
  ph=$(inspect_run "$D") || fail=1
  PHASE[$ph]=$(( ${PHASE[$ph]:-0} + 1 ))
  no_tmp "$D" || n_tmp_left=$((n_tmp_left + 1))
  # every 4th trial: kill the continuation as well, at a random moment
  if [ $((i % 4)) -eq 0 ] && has_ckpt "$D"; then
    kill_at_random 0 "$RUN_MS" "$V" run --resume "$D" --quiet
    if [ $KILLED -eq 1 ]; then
      n_double=$((n_double + 1)); n_kill=$((n_kill + 1))
      ph2=$(inspect_run "$D") || fail=1
      ph="$ph, then $ph2"
    else
      # the resume completed before its kill
      n_resumed=$((n_resumed + 1))
      check "run $i ($ph): resume exits 0" "[ $BGRC -eq 0 ] || { cat '$T/bg.log'; false; }"
      ph="$ph, resumed"
    fi
  fi
  if [[ $ph == *resumed ]]; then
    :
  elif [ -e "$D/run.json" ] && ! has_ckpt "$D"; then
    # the kill came after the last output (while the process was exiting)
    n_done_at_kill=$((n_done_at_kill + 1))
  elif ! has_ckpt "$D"; then
    out=$("$V" run --resume "$D" --quiet 2>&1); rc=$?
    check "run $i ($ph): nothing to resume only when killed before the first checkpoint" "[[ \$ph == 1_* ]]"
    check "run $i ($ph): --resume without a checkpoint exits 2, 'no valid checkpoint'" \
      "[ $rc -eq 2 ] && echo \"\$out\" | grep -q 'no valid checkpoint'"
    # nothing to resume: the same command from scratch (--force: the
    # directory holds the killed run's partial outputs)
    n_restart=$((n_restart + 1))
    "$V" run "${ARGS[@]}" --from "$P" --out "$D" --force 2>/dev/null; rc=$?
    check "run $i ($ph, ${KILL_MS} ms): restart from scratch exits 0" "[ $rc -eq 0 ]"
  else
    n_resumed=$((n_resumed + 1))
    out=$("$V" run --resume "$D" --quiet 2>&1); rc=$?
    check "run $i ($ph, ${KILL_MS} ms): resume exits 0" "[ $rc -eq 0 ] || { echo \"exit $rc: \$out\"; false; }"
  fi
  for f in "${REF_OUT[@]}"; do check "run $i ($ph): $f equals the reference" "cmp -s '$R/$f' '$D/$f'"; done
  check "run $i: run.json completed" "grep -q '\"status\":[[:space:]]*\"completed\"' '$D/run.json'"
  check "run $i: run.json final block equals the reference" "[ \"\$(final_of '$R/run.json')\" = \"\$(final_of '$D/run.json')\" ]"
  check "run $i: checkpoints and partial series removed" "! has_ckpt '$D' && [ ! -e '$D/timeseries.csv.partial' ]"
  check "run $i: no stale temporary file" "no_tmp '$D'"
  rm -rf "$D"
done
echo "runs: $NRUN trials, $n_kill kills ($n_double of them during a resume), $n_finished_first more runs finished before their kill (checked, then retried);"
echo "      continued: $n_resumed by --resume, $n_restart from scratch (killed before the first checkpoint),"
echo "      $n_done_at_kill needed nothing (killed while exiting after the last output);"
echo "      right after the kill $n_tmp_left had a stale *.tmp.* file (removed by the continuation)"
for k in "${!PHASE[@]}"; do echo "      phase reached at the first kill: $k ${PHASE[$k]}"; done | sort

# A fresh run into a directory holding an earlier run's checkpoints is
# refused (exit 2, checkpoints untouched); with --force they are deleted
# first, so when the new run is killed before checkpointing itself,
# --resume cannot splice the earlier run's checkpoint onto the new series.
D="$T/stale"
"$V" run "${COMMON[@]}" --from "$P" --set shear.rate=0.02 --set run.steps=200000 --out "$D" &
BGPID=$!
for k in $(seq 1 500); do [ -e "$D/checkpoint.prev.state" ] && break; sleep 0.01; done
kill -9 $BGPID 2>/dev/null; wait $BGPID 2>/dev/null; BGPID=
check "stale: the earlier run left checkpoints" "has_ckpt '$D'"
ck=$(cat "$D"/checkpoint*.state | cksum)
out=$("$V" run "${COMMON[@]}" --from "$P" --set run.steps=200000 --set run.checkpoint_every=0 --out "$D" 2>&1); rc=$?
check "stale: a new run into it is refused (exit $rc) and keeps the checkpoints" \
  "[ $rc -eq 2 ] && echo \"\$out\" | grep -q -- '--resume' && [ \"\$(cat '$D'/checkpoint*.state | cksum)\" = '$ck' ]"
# (wait until --force has cleared the earlier run's files and the new run
# has written rows: the earlier run's partial series is there from the start;
# the run is long enough that the kill comes before it ends, even unloaded)
"$V" run "${COMMON[@]}" --from "$P" --set run.steps=5000000 --set run.checkpoint_every=0 --out "$D" --force 2>/dev/null &
BGPID=$!
for k in $(seq 1 1000); do
  [ ! -e "$D/checkpoint.state" ] && [ ! -e "$D/checkpoint.prev.state" ] && [ -s "$D/timeseries.csv.partial" ] && break
  sleep 0.01
done
sleep 0.1
kill -9 $BGPID 2>/dev/null; wait $BGPID 2>/dev/null; BGPID=
out=$("$V" run --resume "$D" --quiet 2>&1); rc=$?
check "stale: the earlier run's checkpoint is not resumed over the new series (exit $rc)" \
  "[ $rc -eq 2 ] && echo \"\$out\" | grep -q 'no valid checkpoint'"

# ---------------------------------------------------------------- sweeps
cp "$S/tests/data/small_sweep.ini" "$T/sw.ini"
t0=$(now_ms)
"$V" sweep "$T/sw.ini" --out "$T/swref" --workers 2 --quiet; rc=$?
SW_MS=$(( $(now_ms) - t0 ))
[ $rc -eq 0 ] && [ -s "$T/swref/sweep.csv" ] || { echo "FAIL reference sweep (exit $rc)"; exit 1; }
[ $SW_MS -lt 20 ] && SW_MS=20
echo "reference sweep: 3 points of 3000 steps, 2 workers, ${SW_MS} ms"

s_kill=0 s_finished_first=0 s_double=0 sp_done=0 sp_ckpt=0 sp_early=0 sw_tmp=0
for i in $(seq 1 "$NSWEEP"); do
  D="$T/sw$i"
  for attempt in 1 2 3 4 5 6; do
    kill_at_random 0 "$SW_MS" "$V" sweep "$T/sw.ini" --out "$D" --workers 2 --quiet
    [ $KILLED -eq 1 ] && break
    s_finished_first=$((s_finished_first + 1))
    check "sweep $i (not killed): sweep.csv" "cmp -s '$T/swref/sweep.csv' '$D/sweep.csv'"
    rm -rf "$D"
    SW_MS=$((SW_MS * 3 / 4)); [ $SW_MS -lt 20 ] && SW_MS=20
  done
  if [ $KILLED -eq 1 ]; then
    s_kill=$((s_kill + 1))
    find "$D" -name '*.tmp.*' 2>/dev/null | grep -q . && sw_tmp=$((sw_tmp + 1))
    for q in "$D"/points/pt*; do
      [ -d "$q" ] || continue
      if [ -e "$q/result.json" ]; then sp_done=$((sp_done + 1))
      elif has_ckpt "$q"; then sp_ckpt=$((sp_ckpt + 1))
      else sp_early=$((sp_early + 1)); fi
    done
    [ -e "$D/manifest.json" ] && { check "sweep $i: manifest.json parses after the kill" "json_ok '$D/manifest.json'"; }
    for r in "$D"/points/*/result.json; do
      [ -e "$r" ] && check "sweep $i: $r parses after the kill" "json_ok '$r'"
    done
    if [ $((i % 2)) -eq 0 ]; then
      kill_at_random 0 "$SW_MS" "$V" sweep "$T/sw.ini" --out "$D" --workers 2 --quiet
      [ $KILLED -eq 1 ] && { s_double=$((s_double + 1)); s_kill=$((s_kill + 1)); }
    fi
  fi
  out=$("$V" sweep "$T/sw.ini" --out "$D" --workers 2 --quiet 2>&1); rc=$?
  check "sweep $i (${KILL_MS} ms): rerun exits 0" "[ $rc -eq 0 ] || { echo \"exit $rc: \$out\"; false; }"
  check "sweep $i: sweep.csv equals the reference" "cmp -s '$T/swref/sweep.csv' '$D/sweep.csv'"
  for p in "$T"/swref/points/*; do
    q="$D/points/$(basename "$p")"
    for f in $(cd "$p" && ls); do
      check "sweep $i: $(basename "$p") $f equals the reference" "cmp -s '$p/$f' '$q/$f'"
    done
  done
  check "sweep $i: no checkpoint left in the points" "! ls '$D'/points/*/checkpoint*.state >/dev/null 2>&1"
  check "sweep $i: no stale temporary file" "! find '$D' -name '*.tmp.*' | grep -q ."
  check "sweep $i: manifest all done" "python3 -c \"import json; m=json.load(open('$D/manifest.json')); assert m['summary']['done']==3\""
  rm -rf "$D"
done
echo "sweeps: $NSWEEP trials, $s_kill kills ($s_double during a rerun), $s_finished_first more sweeps finished before their kill (checked, then retried);"
echo "        points at the first kills: $sp_done done (kept), $sp_ckpt checkpointed (resumed), $sp_early started, not checkpointed (rerun);"
echo "        right after the kill $sw_tmp had a stale *.tmp.* file (removed by the rerun)"

total=$((n_kill + s_kill))
check "at least 20 kills in all ($total)" "[ $total -ge 20 ]" || true
echo "kill trials: $total SIGKILLs, $((NRUN + NSWEEP)) trials"
[ $fail -eq 0 ] && echo "cli_kill_trials: all passed (nothing lost)" || echo "cli_kill_trials: FAILED"
exit $fail
