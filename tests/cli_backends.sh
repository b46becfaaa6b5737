#!/usr/bin/env bash
# The core library needs no output backend (docs/architecture.md, "Layers and
# libraries"), and a backend left out of the build (VMR_WITH_*=OFF) makes the
# CLI say so, naming the option, with a failing exit status.
set -u
V=$1; B=$2; S=$3; NAME=cli_backends
. "$S/tests/clilib.sh"
VMR_WITH_PLPLOT=ON VMR_WITH_CAIRO=ON VMR_WITH_HDF5=ON
[ -f "$B/vmrheo-build.env" ] && . "$B/vmrheo-build.env"
core=$(find "$B" -maxdepth 1 -name 'libvmrheo.so' | head -n 1)
out=$(find "$B" -maxdepth 1 -name 'libvmrheo_output.so' | head -n 1)
[ -n "$core" ] && [ -n "$out" ] || fail "libvmrheo.so or libvmrheo_output.so missing in $B"
ldd "$core" >"$D/ldd" || fail "ldd $core"
bad=$(grep -Eio 'lib(plplot|cairo|hdf5|X11|curl|krb5|png|freetype|fontconfig)[^ ]*' "$D/ldd" | sort -u | tr '\n' ' ')
[ -z "$bad" ] || fail "the core library pulls output libraries: $bad"
# (a sanitizer build adds its runtimes: libasan, libubsan, libstdc++, libgcc_s; not counted)
n=$(grep -Evc 'lib(asan|ubsan|stdc\+\+|gcc_s)\.' "$D/ldd")
[ "$n" -le 12 ] || fail "the core library pulls $n shared libraries (at most 12 expected)"
# the output library exports vmr_ names only, and needs the core's private helpers
bad=$(nm -D --defined-only "$out" | awk '$2 ~ /[TDBRVWiu]/ {print $3}' | grep -v '^vmr_' | grep -vE '^_(init|fini|edata|end)$|^__bss_start$')
[ -z "$bad" ] || fail "libvmrheo_output exports symbols without the vmr_ prefix: $bad"
nm -D --defined-only "$core" | grep -q ' T vmr_fail$' || fail "the core does not export vmr_fail for the output library"
nm -D --defined-only "$out" | grep -q ' T vmr_fail$' && fail "libvmrheo_output has its own vmr_fail (error details would split)"
ldd "$V" | grep -q 'libvmrheo.so' || fail "the program does not link the shared core library"
ldd "$V" | grep -q 'libvmrheo_output.so' || fail "the program does not link the shared output library"
for b in PLPLOT:plplot CAIRO:cairo HDF5:hdf5; do
  lib=${b#*:}; var=VMR_WITH_${b%%:*}; on=${!var}
  if [ "$on" = ON ]; then
    ldd "$out" | grep -qi "lib$lib" || fail "VMR_WITH_${b%%:*}=ON but libvmrheo_output does not link $lib"
  else
    ! ldd "$out" | grep -qi "lib$lib" || fail "VMR_WITH_${b%%:*}=OFF but libvmrheo_output links $lib"
  fi
done
# what the CLI says when a backend is missing: a prepared state first
expect_status 0 "$V" prepare --quiet --set tissue.N=16 --set prepare.time_hot=1 --out "$D/p"
state="$D/p/prepared.state"
[ -f "$state" ] || fail "no prepared state"
if [ "$VMR_WITH_CAIRO" != ON ]; then
  "$V" snapshot "$state" --out "$D/snap" >"$D/out" 2>"$D/err"; rc=$?
  [ $rc -ne 0 ] || fail "snapshot without cairo exited 0"
  grep -q "VMR_WITH_CAIRO=OFF" "$D/err" || { cat "$D/err"; fail "snapshot without cairo: message lacks VMR_WITH_CAIRO=OFF"; }
  echo "ok   snapshot without cairo: exit $rc, $(head -n 1 "$D/err")"
fi
if [ "$VMR_WITH_HDF5" != ON ]; then
  "$V" export "$state" --h5 "$D/x.h5" >"$D/out" 2>"$D/err"; rc=$?
  [ $rc -ne 0 ] || fail "export --h5 without HDF5 exited 0"
  grep -q "VMR_WITH_HDF5=OFF" "$D/err" || { cat "$D/err"; fail "export --h5 without HDF5: message lacks VMR_WITH_HDF5=OFF"; }
  echo "ok   export --h5 without HDF5: exit $rc"
fi
if [ "$VMR_WITH_PLPLOT" != ON ]; then
  # a by-product plot is skipped with a warning: the tables are written, exit 0
  expect_status 0 "$V" relax --set tissue.N=16 --set prepare.time_hot=1 --set relax.runs=1 --set relax.time=2 \
    --set relax.equilibrate=0 --set relax.lags=6 --out "$D/rx"
  [ -s "$D/rx/relax.csv" ] && [ -s "$D/rx/overlap.csv" ] || fail "relax without PLplot wrote no tables"
  grep -q "warning: .*skipped.*VMR_WITH_PLPLOT=OFF" "$D/err" || { cat "$D/err"; fail "relax without PLplot: no warning"; }
  [ ! -e "$D/rx/overlap.png" ] || fail "relax without PLplot wrote a plot"
  echo "ok   relax without PLplot: tables written, plots skipped with a warning"
fi
echo "cli_backends: ok (PLplot $VMR_WITH_PLPLOT, cairo $VMR_WITH_CAIRO, HDF5 $VMR_WITH_HDF5)"
