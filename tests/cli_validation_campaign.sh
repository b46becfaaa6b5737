#!/usr/bin/env bash
# The validation campaign's driver (validation/run.sh, tables.py) at the smoke scale in a scratch
# root: a part runs, its results are copied, a run directory rebuilt from the committed results
# alone (another machine) continues without running a point again and gives the same sweep.csv,
# the tables are written, an unknown part exits 2.
V=$1; B=$2; S=$3; NAME=cli_validation_campaign
. "$(dirname "$0")/clilib.sh"
R="$S/validation/run.sh"
bash "$R" jump --smoke --root "$D" --vmrheo "$V" --workers 2 2>"$D/log" || { cat "$D/log"; fail "jump (smoke)"; }
[ -s "$D/results-smoke/jump/sweep.csv" ] || fail "no results-smoke/jump/sweep.csv"
n=$(ls "$D"/results-smoke/jump/points/*/result.json | wc -l)
[ "$n" -eq 12 ] || fail "12 point results expected (2 p0 x 6 rates x 1 seed), got $n"
cp "$D/results-smoke/jump/sweep.csv" "$D/first.csv"
rm -rf "$D/runs-smoke/jump"
bash "$R" jump --smoke --root "$D" --vmrheo "$V" --workers 2 2>"$D/log2" || { cat "$D/log2"; fail "continuation"; }
grep -q "starting from the committed results" "$D/log2" || fail "the run directory was not rebuilt from the results"
[ ! -e "$D/runs-smoke/jump/points/pt0000/timeseries.csv" ] || fail "a finished point ran again"
cmp -s "$D/first.csv" "$D/results-smoke/jump/sweep.csv" || fail "the continued sweep.csv differs"
mkdir -p "$D/tab" && cp -r "$D/results-smoke" "$D/tab/results"
/usr/bin/python3 "$S/validation/tables.py" --root "$D/tab" jump > "$D/tables.out" || fail "tables.py"
for f in steadiness jump_per_seed gdot_c; do [ -s "$D/tab/results/jump/$f.csv" ] || fail "no $f.csv"; done
expect_status 2 bash "$R" nothing --root "$D" --vmrheo "$V"
echo "$NAME: ok"
