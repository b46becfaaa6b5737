#!/usr/bin/env bash
# Every symbol exported by the shared libraries (libvmrheo.so, and
# libvmrheo_output.so when built) starts with vmr_.
set -u
B=$2
check() { # LIB MIN: the library's exported symbols, at least MIN of them
    local lib=$1 min=$2 bad n
    bad=$(nm -D --defined-only "$lib" | awk '$2 ~ /[TDBRVWiu]/ {print $3}' | grep -v '^vmr_' |
          grep -vE '^_(init|fini|edata|end|bss_start)$|^__bss_start$|^_edata$|^_end$')
    n=$(nm -D --defined-only "$lib" | awk '$2 ~ /[TDBR]/' | grep -c ' vmr_')
    echo "$(basename "$lib"): exported vmr_ symbols: $n"
    if [ -n "$bad" ]; then echo "symbols of $(basename "$lib") without the vmr_ prefix:"; echo "$bad"; exit 1; fi
    [ "$n" -ge "$min" ] || { echo "too few exported symbols in $(basename "$lib"): $n"; exit 1; }
}
lib=$(find "$B" -maxdepth 2 -name 'libvmrheo.so' | head -n 1)
[ -n "$lib" ] || { echo "libvmrheo.so not found under $B"; exit 1; }
check "$lib" 20
out=$(find "$B" -maxdepth 2 -name 'libvmrheo_output.so' | head -n 1)
[ -n "$out" ] && check "$out" 5
echo "cli_symbols: ok"
