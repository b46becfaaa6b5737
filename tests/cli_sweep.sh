#!/usr/bin/env bash
# vmrheo sweep: local pool, MPI (mpirun -np 2) giving the same table, resume
# after the pool or mpirun is killed mid-way (only the missing points run
# again), and retry of a failed point.
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_sweep.XXXXXX")
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
kill_group_after_two() { # sweep dir, pid of a setsid'd process: SIGKILL its group once 2 points are done
  local i n
  for i in $(seq 1 3000); do
    n=$(ls "$1"/points/*/result.json 2>/dev/null | wc -l)
    [ "$n" -ge 2 ] && break
    sleep 0.01
  done
  kill -9 -- -"$2" 2>/dev/null; wait "$2" 2>/dev/null
}
cat > "$T/sw.ini" <<INI
[tissue]
N = 100
[prepare]
time_hot = 5
max_iter = 20000
# p0 = 4.0, seed 1 needs 107961 iterations; this test is about the pool, not the preparation
allow_unconverged = 1
[sweep]
p0 = 3.8, 4.0
seeds = 1, 2
values = 0.003, 0.01
[flowcurve]
point_strain = 1
transient_strain = 0.3
[run]
checkpoint_every = 5000
INI

"$V" sweep "$T/sw.ini" --out "$T/pool" --workers 2 --quiet; rc=$?
check "pool sweep exits 0" "[ $rc -eq 0 ]"
check "sweep.csv has 8 points" "[ \$(tail -n +2 '$T/pool/sweep.csv' | wc -l) -eq 8 ]"
check "sweep.csv header" "head -1 '$T/pool/sweep.csv' | grep -q 'control,direction,target,p0,T,seed,sigma,sigma_err,gdot,gdot_err,eta,eta_err,strain,steps,steady'"
check "manifest: all done" "python3 -c \"import json; m=json.load(open('$T/pool/manifest.json')); assert m['summary']['done']==8 and all(p['state']=='done' for p in m['points'])\""

check "result.json records the invariant checks" "python3 - '$T/pool' <<'PY'
import glob,json,sys
rs=glob.glob(sys.argv[1]+'/points/*/result.json'); assert len(rs)==8, rs
for f in rs:
    r=json.load(open(f)); assert r['checks']>=1 and 0<=r['checks_with_self_intersecting_cells']<=r['checks'], (f,r)
PY"
# a result.json of an earlier version (without those keys) still counts as done
cp -r "$T/pool" "$T/old"
r0=$(ls -d "$T"/old/points/*/ | head -1)
python3 - "$r0/result.json" <<'PY'
import json,sys
r=json.load(open(sys.argv[1])); del r['checks']; del r['checks_with_self_intersecting_cells']
json.dump(r,open(sys.argv[1],'w'))
PY
touch -d '2000-01-01' "$r0/timeseries.csv"
"$V" sweep "$T/sw.ini" --out "$T/old" --workers 2 --quiet
check "older result.json is not rerun" "[ \$(stat -c %Y '$r0/timeseries.csv') -lt 1000000000 ] && cmp -s '$T/pool/sweep.csv' '$T/old/sweep.csv'"

# one worker gives the same table: points do not depend on where they run
"$V" sweep "$T/sw.ini" --out "$T/one" --workers 1 --quiet
check "1 worker = 2 workers" "cmp -s '$T/pool/sweep.csv' '$T/one/sweep.csv'"

# MPI with dynamic load balancing
if command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  # OpenMPI's own allocations (dlopen'ed components) are not ours to check for leaks
  [ -n "${VMR_SANITIZE_BUILD:-}" ] && export ASAN_OPTIONS=detect_leaks=0
  mpirun -np 2 "$V" sweep "$T/sw.ini" --out "$T/mpi" --quiet > "$T/mpi.log" 2>&1; rc=$?
  unset ASAN_OPTIONS
  check "mpirun -np 2 exits 0" "[ $rc -eq 0 ] || { cat '$T/mpi.log'; false; }"
  check "MPI table equals the local pool's" "cmp -s '$T/pool/sweep.csv' '$T/mpi/sweep.csv'"
  # mpirun and its ranks killed (SIGKILL, process group) once two points are
  # done: the manifest written on the way shows them, and a second mpirun
  # runs only the missing points and gives the same table
  [ -n "${VMR_SANITIZE_BUILD:-}" ] && export ASAN_OPTIONS=detect_leaks=0
  setsid mpirun -np 2 "$V" sweep "$T/sw.ini" --out "$T/mkill" --quiet > "$T/mkill.log" 2>&1 &
  pid=$!
  kill_group_after_two "$T/mkill" $pid
  sleep 0.2
  before=$(ls "$T"/mkill/points/*/result.json 2>/dev/null | wc -l)
  check "MPI: killed mid-way ($before of 8 done)" "[ $before -ge 2 ] && [ $before -lt 8 ]"
  check "MPI: the manifest shows finished points during the run" "python3 -c \"import json; m=json.load(open('$T/mkill/manifest.json')); s=m['summary']; assert s['done'] >= 1 and s['done'] + s['running'] + s['pending'] == 8, s\""
  stat -c '%n %Y %i' "$T"/mkill/points/*/result.json > "$T/mbefore.txt"
  mpirun -np 2 "$V" sweep "$T/sw.ini" --out "$T/mkill" --quiet >> "$T/mkill.log" 2>&1; rc=$?
  unset ASAN_OPTIONS
  check "MPI: resumed sweep exits 0" "[ $rc -eq 0 ] || { cat '$T/mkill.log'; false; }"
  check "MPI: done points were not run again" "stat -c '%n %Y %i' \$(cut -d' ' -f1 '$T/mbefore.txt') | cmp -s - '$T/mbefore.txt'"
  check "MPI: resumed table equals the uninterrupted one" "cmp -s '$T/pool/sweep.csv' '$T/mkill/sweep.csv'"
  check "MPI: final manifest all done" "python3 -c \"import json; m=json.load(open('$T/mkill/manifest.json')); assert m['summary']['done']==8\""
else
  echo "FAIL mpirun not installed"; fail=1
fi

# kill the whole pool (SIGKILL, process group) once two points are done
setsid "$V" sweep "$T/sw.ini" --out "$T/kill" --workers 2 --quiet &
pid=$!
kill_group_after_two "$T/kill" $pid
before=$(ls "$T"/kill/points/*/result.json 2>/dev/null | wc -l)
check "killed mid-way ($before of 8 done)" "[ $before -ge 2 ] && [ $before -lt 8 ]"
stat -c '%n %Y %i' "$T"/kill/points/*/result.json > "$T/before.txt"
"$V" sweep "$T/sw.ini" --out "$T/kill" --workers 2 --quiet; rc=$?
check "resumed sweep exits 0" "[ $rc -eq 0 ]"
check "done points were not run again" "stat -c '%n %Y %i' \$(cut -d' ' -f1 '$T/before.txt') | cmp -s - '$T/before.txt'"
check "resumed table equals the uninterrupted one" "cmp -s '$T/pool/sweep.csv' '$T/kill/sweep.csv'"

# a failing point is reported, then retried
mkdir -p "$T/failing/points"
: > "$T/failing/points/pt0005"        # a file where the point's directory should go
"$V" sweep "$T/sw.ini" --out "$T/failing" --workers 2 --quiet 2>/dev/null; rc=$?
check "failed point: exit 1" "[ $rc -eq 1 ]"
check "failed point: manifest says failed" "python3 -c \"import json; m=json.load(open('$T/failing/manifest.json')); assert m['points'][5]['state']=='failed' and m['summary']['done']==7\""
rm "$T/failing/points/pt0005"
"$V" sweep "$T/sw.ini" --out "$T/failing" --workers 2 --quiet; rc=$?
check "retry completes" "[ $rc -eq 0 ]"
check "retried table equals the uninterrupted one" "cmp -s '$T/pool/sweep.csv' '$T/failing/sweep.csv'"

# sweep.key: an axis over any numeric key, outermost, a column named by it
cat > "$T/key0.ini" <<INI
[tissue]
N = 16
[active]
model = abp
Dr = 0.5
[sweep]
seeds = 1, 2
values = 0.01, 0.03
[flowcurve]
point_strain = 0.2
transient_strain = 0.05
INI
sed 's/^values = 0.01, 0.03$/values = 0.01, 0.03\nkey = active.v0\nkey_values = 0, 0.1/' "$T/key0.ini" > "$T/key.ini"
"$V" sweep "$T/key0.ini" --out "$T/key0" --workers 2 --quiet; rc0=$?
"$V" sweep "$T/key.ini" --out "$T/key" --workers 2 --quiet; rc=$?
check "key sweep exits 0" "[ $rc0 -eq 0 ] && [ $rc -eq 0 ]"
check "2-value key: twice the points" "[ \$(tail -n +2 '$T/key0/sweep.csv' | wc -l) -eq 4 ] && [ \$(tail -n +2 '$T/key/sweep.csv' | wc -l) -eq 8 ]"
check "column named by the key, its values outermost" "python3 - '$T/key/sweep.csv' <<'PY'
import csv,sys
rows=list(csv.DictReader(open(sys.argv[1])))
assert list(rows[0].keys())[-1]=='active.v0', rows[0].keys()
assert [float(r['active.v0']) for r in rows]==[0.0]*4+[0.1]*4, [r['active.v0'] for r in rows]
PY"
# the v0 = 0 half is the sweep without the key (same points, streams, tissues)
check "key value 0 reproduces the sweep without the key" "python3 - '$T/key/sweep.csv' '$T/key0/sweep.csv' <<'PY'
import csv,sys
a=list(csv.DictReader(open(sys.argv[1]))); b=list(csv.DictReader(open(sys.argv[2])))
assert len(b)==4 and list(a[0].keys())==list(b[0].keys())+['active.v0'], (a[0].keys(), b[0].keys())
for r,q in zip(a[:4],b):
    assert {k:r[k] for k in q}==q, (r,q)
PY"
check "v0 = 0.1 changes the stress" "! cmp -s <(cut -d, -f8 '$T/key/sweep.csv' | sed -n 2,5p) <(cut -d, -f8 '$T/key/sweep.csv' | sed -n 6,9p)"
check "manifest records the key per point" "python3 -c \"import json; m=json.load(open('$T/key/manifest.json')); assert [p['active.v0'] for p in m['points']]==[0]*4+[0.1]*4\""
check "a tissue prepared per key value" "[ -f '$T/key/prepared/p0_3.9_seed_1_active.v0_0.1.state' ] && [ -f '$T/key/prepared/p0_3.9_seed_2_active.v0_0.state' ]"
"$V" sweep "$T/key.ini" --out "$T/keyu" --set sweep.key=active.vv --quiet 2> "$T/keyu.err"; rc=$?
check "unknown sweep.key: exit 2 naming it" "[ $rc -eq 2 ] && grep -q \"unknown key 'active.vv'\" '$T/keyu.err'"
"$V" sweep "$T/key.ini" --out "$T/keyu" --set sweep.key_values=0,-1 --quiet 2> "$T/keyu.err"; rc=$?
check "out-of-range key value: exit 2 naming key and value" "[ $rc -eq 2 ] && grep -q 'active.v0 = -1' '$T/keyu.err'"
"$V" sweep "$T/key.ini" --out "$T/keyu" --set sweep.key=tissue.p0 --quiet 2> "$T/keyu.err"; rc=$?
check "sweep.key = tissue.p0 refused (sweep.p0 sets it)" "[ $rc -eq 2 ] && grep -q 'sweep.p0' '$T/keyu.err'"
"$V" sweep "$T/key.ini" --out "$T/keyu" --set sweep.key= --quiet 2> "$T/keyu.err"; rc=$?
check "key_values without a key refused" "[ $rc -eq 2 ] && grep -q 'sweep.key is empty' '$T/keyu.err'"
"$V" sweep "$T/key.ini" --out "$T/keyu" --set sweep.key=active.distribution --quiet 2> "$T/keyu.err"; rc=$?
check "a choice key refused (not numeric)" "[ $rc -eq 2 ] && grep -q 'not a numeric key' '$T/keyu.err'"

# failed points are left out of sweep.csv, and the others keep their own
# indices in its point column (points/ptNNNN, manifest.json): T = 3 blows up
"$V" sweep --set tissue.N=36 --set prepare.time_hot=2 --set sweep.T=3,1e-3 --set sweep.values=0.01,0.02 \
  --set flowcurve.point_strain=0.2 --set flowcurve.transient_strain=0.05 --set sweep.workers=1 --quiet \
  --out "$T/fail" 2> "$T/fail.err"; rc=$?
check "a sweep with failed points exits 1" "[ $rc -eq 1 ]"
check "sweep.csv numbers the finished points by their indices" "python3 - '$T/fail' <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + '/sweep.csv')))
m = json.load(open(sys.argv[1] + '/manifest.json'))
done = [p['index'] for p in m['points'] if p['state'] == 'done']
assert done == [2, 3], done
assert [int(r['point']) for r in rows] == done, [r['point'] for r in rows]
assert [float(r['T']) for r in rows] == [1e-3, 1e-3]
EOF"

rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_sweep: all passed" || echo "cli_sweep: FAILED"
exit $fail
