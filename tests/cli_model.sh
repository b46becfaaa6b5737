#!/usr/bin/env bash
# CLI tests of `vmrheo model` and `vmrheo fit`: output formats, exit status 2
# on bad input, and data -> fit -> prediction in two commands.
# Usage: cli_model.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
NAME=cli_model
. "$(dirname "${BASH_SOURCE[0]}")/clilib.sh"

# flowcurve: CSV header, increasing sigma, class line, plots
expect_status 0 "$V" model flowcurve --p0 3.9 --points 50 --out "$D/fc.csv"
grep -Eq '^class=(DST|CST|Newtonian) G_max=' "$D/out" || fail "no class line: $(cat "$D/out")"
grep -q '^class=DST G_max=inf$' "$D/out" || fail "p0 = 3.9 should be DST: $(cat "$D/out")"
head -n 1 "$D/fc.csv" | grep -q 'sigma,gdot,eta,f' || fail "flowcurve header"
[ "$(($(wc -l <"$D/fc.csv") - 1))" -eq 50 ] || fail "flowcurve rows"
awk -F, 'NR > 2 && $1 <= prev { exit 1 } NR > 1 { prev = $1 }' "$D/fc.csv" || fail "sigma not increasing"
[ -s "$D/fc.png" ] && [ -s "$D/fc.svg" ] || fail "flowcurve plots missing"
head -c 8 "$D/fc.png" | od -An -tx1 | grep -q '89 50 4e 47' || fail "not a PNG"

# the paper's Fig. 4(a) statements through the CLI
F4="--set model.sigma_star=0.008 --set model.delta=1 --set model.pstar=3.96"
for p in 3.85 3.90; do
    expect_status 0 "$V" model flowcurve --p0 $p $F4 --no-plot --out "$D/a.csv"
    grep -q '^class=DST' "$D/out" || fail "Fig. 4(a) p0 = $p not DST"
done
expect_status 0 "$V" model flowcurve --p0 3.97 $F4 --no-plot --out "$D/a.csv"
grep -q '^class=DST' "$D/out" && fail "Fig. 4(a) p0 = 3.97 still DST"
[ ! -e "$D/a.png" ] || fail "--no-plot wrote a plot"

# several curves in one call
expect_status 0 "$V" model flowcurve --p0 3.85,3.95,4.0 --T 2e-4 --no-plot --out "$D/m.csv"
[ "$(grep -c 'class=' "$D/out")" -eq 3 ] || fail "one class line per curve"

# bad input: exit status 2 with a message naming the key
expect_status 2 "$V" model flowcurve --p0 3.9 --set model.bogus=1 --out "$D/x.csv"
grep -q bogus "$D/err" || fail "message does not name the key"
expect_status 2 "$V" model flowcurve --p0 3.9 --set model.delta=abc --out "$D/x.csv"
grep -q 'model.delta' "$D/err" || fail "message does not name model.delta"
expect_status 2 "$V" model flowcurve --p0 3.9 --set model.delta=nan --out "$D/x.csv"
expect_status 2 "$V" model flowcurve --p0 3.9 --set model.beta=-1 --out "$D/x.csv"
expect_status 2 "$V" model flowcurve --p0 abc --out "$D/x.csv"
expect_status 2 "$V" model flowcurve --out "$D/x.csv"
expect_status 2 "$V" model flowcurve --p0 3.9 --frobnicate
grep -q "^vmrheo model flowcurve: error: unknown option '--frobnicate'" "$D/err" ||
  fail "unknown option message: $(cat "$D/err")"
expect_status 2 "$V" model flowcurve --p0
grep -q "^vmrheo model flowcurve: error: option --p0 needs a value" "$D/err" ||
  fail "missing value message: $(cat "$D/err")"
expect_status 2 "$V" model flowcurve --p0 3.9 stray
grep -q "^vmrheo model flowcurve: error: unknown option or argument 'stray'" "$D/err" ||
  fail "stray argument message: $(cat "$D/err")"
expect_status 2 "$V" model nosuchcommand
printf '[model]\ndelta = -2\n' >"$D/bad.ini"
expect_status 2 "$V" model flowcurve --p0 3.9 --params "$D/bad.ini" --out "$D/x.csv"
grep -q 'bad.ini:2' "$D/err" || fail "INI error does not name file and line"
expect_status 2 "$V" model flowcurve --p0 3.9 --params "$D/missing.ini" --out "$D/x.csv"

# help lists every option
expect_status 0 "$V" model flowcurve --help
for o in --p0 --T --sigma-min --sigma-max --points --params --set --out --no-plot; do
    grep -q -- "$o" "$D/out" || fail "flowcurve --help lacks $o"
done
for c in ratecurve dst phase tc params; do expect_status 0 "$V" model $c --help; done
expect_status 0 "$V" fit --help

# other model commands
expect_status 0 "$V" model ratecurve --p0 3.9 $F4 --points 40 --out "$D/rc.csv"
head -n 1 "$D/rc.csv" | grep -q '^gdot,sigma_up,sigma_down,n_sol' || fail "ratecurve header"
grep -q 'n_turn=2' "$D/out" || fail "ratecurve turning points"
expect_status 0 "$V" model dst $F4 --points 20 --out "$D/dst.csv"
grep -Eq '^p0_c=3\.9[3-5]' "$D/out" || fail "p0_c: $(cat "$D/out")"
[ -s "$D/dst_jump.png" ] || fail "dst jump plot"
expect_status 0 "$V" model phase --nT 30 --np0 30 --out "$D/ph.csv"
head -n 1 "$D/ph.csv" | grep -q 'T,p0,G_max,class' || fail "phase header"
[ "$(($(wc -l <"$D/ph.csv") - 1))" -eq 900 ] || fail "phase rows"
grep -q '^Tc=0.030' "$D/out" || fail "Tc: $(cat "$D/out")"
[ -s "$D/ph_boundaries.csv" ] && [ -s "$D/ph.png" ] && [ -s "$D/ph.svg" ] || fail "phase outputs"
expect_status 0 "$V" model tc
grep -q '^Tc=0.030' "$D/out" || fail "model tc"

# data -> fit -> prediction: synthetic pure solid-branch curves at 4 T
for T in 1e-6 1e-5 1e-4 1e-3; do
    for p in 3.70 3.74 3.78 3.82; do
        "$V" model ratecurve --p0 $p --T $T --gdot-min 1e-4 --gdot-max 1 --points 12 \
            --no-plot --out "$D/r_${p}_$T.csv" >/dev/null || fail "ratecurve for data"
    done
done
{
    echo "control,sigma,sigma_err,gdot,gdot_err,eta,strain,steady,p0,T,seed"
    for f in "$D"/r_*.csv; do
        awk -F, 'NR > 1 { printf "rate,%s,,%s,,%g,10,1,%s,%s,1\n", $2, $1, $2 / $1, $(NF-1), $NF }' "$f"
    done
} >"$D/sweep.csv"
expect_status 0 "$V" fit hb "$D/sweep.csv" --out "$D/params.ini" --no-plot
grep -q '^\[model\]' "$D/params.ini" || fail "params.ini has no [model]"
grep -Eq '^C = 0\.5(19|20)' "$D/params.ini" || fail "fitted C: $(grep '^C ' "$D/params.ini")"
grep -Eq '^c = 4\.0(59|60)' "$D/params.ini" || fail "fitted c: $(grep '^c ' "$D/params.ini")"
[ -s "$D/params_hb.csv" ] && [ -s "$D/params_pstar.csv" ] || fail "hb tables"
# fit all on solid-branch rate curves: no liquid branch and no stress control in
# them, so those steps are skipped with a warning and the Herschel-Bulkley step
# still gives its constants
expect_status 0 "$V" fit all "$D/sweep.csv" --out "$D/all.ini" --no-plot
grep -q "^vmrheo fit all: warning: step 'liquid' skipped" "$D/err" && grep -q "step 'fstar' skipped" "$D/err" || fail "fit all warnings: $(cat "$D/err")"
grep -Eq '^C = 0\.5(19|20)' "$D/all.ini" || fail "fit all: C: $(grep '^C ' "$D/all.ini")"
grep -Eq '^A = 0\.0700*(0|7)?$' "$D/all.ini" || fail "fit all: A should keep its default: $(grep '^A ' "$D/all.ini")"
expect_status 0 "$V" model flowcurve --p0 3.9 --params "$D/params.ini" --no-plot --out "$D/pred.csv"
grep -q '^class=' "$D/out" || fail "prediction from fitted parameters"
# a file without p0/T columns needs --p0/--T
printf 'sigma,gdot\n0.1,0.001\n0.12,0.01\n0.15,0.1\n0.2,1\n0.3,10\n' >"$D/one.csv"
expect_status 2 "$V" fit hb "$D/one.csv" --out "$D/one.ini"
grep -q "^vmrheo fit hb: error: .*no column 'p0'; give --p0" "$D/err" || fail "missing p0 column message: $(cat "$D/err")"
expect_status 0 "$V" fit hb "$D/one.csv" --p0 3.7 --T 0 --out "$D/one.ini" --no-plot
# --flowcurves takes the files up to the next option; a file after it is an input again
expect_status 2 "$V" fit tau "$D/one.csv" --flowcurves "$D/one.csv" "$D/one.csv" --no-plot "$D/one.csv" --out "$D/t.ini"
grep -q "^vmrheo fit tau: error: exactly one input file expected" "$D/err" || fail "--flowcurves list: $(cat "$D/err")"
printf 'sigma,gdot\n0.1,oops\n' >"$D/bad.csv"
expect_status 2 "$V" fit hb "$D/bad.csv" --p0 3.7 --T 0 --out "$D/x.ini"
grep -q 'bad.csv:2' "$D/err" || fail "bad cell message: $(cat "$D/err")"
# classify: the model's own stress-controlled curves, read back as data, get
# the model's classes; a rate table with a 20-fold jump is DST, a linear one
# Newtonian-like; bad thresholds and tables are refused with exit 2
for pc in "3.88 DST" "4.0 Newtonian"; do
  set -- $pc
  expect_status 0 "$V" model flowcurve --p0 "$1" --no-plot --out "$D/m$1.csv"
  expect_status 0 "$V" fit classify "$D/m$1.csv" --control stress --out "$D/c$1.csv"
  grep -q "stress: $2," "$D/out" || fail "classify p0 $1: want $2: $(cat "$D/out")"
  grep -q ",stress,.*,$2,0," "$D/c$1.csv" || fail "classify table p0 $1: $(cat "$D/c$1.csv")"
done
printf 'p0,T,gdot,sigma,seed\n3.9,2e-4,1e-4,1e-4,1\n3.9,2e-4,1e-4,1.2e-4,2\n3.9,2e-4,3.16e-4,4e-3,1\n3.9,2e-4,3.16e-4,4.4e-3,2\n3.9,2e-4,1e-3,1e-2,1\n4.1,2e-4,1e-4,1e-4,1\n4.1,2e-4,1e-3,1e-3,1\n' >"$D/rates.csv"
expect_status 0 "$V" fit classify "$D/rates.csv" --out "$D/rc.csv"
grep -q '^3.9,0.0002,rate,3,.*,DST,' "$D/rc.csv" && grep -q '^4.1,0.0002,rate,2,.*,Newtonian,' "$D/rc.csv" ||
  fail "classify rates: $(cat "$D/rc.csv")"
expect_status 0 "$V" fit classify "$D/rates.csv" --dst-slope 20 --out "$D/rc2.csv"
grep -q '^3.9,0.0002,rate,3,.*,CST,' "$D/rc2.csv" || fail "classify --dst-slope 20: $(cat "$D/rc2.csv")"
# --name=VALUE as well as --name VALUE
expect_status 0 "$V" fit classify "$D/rates.csv" --dst-slope=20 --out="$D/rc3.csv"
cmp -s "$D/rc2.csv" "$D/rc3.csv" || fail "--name=VALUE differs from --name VALUE"
cp "$D/rc.csv" "$D/rc.keep"
expect_status 2 "$V" fit classify "$D/rates.csv" --dst-slope 1.1 --out "$D/rc.csv"
grep -q -- '--dst-slope' "$D/err" || fail "bad --dst-slope message: $(cat "$D/err")"
cmp -s "$D/rc.csv" "$D/rc.keep" || fail "a refused classify changed its earlier output"
printf 'p0,T,gdot,sigma\n3.9,2e-4,1e-4,1e-4\n' >"$D/single.csv"
expect_status 2 "$V" fit classify "$D/single.csv" --out "$D/s.csv"
grep -q 'at least 2' "$D/err" || fail "single-point classify message: $(cat "$D/err")"
echo "cli_model: ok"
