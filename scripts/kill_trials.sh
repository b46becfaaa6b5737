#!/usr/bin/env bash
# A longer kill campaign than ctest's cli_kill_trials: ROUNDS rounds of
# tests/cli_kill_trials.sh, each with its own seed, RUNS run trials and
# SWEEPS sweep trials (SIGKILL at random moments, resume, byte-for-byte
# comparison with the uninterrupted run). Prints each round's summary and the
# totals; exits non-zero when any round fails.
#
#   scripts/kill_trials.sh [-b BUILD_DIR] [-n ROUNDS] [-r RUNS] [-s SWEEPS] [-S FIRST_SEED]
#   defaults: build, 10 rounds, 50 runs, 10 sweeps, seed 1  (about 3 min on 2 cores)
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build" rounds=10 runs=50 sweeps=10 seed=1
while getopts "b:n:r:s:S:h" o; do
  case $o in
    b) build=$(cd "$OPTARG" && pwd) ;; n) rounds=$OPTARG ;; r) runs=$OPTARG ;;
    s) sweeps=$OPTARG ;; S) seed=$OPTARG ;;
    *) sed -n '2,10p' "$0"; exit 2 ;;
  esac
done
V="$build/vmrheo"
[ -x "$V" ] || { echo "no $V: build first (cmake --build $build)"; exit 2; }
failed=0 kills=0 trials=0
for r in $(seq 0 $((rounds - 1))); do
  s=$((seed + r))
  log=$(VMR_KILL_RUNS=$runs VMR_KILL_SWEEPS=$sweeps VMR_KILL_SEED=$s bash "$here/tests/cli_kill_trials.sh" "$V" "$build" "$here" 2>&1)
  rc=$?
  echo "== round $((r + 1))/$rounds, seed $s: exit $rc"
  echo "$log" | grep -v '^ok ' | sed 's/^/   /'
  k=$(echo "$log" | sed -n 's/^kill trials: \([0-9]*\) SIGKILLs, \([0-9]*\) trials.*/\1 \2/p')
  if [ -n "$k" ]; then kills=$((kills + ${k% *})); trials=$((trials + ${k#* })); else rc=1; fi
  [ $rc -eq 0 ] || failed=$((failed + 1))
done
echo "total: $rounds rounds, $trials trials, $kills SIGKILLs, $failed failed rounds"
[ $failed -eq 0 ]
