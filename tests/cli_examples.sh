#!/usr/bin/env bash
# Every examples/*.c is built against an installed copy of the library
# through pkg-config and run: exit 0 and some output. An example links the
# core alone (pkg-config vmrheo) unless it includes an output header
# (vmrheo/plot.h, picture.h, trajectory.h) or says "vmrheo-link: output"
# (then vmrheo-output); a core example must not pull libvmrheo_output in.
# In a build without a backend (VMR_WITH_*=OFF) output examples are built
# but not run. New examples are picked up by the glob.
set -u
V=$1; B=$2; S=$3
if [ -n "${VMR_SANITIZE_BUILD:-}" ]; then
  echo "cli_examples: skipped in the sanitizer build (the examples are not instrumented)"
  exit 0
fi
VMR_WITH_PLPLOT=ON VMR_WITH_CAIRO=ON VMR_WITH_HDF5=ON
[ -f "$B/vmrheo-build.env" ] && . "$B/vmrheo-build.env"
T=$(mktemp -d "$B/testtmp_examples.XXXXXX")
trap 'rm -rf "$T"' EXIT
cmake --install "$B" --prefix "$T/prefix" >/dev/null || { echo "cli_examples: FAIL: install"; exit 1; }
pc=$(find "$T/prefix" -name vmrheo.pc | head -n 1)
[ -n "$pc" ] || { echo "cli_examples: FAIL: no vmrheo.pc installed"; exit 1; }
export PKG_CONFIG_PATH=$(dirname "$pc")
libdir=$(pkg-config --variable=libdir vmrheo)
fail=0 built=0 ran=0
for ex in "$S"/examples/*.c; do
  [ -f "$ex" ] || continue
  name=$(basename "$ex" .c)
  if grep -Eq 'vmrheo-link: output|#include [<"]vmrheo/(plot|picture|trajectory)\.h' "$ex"; then
    kind=output pkgs=vmrheo-output
  else
    kind=core pkgs=vmrheo
  fi
  if ! cc -std=c11 -Wall -Wextra "$ex" $(pkg-config --cflags $pkgs) -o "$T/$name" $(pkg-config --libs $pkgs) -lm \
       -Wl,-rpath,"$libdir" 2>"$T/$name.cc.err"; then
    echo "FAIL $name: does not build against the installed library ($pkgs)"; cat "$T/$name.cc.err"; fail=1
    continue
  fi
  built=$((built + 1))
  if [ $kind = core ] && ldd "$T/$name" | grep -q 'libvmrheo_output'; then
    echo "FAIL $name: a core example linked libvmrheo_output"; fail=1
  fi
  if [ $kind = output ] && [ "$VMR_WITH_PLPLOT$VMR_WITH_CAIRO$VMR_WITH_HDF5" != ONONON ]; then
    echo "skip $name: built, not run (this build left an output backend out)"
    continue
  fi
  mkdir -p "$T/run_$name"
  (cd "$T/run_$name" && timeout 600 "$T/$name" >"$T/$name.out" 2>"$T/$name.err")
  rc=$?
  if [ $rc -ne 0 ]; then
    echo "FAIL $name: exit $rc"; tail -n 5 "$T/$name.err"; fail=1
  elif [ ! -s "$T/$name.out" ]; then
    echo "FAIL $name: printed nothing"; fail=1
  else
    ran=$((ran + 1))
    echo "ok   $name ($kind): $(wc -l <"$T/$name.out") lines"
  fi
done
# shear_api.c and relax.c at least
[ $built -ge 2 ] || { echo "FAIL only $built examples found in $S/examples"; fail=1; }
[ $fail -eq 0 ] && echo "cli_examples: ok ($built built, $ran run)"
exit $fail
