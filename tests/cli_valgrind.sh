#!/usr/bin/env bash
# Valgrind memcheck of a short simulation through the real program: preparing
# a tiny tissue, a run that writes checkpoints and checks the invariants, a run
# resumed from a checkpoint (left by SIGTERM), a run loading a saved state with
# --from, export (VTK, HDF5, CSV), a snapshot (cairo) and the constitutive
# model's flow curve with its plots (PLplot). Any memcheck error or a definite
# or indirect leak fails the test; "still reachable" and "possibly lost" blocks
# are left alone (caches that system libraries keep until exit).
#
# It complements the ASan build: valgrind watches the uninstrumented Release
# binary, including uninitialised reads (which ASan does not see) and the
# system libraries' own code.
#
# Skipped in the sanitizer build (ASan's shadow memory and valgrind do not mix).
set -u
V=$1; B=$2; S=$3
if [ -n "${VMR_SANITIZE_BUILD:-}" ]; then
  echo "cli_valgrind: skipped in the sanitizer build (ASan and valgrind cannot run together)"
  exit 0
fi
if ! command -v valgrind >/dev/null; then
  # scripts/install-deps.sh installs it: a missing valgrind is a broken set-up, not a skip
  echo "FAIL valgrind is not installed (scripts/install-deps.sh installs it)"
  exit 1
fi
T=$(mktemp -d "$B/testtmp_valgrind.XXXXXX")
BGPID=
cleanup() {
  if [ -n "$BGPID" ]; then kill -9 "$BGPID" 2>/dev/null; wait "$BGPID" 2>/dev/null; fi
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 143' TERM INT
fail=0
n=0
VG=(valgrind --error-exitcode=97 --leak-check=full --show-leak-kinds=definite,indirect
    --errors-for-leak-kinds=definite,indirect --num-callers=30
    --suppressions="$S/tests/valgrind.supp")
# runs "$@" under memcheck; the log is printed only on failure
vg() { # label cmd...
  local lab=$1; shift
  n=$((n + 1))
  local t0; t0=$(date +%s.%N)
  "${VG[@]}" --log-file="$T/vg.$n.log" "$@" >"$T/out.$n.log" 2>&1
  local rc=$?
  local dt; dt=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  local errs; errs=$(sed -n 's/.*ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$T/vg.$n.log" | tail -1)
  if [ $rc -eq 0 ] && [ "${errs:-x}" = 0 ]; then
    printf 'ok   %s (%.1f s)\n' "$lab" "$dt"
  else
    echo "FAIL $lab (exit $rc, memcheck errors ${errs:-?})"
    # the first reports are enough to start; rerun by hand with --track-origins=yes for the origin
    # of an uninitialised value
    cat "$T/out.$n.log"; grep -v '^==[0-9]*== *$' "$T/vg.$n.log" | head -n 150
    fail=1
  fi
}

SMALL=(--set tissue.N=16 --set prepare.time_hot=1 --set prepare.max_iter=5000 --set run.strain=0 --set run.steps=300
       --set run.output_every=10 --set run.checkpoint_every=100 --set run.checkpoint_wall=0
       --set run.check_every=50 --set shear.rate=0.01 --set dynamics.T=1e-3 --quiet)
vg "prepare" "$V" prepare "${SMALL[@]}" --out "$T/prep"
P="$T/prep/prepared.state"
[ -s "$P" ] || { echo "FAIL no prepared state"; exit 1; }
vg "run: 300 steps, 2 checkpoints, invariant checks" "$V" run "${SMALL[@]}" --set run.steps=300 --from "$P" --out "$T/a"
vg "run --from a saved state" "$V" run "${SMALL[@]}" --set run.steps=200 --from "$T/a/final.state" --out "$T/b"

# a checkpoint to resume from: an uninstrumented run stopped by SIGTERM once
# it has written two (it writes one more on the way out); 15000 steps take it
# about 0.15 s, so the signal comes well before the end
"$V" run "${SMALL[@]}" --set run.steps=15000 --from "$P" --out "$T/c" 2>/dev/null &
BGPID=$!
for k in $(seq 1 3000); do [ -e "$T/c/checkpoint.prev.state" ] && break; sleep 0.01; done
kill -TERM $BGPID; wait $BGPID; rc=$?; BGPID=
if [ $rc -eq 130 ] && [ -e "$T/c/checkpoint.state" ]; then
  vg "export a checkpoint (vtp, h5, cells)" "$V" export "$T/c/checkpoint.state" \
    --vtp "$T/c.vtp" --h5 "$T/c.h5" --cells "$T/c.csv"
  vg "run --from a checkpoint" "$V" run "${SMALL[@]}" --set run.steps=200 --from "$T/c/checkpoint.state" --out "$T/d"
  vg "run --resume to the end (checkpoints, histograms, run.json)" "$V" run --resume "$T/c" --quiet
  [ -s "$T/c/final.state" ] && [ ! -e "$T/c/checkpoint.state" ] || { echo "FAIL the resumed run did not complete"; fail=1; }
else
  echo "FAIL the run stopped by SIGTERM (exit $rc, expected 130) left no checkpoint"; fail=1
fi
vg "snapshot (png, svg)" "$V" snapshot "$T/a/final.state" --out "$T/snap" --width 200
vg "model flowcurve with plots" "$V" model flowcurve --p0 3.88 --points 40 --out "$T/fc.csv"
for f in "$T/a/final.state" "$T/b/final.state" "$T/d/final.state" "$T/c.vtp" "$T/c.h5" "$T/snap.png" "$T/fc.csv"; do
  [ -s "$f" ] || { echo "FAIL missing output ${f#$T/}"; fail=1; }
done
[ $fail -eq 0 ] && echo "cli_valgrind: $n programs under memcheck, no errors, no definite or indirect leaks" \
                || echo "cli_valgrind: FAILED"
exit $fail
