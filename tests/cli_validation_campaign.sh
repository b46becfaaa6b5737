#!/usr/bin/env bash
# The validation campaign's driver (validation/run.sh, tables.py) at the smoke scale in a scratch
# root: a part runs, its results are copied, a run directory rebuilt from the committed results
# alone (another machine) continues without running a point again and gives the same sweep.csv,
# the tables are written; a flow-curve part (item 1) gives its stick-slip summaries, a relax
# part (item 4) continues without running a finished p0 again; an unknown part exits 2.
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
# item 1: a flow-curve part (stress control, up and down), its stick-slip summaries and table
bash "$R" scurve390 --smoke --root "$D" --vmrheo "$V" 2>"$D/log3" || { cat "$D/log3"; fail "scurve390 (smoke)"; }
n=$(ls "$D"/results-smoke/scurve390/points/*/result.json | wc -l)
[ "$n" -eq 3 ] || fail "3 flow-curve points expected (2 stresses up, 1 down), got $n"
[ -s "$D/results-smoke/scurve390/flowcurve.csv" ] || fail "no results-smoke/scurve390/flowcurve.csv"
[ -s "$D/results-smoke/scurve390/points/p002/stickslip.json" ] || fail "no stickslip.json"
/usr/bin/python3 "$S/validation/stickslip.py" "$D/runs-smoke/scurve390" "$D/tab/results/scurve390" --window 1 \
    || fail "stickslip.py --window 1"
/usr/bin/python3 "$S/validation/tables.py" --root "$D/tab" scurve390 > "$D/tables2.out" || fail "tables.py scurve390"
[ "$(wc -l < "$D/tab/results/scurve390/scurve.csv")" -eq 4 ] || fail "scurve.csv: a header and 3 points expected"
# item 4: a relax part, one run per p0, continued from the committed results without running again
bash "$R" tau --smoke --root "$D" --vmrheo "$V" 2>"$D/log4" || { cat "$D/log4"; fail "tau (smoke)"; }
[ "$(ls "$D"/results-smoke/tau/p*/relax.csv | wc -l)" -eq 3 ] || fail "3 relax.csv expected (p0 = 4.00 .. 4.10)"
rm -rf "$D/runs-smoke/tau"
bash "$R" tau --smoke --root "$D" --vmrheo "$V" 2>"$D/log5" || { cat "$D/log5"; fail "tau continuation"; }
[ ! -e "$D/runs-smoke/tau/p4/overlap.png" ] || fail "a finished relax p0 ran again"
cp -r "$D/results-smoke/tau" "$D/tab/results/tau"
/usr/bin/python3 "$S/validation/tables.py" --root "$D/tab" tau > "$D/tables3.out" || fail "tables.py tau"
[ "$(wc -l < "$D/tab/results/tau/relax.csv")" -eq 4 ] || fail "relax.csv: a header and 3 p0 expected"
expect_status 2 bash "$R" nothing --root "$D" --vmrheo "$V"
echo "$NAME: ok"
