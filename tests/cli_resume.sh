#!/usr/bin/env bash
# Checkpoint and resume: a run killed (SIGKILL or SIGTERM) and resumed ends in
# the same state, byte for byte, as the uninterrupted run, under rate and
# stress control; a corrupt newest checkpoint falls back to the previous one.
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_resume.XXXXXX")
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

wait_for() { # file, timeout in 0.01 s ticks
  local i=0
  while [ ! -e "$1" ] && [ $i -lt $2 ]; do sleep 0.01; i=$((i+1)); done
  [ -e "$1" ]
}

# SIGKILL run PID once all FILEs exist. The files are looked at while the run
# is stopped (SIGSTOP): the rotation renames checkpoint.state to .prev before
# it writes the new one, and with a checkpoint every few ms a rotation could
# otherwise fall between the look and the kill.
kill_when() { # pid, timeout in 0.01 s ticks, file...
  local pid=$1 n=$2 i f ok; shift 2
  for i in $(seq 1 "$n"); do
    ok=1; for f in "$@"; do [ -e "$f" ] || ok=0; done
    if [ $ok -eq 1 ]; then
      kill -STOP "$pid" 2>/dev/null
      ok=1; for f in "$@"; do [ -e "$f" ] || ok=0; done
      [ $ok -eq 1 ] && break
      kill -CONT "$pid" 2>/dev/null
    fi
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
}

# (prepare.max_iter: the hot run of noise version 2 leaves this N = 400 tissue needing more than
# 40000 FIRE iterations)
for mode in rate stress; do
  COMMON=(--set tissue.N=400 --set prepare.time_hot=2 --set prepare.max_iter=200000 --set run.strain=0 --set run.steps=24000
          --set run.output_every=200 --set shear.mode=$mode --set shear.rate=0.01 --set shear.stress=0.004
          --set dynamics.T=1e-3 --quiet)
  "$V" prepare "${COMMON[@]}" --out "$T/$mode/prep" || fail=1
  P="$T/$mode/prep/prepared.state"
  "$V" run "${COMMON[@]}" --from "$P" --out "$T/$mode/straight"
  check "$mode: straight run" "[ -s '$T/$mode/straight/final.state' ]"

  # SIGKILL after the first checkpoint, then resume
  "$V" run "${COMMON[@]}" --from "$P" --set run.checkpoint_every=2000 --out "$T/$mode/k9" &
  pid=$!
  wait_for "$T/$mode/k9/checkpoint.state" 3000
  kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
  check "$mode: killed before completion" "[ ! -e '$T/$mode/k9/final.state' ]"
  check "$mode: no timeseries under its final name" "[ ! -e '$T/$mode/k9/timeseries.csv' ]"
  "$V" run --resume "$T/$mode/k9" --quiet; rc=$?
  check "$mode: resume after SIGKILL exits 0" "[ $rc -eq 0 ]"
  check "$mode: resumed final state equals the straight run" "cmp -s '$T/$mode/straight/final.state' '$T/$mode/k9/final.state'"
  check "$mode: resumed time series equals the straight run" "cmp -s '$T/$mode/straight/timeseries.csv' '$T/$mode/k9/timeseries.csv'"
  check "$mode: resumed histograms equal the straight run's" "cmp -s '$T/$mode/straight/stress_hist.csv' '$T/$mode/k9/stress_hist.csv' && cmp -s '$T/$mode/straight/orientation.csv' '$T/$mode/k9/orientation.csv'"
  check "$mode: checkpoints removed after completion" "[ ! -e '$T/$mode/k9/checkpoint.state' ]"

  # SIGTERM: checkpoint at the signal and a clean exit
  "$V" run "${COMMON[@]}" --from "$P" --set run.checkpoint_every=2000 --out "$T/$mode/term" &
  pid=$!
  wait_for "$T/$mode/term/checkpoint.state" 3000
  kill -TERM $pid; wait $pid; rc=$?
  check "$mode: SIGTERM exits 130" "[ $rc -eq 130 ]"
  check "$mode: run.json says interrupted" "grep -q interrupted '$T/$mode/term/run.json'"
  # the physics of a resumed run is the checkpoint's: a changed key is refused
  cp "$T/$mode/term/checkpoint.state" "$T/$mode/ck.copy"
  out=$("$V" run --resume "$T/$mode/term" --set dynamics.dt=0.02 --quiet 2>&1); rc=$?
  check "$mode: resume with a changed dt exits 2 naming the key" "[ $rc -eq 2 ] && echo \"\$out\" | grep -q 'dynamics.dt is 0.01 in the checkpoint and 0.02 now'"
  check "$mode: and leaves the checkpoint as it was" "cmp -s '$T/$mode/ck.copy' '$T/$mode/term/checkpoint.state'"
  "$V" run --resume "$T/$mode/term" --quiet
  check "$mode: resume after SIGTERM equals the straight run" "cmp -s '$T/$mode/straight/final.state' '$T/$mode/term/final.state'"
  check "$mode: and its time series" "cmp -s '$T/$mode/straight/timeseries.csv' '$T/$mode/term/timeseries.csv'"
done

# a corrupt newest checkpoint: refused with a message, the previous one is used
D="$T/rate/corrupt"
COMMON=(--set tissue.N=400 --set prepare.time_hot=2 --set prepare.max_iter=200000 --set run.strain=0
        --set run.steps=24000 --set run.output_every=200 --set shear.mode=rate --set shear.rate=0.01
        --set shear.stress=0.004 --set dynamics.T=1e-3 --quiet)
"$V" run "${COMMON[@]}" --from "$T/rate/prep/prepared.state" --set run.checkpoint_every=1000 --out "$D" &
pid=$!
kill_when $pid 6000 "$D/checkpoint.state" "$D/checkpoint.prev.state"
if [ -e "$D/checkpoint.state" ] && [ -e "$D/checkpoint.prev.state" ]; then
  sz=$(stat -c %s "$D/checkpoint.state")
  printf '\xff' | dd of="$D/checkpoint.state" bs=1 seek=$((sz / 2)) conv=notrunc status=none
  cp "$D/checkpoint.prev.state" "$T/prev.copy"
  out=$("$V" run --resume "$D" 2>&1); rc=$?
  check "corrupt checkpoint: message" "echo \"\$out\" | grep -q 'refusing checkpoint.*checksum'"
  check "corrupt checkpoint: falls back and completes" "[ $rc -eq 0 ]"
  check "corrupt checkpoint: result equals the straight run" "cmp -s '$T/rate/straight/final.state' '$D/final.state'"
else
  echo "FAIL corrupt checkpoint: no two checkpoints written"; fail=1
fi

# truncated and alone: refused, exit 2, file left as it was
E="$T/rate/trunc"
"$V" run "${COMMON[@]}" --from "$T/rate/prep/prepared.state" --set run.checkpoint_every=1000 --out "$E" &
pid=$!
kill_when $pid 3000 "$E/checkpoint.state"
rm -f "$E/checkpoint.prev.state"
truncate -s 1000 "$E/checkpoint.state"
cp "$E/checkpoint.state" "$T/trunc.copy"
out=$("$V" run --resume "$E" 2>&1); rc=$?
check "truncated checkpoint: exit 2" "[ $rc -eq 2 ]"
check "truncated checkpoint: message" "echo \"\$out\" | grep -q 'truncated at byte 1000'"
check "truncated checkpoint: left untouched" "cmp -s '$E/checkpoint.state' '$T/trunc.copy'"

rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_resume: all passed" || echo "cli_resume: FAILED"
exit $fail
