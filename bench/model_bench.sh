#!/usr/bin/env bash
# Constitutive model speed: `vmrheo model phase` on its default 200 x 200 (T, p0)
# grid with both boundaries, median wall and CPU seconds of REPS runs (no plots,
# so that the number is the model's, not PLplot's; then once with the plots).
# usage: bench/model_bench.sh [VMRHEO] [REPS]
set -eu
V=${1:-build/vmrheo}; REPS=${2:-5}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
walls=() cpus=()
for r in $(seq 1 "$REPS"); do
  /usr/bin/time -f "%e %U %S" -o "$T/t" "$V" model phase --out "$T/ph.csv" --no-plot > /dev/null
  read -r w u s < "$T/t"; walls+=("$w"); cpus+=("$(awk -v u="$u" -v s="$s" "BEGIN{print u + s}")")
done
echo "model phase 200x200, no plots: median wall $(printf '%s\n' "${walls[@]}" | median) s, median CPU $(printf '%s\n' "${cpus[@]}" | median) s  (wall: ${walls[*]})"
/usr/bin/time -f "%e" -o "$T/t" "$V" model phase --out "$T/ph.csv" > /dev/null
echo "with the PNG and SVG plots: wall $(cat "$T/t") s"
