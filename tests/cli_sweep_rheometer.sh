#!/usr/bin/env bash
# vmrheo sweep over the rheometer's transient tests (sweep.protocol =
# startup | creep | step_strain; docs/cli.md, docs/protocols.md "Sweeps"):
# - each protocol's sweep.csv has the named columns (point, the protocol's
#   summary columns, p0, T, seed; the sweep.key column when set), one row per
#   point in point order, and every point has its series CSV and result.json;
# - at T = 0 a sweep point equals the single command (vmrheo startup | creep |
#   step-strain with the same p0, seed, value and preparation) in every
#   summary column, digit for digit: the point draws its noise from its own
#   stream (VMR_STREAM_POINT_BASE + index) and the single command from the
#   prepared state's, so at T > 0 they differ by construction; at T = 0 no
#   noise enters and the two runs are the same arithmetic;
# - sweep.key reaches the protocol's options (startup.linear_strain changes
#   the modulus, not the stress);
# - a creep sweep at T > 0 killed (SIGKILL of its process group) after a
#   checkpoint of its second point, in the creep and in the recovery phase,
#   and run again ends with the uninterrupted sweep's table and series, byte
#   for byte;
# - a bad protocol or value exits 2 before any point runs.
set -u
V=$1; B=$2
NAME=cli_sweep_rheometer
. "$(dirname "$0")/clilib.sh"
command -v python3 >/dev/null || fail "python3 is needed"

# a small disordered tissue; T = 0 unless set
DIS=(--set tissue.N=36 --set tissue.p0=3.7 --set prepare.time_hot=2 --set prepare.max_iter=20000
     --set dynamics.T=0 --quiet)
SU=(--set startup.strain=0.3)
CR=(--set creep.time=20 --set creep.recovery_time=10)
SS=(--set step_strain.time=20)

# same_summary SWEEP_CSV ROW SINGLE_CSV COLUMN...: the columns of the sweep's row equal the single
# command's (first row), as written
same_summary() {
  python3 - "$@" <<'PY' || fail "sweep point $2 of $1 differs from the single command ($3)"
import csv, sys
sw, row, single, cols = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
a = list(csv.DictReader(open(sw)))[row]
b = list(csv.DictReader(open(single)))[0]
bad = [(c, a[c], b[c]) for c in cols if a[c] != b[c]]
assert not bad, bad
PY
}

# table_ok DIR NPOINTS VALUE_COLUMN VALUES COLUMN...: the named columns, the rows in point order,
# the values, and each point's files
table_ok() {
  python3 - "$@" <<'PY' || fail "the sweep table of $1"
import csv, json, os, sys
d, n, vcol, vals, cols = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5:]
rows = list(csv.DictReader(open(d + "/sweep.csv")))
h = list(rows[0].keys())
need = ["point"] + cols + ["p0", "T", "seed"]
missing = [c for c in need if c not in h]
assert not missing, "missing columns %s in %s" % (missing, h)
assert len(rows) == n, len(rows)
assert [int(r["point"]) for r in rows] == list(range(n))
want = [float(v) for v in vals.split(",")]
assert [float(r[vcol]) for r in rows] == want, ([r[vcol] for r in rows], want)
m = json.load(open(d + "/manifest.json"))
assert m["summary"]["done"] == n, m["summary"]
for i, r in enumerate(rows):
    res = json.load(open("%s/points/pt%04d/result.json" % (d, i)))
    assert res["index"] == i and res["value"] == want[i] and float(r["p0"]) == res["p0"], res
PY
}

# ---- start-up: rates
expect_status 0 "$V" startup "${DIS[@]}" "${SU[@]}" --set startup.rates=0.01 --out "$D/su1"
expect_status 0 "$V" sweep "${DIS[@]}" "${SU[@]}" --set sweep.protocol=startup --set sweep.values=0.01,0.03 \
  --workers 2 --out "$D/su"
SUC=(rate sigma_start modulus peak_stress peak_strain steady_stress steady_stress_err overshoot steps)
table_ok "$D/su" 2 rate 0.01,0.03 "${SUC[@]}"
[ -s "$D/su/points/pt0001/startup.csv" ] || fail "startup: no series of point 1"
grep -q '"protocol":[[:space:]]*"startup"' "$D/su/points/pt0000/result.json" || fail "startup: result.json protocol"
same_summary "$D/su/sweep.csv" 0 "$D/su1/startup_summary.csv" "${SUC[@]}"
cmp -s "$D/su/points/pt0000/startup.csv" "$D/su1/points/p000/startup.csv" || fail "startup: the series differs"
# run again: nothing to do, the same table
cp "$D/su/sweep.csv" "$D/su.csv"
expect_status 0 "$V" sweep "${DIS[@]}" "${SU[@]}" --set sweep.protocol=startup --set sweep.values=0.01,0.03 \
  --workers 2 --out "$D/su"
cmp -s "$D/su.csv" "$D/su/sweep.csv" || fail "startup: a finished sweep run again changed its table"
# sweep.values empty: startup.rates
expect_status 0 "$V" sweep "${DIS[@]}" "${SU[@]}" --set sweep.protocol=startup --set startup.rates=0.01 \
  --out "$D/su_def"
same_summary "$D/su_def/sweep.csv" 0 "$D/su1/startup_summary.csv" "${SUC[@]}"

# sweep.key over startup.linear_strain: the modulus changes with it, the stress of a rate does not (T = 0)
expect_status 0 "$V" sweep "${DIS[@]}" "${SU[@]}" --set sweep.protocol=startup --set sweep.values=0.01 \
  --set sweep.key=startup.linear_strain --set sweep.key_values=0.02,0.1 --workers 2 --out "$D/sukey"
python3 - "$D/sukey" <<'PY' || fail "startup: a sweep over sweep.key"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/sweep.csv")))
assert len(rows) == 2 and [float(r["startup.linear_strain"]) for r in rows] == [0.02, 0.1], rows
assert rows[0]["peak_stress"] == rows[1]["peak_stress"] and rows[0]["steady_stress"] == rows[1]["steady_stress"]
assert rows[0]["modulus"] != rows[1]["modulus"], rows
PY

# ---- creep: stresses, two p0 (4 points)
expect_status 0 "$V" creep "${DIS[@]}" "${CR[@]}" --set creep.stress=0.02 --out "$D/cr1"
expect_status 0 "$V" sweep "${DIS[@]}" "${CR[@]}" --set sweep.protocol=creep --set sweep.values=0.005,0.02 \
  --set sweep.p0=3.7,3.8 --workers 2 --out "$D/cr"
CRC=(sigma0 strain_creep compliance compliance_late creep_rate creep_rate_err viscosity viscosity_err flows
     strain_end recovered_strain recovered_fraction steps)
table_ok "$D/cr" 4 sigma0 0.005,0.02,0.005,0.02 "${CRC[@]}"
python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); assert [float(x['p0']) for x in r]==[3.7,3.7,3.8,3.8]" \
  "$D/cr/sweep.csv" || fail "creep: the p0 column"
[ -s "$D/cr/points/pt0003/creep.csv" ] || fail "creep: no series of point 3"
same_summary "$D/cr/sweep.csv" 1 "$D/cr1/creep_summary.csv" "${CRC[@]}"

# ---- step strain: strains
expect_status 0 "$V" step-strain "${DIS[@]}" "${SS[@]}" --set step_strain.gamma0=0.05 --out "$D/ss1"
expect_status 0 "$V" sweep "${DIS[@]}" "${SS[@]}" --set sweep.protocol=step_strain --set sweep.values=0.05,0.01 \
  --workers 2 --out "$D/ss"
SSC=(gamma0 sigma_before G0 G_plateau G_plateau_err tau steps)
table_ok "$D/ss" 2 gamma0 0.05,0.01 "${SSC[@]}"
same_summary "$D/ss/sweep.csv" 0 "$D/ss1/step_strain_summary.csv" "${SSC[@]}"
cmp -s "$D/ss/points/pt0000/step_strain.csv" "$D/ss1/points/p000/step_strain.csv" || fail "step strain: the series differs"

# ---- a creep sweep at T > 0 killed after a checkpoint, then run again: the straight sweep's outputs
KC=("${DIS[@]}" --set dynamics.T=1e-3 --set sweep.protocol=creep --set sweep.values=0.005,0.02
    --set creep.time=400 --set creep.recovery_time=400 --set run.output_every=50 --set run.checkpoint_wall=0
    --set run.checkpoint_every=1500 --workers 1)
expect_status 0 "$V" sweep "${KC[@]}" --out "$D/kref"
# SIGKILL the process group pg (parent and worker) once FILE exists, looked at while it is stopped
kill_group_when() { # pgid, ticks of 0.01 s, file
  local pg=$1 n=$2 f=$3 i
  for i in $(seq 1 "$n"); do
    kill -0 "$pg" 2>/dev/null || break
    if [ -e "$f" ]; then
      kill -STOP -- -"$pg" 2>/dev/null
      [ -e "$f" ] && break
      kill -CONT -- -"$pg" 2>/dev/null
    fi
    sleep 0.01
  done
  kill -9 -- -"$pg" 2>/dev/null; wait "$pg" 2>/dev/null
}
killed=0
for phase in creep recovery; do
  K="$D/k_$phase"
  setsid "$V" sweep "${KC[@]}" --out "$K" > /dev/null 2>&1 &
  kill_group_when $! 3000 "$K/points/pt0001/$phase/checkpoint.state"
  if [ -e "$K/points/pt0001/$phase/checkpoint.state" ]; then
    killed=$((killed + 1))
    [ -e "$K/sweep.csv" ] && fail "creep sweep killed in the $phase phase: sweep.csv was written"
  fi
  expect_status 0 "$V" sweep "${KC[@]}" --out "$K"
  for f in sweep.csv points/pt0000/creep.csv points/pt0001/creep.csv points/pt0001/result.json; do
    cmp -s "$D/kref/$f" "$K/$f" || fail "creep sweep killed in the $phase phase: $f differs from the straight sweep's"
  done
done
[ "$killed" -ge 1 ] || fail "creep sweep: no kill happened after a checkpoint"
echo "creep sweep: killed $killed times after a checkpoint, resumed bit for bit"

# ---- bad input: exit 2, before any point runs
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=sideways --out "$D/bad0"
grep -q "sweep.protocol" "$D/err" || fail "a bad protocol: no message naming sweep.protocol"
grep -q "step_strain" "$D/err" || fail "a bad protocol: the message does not list the choices"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=startup --set sweep.values=0.01,0 --out "$D/bad1"
grep -q "start-up rate" "$D/err" || fail "a zero rate: message"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=creep --set sweep.values=0 --out "$D/bad2"
grep -q "creep stress" "$D/err" || fail "a zero stress: message"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=step_strain --set sweep.values=0.1,2 --out "$D/bad3"
grep -q "step strain gamma0" "$D/err" || fail "a step of 2: message"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=startup --set sweep.values=0.01 \
  --set startup.peak_window=4 --out "$D/bad4"
grep -q "startup.peak_window" "$D/err" || fail "an even peak window: message"
# a phase shorter than one step (dynamics.dt = 0.01), also as the value of sweep.key: refused before any work
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=creep --set sweep.values=0.01 \
  --set creep.time=0.004 --out "$D/bad5"
grep -q "creep.time" "$D/err" || fail "a creep shorter than a step: message does not name creep.time"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=step_strain --set sweep.values=0.01 \
  --set sweep.key=step_strain.time --set sweep.key_values=20,0.004 --out "$D/bad6"
grep -q "step_strain.time" "$D/err" || fail "a relaxation shorter than a step: message does not name the key"
expect_status 2 "$V" sweep "${DIS[@]}" --set sweep.protocol=startup --set sweep.values=0.1,1e-3 \
  --set startup.strain=1e-4 --out "$D/bad7"
grep -q "startup.strain" "$D/err" || fail "a start-up shorter than a step: message does not name startup.strain"
for b in bad1 bad2 bad3 bad4 bad5 bad6 bad7; do
  [ -e "$D/$b/points" ] && fail "$b: a refused sweep ran points"
  [ -e "$D/$b/prepared" ] && fail "$b: a refused sweep prepared a tissue"
done
echo "$NAME: ok"
