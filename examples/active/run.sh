#!/usr/bin/env bash
# Active tissues under shear (issue 13, docs/validation.md "Thermal vs active"): flow curves
# of self-propelled cells (ABP) and of persistent active noise (AOUP), the (p0, v0) class map
# with the G_max criterion, and the thermal model at the effective temperature, with vmrheo
# alone. See README.md here for the scales, outputs and costs.
#
#   examples/active/run.sh [abp|aoup|map|hertaeg|aoup_stress|teff|all] [--scale smoke|reduced|full] [--out DIR]
#                          [--vmrheo PATH] [--workers K] [--cage-k K] [--tables-only]
#   --tables-only: run no sweep, make the tables again from DIR/*/sweep.csv
#   aoup_stress: stress-controlled AOUP flow curves (tau_p = 0, 1, 10), for sigma*(tau_p)
#   teff: the effective-temperature fits on the map, aoup and aoup_stress tables of DIR
#
# Every number is computed by vmrheo commands (sweep, fit, model, plot); the script only
# chooses parameters (--set), picks rows out of the tables (awk), joins them and evaluates
# the documented formulas of T_eff and of the model's p0*(T) and sigma*(T) (teff). Running it again continues the sweeps where they stopped; a sweep with another
# configuration (another --scale into the same DIR) is refused (exit 2).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
what=all
scale=reduced
out=active_out
vm=""
workers=1
cage_k=1
tables_only=0

usage() {
    sed -n "2,14p" "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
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
    --tables-only) tables_only=1; shift ;;
    --cage-k) cage_k=${2:?--cage-k needs a value}; shift 2 ;;
    --cage-k=*) cage_k=${1#*=}; shift ;;
    -h | --help) usage 0 ;;
    -*) echo "run.sh: unknown option '$1'" >&2; usage 2 ;;
    *) what=$1; shift ;;
    esac
done
case "$what" in abp | aoup | map | hertaeg | aoup_stress | teff | all) ;; *) echo "run.sh: what is abp, aoup, map, hertaeg, aoup_stress, teff or all" >&2; usage 2 ;; esac
case "$cage_k" in '' | *[!0-9.e+-]*) echo "run.sh: --cage-k must be a number" >&2; exit 2 ;; esac
case "$scale" in smoke | reduced | full) ;; *) echo "run.sh: --scale is smoke, reduced or full" >&2; exit 2 ;; esac
case "$workers" in '' | *[!0-9]*) echo "run.sh: --workers must be a number" >&2; exit 2 ;; esac
if [ -z "$vm" ]; then
    for c in "$here/../../build/vmrheo" "$(command -v vmrheo 2>/dev/null || true)"; do
        if [ -n "$c" ] && [ -x "$c" ]; then vm=$c; break; fi
    done
fi
[ -n "$vm" ] && [ -x "$vm" ] || { echo "run.sh: no vmrheo program (give --vmrheo PATH)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
log() { printf '[active, %s] %s\n' "$scale" "$1" >&2; }
GD=$'\xce\xb3\xcc\x87' # gamma with a dot above (UTF-8)

# The scales, as --set overrides of the .ini files (reduced: the files as they are).
#   full: the paper's rate-controlled protocol (examples/paper/README.md): N = 100, rates from
#   1e-5 to 1e-1 (12 points), strain 10 per point with 2 cut, 5 seeds.
case "$scale" in
smoke) S=(--set tissue.N=16 --set prepare.time_hot=5 --set flowcurve.min=1e-2 --set flowcurve.points=3
          --set flowcurve.point_strain=0.2 --set flowcurve.transient_strain=0.05 --set sweep.seeds=1) ;;
reduced) S=() ;;
full) S=(--set flowcurve.min=1e-5 --set flowcurve.points=12 --set flowcurve.point_strain=10
         --set flowcurve.transient_strain=2 --set sweep.seeds=1,2,3,4,5) ;;
esac
# the stress-controlled AOUP curves (aoup_stress.ini): persistence times and seeds, and the scale
STRESS_TAUS=(0 1 10)
case "$scale" in
smoke) STRESS_SEEDS=(1); SS=(--set tissue.N=16 --set prepare.time_hot=5 --set flowcurve.points=3 --set flowcurve.point_steps=2000) ;;
reduced) STRESS_SEEDS=(1 2); SS=() ;;
full) STRESS_SEEDS=(1 2 3 4 5); SS=(--set flowcurve.points=20 --set flowcurve.ramp=updown --set flowcurve.point_steps=5000000) ;;
esac
sweep() { # INI DIR [--set ...]
    local ini=$1 dir=$2; shift 2
    if [ "$tables_only" = 1 ]; then
        [ -s "$out/$dir/sweep.csv" ] || { echo "run.sh: --tables-only needs $out/$dir/sweep.csv" >&2; exit 2; }
        return 0
    fi
    log "sweep $ini -> $dir"
    local rc=0
    "$vm" sweep "$here/$ini" --out "$out/$dir" --workers "$workers" --quiet ${S[@]+"${S[@]}"} "$@" || rc=$?
    # exit 1: some points failed (manifest.json says which; sweep.csv holds the others): go on
    # with those, say so; anything else (a refused configuration, an interrupt) stops here
    if [ "$rc" -eq 1 ] && [ -s "$out/$dir/sweep.csv" ]; then
        log "WARNING: $dir: some points failed (see $dir/manifest.json); going on with the others"
        echo "$dir: failed points: $(grep -c '"state":[[:space:]]*"failed"' "$out/$dir/manifest.json")" >> "$out/warnings.txt"
    elif [ "$rc" -ne 0 ]; then
        exit "$rc"
    fi
}

# Seed means per (KEY, p0, gdot) of the rate-controlled rows of a sweep.csv with a key
# column: KEY,p0,T,gdot,sigma,sigma_err,seeds,steady_seeds,spread,control,steady (the
# columns of 'vmrheo fit' and 'vmrheo plot'; sigma_err is the standard error of the seed
# mean, spread = |sigma_seed1 - sigma_seed2| / mean for two seeds, generally the largest
# minus the smallest over the mean). Every row enters, steady or not: at the reduced scale
# most points are flagged steady = 0 (drift between the halves of a short point, README.md),
# and steady_seeds says how many were steady; the rows are marked steady = 1 for 'fit'.
# resolved = 1 when the mean exceeds twice its error (the larger of the standard error of the
# seeds and the points' own errors combined): at low rate and large activity the stress is
# lost in the active fluctuations, and such points enter neither the jumps nor the classes.
seed_means() { # CSV KEY
    awk -F, -v key="$2" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["control"] == "rate" {
            k = $c[key] "," $c["p0"] "," $c["T"] "," $c["gdot"]; x = $c["sigma"]
            s[k] += x; q[k] += x ^ 2; n[k]++; st[k] += $c["steady"]; e2[k] += $c["sigma_err"] ^ 2
            if (!(k in lo) || x < lo[k]) lo[k] = x; if (!(k in hi) || x > hi[k]) hi[k] = x }
        END { print key ",p0,T,gdot,sigma,sigma_err,seeds,steady_seeds,spread,resolved,control,steady"
            for (k in n) { m = s[k] / n[k]; v = n[k] > 1 ? (q[k] - n[k] * m * m) / (n[k] - 1) / n[k] : 0
                pe = sqrt(e2[k]) / n[k]; se = v > 0 ? sqrt(v) : 0
                printf "%s,%.10g,%.4g,%d,%d,%.3g,%d,rate,1\n", k, m, se, n[k], st[k],
                    (m != 0 ? (hi[k] - lo[k]) / m : 0), (m > 2 * (pe > se ? pe : se)) } }' "$1" |
        { read -r h; echo "$h"; sort -t, -k1,1g -k2,2g -k4,4g; }
}

# Per (KEY, p0) curve of a seed-means table: the largest rise of ln(sigma/gdot) between two
# consecutive rates (the stress jump, as 'vmrheo fit tau' takes gdot_c: the geometric mean
# of the two rates) and the stress ratio across it; then the G_max class of the curve by
# 'vmrheo fit classify' on the rows of that KEY value. Only resolved stresses enter: the
# means with resolved = 1, the rows whose sigma exceeds twice their sigma_err.
# Output: KEY,p0,gdot_lo,gdot_hi,gdot_c,sigma_lo,sigma_hi,stress_ratio,G_max,G_lo,G_hi,class,
# class_code,uncertain,G_low,label: class is fit classify's (DST G_max >= 2, CST, Newtonian-like
# G_max <= 1.2); label splits its Newtonian-like curves by G_low, the slope between the two
# lowest rates, into yield/thinning (G_low < 0.5) and Newtonian.
classes() { # MEANS KEY SWEEP_CSV OUT
    local means=$1 key=$2 csv=$3 res=$4 tmp
    tmp=$(mktemp -d)
    echo "$key,p0,gdot_lo,gdot_hi,gdot_c,sigma_lo,sigma_hi,stress_ratio,G_max,G_lo,G_hi,class,class_code,uncertain,G_low,label" > "$res"
    for kv in $(awk -F, -v key="$key" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $c[key] }' "$csv" | sort -gu); do
        # the rows of this value, all columns, for fit classify (seeds enter with their mean)
        awk -F, -v key="$key" -v kv="$kv" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
            $c[key] + 0 == kv + 0 && $c["sigma"] > 2 * $c["sigma_err"]' "$csv" > "$tmp/rows.csv"
        "$vm" fit classify "$tmp/rows.csv" --include-unsteady --out "$tmp/cls.csv" > /dev/null 2> "$tmp/cls.err" || : > "$tmp/cls.csv"
        awk -F, -v kv="$kv" -v key="$key" '
            FNR == 1 { f++; for (i = 1; i <= NF; i++) c[f, $i] = i; next }
            f == 1 && $c[1, key] + 0 == kv + 0 && $c[1, "resolved"] == 1 { p = $c[1, "p0"]; g = $c[1, "gdot"]; m = $c[1, "sigma"]
                if ((p in prev) && m > 0 && pm[p] > 0) { r = log(m / g) - log(pm[p] / prev[p])
                    if (!(p in best) || r > best[p]) { best[p] = r; glo[p] = prev[p]; ghi[p] = g; slo[p] = pm[p]; shi[p] = m } }
                if (!(p in g1)) { g1[p] = g; s1[p] = m } else if (!(p in g2)) { g2[p] = g; s2[p] = m }
                prev[p] = g; pm[p] = m; ps[p] = 1 }
            f == 2 && $c[2, "control"] == "rate" { cl[$c[2, "p0"] + 0] = $c[2, "G_max"] "," $c[2, "G_lo"] "," $c[2, "G_hi"] "," $c[2, "class"] "," ($c[2, "class"] == "DST" ? 2 : $c[2, "class"] == "CST" ? 1 : 0) "," $c[2, "uncertain"] }
            END { for (p in ps) { x = (p + 0 in cl) ? cl[p + 0] : "nan,nan,nan,unclassified,-1,1"
                    # G between the two lowest rates: a yield stress (G near 0) or a Newtonian
                    # liquid (G near 1) where G_max says no thickening
                    gl = (p in g2) && s1[p] > 0 && s2[p] > 0 ? log(s2[p] / s1[p]) / log(g2[p] / g1[p]) : "nan"
                    split(x, xx, ","); lab = xx[4]
                    if (lab == "Newtonian" && gl != "nan") lab = gl < 0.5 ? "yield/thinning" : "Newtonian"
                    if (p in best) printf "%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%s,%.3g,%s\n", kv, p, glo[p], ghi[p], sqrt(glo[p] * ghi[p]), slo[p], shi[p], shi[p] / slo[p], x, gl, lab
                    else printf "%s,%s,nan,nan,nan,nan,nan,nan,%s,%s,%s\n", kv, p, x, gl, lab } }' "$means" "$tmp/cls.csv"
    done | sort -t, -k1,1g -k2,2g >> "$res"
    rm -rf "$tmp"
}

# Per row of a class table over active.v0: T_eff of the free vertex (cells distribution) and
# the class of the thermal model's phase diagram there (nearest grid point in ln T and p0).
teff_table() { # CLASSES MODEL_PHASE
    local ini="$here/abp_flowcurves.ini" Dr xi T
    Dr=$("$vm" config "$ini" ${S[@]+"${S[@]}"} | awk -F' = ' '/^\[/{s=$1} s=="[active]" && $1=="Dr"{print $2}')
    xi=$("$vm" config "$ini" ${S[@]+"${S[@]}"} | awk -F' = ' '/^\[/{s=$1} s=="[dynamics]" && $1=="xi"{print $2}')
    T=$("$vm" config "$ini" ${S[@]+"${S[@]}"} | awk -F' = ' '/^\[/{s=$1} s=="[dynamics]" && $1=="T"{print $2}')
    awk -F, -v Dr="$Dr" -v xi="$xi" -v T0="$T" '
        FNR == 1 { f++; for (i = 1; i <= NF; i++) c[f, $i] = i; next }
        f == 1 { n++; v[n] = $c[1, "active.v0"]; p[n] = $c[1, "p0"]; lab[n] = $c[1, "label"]; G[n] = $c[1, "G_max"] }
        f == 2 { m++; mT[m] = $c[2, "T"]; mp[m] = $c[2, "p0"]; mG[m] = $c[2, "G_max"]; mc[m] = $c[2, "class"] }
        END { print "active.v0,p0,T_eff,measured_G_max,measured_label,model_T,model_p0,model_G_max,model_class"
            for (i = 1; i <= n; i++) { te = T0 + xi * v[i] * v[i] / (6 * Dr); lt = log(te > 1e-300 ? te : 1e-300)
                best = -1; for (j = 1; j <= m; j++) { d = (log(mT[j]) - lt) ^ 2 + 1e4 * (mp[j] - p[i]) ^ 2
                    if (best < 0 || d < bd) { best = j; bd = d } }
                printf "%s,%s,%.4g,%s,%s,%.3g,%.4f,%s,%s\n", v[i], p[i], te, G[i], lab[i], mT[best], mp[best], mG[best], mc[best] } }' "$1" "$2"
}

# The seed-to-seed spread: per seed the steepest G (per_seed.py, python3; skipped without it).
per_seed() { # CSV KEY OUT
    if command -v python3 > /dev/null; then python3 "$here/per_seed.py" "$1" "$2" > "$3"
    else log "no python3: $3 not written"; fi
}

flow_plot() { # MEANS KEY TITLE OUT [--where ...]
    local m=$1 k=$2 t=$3 o=$4; shift 4
    "$vm" plot "$m" "$@" --x gdot --y sigma --yerr sigma_err --group "$k" --logx --logy --legend bottom-right \
        --title "$t" --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$o" ||
        log "WARNING: plot failed: $o"
}

if [ "$what" = abp ] || [ "$what" = all ] || [ "$what" = map ]; then
    sweep abp_flowcurves.ini abp
    seed_means "$out/abp/sweep.csv" active.v0 > "$out/abp_means.csv"
    flow_plot "$out/abp_means.csv" active.v0 "ABP tissue, p0 = 3.9, Dr = 0.5 (groups: v0)" "$out/abp_flow"
    classes "$out/abp_means.csv" active.v0 "$out/abp/sweep.csv" "$out/abp_classes.csv"
    per_seed "$out/abp/sweep.csv" active.v0 "$out/abp_per_seed.csv"
fi
if [ "$what" = aoup ] || [ "$what" = all ]; then
    sweep aoup_flowcurves.ini aoup
    seed_means "$out/aoup/sweep.csv" active.tau > "$out/aoup_means.csv"
    flow_plot "$out/aoup_means.csv" active.tau "AOUP, T_a = 2e-4, p0 = 3.9 (groups: tau_p)" "$out/aoup_flow"
    classes "$out/aoup_means.csv" active.tau "$out/aoup/sweep.csv" "$out/aoup_classes.csv"
    per_seed "$out/aoup/sweep.csv" active.tau "$out/aoup_per_seed.csv"
fi
if [ "$what" = map ] || [ "$what" = all ]; then
    sweep abp_map.ini abp_map
    # the map: the p0 = 3.9 row of abp and the other rows of abp_map, one table
    { cat "$out/abp/sweep.csv"; tail -n +2 "$out/abp_map/sweep.csv"; } > "$out/map_sweep.csv"
    seed_means "$out/map_sweep.csv" active.v0 > "$out/map_means.csv"
    classes "$out/map_means.csv" active.v0 "$out/map_sweep.csv" "$out/map_classes.csv"
    per_seed "$out/map_sweep.csv" active.v0 "$out/map_per_seed.csv"
    # the class map: one series per class code (2 DST, 1 CST, 0 Newtonian-like, -1 too few points)
    "$vm" plot "$out/map_classes.csv" --x active.v0 --y p0 --group class_code --style points \
        --title "ABP class map (G_max): 2 DST, 1 CST, 0 Newtonian-like" --xlabel "v0" --ylabel "p0" \
        --legend outside --out "$out/map_classes" || log "WARNING: plot failed: map_classes"
    # the thermal model's phase diagram (model defaults), to lay the map over at T_eff
    "$vm" model phase --out "$out/model_phase.csv" > /dev/null || log "WARNING: model phase failed"
    # the model's class at the effective temperature of each (p0, v0) of the map: T_eff =
    # T + xi v0^2 / (6 Dr) (docs/physics.md "Effective temperature"; the model phase grid's
    # nearest point, T clamped to its range), next to the measured class
    teff_table "$out/map_classes.csv" "$out/model_phase.csv" > "$out/map_teff_model.csv"
fi
if [ "$what" = hertaeg ] || [ "$what" = all ]; then
    # Hertaeg et al.'s point in their conventions (hertaeg.ini): length distribution, KA = KP = 0.5,
    # t1.threshold = 0.07, v0 = 0.12 and 6 x 0.12
    sweep hertaeg.ini hertaeg
    seed_means "$out/hertaeg/sweep.csv" active.v0 > "$out/hertaeg_means.csv"
    flow_plot "$out/hertaeg_means.csv" active.v0 "Hertaeg et al.'s conventions, p0 = 3.9 (groups: v0, length)" "$out/hertaeg_flow"
    classes "$out/hertaeg_means.csv" active.v0 "$out/hertaeg/sweep.csv" "$out/hertaeg_classes.csv"
    per_seed "$out/hertaeg/sweep.csv" active.v0 "$out/hertaeg_per_seed.csv"
fi
if [ "$what" = aoup_stress ] || [ "$what" = all ]; then
    # one flow curve per (tau_p, seed), each point continuing from the previous one; running
    # again continues interrupted curves; the table: every flowcurve.csv with its tau_p and seed
    for tau in "${STRESS_TAUS[@]}"; do
        for seed in "${STRESS_SEEDS[@]}"; do
            d="$out/aoup_stress/tau${tau}_s${seed}"
            if [ "$tables_only" != 1 ]; then
                log "flowcurve aoup_stress.ini tau_p = $tau seed $seed -> ${d#"$out"/}"
                "$vm" flowcurve "$here/aoup_stress.ini" --quiet --set active.tau="$tau" --set tissue.seed="$seed" \
                    ${SS[@]+"${SS[@]}"} --out "$d"
            fi
            [ -s "$d/flowcurve.csv" ] || { echo "run.sh: no $d/flowcurve.csv" >&2; exit 2; }
        done
    done
    first=1
    for tau in "${STRESS_TAUS[@]}"; do
        for seed in "${STRESS_SEEDS[@]}"; do
            awk -F, -v OFS=, -v tau="$tau" -v hdr="$first" 'NR == 1 { if (hdr == 1) print $0, "active.tau"; next }
                { print $0, tau }' "$out/aoup_stress/tau${tau}_s${seed}/flowcurve.csv"
            first=0
        done
    done > "$out/aoup_stress/flowcurves.csv"
    "$vm" plot "$out/aoup_stress/flowcurves.csv" --x gdot --xerr gdot_err --y sigma --group active.tau --style points \
        --logx --logy --legend bottom-right --title "AOUP under stress control, T_a = 2e-4, p0 = 3.9 (groups: tau_p)" \
        --xlabel "shear rate ${GD}" --ylabel "shear stress #gs" --out "$out/aoup_stress/flow" || log "WARNING: plot failed: aoup_stress"
fi
# The constitutive model at an effective temperature (docs/validation.md "The thermal model at
# the effective temperature"): every row of the ABP tables relabelled with T = T_eff of the free
# vertex, T + xi v0^2 / (6 Dr), and of the AOUP table with the caged-vertex T_a / (1 + k tau_p /
# xi) (k = --cage-k, a guess: docs/physics.md "Effective temperature"), then 'vmrheo fit hb'
# (yield stresses, p0*(T_eff)) and 'vmrheo fit fstar' (sigma* per curve, on the rate-controlled
# rows), and the measured classes laid over the thermal model's (T, p0) phase diagram.
cfg() { # INI SECTION KEY
    "$vm" config "$here/$1" ${S[@]+"${S[@]}"} | awk -F' = ' -v s="[$2]" -v k="$3" '/^\[/{c=$1} c==s && $1==k{print $2}'
}
relabel_T() { # CSV KEY abp|aoup Dr xi T Ta: the CSV with its T column (by name) set to T_eff of the row
    awk -F, -v OFS=, -v key="$2" -v mode="$3" -v Dr="$4" -v xi="$5" -v T0="$6" -v Ta="$7" -v k="$cage_k" '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
        { x = $c[key]; $c["T"] = sprintf("%.10g", mode == "abp" ? T0 + xi * x * x / (6 * Dr) : T0 + Ta / (1 + k * x / xi)); print }' "$1"
}
if [ "$what" = teff ] || [ "$what" = all ]; then
    for f in map_sweep.csv aoup_stress/flowcurves.csv map_classes.csv model_phase_boundaries.csv; do
        [ -s "$out/$f" ] || { echo "run.sh: teff needs $out/$f (run.sh map and aoup_stress first, same --out)" >&2; exit 2; }
    done
    mkdir -p "$out/teff"
    Dr=$(cfg abp_flowcurves.ini active Dr); xi=$(cfg abp_flowcurves.ini dynamics xi); T0=$(cfg abp_flowcurves.ini dynamics T)
    Ta=$(cfg aoup_flowcurves.ini active T); xa=$(cfg aoup_flowcurves.ini dynamics xi); Ta0=$(cfg aoup_flowcurves.ini dynamics T)
    relabel_T "$out/map_sweep.csv" active.v0 abp "$Dr" "$xi" "$T0" 0 > "$out/teff/abp_teff.csv"
    relabel_T "$out/aoup_stress/flowcurves.csv" active.tau aoup 1 "$xa" "$Ta0" "$Ta" > "$out/teff/aoup_teff.csv"
    log "fit hb (p0*(T_eff)) and fstar (sigma*(T_eff)) on the relabelled tables"
    "$vm" fit hb "$out/teff/abp_teff.csv" --auto --include-unsteady --out "$out/teff/abp_hb.ini" \
        > "$out/teff/abp_hb.log" 2>&1 || log "WARNING: fit hb failed (abp_hb.log)"
    # sigma*: ABP from its rate-controlled curves, AOUP from the stress-controlled ones (the
    # seeds of a tau_p pooled); the T labels only group the curves here
    "$vm" fit fstar "$out/teff/abp_teff.csv" --control rate --include-unsteady --out "$out/teff/abp_fstar.ini" \
        > "$out/teff/abp_fstar.log" 2>&1 || log "WARNING: fit fstar abp failed (abp_fstar.log)"
    "$vm" fit fstar "$out/teff/aoup_teff.csv" --control stress --include-unsteady --out "$out/teff/aoup_fstar.ini" \
        > "$out/teff/aoup_fstar.log" 2>&1 || log "WARNING: fit fstar aoup failed (aoup_fstar.log)"
    # the model's constants (defaults: the paper's), for p0*(T) = c [1 - a ln(1 + b T)] and
    # sigma* = kappa T^1.5 (p0 - p0m)^1.5, inverted for the temperature each measurement needs
    eval "$("$vm" model params | awk -F' = ' '$1 ~ /^(c|a|b|kappa|p0m)$/ { printf "M_%s=%s\n", $1, $2 }')"
    # p0*(T_eff), bracketed by the classes: in the model a curve thickens (DST, CST; or shows
    # only its solid branch, 'yield', when its liquid branch is below the rate window) for
    # p0 < p0*(T) and is Newtonian-like above, so p0* lies above the largest thickening p0 below
    # the first Newtonian-like one and below that one; then the model temperatures at which its
    # p0*(T) = c [1 - a ln(1 + b T)] meets the bracket: T_fit_lo < T_fit < T_fit_hi, next to
    # the free-vertex T_eff and the model's p0*(T_eff)
    awk -F, -v c="$M_c" -v a="$M_a" -v b="$M_b" -v Dr="$Dr" -v xi="$xi" -v T0="$T0" '
        NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
        { v = $h["active.v0"]; p = $h["p0"]; V[v] = 1; n++; rv[n] = v; rp[n] = p; lb = $h["label"]
          rn[n] = (lb ~ /^Newtonian/ || lb ~ /^thinning/); ok[n] = (lb != "" && lb != "nan" && lb != "too few points")
          if (ok[n] && rn[n] && (!(v in hi) || p < hi[v])) hi[v] = p }
        function Tof(p) { return (exp((1 - p / c) / a) - 1) / b }
        END { for (i = 1; i <= n; i++) { v = rv[i]
                if (ok[i] && !rn[i] && (!(v in hi) || rp[i] < hi[v]) && (!(v in lo) || rp[i] > lo[v])) lo[v] = rp[i] }
            print "active.v0,T_eff,pstar_above,pstar_below,model_pstar_at_T_eff,T_fit_lo,T_fit_hi"
            for (v in V) { te = T0 + xi * v * v / (6 * Dr)
                printf "%s,%.4g,%s,%s,%.4f,%s,%s\n", v, te, (v in lo) ? lo[v] : "nan", (v in hi) ? hi[v] : "nan",
                    c * (1 - a * log(1 + b * te)), (v in hi) ? sprintf("%.3g", Tof(hi[v])) : 0,
                    (v in lo) ? sprintf("%.3g", Tof(lo[v])) : "inf" } }' "$out/map_classes.csv" |
        { read -r l; echo "$l"; sort -t, -k1,1g; } > "$out/teff/pstar_bracket.csv"
    # sigma* per curve, and the temperature at which the model has that sigma*
    for m in abp aoup; do
        [ -s "$out/teff/${m}_fstar_fstar.csv" ] || continue
        awk -F, -v k="$M_kappa" -v pm="$M_p0m" 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; print $0 ",T_model_sigma_star"; next }
            { p = $h["p0"]; s = $h["sigma_star"]; t = (p > pm && s > 0) ? (s / (k * (p - pm) ^ 1.5)) ^ (2 / 3) : "nan"
              print $0 "," t }' "$out/teff/${m}_fstar_fstar.csv" > "$out/teff/${m}_sigma_star.csv"
    done
    # AOUP: each curve's tau_p (from its T label) and the cage stiffness that the caged-vertex
    # form T(tau_p) = T(0) / (1 + k tau_p / xi) gives against the tau_p = 0 curve
    if [ -s "$out/teff/aoup_sigma_star.csv" ]; then
        awk -F, -v Ta="$Ta" -v T0="$Ta0" -v k="$cage_k" -v xi="$xa" 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
            { t = $h["T"] - T0; tau = (t > 0 && k > 0) ? xi * (Ta / t - 1) / k : 0; if (tau < 1e-9) tau = 0
              n++; TT[n] = tau; Ts[n] = $h["T_model_sigma_star"]; S[n] = $h["sigma_star"]; E[n] = $h["sigma_star_err"]
              if (tau == 0) T00 = Ts[n] }
            END { print "active.tau,sigma_star,sigma_star_err,T_model_sigma_star,T_ratio_to_tau0,cage_k_fit"
                for (i = 1; i <= n; i++) { r = (T00 > 0) ? Ts[i] / T00 : "nan"
                    kf = (TT[i] > 0 && T00 > 0 && Ts[i] > 0) ? sprintf("%.3g", xi * (T00 / Ts[i] - 1) / TT[i]) : "nan"
                    printf "%.6g,%s,%s,%s,%s,%s\n", TT[i], S[i], E[i], Ts[i], r, kf } }' "$out/teff/aoup_sigma_star.csv" |
            { read -r l; echo "$l"; sort -t, -k1,1g; } > "$out/teff/aoup_tau_fit.csv"
    fi
    # the picture: the model's DST-CST and CST-Newtonian lines in the (T, p0) plane with the
    # measured classes of the map at (T_eff, p0)
    # (the model's CST-Newtonian line is its p0*(T): Newtonian above, thickening below, DST below
    # the DST-CST line; a yield stress only at T = 0)
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; print "T,p0,series"; next }
        { if ($h["p0_dst_cst"] != "nan" && $h["p0_dst_cst"] != "") print $h["T"] "," $h["p0_dst_cst"] ",model DST-CST"
          if ($h["p0_cst_newtonian"] != "nan" && $h["p0_cst_newtonian"] != "") print $h["T"] "," $h["p0_cst_newtonian"] ",model CST-Newtonian" }' \
        "$out/model_phase_boundaries.csv" > "$out/teff/model_lines.csv"
    awk -F, -v Dr="$Dr" -v xi="$xi" -v T0="$T0" 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; print "T,p0,series"; next }
        { v = $h["active.v0"]; te = T0 + xi * v * v / (6 * Dr); if (te <= 0) next
          print sprintf("%.6g", te) "," $h["p0"] ",ABP " $h["label"] }' "$out/map_classes.csv" > "$out/teff/abp_points.csv"
    "$vm" plot "$out/teff/model_lines.csv" "$out/teff/abp_points.csv" --x T --y p0 --group series --style lines --style points \
        --logx --legend outside --width 1100 --title "ABP map at T_eff = xi v0^2/(6 Dr); thermal model lines" \
        --xlabel "T (model), T_eff (ABP)" --ylabel "p0" --out "$out/teff/phase_overlay" ||
        log "WARNING: plot failed: phase_overlay"
fi
log "done: tables and plots in $out"
