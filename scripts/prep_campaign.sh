#!/bin/sh
# Preparation convergence campaign (docs/validation.md, "Preparation convergence"):
# `vmrheo prepare` for every (N, p0, seed), one CSV row per preparation from its
# prepare.json. Rows already in the CSV are skipped, so an interrupted campaign
# continues where it stopped.
#
#   scripts/prep_campaign.sh [CSV]
#   scripts/prep_campaign.sh --summary [CSV]   # the markdown table of docs/validation.md
#   env: VMRHEO (binary, default build/vmrheo), NS ("400 1600"), P0S ("3.80 3.88 4.05"),
#        SEEDS ("1 ... 20"), JOBS (parallel preparations, default 1), NICE (default 5),
#        EXTRA (more --set options, e.g. "--set prepare.minimizer=fire2"), TAG (a label column)
set -eu
VMRHEO=${VMRHEO:-build/vmrheo}
NICE=${NICE:-5}
EXTRA=${EXTRA:-}
TAG=${TAG:-default}

# one preparation: prints its CSV row
one() {
    N=$1 p0=$2 seed=$3
    d="$WORK/N${N}_p${p0}_s${seed}"
    rc=0
    # shellcheck disable=SC2086
    nice -n "$NICE" "$VMRHEO" prepare --quiet --set tissue.N="$N" --set tissue.p0="$p0" --set tissue.seed="$seed" \
        --set prepare.allow_unconverged=1 $EXTRA --out "$d" >/dev/null 2>"$d.err" || rc=$?
    python3 - "$d/prepare.json" "$TAG" "$N" "$p0" "$seed" "$rc" <<'EOF'
import json, sys
path, tag, N, p0, seed, rc = sys.argv[1:]
try:
    p = json.load(open(path))["prepare"]
except (OSError, ValueError, KeyError):
    print(f"{tag},{N},{p0},{seed},,,,,,,,,,,{rc}")
    sys.exit(0)
g = lambda k: p.get(k, "")
print(f"{tag},{N},{p0},{seed},{int(p['converged'])},{g('fire_iterations')},{g('max_force'):.3g},"
      f"{g('max_force_vertex'):.3g},{g('fire_t1_events')},{g('fire_t1_refused')},{g('fourfold_vertices')},"
      f"{g('short_edges')},{g('energy'):.6g},{g('wall_seconds'):.2f},{rc}")
EOF
    rm -rf "$d" "$d.err"
}

if [ "${1:-}" = --summary ]; then # the table of docs/validation.md from a campaign CSV
    python3 - "${2:-docs/data/prep_campaign.csv}" <<'EOF'
import csv, statistics, sys
from collections import defaultdict
g = defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    g[(r["tag"], int(r["N"]), r["p0"])].append(r)
print("| tag | N | p0 | converged | iterations median / max | T1s in FIRE median / max | fourfold median / max | wall s median / max |")
print("|---|---|---|---|---|---|---|---|")
for (tag, N, p0), rs in sorted(g.items()):
    ok = [r for r in rs if r["converged"] == "1"]
    col = lambda k, f=int: [f(r[k]) for r in rs if r[k] != ""]
    mm = lambda v, fmt="%d": (fmt % statistics.median(v)) + " / " + (fmt % max(v)) if v else "-"
    print(f"| {tag} | {N} | {p0} | {len(ok)} of {len(rs)} | {mm(col('iterations'))} | {mm(col('fire_t1_events'))} "
          f"| {mm(col('fourfold_vertices'))} | {mm(col('wall_seconds', float), '%.1f')} |")
EOF
    exit 0
fi
if [ "${1:-}" = --one ]; then # a worker of the parallel mode (WORK set by the parent)
    shift
    one "$@"
    exit 0
fi

CSV=${1:-docs/data/prep_campaign.csv}
NS=${NS:-"400 1600"}
P0S=${P0S:-"3.80 3.88 4.05"}
SEEDS=${SEEDS:-$(seq 1 20)}
JOBS=${JOBS:-1}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/prep_campaign.XXXXXX")
trap 'rm -rf "$WORK"' EXIT INT TERM
mkdir -p "$(dirname "$CSV")"
[ -s "$CSV" ] || echo "tag,N,p0,seed,converged,iterations,max_force,max_force_vertex,fire_t1_events,fire_t1_refused,fourfold_vertices,short_edges,energy,wall_seconds,exit" >"$CSV"

todo="$WORK/todo"
: >"$todo"
for N in $NS; do
    for p0 in $P0S; do
        for seed in $SEEDS; do
            grep -q "^$TAG,$N,$p0,$seed," "$CSV" || echo "$N $p0 $seed" >>"$todo"
        done
    done
done
echo "prep_campaign: $(wc -l <"$todo") preparations, $JOBS at a time, into $CSV" >&2
export WORK VMRHEO NICE EXTRA TAG
if [ "$JOBS" -gt 1 ]; then
    # rows are appended as preparations finish (each line is one short write)
    # shellcheck disable=SC2016
    xargs -P "$JOBS" -L 1 sh -c '"$0" --one "$@" >>"'"$CSV"'"' "$0" <"$todo"
else
    while read -r N p0 seed; do
        one "$N" "$p0" "$seed" >>"$CSV"
    done <"$todo"
fi
