#!/usr/bin/env bash
# Input that is not what it seems (docs/reliability.md): inih continuation
# lines and duplicate keys, non-regular and oversized files, --from with
# another tissue, strict numeric options, NaN rows of relax.csv in fit tau,
# and an HDF5 write that fails (file size limit, as a full disk would).
# Usage: cli_input.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=${3:-$(dirname "${BASH_SOURCE[0]}")/..}
NAME=cli_input
. "$(dirname "${BASH_SOURCE[0]}")/clilib.sh"
GOOD=$S/tests/data/good.state # 16 cells
# every command below must end by itself: a blocked read fails the test
T="timeout 20"
has() { grep -q -- "$1" "$D/err" || fail "stderr lacks '$1': $(cat "$D/err")"; }

# 1. inih's multi-line values: an indented line replaced the previous value
printf '[tissue]\nA0 = 0.8,\n  1.2\n' >"$D/cont.ini"
expect_status 2 $T "$V" config "$D/cont.ini"
has "cont.ini:3: an indented line continues the value of tissue.A0 (line 2)"
printf '[tissue]\np0 = 3.8\nKA = 1\np0 = 3.9\n' >"$D/dup.ini"
expect_status 2 $T "$V" config "$D/dup.ini"
has "dup.ini:4: tissue.p0 is set twice (first at line 2)"
printf '[tissue]\n  p0 = 3.8\n' >"$D/ind.ini" # indented first key of a section: an ordinary key
expect_status 0 $T "$V" config "$D/ind.ini"
grep -q '^p0 = 3.8$' "$D/out" || fail "indented first key not read"
expect_status 0 $T "$V" config "$D/ind.ini" --set tissue.p0=3.7 --set tissue.p0=3.8 # --set may repeat
"$V" model params >"$D/model.ini" || fail "model params"
awk '{print} /^alpha =/ {print "   2.5"}' "$D/model.ini" >"$D/mcont.ini"
expect_status 2 $T "$V" model params --params "$D/mcont.ini"
has "mcont.ini:[0-9]*: an indented line continues the value of model.alpha"

# 2. non-regular files are refused at once, oversized ones before reading
mkdir "$D/dir.ini"
expect_status 2 $T "$V" config "$D/dir.ini"
has "dir.ini is a directory, not a regular file"
mkfifo "$D/fifo.ini" "$D/fifo.state"
expect_status 2 $T "$V" config "$D/fifo.ini"
has "fifo.ini is a FIFO, not a regular file"
expect_status 2 $T "$V" run --from "$D/fifo.state" --set tissue.N=16 --set run.steps=10 --out "$D/rf" --quiet
has "fifo.state is a FIFO, not a regular file"
# (the code before this test read /dev/zero until memory ran out: the limit keeps
# such a failure short; ASan cannot map its shadow memory under ulimit -v)
LIMV="ulimit -v 4000000;"
[ "${VMR_SANITIZE_BUILD:-0}" = 1 ] && LIMV=
expect_status 2 $T bash -c "$LIMV exec '$V' export /dev/zero --cells '$D/c.csv'"
has "/dev/zero is a character device, not a regular file"
truncate -s 13G "$D/big.state" # sparse: no disk space used
expect_status 2 $T "$V" export "$D/big.state" --cells "$D/c.csv"
has "big.state: 13958643712 bytes, more than the 12867108864 bytes"
rm -f "$D/big.state"
truncate -s 2M "$D/big.ini"
expect_status 2 $T "$V" config "$D/big.ini"
has "big.ini: 2097152 bytes, more than the 1048576 bytes"
expect_status 2 $T "$V" fit tau "$D/dir.ini" --out "$D/x.ini" --no-plot
has "dir.ini is a directory"

# 3. --from a state of another tissue: the configuration wins, and says so
expect_status 0 $T "$V" run --from "$GOOD" --set tissue.N=16 --set tissue.p0=3.7 --set tissue.KA=2 \
    --set run.steps=10 --set run.output_every=5 --out "$D/from" --quiet
has "warning: --from .*good.state: the configuration changes the tissue: tissue.p0 = [0-9.]* in the state, 3.7 now; tissue.KA = 1 in the state, 2 now"
python3 - "$D/from/run.json" <<'EOF' || fail "run.json from_changes"
import json, sys
c = json.load(open(sys.argv[1]))["from_changes"]
assert set(c) == {"tissue.p0", "tissue.KA"}, c
assert c["tissue.p0"]["config"] == 3.7 and c["tissue.KA"] == {"state": 1, "config": 2}, c
EOF
P0=$(python3 -c "import json; print(json.load(open('$D/from/run.json'))['from_changes']['tissue.p0']['state'])")
expect_status 0 $T "$V" run --from "$GOOD" --set tissue.N=16 --set tissue.p0="$P0" \
    --set run.steps=10 --set run.output_every=5 --out "$D/same" --quiet
grep -q "changes the tissue" "$D/err" && fail "warning although the tissue is the state's: $(cat "$D/err")"

# 4. numeric options are parsed strictly; ERANGE is "out of range"
expect_status 2 $T "$V" snapshot "$GOOD" --width abc --out "$D/snap"
has "width: 'abc' is not a number"
expect_status 2 $T "$V" snapshot "$GOOD" --vmin abc --out "$D/snap"
has "vmin: 'abc' is not a number"
expect_status 2 $T "$V" snapshot "$GOOD" --width 12.5 --out "$D/snap"
[ ! -e "$D/snap.png" ] || fail "a refused snapshot wrote a picture"
expect_status 2 $T "$V" config "$D/ind.ini" --set tissue.p0=1e-310
has "tissue.p0 = 1e-310 is out of range"
expect_status 2 $T "$V" model flowcurve --p0 3.9 --sigma-min 1e-310 --no-plot --out "$D/fc.csv"
has "sigma-min: '1e-310' is out of range"
expect_status 2 $T "$V" sweep "$D/ind.ini" --workers 2x --out "$D/sw"
has "workers: '2x' is not a number"

# 5. fit tau skips the tau = nan rows relax writes for a p0 that never decorrelated
cat >"$D/relax.csv" <<'EOF'
p0,T,tau,tau_err,runs,runs_reached,cutoff,time
3.55,0.001,nan,nan,4,0,0.3,1000
3.7,0.001,318,10,4,4,0.3,1000
3.75,0.001,170,8,4,4,0.3,1000
3.8,0.001,113,5,4,4,0.3,1000
3.85,0.001,79,4,4,4,0.3,1000
3.88,0.001,68,3,4,4,0.3,1000
EOF
expect_status 0 $T "$V" fit tau "$D/relax.csv" --out "$D/tau.ini" --no-plot
has "warning: .*relax.csv:2: p0 = 3.55: tau is missing"
grep -q '^tau_p0m = ' "$D/tau.ini" || fail "fit tau wrote no tau_p0m"
head -2 "$D/relax.csv" >"$D/relax0.csv"
expect_status 2 $T "$V" fit tau "$D/relax0.csv" --out "$D/tau0.ini" --no-plot
has "no row with a relaxation time to fit"

# 6. a failing HDF5 write (8 KiB file size limit, SIGXFSZ ignored: write
#    fails with EFBIG as on a full disk): exit 1, one line naming the file
for k in 2 8; do
  expect_status 1 $T bash -c "trap '' XFSZ; ulimit -f $k; exec '$V' export '$GOOD' --h5 '$D/x.h5'"
  [ "$(wc -l <"$D/err")" -eq 1 ] || fail "HDF5 failure: not one line: $(cat "$D/err")"
  has "cannot write $D/x.h5.partial"
  [ ! -e "$D/x.h5" ] && [ ! -e "$D/x.h5.partial" ] || fail "HDF5 failure left a file: $(ls "$D")"
done

echo "$NAME: passed"
