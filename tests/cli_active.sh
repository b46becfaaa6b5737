#!/usr/bin/env bash
# Active tissues from the program (docs/physics.md "Active tissues"):
# - the [active] keys are in the configuration and in run.json's typed config;
# - an ABP run's states carry the polarities: export --cells and --vtp have
#   the cell field 'polarity' (in (-pi, pi]); a passive state's exports have not;
# - SIGKILL during an active run, resumed from its checkpoint: the outputs
#   equal the uninterrupted run's byte for byte (ABP); run n + run --from n =
#   run 2n, bit for bit (AOUP);
# - AOUP with active.tau = 0 and active.T = T (dynamics.T = 0) writes the
#   thermal run's time series at dynamics.T = T byte for byte;
# - every SIMD level gives the same bits (ABP with widely spread polarities, AOUP);
# - a chosen tissue.forces without 'active' is refused for an active model.
set -u
V=$1; B=$2; NAME=cli_active
. "$(dirname "$0")/clilib.sh"

C=(--quiet --set tissue.N=36 --set prepare.time_hot=2 --set run.strain=0 --set run.output_every=50
   --set shear.rate=1e-2 --set dynamics.T=1e-3)
ABP=(--set active.model=abp --set active.v0=0.1 --set active.Dr=0.5)
AOUP=(--set active.model=aoup --set active.T=1e-3 --set active.tau=2)

"$V" config --defaults "${ABP[@]}" >"$D/cfg" || fail "config --defaults"
grep -q '^\[active\]' "$D/cfg" || fail "no [active] section in config --defaults"
grep -Eq '^model *= *abp' "$D/cfg" || fail "active.model = abp not shown"

"$V" prepare "${C[@]}" --set run.steps=1 --out "$D/prep" || fail "prepare"
P="$D/prep/prepared.state"

# ---- ABP: run.json, polarity field, kill and resume
"$V" run "${C[@]}" "${ABP[@]}" --set run.steps=1500 --from "$P" --out "$D/abp" || fail "abp run"
python3 - "$D/abp/run.json" <<'EOF' || fail "run.json config.active"
import json, sys
a = json.load(open(sys.argv[1]))["config"]["active"]
assert a["model"] == "abp" and a["v0"] == 0.1 and a["Dr"] == 0.5 and a["distribution"] == "cells", a
EOF
"$V" export "$D/abp/final.state" --cells "$D/abp.csv" --vtp "$D/abp.vtp" || fail "export abp"
head -1 "$D/abp.csv" | grep -q ',polarity$' || fail "no polarity column in export --cells"
grep -q 'Name="polarity"' "$D/abp.vtp" || fail "no polarity field in the VTP"
awk -F, 'NR > 1 { if ($NF < -3.1415927 || $NF > 3.1415927) bad = 1; n++ } END { exit bad || n != 36 }' \
    "$D/abp.csv" || fail "polarity not 36 angles in (-pi, pi]"
"$V" export "$P" --cells "$D/passive.csv" --vtp "$D/passive.vtp" || fail "export passive"
grep -q polarity "$D/passive.csv" "$D/passive.vtp" && fail "a passive state's exports have a polarity field"

# long enough to be killed after a checkpoint (N = 36 runs about 1e5 steps a second)
K=(--set run.steps=200000 --set run.output_every=2000 --set observe.from_strain=0)
"$V" run "${C[@]}" "${ABP[@]}" "${K[@]}" --from "$P" --out "$D/abpk" || fail "abp long run"
"$V" run "${C[@]}" "${ABP[@]}" "${K[@]}" --from "$P" --set run.checkpoint_every=20000 \
    --set run.checkpoint_wall=0 --out "$D/kill" &
pid=$!
for i in $(seq 1 1000); do
  if [ -e "$D/kill/checkpoint.state" ]; then kill -STOP $pid 2>/dev/null; break; fi
  sleep 0.01
done
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
if [ -e "$D/kill/checkpoint.state" ]; then
  "$V" run --resume "$D/kill" --quiet || fail "abp resume"
  for f in timeseries.csv final.state orientation.csv stress_hist.csv; do
    cmp -s "$D/abpk/$f" "$D/kill/$f" || fail "abp kill + resume: $f differs from the uninterrupted run's"
  done
else
  echo "note: the abp run ended before the kill"
fi

# ---- AOUP: run 2n = run n + run --from n
"$V" run "${C[@]}" "${AOUP[@]}" --set run.steps=600 --from "$P" --out "$D/a2n" || fail "aoup 2n"
"$V" run "${C[@]}" "${AOUP[@]}" --set run.steps=300 --from "$P" --out "$D/an" || fail "aoup n"
"$V" run "${C[@]}" "${AOUP[@]}" --set run.steps=300 --from "$D/an/final.state" --out "$D/ann" || fail "aoup n+n"
cmp -s "$D/a2n/final.state" "$D/ann/final.state" || fail "aoup: run n + run --from n is not run 2n"

# ---- tau_p = 0 is the thermal noise
"$V" run "${C[@]}" --set run.steps=600 --from "$P" --out "$D/th" || fail "thermal"
"$V" run "${C[@]}" --set run.steps=600 --set dynamics.T=0 --set active.model=aoup --set active.T=1e-3 \
    --set active.tau=0 --from "$P" --out "$D/white" || fail "aoup tau 0"
cmp -s "$D/th/timeseries.csv" "$D/white/timeseries.csv" || fail "aoup tau_p = 0 is not the thermal run"

# ---- every SIMD level the CPU has: the same bits
native=$("$V" version | sed -n 's/.*(kernels: \(.*\))/\1/p')
case "$native" in avx512f) levels="generic avx2 avx512f";; avx2) levels="generic avx2";; *) levels="generic";; esac
for m in abp aoup; do
  if [ $m = abp ]; then M=(--set active.model=abp --set active.v0=0.1 --set active.Dr=50 --set active.distribution=length)
  else M=("${AOUP[@]}"); fi
  for lv in $levels; do
    VMR_SIMD=$lv "$V" run "${C[@]}" "${M[@]}" --set run.steps=1000 --from "$P" --out "$D/simd-$m-$lv" || fail "$m at $lv"
    cmp -s "$D/simd-$m-generic/final.state" "$D/simd-$m-$lv/final.state" || fail "$m: the state at $lv differs from generic"
  done
done

# ---- refused: an active model with a force list without the term
expect_status 2 "$V" run "${C[@]}" "${ABP[@]}" --set tissue.forces=area_perimeter --set run.steps=10 --out "$D/bad"
grep -q "needs the force term 'active'" "$D/err" || { cat "$D/err"; fail "message for tissue.forces without active"; }

# ---- active.stress = swim: the same trajectory under rate control (energy, T1s equal), the
# swim stress in the outputs (sigma_xx + sigma_yy lower by the swim pressure, negative), and
# refused for ABP without rotational diffusion
"$V" run "${C[@]}" "${AOUP[@]}" --set run.steps=400 --from "$P" --out "$D/pas" || fail "aoup passive"
"$V" run "${C[@]}" "${AOUP[@]}" --set active.stress=swim --set run.steps=400 --from "$P" --out "$D/swim" || fail "aoup swim"
python3 - "$D/pas/timeseries.csv" "$D/swim/timeseries.csv" <<'EOF' || fail "swim stress outputs"
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
assert len(a) == len(b) > 2
for r, q in zip(a, b):
    assert r["energy"] == q["energy"] and r["t1_events"] == q["t1_events"], (r, q)
    d = float(q["sigma_xx"]) + float(q["sigma_yy"]) - float(r["sigma_xx"]) - float(r["sigma_yy"])
    assert d < 0, d
EOF
expect_status 2 "$V" run "${C[@]}" --set active.model=abp --set active.v0=0.1 --set active.Dr=0 \
    --set active.stress=swim --set run.steps=10 --from "$P" --out "$D/bad2"
grep -q "active.stress = swim with active.model = abp needs active.Dr > 0" "$D/err" || { cat "$D/err"; fail "message for swim without Dr"; }

echo "$NAME: ok"
