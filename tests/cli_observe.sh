#!/usr/bin/env bash
# Observables from the CLI: solid fractions in the time series, histograms,
# frames and HDF5 / VTK frames (with a ParaView collection) during a run, snapshot and export of a state,
# per-point histograms and solid fractions of a flow curve.
set -u
V=$1; B=$2
T=$(mktemp -d "$B/testtmp_observe.XXXXXX")
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
"$V" run --quiet --set tissue.N=64 --set prepare.time_hot=5 --set run.strain=1.5 --set shear.rate=0.02 \
  --set observe.from_strain=0.5 --set observe.frame_every_strain=0.5 --set observe.frame_field=perimeter_class \
  --set observe.trajectory_every=2500 --out "$T/r"; rc=$?
check "run with observers exits 0" "[ $rc -eq 0 ]"
check "time series has the solid fractions" "head -1 '$T/r/timeseries.csv' | grep -q 'frac_solid_perimeter,frac_solid_stress\(,\|$\)'"
check "fractions lie in [0, 1]" "awk -F, 'NR>1 && (\$11<0 || \$11>1 || \$12<0 || \$12>1) {bad=1} END {exit bad}' '$T/r/timeseries.csv'"
check "four frames (strain 0, 0.5, 1, 1.5)" "[ \$(ls '$T/r/frames/'*.png | wc -l) -eq 4 ]"
check "frames are PNG" "head -c 8 '$T/r/frames/frame_00000.png' | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a'"
check "HDF5 frames every 2500 steps (0..7500)" "[ \$(ls '$T/r/trajectory/'*.h5 | wc -l) -eq 4 ]"
check "HDF5 signature" "head -c 8 '$T/r/trajectory/frame_0000002500.h5' | od -An -tx1 | grep -q '89 48 44 46 0d 0a 1a 0a'"
check "stress histogram: header and 80 bins" "[ \"\$(head -1 '$T/r/stress_hist.csv')\" = 'bin_lo,bin_hi,center,count,density' ] && [ \$(tail -n +2 '$T/r/stress_hist.csv' | wc -l) -eq 80 ]"
check "histogram counts = cells x rows after strain 0.5" "python3 - '$T/r' <<'PY'
import csv,sys
d=sys.argv[1]
rows=[r for r in csv.DictReader(open(d+'/timeseries.csv')) if float(r['strain'])>=0.5*(1-1e-9)]
h=list(csv.DictReader(open(d+'/stress_hist.csv')))
tot=sum(float(r['count']) for r in h)
assert tot <= 64*len(rows) and tot >= 0.9*64*len(rows), (tot, len(rows))
o=list(csv.DictReader(open(d+'/orientation.csv')))
assert sum(int(float(r['count'])) for r in o) == 64*len(rows)
PY"
check "histogram plots" "[ -s '$T/r/stress_hist.png' ] && [ -s '$T/r/orientation.svg' ]"

# VTK frames with a ParaView collection: every frame listed once, in time order
"$V" run --quiet --set tissue.N=64 --set prepare.time_hot=5 --set run.strain=0.3 --set shear.rate=0.02 \
  --set observe.trajectory_every=500 --set observe.trajectory_format=both --out "$T/pv"; rc=$?
check "vtp trajectory run exits 0" "[ $rc -eq 0 ] && [ \$(ls '$T/pv/trajectory/'*.vtp | wc -l) -eq 4 ] && [ \$(ls '$T/pv/trajectory/'*.h5 | wc -l) -eq 4 ]"
check "trajectory.pvd lists the 4 frames at step x dt" "python3 - '$T/pv/trajectory' <<'PY'
import sys, os, xml.etree.ElementTree as ET
d = sys.argv[1]
ds = ET.parse(d + '/trajectory.pvd').getroot().find('Collection').findall('DataSet')
files = [e.get('file') for e in ds]; ts = [float(e.get('timestep')) for e in ds]
assert files == sorted(f for f in os.listdir(d) if f.endswith('.vtp')), files
assert ts == [0.0, 5.0, 10.0, 15.0], ts
for f in files:
    ET.parse(d + '/' + f)  # each frame is well-formed XML
PY"
"$V" run --quiet --set tissue.N=64 --set prepare.time_hot=5 --set run.strain=0.3 --set shear.rate=0.02 \
  --set observe.trajectory_every=500 --set observe.trajectory_format=vtp --set observe.frame_field=bogus --out "$T/pv2" 2>/dev/null; rc=$?
check "a bad observe key exits 2 and writes no trajectory" "[ $rc -eq 2 ] && [ ! -e '$T/pv2/trajectory' ]"

"$V" snapshot "$T/r/final.state" --field stress_class --out "$T/snap" 2>/dev/null; rc=$?
check "snapshot exits 0" "[ $rc -eq 0 ] && [ -s '$T/snap.png' ] && head -c 200 '$T/snap.svg' | grep -q '<svg'"
"$V" snapshot "$T/r/final.state" --field bogus --out "$T/snap2" 2>/dev/null; rc=$?
check "snapshot: unknown field exits 2" "[ $rc -eq 2 ] && [ ! -e '$T/snap2.png' ]"
"$V" export "$T/r/final.state" --vtp "$T/t.vtp" --cells "$T/cells.csv" --h5 "$T/t.h5"; rc=$?
check "export exits 0" "[ $rc -eq 0 ]"
check "vtp has 64 polygons" "grep -q 'NumberOfPolys=\"64\"' '$T/t.vtp'"
check "cells.csv has 64 rows and the fields" "[ \$(tail -n +2 '$T/cells.csv' | wc -l) -eq 64 ] && head -1 '$T/cells.csv' | grep -q 'aspect_ratio'"
"$V" export "$T/nope.state" --vtp "$T/x.vtp" 2>/dev/null; rc=$?
check "export of a missing state exits 2" "[ $rc -eq 2 ]"

"$V" flowcurve --quiet --set tissue.N=64 --set prepare.time_hot=5 --set flowcurve.values=0.01,0.03 \
  --set flowcurve.point_strain=1.5 --set flowcurve.transient_strain=0.5 --out "$T/fc"; rc=$?
check "flow curve exits 0" "[ $rc -eq 0 ]"
check "flow curve has solid fractions" "head -1 '$T/fc/flowcurve.csv' | grep -q 'frac_solid_perimeter,frac_solid_perimeter_err,frac_solid_stress,frac_solid_stress_err'"
check "each point has P(sigma_i) and orientation histograms" "[ -s '$T/fc/points/p000/stress_hist.csv' ] && [ -s '$T/fc/points/p001/orientation.png' ]"
rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_observe: all passed" || echo "cli_observe: FAILED"
exit $fail
