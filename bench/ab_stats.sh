# Shared by bench/ab_bench.sh and bench/ab_threads.sh (sourced): the
# interleaved rounds of two contenders and the median and quartiles of
# their per-round ratios.
#   ab_rounds R FUN_A FUN_B OUT: R rounds, each "a b b/a" appended to OUT
#   med, q F: median and F-quantile of the numbers on stdin
med() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
q() { sort -g | awk -v f="$1" '{v[NR] = $1} END {print v[int(f * (NR - 1)) + 1]}'; }
ab_rounds() {
  local r=$1 fa=$2 fb=$3 out=$4 i a b
  for i in $(seq "$r"); do
    a=$($fa); b=$($fb)
    echo "$a $b" | awk '{printf "%s %s %.4f\n", $1, $2, $2 / $1}' | tee -a "$out"
  done
}
# ab_summary OUT LABEL_A LABEL_B RATIO_LABEL: the medians and the ratio line
ab_summary() {
  echo "$2 median $(cut -d' ' -f1 "$1" | med) vertex-steps/s"
  echo "$3 median $(cut -d' ' -f2 "$1" | med) vertex-steps/s"
  echo "ratio $4 median $(cut -d' ' -f3 "$1" | med) (quartiles $(cut -d' ' -f3 "$1" | q 0.25) $(cut -d' ' -f3 "$1" | q 0.75))"
}
# ab_tool NAME BENCH: the path of the benchmark tool NAME (vmr_clock,
# vmr_core_latency) beside the binary BENCH, or in the build/ beside bench/,
# or on PATH; empty when there is none
ab_tool() {
  local d
  for d in "$(dirname "$2")" "$(dirname "${BASH_SOURCE[0]}")/../build"; do
    if [ -x "$d/$1" ]; then echo "$d/$1"; return; fi
  done
  command -v "$1" || true
}
