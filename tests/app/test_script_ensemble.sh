#!/usr/bin/env bash
# scripts/quasi_static_ensemble.py against a hand computation: four seeds whose paired
# differences are 1, 3, 2 and 0 % give a mean of +1.50 %, SD 1.29 %, SE 0.65 % and, with
# t(3) = 3.182, the 95 % interval [-0.55 %, +3.55 %]. Bad input exits 2 and writes nothing.
# Usage: test_script_ensemble.sh SCRIPT
set -u
script=$1
source "$(dirname "$0")/check.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/good/results" "$dir/bad/results"
{
  echo "variant,sample.seed,numerics.inertial_number,stage,sigma_v_kPa,void_ratio,converged"
  seed=1
  for pair in "10 10.1" "11 11.33" "12 12.24" "13 13"; do
    set -- $pair
    echo "a,$seed,0.1,1,20,$1,true"
    echo "b,$seed,0.05,1,20,$2,$([ "$seed" = 4 ] && echo false || echo true)"
    seed=$((seed + 1))
  done
} > "$dir/good/results/sweep.csv"
out=$(python3 "$script" "$dir/good")
check "runs" test $? -eq 0
row=$(printf '%s\n' "$out" | grep '^| 1 |')
check "mean" bash -c "printf '%s' \"\$1\" | grep -q '| +1.50 % |'" _ "$row"
check "sd and se" bash -c "printf '%s' \"\$1\" | grep -q '| 1.29 % | 0.65 % |'" _ "$row"
check "interval" bash -c "printf '%s' \"\$1\" | grep -q '\[-0.55 %, +3.55 %\]'" _ "$row"
check "converged count" bash -c "printf '%s' \"\$1\" | grep -q '| 7 of 8 |'" _ "$row"
check "verdict" bash -c "printf '%s' \"\$1\" | grep -q '3.55 % (NOT within'" _ "$out"
check "no seed count reaches 1 % at a 1.5 % mean" bash -c "printf '%s' \"\$1\" | grep -q '\] | none |'" _ "$row"
# Differences 0.5, 0, 1 and 0.5 %: mean 0.50 %, SD 0.41 %; the interval's half-width
# t(n-1) 0.41 % / sqrt(n) first falls below the 0.5 % left at n = 6 (2.571 x 0.408 / 2.449).
mkdir -p "$dir/near/results"
{
  echo "variant,sample.seed,numerics.inertial_number,stage,sigma_v_kPa,void_ratio,converged"
  seed=1
  for pair in "10 10.05" "10 10" "10 10.1" "10 10.05"; do
    set -- $pair
    echo "a,$seed,0.1,1,20,$1,true"
    echo "b,$seed,0.05,1,20,$2,true"
    seed=$((seed + 1))
  done
} > "$dir/near/results/sweep.csv"
row=$(python3 "$script" "$dir/near" | grep '^| 1 |')
check "seeds for 1 %" bash -c "printf '%s' \"\$1\" | grep -q '| +0.50 % | 0.41 % | .* | 6 |'" _ "$row"
check "table written" test -s "$dir/good/results/ensemble.md"
echo "variant,numerics.inertial_number,stage,void_ratio,converged" > "$dir/bad/results/sweep.csv"
python3 "$script" "$dir/bad" >/dev/null 2>&1
check "no seed column exits 2" test $? -eq 2
check "nothing written" test ! -e "$dir/bad/results/ensemble.md"
python3 "$script" "$dir/missing" >/dev/null 2>&1
check "missing folder exits 2" test $? -eq 2
summary
