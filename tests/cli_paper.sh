#!/usr/bin/env bash
# Smoke test of the paper's figure driver (examples/paper/figure.sh): figures 1,
# 5 and 6 at --scale smoke (N = 16, a few short points) must produce their CSV
# tables and PNG/SVG plots, made by vmrheo alone; a bad figure number is refused.
# Usage: cli_paper.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=$3
D=$(mktemp -d "$B/cli_paper.XXXXXX")
trap 'rm -rf "$D"' EXIT
fail() { echo "cli_paper: FAIL: $*"; exit 1; }
F="$S/examples/paper/figure.sh"
is_png() { head -c 8 "$1" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$'; }

bash "$F" 7 --vmrheo "$V" --out "$D" >"$D/log" 2>&1 && fail "figure 7 accepted"
bash "$F" 1 --scale huge --vmrheo "$V" --out "$D" >"$D/log" 2>&1 && fail "--scale huge accepted"

for fig in 1 5 6; do
    bash "$F" $fig --scale smoke --vmrheo "$V" --out "$D/out" --workers 2 >"$D/log$fig" 2>&1 ||
        { tail -n 30 "$D/log$fig"; fail "figure $fig (smoke) failed"; }
done
for f in fig1/fig1a_stress_strain fig1/fig1b_gamma0.05 fig1/fig1c_orientation fig1/fig1d_flowcurves \
         fig1/fig1e_viscosity fig1/fig1d_inset_yield fig5/fig5a_model_constant_sigmastar \
         fig5/fig5d_model fig5/fig5e_dst fig5/fig5c_model_vs_sim fig6/fig6e_phase fig6/fig6e_phase_vs_sim; do
    [ -s "$D/out/$f.svg" ] || fail "$f.svg missing"
    is_png "$D/out/$f.png" || fail "$f.png missing or not a PNG"
done
for f in fig1/sweep/sweep.csv fig1/a_p3.70/timeseries.csv fig1/fig1b_gamma0.3_cells.csv \
         fig1/fit_hb_hb.csv fig5/fig5a_model_constant_sigmastar.csv fig5/fig5e_dst.csv \
         fig6/fig6e_sim_classes.csv fig6/fig6e_boundary_lines.csv; do
    [ "$(wc -l <"$D/out/$f")" -ge 2 ] || fail "$f empty"
done
grep -q '^fig1 smoke' "$D/out/times.txt" || fail "no time recorded"
echo "cli_paper: ok"
