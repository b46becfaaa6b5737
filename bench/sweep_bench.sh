#!/usr/bin/env bash
# Sweep throughput: points per second with 1 and 2 local workers and with
# mpirun -np 2, median of REPS runs each (8 equal points of about 1 s).
# usage: bench/sweep_bench.sh [VMRHEO] [REPS]
set -eu
V=${1:-build/vmrheo}; REPS=${2:-3}
T=$(mktemp -d)
cat > "$T/sw.ini" <<INI
[tissue]
N = 100
[prepare]
time_hot = 5
max_iter = 20000
[sweep]
seeds = 1, 2, 3, 4, 5, 6, 7, 8
values = 0.003
[flowcurve]
point_strain = 5
transient_strain = 1
INI
# prepared states are shared by every configuration below
"$V" sweep "$T/sw.ini" --set flowcurve.point_strain=0.01 --set flowcurve.transient_strain=0 --out "$T/warm" --quiet || true
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
run() { # label, command...
  local label=$1; shift
  local ts=()
  for r in $(seq 1 "$REPS"); do
    rm -rf "$T/o"; mkdir -p "$T/o"; cp -r "$T/warm/prepared" "$T/o/"
    local t0=$(date +%s.%N)
    "$@" --out "$T/o" --quiet
    local t1=$(date +%s.%N)
    ts+=("$(echo "$t1 - $t0" | bc -l)")
  done
  local m=$(printf '%s\n' "${ts[@]}" | median)
  printf '%-16s median %.2f s  (%s)  points/s %.3f\n' "$label" "$m" "${ts[*]}" "$(echo "8 / $m" | bc -l)"
}
run "1 worker" "$V" sweep "$T/sw.ini" --workers 1
run "2 workers" "$V" sweep "$T/sw.ini" --workers 2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run "mpirun -np 2" mpirun -np 2 "$V" sweep "$T/sw.ini"
rm -rf "$T"
