#!/usr/bin/env bash
# Threads against one thread on one tissue: single repetitions of
# `vmr_bench --threads 1` and `--threads K`, interleaved, both pinned to the
# same CPUs, so that the drift of the machine hits both alike; prints the
# median of the per-round ratios (K threads / 1 thread) with its quartiles,
# and each side's median (docs/performance.md "Both cores on one tissue").
#
# usage: bench/ab_threads.sh BENCH [ROUNDS=7] [N=6400] [CPUS=0,1] [K=2] [BENCH ARGS...]
#   BENCH: a vmr_bench binary or a wrapper (e.g. one setting VMR_SIMD=avx2);
#   BENCH ARGS go to every run (e.g. --state FILE to skip the minimisation,
#   --par-min 0 to run small tissues on threads too).
set -eu
B=$1; R=${2:-7}; N=${3:-6400}; CPUS=${4:-0,1}; K=${5:-2}
shift $(( $# < 5 ? $# : 5 ))
pin() { if command -v taskset >/dev/null; then taskset -c "$CPUS" "$@"; else "$@"; fi; }
one() { local k=$1; shift; pin "$B" --reps 1 --warmup 500 --threads "$k" "$@" "$N" | tail -1 | awk '{print $5}'; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for i in $(seq "$R"); do
  a=$(one 1 "$@"); b=$(one "$K" "$@")
  echo "$a $b" | awk '{printf "%s %s %.4f\n", $1, $2, $2 / $1}' | tee -a "$out"
done
med() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
q() { sort -g | awk -v f="$1" '{v[NR] = $1} END {print v[int(f * (NR - 1)) + 1]}'; }
echo "N=$N rounds=$R cpus=$CPUS threads=$K"
echo "1 thread   median $(cut -d' ' -f1 "$out" | med) vertex-steps/s"
echo "$K threads median $(cut -d' ' -f2 "$out" | med) vertex-steps/s"
echo "ratio $K/1 median $(cut -d' ' -f3 "$out" | med) (quartiles $(cut -d' ' -f3 "$out" | q 0.25) $(cut -d' ' -f3 "$out" | q 0.75))"
