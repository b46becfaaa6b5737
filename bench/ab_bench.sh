#!/usr/bin/env bash
# Compare two builds of vmr_bench (or one binary under two environments) on
# this machine: single repetitions of each, interleaved, so that the VM's
# drift over minutes (20-40 % here) hits both alike; prints the median of the
# per-round ratios NEW/BASE with its quartiles, and each side's median.
#
# usage: bench/ab_bench.sh BASE NEW [ROUNDS=11] [N=100] [CPU=1]
#   BASE, NEW: commands (a vmr_bench binary, or a wrapper script that sets
#   e.g. VMR_SIMD=generic); CPU: the core to pin both to (taskset), because
#   the two vCPUs of the project's VM run at different speeds.
set -eu
B=$1; C=$2; R=${3:-11}; N=${4:-100}; CPU=${5:-1}
pin() { if command -v taskset >/dev/null; then taskset -c "$CPU" "$@"; else "$@"; fi; }
one() { pin "$1" --reps 1 --warmup 500 "$N" | tail -1 | awk '{print $5}'; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for i in $(seq "$R"); do
  a=$(one "$B"); b=$(one "$C")
  echo "$a $b" | awk '{printf "%s %s %.4f\n", $1, $2, $2 / $1}' | tee -a "$out"
done
med() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
q() { sort -g | awk -v f="$1" '{v[NR] = $1} END {print v[int(f * (NR - 1)) + 1]}'; }
echo "N=$N rounds=$R cpu=$CPU"
echo "base median $(cut -d' ' -f1 "$out" | med) vertex-steps/s"
echo "new  median $(cut -d' ' -f2 "$out" | med) vertex-steps/s"
echo "ratio new/base median $(cut -d' ' -f3 "$out" | med) (quartiles $(cut -d' ' -f3 "$out" | q 0.25) $(cut -d' ' -f3 "$out" | q 0.75))"
