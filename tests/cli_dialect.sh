#!/usr/bin/env bash
# One dialect in cli/ (docs/architecture.md, "The program"): a grep of the sources.
#  1. messages go through vmr_cli_error / vmr_cli_warn / vmr_cli_note: no
#     fprintf(stderr, "vmrheo ...") outside cli/messages.c (which implements them);
#  2. exit statuses are the VMR_EXIT_* of cli/cli.h: no literal 'return 2;' or 'return 130;';
#  3. options go through cli/options.c (getopt_long): no hand-rolled argv loops
#     (argv[++i], argv[i + 1]) outside it.
# Usage: cli_dialect.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
S=${3:-$(dirname "${BASH_SOURCE[0]}")/..}
bad=0
report() { # TITLE: grep output on stdin, one offender a line
    local title=$1 out
    out=$(cat)
    if [ -n "$out" ]; then
        echo "cli_dialect: FAIL: $title:"
        echo "$out" | sed 's/^/  /'
        bad=1
    fi
}
cd "$S" || exit 1
grep -n 'fprintf(stderr, *"vmrheo' cli/*.c | grep -v '^cli/messages\.c:' |
    report 'a message written by hand (use vmr_cli_error/warn/note)'
grep -nE 'return +(2|130) *;' cli/*.c | report 'a literal exit status (use VMR_EXIT_*)'
grep -nE 'argv\[\+\+i\]|argv\[i *\+ *1\]' cli/*.c | grep -v '^cli/options\.c:' |
    report 'an argv loop by hand (use cli/options.h)'
[ "$bad" -eq 0 ] || exit 1
echo "cli_dialect: ok"
