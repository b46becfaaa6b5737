#!/usr/bin/env bash
# Sweep throughput: points per second with 1 and 2 local workers and with
# mpirun -np 2, REPS interleaved rounds (8 equal points of about 1 s).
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
once() { # command...: wall seconds of one sweep from the shared prepared states
  rm -rf "$T/o"; mkdir -p "$T/o"; cp -r "$T/warm/prepared" "$T/o/"
  local t0 t1
  t0=$(date +%s.%N)
  "$@" --out "$T/o" --quiet 2> "$T/err" || { cat "$T/err" >&2; exit 1; }
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# The three configurations take turns in every round, so that the speed of
# the VM, which drifts by 10-20 % over minutes, is shared by all of them; the
# speed-ups are the medians of the ratios within a round.
t1s=() t2s=() tms=() r2s=() rms=()
for r in $(seq 1 "$REPS"); do
  a=$(once "$V" sweep "$T/sw.ini" --workers 1)
  b=$(once "$V" sweep "$T/sw.ini" --workers 2)
  c=$(once mpirun -np 2 "$V" sweep "$T/sw.ini")
  t1s+=("$a"); t2s+=("$b"); tms+=("$c")
  r2s+=("$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", a / b }')")
  rms+=("$(awk -v a="$a" -v b="$c" 'BEGIN { printf "%.3f", a / b }')")
done
report() { # label, times...
  local label=$1; shift
  local m; m=$(printf '%s\n' "$@" | median)
  printf '%-16s median %.2f s  (%s)  points/s %.3f\n' "$label" "$m" "$*" "$(awk -v m="$m" 'BEGIN { print 8 / m }')"
}
report "1 worker" "${t1s[@]}"
report "2 workers" "${t2s[@]}"
report "mpirun -np 2" "${tms[@]}"
echo "speed-up, median of the rounds: 2 workers $(printf '%s\n' "${r2s[@]}" | median) (${r2s[*]}), mpirun -np 2 $(printf '%s\n' "${rms[@]}" | median) (${rms[*]})"
rm -rf "$T"
