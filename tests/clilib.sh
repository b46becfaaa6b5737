# Shared set-up of the CLI tests, sourced after the test has set V (the vmrheo
# binary), B (the build directory) and NAME: a scratch directory D under B,
# removed at exit, and the helpers fail and expect_status. Leaks inside system
# libraries are suppressed by tests/lsan.supp, which ctest sets for the
# sanitizer build (tests/CMakeLists.txt).
D=$(mktemp -d "$B/$NAME.XXXXXX")
trap 'rm -rf "$D"' EXIT
fail() { echo "$NAME: FAIL: $*"; exit 1; }
expect_status() { # status command...: the command's exit status must be status
    local want=$1; shift
    "$@" >"$D/out" 2>"$D/err"
    local got=$?
    [ "$got" -eq "$want" ] || { cat "$D/out" "$D/err"; fail "exit $got (want $want): $*"; }
}
