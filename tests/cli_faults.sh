#!/usr/bin/env bash
# Fault injection: disk full and unwritable output directories.
#
# Disk full (a small tmpfs, mounted by this test; CI runs as root):
#  - fill levels: the tmpfs is filled with a filler file leaving F bytes free,
#    for F from 4 KiB up past the run's footprint, so that ENOSPC hits every
#    writer in turn (streamed time series, checkpoint, final.state, histograms,
#    run.json);
#  - filled mid-run: a run writes checkpoints, then dd fills the disk;
#  - a sweep on a nearly full disk.
#  Each failure must exit non-zero naming the file and "No space left on
#  device", leave no *.tmp.* file, leave every file under a final name absent
#  or complete (final.state and timeseries.csv equal to the reference, run.json
#  parses, a remaining checkpoint loads), and after freeing space
#  'vmrheo run --resume' (or, with no checkpoint yet, the same command) must
#  complete with results equal to the uninterrupted run, byte for byte.
# Unwritable output directory (chmod does not stop root): a read-only bind
# mount, a file where the directory should be, and chattr +i when the file
# system supports it: non-zero exit, the directory named, nothing written.
set -u
V=$1; B=$2; S=$3
T=$(mktemp -d "$B/testtmp_faults.XXXXXX")
fail=0
MNT="$T/mnt" RO="$T/ro" RW="$T/rw"
BGPID=
cleanup() {
  if [ -n "$BGPID" ]; then kill -9 "$BGPID" 2>/dev/null; wait "$BGPID" 2>/dev/null; fi
  mountpoint -q "$RO" 2>/dev/null && umount "$RO"
  mountpoint -q "$MNT" 2>/dev/null && umount "$MNT"
  [ -d "$T/immutable" ] && chattr -i "$T/immutable" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 143' TERM INT
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
json_ok() { python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$1" 2>/dev/null; }
has_ckpt() { [ -e "$1/checkpoint.state" ] || [ -e "$1/checkpoint.prev.state" ]; }
no_tmp() { ! find "$1" -name '*.tmp.*' 2>/dev/null | grep -q .; }
tree_sum() { (cd "$1" && find . -type f -exec md5sum {} + 2>/dev/null | sort; find . | sort); }

COMMON=(--set tissue.N=64 --set prepare.time_hot=2 --set prepare.max_iter=20000 --set run.strain=0
        --set run.steps=6000 --set run.output_every=10 --set run.checkpoint_every=500
        --set run.checkpoint_wall=0 --set shear.rate=0.01 --set dynamics.T=1e-3 --quiet)
"$V" prepare "${COMMON[@]}" --out "$T/prep" || { echo "FAIL prepare"; exit 1; }
P="$T/prep/prepared.state"
"$V" run "${COMMON[@]}" --from "$P" --out "$T/ref" || { echo "FAIL reference run"; exit 1; }
OUTS=(final.state timeseries.csv stress_hist.csv orientation.csv)

# ------------------------------------------------ a file where the directory should be
echo x > "$T/afile"
out=$("$V" run "${COMMON[@]}" --from "$P" --out "$T/afile" 2>&1); rc=$?
check "file as --out: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'output directory $T/afile'"
out=$("$V" run "${COMMON[@]}" --from "$P" --out "$T/afile/sub" 2>&1); rc=$?
check "--out under a file: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q '$T/afile/sub.*Not a directory'"
check "file as --out: the file is untouched" "[ \"\$(cat '$T/afile')\" = x ] && [ \$(ls '$T' | grep -c afile) -eq 1 ]"

# ------------------------------------------------ chattr +i (when the file system supports it)
mkdir "$T/immutable"
if chattr +i "$T/immutable" 2>/dev/null; then
  out=$("$V" run "${COMMON[@]}" --from "$P" --out "$T/immutable" 2>&1); rc=$?
  check "immutable --out: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'output directory $T/immutable is not writable'"
  check "immutable --out: nothing written" "[ -z \"\$(ls -A '$T/immutable')\" ]"
  chattr -i "$T/immutable"
else
  echo "note: chattr +i failed on $(df -T "$T" | awk 'NR==2{print $2}') (unsupported or not permitted); immutable-directory check not run"
fi

# ------------------------------------------------ unphysical parameters
# refused before any work: exit 2, the key named, no output directory made
# (cli_run.sh covers KA < 0, an A0 list with a negative entry, a NaN dt and a
# T1 threshold larger than typical edges; these are the other cases)
for kv in tissue.KP=-1 tissue.KA=-0.5 tissue.A0=0 tissue.A0=-1 dynamics.dt=0 dynamics.dt=-0.01 \
          dynamics.T=-1e-3 prepare.T_hot=-1 dynamics.xi=0 tissue.N=3 tissue.N=0 t1.threshold=0.3 \
          t1.threshold=-0.01 tissue.p0=-1; do
  k=${kv%%=*}
  for cmd in run prepare; do
    err=$("$V" $cmd --set "$kv" --out "$T/unphys" 2>&1); rc=$?
    check "$cmd --set $kv: exit 2, $k named, nothing made" "[ $rc -eq 2 ] && echo \"\$err\" | grep -q -- '$k' && [ ! -e '$T/unphys' ]"
  done
done
# the same through a configuration file and over a saved state (--from)
printf '[tissue]\nN = 36\n[dynamics]\ndt = -0.5\n' > "$T/neg_dt.ini"
err=$("$V" run "$T/neg_dt.ini" --out "$T/unphys" 2>&1); rc=$?
check "config file with dt < 0: exit 2, dynamics.dt named" "[ $rc -eq 2 ] && echo \"\$err\" | grep -q 'dynamics.dt' && [ ! -e '$T/unphys' ]"
err=$("$V" run "${COMMON[@]}" --from "$P" --set dynamics.T=-1 --out "$T/unphys" 2>&1); rc=$?
check "--from with T < 0: exit 2, dynamics.T named" "[ $rc -eq 2 ] && echo \"\$err\" | grep -q 'dynamics.T' && [ ! -e '$T/unphys' ]"

# ------------------------------------------------ numerical blow-up
# An absurd dt is refused before the run (exit 2, the keys named; the bound is
# docs/physics.md "Stability of the time step"); a dt just above the explicit
# Euler stability limit blows the dynamics up after tens to thousands of
# steps, and the guard of vmr_sim_step stops it at once, also once
# checkpoints exist. The run must stop with a message giving the step, what
# broke and the likely cause, exit 1, leave nothing under a final name, and
# keep the last good checkpoint: it loads (checksum and invariant checks of
# the reader), and resuming it repeats the same failure at the same step, so
# it is the run's own state, not a damaged one. tests/cli_blowup.sh covers
# the other triggers.
NUM=(--set run.check_every=10 --set run.checkpoint_every=50 --set run.steps=3000)
err=$("$V" run "${COMMON[@]}" "${NUM[@]}" --set dynamics.dt=1 --from "$P" --out "$T/num1" 2>&1); rc=$?
check "absurd dt: refused, exit 2, the keys named, nothing written" \
  "[ $rc -eq 2 ] && echo \"\$err\" | grep -q 'dynamics.dt = 1 is unstable for tissue.KA = 1, tissue.KP = 1, dynamics.xi = 1' && [ ! -e '$T/num1' ]"
# the stability limit depends on the prepared tissue: take the first dt of the
# scan that blows up after a checkpoint was written
D=
for dt in 0.0945 0.094 0.095 0.0955 0.0935 0.093; do
  rm -rf "$T/num2"
  err=$("$V" run "${COMMON[@]}" "${NUM[@]}" --set dynamics.dt=$dt --from "$P" --out "$T/num2" 2>&1); rc=$?
  if [ $rc -eq 1 ] && [ -e "$T/num2/checkpoint.state" ] && echo "$err" | grep -q 'numerical blow-up'; then D=$dt; break; fi
done
check "dt near the stability limit: a dt that blows up after a checkpoint (dt = ${D:-none})" "[ -n '$D' ]"
if [ -n "$D" ]; then
  nstep=$(echo "$err" | sed -n 's/.*numerical blow-up at step \([0-9]*\) .*/\1/p')
  echo "note: dt = $D: numerical blow-up at step $nstep: $(echo "$err" | sed 's/.*): \([^.]*\)\..*/\1/')"
  check "dt = $D: message gives step, what broke and the cause, names the kept checkpoint" \
    "echo \"\$err\" | grep -q 'numerical blow-up at step [0-9]* (time [0-9.e+-]*): the force on vertex [0-9]* is .*Likely cause: dynamics.dt = $D is too large.*the last good checkpoint is kept'"
  check "dt = $D: nothing under a final name, no temporary file, run.json says failed with the reason" \
    "[ ! -e '$T/num2/final.state' ] && [ ! -e '$T/num2/timeseries.csv' ] && no_tmp '$T/num2' && grep -q '\"status\":[[:space:]]*\"failed\"' '$T/num2/run.json' && grep -q '\"reason\":[[:space:]]*\"numerical blow-up at step $nstep ' '$T/num2/run.json'"
  for c in checkpoint.state checkpoint.prev.state; do
    check "dt = $D: $c loads" "'$V' export '$T/num2/$c' --cells '$T/num_cells.csv' >/dev/null 2>&1"
  done
  cp -r "$T/num2" "$T/num3"
  err3=$("$V" run --resume "$T/num3" --quiet 2>&1); rc=$?
  check "dt = $D: resuming the kept checkpoint fails the same way at step $nstep" \
    "[ $rc -eq 1 ] && echo \"\$err3\" | grep -q 'numerical blow-up at step $nstep '"
fi

# ------------------------------------------------ mounts
mkdir -p "$MNT" "$RO" "$RW"
if ! merr=$(mount -t tmpfs -o size=4m tmpfs "$MNT" 2>&1); then
  echo "SKIP disk-full and read-only checks: cannot mount a tmpfs ($merr); they need root and mount(2)"
  [ $fail -eq 0 ] && echo "cli_faults: passed (mount checks SKIPPED)" || echo "cli_faults: FAILED"
  exit $fail
fi

# fill the tmpfs completely, then free $1 bytes
fill_leaving() {
  rm -f "$MNT/filler"
  dd if=/dev/zero of="$MNT/filler" bs=64k status=none 2>/dev/null
  local sz; sz=$(stat -c %s "$MNT/filler")
  truncate -s $((sz > $1 ? sz - $1 : 0)) "$MNT/filler"
}

# Checks after a failure in dir, then free the space and continue; the
# reference outputs are in $REFD, the run's own options in RUNARGS.
# Sets HOW to resumed / resumed_prev (from checkpoint.prev.state) / restarted.
after_failure() { # label rc errtext dir
  local lab=$1 rc=$2 err=$3 d=$4
  check "$lab: exit 1" "[ $rc -eq 1 ]"
  check "$lab: first error names the file and ENOSPC" "echo \"\$err\" | head -1 | grep -q '$d/[a-z_.]*: No space left on device'"
  check "$lab: no temporary file left" "no_tmp '$d'"
  for f in "${OUTS[@]}"; do
    [ -e "$d/$f" ] && check "$lab: $f under its final name is complete" "cmp -s '$REFD/$f' '$d/$f'"
  done
  [ -e "$d/run.json" ] && check "$lab: run.json parses and says failed" \
    "json_ok '$d/run.json' && grep -q '\"status\":[[:space:]]*\"failed\"' '$d/run.json'"
  for c in checkpoint.state checkpoint.prev.state; do
    [ -e "$d/$c" ] && check "$lab: $c loads" "'$V' export '$d/$c' --cells '$T/cells.csv' >/dev/null 2>&1"
  done
  # a failure once the dynamics are done must leave a checkpoint to resume
  case "$lab" in *final.state*|*stress_hist*|*orientation*|*run.json*|*"(timeseries.csv)"*)
    check "$lab: failure after the dynamics: a checkpoint is kept" "has_ckpt '$d'";;
  esac
  rm -f "$MNT/filler"
  if has_ckpt "$d"; then
    # a failed checkpoint write leaves only the one before (checkpoint.prev.state)
    if [ -e "$d/checkpoint.state" ]; then HOW=resumed; else HOW=resumed_from_prev; fi
    out=$("$V" run --resume "$d" 2>&1); rc=$?
    check "$lab: resume after freeing space exits 0" "[ $rc -eq 0 ] || { echo \"\$out\"; false; }"
  else
    out=$("$V" run --resume "$d" --quiet 2>&1); rc=$?
    check "$lab: no checkpoint yet: --resume exits 2" "[ $rc -eq 2 ] && echo \"\$out\" | grep -q 'no checkpoint\|no valid checkpoint'"
    # the failed run's partial outputs are there: start over with --force
    "$V" run "${RUNARGS[@]}" --from "$P" --out "$d" --force 2>/dev/null; rc=$?
    HOW=restarted
    check "$lab: rerun after freeing space exits 0" "[ $rc -eq 0 ]"
  fi
  for f in "${OUTS[@]}"; do check "$lab: $f equals the uninterrupted run" "cmp -s '$REFD/$f' '$d/$f'"; done
  check "$lab: run.json completed, checkpoints removed" \
    "grep -q '\"status\":[[:space:]]*\"completed\"' '$d/run.json' && ! has_ckpt '$d' && no_tmp '$d'"
}

# ------------------------------------------------ disk full: fill levels
declare -A WHO HOWN
faults=0 fits=0
REFD="$T/ref" RUNARGS=("${COMMON[@]}")
for F in $(seq 4096 4096 163840); do
  rm -rf "$MNT/d"
  fill_leaving $F
  err=$("$V" run "${COMMON[@]}" --from "$P" --out "$MNT/d" 2>&1); rc=$?
  if [ $rc -eq 0 ]; then
    fits=$((fits + 1))
    for f in "${OUTS[@]}"; do check "free $F: the run fits, $f equals the reference" "cmp -s '$T/ref/$f' '$MNT/d/$f'"; done
    continue
  fi
  faults=$((faults + 1))
  w=$(echo "$err" | head -1 | grep -o "$MNT/d/[a-z_.]*" | head -1); w=${w##*/}; w=${w:-unnamed}
  WHO[$w]=$(( ${WHO[$w]:-0} + 1 ))
  after_failure "free $((F / 1024)) KiB (${w:-?})" $rc "$err" "$MNT/d"
  HOWN[$HOW]=$(( ${HOWN[$HOW]:-0} + 1 ))
done
rm -rf "$MNT/d"
rm -f "$MNT/filler"

# ------------------------------------------------ disk full: filled by dd while the run goes on
LONG=(--set run.steps=60000)
"$V" run "${COMMON[@]}" "${LONG[@]}" --from "$P" --out "$MNT/longref"; rc=$?
check "long reference run on the tmpfs" "[ $rc -eq 0 ]"
mkdir -p "$T/longref"; cp "$MNT"/longref/{final.state,timeseries.csv,stress_hist.csv,orientation.csv} "$T/longref/"
rm -rf "$MNT/longref"
D="$MNT/dd"
"$V" run "${COMMON[@]}" "${LONG[@]}" --from "$P" --out "$D" 2>"$T/dd.err" &
BGPID=$!
for k in $(seq 1 1000); do [ -e "$D/checkpoint.prev.state" ] && break; sleep 0.01; done
check "dd: the run wrote two checkpoints before the disk filled" "[ -e '$D/checkpoint.prev.state' ]"
dd if=/dev/zero of="$MNT/filler" bs=64k status=none 2>/dev/null
wait $BGPID; rc=$?; BGPID=
err=$(cat "$T/dd.err")
w=$(echo "$err" | head -1 | grep -o "$D/[a-z_.]*" | head -1); w=${w##*/}; w=${w:-unnamed}
WHO[$w]=$(( ${WHO[$w]:-0} + 1 ))
faults=$((faults + 1))
REFD="$T/longref" RUNARGS=("${COMMON[@]}" "${LONG[@]}")
after_failure "dd mid-run (${w:-?})" $rc "$err" "$D"
HOWN[$HOW]=$(( ${HOWN[$HOW]:-0} + 1 ))
rm -rf "$D"

# ------------------------------------------------ disk full: a sweep
sed 's/^output_every = 100$/output_every = 10/' "$S/tests/data/small_sweep.ini" > "$T/sw.ini"  # more rows: more writes to fail
"$V" sweep "$T/sw.ini" --out "$T/swref" --workers 2 --quiet || { echo "FAIL reference sweep"; fail=1; }
for F in 65536 131072; do
  rm -rf "$MNT/sw"
  fill_leaving $F
  err=$("$V" sweep "$T/sw.ini" --out "$MNT/sw" --workers 2 --quiet 2>&1); rc=$?
  lab="sweep, free $((F / 1024)) KiB"
  check "$lab: exit non-zero" "[ $rc -ne 0 ]"
  check "$lab: message names a file and ENOSPC" "echo \"\$err\" | grep -q '$MNT/sw/[a-z_./0-9]*.*No space left on device'"
  [ $rc -ne 0 ] && faults=$((faults + 1))
  [ -e "$MNT/sw/sweep.csv" ] && check "$lab: sweep.csv under its final name parses" \
    "python3 -c \"import csv; r=list(csv.reader(open('$MNT/sw/sweep.csv'))); assert r[0][0]=='point' and all(len(x)==len(r[0]) for x in r)\""
  [ -e "$MNT/sw/manifest.json" ] && check "$lab: manifest.json parses" "json_ok '$MNT/sw/manifest.json'"
  for q in "$MNT"/sw/points/pt*; do
    [ -e "$q/final.state" ] && check "$lab: $(basename "$q")/final.state complete" "cmp -s '$T/swref/points/$(basename "$q")/final.state' '$q/final.state'"
    [ -e "$q/result.json" ] && check "$lab: $(basename "$q")/result.json parses" "json_ok '$q/result.json'"
  done
  rm -f "$MNT/filler"
  "$V" sweep "$T/sw.ini" --out "$MNT/sw" --workers 2 --quiet; rc=$?
  check "$lab: rerun after freeing space exits 0" "[ $rc -eq 0 ]"
  check "$lab: sweep.csv equals the uninterrupted sweep" "cmp -s '$T/swref/sweep.csv' '$MNT/sw/sweep.csv'"
  check "$lab: no checkpoint or temporary file left in the points" "! find '$MNT/sw/points' -name 'checkpoint*' -o -name '*.tmp.*' | grep -q ."
done
rm -rf "$MNT/sw"

# ------------------------------------------------ read-only output directory
# a run stopped by SIGTERM (checkpoint written) and a finished run, then the
# directory is bind-mounted read-only
"$V" run "${COMMON[@]}" --set run.steps=20000 --from "$P" --out "$RW/stopped" 2>/dev/null &
BGPID=$!
for k in $(seq 1 1000); do [ -e "$RW/stopped/checkpoint.prev.state" ] && break; sleep 0.01; done
kill -TERM $BGPID; wait $BGPID; rc=$?; BGPID=
check "read-only: setup run stopped by SIGTERM (130)" "[ $rc -eq 130 ]"
cp -r "$T/ref" "$RW/done"
if mount --bind "$RW" "$RO" && mount -o remount,bind,ro "$RO"; then
  before=$(tree_sum "$RW")
  out=$("$V" run "${COMMON[@]}" --from "$P" --out "$RO" 2>&1); rc=$?
  check "read-only --out: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'output directory $RO is not writable: Read-only file system'"
  out=$("$V" run "${COMMON[@]}" --from "$P" --out "$RO/new/sub" 2>&1); rc=$?
  check "read-only, new --out: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'cannot create output directory $RO/new/sub: Read-only file system'"
  out=$("$V" run "${COMMON[@]}" --out "$RO/done" 2>&1); rc=$?
  check "read-only, prepare-and-run over a finished run: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'output directory $RO/done is not writable'"
  out=$("$V" run --resume "$RO/stopped" 2>&1); rc=$?
  check "read-only --resume: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q 'output directory $RO/stopped is not writable'"
  out=$("$V" prepare "${COMMON[@]}" --out "$RO/prep" 2>&1); rc=$?
  check "read-only prepare: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q '$RO/prep'"
  out=$("$V" sweep "$T/sw.ini" --out "$RO/sweep" --quiet 2>&1); rc=$?
  check "read-only sweep: exit 1, directory named" "[ $rc -eq 1 ] && echo \"\$out\" | grep -q '$RO/sweep'"
  check "read-only: nothing written" "[ \"\$(tree_sum '$RW')\" = \"\$before\" ]"
  umount "$RO"
  "$V" run --resume "$RW/stopped" --quiet; rc=$?
  check "writable again: the stopped run resumes (exit $rc)" "[ $rc -eq 0 ]"
  "$V" run "${COMMON[@]}" --set run.steps=20000 --from "$P" --out "$T/long20k" --set run.checkpoint_every=0
  check "writable again: its final.state equals the uninterrupted run" "cmp -s '$T/long20k/final.state' '$RW/stopped/final.state'"
  check "writable again: its time series equals the uninterrupted run" "cmp -s '$T/long20k/timeseries.csv' '$RW/stopped/timeseries.csv'"
else
  echo "FAIL read-only bind mount not possible although tmpfs mounts work"; fail=1
fi

umount "$MNT"
echo "disk full: $faults faults injected (failing writer: $(for k in "${!WHO[@]}"; do printf '%s %s, ' "$k" "${WHO[$k]}"; done | sed 's/, $//')); $fits fill levels fitted"
echo "           continued: $(for k in "${!HOWN[@]}"; do printf '%s %s, ' "$k" "${HOWN[$k]}"; done | sed 's/, $//')"
[ $fail -eq 0 ] && echo "cli_faults: all passed" || echo "cli_faults: FAILED"
exit $fail
