#!/usr/bin/env bash
# scripts/golden.sh, the golden-output harness of the redesign
# (docs/redesign.md): two recordings with the same binary compare equal, and
# the comparison fails, naming file, column and row, when one number of one
# CSV column changes; added columns and keys, volatile JSON keys and (with
# --allow-state-format) a re-encoded state with the same content pass;
# removed columns, changed exit statuses and changed state bytes fail.
# usage: cli_golden.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1; B=$2; S=$3; NAME=cli_golden
. "$S/tests/clilib.sh"
G="$S/scripts/golden.sh"
fails=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fails=1; fi; }

# the two recordings run side by side: most of their time is fsync, not CPU
bash "$G" record "$D/a" "$V" >"$D/rec_a.log" 2>&1 & pa=$!
bash "$G" record "$D/b" "$V" >"$D/rec_b.log" 2>&1 & pb=$!
wait $pa; rc=$?
check "record A exits 0" "[ $rc -eq 0 ]"
wait $pb; rc=$?
check "record B exits 0" "[ $rc -eq 0 ]"
[ -s "$D/a/MANIFEST" ] || { cat "$D/rec_a.log"; fail "no MANIFEST"; }

# the recording is what docs/redesign.md says it is
check "manifest: a sha256 for every file" \
  "[ \$(grep -cE '^[0-9a-f]{64}  ' '$D/a/MANIFEST') -eq \$(cd '$D/a' && find . -type f ! -name MANIFEST | wc -l) ]"
# (the fits of the tiny N = 36 tables may legitimately fail, e.g. no
# liquid-branch point: their exit statuses are recorded and compared, not
# required to be 0)
check "every simulation command succeeded" \
  "awk -F'\t' '\$1 ~ /^(prepare|run_|fc_|sweep|relax|export|model_flowcurve|model_phase|fit_hb_model)/ && \$2 != 0 {bad=1} END {exit bad}' '$D/a/log/commands.tsv'"
check "T1s under rate control" "[ \$(tail -1 '$D/a/out/run_rate/timeseries.csv' | cut -d, -f10) -gt 0 ]"
# (the strain, not the last row's rate: the feedback's rate fluctuates about its mean and may be
# below 0 at any one step, as with the noise version 2 realisation)
check "T1s under stress control, the rate driven from 0" \
  "tail -1 '$D/a/out/run_stress/timeseries.csv' | awk -F, '\$10 > 0 && \$3 > 0 {ok=1} END {exit !ok}'"
check "flow curve: 4 points, sweep: 4 points" \
  "[ \$(wc -l < '$D/a/out/fc_rate/flowcurve.csv') -eq 5 ] && [ \$(wc -l < '$D/a/out/sweep/sweep.csv') -eq 5 ]"
check "every state exported" \
  "[ \$(find '$D/a/out' -name '*.state' | wc -l) -eq \$(find '$D/a/states' -name '*.state.vtp' | wc -l) ]"
expect_status 2 bash "$G" record "$D/a" "$V"
check "record into a non-empty directory is refused" "grep -q 'not empty' '$D/err'"

# same binary, same numbers
bash "$G" compare "$D/a" "$D/b" >"$D/cmp.log" 2>&1; rc=$?
check "A and B compare equal" "[ $rc -eq 0 ] && grep -q 'B reproduces A' '$D/cmp.log'"
[ $rc -eq 0 ] || cat "$D/cmp.log"
check "the wall times differ, and are skipped" \
  "! cmp -s '$D/a/out/run_rate/run.json' '$D/b/out/run_rate/run.json'"

# one number of one CSV column changed: the file, column and row are named
cp -a "$D/b" "$D/c"
python3 - "$D/c/out/fc_rate/flowcurve.csv" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
j = rows[0].index("sigma")
v = rows[3][j]
rows[3][j] = v[:-1] + ("1" if v[-1] != "1" else "2")  # last digit of data row 3
csv.writer(open(sys.argv[1], "w", newline=""), lineterminator="\n").writerows(rows)
EOF
bash "$G" compare "$D/a" "$D/c" >"$D/cmp.log" 2>&1; rc=$?
check "changed cell: exit 1" "[ $rc -eq 1 ]"
check "changed cell: file, column and row named" \
  "grep -q \"^FAIL out/fc_rate/flowcurve.csv: column 'sigma' row 3 (line 4)\" '$D/cmp.log'"
check "changed cell: only that difference" "[ \$(grep -c '^FAIL' '$D/cmp.log') -eq 1 ]"

# additions are allowed: a new CSV column, a new JSON key, a new file; volatile keys skipped
cp -a "$D/b" "$D/e"
python3 - "$D/e" <<'EOF'
import csv, json, sys
d = sys.argv[1]
p = d + "/out/sweep/sweep.csv"
rows = list(csv.reader(open(p)))
rows = [r[:3] + (["extra"] if i == 0 else ["0"]) + r[3:] for i, r in enumerate(rows)]
csv.writer(open(p, "w", newline=""), lineterminator="\n").writerows(rows)
p = d + "/out/fc_stress/flowcurve.json"
t = open(p).read()
open(p, "w").write(t.replace('"program"', '"new_field": [1, 2], "program"', 1))
p = d + "/out/run_stress/run.json"
t = open(p).read()
import re
t2 = re.sub(r'"steps_per_second":(\s*)[0-9.e+-]+', r'"steps_per_second":\g<1>1', t)
assert t2 != t
open(p, "w").write(t2)
open(d + "/out/run_stress/new_output.csv", "w").write("a\n1\n")
EOF
bash "$G" compare "$D/a" "$D/e" >"$D/cmp.log" 2>&1; rc=$?
check "added column, key and file pass" "[ $rc -eq 0 ] && grep -q 'added in B: out/run_stress/new_output.csv' '$D/cmp.log'"
check "added column listed" "grep -q 'added in B: out/sweep/sweep.csv: column(s) extra' '$D/cmp.log'"
[ $rc -eq 0 ] || cat "$D/cmp.log"

# removals and changes fail: a column, an exit status, a JSON number, a state byte
cp -a "$D/b" "$D/f"
python3 - "$D/f" <<'EOF'
import csv, re, sys
d = sys.argv[1]
p = d + "/out/relax/overlap.csv"
rows = list(csv.reader(open(p)))
j = rows[0].index("msd")
csv.writer(open(p, "w", newline=""), lineterminator="\n").writerows([r[:j] + r[j + 1:] for r in rows])
p = d + "/log/commands.tsv"
lines = open(p).read().split("\n")
lines = [l.replace("model_tc\t0\t", "model_tc\t1\t") for l in lines]
open(p, "w").write("\n".join(lines))
p = d + "/out/fc_rate/points/p001/result.json"
t = open(p).read()
open(p, "w").write(re.sub(r'"steps":(\s*)', r'"steps":\g<1>1', t, count=1))
EOF
printf '\x5a' | dd of="$D/f/out/run_cont/final.state" bs=1 seek=300 conv=notrunc 2>/dev/null
bash "$G" compare "$D/a" "$D/f" >"$D/cmp.log" 2>&1; rc=$?
check "removed column etc.: exit 1" "[ $rc -eq 1 ]"
check "removed column named" "grep -q \"^FAIL out/relax/overlap.csv: column 'msd' of A is missing in B\" '$D/cmp.log'"
check "changed exit status named" "grep -q '^FAIL log/commands.tsv: command model_tc: exit 0 in A, 1 in B' '$D/cmp.log'"
check "changed JSON number named" "grep -q '^FAIL out/fc_rate/points/p001/result.json: key /steps: ' '$D/cmp.log'"
check "changed state byte named" "grep -q '^FAIL out/run_cont/final.state: bytes differ' '$D/cmp.log'"

# --allow-state-format: a state whose bytes differ passes when its export matches,
# and fails when the export (vertex positions) differs too
cp -a "$D/b" "$D/g"
printf '\x5a' | dd of="$D/g/out/run_cont/final.state" bs=1 seek=300 conv=notrunc 2>/dev/null
bash "$G" compare "$D/a" "$D/g" --allow-state-format >"$D/cmp.log" 2>&1; rc=$?
check "--allow-state-format: same export passes" "[ $rc -eq 0 ]"
sed -i '0,/<DataArray type="Float64" Name="Points"/{n;s/^\([-0-9]\)/9\1/}' "$D/g/states/run_cont/final.state.vtp"
bash "$G" compare "$D/a" "$D/g" --allow-state-format >"$D/cmp.log" 2>&1; rc=$?
check "--allow-state-format: other vertex positions fail" \
  "[ $rc -eq 1 ] && grep -q \"^FAIL states/run_cont/final.state.vtp: DataArray 'Points'\" '$D/cmp.log'"
[ $rc -eq 1 ] || cat "$D/cmp.log"

expect_status 2 bash "$G" compare "$D/a"
expect_status 2 bash "$G" compare "$D/a" "$D/nope"

[ $fails -eq 0 ] || fail "see above"
echo "$NAME: all checks passed"
