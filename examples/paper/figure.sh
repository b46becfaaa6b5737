#!/usr/bin/env bash
# Regenerate the data (CSV) and plots (PNG, SVG) of one figure of the paper
# (Ghosh, Ramola, Nandi, "A constitutive model for discontinuous shear
# thickening in epithelial tissues") with vmrheo alone. See README.md here for
# the panels, outputs, times and what each scale means.
#
#   examples/paper/figure.sh FIG [--scale smoke|reduced|full] [--out DIR]
#                                [--vmrheo PATH] [--workers K] [--fig2 DIR]
#
# FIG is 1..6 or "all". Every number is computed by vmrheo commands (run,
# prepare, flowcurve, sweep, relax, snapshot, export, model, fit, plot); the
# script only chooses parameters, picks points out of the tables (awk) and
# copies files. Running a figure again reuses what is done (sweeps and flow
# curves continue where they stopped; the single runs and relax start over,
# --force); delete its directory to start afresh, and for another --scale
# (a sweep or flow curve with another configuration is refused, exit 2).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fig=""
scale=reduced
out=paper_out
vm=""
workers=2
fig2dir=""

usage() {
    sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit "${1:-2}"
}

while [ $# -gt 0 ]; do
    case "$1" in
    --scale) scale=${2:?--scale needs a value}; shift 2 ;;
    --scale=*) scale=${1#*=}; shift ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --out=*) out=${1#*=}; shift ;;
    --vmrheo) vm=${2:?--vmrheo needs a value}; shift 2 ;;
    --vmrheo=*) vm=${1#*=}; shift ;;
    --workers) workers=${2:?--workers needs a value}; shift 2 ;;
    --workers=*) workers=${1#*=}; shift ;;
    --fig2) fig2dir=${2:?--fig2 needs a value}; shift 2 ;;
    --fig2=*) fig2dir=${1#*=}; shift ;;
    -h | --help) usage 0 ;;
    -*) echo "figure.sh: unknown option '$1'" >&2; usage 2 ;;
    *) [ -z "$fig" ] || { echo "figure.sh: one FIG only" >&2; exit 2; }; fig=$1; shift ;;
    esac
done
case "$fig" in 1 | 2 | 3 | 4 | 5 | 6 | all) ;; *) echo "figure.sh: FIG must be 1..6 or all" >&2; usage 2 ;; esac
case "$scale" in smoke | reduced | full) ;; *) echo "figure.sh: --scale is smoke, reduced or full" >&2; exit 2 ;; esac
case "$workers" in '' | *[!0-9]*) echo "figure.sh: --workers must be a number" >&2; exit 2 ;; esac

# The program: --vmrheo, else the build next to the sources, else PATH.
if [ -z "$vm" ]; then
    for c in "$here/../../build/vmrheo" "$(command -v vmrheo 2>/dev/null || true)"; do
        if [ -n "$c" ] && [ -x "$c" ]; then vm=$c; break; fi
    done
fi
[ -n "$vm" ] && [ -x "$vm" ] || { echo "figure.sh: no vmrheo program (give --vmrheo PATH)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
[ -n "$fig2dir" ] || fig2dir="$out/fig2"

GD=$'\xce\xb3\xcc\x87' # gamma with a dot above (UTF-8), for the plots' labels
log() { printf '[figure %s, %s] %s\n' "$1" "$scale" "$2" >&2; }
warn() { log "$1" "WARNING: $2"; echo "fig$1 $scale WARNING: $2" >> "$out/warnings.txt"; }
V() { "$vm" "$@"; }
# A plot that fails (e.g. no points passed its filters) is reported; the
# figure goes on, so that one missing panel does not cost the others.
cur=""
P() { "$vm" plot "$@" || warn "$cur" "plot failed: ${*: -1}"; }
# Seed-averaged sigma(gdot) and eta(gdot) of the steady points of a sweep table,
# one curve per p0.
flow_plots() { # CSV TITLE_SIGMA TITLE_ETA OUT_SIGMA OUT_ETA
    P "$1" --where steady=1 --x gdot --y sigma --group p0 --average --logx --logy \
        --legend bottom-right --title "$2" --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$4"
    P "$1" --where steady=1 --x gdot --y eta --group p0 --average --logx --logy \
        --legend top-right --title "$3" --xlabel "shear rate" --ylabel "viscosity #gy = #gs/${GD}" --out "$5"
}

# Run the commands given as strings at most $workers at a time (the machine's
# cores); a failure of any of them fails the figure.
parallel() {
    local pids=() cmd fail=0 pid
    for cmd in "$@"; do
        while [ "$(jobs -rp | wc -l)" -ge "$workers" ] && [ "$workers" -gt 0 ]; do
            wait -n || fail=1
        done
        bash -c "set -euo pipefail; $cmd" &
        pids+=($!)
    done
    for pid in "${pids[@]}"; do wait "$pid" || fail=1; done
    return $fail
}

# Seed means of sigma per (p0, gdot) of a rate-controlled sweep.csv, and per p0
# that thickens the largest rise of ln(eta) between two consecutive rates (the
# stress jump; in CST a steep step rather than a discontinuity):
# p0,gdot_c,sigma_lo,sigma_up_to,delta_sigma, with the same names as
# 'vmrheo model dst' so that the two plot together. gdot_c as in
# 'vmrheo fit tau' (geometric mean of the two rates).
jump_table() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["control"] == "rate" && $c["steady"] == 1 {
            k = $c["p0"] SUBSEP $c["gdot"]; s[k] += $c["sigma"]; n[k]++
            p[$c["p0"]] = 1; g[$c["gdot"]] = 1 }
        END {
            print "p0,gdot_c,sigma_lo,sigma_up_to,delta_sigma"
            # the rates as written in the file (keys), sorted by value
            ng = 0; for (x in g) gs[++ng] = x
            for (i = 2; i <= ng; i++) { v = gs[i]; j = i - 1
                while (j > 0 && gs[j] + 0 > v + 0) { gs[j + 1] = gs[j]; j-- } gs[j + 1] = v }
            for (q in p) { best = -1e300; prev = ""
                for (i = 1; i <= ng; i++) { k = q SUBSEP gs[i]
                    if (!(k in n)) continue
                    m = s[k] / n[k]
                    if (prev != "" && m > 0 && pm > 0) {
                        r = log(m / gs[i]) - log(pm / prev)
                        if (r > best) { best = r; glo = prev; ghi = gs[i]; slo = pm; shi = m } }
                    prev = gs[i]; pm = m }
                if (best > 0)
                    printf "%s,%.6g,%.6g,%.6g,%.6g\n", q, sqrt(glo * ghi), slo, shi, shi - slo }
        }' "$1" | { read -r h; echo "$h"; sort -t, -k1,1g; }
}

# Seed means of a rate-controlled sweep.csv: one row per (p0, T, gdot) with
# the mean sigma over the steady seeds and its standard error, in the columns
# 'vmrheo fit' reads. (fit tau --flowcurves needs one curve per (p0, T) with
# increasing rates, which a table with several seeds per rate is not.)
seed_means() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["control"] == "rate" && $c["steady"] == 1 {
            k = $c["p0"] "," $c["T"] "," $c["gdot"]; s[k] += $c["sigma"]; q[k] += $c["sigma"] ^ 2; n[k]++ }
        END { print "p0,T,gdot,sigma,sigma_err,control,steady,seeds"
            for (k in n) { m = s[k] / n[k]; v = n[k] > 1 ? (q[k] - n[k] * m * m) / (n[k] - 1) / n[k] : 0
                printf "%s,%.10g,%.4g,rate,1,%d\n", k, m, (v > 0 ? sqrt(v) : 0), n[k] } }' "$1" |
        { read -r h; echo "$h"; sort -t, -k1,1g -k2,2g -k3,3g; }
}

# 'vmrheo fit hb' on a sweep table, leaving out the (p0, T) curves on which
# the Herschel-Bulkley fit alone fails to converge (exit status 1; e.g. a
# curve that is flat and then rises steeply, n -> infinity), since one such
# curve makes the whole fit fail. Liquid-like curves (exit 2) stay: fit hb
# skips them itself. Usage: hb_robust SWEEP.csv OUT.ini [fit hb options].
hb_robust() {
    local in=$1 ini=$2 base=${2%.ini} key p T rc
    shift 2
    local kept="$base.input.csv" dropped=""
    cp "$in" "$kept"
    if ! "$vm" fit hb "$kept" "$@" --no-plot --out "$base.try.ini" > /dev/null 2>&1; then
        while IFS=, read -r p T; do
            awk -F, -v p="$p" -v T="$T" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
                $c["p0"] == p && $c["T"] == T' "$in" > "$base.one.csv"
            rc=0
            "$vm" fit hb "$base.one.csv" "$@" --no-plot --out "$base.one.ini" > /dev/null 2>&1 || rc=$?
            [ "$rc" -ne 1 ] || dropped="$dropped $p:$T"
        done < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
                 !seen[$c["p0"] "," $c["T"]]++ { print $c["p0"] "," $c["T"] }' "$in")
        rm -f "$base.one.csv" "$base".one*.ini "$base".one_*
        awk -F, -v drop="$dropped" 'BEGIN { n = split(drop, d, " "); for (i = 1; i <= n; i++) x[d[i]] = 1 }
            NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
            !(($c["p0"] ":" $c["T"]) in x)' "$in" > "$kept"
        [ -z "$dropped" ] || warn "$cur" "fit hb: left out the curves (p0:T) that do not converge:$dropped"
    fi
    rm -f "$base".try*
    "$vm" fit hb "$kept" "$@" --out "$ini" && return 0
    # A temperature with fewer than two yield stresses above --sigma-y-min has
    # no yield line, which also stops fit hb: leave such temperatures out.
    local ymin=0 a prev="" lowT
    for a in "$@"; do [ "$prev" != --sigma-y-min ] || ymin=$a; prev=$a; done
    [ -s "${base}_hb.csv" ] || return 1
    lowT=$(awk -F, -v m="$ymin" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        { t[$c["T"]] += 0; if ($c["sigma_y"] > m) t[$c["T"]]++ }
        END { for (T in t) if (t[T] < 2) printf "%s ", T }' "${base}_hb.csv")
    [ -n "$lowT" ] || return 1
    warn "$cur" "fit hb: left out the temperatures with fewer than 2 yield stresses above $ymin: $lowT"
    awk -F, -v drop="$lowT" 'BEGIN { n = split(drop, d, " "); for (i = 1; i <= n; i++) x[d[i] + 0] = 1 }
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
        !(($c["T"] + 0) in x)' "$kept" > "$kept.tmp" && mv "$kept.tmp" "$kept"
    "$vm" fit hb "$kept" "$@" --out "$ini"
}

# The point (column "point") of a table whose column COL is closest to VALUE,
# among the rows where column "steady" is 1 when the table has one.
closest_point() {
    awk -F, -v col="$2" -v val="$3" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        ("steady" in c) && $c["steady"] != 1 { next }
        { d = $c[col] - val; if (d < 0) d = -d
          if (best == "" || d < best) { best = d; pt = $c["point"] } }
        END { print pt }' "$1"
}

# "--vmin A --vmax B": the range of column COL over several CSV tables (for
# snapshots of a series that share one colour scale); empty if no finite value.
common_range() {
    local col=$1
    shift
    awk -F, -v col="$col" 'FNR == 1 { delete c; for (i = 1; i <= NF; i++) c[$i] = i; next }
        (col in c) && $c[col] != "" && $c[col] != "nan" && $c[col] != "inf" {
            v = $c[col] + 0; if (n++ == 0 || v < lo) lo = v; if (n == 1 || v > hi) hi = v }
        END { if (n > 0) printf "--vmin %.10g --vmax %.10g\n", lo, hi }' "$@"
}

# Value of column COL in the row of point PT.
point_value() {
    awk -F, -v col="$2" -v pt="$3" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["point"] == pt { print $c[col]; exit }' "$1"
}

# ----------------------------------------------------------------------------
# Fig. 1: T = 0. (a) stress-strain curves p0 = 3.70, 3.90; (b) snapshots at
# three strains (p0 = 3.90, colour = aspect ratio); (c) orientation histograms
# at those strains; (d) flow curves p0 = 3.70..4.10 with Herschel-Bulkley fits,
# inset sigma_y(p0) and its line; (e) viscosity.
fig1() {
    local d="$out/fig1" sw=() ra=() strains fitopt=()
    mkdir -p "$d"
    case "$scale" in
    smoke) sw=(--set tissue.N=16 --set sweep.p0=3.70,3.90 --set sweep.seeds=1
               --set flowcurve.min=1e-2 --set flowcurve.points=4 --set flowcurve.point_strain=1.5
               --set flowcurve.transient_strain=0.3 --set flowcurve.min_blocks=4)
           fitopt=(--include-unsteady)
           ra=(--set tissue.N=16 --set run.strain=0.4 --set shear.rate=1e-2)
           strains="0.05 0.1 0.3" ;;
    reduced) strains="0.05 0.5 3" ;;
    full) sw=(--set flowcurve.min=1e-5 --set flowcurve.points=13 --set sweep.seeds=1,2,3,4,5
              --set flowcurve.point_strain=10 --set flowcurve.transient_strain=2)
          ra=(--set run.strain=5)
          strains="0.05 0.5 5" ;;
    esac
    log 1 "(a) stress-strain runs"
    parallel "'$vm' run '$here/fig1a_stress_strain.ini' ${ra[*]:-} --set tissue.p0=3.70 --out '$d/a_p3.70' --force --quiet" \
             "'$vm' run '$here/fig1a_stress_strain.ini' ${ra[*]:-} --set tissue.p0=3.90 --out '$d/a_p3.90' --force --quiet"
    # (b, c): the p0 = 3.90 run of (a) again from its prepared state, once up
    # to each of the strains; at T = 0 the dynamics is deterministic, so these
    # runs follow the curve of (a). Each one's histograms cover its last 0.02
    # of strain (at most half of it), i.e. the state at that strain.
    log 1 "(b, c) snapshots and orientation at strains $strains"
    local g w files=() labels=() cmds=()
    for g in $strains; do
        w=$(awk -v s="$g" 'BEGIN { w = s - 0.02; if (w < 0.5 * s) w = 0.5 * s; printf "%.10g", w }')
        cmds+=("'$vm' run '$here/fig1a_stress_strain.ini' ${ra[*]:-} --set tissue.p0=3.90 --from '$d/a_p3.90/prepared.state' --set run.strain=$g --set observe.from_strain=$w --out '$d/b_gamma$g' --force --quiet")
    done
    parallel "${cmds[@]}"
    # The snapshots of a series share one colour scale: the range of the
    # aspect ratio over all its states (from their cell tables), so that one
    # colour means one aspect ratio in every panel.
    local vr
    for g in $strains; do
        V export "$d/b_gamma$g/final.state" --cells "$d/fig1b_gamma${g}_cells.csv"
    done
    vr=$(common_range aspect_ratio "$d"/fig1b_gamma*_cells.csv)
    for g in $strains; do
        # shellcheck disable=SC2086 # vr is "--vmin A --vmax B" or empty
        V snapshot "$d/b_gamma$g/final.state" --field aspect_ratio $vr --out "$d/fig1b_gamma$g"
        files+=("$d/b_gamma$g/orientation.csv")
        labels+=(--label "strain $g")
    done
    # The states of (b) marked on the curve: the last row of each run of (b).
    { echo "strain,sigma_xy"; for g in $strains; do tail -n 1 "$d/b_gamma$g/timeseries.csv" |
        awk -F, -v f="$(head -n 1 "$d/b_gamma$g/timeseries.csv")" 'BEGIN { n = split(f, h, ",")
            for (i = 1; i <= n; i++) c[h[i]] = i } { print $c["strain"] "," $c["sigma_xy"] }'; done
    } > "$d/fig1a_marks.csv"
    P "$d/a_p3.70/timeseries.csv" "$d/a_p3.90/timeseries.csv" "$d/fig1a_marks.csv" --x strain --y sigma_xy \
        --label "p0 = 3.70" --label "p0 = 3.90" --label "snapshots of (b)" --style lines --style lines \
        --style points --legend bottom-right \
        --title "Fig. 1(a): T = 0, shear rate $(grep -m1 '^rate' "$here/fig1a_stress_strain.ini" | tr -d ' ' | cut -d= -f2), snapshots at strain ${strains// /, }" \
        --xlabel "strain #gg" --ylabel "shear stress #gs" --out "$d/fig1a_stress_strain"
    P "${files[@]}" --x angle_center --y fraction "${labels[@]}" --legend top-right \
        --title "Fig. 1(c): major-axis orientation, p0 = 3.90, T = 0" \
        --xlabel "angle to the flow (degrees)" --ylabel "fraction of cells" --out "$d/fig1c_orientation"
    P "${files[@]}" --x angle_center --y mean_aspect_ratio "${labels[@]}" --legend top-right \
        --title "Fig. 1(c): mean aspect ratio per angular bin, p0 = 3.90, T = 0" \
        --xlabel "angle to the flow (degrees)" --ylabel "mean aspect ratio" --out "$d/fig1c_aspect_ratio"
    log 1 "(d, e) flow-curve sweep"
    V sweep "$here/fig1_T0_flowcurves.ini" ${sw[@]+"${sw[@]}"} --workers "$workers" --out "$d/sweep" --quiet
    flow_plots "$d/sweep/sweep.csv" "Fig. 1(d): flow curves at T = 0 (mean over seeds)" \
        "Fig. 1(e): viscosity at T = 0 (mean over seeds)" "$d/fig1d_flowcurves" "$d/fig1e_viscosity"
    # A fit that fails (too few steady points) is reported, the rest goes on.
    V fit hb "$d/sweep/sweep.csv" ${fitopt[@]+"${fitopt[@]}"} --out "$d/fit_hb.ini" > "$d/fit_hb.txt" ||
        warn 1 "fit hb failed"
    if [ -s "$d/fit_hb_hb.csv" ]; then
        P "$d/fit_hb_hb.csv" --x p0 --y sigma_y --yerr sigma_y_err --style points \
            --title "Fig. 1(d) inset: Herschel-Bulkley yield stress, T = 0" \
            --xlabel "p0" --ylabel "#gs#dy#u" --out "$d/fig1d_inset_yield"
    fi
    # The paper leaves the smallest yield stresses out of its line: the same
    # fit with sigma_y <= 0.02 left out, for comparison.
    V fit hb "$d/sweep/sweep.csv" ${fitopt[@]+"${fitopt[@]}"} --sigma-y-min 0.02 \
        --out "$d/fit_hb_symin0.02.ini" > "$d/fit_hb_symin0.02.txt" || warn 1 "fit hb (sigma_y > 0.02) failed"
    cat "$d/fit_hb.txt"
    grep '^yield' "$d/fit_hb_symin0.02.txt" || true
}

# ----------------------------------------------------------------------------
# Fig. 2: T = 2e-4. (a, b) rate-controlled flow curves and viscosity, N = 100;
# (c, d) stress-controlled (S-shaped) curves and viscosity, N = 400.
fig2_stress_p0() {
    case "$scale" in
    smoke) echo "3.88" ;;
    reduced) echo "3.88 3.90 3.96" ;;
    full) echo "3.86 3.88 3.90 3.92 3.96 4.00 4.06" ;;
    esac
}
fig2_stress_sets() {
    case "$scale" in
    smoke) echo "--set tissue.N=16 --set flowcurve.points=3 --set flowcurve.point_steps=2000 --set flowcurve.min_blocks=4" ;;
    reduced) echo "" ;;
    full) echo "--set flowcurve.points=20 --set flowcurve.point_steps=5000000 --set flowcurve.ramp=updown --set flowcurve.transient_strain=0.5" ;;
    esac
}
fig2() {
    local d="$out/fig2" sw=() cmds=() p files=()
    mkdir -p "$d"
    case "$scale" in
    smoke) sw=(--set tissue.N=16 --set sweep.p0=3.88,3.96 --set sweep.seeds=1
               --set flowcurve.min=1e-2 --set flowcurve.points=2 --set flowcurve.point_strain=0.4
               --set flowcurve.transient_strain=0.1 --set flowcurve.min_blocks=4) ;;
    reduced) ;;
    full) sw=(--set sweep.p0=3.80,3.84,3.86,3.88,3.90,3.92,3.96,4.00,4.06,4.10
              --set sweep.seeds=1,2,3,4,5 --set flowcurve.min=1e-5 --set flowcurve.points=13
              --set flowcurve.point_strain=10 --set flowcurve.transient_strain=2) ;;
    esac
    log 2 "(a, b) rate-controlled sweep"
    V sweep "$here/fig2_T2e-4_flowcurves.ini" ${sw[@]+"${sw[@]}"} --workers "$workers" --out "$d/sweep" --quiet
    flow_plots "$d/sweep/sweep.csv" "Fig. 2(a): rate control, T = 2e-4, N = 100 (mean over seeds)" \
        "Fig. 2(b): viscosity, rate control, T = 2e-4, N = 100" "$d/fig2a_flowcurves" "$d/fig2b_viscosity"
    P "$d/sweep/sweep.csv" --where steady=1 --x gdot --y frac_solid_stress --group p0 --average --logx \
        --title "T = 2e-4, N = 100: fraction of solid-like cells (|#gs#di#u| > 0.02)" \
        --xlabel "shear rate" --ylabel "f" --out "$d/fig2_fraction_solid"
    jump_table "$d/sweep/sweep.csv" > "$d/jumps.csv"
    log 2 "(c, d) stress-controlled flow curves, p0 = $(fig2_stress_p0)"
    for p in $(fig2_stress_p0); do
        cmds+=("'$vm' flowcurve '$here/fig2cd_stress_control.ini' $(fig2_stress_sets) --set tissue.p0=$p --out '$d/c_p$p' --quiet")
        files+=("$d/c_p$p/flowcurve.csv")
    done
    parallel "${cmds[@]}"
    # Under stress control the rate is the measured quantity: error bars in x
    # (gdot_err), and the imprecise points (precise = 0: gdot_err above 20 %
    # of gdot) apart as open symbols, not joined into an S-curve.
    P "${files[@]}" --where steady=1 --where precise=1 --x gdot --xerr gdot_err --y sigma --yerr sigma_err \
        --group p0 --logx --logy --style linespoints \
        --legend bottom-right --title "Fig. 2(c): stress control, T = 2e-4, N = $( [ "$scale" = smoke ] && echo 16 || echo 400) (precise points)" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$d/fig2c_stress_control"
    P "${files[@]}" --where steady=1 --x gdot --xerr gdot_err --y sigma --yerr sigma_err \
        --group precise --logx --logy --style points \
        --legend bottom-right --title "Fig. 2(c): all steady points; precise = 0: rate error above 20 %" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$d/fig2c_stress_control_all"
    P "${files[@]}" --where steady=1 --x gdot --y eta --group p0 --logx --logy --legend top-right \
        --title "Fig. 2(d): viscosity, stress control, T = 2e-4" \
        --xlabel "shear rate" --ylabel "viscosity #gy" --out "$d/fig2d_viscosity"
    echo "stress jumps (rate control, seed means): $d/jumps.csv"
    cat "$d/jumps.csv"
}

# ----------------------------------------------------------------------------
# Fig. 3: (a) stress-controlled flow curve p0 = 3.90 (from Fig. 2's directory
# when it has it) with (b-d) snapshots of the liquid-like, solid-like and
# coexisting states, cells by perimeter class; (e) Q(t) per p0; (f) tau
# against 1/gdot_c (gdot_c from Fig. 2(a)) and, inset, tau(p0).
fig3() {
    local d="$out/fig3" fc rl=() p0s half1 half2
    mkdir -p "$d"
    case "$scale" in
    smoke) rl=(--set tissue.N=16 --set relax.runs=1 --set relax.time=20 --set relax.equilibrate=5
               --set relax.sample_every=10) ;;
    reduced) rl=(--set relax.runs=2 --set relax.time=30000) ;;
    full) rl=(--set relax.runs=8 --set relax.time=100000) ;;
    esac
    fc="$fig2dir/c_p3.90"
    if [ ! -s "$fc/flowcurve.csv" ]; then
        fc="$d/a_p3.90"
        log 3 "(a) stress-controlled flow curve p0 = 3.90 (not in $fig2dir)"
        V flowcurve "$here/fig2cd_stress_control.ini" $(fig2_stress_sets) --set tissue.p0=3.90 --out "$fc" --quiet
    else
        log 3 "(a) stress-controlled flow curve p0 = 3.90 from $fc"
    fi
    # The three states: the lowest and highest target stress, and the point
    # whose fraction of solid-like cells (perimeter class) is closest to 1/2.
    local pl ps pc first last
    first=$(awk -F, 'NR == 2 { print $1 }' "$fc/flowcurve.csv")
    last=$(awk -F, 'END { print $1 }' "$fc/flowcurve.csv")
    pc=$(closest_point "$fc/flowcurve.csv" frac_solid_perimeter 0.5)
    : > "$d/fig3bcd_points.csv"
    echo "panel,point,sigma,gdot,frac_solid_perimeter" > "$d/fig3bcd_points.csv"
    for pl in "b:$first" "c:$last" "d:$pc"; do
        ps=${pl#*:}
        echo "${pl%%:*},$ps,$(point_value "$fc/flowcurve.csv" sigma "$ps"),$(point_value "$fc/flowcurve.csv" gdot "$ps"),$(point_value "$fc/flowcurve.csv" frac_solid_perimeter "$ps")" >> "$d/fig3bcd_points.csv"
        V snapshot "$fc/points/$(printf 'p%03d' "$ps")/final.state" --field perimeter_class \
            --out "$d/fig3${pl%%:*}_perimeter_class"
        V export "$fc/points/$(printf 'p%03d' "$ps")/final.state" --cells "$d/fig3${pl%%:*}_cells.csv"
    done
    # The states of (b-d) have no rate error column: 0 (their bars are those of the curve).
    awk -F, 'NR == 1 { print $0 ",gdot_err"; next } { print $0 ",0" }' "$d/fig3bcd_points.csv" > "$d/fig3bcd_points_err.csv"
    mv "$d/fig3bcd_points_err.csv" "$d/fig3bcd_points.csv"
    P "$fc/flowcurve.csv" "$d/fig3bcd_points.csv" --x gdot --xerr gdot_err --y sigma --logx --logy \
        --label "stress control" --label "states of (b), (c), (d)" --style linespoints --style points \
        --legend bottom-right --title "Fig. 3(a): stress control, p0 = 3.90, T = 2e-4" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$d/fig3a_flowcurve"
    log 3 "(e, f) relaxation: Q(t) and tau"
    # relax runs its p0 one after another: split the list over two processes.
    p0s=$(sed -n 's/^p0 *= *//p' "$here/fig3_relax.ini" | tr -d ' ')
    [ "$scale" != smoke ] || p0s="3.88,4.00"
    half1=$(echo "$p0s" | awk -F, '{ for (i = 1; i <= NF; i += 2) printf "%s%s", (i > 1 ? "," : ""), $i }')
    half2=$(echo "$p0s" | awk -F, '{ for (i = 2; i <= NF; i += 2) printf "%s%s", (i > 2 ? "," : ""), $i }')
    local cmds=("'$vm' relax '$here/fig3_relax.ini' ${rl[*]} --set relax.p0=$half1 --out '$d/relax1' --force --quiet")
    [ -z "$half2" ] || cmds+=("'$vm' relax '$here/fig3_relax.ini' ${rl[*]} --set relax.p0=$half2 --out '$d/relax2' --force --quiet")
    parallel "${cmds[@]}"
    # The two halves merged, in increasing p0 (and t).
    { head -n 1 "$d/relax1/relax.csv"; { tail -n +2 "$d/relax1/relax.csv"
        [ -z "$half2" ] || tail -n +2 "$d/relax2/relax.csv"; } | sort -t, -k1,1g; } > "$d/relax.csv"
    { head -n 1 "$d/relax1/overlap.csv"; { tail -n +2 "$d/relax1/overlap.csv"
        [ -z "$half2" ] || tail -n +2 "$d/relax2/overlap.csv"; } | sort -t, -k1,1g -k3,3g; } > "$d/overlap.csv"
    P "$d/overlap.csv" --x t --y Q --yerr Q_err --group p0 --logx --style lines --legend bottom-left \
        --title "Fig. 3(e): overlap function, T = 2e-4, N = 100" \
        --xlabel "time t" --ylabel "Q(t)" --out "$d/fig3e_overlap"
    local flow=()
    if [ -s "$fig2dir/sweep/sweep.csv" ]; then
        seed_means "$fig2dir/sweep/sweep.csv" > "$d/fig2_seed_means.csv"
        flow=(--flowcurves "$d/fig2_seed_means.csv")
    else
        log 3 "(f) no $fig2dir/sweep/sweep.csv: tau(p0) only (run figure 2 first for tau vs 1/gdot_c)"
    fi
    # The paper's form: alpha = 1.5 and p0m = 3.823 fixed, tau0 fitted.
    V fit tau "$d/relax.csv" --fix-alpha 1.5 --fix-p0m 3.823 ${flow[@]+"${flow[@]}"} \
        --out "$d/fit_tau.ini" > "$d/fit_tau.txt" ||
        { warn 3 "fit tau failed"; return 0; }
    P "$d/fit_tau_tau.csv" --x p0 --y tau --yerr tau_err --logy --style points \
        --title "Fig. 3(f) inset: relaxation time, T = 2e-4 (paper: 247.34 (p0 - 3.823)^-1.5)" \
        --xlabel "p0" --ylabel "#gt" --out "$d/fig3f_inset_tau_p0"
    if [ ${#flow[@]} -gt 0 ]; then
        P "$d/fit_tau_tau.csv" --x 1/gdot_c --y tau --yerr tau_err --style points \
            --title "Fig. 3(f): #gt against 1/${GD}#dc#u (paper: #gt = 1 + 0.47/${GD}#dc#u)" \
            --xlabel "1/${GD}#dc#u" --ylabel "#gt" --out "$d/fig3f_tau_gdotc"
    fi
    cat "$d/fit_tau.txt"
    cat "$d/fit_tau_tau.csv"
}

# ----------------------------------------------------------------------------
# Fig. 4: p0 = 3.88, T = 2e-4, N = 100, rate control: (a) P(sigma_i) on the
# liquid-like branch, (b) on the solid-like branch (with one liquid-like
# curve); (c-e) snapshots of the liquid-like, solid-like and coexisting
# states, cells by stress class.
fig4() {
    local d="$out/fig4" sw=()
    mkdir -p "$d"
    case "$scale" in
    smoke) sw=(--set tissue.N=16 --set sweep.values=1e-2,1e-1 --set flowcurve.point_strain=0.4
               --set flowcurve.transient_strain=0.1 --set flowcurve.min_blocks=4 --set observe.from_strain=0.1) ;;
    reduced) ;;
    full) sw=(--set sweep.values=1e-5,2e-5,5e-5,1e-4,1.5e-4,2e-4,3e-4,5e-4,1e-3,1e-2,1e-1
              --set flowcurve.point_strain=10 --set flowcurve.transient_strain=2) ;;
    esac
    log 4 "rate-controlled points at p0 = 3.88"
    V sweep "$here/fig4_stress_distribution.ini" ${sw[@]+"${sw[@]}"} --workers "$workers" --out "$d/sweep" --quiet
    local t="$d/sweep/sweep.csv" liq=() sol=() ll=() sl=() pt g f pl ps pc
    # Liquid-like points: fraction of solid-like cells below 1/2.
    while IFS=, read -r pt g f; do
        local file="$d/sweep/points/$(printf 'pt%04d' "$pt")/stress_hist.csv"
        if awk -v f="$f" 'BEGIN { exit !(f < 0.5) }'; then
            liq+=("$file"); ll+=(--label "rate $g (f = $f)")
        else
            sol+=("$file"); sl+=(--label "rate $g (f = $f)")
        fi
    done < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        { printf "%s,%s,%.2f\n", $c["point"], $c["gdot"], $c["frac_solid_stress"] }' "$t")
    if [ ${#liq[@]} -gt 0 ]; then
        P "${liq[@]}" --x center --y density "${ll[@]}" --style lines --legend top-right \
            --title "Fig. 4(a): P(#gs#di#u), liquid-like branch, p0 = 3.88, T = 2e-4" \
            --xlabel "cell stress #gs#di#u" --ylabel "P(#gs#di#u)" --out "$d/fig4a_P_liquid"
    fi
    if [ ${#sol[@]} -gt 0 ]; then
        local cmp=() cl=()
        [ ${#liq[@]} -eq 0 ] || { cmp=("${liq[-1]}"); cl=("${ll[-2]}" "${ll[-1]}"); }
        P "${sol[@]}" ${cmp[@]+"${cmp[@]}"} --x center --y density "${sl[@]}" ${cl[@]+"${cl[@]}"} \
            --style lines --legend top-right \
            --title "Fig. 4(b): P(#gs#di#u), solid-like branch (and a liquid-like point), p0 = 3.88" \
            --xlabel "cell stress #gs#di#u" --ylabel "P(#gs#di#u)" --out "$d/fig4b_P_solid"
    fi
    # The three states: lowest and highest fraction of solid-like cells, and
    # the one closest to 1/2 (coexistence).
    pl=$(closest_point "$t" frac_solid_stress 0)
    ps=$(closest_point "$t" frac_solid_stress 1)
    pc=$(closest_point "$t" frac_solid_stress 0.5)
    echo "panel,point,gdot,sigma,frac_solid_stress" > "$d/fig4cde_points.csv"
    for pt in "c:$pl" "d:$ps" "e:$pc"; do
        g=${pt#*:}
        echo "${pt%%:*},$g,$(point_value "$t" gdot "$g"),$(point_value "$t" sigma "$g"),$(point_value "$t" frac_solid_stress "$g")" >> "$d/fig4cde_points.csv"
        V snapshot "$d/sweep/points/$(printf 'pt%04d' "$g")/final.state" --field stress_class \
            --out "$d/fig4${pt%%:*}_stress_class"
        V export "$d/sweep/points/$(printf 'pt%04d' "$g")/final.state" --cells "$d/fig4${pt%%:*}_cells.csv"
    done
    P "$t" --x gdot --y frac_solid_stress,frac_solid_perimeter --logx \
        --title "p0 = 3.88, T = 2e-4: fractions of solid-like cells" --xlabel "shear rate" \
        --ylabel "f" --out "$d/fig4_fraction_solid"
    cat "$d/fig4cde_points.csv"
}

# ----------------------------------------------------------------------------
# Fig. 5: the model at T = 2e-4. (a) constant sigma* = 0.008, delta = 1,
# p0* = 3.96; (b) sigma*(p0) fitted to the stress-controlled curves of Fig. 2
# with the paper's line; (c) model against simulated flow curves; (d) the
# default (paper's) constants over a broad p0 range; (e) DST region in the
# (p0, sigma) plane with the simulated jumps; (f) the stress jump.
fig5() {
    local d="$out/fig5" np=400
    mkdir -p "$d"
    [ "$scale" != smoke ] || np=100
    log 5 "(a) constant sigma*"
    V model flowcurve --p0 3.84,3.86,3.88,3.90,3.92,3.94,3.96,3.98 --set model.sigma_star=0.008 \
        --set model.delta=1 --set model.pstar=3.96 --sigma-min 1e-4 --sigma-max 0.3 --points $np \
        --out "$d/fig5a_model_constant_sigmastar.csv" > "$d/fig5a_classes.txt"
    log 5 "(d) p0-dependent sigma* (default constants)"
    V model flowcurve --p0 3.80,3.84,3.86,3.88,3.90,3.92,3.94,3.96,4.00,4.06,4.10 --sigma-min 1e-4 \
        --sigma-max 0.3 --points $np --out "$d/fig5d_model.csv" > "$d/fig5d_classes.txt"
    log 5 "(e, f) DST region and stress jump"
    V model dst --T 2e-4 --p0-min 3.80 --p0-max 3.96 --points 120 --out "$d/fig5e_dst.csv" > "$d/fig5e_dst.txt"
    local stress=() p
    for p in $(fig2_stress_p0); do
        [ ! -s "$fig2dir/c_p$p/flowcurve.csv" ] || stress+=("$fig2dir/c_p$p/flowcurve.csv")
    done
    if [ ${#stress[@]} -gt 0 ]; then
        log 5 "(b) sigma* fitted to ${#stress[@]} stress-controlled curves of $fig2dir"
        V fit fstar "${stress[@]}" --out "$d/fit_fstar.ini" > "$d/fit_fstar.txt" || true
        if [ -s "$d/fit_fstar_fstar.csv" ]; then
            # The paper's line 0.107 (p0 - 3.823)^1.5, with the same column names.
            # (error column 0 so that both files have the --yerr column)
            awk 'BEGIN { print "p0,sigma_star,sigma_star_err"; for (p = 3.825; p <= 3.9601; p += 0.005)
                printf "%.4f,%.6g,0\n", p, 0.107 * (p - 3.823) ^ 1.5 }' > "$d/fig5b_paper_line.csv"
            P "$d/fit_fstar_fstar.csv" "$d/fig5b_paper_line.csv" --x p0 --y sigma_star --yerr sigma_star_err \
                --label "fit to our stress-controlled curves" --label "paper: 0.107 (p0 - 3.823)^1.5" \
                --style points --style lines --title "Fig. 5(b): #gs* per p0, T = 2e-4" \
                --xlabel "p0" --ylabel "#gs*" --out "$d/fig5b_sigma_star"
        fi
    else
        log 5 "(b) no stress-controlled curves in $fig2dir: run figure 2 first"
    fi
    local cp="3.88,3.90,3.96" files=() labels=() styles=()
    V model flowcurve --p0 "$cp" --sigma-min 1e-4 --sigma-max 0.3 --points $np \
        --out "$d/fig5c_model.csv" > /dev/null
    files+=("$d/fig5c_model.csv"); labels+=(--label "model"); styles+=(--style lines)
    for p in 3.88 3.90 3.96; do
        [ ! -s "$fig2dir/c_p$p/flowcurve.csv" ] || {
            files+=("$fig2dir/c_p$p/flowcurve.csv"); labels+=(--label "stress control"); styles+=(--style points); }
    done
    if [ -s "$fig2dir/sweep/sweep.csv" ]; then
        files+=("$fig2dir/sweep/sweep.csv"); labels+=(--label "rate control"); styles+=(--style points)
        jump_table "$fig2dir/sweep/sweep.csv" > "$d/sim_jumps.csv"
        # (e) classes of the simulated rate-controlled curves (fit classify)
        V fit classify "$fig2dir/sweep/sweep.csv" --out "$d/fig5e_sim_classes.csv" > "$d/fig5e_sim_classes.txt" 2>&1 ||
            warn 5 "fit classify failed: $(tail -n 1 "$d/fig5e_sim_classes.txt")"
        P "$d/fig5e_dst.csv" "$d/sim_jumps.csv" --x p0 --y sigma_lo,sigma_up_to \
            --label "model" --label "simulation (rate control)" --style lines --style points --logy \
            --legend bottom-right --title "Fig. 5(e): stress before and after the jump of a rate ramp, T = 2e-4" \
            --xlabel "p0" --ylabel "#gs" --out "$d/fig5e_dst_vs_sim"
        P "$d/fig5e_dst.csv" "$d/sim_jumps.csv" --x p0 --y delta_sigma \
            --label "model" --label "simulation (rate control)" --style lines --style points \
            --legend top-right --title "Fig. 5(f): stress jump #gD#gs, T = 2e-4" \
            --xlabel "p0" --ylabel "#gD#gs" --out "$d/fig5f_jump_vs_sim"
    fi
    # Plotting --where p0 keeps the simulated curves to the model's p0.
    P "${files[@]}" --where p0="$cp" --x gdot --y sigma --group p0 "${labels[@]}" "${styles[@]}" \
        --logx --logy --xmin 1e-6 --xmax 0.2 --legend bottom-right --title "Fig. 5(c): model (lines) and simulations, T = 2e-4" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$d/fig5c_model_vs_sim"
    cat "$d/fig5a_classes.txt" "$d/fig5d_classes.txt" "$d/fig5e_dst.txt"
    [ ! -s "$d/fig5e_sim_classes.txt" ] || cat "$d/fig5e_sim_classes.txt"
    [ ! -s "$d/fit_fstar.txt" ] || cat "$d/fit_fstar.txt"
}

# ----------------------------------------------------------------------------
# Fig. 6: temperature. (a) simulated flow curves of p0 = 3.90 at several T;
# (b) sigma_y(p0) per T from Herschel-Bulkley fits, inset p0*(T) and its fit;
# (c) sigma*(p0, T) of the model; (d) model flow curves of p0 = 3.88 at
# several T; (e) phase diagram (T, p0) with G_max; (f) DST regions in the
# (p0, sigma) plane at three T.
fig6() {
    local d="$out/fig6" sw=() np=400
    mkdir -p "$d"
    case "$scale" in
    smoke) np=100
           sw=(--set tissue.N=16 --set sweep.p0=3.70,3.90 --set sweep.T=0,1e-3 --set sweep.values=1e-2,1e-1
               --set flowcurve.point_strain=0.4 --set flowcurve.transient_strain=0.1 --set flowcurve.min_blocks=4) ;;
    reduced) ;;
    full) sw=(--set sweep.p0=3.70,3.75,3.80,3.85,3.88,3.90,3.95,4.00 --set sweep.T=0,1e-5,2e-5,5e-5,1e-4,2e-4,5e-4,1e-3,2e-3
              --set sweep.seeds=1,2,3 --set sweep.values=1e-5,3.2e-5,1e-4,3.2e-4,1e-3,3.2e-3,1e-2,3.2e-2,1e-1
              --set flowcurve.point_strain=10 --set flowcurve.transient_strain=2) ;;
    esac
    log 6 "(a, b) sweep over p0 and T"
    V sweep "$here/fig6_temperature.ini" ${sw[@]+"${sw[@]}"} --workers "$workers" --out "$d/sweep" --quiet
    P "$d/sweep/sweep.csv" --where steady=1 --where p0=3.90 --x gdot --y sigma --group T --average \
        --logx --logy --legend bottom-right --title "Fig. 6(a): p0 = 3.90, flow curves at several T" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$d/fig6a_flowcurves"
    # HB on the solid-like points (--auto: above a jump); yield stresses below
    # 0.005 are left out of the lines, as the paper leaves out small sigma_y.
    hb_robust "$d/sweep/sweep.csv" "$d/fit_hb.ini" --auto --sigma-y-min 0.005 > "$d/fit_hb.txt" 2>&1 ||
        warn 6 "fit hb failed: $(grep -m 1 '^vmrheo' "$d/fit_hb.txt" || tail -n 1 "$d/fit_hb.txt")"
    # The library's p0*(T) fit takes T > 0 only (it refuses T = 0, where
    # p0*(0) = c), so when fit hb stopped there, c, a, b are fitted to the
    # temperatures above 0 of its table (at least 4 needed).
    if [ ! -s "$d/fit_hb.ini" ] && [ -s "$d/fit_hb_pstar.csv" ]; then
        awk -F, 'NR == 1 || $1 > 0' "$d/fit_hb_pstar.csv" > "$d/fit_pstar_input.csv"
        V fit pstar "$d/fit_pstar_input.csv" --out "$d/fit_pstar.ini" > "$d/fit_pstar.txt" 2>&1 ||
            warn 6 "fit pstar (T > 0) failed: $(tail -n 1 "$d/fit_pstar.txt")"
    fi
    [ ! -s "$d/fit_hb_hb.csv" ] || P "$d/fit_hb_hb.csv" --x p0 --y sigma_y --yerr sigma_y_err --group T --style linespoints \
        --legend top-right --title "Fig. 6(b): Herschel-Bulkley yield stress per T" \
        --xlabel "p0" --ylabel "#gs#dy#u" --out "$d/fig6b_yield"
    # The paper's p0*(T) = 4.06 [1 - 0.0064 ln(1 + 304667 T)] next to ours.
    # (error column 0 so that both files have the --yerr column)
    awk 'BEGIN { print "T,pstar,pstar_err"; for (i = 0; i <= 250; i++) { T = 0.0025 * i / 250
        printf "%.6g,%.6g,0\n", T, 4.06 * (1 - 0.0064 * log(1 + 304667 * T)) } }' > "$d/fig6b_paper_pstar.csv"
    [ ! -s "$d/fit_hb_pstar.csv" ] || P "$d/fit_hb_pstar.csv" "$d/fig6b_paper_pstar.csv" --x T --y pstar --yerr pstar_err \
        --label "ours (line with common C)" --label "paper: 4.06 [1 - 0.0064 ln(1 + 304667 T)]" \
        --style points --style lines --legend top-right --title "Fig. 6(b) inset: p0*(T)" \
        --xlabel "T" --ylabel "p0*" --out "$d/fig6b_inset_pstar"
    log 6 "(c-f) model"
    # (c): the model's sigma*(p0, T) = kappa T^1.5 (p0 - p0m)^1.5 with its
    # constants as 'vmrheo model params' prints them.
    V model params --out "$d/model_params.ini" > /dev/null
    awk -F' *= *' '$1 == "kappa" { k = $2 } $1 == "p0m" { m = $2 }
        END { print "p0,T,sigma_star"; n = split("1e-5 1e-4 2e-4 1e-3 1e-2", Ts, " ")
              for (j = 1; j <= n; j++) for (p = 3.80; p <= 4.1001; p += 0.005) {
                  x = p - m; printf "%.4f,%s,%.6g\n", p, Ts[j], (x > 0 ? k * Ts[j] ^ 1.5 * x ^ 1.5 : 0) } }' \
        "$d/model_params.ini" > "$d/fig6c_sigma_star.csv"
    P "$d/fig6c_sigma_star.csv" --x p0 --y sigma_star --group T --logy --style lines \
        --legend bottom-right --title "Fig. 6(c): #gs*(p0, T) = #gk T^1.5 (p0 - p0m)^1.5" \
        --xlabel "p0" --ylabel "#gs*" --out "$d/fig6c_sigma_star"
    V model flowcurve --p0 3.88,3.88,3.88,3.88,3.88,3.88 --T 1e-5,1e-4,2e-4,1e-3,3e-3,1e-2 \
        --sigma-min 1e-4 --sigma-max 0.3 --points $np --out "$d/fig6d_model_p3.88.csv" > "$d/fig6d_classes.txt"
    V model phase --out "$d/fig6e_phase.csv" $( [ "$scale" = smoke ] && echo "--nT 30 --np0 30" ) > "$d/fig6e_phase.txt"
    # (e) symbols: our simulated curves classified by G_max (fit classify),
    # on the model's two boundaries; T = 0 rows cannot go on the log axis.
    if V fit classify "$d/sweep/sweep.csv" --out "$d/fig6e_sim_classes.csv" > "$d/fig6e_sim_classes.txt" 2>&1; then
        awk -F, 'NR == 1 { print "p0,T,kind"; next }
            $2 != "" && $2 != "nan" { print $2 "," $1 ",DST-CST boundary (model)" }
            $3 != "" && $3 != "nan" { print $3 "," $1 ",CST-Newtonian boundary (model)" }' \
            "$d/fig6e_phase_boundaries.csv" > "$d/fig6e_boundary_lines.csv"
        awk -F, 'NR == 1 { print "p0,T,kind"; next } $2 > 0 { print $1 "," $2 "," $8 " (simulation)" }' \
            "$d/fig6e_sim_classes.csv" > "$d/fig6e_sim_points.csv"
        P "$d/fig6e_boundary_lines.csv" "$d/fig6e_sim_points.csv" --x p0 --y T --group kind \
            --style lines --style points --logy --legend bottom-left \
            --title "Fig. 6(e): model boundaries and classified simulations" \
            --xlabel "p0" --ylabel "T" --out "$d/fig6e_phase_vs_sim"
    else
        warn 6 "fit classify failed: $(tail -n 1 "$d/fig6e_sim_classes.txt")"
    fi
    local T files=()
    for T in 1e-4 1e-3 5e-3; do
        V model dst --T "$T" --p0-min 3.80 --p0-max 4.06 --points 120 --out "$d/fig6f_dst_T$T.csv" > /dev/null
        files+=("$d/fig6f_dst_T$T.csv")
    done
    P "${files[@]}" --x p0 --y sigma_lo,sigma_hi --group T --logy --style lines \
        --label "" --label "" --label "" --legend bottom-right \
        --title "Fig. 6(f): DST regions (between the lines) at three T" \
        --xlabel "p0" --ylabel "#gs" --out "$d/fig6f_dst_regions"
    cat "$d/fit_hb.txt" "$d/fig6d_classes.txt" "$d/fig6e_phase.txt"
    [ ! -s "$d/fig6e_sim_classes.txt" ] || cat "$d/fig6e_sim_classes.txt"
    [ ! -s "$d/fit_hb_pstar.csv" ] || cat "$d/fit_hb_pstar.csv"
    [ ! -s "$d/fit_pstar.txt" ] || cat "$d/fit_pstar.txt"
}

run_fig() {
    local t0 t1
    t0=$(date +%s)
    cur=$1
    "fig$1"
    t1=$(date +%s)
    log "$1" "done in $((t1 - t0)) s; outputs in $out/fig$1"
    echo "fig$1 $scale $((t1 - t0)) s" >> "$out/times.txt"
}

if [ "$fig" = all ]; then
    for f in 1 2 3 4 5 6; do run_fig $f; done
else
    run_fig "$fig"
fi
