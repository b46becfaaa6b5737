#!/usr/bin/env bash
# Installs the Debian packages vmrheo needs, only those that are missing.
# Usage: scripts/install-deps.sh [--fuzz] [--bench] [--check]
#   --fuzz   also the fuzzing tools (make fuzz): clang, the libFuzzer and
#            sanitizer runtimes, llvm-symbolizer; the build and `make test`
#            do not need them
#   --bench  also llvm (llvm-mca, for bench/mca_estimate.py)
#   --check  report what is missing, install nothing
set -euo pipefail
PKGS=(build-essential cmake pkg-config zlib1g-dev
      librandom123-dev libinih-dev libcjson-dev libqhull-dev libgsl-dev
      libcairo2-dev libhdf5-dev libplplot-dev plplot-driver-cairo
      libcmocka-dev openmpi-bin libopenmpi-dev
      valgrind    # the memcheck test of the suite (tests/cli_valgrind.sh)
      python3     # JSON and CSV checks in the CLI tests
      # the Python package (python/, docs/python.md): the extension's build,
      # its tests, pip install --no-build-isolation ., the notebook's test
      python3-dev python3-numpy python3-pandas python3-matplotlib python3-pytest
      python3-setuptools python3-pip python3-h5py
      python3-nbconvert python3-nbformat python3-ipykernel)
FUZZ_PKGS=(clang libclang-rt-14-dev llvm)
BENCH_PKGS=(llvm)
check=0
for a in "$@"; do
  case $a in
    --fuzz) PKGS+=("${FUZZ_PKGS[@]}") ;;
    --bench) PKGS+=("${BENCH_PKGS[@]}") ;;
    --check) check=1 ;;
    *) sed -n '2,8p' "$0" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ $check -eq 1 ]; then
  echo "missing: ${missing[*]}"; exit 1
fi
echo "vmrheo: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
