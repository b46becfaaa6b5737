#!/usr/bin/env bash
# The install target gives a library that another C program links, through
# pkg-config and through CMake's find_package: the core alone (vmrheo,
# vmrheo::vmrheo) and the output library on top (vmrheo-output, vmrheo::output).
set -u
B=$2; S=$3
if [ -n "${VMR_SANITIZE_BUILD:-}" ]; then
  echo "cli_install: skipped in the sanitizer build (the test program is not instrumented)"
  exit 0
fi
T=$(mktemp -d "$B/testtmp_install.XXXXXX")
fail=0
cmake --install "$B" --prefix "$T/prefix" >/dev/null || { echo "install failed"; exit 1; }
for f in include/vmrheo/vmrheo.h include/vmrheo/sim.h; do
  [ -f "$T/prefix/$f" ] || { echo "missing $f"; fail=1; }
done
# every installed header compiles on its own
for h in "$T"/prefix/include/vmrheo/*.h; do
  echo "#include \"vmrheo/$(basename "$h")\"" | cc -std=c11 -Wall -Werror -fsyntax-only -I"$T/prefix/include" -x c - \
    || { echo "FAIL $(basename "$h") does not compile alone"; fail=1; }
done
[ -f "$T/prefix/include/vmrheo/trajectory.h" ] && [ -f "$T/prefix/include/vmrheo/histogram.h" ] \
  || { echo "FAIL trajectory.h or histogram.h not installed"; fail=1; }
pc=$(find "$T/prefix" -name vmrheo.pc | head -n 1)
[ -n "$pc" ] || { echo "no vmrheo.pc"; exit 1; }
export PKG_CONFIG_PATH=$(dirname "$pc")
cc -std=c11 "$S/examples/shear_api.c" $(pkg-config --cflags vmrheo) -o "$T/ex_pc" \
   $(pkg-config --libs vmrheo) -Wl,-rpath,"$(pkg-config --variable=libdir vmrheo)" \
   || { echo "FAIL link through pkg-config"; fail=1; }
if [ -x "$T/ex_pc" ]; then
  "$T/ex_pc" > "$T/out.txt" || { echo "FAIL example run"; fail=1; }
  [ "$(grep -vc '^#' "$T/out.txt")" -eq 10 ] || { echo "FAIL example output"; fail=1; }
fi
# a program of the output library: the parts of plot.h that need no backend
cat > "$T/out.c" <<'C'
#include <stdio.h>
#include "vmrheo/plot.h"
int main(void)
{
    vmr_plot_tick t[64];
    size_t n = 0;
    if (vmr_plot_log_ticks(-3, 1, 6, t, 64, &n) != 0 || n < 4)
        return 1;
    printf("%zu ticks, first %s\n", n, t[0].label);
    return 0;
}
C
pkg-config --libs vmrheo-output | grep -q -- '-lvmrheo_output' || { echo "FAIL vmrheo-output.pc: no -lvmrheo_output"; fail=1; }
pkg-config --libs vmrheo-output | grep -q -- '-lvmrheo\b' || { echo "FAIL vmrheo-output.pc does not bring -lvmrheo"; fail=1; }
pkg-config --libs vmrheo | grep -q -- '-lvmrheo_output' && { echo "FAIL vmrheo.pc names the output library"; fail=1; }
cc -std=c11 "$T/out.c" $(pkg-config --cflags vmrheo-output) -o "$T/out_pc" $(pkg-config --libs vmrheo-output) \
   -Wl,-rpath,"$(pkg-config --variable=libdir vmrheo)" || { echo "FAIL link vmrheo-output through pkg-config"; fail=1; }
[ -x "$T/out_pc" ] && { "$T/out_pc" | grep -q ticks || { echo "FAIL output program run"; fail=1; }; }
# the installed program finds its libraries
"$T/prefix/bin/vmrheo" version >/dev/null 2>&1 || { echo "FAIL installed vmrheo does not run"; fail=1; }
mkdir -p "$T/cm"
cat > "$T/cm/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.18)
project(usevmr C)
find_package(vmrheo REQUIRED)
add_executable(ex "$S/examples/shear_api.c")
target_link_libraries(ex vmrheo::vmrheo)
add_executable(exout "$T/out.c")
target_link_libraries(exout vmrheo::output)
CM
cmake -S "$T/cm" -B "$T/cm/b" -DCMAKE_PREFIX_PATH="$T/prefix" >/dev/null 2>"$T/cm.err" \
  && cmake --build "$T/cm/b" >/dev/null 2>>"$T/cm.err" \
  || { echo "FAIL find_package(vmrheo)"; cat "$T/cm.err"; fail=1; }
rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_install: ok"
exit $fail
