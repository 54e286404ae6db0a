#!/usr/bin/env bash
# The double-layer scene, best of R interleaved rounds of: the exact pieces and the benchmark's
# 2 panels, each evaluated every step (the default) and held for up to 32 steps (multiple time
# steps), and contact only (the double layer off); on one core (the last one) and one thread.
# Usage: bench/run_ddl.sh [CLAYDEM] [PLATELETS] [ROUNDS]
set -euo pipefail
exe=${1:-build/claydem}
n=${2:-1000}
rounds=${3:-5}
core=$(($(nproc) - 1))
variants=(pieces panels pieces_held panels_held off)
declare -A best
for q in "${variants[@]}"; do best[$q]=0; done
for ((r = 0; r < rounds; ++r)); do
  for q in "${variants[@]}"; do
    case $q in
      off) args=(--double-layer off --steps 4000) ;;
      *_held) args=(--quadrature "${q%_held}" --max-interval 32 --steps 2000) ;;
      *) args=(--quadrature "$q" --steps 400) ;;
    esac
    v=$(taskset -c "$core" "$exe" bench ddl --platelets "$n" --threads 1 "${args[@]}" |
      sed -n 's/^platelet_steps_per_s=//p')
    best[$q]=$(awk -v a="${best[$q]}" -v b="$v" 'BEGIN { print (b > a ? b : a) }')
  done
done
echo "platelets=$n rounds=$rounds best platelet-steps/s:"
for q in "${variants[@]}"; do echo "  $q=${best[$q]}"; done
for q in pieces panels pieces_held panels_held; do
  awk -v q="$q" -v p="${best[$q]}" -v c="${best[off]}" \
    'BEGIN { printf "cost over contact only: %s %.1fx\n", q, c / p }'
done
