#!/usr/bin/env bash
# vmrheo oscillate: an amplitude sweep writes oscillate.csv with its named
# columns, the Lissajous CSV and result.json of each point, the plots and
# run.json; a sweep stopped by SIGTERM and run again ends with the table of
# the straight sweep, byte for byte; a frequency sweep; vmrheo sweep with
# sweep.protocol = oscillate; bad input exits 2.
set -u
V=$1; B=$2
NAME=cli_oscillate
source "$(dirname "$0")/clilib.sh"

COMMON=(--set tissue.N=36 --set prepare.time_hot=2 --set dynamics.T=1e-3 --set shear.frequency=0.2
        --set oscillate.cycles=3 --set oscillate.transient_cycles=1 --set oscillate.samples_per_cycle=32 --quiet)

# an amplitude sweep
expect_status 0 "$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.2 --out "$D/amp"
for f in oscillate.csv run.json prepared.state points/p000/lissajous.csv points/p000/result.json \
         points/p001/lissajous.csv points/p001/timeseries.csv oscillate_moduli.png oscillate_moduli.svg \
         oscillate_lissajous_elastic.png oscillate_lissajous_viscous.png oscillate_nonlinear.png; do
  [ -s "$D/amp/$f" ] || fail "amplitude sweep: $f is missing"
done
python3 - "$D/amp" <<'EOF' || fail "amplitude sweep: the table or the Lissajous data"
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/oscillate.csv")))
need = ["gamma0", "omega", "G_storage", "G_storage_err", "G_loss", "G_loss_err", "G_star", "tan_delta",
        "I3_I1", "I5_I1", "cycles"]
missing = [c for c in need if c not in rows[0]]
assert not missing, "missing columns %s" % missing
assert len(rows) == 2, len(rows)
assert [float(r["gamma0"]) for r in rows] == [0.02, 0.2]
assert all(float(r["omega"]) == 0.2 and int(r["cycles"]) == 3 for r in rows)
for r in rows:
    gs = math.hypot(float(r["G_storage"]), float(r["G_loss"]))
    assert abs(gs - float(r["G_star"])) <= 1e-6 * gs, r
lis = list(csv.DictReader(open(d + "/points/p001/lissajous.csv")))
for c in ["cycle", "time", "phase", "strain", "shear_rate", "sigma_xy", "sigma_linear"]:
    assert c in lis[0], c
assert sorted(set(int(r["cycle"]) for r in lis)) == [1, 2, 3]
g = max(abs(float(r["strain"])) for r in lis)
assert abs(g - 0.2) < 0.01, g  # the strain amplitude
run = json.load(open(d + "/run.json"))
assert run["command"] == "oscillate" and run["status"] == "done" and run["sweep"] == "amplitude", run
assert [p["state"] for p in run["points"]] == ["done", "done"]
res = json.load(open(d + "/points/p000/result.json"))
assert res["protocol"] == "oscillate" and res["cycles"] == 3
EOF

# running it again: nothing to do, the same table
cp "$D/amp/oscillate.csv" "$D/amp.csv"
expect_status 0 "$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.2 --out "$D/amp"
cmp -s "$D/amp.csv" "$D/amp/oscillate.csv" || fail "a finished sweep run again changed its table"
# another configuration over it is refused
expect_status 2 "$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.3 --out "$D/amp"
grep -q "another configuration" "$D/err" || fail "no message for another configuration"

# stopped by SIGTERM in the second point, then continued: the straight table
"$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.2 --set run.checkpoint_every=200 --out "$D/stop" &
pid=$!
i=0
while [ ! -e "$D/stop/points/p001/checkpoint.state" ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid 2>/dev/null
wait $pid
st=$?
[ -e "$D/stop/oscillate.csv" ] && [ $st -ne 0 ] && fail "a stopped sweep wrote oscillate.csv"
if [ $st -eq 130 ]; then
  grep -q '"status":[[:space:]]*"interrupted"' "$D/stop/run.json" || fail "run.json of a stopped sweep"
fi
expect_status 0 "$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.2 --set run.checkpoint_every=200 --out "$D/stop"
# the checkpoint interval is a [run] key, so the straight reference uses it too
expect_status 0 "$V" oscillate "${COMMON[@]}" --amplitudes 0.02,0.2 --set run.checkpoint_every=200 --out "$D/ref"
cmp -s "$D/ref/oscillate.csv" "$D/stop/oscillate.csv" || fail "the continued sweep differs from the straight one (stop status $st)"
cmp -s "$D/ref/points/p001/lissajous.csv" "$D/stop/points/p001/lissajous.csv" || fail "continued Lissajous data differ"

# a stress-controlled point from rest (shear.rate = 0 sets the feedback's initial rate; run.strain,
# vmrheo run's length, is not this command's)
expect_status 0 "$V" oscillate "${COMMON[@]}" --set oscillate.control=stress --set shear.amplitude=1e-3 \
  --set shear.rate=0 --out "$D/rest"
python3 - "$D/rest/points/p000/timeseries.csv" <<'EOF' || fail "rest: the stress-controlled point did not start at rate 0"
import csv, sys
r = next(csv.DictReader(open(sys.argv[1])))
sys.exit(0 if float(r["shear_rate"]) == 0.0 else 1)
EOF

# a frequency sweep (one point from a saved state)
expect_status 0 "$V" oscillate "${COMMON[@]}" --from "$D/amp/prepared.state" --set shear.amplitude=0.05 \
  --frequencies=0.3 --out "$D/freq"
python3 - "$D/freq" <<'EOF' || fail "frequency sweep"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/oscillate.csv")))
assert len(rows) == 1 and float(rows[0]["omega"]) == 0.3 and float(rows[0]["gamma0"]) == 0.05, rows
assert json.load(open(sys.argv[1] + "/run.json"))["sweep"] == "frequency"
EOF

# vmrheo sweep over oscillation points: amplitudes (sweep.values) x p0 x a frequency axis (sweep.key)
expect_status 0 "$V" sweep "${COMMON[@]}" --set sweep.protocol=oscillate --set sweep.values=0.02,0.2 \
  --set sweep.p0=3.8,3.9 --set sweep.key=shear.frequency --set sweep.key_values=0.2,0.4 --workers 2 --out "$D/sw"
python3 - "$D/sw" <<'EOF' || fail "sweep of oscillation points"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/sweep.csv")))
assert len(rows) == 8, len(rows)
for c in ["gamma0", "omega", "G_storage", "G_storage_err", "G_loss", "G_loss_err", "tan_delta", "I3_I1",
          "cycles", "p0", "shear.frequency"]:
    assert c in rows[0], c
assert [float(r["omega"]) for r in rows] == [0.2] * 4 + [0.4] * 4
assert [float(r["shear.frequency"]) for r in rows] == [float(r["omega"]) for r in rows]
assert sorted(set(float(r["gamma0"]) for r in rows)) == [0.02, 0.2]
m = json.load(open(sys.argv[1] + "/manifest.json"))
assert m["summary"]["done"] == 8, m["summary"]
EOF
cp "$D/sw/sweep.csv" "$D/sw.csv"
expect_status 0 "$V" sweep "${COMMON[@]}" --set sweep.protocol=oscillate --set sweep.values=0.02,0.2 \
  --set sweep.p0=3.8,3.9 --set sweep.key=shear.frequency --set sweep.key_values=0.2,0.4 --workers 2 --out "$D/sw"
cmp -s "$D/sw.csv" "$D/sw/sweep.csv" || fail "a finished oscillation sweep run again changed its table"
expect_status 2 "$V" sweep "${COMMON[@]}" --set sweep.protocol=oscillate --set sweep.values=0.2,-1 --out "$D/swbad"
grep -q "amplitude" "$D/err" || fail "sweep: a negative amplitude: message"

# a sweep whose first points fail (T = 3 at dt = 0.045 blows up): sweep.csv has the finished points
# under their own indices (points/ptNNNN, manifest.json), not renumbered from 0
expect_status 1 "$V" sweep --set tissue.N=36 --set prepare.time_hot=2 --set dynamics.dt=0.045 --quiet \
  --set shear.frequency=0.5 --set oscillate.cycles=2 --set oscillate.transient_cycles=0 \
  --set sweep.protocol=oscillate --set sweep.T=3,1e-3 --set sweep.values=0.01,0.02 --set sweep.workers=1 --out "$D/swfail"
python3 - "$D/swfail" <<'EOF' || fail "a sweep with failed points: sweep.csv numbers its points wrongly"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/sweep.csv")))
m = json.load(open(sys.argv[1] + "/manifest.json"))
done = [p["index"] for p in m["points"] if p["state"] == "done"]
assert done == [2, 3], done
assert [int(r["point"]) for r in rows] == done, [r["point"] for r in rows]
assert [float(r["T"]) for r in rows] == [1e-3, 1e-3]
EOF

# bad input: exit 2 with a message naming the key
expect_status 2 "$V" oscillate "${COMMON[@]}" --amplitudes 0.1 --frequencies 0.1 --out "$D/bad1"
grep -q "oscillate.amplitudes and oscillate.frequencies" "$D/err" || fail "both lists: message"
expect_status 2 "$V" oscillate "${COMMON[@]}" --amplitudes 0.1,0 --out "$D/bad2"
grep -q "oscillate.amplitudes entry 2" "$D/err" || fail "a zero amplitude: message"
expect_status 2 "$V" oscillate "${COMMON[@]}" --frequencies 500 --out "$D/bad3"
grep -q "too fast" "$D/err" || fail "a frequency too fast for dt: message"
expect_status 2 "$V" oscillate "${COMMON[@]}" --set oscillate.samples_per_cycle=8 --out "$D/bad4"
grep -q "samples per cycle" "$D/err" || fail "too few samples: message"
expect_status 2 "$V" oscillate "${COMMON[@]}" --amplitudes
expect_status 2 "$V" oscillate "${COMMON[@]}" --set oscillate.control=sideways --out "$D/bad5"
grep -q "oscillate.control" "$D/err" || fail "a bad control: message"
expect_status 2 "$V" oscillate "${COMMON[@]}" --set shear.amplitude=-1 --out "$D/bad6"
for b in bad1 bad2 bad3 bad4 bad5 bad6; do [ -e "$D/$b/oscillate.csv" ] && fail "$b wrote a table"; done
echo "$NAME: ok"
