#!/usr/bin/env bash
# A preparation that did not converge (forced with a tiny prepare.max_iter) is
# marked in its state, refused by run --from, run, flowcurve and sweep (exit 2)
# unless prepare.allow_unconverged = 1, and flagged in flowcurve.csv and
# sweep.csv (prepared_converged = 0; 1 for a converged one). docs/reliability.md,
# "Preparation that converges".
# usage: cli_prepare.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_cli_prepare.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
col() { # csv column: the values of the named column, one per line
  awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } k { print $k }' "$1"
}
TINY=(--set tissue.N=36 --set prepare.time_hot=2 --quiet)
BAD=(--set prepare.max_iter=3)
ALLOW=(--set prepare.allow_unconverged=1)
FC=(--set flowcurve.values=0.02,0.05 --set flowcurve.point_strain=0 --set flowcurve.point_steps=300
    --set flowcurve.transient_strain=0 --set flowcurve.min_blocks=4 --set run.output_every=10)

# prepare: the state is written and marked, the command fails
"$V" prepare "${TINY[@]}" "${BAD[@]}" --out "$T/p" 2>"$T/p.err"; rc=$?
check "prepare that did not converge exits 1" "[ $rc -eq 1 ]"
check "its message names prepare.allow_unconverged" "grep -q 'prepare.allow_unconverged' '$T/p.err'"
check "prepare.json says converged false" "grep -q '\"converged\":[[:space:]]*false' '$T/p/prepare.json'"
check "the state is kept for inspection" "[ -s '$T/p/prepared.state' ]"
"$V" prepare "${TINY[@]}" "${BAD[@]}" "${ALLOW[@]}" --out "$T/pa"; rc=$?
check "prepare with allow_unconverged exits 0" "[ $rc -eq 0 ]"

# run --from the unconverged state: refused, then allowed
"$V" run "${TINY[@]}" --from "$T/p/prepared.state" --set run.steps=50 --out "$T/r" 2>"$T/r.err"; rc=$?
check "run --from an unconverged state exits 2" "[ $rc -eq 2 ]"
check "its message says why" "grep -q 'did not converge' '$T/r.err'"
check "and writes no final state" "[ ! -e '$T/r/final.state' ]"
"$V" run "${TINY[@]}" "${ALLOW[@]}" --from "$T/p/prepared.state" --set run.steps=50 --out "$T/ra"; rc=$?
check "run --from it with allow_unconverged exits 0" "[ $rc -eq 0 ]"

# run preparing its own tissue
"$V" run "${TINY[@]}" "${BAD[@]}" --set run.steps=50 --out "$T/r2" 2>/dev/null; rc=$?
check "run whose preparation did not converge exits 2" "[ $rc -eq 2 ]"
check "and writes no time series" "[ ! -e '$T/r2/timeseries.csv' ]"

# flowcurve: refused; allowed and flagged; a converged one says 1
"$V" flowcurve "${TINY[@]}" "${BAD[@]}" "${FC[@]}" --out "$T/f" 2>/dev/null; rc=$?
check "flowcurve from an unconverged preparation exits 2" "[ $rc -eq 2 ]"
check "and writes no flowcurve.csv" "[ ! -e '$T/f/flowcurve.csv' ]"
"$V" flowcurve "${TINY[@]}" "${BAD[@]}" "${ALLOW[@]}" "${FC[@]}" --out "$T/f" 2>/dev/null; rc=$?
check "flowcurve with allow_unconverged exits 0" "[ $rc -eq 0 ]"
check "flowcurve.csv flags every point prepared_converged = 0" \
  "[ \"\$(col '$T/f/flowcurve.csv' prepared_converged | sort -u)\" = 0 ]"
"$V" flowcurve "${TINY[@]}" "${FC[@]}" --out "$T/fc"; rc=$?
check "converged flowcurve exits 0" "[ $rc -eq 0 ]"
check "flowcurve.csv says prepared_converged = 1" \
  "[ \"\$(col '$T/fc/flowcurve.csv' prepared_converged | sort -u)\" = 1 ]"
# refused T1 flips are counted per point (issue 11: a run can show it had
# none): a count >= 0 in every row, the same number in result.json
check "flowcurve.csv counts refused T1s per point, as result.json does" \
  "[ \"\$(col '$T/fc/flowcurve.csv' t1_refused | grep -cE '^[0-9]+\$')\" -eq 2 ] &&
   grep -q '\"t1_refused\":' '$T/fc/points/p000/result.json'"

# sweep: the points of an unconverged preparation fail; allowed: flagged
SW=(--set sweep.values=0.02 --set sweep.seeds=1 --workers 1)
"$V" sweep "${TINY[@]}" "${BAD[@]}" "${FC[@]}" "${SW[@]}" --out "$T/s" 2>"$T/s.err"; rc=$?
check "sweep from an unconverged preparation fails" "[ $rc -ne 0 ]"
check "its message says why" "grep -q 'did not converge' '$T/s.err'"
check "and no point is in sweep.csv" "[ \"\$(col '$T/s/sweep.csv' prepared_converged | wc -l)\" -eq 0 ]"
"$V" sweep "${TINY[@]}" "${BAD[@]}" "${ALLOW[@]}" "${FC[@]}" "${SW[@]}" --out "$T/sa"; rc=$?
check "sweep with allow_unconverged exits 0" "[ $rc -eq 0 ]"
check "sweep.csv flags the point prepared_converged = 0" \
  "[ \"\$(col '$T/sa/sweep.csv' prepared_converged)\" = 0 ]"
exit $fail
