# The pass/fail bookkeeping of the command-line tests. Source it, call `check NAME COMMAND...`
# for each condition (it passes when COMMAND exits 0), and end the script with `summary`,
# whose status is the script's: 0 only when every check passed.
pass=0
fail=0
check() {
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $name"; fi
}
summary() {
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}
# expect_rc RC CMD...: runs CMD with its stdout in out.txt and stderr in err.txt (in the current
# folder), and passes when it exits with RC.
expect_rc() {
  local want=$1; shift
  "$@" >out.txt 2>err.txt
  local rc=$?
  [ "$rc" -eq "$want" ] || { echo "  rc $rc, wanted $want: $*"; cat err.txt; return 1; }
}
