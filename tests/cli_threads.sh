#!/usr/bin/env bash
# run.threads never changes a result (docs/performance.md "Both cores on one
# tissue"): a tissue at the threads' size threshold (1024 cells, 2048
# vertices), prepared and then sheared hot with T1s under rate and stress
# control on 1 and 2 threads, at the CPU's kernels and at avx2, writes
# byte-identical states, time series and tables; run.json's config_text (what
# reruns and resumes compare) is the same; a run resumed from its checkpoint
# on another thread count ends as the uninterrupted one.
set -u
V=$1; B=$2; NAME=cli_threads
. "$(dirname "$0")/clilib.sh"

COMMON=(--set tissue.N=1024 --set prepare.time_hot=1 --set prepare.max_iter=3000 --set prepare.allow_unconverged=1
        --set run.strain=0 --set run.steps=1200 --set run.output_every=100 --set dynamics.T=2e-3
        --set shear.rate=0.02 --set observe.from_strain=0 --quiet)
for t in 1 2; do
  "$V" prepare "${COMMON[@]}" --set run.threads=$t --out "$D/prep$t" || fail "prepare on $t threads"
done
cmp -s "$D/prep1/prepared.state" "$D/prep2/prepared.state" || fail "prepared states differ between 1 and 2 threads"
echo "ok   prepare: the same state on 1 and 2 threads"
P="$D/prep1/prepared.state"
cfg() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['config_text'])" "$1"; }
levels="native"
"$V" version | grep -q "kernels: avx512f\|kernels: avx2" && levels="native avx2"
for mode in rate stress; do
  for lv in $levels; do
    for t in 1 2; do
      if [ "$lv" = native ]; then
        "$V" run "${COMMON[@]}" --from "$P" --set shear.mode=$mode --set shear.stress=0.01 --set run.threads=$t \
          --out "$D/$mode-$lv-$t" || fail "$mode run on $t threads"
      else
        VMR_SIMD=$lv "$V" run "${COMMON[@]}" --from "$P" --set shear.mode=$mode --set shear.stress=0.01 \
          --set run.threads=$t --out "$D/$mode-$lv-$t" || fail "$mode run on $t threads at $lv"
      fi
    done
    ref="$D/$mode-native-1"
    t1=$(tail -1 "$ref/timeseries.csv" | cut -d, -f10)
    [ "${t1:-0}" -gt 0 ] || fail "$mode: no T1 in the run (t1_events=$t1)"
    for f in $(cd "$ref" && ls | grep -v '^run.json$'); do
      cmp -s "$ref/$f" "$D/$mode-$lv-2/$f" || fail "$mode at $lv: $f differs between 1 and 2 threads"
      cmp -s "$ref/$f" "$D/$mode-$lv-1/$f" || fail "$mode at $lv: $f differs from the native kernels"
    done
    [ "$(cfg "$ref/run.json")" = "$(cfg "$D/$mode-$lv-2/run.json")" ] || fail "$mode: config_text depends on run.threads"
    echo "ok   $mode at $lv: 1 and 2 threads identical ($t1 T1s)"
  done
done
# a checkpoint written on 2 threads, resumed on 3: the uninterrupted run's files
"$V" run "${COMMON[@]}" --from "$P" --set run.threads=2 --set run.steps=600 --out "$D/half" || fail "first half"
"$V" run "${COMMON[@]}" --from "$D/half/final.state" --set run.threads=3 --set run.steps=600 --out "$D/second" \
  || fail "second half"
"$V" run "${COMMON[@]}" --from "$P" --set run.threads=1 --set run.steps=1200 \
  --out "$D/whole" || fail "whole run"
cmp -s "$D/whole/final.state" "$D/second/final.state" || fail "600 steps on 2 threads + 600 on 3 differ from 1200 on 1"
echo "ok   split 2 + 3 threads = 1 thread"
expect_status 2 "$V" run "${COMMON[@]}" --from "$P" --set run.threads=-1 --out "$D/bad"
echo "$NAME: ok"
