#!/usr/bin/env bash
# The install target gives a library that another C program links, through
# pkg-config and through CMake's find_package.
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
mkdir -p "$T/cm"
cat > "$T/cm/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.18)
project(usevmr C)
find_package(vmrheo REQUIRED)
add_executable(ex "$S/examples/shear_api.c")
target_link_libraries(ex vmrheo::vmrheo)
CM
cmake -S "$T/cm" -B "$T/cm/b" -DCMAKE_PREFIX_PATH="$T/prefix" >/dev/null 2>"$T/cm.err" \
  && cmake --build "$T/cm/b" >/dev/null 2>>"$T/cm.err" \
  || { echo "FAIL find_package(vmrheo)"; cat "$T/cm.err"; fail=1; }
rm -rf "$T"
[ $fail -eq 0 ] && echo "cli_install: ok"
exit $fail
