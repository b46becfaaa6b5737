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
. "$(dirname "$0")/ab_stats.sh"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
args=("$@")
one_thread() { one 1 ${args[@]+"${args[@]}"}; }
k_threads() { one "$K" ${args[@]+"${args[@]}"}; }
# how far apart the host has put the CPUs decides what threads gain
# (docs/performance.md): the round trip of a cache line, before and after
lat=$(ab_tool vmr_core_latency "$B")
latency() { if [ -n "$lat" ]; then "$lat" "${CPUS%%,*}" "${CPUS##*,}" | tail -1; fi; }
l0=$(latency)
ab_rounds "$R" one_thread k_threads "$out"
echo "N=$N rounds=$R cpus=$CPUS threads=$K"
[ -n "$lat" ] && echo "CPU placement: before: $l0; after: $(latency)"
ab_summary "$out" "1 thread  " "$K threads" "$K/1"
