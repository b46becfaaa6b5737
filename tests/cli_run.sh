#!/usr/bin/env bash
# CLI behaviour of `vmrheo run`, `prepare` and `config`: outputs, exit codes,
# messages naming the key, reproducibility and --from.
# usage: cli_run.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1; B=$2; S=$3
T=$(mktemp -d "$B/testtmp_cli_run.XXXXXX")
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

SHORT=(--set tissue.N=36 --set prepare.time_hot=5 --set run.strain=0 --set run.steps=400 --set run.output_every=50 --quiet)

# a short run with the defaults otherwise
"$V" run "${SHORT[@]}" --out "$T/a" ; rc=$?
check "run exits 0" "[ $rc -eq 0 ]"
for f in timeseries.csv run.json final.state prepared.state; do
  check "run writes $f" "[ -s '$T/a/$f' ]"
done
check "no partial file left" "[ ! -e '$T/a/timeseries.csv.partial' ]"
check "timeseries header" "head -1 '$T/a/timeseries.csv' | grep -q '^step,time,strain,shear_rate,sigma_xy,sigma_xx,sigma_yy,energy,mean_shape_index,t1_events'"
check "timeseries has 9 rows" "[ \$(wc -l < '$T/a/timeseries.csv') -eq 10 ]"
check "run.json fields" "python3 -c \"import json,sys; d=json.load(open('$T/a/run.json')); assert d['stress_convention']=='paper'; assert d['config']['tissue']['N']==36; assert d['steps_per_second']>0; assert d['version']; assert d['seed']=='1'; assert d['steps']==400\""

# reproducibility: same seed identical, other seed different
"$V" run "${SHORT[@]}" --out "$T/b"
check "same seed: identical timeseries" "cmp -s '$T/a/timeseries.csv' '$T/b/timeseries.csv'"
check "same seed: identical final state" "cmp -s '$T/a/final.state' '$T/b/final.state'"
"$V" run "${SHORT[@]}" --set tissue.seed=2 --out "$T/c"
check "other seed: different timeseries" "! cmp -s '$T/a/timeseries.csv' '$T/c/timeseries.csv'"

# --from skips the preparation and starts from the saved state
"$V" run "${SHORT[@]}" --from "$T/a/prepared.state" --out "$T/d"; rc=$?
check "--from exits 0" "[ $rc -eq 0 ]"
check "--from: same dynamics as the prepared run" "cmp -s '$T/a/timeseries.csv' '$T/d/timeseries.csv'"
check "--from: no preparation" "[ ! -e '$T/d/prepared.state' ]"

# bad input: exit 2 and a message naming the key
expect2() { # name, expected text, args...
  local name=$1 text=$2; shift 2
  local out; out=$("$V" "$@" 2>&1 >/dev/null); local r=$?
  check "$name: exit 2" "[ $r -eq 2 ]"
  check "$name: message names '$text'" "echo \"\$out\" | grep -q -- '$text'"
}
expect2 "unknown key" "tissue.bogus" run --set tissue.bogus=1 --out "$T/x"
expect2 "not a number" "dynamics.T" run --set dynamics.T=abc --out "$T/x"
expect2 "NaN" "dynamics.dt" run --set dynamics.dt=nan --out "$T/x"
expect2 "out of range" "tissue.KA" run --set tissue.KA=-1 --out "$T/x"
expect2 "wrong enum" "shear.mode" run --set shear.mode=fast --out "$T/x"
expect2 "non-integer N" "tissue.N" run --set tissue.N=10.5 --out "$T/x"
expect2 "A0 list" "tissue.A0" run --set tissue.A0=0.8,-1 --out "$T/x"
expect2 "T1 threshold too large" "t1.threshold" run --set t1.threshold=0.5 --out "$T/x"
printf '[tissue]\nN = 100\n[dynamics]\ndt = 0.01\nbogus = 3\n' > "$T/bad.ini"
expect2 "config file: line and key" "bad.ini:5: unknown key .dynamics.bogus" run "$T/bad.ini" --out "$T/x"
printf '[tissue]\nthis line is broken\n' > "$T/bad2.ini"
expect2 "config syntax error" "bad2.ini:2" run "$T/bad2.ini" --out "$T/x"
expect2 "missing config file" "nope.ini" run "$T/nope.ini" --out "$T/x"
head -c 2000 "$T/a/final.state" > "$T/trunc.state"
expect2 "truncated --from" "truncated" run "${SHORT[@]}" --from "$T/trunc.state" --out "$T/x"
expect2 "unknown option" "--frobnicate" run --frobnicate
check "bad input leaves no output dir" "[ ! -e '$T/x' ]"

# config --defaults is complete and loads back
"$V" config --defaults > "$T/defaults.ini"
for k in N p0 KA KP A0 seed T_hot time_hot force_tol T dt threshold mode rate stress B convention steps strain output_every; do
  check "defaults list $k" "grep -q '^$k = ' '$T/defaults.ini'"
done
"$V" config "$T/defaults.ini" > "$T/defaults2.ini"
check "defaults round trip" "diff -q <(grep -v '^#' '$T/defaults.ini') <(grep -v '^#' '$T/defaults2.ini') >/dev/null"

# run.json records the invariant checks and the self-intersecting cells they saw
check "run.json checks" "python3 - '$T/a/run.json' <<'PY'
import json,sys
c=json.load(open(sys.argv[1]))['checks']
assert c['every'] > 0 and c['done'] >= 0 and c['with_self_intersecting_cells'] <= c['done'], c
assert c['self_intersecting_cells_max'] >= 0 and (c['first_self_intersecting_step'] is None) == (c['with_self_intersecting_cells'] == 0), c
PY"

# at T = 1e-2 bow-tie cells occur (docs/physics.md): counted, and a note is printed
"$V" run --from "$T/a/final.state" --set tissue.N=36 --set dynamics.T=1e-2 --set run.check_every=50 \
  --set run.steps=100000 --set run.strain=0 --set run.output_every=1000 --out "$T/bt" 2>"$T/bt.err"
check "self-intersecting cells counted" "python3 -c \"import json,sys; c=json.load(open(sys.argv[1]))['checks']; assert c['done'] == 2000 and c['with_self_intersecting_cells'] > 0 and 0 < c['first_self_intersecting_step'] <= 100000, c\" '$T/bt/run.json'"
check "self-intersecting cells noted" "grep -q 'invariant checks saw self-intersecting cells' '$T/bt.err'"

# virial convention is recorded and doubles the shear stress of the same state
"$V" run "${SHORT[@]}" --from "$T/a/prepared.state" --set stress.convention=virial --out "$T/e"
check "virial recorded in run.json" "grep -q '\"stress_convention\":[[:space:]]*\"virial\"' '$T/e/run.json'"
check "virial sigma_xy = 2 x paper" "python3 - '$T/a/timeseries.csv' '$T/e/timeseries.csv' <<'PY'
import csv,sys
a=list(csv.DictReader(open(sys.argv[1]))); b=list(csv.DictReader(open(sys.argv[2])))
assert len(a)==len(b)
for x,y in zip(a,b):
    p,v=float(x['sigma_xy']),float(y['sigma_xy'])
    assert abs(v-2*p) <= 1e-8*abs(v)+1e-12, (p,v)
PY"

# progress line on a terminal (script(1) gives the run a pseudo-terminal), none with --quiet
if command -v script >/dev/null; then
  script -qec "'$V' run --set tissue.N=36 --set prepare.time_hot=5 --set run.strain=0 --set run.steps=300000 --set run.progress_every=0.05 --out '$T/tty'" /dev/null > "$T/tty.txt" 2>&1
  check "progress line on a terminal" "grep -q 'steps/s' '$T/tty.txt' && grep -q 'ETA' '$T/tty.txt' && grep -q 'step [0-9]*/300000' '$T/tty.txt'"
  script -qec "'$V' run --set tissue.N=36 --set prepare.time_hot=5 --set run.strain=0 --set run.steps=3000 --quiet --out '$T/tty2'" /dev/null > "$T/tty2.txt" 2>&1
  check "no progress line with --quiet" "! grep -q 'steps/s' '$T/tty2.txt'"
fi

rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_run: all passed" || echo "cli_run: FAILED"
exit $fail
