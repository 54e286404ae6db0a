#!/usr/bin/env bash
# `claydem bench contact`: the contract other tools rely on (last line
# platelet_steps_per_s=<value>) and exit status 2 on bad flags. Usage: test_cli_bench.sh CLAYDEM
set -u
exe=$1
source "$(dirname "$0")/check.sh"
out=$("$exe" bench contact --platelets 256 --steps 20 --warmup 0 --threads 2)
rc=$?
check "bench runs" test "$rc" -eq 0
check "last line" bash -c "printf '%s\n' \"\$1\" | tail -1 | grep -Eq '^platelet_steps_per_s=[0-9.e+]+$'" _ "$out"
out=$("$exe" bench ddl --platelets 1000 --steps 2 --warmup 0)
check "ddl bench last line" bash -c "printf '%s\n' \"\$1\" | tail -1 | grep -Eq '^platelet_steps_per_s=[0-9.e+]+$'" _ "$out"
"$exe" bench ddl --double-layer maybe >/dev/null 2>&1
check "ddl bad switch exits 2" test $? -eq 2
out=$("$exe" bench ddl --max-interval 0 2>&1)
check "ddl --max-interval 0 exits 2" test $? -eq 2
check "ddl --max-interval 0 says what is allowed" grep -q "max-interval must be at least 1" <<<"$out"
"$exe" bench contact --platelets 10 >/dev/null 2>&1
check "too few platelets exits 2" test $? -eq 2
err=$("$exe" bench ddl --platelets 100000000 2>&1 >/dev/null)
check "too many platelets exits 2" test $? -eq 2
check "too many platelets says the range" grep -q -- "--platelets must be 32..1000000" <<< "$err"
"$exe" bench contact --threads 0 >/dev/null 2>&1
check "zero threads exits 2" test $? -eq 2
err=$(timeout 60 "$exe" bench ddl --threads 5000 --steps 1 2>&1 >/dev/null)
check "5000 threads exits 2 (no hang)" test $? -eq 2
check "5000 threads says the range" grep -q -- "not in range 1 to 1024" <<< "$err"
# The double layer's settings with the double layer off would do nothing: refused.
err=$("$exe" bench ddl --double-layer off --quadrature pieces --steps 1 2>&1 >/dev/null)
check "--quadrature with the double layer off exits 2" test $? -eq 2
check "--quadrature with the double layer off says why" grep -q -- "--quadrature applies with --double-layer on only" <<< "$err"
"$exe" bench ddl --double-layer off --max-interval 8 --steps 1 >/dev/null 2>&1
check "--max-interval with the double layer off exits 2" test $? -eq 2
# bench stage: its flags (a converged stage takes minutes; bench/RESULTS.md has its runs).
"$exe" bench stage --solver maybe >/dev/null 2>&1
check "stage bad solver exits 2" test $? -eq 2
err=$("$exe" bench stage --platelets 64 2>&1 >/dev/null)
check "stage too few platelets exits 2" test $? -eq 2
check "stage too few platelets names the key and the least count" grep -q "sample.platelets: 64 platelets are too few.*Use at least" <<< "$err"
"$exe" bench stage --stage-kpa 0 >/dev/null 2>&1
check "stage zero stress exits 2" test $? -eq 2
err=$("$exe" bench stage --trace 300 2>&1 >/dev/null)
check "stage trace between checks exits 2" test $? -eq 2
check "stage trace between checks says why" grep -q -- "--trace 300: must be a multiple of the check interval, 200 steps" <<< "$err"
"$exe" bench stage --stiffness-to-stress 0 >/dev/null 2>&1
check "stage zero contact stiffness exits 2" test $? -eq 2
"$exe" bench stage --then-stiffness-to-stress -1 >/dev/null 2>&1
check "stage negative second stiffness exits 2" test $? -eq 2
"$exe" bench stage --max-steps 100 >/dev/null 2>&1
check "stage budget below one check exits 2" test $? -eq 2
# A short budget runs that many steps and says the stage did not converge (the cost of a step
# where a converged stage would take hours: 10^5 platelets in bench/RESULTS.md).
out=$("$exe" bench stage --platelets 240 --max-steps 400 --threads 1 2>&1)
check "stage short budget: NOT converged after its steps" grep -q "NOT converged, 400 steps" <<< "$out"
check "stage short budget: the machine-readable last line" test "$(tail -1 <<< "$out" | sed 's/seconds_per_stage=[0-9.e+-]* //')" = "steps_per_stage=400"
"$exe" bench nosuchscene >/dev/null 2>&1
check "unknown scene exits 2" test $? -eq 2
summary
