#!/usr/bin/env bash
# Smoke test of the active-tissue driver (examples/active/run.sh): every part at --scale smoke
# (N = 16, a few short points) must produce its tables (a key column, classes with G_max, the
# model at T_eff) and plots, made by vmrheo alone; bad arguments are refused.
# Usage: cli_active_examples.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=$3
D=$(mktemp -d "$B/cli_active_examples.XXXXXX")
trap 'rm -rf "$D"' EXIT
fail() { echo "cli_active_examples: FAIL: $*"; exit 1; }
F="$S/examples/active/run.sh"
is_png() { head -c 8 "$1" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$'; }

bash "$F" nothing --vmrheo "$V" --out "$D" >"$D/log" 2>&1 && fail "part 'nothing' accepted"
bash "$F" all --scale huge --vmrheo "$V" --out "$D" >"$D/log" 2>&1 && fail "--scale huge accepted"
bash "$F" all --scale smoke --vmrheo "$V" --out "$D/out" --workers 2 >"$D/log" 2>&1 ||
    { tail -n 30 "$D/log"; fail "run.sh all (smoke) failed"; }
for f in abp_flow aoup_flow map_classes model_phase; do
    [ -s "$D/out/$f.svg" ] || fail "$f.svg missing"
    is_png "$D/out/$f.png" || fail "$f.png missing or not a PNG"
done
head -1 "$D/out/abp/sweep.csv" | grep -q ',active.v0$' || fail "abp/sweep.csv has no active.v0 column"
head -1 "$D/out/aoup/sweep.csv" | grep -q ',active.tau$' || fail "aoup/sweep.csv has no active.tau column"
[ "$(tail -n +2 "$D/out/abp/sweep.csv" | wc -l)" -eq 21 ] || fail "abp: 7 v0 x 3 rates expected"
[ "$(tail -n +2 "$D/out/map_sweep.csv" | wc -l)" -eq 63 ] || fail "map: 3 p0 x 7 v0 x 3 rates expected"
# one class row per (v0, p0) of the map, each with a label; T_eff = v0^2 / (6 Dr) = v0^2 / 3
[ "$(tail -n +2 "$D/out/map_classes.csv" | wc -l)" -eq 21 ] || fail "map_classes: 21 rows expected"
awk -F, 'NR > 1 && $16 == "" { exit 1 }' "$D/out/map_classes.csv" || fail "a class row without a label"
awk -F, 'NR > 1 && $1 == 0.3 { if ($3 < 0.0299 || $3 > 0.0301) bad = 1; n++ } END { exit bad || n != 3 }' \
    "$D/out/map_teff_model.csv" || fail "T_eff of v0 = 0.3 is not 0.03"
[ "$(tail -n +2 "$D/out/aoup_classes.csv" | wc -l)" -eq 5 ] || fail "aoup_classes: 5 rows expected"
[ "$(tail -n +2 "$D/out/hertaeg_classes.csv" | wc -l)" -eq 2 ] || fail "hertaeg_classes: 2 rows expected"
# aoup_stress: one stress-controlled curve per tau_p, pooled with its tau_p; teff: the relabelled
# tables (T = T_eff of the free vertex: v0 = 0.3 -> 0.03), the p0* bracket per v0, the overlay
[ "$(tail -n +2 "$D/out/aoup_stress/flowcurves.csv" | wc -l)" -eq 9 ] || fail "aoup_stress: 3 tau_p x 3 stresses expected"
head -1 "$D/out/aoup_stress/flowcurves.csv" | grep -q ',active.tau$' || fail "aoup_stress: no active.tau column"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $c["active.v0"] == 0.3 { if ($c["T"] < 0.0299 || $c["T"] > 0.0301) bad = 1; n++ }
    END { exit bad || n == 0 }' "$D/out/teff/abp_teff.csv" || fail "teff: T of v0 = 0.3 is not 0.03"
[ "$(tail -n +2 "$D/out/teff/pstar_bracket.csv" | wc -l)" -eq 7 ] || fail "pstar_bracket: 7 rows expected"
is_png "$D/out/teff/phase_overlay.png" || fail "teff/phase_overlay.png missing"
# --tables-only makes the same tables again without running anything
cp "$D/out/map_classes.csv" "$D/mc.csv"
bash "$F" map --scale smoke --tables-only --vmrheo "$V" --out "$D/out" >"$D/log2" 2>&1 || { tail "$D/log2"; fail "--tables-only"; }
cmp -s "$D/mc.csv" "$D/out/map_classes.csv" || fail "--tables-only changed map_classes.csv"
echo "cli_active_examples: all passed"
