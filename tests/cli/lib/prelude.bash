# Sourced by the command-line tests (tests/cli/*.sh): the program under test, the source
# tree, a temporary directory removed at exit, and check NAME CONDITION, which prints
# "ok"/"FAIL" and sets fail=1 when the shell condition is false (the test exits $fail).
set -u
SPRAYBED=${SPRAYBED:?path of the spraybed program}
SRC=${SB_SOURCE_DIR:-.}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
