#!/usr/bin/env bash
# One writer per output directory and no stale files (docs/reliability.md,
# "One writer per directory"):
#  - a second `vmrheo run` (or `sweep`) into a directory another one is
#    writing exits 2 naming the holder's pid, and the first completes with
#    the outputs of a run that had the directory alone (byte for byte);
#  - a new run into a finished run's directory exits 2 and changes nothing;
#    an interrupted run's checkpoint is kept, the message points to --resume,
#    and --resume continues it;
#  - --force removes vmrheo's old outputs (frames, trajectory, plots,
#    prepared.state) but not the user's files, then runs;
#  - flowcurve and sweep refuse a directory holding another command's outputs
#    and a sweep with another configuration;
#  - under `taskset -c 0` the sweep's pool has one worker.
# The first writer is stopped (SIGSTOP) while the second tries, so that the
# test does not depend on timing.
# Usage: cli_outdir.sh VMRHEO BUILD_DIR
set -u
V=$1; B=$2; NAME=cli_outdir
. "$(dirname "$0")/clilib.sh"
fail=0
# clilib's expect_status stops at the first mismatch; here every check runs
expect_status() {
    local want=$1; shift
    "$@" >"$D/out" 2>"$D/err"
    local got=$?
    if [ "$got" -eq "$want" ]; then echo "ok   exit $want: ${*#$V }"; else echo "FAIL exit $got (want $want): $*"; cat "$D/err"; fail=1; fi
}
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
sums() { (cd "$1" && find . -type f ! -name .lock -printf '%p %s %T@\n' | sort && find . -type f ! -name .lock -exec sha256sum {} + | sort -k2); }
# wait until DIR/.lock names PID (this branch) or the run has visibly started
# writing (a binary without the lock); 0 when the lock names the pid
wait_writer() { # dir pid
  local i
  for i in $(seq 1 2000); do
    grep -q "pid $2 " "$1/.lock" 2>/dev/null && return 0
    [ -e "$1/timeseries.csv.partial" ] || [ -e "$1/manifest.json" ] && return 1
    kill -0 "$2" 2>/dev/null || return 1
    sleep 0.01
  done
  return 1
}

cat > "$D/r.ini" <<INI
[tissue]
N = 36
[prepare]
time_hot = 1
max_iter = 3000
[run]
strain = 0.3
INI

# reference: the run alone in its directory (strain 2, about 1 s: long enough
# that the first of two runs into one directory is still running, under
# load, when the second starts)
LONG="--set run.strain=2"
"$V" run "$D/r.ini" --out "$D/ref" --quiet $LONG 2>/dev/null
check "reference run" "[ -s '$D/ref/final.state' ]"

# --- two runs into one directory
setsid "$V" run "$D/r.ini" --out "$D/two" --quiet $LONG 2>"$D/a.err" &
a=$!
wait_writer "$D/two" $a; locked=$?
kill -STOP -- -$a 2>/dev/null
"$V" run "$D/r.ini" --out "$D/two" --quiet $LONG >"$D/b.out" 2>"$D/b.err"; rb=$?
kill -CONT -- -$a 2>/dev/null
wait $a; ra=$?
check "first run took the lock" "[ $locked -eq 0 ]"
check "second run into a busy directory exits 2 (got $rb)" "[ $rb -eq 2 ]"
check "the message names the holder's pid $a" "grep -q 'in use by another vmrheo process (pid $a on' '$D/b.err' || { cat '$D/b.err'; false; }"
check "the first run completes (exit $ra)" "[ $ra -eq 0 ]"
check "its outputs are those of a run alone" "cmp -s '$D/ref/final.state' '$D/two/final.state' && cmp -s '$D/ref/timeseries.csv' '$D/two/timeseries.csv' && cmp -s '$D/ref/prepared.state' '$D/two/prepared.state'"
check "its run.json says completed" "grep -q '\"status\":[[:space:]]*\"completed\"' '$D/two/run.json'"

# --- a new run into a finished run's directory
sums "$D/two" > "$D/s1"
expect_status 2 "$V" run "$D/r.ini" --out "$D/two" --quiet
check "refusal says what is there and how to go on" "grep -q 'holds the outputs of an earlier vmrheo run' '$D/err' && grep -q -- '--force' '$D/err'"
sums "$D/two" > "$D/s2"
check "nothing changed in the finished run's directory" "cmp -s '$D/s1' '$D/s2'"
expect_status 2 "$V" prepare "$D/r.ini" --out "$D/two" --quiet
expect_status 2 "$V" relax "$D/r.ini" --out "$D/two" --quiet
expect_status 2 "$V" flowcurve "$D/r.ini" --out "$D/two" --quiet
expect_status 2 "$V" sweep "$D/r.ini" --out "$D/two" --quiet
sums "$D/two" > "$D/s3"
check "prepare, relax, flowcurve, sweep refuse it too and change nothing" "cmp -s '$D/s1' '$D/s3'"

# --- --force: old frames, trajectory, plots and prepared.state go, user files stay
"$V" run "$D/r.ini" --out "$D/f" --quiet --set observe.from_strain=0 --set observe.frame_every_strain=0.1 --set observe.trajectory_every=5000 \
  --set observe.trajectory_format=both 2>/dev/null
ls "$D"/f/frames/*.png >/dev/null 2>&1 && ls "$D"/f/trajectory/*.vtp >/dev/null 2>&1; hasold=$?
echo notes > "$D/f/my_notes.txt"; echo x > "$D/f/frames/mine.txt"
: > "$D/f/stress_hist.png"; : > "$D/f/run.json.tmp.999999"
expect_status 0 "$V" run "$D/r.ini" --out "$D/f" --from "$D/ref/prepared.state" --force --quiet
check "the first run had frames and a trajectory" "[ $hasold -eq 0 ]"
check "--force removed the old frames, trajectory, plots, temporaries and prepared.state" \
  "! ls '$D'/f/frames/*.png >/dev/null 2>&1 && [ ! -e '$D/f/trajectory' ] && [ ! -e '$D/f/prepared.state' ] && [ ! -e '$D/f/stress_hist.png' ] && [ ! -e '$D/f/run.json.tmp.999999' ]"
check "--force kept the user's files" "[ -s '$D/f/my_notes.txt' ] && [ -s '$D/f/frames/mine.txt' ]"
check "the forced run wrote its outputs" "[ -s '$D/f/final.state' ] && grep -q '\"from\"' '$D/f/run.json'"
check "--force says what it removed and kept" "grep -q 'removed [0-9]* earlier output files' '$D/err' && grep -q 'kept 2 files' '$D/err'"
expect_status 2 "$V" flowcurve "$D/r.ini" --from "$D/f/final.state" --out "$D/f" --force --quiet
check "--force does not delete the --from state of the command itself" "[ -s '$D/f/final.state' ] && grep -q 'among the outputs that --force deletes' '$D/err'"
# nor through a symbolic link to it elsewhere (the link's own name is not an output)
ln -s "$(cd "$D/f" && pwd)/final.state" "$D/link.state"
expect_status 2 "$V" flowcurve "$D/r.ini" --from "$D/link.state" --out "$D/f" --force --quiet
check "--force does not delete the --from state reached through a symbolic link" "[ -s '$D/f/final.state' ] && grep -q 'among the outputs that --force deletes' '$D/err'"

# --- an interrupted run: its checkpoint is kept, --resume continues it
# (400000 steps, about half a second: the shell, which polls every 10 ms, must
# see the checkpoint before the run ends, also on a loaded machine)
setsid "$V" run "$D/r.ini" --out "$D/int" --quiet --set run.strain=0 --set run.steps=400000 --set run.checkpoint_every=100 2>/dev/null &
a=$!
for i in $(seq 1 2000); do [ -e "$D/int/checkpoint.state" ] && break; kill -0 $a 2>/dev/null || break; sleep 0.01; done
kill -TERM $a; wait $a; rt=$?
check "interrupted run exits 130 (got $rt)" "[ $rt -eq 130 ]"
sums "$D/int" > "$D/i1"
expect_status 2 "$V" run "$D/r.ini" --out "$D/int" --quiet --set run.strain=0 --set run.steps=400000
check "the refusal of an interrupted run's directory points to --resume" "grep -q -- '--resume' '$D/err'"
sums "$D/int" > "$D/i2"
check "the interrupted run's checkpoint and outputs are untouched" "cmp -s '$D/i1' '$D/i2'"
expect_status 2 "$V" run --resume "$D/int" --force --quiet
expect_status 0 "$V" run --resume "$D/int" --quiet
check "--resume completed the run" "grep -q '\"resumed\":[[:space:]]*true' '$D/int/run.json' && [ ! -e '$D/int/checkpoint.state' ]"

# --- sweeps
cat > "$D/sw.ini" <<INI
[tissue]
N = 36
[prepare]
time_hot = 1
max_iter = 3000
[sweep]
seeds = 1
values = 0.01, 0.03
[flowcurve]
point_strain = 0.3
transient_strain = 0.1
INI
"$V" sweep "$D/sw.ini" --out "$D/swref" --workers 1 --quiet 2>/dev/null
setsid "$V" sweep "$D/sw.ini" --out "$D/sw2" --workers 1 --quiet 2>"$D/sa.err" &
a=$!
wait_writer "$D/sw2" $a; locked=$?
kill -STOP -- -$a 2>/dev/null
"$V" sweep "$D/sw.ini" --out "$D/sw2" --workers 1 --quiet >"$D/b.out" 2>"$D/b.err"; rb=$?
kill -CONT -- -$a 2>/dev/null
wait $a; ra=$?
check "first sweep took the lock" "[ $locked -eq 0 ]"
check "second sweep into a busy directory exits 2 (got $rb)" "[ $rb -eq 2 ] && grep -q 'in use by another vmrheo process (pid $a on' '$D/b.err'"
check "the first sweep completes (exit $ra) with the table of a sweep alone" "[ $ra -eq 0 ] && cmp -s '$D/swref/sweep.csv' '$D/sw2/sweep.csv'"
# running the same sweep again continues (nothing to do); another configuration is refused
sums "$D/sw2" > "$D/w1"
expect_status 0 "$V" sweep "$D/sw.ini" --out "$D/sw2" --workers 2 --quiet
expect_status 2 "$V" sweep "$D/sw.ini" --out "$D/sw2" --quiet --set sweep.values=0.01,0.1
check "a sweep with other values is refused" "grep -q 'holds a sweep with another configuration' '$D/err'"
expect_status 2 "$V" run "$D/r.ini" --out "$D/sw2" --quiet
expect_status 0 "$V" sweep "$D/sw.ini" --out "$D/sw2" --quiet --set sweep.values=0.01,0.1 --force --workers 1
check "--force starts the sweep over with the new values" "python3 -c \"import json; m=json.load(open('$D/sw2/manifest.json')); assert [p['value'] for p in m['points']]==[0.01,0.1] and m['summary']['done']==2\""

# --- the pool counts the CPUs this process may use
if command -v taskset >/dev/null; then
  taskset -c 0 "$V" sweep "$D/sw.ini" --out "$D/ts" 2>"$D/ts.err"; rc=$?
  check "taskset -c 0: sweep exits 0" "[ $rc -eq 0 ]"
  check "taskset -c 0: one local worker" "grep -q 'on 1 local worker' '$D/ts.err' || { cat '$D/ts.err'; false; }"
  check "taskset -c 0: manifest records one worker" "python3 -c \"import json; w=json.load(open('$D/ts/manifest.json'))['workers']; assert w['count']==1 and w['cpus_affinity']==1, w\""
else
  echo "FAIL taskset not installed"; fail=1
fi

[ $fail -eq 0 ] && echo "$NAME: all passed" || echo "$NAME: FAILED"
exit $fail
