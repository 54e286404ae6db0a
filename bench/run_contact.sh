#!/usr/bin/env bash
# Runs the contact benchmark scene on 1 and 2 threads, interleaved REPEATS times (this VM's
# speed drifts by +-20 % over minutes, so the two thread counts share the same conditions),
# and prints the median rate of each and their ratio.
# Usage: bench/run_contact.sh [claydem] [platelets] [steps] [repeats]
set -euo pipefail
exe=${1:-build/claydem}
n=${2:-2048}
steps=${3:-3000}
repeats=${4:-7}
one=() two=()
for ((r = 0; r < repeats; r++)); do
  one+=("$("$exe" bench contact --platelets "$n" --steps "$steps" --threads 1 | tail -1 | cut -d= -f2)")
  two+=("$("$exe" bench contact --platelets "$n" --steps "$steps" --threads 2 | tail -1 | cut -d= -f2)")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
m1=$(median "${one[@]}")
m2=$(median "${two[@]}")
echo "platelets=$n steps=$steps repeats=$repeats"
echo "1 thread:  median $m1 platelet-steps/s (runs: ${one[*]})"
echo "2 threads: median $m2 platelet-steps/s (runs: ${two[*]})"
awk -v a="$m1" -v b="$m2" 'BEGIN {printf "speed-up on 2 threads: %.2f\n", b / a}'
