# What the command-line test scripts share (sourced after setting $brickray): a failure count
# and the rule for bad input.
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error PATTERN ARGS...: brickray ARGS exits non-zero with one line on stderr naming the
# problem (matching PATTERN).
expect_error() {
  local pattern="$1"; shift
  local err status
  err=$("$brickray" "$@" 2>&1 >/dev/null); status=$?
  [ $status -ne 0 ] || fail "'$*' exited 0"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "'$*' printed more than one line: $err"
  printf '%s' "$err" | grep -q -- "$pattern" || fail "'$*' error '$err' lacks '$pattern'"
}
