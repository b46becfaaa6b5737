#!/usr/bin/env bash
# Every SIMD level of the hot kernels gives the same bits: a sheared thermal
# run with T1s, under rate and under stress control, forced to each level the
# CPU has (VMR_SIMD), ends in byte-identical states and time series.
set -u
V=$1; B=$2; NAME=cli_simd
. "$(dirname "$0")/clilib.sh"

native=$("$V" version | sed -n 's/.*(kernels: \(.*\))/\1/p')
case "$native" in avx512f) levels="generic avx2 avx512f";; avx2) levels="generic avx2";; generic) levels="generic";;
  *) fail "vmrheo version does not name the kernels: $("$V" version)";; esac
echo "this CPU runs $native; comparing $levels"

COMMON=(--set tissue.N=100 --set prepare.time_hot=2 --set prepare.max_iter=20000 --set run.strain=0
        --set run.steps=6000 --set run.output_every=100 --set dynamics.T=2e-3 --set shear.rate=0.02 --quiet)
"$V" prepare "${COMMON[@]}" --out "$D/prep" || fail "prepare"
# rate and stress control with the default noise (version 2), and rate control
# with noise version 1 (dynamics.noise = 1, docs/physics.md "Thermal noise")
for mode in rate stress rate_noise1; do
  extra=(); [ "$mode" = rate_noise1 ] && extra=(--set dynamics.noise=1)
  for lv in $levels; do
    VMR_SIMD=$lv "$V" run "${COMMON[@]}" --from "$D/prep/prepared.state" --set shear.mode=${mode%_noise1} \
      --set shear.stress=0.01 "${extra[@]}" --out "$D/$mode-$lv" || fail "$mode run at $lv"
    grep -q "\"simd\":[[:space:]]*\"$lv\"" "$D/$mode-$lv/run.json" || fail "$mode: run.json does not record simd $lv"
  done
  t1=$(tail -1 "$D/$mode-generic/timeseries.csv" | cut -d, -f10)
  [ "${t1:-0}" -gt 0 ] || fail "$mode: no T1 in the run, so the topology path is untested (t1_events=$t1)"
  for lv in $levels; do
    cmp -s "$D/$mode-generic/final.state" "$D/$mode-$lv/final.state" || fail "$mode: final state at $lv differs from generic"
    cmp -s "$D/$mode-generic/timeseries.csv" "$D/$mode-$lv/timeseries.csv" || fail "$mode: time series at $lv differs from generic"
  done
  echo "ok   $mode: $levels identical ($t1 T1s)"
done
# an odd N: nv = 2N is not a multiple of 4, so the vertex loop's 4-lane
# kernel (src/force_area_perimeter.c) ends in its scalar tail
"$V" prepare "${COMMON[@]}" --set tissue.N=99 --out "$D/prep99" || fail "prepare N=99"
for lv in $levels; do
  VMR_SIMD=$lv "$V" run "${COMMON[@]}" --set tissue.N=99 --set run.steps=2000 --from "$D/prep99/prepared.state" \
    --out "$D/n99-$lv" || fail "N=99 run at $lv"
  cmp -s "$D/n99-generic/final.state" "$D/n99-$lv/final.state" || fail "N=99: final state at $lv differs from generic"
done
echo "ok   N=99 (a vertex count not a multiple of 4): $levels identical"
grep -q '"noise":[[:space:]]*1' "$D/rate_noise1-generic/run.json" || fail "run.json does not record dynamics.noise = 1"
grep -q '"noise":[[:space:]]*2' "$D/rate-generic/run.json" || fail "run.json does not record the default dynamics.noise = 2"
cmp -s "$D/rate-generic/final.state" "$D/rate_noise1-generic/final.state" && fail "noise versions 1 and 2 gave the same run"
echo "ok   noise versions 1 and 2 differ, each recorded in run.json"
# a level the request cannot raise: VMR_SIMD only lowers
VMR_SIMD=bogus "$V" version | grep -q "(kernels: $native)" || fail "VMR_SIMD=bogus changed the level"
echo "ok   unknown VMR_SIMD leaves the level"
echo "$NAME: ok"
