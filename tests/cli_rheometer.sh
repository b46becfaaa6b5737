#!/usr/bin/env bash
# vmrheo creep, startup, step-strain, reversal (docs/cli.md, docs/protocols.md):
# - each command writes its tables with the named columns, run.json (status done) and plots;
# - step strain of the hexagonal tissue: the plateau of G(t) is run.json's hexagonal_G (2 %);
# - creep killed (SIGKILL) after a checkpoint in the creep and in the recovery phase, then run
#   again: every table equals the uninterrupted run's byte for byte;
# - bad input exits 2 before any work: zero stress, rate or step, an even peak window, an
#   out-of-range key, another configuration in the same directory.
# Usage: cli_rheometer.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1; B=$2
NAME=cli_rheometer
. "$(dirname "$0")/clilib.sh"
command -v python3 >/dev/null || fail "python3 is needed"

has_cols() { # file col...
  local f=$1; shift
  python3 - "$f" "$@" <<'PY' || fail "$1 lacks a column of: ${*:2}"
import csv, sys
h = next(csv.reader(open(sys.argv[1])))
missing = [c for c in sys.argv[2:] if c not in h]
sys.exit(1 if missing else 0)
PY
}
status_of() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['status'])" "$1"; }

HEX=(--set tissue.initial=hexagonal --set tissue.A0=1 --set tissue.p0=3.6 --set tissue.N=36 --set dynamics.T=0
     --quiet)
DIS=(--set tissue.N=36 --set tissue.p0=3.7 --set prepare.time_hot=2 --set prepare.max_iter=20000 --quiet)

# ---- step strain of the hexagonal tissue against the analytic modulus
expect_status 0 "$V" step-strain "${HEX[@]}" --set step_strain.time=30 --set run.output_every=10 --out "$D/step"
for f in run.json prepared.state step_strain_summary.csv points/p000/step_strain.csv; do
  [ -e "$D/step/$f" ] || fail "step-strain: no $f"
done
has_cols "$D/step/points/p000/step_strain.csv" t strain sigma_xy modulus
has_cols "$D/step/step_strain_summary.csv" gamma0 sigma_before G0 G_plateau G_plateau_err tau steps
[ "$(status_of "$D/step/run.json")" = done ] || fail "step-strain: run.json status is not done"
python3 - "$D/step" <<'PY' || fail "step-strain: the plateau is not the hexagonal G"
import csv, json, sys
d = sys.argv[1]
G = json.load(open(d + "/run.json"))["hexagonal_G"]
row = next(csv.DictReader(open(d + "/step_strain_summary.csv")))
g = float(row["G_plateau"])
print("step strain: plateau %.6g, hexagonal G %.6g" % (g, G))
sys.exit(0 if abs(g / G - 1) < 0.02 else 1)
PY

# ---- start-up at two rates, reversal
expect_status 0 "$V" startup "${DIS[@]}" --set startup.rates=0.1,0.02 --set startup.strain=1 \
  --set run.output_every=20 --out "$D/su"
has_cols "$D/su/startup_summary.csv" rate sigma_start modulus peak_stress peak_strain steady_stress \
  steady_stress_err overshoot steps
has_cols "$D/su/points/p001/startup.csv" t strain sigma_xy shear_rate
[ "$(tail -n +2 "$D/su/startup_summary.csv" | wc -l)" -eq 2 ] || fail "startup: not 2 summary rows"
expect_status 0 "$V" reversal "${DIS[@]}" --set reversal.rate=0.1 --set reversal.strain_forward=1 \
  --set reversal.strain_reverse=1 --set run.output_every=20 --out "$D/rev"
has_cols "$D/rev/points/p000/reversal.csv" t strain strain_since_reversal sigma_xy shear_rate phase
has_cols "$D/rev/reversal_summary.csv" rate sigma_forward sigma_forward_err sigma_reverse sigma_reverse_err \
  strain_zero strain_recover strain_startup bauschinger_ratio steps
# plots: only when this build has PLplot (a build without it writes the tables and warns)
if [ -e "$D/su/startup_stress.png" ] || [ -e "$D/su/startup_stress.svg" ]; then
  for f in startup_stress startup_overshoot; do [ -s "$D/su/$f.png" ] || fail "startup: no $f.png"; done
  [ -s "$D/rev/reversal_stress.png" ] || fail "reversal: no reversal_stress.png"
  [ -s "$D/step/step_strain_modulus.png" ] || fail "step-strain: no plot"
fi

# ---- creep, and its resume after SIGKILL, bitwise
CR=("${DIS[@]}" --set creep.stress=0.05,0.5 --set creep.time=150 --set creep.recovery_time=150
    --set run.output_every=50 --set run.checkpoint_wall=0)
expect_status 0 "$V" creep "${CR[@]}" --out "$D/ref"
has_cols "$D/ref/points/p000/creep.csv" t strain compliance sigma_xy shear_rate phase
has_cols "$D/ref/creep_summary.csv" sigma0 strain_creep compliance compliance_late creep_rate creep_rate_err \
  viscosity viscosity_err flows strain_end recovered_strain recovered_fraction steps
[ "$(status_of "$D/ref/run.json")" = done ] || fail "creep: run.json status is not done"
# SIGKILL pid once FILE exists, looked at while the run is stopped (SIGSTOP)
kill_when() { # pid, ticks of 0.01 s, file
  local pid=$1 n=$2 f=$3 i
  for i in $(seq 1 "$n"); do
    kill -0 "$pid" 2>/dev/null || break
    if [ -e "$f" ]; then
      kill -STOP "$pid" 2>/dev/null
      [ -e "$f" ] && break
      kill -CONT "$pid" 2>/dev/null
    fi
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
}
killed=0
for phase in creep recovery; do
  K="$D/k_$phase"
  "$V" creep "${CR[@]}" --set run.checkpoint_every=2500 --out "$K" &
  kill_when $! 3000 "$K/points/p001/$phase/checkpoint.state"
  if [ -e "$K/points/p001/$phase/checkpoint.state" ]; then killed=$((killed + 1)); fi
  expect_status 0 "$V" creep "${CR[@]}" --set run.checkpoint_every=2500 --out "$K"
  for f in creep_summary.csv points/p000/creep.csv points/p001/creep.csv points/p001/recovery/final.state; do
    cmp -s "$D/ref/$f" "$K/$f" || fail "creep killed in the $phase phase: $f differs from the uninterrupted run's"
  done
  # the continuation's run.json keeps the record of the preparation (the tissue was prepared by the first run)
  python3 - "$D/ref/run.json" "$K/run.json" <<'PY' || fail "creep killed in the $phase phase: run.json lost its prepare record"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert b["status"] == "done", b["status"]
assert "prepare" in b, sorted(b)
assert all(a["prepare"][k] == b["prepare"][k] for k in ("hot_steps", "fire_iterations", "converged", "energy"))
PY
done
[ "$killed" -ge 1 ] || fail "creep: no kill happened after a checkpoint"
echo "creep: killed $killed times after a checkpoint, resumed bit for bit"

# ---- a flowing creep with too few late rows for a blocking error (rows every 1000 steps): judged
# on its late strain (it flowed by ~100), with a warning, not reported as arrested
expect_status 0 "$V" creep "${DIS[@]}" --set creep.stress=0.5 --set creep.time=50 --set creep.recovery_time=1 \
  --set run.output_every=1000 --out "$D/few"
python3 - "$D/few/creep_summary.csv" <<'PY' || fail "a flowing creep with few rows was reported as arrested"
import csv, sys
r = next(csv.DictReader(open(sys.argv[1])))
sys.exit(0 if r["flows"] == "1" and r["creep_rate_err"] == "nan" else 1)
PY
grep -q "run.output_every" "$D/err" || fail "a creep without a blocking error: no warning naming run.output_every"

# ---- a test that blows up (the feedback against sigma0 = 50): exit 1, run.json says failed with
# the reason, no summary table; the test before it keeps its own outputs
expect_status 1 "$V" creep "${DIS[@]}" --set creep.stress=0.01,50 --set creep.time=20 --set creep.recovery_time=5 \
  --out "$D/blow"
[ "$(status_of "$D/blow/run.json")" = failed ] || fail "a failed creep: run.json status is $(status_of "$D/blow/run.json")"
python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['reason']; sys.exit(0 if 'blow-up' in r else 1)" \
  "$D/blow/run.json" || fail "a failed creep: run.json has no reason naming the blow-up"
[ ! -e "$D/blow/creep_summary.csv" ] || fail "a failed creep wrote its summary table"
[ -s "$D/blow/points/p000/creep.csv" ] || fail "a failed creep: the finished test before it lost its series"

# ---- shear.rate = 0 (a tissue at rest before the test) is a configuration of these commands:
# run.strain is vmrheo run's length and none of theirs
expect_status 0 "$V" creep "${HEX[@]}" --set shear.rate=0 --set creep.stress=1e-4 --set creep.time=2 \
  --set creep.recovery_time=1 --out "$D/rest_creep"
expect_status 0 "$V" step-strain "${HEX[@]}" --set shear.rate=0 --set step_strain.time=1 --out "$D/rest_step"
expect_status 2 "$V" run "${HEX[@]}" --set shear.rate=0 --out "$D/rest_run"
grep -q "run.strain" "$D/err" || fail "vmrheo run at shear.rate = 0 without run.steps: message does not name run.strain"

# ---- bad input: exit 2, nothing run
expect_status 2 "$V" creep "${DIS[@]}" --set creep.stress=0 --out "$D/bad1"
grep -q "creep.stress" "$D/err" || fail "zero stress: message does not name creep.stress"
expect_status 2 "$V" startup "${DIS[@]}" --set startup.rates=0 --out "$D/bad2"
expect_status 2 "$V" startup "${DIS[@]}" --set startup.peak_window=4 --out "$D/bad3"
grep -q "startup.peak_window" "$D/err" || fail "even window: message does not name the key"
expect_status 2 "$V" step-strain "${DIS[@]}" --set step_strain.gamma0=0 --out "$D/bad4"
expect_status 2 "$V" step-strain "${DIS[@]}" --set step_strain.gamma0=2 --out "$D/bad5"
grep -q "step_strain.gamma0" "$D/err" || fail "gamma0 out of range: message does not name the key"
expect_status 2 "$V" reversal "${DIS[@]}" --set reversal.late_fraction=0 --out "$D/bad6"
expect_status 2 "$V" reversal "${DIS[@]}" --set shear.rate=0 --out "$D/bad7"
expect_status 2 "$V" creep "${DIS[@]}" --set creep.stress=0.01 --set shear.B=1e9 --out "$D/bad8"
# a test phase shorter than one step (dynamics.dt = 0.01): refused before any work, naming its key
expect_status 2 "$V" creep "${DIS[@]}" --set creep.time=0.004 --out "$D/bad9"
grep -q "creep.time" "$D/err" || fail "creep shorter than a step: message does not name creep.time"
expect_status 2 "$V" creep "${DIS[@]}" --set creep.recovery_time=0.004 --out "$D/bad13"
grep -q "creep.recovery_time" "$D/err" || fail "recovery shorter than a step: message does not name the key"
expect_status 2 "$V" step-strain "${DIS[@]}" --set step_strain.time=1e12 --set dynamics.dt=1e-6 --out "$D/bad14"
grep -q "step_strain.time.*more than" "$D/err" || fail "a relaxation of 1e18 steps: message"
expect_status 2 "$V" step-strain "${DIS[@]}" --set step_strain.time=0.004 --out "$D/bad10"
grep -q "step_strain.time" "$D/err" || fail "relaxation shorter than a step: message does not name step_strain.time"
expect_status 2 "$V" startup "${DIS[@]}" --set startup.rates=0.1,1e-3 --set startup.strain=1e-4 --out "$D/bad11"
grep -q "startup.strain" "$D/err" || fail "start-up shorter than a step: message does not name startup.strain"
expect_status 2 "$V" reversal "${DIS[@]}" --set reversal.rate=0.1 --set reversal.strain_reverse=1e-4 --out "$D/bad12"
grep -q "reversal.strain_reverse" "$D/err" || fail "reversal shorter than a step: message does not name the key"
for k in 1 2 3 4 5 6 7 8 9 10 11 12 13 14; do [ ! -e "$D/bad$k/prepared.state" ] || fail "bad input $k: work was done"; done
# another configuration in a finished directory: refused, nothing changed
cp "$D/ref/creep_summary.csv" "$D/sum.before"
expect_status 2 "$V" creep "${CR[@]}" --set creep.time=41 --out "$D/ref"
cmp -s "$D/sum.before" "$D/ref/creep_summary.csv" || fail "a refused configuration changed the outputs"
expect_status 2 "$V" startup "${CR[@]}" --out "$D/ref"
# --force starts over
expect_status 0 "$V" creep "${CR[@]}" --set creep.stress=0.05 --out "$D/ref" --force
[ "$(tail -n +2 "$D/ref/creep_summary.csv" | wc -l)" -eq 1 ] || fail "--force: the summary is not the new one"
echo "$NAME: ok"
