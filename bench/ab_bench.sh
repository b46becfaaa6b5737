#!/usr/bin/env bash
# Compare two builds of vmr_bench (or one binary under two environments) on
# this machine: single repetitions of each, interleaved, so that the VM's
# drift over minutes (20-40 % here) hits both alike; prints the median of the
# per-round ratios NEW/BASE with its quartiles, and each side's median.
#
# usage: bench/ab_bench.sh BASE NEW [ROUNDS=11] [N=100] [CPU=1] [BENCH ARGS...]
#   BASE, NEW: commands (a vmr_bench binary, or a wrapper script that sets
#   e.g. VMR_SIMD=generic); CPU: the core to pin both to (taskset), because
#   the two vCPUs of the project's VM run at different speeds. BENCH ARGS go
#   to every run of both (e.g. --state FILE --noise 2: a large prepared
#   tissue, timed with today's noise).
set -eu
B=$1; C=$2; R=${3:-11}; N=${4:-100}; CPU=${5:-1}
shift $(( $# < 5 ? $# : 5 ))
args=("$@")
pin() { if command -v taskset >/dev/null; then taskset -c "$CPU" "$@"; else "$@"; fi; }
one() { pin "$1" --reps 1 --warmup 500 ${args[@]+"${args[@]}"} "$N" | tail -1 | awk '{print $5}'; }
. "$(dirname "$0")/ab_stats.sh"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
base() { one "$B"; }
new() { one "$C"; }
# the core's clock before and after, for cycles per vertex-step
clk=$(ab_tool vmr_clock "$C")
ghz() { if [ -n "$clk" ]; then pin "$clk" | awk '{print $1}'; fi; }
g0=$(ghz)
ab_rounds "$R" base new "$out"
echo "N=$N rounds=$R cpu=$CPU"
ab_summary "$out" "base" "new " "new/base"
if [ -n "$clk" ]; then
  g1=$(ghz)
  cut -d' ' -f2 "$out" | med | awk -v a="$g0" -v b="$g1" \
    '{printf "clock %s GHz before, %s after: new takes %.0f-%.0f cycles per vertex-step\n", a, b, \
      (a < b ? a : b) * 1e9 / $1, (a < b ? b : a) * 1e9 / $1}'
fi
