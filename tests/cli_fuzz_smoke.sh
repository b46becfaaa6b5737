#!/usr/bin/env bash
# The fuzz seed corpora (tests/fuzz/corpus: valid, truncated and flipped files)
# through the real commands: every state file through `vmrheo export` and, as
# a checkpoint, `vmrheo run --resume`; every config through `vmrheo config`
# (whose output must read back to itself); every CSV table through
# `vmrheo fit`. Each command must end with 0, 1 or 2 and, when it refuses an
# input, say why: a signal or a sanitizer report (exit codes 86/87 here) fails.
set -u
V=$1; B=$2; S=$3
C="$S/tests/fuzz/corpus"
T=$(mktemp -d "$B/testtmp_fuzz_smoke.XXXXXX")
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}exitcode=86"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:+$UBSAN_OPTIONS:}halt_on_error=1:exitcode=87"
fail=0
n=0

# run NAME CMD...: rc 0, 1 or 2; a refusal (rc != 0) comes with a message
run() {
  local name=$1; shift
  "$@" > "$T/out" 2> "$T/err"
  local rc=$?
  n=$((n + 1))
  if [ $rc -gt 2 ]; then
    echo "FAIL $name: exit $rc"; sed 's/^/     /' "$T/err" | head -20; fail=1
  elif [ $rc -ne 0 ] && [ ! -s "$T/err" ]; then
    echo "FAIL $name: exit $rc without a message"; fail=1
  fi
  return $rc
}

for f in "$C"/state/*; do
  b=$(basename "$f")
  run "export $b" "$V" export "$f" --cells "$T/cells.csv"
  case $b in
    checkpoint*)
      D="$T/resume"; rm -rf "$D"; mkdir -p "$D"
      cp "$f" "$D/checkpoint.state"
      cp "$C/csv/timeseries.csv" "$D/timeseries.csv.partial"
      run "resume $b" "$V" run --resume "$D" --quiet --set run.steps=300
      rc=$?
      if [ "$b" = checkpoint.state ] && [ $rc -ne 0 ]; then
        echo "FAIL resume $b: the valid checkpoint does not resume"; cat "$T/err"; fail=1
      fi
      ;;
  esac
done

for f in "$C"/config/*; do
  b=$(basename "$f")
  case $b in # valid files must be accepted (long_list.ini: lines longer than inih's 200 bytes)
    *.trunc_*|*.flip_*) valid=0 ;;
    defaults.ini|minimal.ini|every_section.ini|long_list.ini|crlf_bom_comments.ini|example_*)
      valid=1 ;;
    *) valid=0 ;;
  esac
  if run "config $b" "$V" config "$f"; then
    cp "$T/out" "$T/written.ini"
    if run "config (written) $b" "$V" config "$T/written.ini"; then
      cmp -s "$T/out" "$T/written.ini" || { echo "FAIL config $b: the written configuration changes when read back"; fail=1; }
    else
      echo "FAIL config $b: the written configuration does not read back"; cat "$T/err"; fail=1
    fi
  elif [ $valid = 1 ]; then
    echo "FAIL config $b: a valid configuration is refused"; cat "$T/err"; fail=1
  fi
done

for f in "$C"/csv/*; do
  b=$(basename "$f")
  run "fit hb $b" "$V" fit hb "$f" --out "$T/p.ini" --p0 3.8 --T 0.001
  case $b in
    relax*|tau*|pstar*|single_column*|missing_values*|non_finite*)
      run "fit tau $b" "$V" fit tau "$f" --out "$T/p.ini"
      run "fit pstar $b" "$V" fit pstar "$f" --out "$T/p.ini"
      ;;
  esac
done

echo "cli_fuzz_smoke: $n commands"
rm -rf "$T"
exit $fail
