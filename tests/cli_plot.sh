#!/usr/bin/env bash
# CLI tests of `vmrheo plot`: PNG and SVG written (header, size), grouping,
# --where, --average, 1/COL, and exit status 2 with a message naming the
# column and the file for an unknown column, a non-number cell and bad options.
# Usage: cli_plot.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=$3
NAME=cli_plot
. "$(dirname "${BASH_SOURCE[0]}")/clilib.sh"
png_ok() { # BASE WIDTH HEIGHT: PNG signature and IHDR size, non-empty SVG
    [ -s "$1.png" ] && [ -s "$1.svg" ] || fail "$1: PNG or SVG missing"
    head -c 8 "$1.png" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$' || fail "$1.png: not a PNG"
    local wh
    wh=$(od -An -tu1 -j16 -N8 "$1.png" | awk '{ printf "%d %d", (($1*256+$2)*256+$3)*256+$4, (($5*256+$6)*256+$7)*256+$8 }')
    [ "$wh" = "$2 $3" ] || fail "$1.png: size $wh, want $2 $3"
    grep -q '<svg' "$1.svg" || fail "$1.svg: not an SVG"
}

# A small table in the shape of sweep.csv: two p0, two seeds, three rates, one NaN.
cat >"$D/t.csv" <<'CSV'
point,p0,seed,gdot,sigma,sigma_err,steady,reason
0,3.88,1,1e-4,0.002,0.0001,1,ok
1,3.88,1,1e-3,0.05,0.002,1,ok
2,3.88,1,1e-2,0.09,0.003,1,ok
3,3.88,2,1e-4,0.003,0.0001,1,ok
4,3.88,2,1e-3,0.06,0.002,1,ok
5,3.88,2,1e-2,nan,,0,drift
6,3.960,1,1e-4,0.001,0.0001,1,ok
7,3.960,1,1e-3,0.01,0.0005,1,ok
8,3.960,1,1e-2,0.05,0.001,1,ok
CSV
expect_status 0 "$V" plot "$D/t.csv" --x gdot --y sigma --group p0 --average --logx --logy --out "$D/a"
png_ok "$D/a" 800 600
grep -q '2 series' "$D/err" || fail "two groups expected: $(cat "$D/err")"
expect_status 0 "$V" plot "$D/t.csv" "$D/t.csv" --x 1/gdot --y sigma --yerr sigma_err \
    --where steady=1 --where p0=3.96 --label one --label two --style points --style lines \
    --width 640 --height 480 --title "t" --out "$D/b"
png_ok "$D/b" 640 480
grep -q '2 series, 6 points' "$D/err" || fail "--where 3.96 matches 3.960: $(cat "$D/err")"
expect_status 0 "$V" plot "$D/t.csv" --x gdot --y sigma,sigma_err --where p0=3.88,3.96 --sort --out "$D/c"
png_ok "$D/c" 800 600
expect_status 0 "$V" plot --help
grep -q -- '--group' "$D/out" || fail "help lacks --group"
"$V" --help | grep -q '^  plot ' || fail "vmrheo --help lacks plot"

# Errors: exit 2, no output files, a message naming the column and the file.
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y nosuch --out "$D/e1"
grep -q "no column 'nosuch'" "$D/err" && grep -q "t.csv" "$D/err" || fail "message: $(cat "$D/err")"
[ ! -e "$D/e1.png" ] || fail "a plot despite the error"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma --group nosuch --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" --x reason --y sigma --out "$D/e1"
grep -q "reason" "$D/err" || fail "non-number cell message: $(cat "$D/err")"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma
expect_status 2 "$V" plot "$D/t.csv" --y sigma --out "$D/e1"
expect_status 2 "$V" plot --x gdot --y sigma --out "$D/e1"
expect_status 2 "$V" plot "$D/nosuch.csv" --x gdot --y sigma --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma --bogus --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma --style wiggly --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" "$D/t.csv" --x gdot --y sigma --label one --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma --where p0=4.5 --out "$D/e1"
expect_status 2 "$V" plot "$D/t.csv" --x gdot --y sigma --width 5 --out "$D/e1"
[ ! -e "$D/e1.png" ] || fail "a plot despite the errors"
# Error bars in x (the measured rate of stress control): drawn (the SVG has
# more paths than without them), an unknown column is exit 2 naming it.
cat >"$D/s.csv" <<'CSV'
gdot,gdot_err,sigma,sigma_err
1e-3,5e-4,0.01,0.001
1e-2,3e-2,0.02,0.001
1e-1,1e-2,0.05,0.002
CSV
expect_status 0 "$V" plot "$D/s.csv" --x gdot --y sigma --yerr sigma_err --logx --logy --style points --out "$D/x0"
expect_status 0 "$V" plot "$D/s.csv" --x gdot --xerr gdot_err --y sigma --yerr sigma_err --logx --logy \
    --style points --legend outside --out "$D/x1"
png_ok "$D/x1" 800 600
[ "$(grep -o '<path' "$D/x1.svg" | wc -l)" -gt "$(grep -o '<path' "$D/x0.svg" | wc -l)" ] ||
    fail "--xerr drew no error bars"
expect_status 0 "$V" plot "$D/s.csv" --x 1/gdot --xerr gdot_err --y sigma --out "$D/x2"
expect_status 2 "$V" plot "$D/s.csv" --x gdot --xerr nosuch --y sigma --out "$D/e2"
grep -q "no column 'nosuch' (--xerr)" "$D/err" || fail "--xerr message: $(cat "$D/err")"
expect_status 2 "$V" plot "$D/s.csv" --x gdot --xerr 1/gdot_err --y sigma --out "$D/e2"
expect_status 2 "$V" plot "$D/s.csv" --x gdot --y sigma --legend middle --out "$D/e2"
[ ! -e "$D/e2.png" ] || fail "a plot despite the --xerr errors"

# A stress-controlled flow curve of a short run at N = 16 is noisy: its table
# says for every point whether the measured rate is precise (precise = 1 when
# gdot_err <= 0.2 |gdot|) instead of calling every steady point ok.
# (Fig. 2(c)'s configuration at the smoke scale of examples/paper/figure.sh.)
expect_status 0 "$V" flowcurve "$S/examples/paper/fig2cd_stress_control.ini" --set tissue.N=16 \
    --set flowcurve.points=3 --set flowcurve.point_steps=2000 --set flowcurve.min_blocks=4 --out "$D/fc"
head -n 1 "$D/fc/flowcurve.csv" | tr , '\n' | grep -qx precise || fail "flowcurve.csv has no column precise"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { e = $c["gdot_err"]; g = $c["gdot"]; if (g < 0) g = -g
      want = (e <= 0.2 * g) ? 1 : 0; if ($c["precise"] != want) bad++; if (want == 0) imp++ }
    END { exit !(NR == 4 && bad == 0 && imp >= 1) }' "$D/fc/flowcurve.csv" ||
    fail "precise does not follow gdot_err/gdot <= 0.2, or no imprecise point: $(cat "$D/fc/flowcurve.csv")"
grep -q 'imprecise' "$D/err" || fail "no imprecise point reported: $(cat "$D/err")"
png_ok "$D/fc/flowcurve_sigma" 800 600
echo "cli_plot: ok"
