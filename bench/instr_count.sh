#!/usr/bin/env bash
# Instructions per vertex-step of the step's kernels, counted by valgrind's
# callgrind (the VM has no hardware counters, and an instruction count does
# not drift with the host: it is the same on any x86-64 that runs the same
# kernels, so it carries over to a CPU we cannot time on, e.g. a Zen 3 for
# the AVX2 kernels).
#
# usage: bench/instr_count.sh BENCH [N=100] [STEPS=20000] [BENCH ARGS...]
#   BENCH: a vmr_bench binary or a wrapper script (e.g. one that sets
#   VMR_SIMD=avx2: valgrind does not run AVX-512 code). Runs BENCH twice,
#   STEPS and 2 STEPS steps without warm-up, and prints the difference per
#   vertex-step, so that the tissue's creation and minimisation drop out.
#   One line per function above 0.05 instructions per vertex-step, then the
#   total.
set -eu
B=$1; N=${2:-100}; S=${3:-20000}
shift $(( $# < 3 ? $# : 3 ))
args=("$@")
command -v valgrind >/dev/null || { echo "instr_count.sh: valgrind is not installed" >&2; exit 2; }
dir=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
count() { # steps -> per-function Ir table "name count"
  valgrind --tool=callgrind --trace-children=yes --callgrind-out-file="$dir/cg.$1.%p" "$B" --reps 1 --warmup 0 --steps "$1" \
    ${args[@]+"${args[@]}"} "$N" >"$dir/out.$1" 2>"$dir/err.$1" ||
    { echo "instr_count.sh: $B failed under valgrind:" >&2; tail -5 "$dir/err.$1" >&2; exit 1; }
  # a wrapper script execs the binary: keep the largest profile of the run
  callgrind_annotate --threshold=100 "$(ls -S "$dir"/cg."$1".* | head -1)" |
    awk '$1 ~ /^[0-9,]+$/ { for (i = 2; i < NF; i++) if ($i ~ /%\)$/) break
      n = $(i + 1); if (n !~ /:/) next; sub(/^[^:]*:/, "", n); c = $1; gsub(",", "", c); print n, c }'
}
count "$S" >"$dir/a"
count "$((2 * S))" >"$dir/b"
nv=$(tail -1 "$dir/out.$S" | awk '{print $2}')
awk -v vs="$((S * nv))" '
  NR == FNR { a[$1] = $2; next }
  { d = ($2 - a[$1]) / vs; if (d > 0.05 || d < -0.05) printf "%-40s %8.2f\n", $1, d; t += d }
  END { printf "%.2f\n", t > "'"$dir/total"'" }' "$dir/a" "$dir/b" | sort -k2 -n -r
printf "%-40s %8.2f   (N=%s, %s vertices)\n" "total per vertex-step" "$(cat "$dir/total")" "$N" "$nv"
