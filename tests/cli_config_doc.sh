#!/usr/bin/env bash
# docs/config.md and tests/fuzz/config.dict are the program's own output
# (`vmrheo config --doc`, `vmrheo config --dict`, from the parameter tables):
# a key added, removed or changed in src/param_table.c or cli/config.c without
# regenerating them fails here, with the diff. And the keys the table checks
# against the library's registries (dynamics.integrator, tissue.forces) are
# refused by name, exit 2, naming the key and the known names.
# Usage: cli_config_doc.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
S=$3
fail=0
check() { # WHAT FILE OPTION
    local out
    out=$("$V" config "$3") || { echo "cli_config_doc: FAIL: 'vmrheo config $3' exited with $?"; fail=1; return; }
    if ! diff -u "$2" <(printf '%s\n' "$out") >/dev/null; then
        echo "cli_config_doc: FAIL: $1 ($2) is not the output of 'vmrheo config $3':"
        diff -u "$2" <(printf '%s\n' "$out") | head -40
        echo "  regenerate: vmrheo config $3 > $1"
        fail=1
    fi
}
check docs/config.md "$S/docs/config.md" --doc
check tests/fuzz/config.dict "$S/tests/fuzz/config.dict" --dict
# the generated page names every key the program prints, once
n_keys=$("$V" config --defaults | grep -c '^[A-Za-z0-9_]* = ')
n_rows=$(grep -c '^| `[a-z0-9_]*\.[A-Za-z0-9_]*` |' "$S/docs/config.md")
if [ "$n_keys" != "$n_rows" ]; then
    echo "cli_config_doc: FAIL: config --defaults prints $n_keys keys, docs/config.md has $n_rows rows"
    fail=1
fi
refused() { # WHAT EXPECTED ARGS...
    local what=$1 want=$2 err rc
    shift 2
    err=$("$V" config --defaults "$@" 2>&1 >/dev/null)
    rc=$?
    if [ $rc != 2 ] || ! printf '%s' "$err" | grep -qF -- "$want"; then
        echo "cli_config_doc: FAIL: $what: exit $rc, '$err' (expected exit 2 and '$want')"
        fail=1
    fi
}
refused "unknown integrator" "dynamics.integrator: unknown integrator 'leapfrog' (known: euler_maruyama)" \
    --set dynamics.integrator=leapfrog
refused "unknown force term" "tissue.forces: unknown force term 'spring' (known: area_perimeter, line_tension, perimeter_contractility, active)" \
    --set tissue.forces=area_perimeter,spring
refused "open range" "t1.new_length = 20 is out of range (1, 20)" --set t1.new_length=20
refused "choice" "flowcurve.ramp: 'sideways' must be one of up, down, updown" --set flowcurve.ramp=sideways
if ! "$V" config --defaults --set tissue.forces=line_tension,area_perimeter | grep -qx 'forces = line_tension,area_perimeter'; then
    echo "cli_config_doc: FAIL: tissue.forces = line_tension,area_perimeter is not kept"
    fail=1
fi
[ $fail = 0 ] && echo "cli_config_doc: ok ($n_keys keys)"
exit $fail
