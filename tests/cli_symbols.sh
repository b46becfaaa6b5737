#!/usr/bin/env bash
# Every symbol exported by libvmrheo.so starts with vmr_.
set -u
B=$2
lib=$(find "$B" -maxdepth 2 -name 'libvmrheo.so' | head -n 1)
[ -n "$lib" ] || { echo "libvmrheo.so not found under $B"; exit 1; }
bad=$(nm -D --defined-only "$lib" | awk '$2 ~ /[TDBRVWiu]/ {print $3}' | grep -v '^vmr_' | grep -vE '^_(init|fini|edata|end|bss_start)$|^__bss_start$|^_edata$|^_end$')
n=$(nm -D --defined-only "$lib" | awk '$2 ~ /[TDBR]/' | grep -c ' vmr_')
echo "exported vmr_ symbols: $n"
if [ -n "$bad" ]; then echo "symbols without the vmr_ prefix:"; echo "$bad"; exit 1; fi
[ "$n" -gt 20 ] || { echo "too few exported symbols: $n"; exit 1; }
echo "cli_symbols: ok"
