#!/usr/bin/env bash
# Resume is exact or refuses (docs/reliability.md, "Exact resume"):
# - SIGKILL with non-empty histograms (observe.from_strain = 0), resumed from
#   checkpoints at four different steps: every output file equals the
#   uninterrupted run's byte for byte (run.json: its "final" block);
# - a time series shorter than the checkpoint counted, or changed within the
#   counted bytes: exit 2 naming the file, which is left as it is;
# - SIGTERM during the preparation (hot run, FIRE): exit 130 with a message;
# - run --from continues the noise clock: run n + run --from n = run 2n, bit
#   for bit (a restarted clock would replay the first segment's noise);
# - refused T1s are counted: run.json final.t1_refused, time-series column.
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_resume_exact.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

# SIGKILL pid once FILE exists, looked at while the run is stopped (SIGSTOP)
kill_when() { # pid, timeout in 0.01 s ticks, file
  local pid=$1 n=$2 f=$3 i
  for i in $(seq 1 "$n"); do
    if [ -e "$f" ]; then
      kill -STOP "$pid" 2>/dev/null
      [ -e "$f" ] && break
      kill -CONT "$pid" 2>/dev/null
    fi
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
}
final_of() { python3 -c "import json,sys; print(json.dumps(json.load(open(sys.argv[1]))['final'], sort_keys=True))" "$1" 2>/dev/null; }

COMMON=(--set tissue.N=64 --set prepare.time_hot=2 --set prepare.max_iter=20000 --set run.strain=0
        --set run.steps=3000 --set run.output_every=50 --set run.checkpoint_wall=0 --set shear.rate=0.01
        --set dynamics.T=1e-3 --set observe.from_strain=0 --quiet)
"$V" prepare "${COMMON[@]}" --out "$T/prep" || { echo "FAIL prepare"; exit 1; }
P="$T/prep/prepared.state"
"$V" run "${COMMON[@]}" --from "$P" --out "$T/ref" || { echo "FAIL reference run"; exit 1; }
OUTS=$(cd "$T/ref" && ls | grep -v '^run.json$')
# the runs below use the default thermal noise, version 2 (docs/physics.md "Thermal noise")
check "reference: run.json records dynamics.noise = 2" "grep -q '\"noise\":[[:space:]]*2' '$T/ref/run.json'"
check "reference: histograms are not empty" "awk -F, 'NR > 1 && \$NF + 0 > 0 { n++ } END { exit !(n > 0) }' '$T/ref/orientation.csv'"

# ---- SIGKILL with non-empty histograms, resumed from checkpoints at 4 steps
resumed=0
for ck in 250 500 750 1000; do
  D="$T/k$ck"
  "$V" run "${COMMON[@]}" --from "$P" --set run.checkpoint_every=$ck --out "$D" &
  kill_when $! 3000 "$D/checkpoint.state"
  [ -e "$D/checkpoint.state" ] || { echo "note: checkpoint_every=$ck: the run ended before the kill"; continue; }
  "$V" run --resume "$D" --quiet; rc=$?
  resumed=$((resumed + 1))
  check "checkpoint every $ck, SIGKILL, resume: exit 0" "[ $rc -eq 0 ]"
  for f in $OUTS; do
    check "checkpoint every $ck: $f equals the uninterrupted run's" "cmp -s '$T/ref/$f' '$D/$f'"
  done
  check "checkpoint every $ck: run.json final block equals" "[ \"\$(final_of '$T/ref/run.json')\" = \"\$(final_of '$D/run.json')\" ]"
done
check "at least 3 of 4 kills resumed" "[ $resumed -ge 3 ]"

# ---- a damaged time series: refused, exit 2 naming the file, nothing touched.
# The interrupted run for these checks is a long one killed at its first
# checkpoint, far from its end: the 3000-step runs above last about 50 ms, so
# under load their kill often lands after final.state, while the histogram
# plots are drawn and the checkpoints are still kept (no partial series left).
"$V" run "${COMMON[@]}" --from "$P" --set run.steps=200000 --set run.checkpoint_every=500 --out "$T/kept" &
kill_when $! 3000 "$T/kept/checkpoint.state"
[ -e "$T/kept/timeseries.csv.partial" ] && [ ! -e "$T/kept/final.state" ] || rm -rf "$T/kept"
if [ -d "$T/kept" ]; then
  for kind in short changed complete; do
    E="$T/$kind"; cp -r "$T/kept" "$E"
    F="$E/timeseries.csv.partial"
    case $kind in
      short) truncate -s 300 "$F" ;;
      changed) sed -i '3s/^50,/51,/' "$F" ;;
      complete) mv "$F" "$E/timeseries.csv"; F="$E/timeseries.csv"; truncate -s 300 "$F" ;;
    esac
    cp "$F" "$T/series.copy"; cp "$E/checkpoint.state" "$T/ck.copy"
    "$V" run --resume "$E" --quiet 2>"$T/$kind.err"; rc=$?
    check "$kind series: exit 2" "[ $rc -eq 2 ]"
    check "$kind series: the message names the file" "grep -q 'refusing to resume.*$F' '$T/$kind.err'"
    check "$kind series: the series is left as it was" "cmp -s '$F' '$T/series.copy'"
    check "$kind series: the checkpoint is left as it was" "cmp -s '$E/checkpoint.state' '$T/ck.copy'"
    check "$kind series: no final.state" "[ ! -e '$E/final.state' ]"
  done
  check "short series: says rows were lost" "grep -q 'rows were lost' '$T/short.err'"
  check "changed series: names the checksum" "grep -q 'CRC32' '$T/changed.err'"
else
  echo "FAIL no killed run kept for the damaged-series checks"; fail=1
fi

# ---- SIGTERM during the preparation: exit 130 with a message, nothing saved
"$V" prepare --set tissue.N=64 --set prepare.time_hot=1e5 --quiet --out "$T/term_hot" 2>"$T/term_hot.err" &
pid=$!; sleep 0.5; kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM in the hot run of prepare: exit 130" "[ $rc -eq 130 ]"
check "  with a message" "grep -q 'interrupted by signal 15 during the preparation (hot run' '$T/term_hot.err'"
check "  and no prepared.state" "[ ! -e '$T/term_hot/prepared.state' ]"
"$V" run --set tissue.N=400 --set prepare.time_hot=0 --set prepare.force_tol=1e-14 --set prepare.max_iter=1e12 \
  --quiet --out "$T/term_fire" 2>"$T/term_fire.err" &
pid=$!; sleep 0.5; kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM in FIRE of run: exit 130" "[ $rc -eq 130 ]"
check "  with a message" "grep -q 'interrupted by signal 15 during the preparation (FIRE' '$T/term_fire.err'"
check "  and no state" "[ ! -e '$T/term_fire/prepared.state' ] && [ ! -e '$T/term_fire/final.state' ]"

# ---- --from continues the noise clock: 1000 + 1000 steps = 2000 steps
SEG=("${COMMON[@]}" --set run.checkpoint_every=0)
"$V" run "${SEG[@]}" --set run.steps=1000 --from "$P" --out "$T/seg1"
"$V" run "${SEG[@]}" --set run.steps=1000 --from "$T/seg1/final.state" --out "$T/seg2"
"$V" run "${SEG[@]}" --set run.steps=2000 --from "$P" --out "$T/both"
check "--from final.state: run n + run n = run 2n, bit for bit" "cmp -s '$T/both/final.state' '$T/seg2/final.state'"
# segment 2's rows are the straight run's rows from step 1000 on; step, time
# and strain count from the segment's start
check "--from: segment 2's stresses and energies are the straight run's second half" \
  "cmp -s <(cut -d, -f5-9 '$T/seg2/timeseries.csv' | tail -n +2) <(awk -F, 'NR > 1 && \$1 >= 1000' '$T/both/timeseries.csv' | cut -d, -f5-9)"
check "--from: segment 2's series starts at step 0" "sed -n 2p '$T/seg2/timeseries.csv' | grep -q '^0,0,0,'"

# ---- refused T1s: counted in run.json and in the time series' last column
R="$T/t1r"
"$V" run --set tissue.N=16 --set tissue.p0=4.2 --set tissue.A0=0.5,1.5 --set prepare.time_hot=1 --set run.strain=0 \
  --set run.steps=20000 --set run.output_every=1000 --set dynamics.T=5e-2 --set t1.threshold=0.1 \
  --set shear.rate=0.05 --quiet --out "$R" 2>/dev/null
n=$(python3 -c "import json,sys; v=json.load(open(sys.argv[1]))['final']['t1_refused']; assert isinstance(v, int) and v >= 0; print(v)" "$R/run.json" 2>/dev/null)
check "run.json: final.t1_refused is a count" "[ -n '$n' ]"
check "time series: last column t1_refused" "head -1 '$R/timeseries.csv' | grep -q ',t1_refused\$'"
check "time series: its last row equals run.json" "[ \"\$(tail -1 '$R/timeseries.csv' | awk -F, '{print \$NF}')\" = '$n' ]"
echo "note: refused T1s in the soft-tissue run: $n"

# ---- a resumed run says where it came from: run.json of a --from run with a
# changed tissue, killed after a checkpoint and resumed, names the state and
# the changed keys as the uninterrupted run does
OG="$T/origin"
"$V" run "${COMMON[@]}" --set tissue.p0=3.95 --set run.steps=400000 --set run.checkpoint_every=200 \
  --from "$P" --out "$OG" --quiet 2>/dev/null &
kill_when $! 3000 "$OG/checkpoint.state"
"$V" run --resume "$OG" --set run.steps=1000 --quiet 2>/dev/null; rc=$?
check "resumed --from run: exit 0" "[ $rc -eq 0 ]"
check "resumed --from run: run.json names the state and the changed tissue key" \
  "python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j[\"resumed\"] and j[\"from\"] == sys.argv[2] and set(j[\"from_changes\"]) == {\"tissue.p0\"}, j' '$OG/run.json' '$P'"
PR="$T/origin_prep"
"$V" run "${COMMON[@]}" --set run.steps=400000 --set run.checkpoint_every=200 --out "$PR" --quiet 2>/dev/null &
kill_when $! 3000 "$PR/checkpoint.state"
"$V" run --resume "$PR" --set run.steps=1000 --quiet 2>/dev/null; rc=$?
check "resumed run with its own preparation: run.json keeps the preparation's record" \
  "[ $rc -eq 0 ] && python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j[\"from\"] is None and j[\"prepare\"][\"converged\"] is True, j' '$PR/run.json'"

[ $fail -eq 0 ] && echo "cli_resume_exact: all passed" || echo "cli_resume_exact: FAILED"
exit $fail
