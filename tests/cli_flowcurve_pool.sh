#!/usr/bin/env bash
# A flow curve whose points start from the prepared state runs them in worker
# processes (flowcurve.workers): the table equals the one of a single process
# bit for bit, the worker count is not part of the configuration a rerun must
# match, an interrupted pool continues to the same table, and points that
# continue from the previous one ignore it.
V=$1; B=$2; NAME=cli_flowcurve_pool
. "$(dirname "$0")/clilib.sh"
C=(--quiet --set tissue.N=36 --set prepare.time_hot=2 --set flowcurve.start=prepared --set flowcurve.points=4
   --set flowcurve.min=3e-3 --set flowcurve.point_strain=0.6 --set flowcurve.transient_strain=0.2)
"$V" flowcurve "${C[@]}" --set flowcurve.workers=1 --out "$D/w1" || fail "workers = 1"
"$V" flowcurve "${C[@]}" --set flowcurve.workers=2 --out "$D/w2" || fail "workers = 2"
cmp -s "$D/w1/flowcurve.csv" "$D/w2/flowcurve.csv" || fail "2 workers give another table"
python3 -c "import json,sys; s=[p['state'] for p in json.load(open(sys.argv[1]))['points']]; assert s==['done']*4, s" \
    "$D/w2/flowcurve.json" || fail "manifest states"
# a rerun with another worker count continues (nothing to do) instead of refusing
"$V" flowcurve "${C[@]}" --set flowcurve.workers=3 --out "$D/w2" || fail "rerun with 3 workers refused"
cmp -s "$D/w1/flowcurve.csv" "$D/w2/flowcurve.csv" || fail "rerun changed the table"
# interrupted while its workers run (SIGINT to the process group), then continued
setsid "$V" flowcurve "${C[@]}" --set flowcurve.point_strain=3 --set flowcurve.workers=2 --out "$D/int" 2>"$D/int.err" &
pid=$!
for _ in $(seq 1 100); do ls "$D"/int/points/p00*/timeseries.csv.partial >/dev/null 2>&1 && break; sleep 0.1; done
sleep 0.5
kill -INT -- -"$pid" 2>/dev/null
wait "$pid"; rc=$?
[ "$rc" -eq 130 ] || [ "$rc" -eq 0 ] || { cat "$D/int.err"; fail "interrupted pool: exit $rc"; }
"$V" flowcurve "${C[@]}" --set flowcurve.point_strain=3 --set flowcurve.workers=2 --out "$D/int" || fail "continue"
"$V" flowcurve "${C[@]}" --set flowcurve.point_strain=3 --set flowcurve.workers=1 --out "$D/ref" || fail "reference"
cmp -s "$D/int/flowcurve.csv" "$D/ref/flowcurve.csv" || fail "the continued pool differs from one process"
echo "$NAME: ok (interrupted run exit $rc)"
