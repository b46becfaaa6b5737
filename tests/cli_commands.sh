#!/usr/bin/env bash
# The command table and the option layer (cli/commands.c, cli/options.c):
#  - every command 'vmrheo --help' lists answers --help (and 'vmrheo help CMD', the same text)
#    with exit 0, its usage on stdout and nothing on stderr;
#  - 'vmrheo', '--help', '-h', 'help', 'version', '--version' behave as documented;
#  - an unknown command exits 2 with "vmrheo: error: unknown command 'NAME'" (and the nearest
#    command when there is one);
#  - an unknown option, a missing value, an ambiguous prefix, a value given to a flag and a bad
#    number exit 2 with "vmrheo CMD: error: ..." naming the option, for the commands on the
#    shared parser (plot, snapshot, export, version, help).
# Usage: cli_commands.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=$3
NAME=cli_commands
. "$(dirname "${BASH_SOURCE[0]}")/clilib.sh"

# ---------------------------------------------------------------- the list
expect_status 0 "$V" --help
cp "$D/out" "$D/top"
[ ! -s "$D/err" ] || fail "vmrheo --help wrote to stderr: $(cat "$D/err")"
# names under the 'GROUP commands:' headings
cmds=$(awk '/^[a-z]+ commands:$/ { in_ = 1; next } /^$/ { in_ = 0 } in_ && /^  [a-z]/ { print $1 }' "$D/top")
n=$(echo "$cmds" | grep -c .)
for want in demo run flowcurve sweep relax prepare snapshot export model fit plot config version help; do
    echo "$cmds" | grep -qx "$want" || fail "vmrheo --help does not list '$want': $(cat "$D/top")"
done
[ "$n" -eq "$(echo "$cmds" | sort -u | grep -c .)" ] || fail "a command is listed twice: $cmds"
for alias in -h help; do
    expect_status 0 "$V" $alias
    cmp -s "$D/out" "$D/top" || fail "'vmrheo $alias' differs from 'vmrheo --help'"
done
expect_status 2 "$V"
grep -q '^usage: vmrheo COMMAND' "$D/err" || fail "'vmrheo' alone: no usage on stderr: $(cat "$D/err")"
[ ! -s "$D/out" ] || fail "'vmrheo' alone wrote to stdout"

# ---------------------------------------------------------------- --help of each
for c in $cmds; do
    expect_status 0 "$V" "$c" --help
    grep -q "^usage: vmrheo $c\b" "$D/out" || fail "'vmrheo $c --help': no 'usage: vmrheo $c' on stdout: $(head -3 "$D/out")"
    [ ! -s "$D/err" ] || fail "'vmrheo $c --help' wrote to stderr: $(cat "$D/err")"
    cp "$D/out" "$D/h1"
    expect_status 0 "$V" "$c" -h
    cmp -s "$D/out" "$D/h1" || fail "'vmrheo $c -h' differs from --help"
    expect_status 0 "$V" help "$c"
    # ('vmrheo help help' is the list, as 'vmrheo help')
    [ "$c" = help ] && cp "$D/top" "$D/h1"
    cmp -s "$D/out" "$D/h1" || fail "'vmrheo help $c' differs from 'vmrheo $c --help'"
done
expect_status 0 "$V" help model flowcurve
cp "$D/out" "$D/h1"
expect_status 0 "$V" model flowcurve --help
cmp -s "$D/out" "$D/h1" || fail "'vmrheo help model flowcurve' differs from 'vmrheo model flowcurve --help'"

# ---------------------------------------------------------------- version
expect_status 0 "$V" version
grep -Eq '^vmrheo [0-9]+\.[0-9]+\.[0-9]+ \(kernels: [a-z0-9]+\)$' "$D/out" || fail "version: $(cat "$D/out")"
cp "$D/out" "$D/v"
expect_status 0 "$V" --version
cmp -s "$D/out" "$D/v" || fail "--version differs from version"

# ---------------------------------------------------------------- unknown commands
expect_status 2 "$V" frobnicate
grep -q "^vmrheo: error: unknown command 'frobnicate'" "$D/err" || fail "unknown command: $(cat "$D/err")"
grep -q "did you mean" "$D/err" && fail "a suggestion for 'frobnicate': $(cat "$D/err")"
[ ! -s "$D/out" ] || fail "an unknown command wrote to stdout"
expect_status 2 "$V" flowcurv
grep -q "^vmrheo: error: unknown command 'flowcurv'; did you mean 'flowcurve'?" "$D/err" ||
    fail "no suggestion for 'flowcurv': $(cat "$D/err")"
expect_status 2 "$V" snap
grep -q "did you mean 'snapshot'?" "$D/err" || fail "no suggestion for the prefix 'snap': $(cat "$D/err")"
expect_status 2 "$V" help nosuch
grep -q "^vmrheo: error: unknown command 'nosuch'" "$D/err" || fail "help nosuch: $(cat "$D/err")"
expect_status 2 "$V" --frobnicate
grep -q "^vmrheo: error: unknown option '--frobnicate'" "$D/err" || fail "vmrheo --frobnicate: $(cat "$D/err")"

# ---------------------------------------------------------------- the shared option parser
printf 'a,b\n1,2\n2,3\n' >"$D/t.csv"
bad() { # CMD PATTERN ARGS...: exit 2, one line "vmrheo CMD: error: ..." matching PATTERN, no outputs
    local c=$1 pat=$2
    shift 2
    expect_status 2 "$V" "$c" "$@"
    grep -q "^vmrheo $c: error: $pat" "$D/err" || fail "vmrheo $c $*: want 'vmrheo $c: error: $pat', got: $(cat "$D/err")"
    [ "$(wc -l <"$D/err")" -eq 1 ] || fail "vmrheo $c $*: more than one message: $(cat "$D/err")"
}
for c in plot snapshot export version help; do
    bad "$c" "unknown option '--vmrheo-bogus' (try 'vmrheo $c --help')" --vmrheo-bogus
    bad "$c" "unknown option '--vmrheo-bogus'" --vmrheo-bogus=3
    bad "$c" "unknown option '-Z'" -Z
done
# an unknown option is found wherever it is, before any file is read
bad snapshot "unknown option '--vmrheo-bogus'" "$D/nosuch.state" --out "$D/s" --vmrheo-bogus
bad export "unknown option '--vmrheo-bogus'" "$D/nosuch.state" --cells "$D/c.csv" --vmrheo-bogus
bad plot "unknown option '--vmrheo-bogus'" "$D/t.csv" --x a --y b --out "$D/p" --vmrheo-bogus
[ ! -e "$D/p.png" ] || fail "a plot despite the unknown option"
bad plot "option '--out' needs a value" "$D/t.csv" --x a --y b --out
bad export "option '--cells' needs a value" "$D/nosuch.state" --cells
bad plot "option '--s' is ambiguous: --sort, --style" "$D/t.csv" --x a --y b --s --out "$D/p"
bad plot "option '--logx' takes no value" "$D/t.csv" --x a --y b --logx=1 --out "$D/p"
bad plot "--style: 'wiggly' is not lines, points, linespoints or dashed" "$D/t.csv" --x a --y b --style wiggly --out "$D/p"
bad snapshot "unexpected argument 'two'" "$D/nosuch.state" two
bad export "no STATE given" --cells "$D/c.csv"
# values: "--opt V", "--opt=V", a unique prefix; numbers are strict and negative ones are values
expect_status 0 "$V" plot "$D/t.csv" --x=a --y b --xmin -5 --ou "$D/p"
[ -s "$D/p.png" ] || fail "plot with --x=a --xmin -5 --ou wrote no picture"
grep -q "^vmrheo plot: 1 series, 2 points" "$D/err" || fail "plot's note: $(cat "$D/err")"
for v in 1x abc nan ''; do
    expect_status 2 "$V" plot "$D/t.csv" --x a --y b --xmin "$v" --out "$D/q"
    grep -q -- "--xmin" "$D/err" || fail "--xmin '$v': message does not name the option: $(cat "$D/err")"
done
expect_status 2 "$V" snapshot "$D/nosuch.state" --width 12.5
grep -q -- "--width" "$D/err" || fail "--width 12.5: message does not name the option: $(cat "$D/err")"
[ ! -e "$D/q.png" ] || fail "a plot despite a bad number"
# '--' ends the options: what follows is a file
expect_status 2 "$V" plot --x a --y b --out "$D/r" -- "$D/t.csv" --nosuch.csv
grep -q "nosuch.csv" "$D/err" || fail "after --, '--nosuch.csv' is a file: $(cat "$D/err")"
echo "cli_commands: ok ($n commands)"
