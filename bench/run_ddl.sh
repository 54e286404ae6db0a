#!/usr/bin/env bash
# The double-layer scene, best of R interleaved rounds of: the exact pieces, the benchmark's 2
# panels, and contact only (the double layer off), on one core (the last one) and one thread.
# Usage: bench/run_ddl.sh [CLAYDEM] [PLATELETS] [ROUNDS]
set -euo pipefail
exe=${1:-build/claydem}
n=${2:-1000}
rounds=${3:-5}
core=$(($(nproc) - 1))
declare -A best=([pieces]=0 [panels]=0 [off]=0)
for ((r = 0; r < rounds; ++r)); do
  for q in pieces panels off; do
    if [ "$q" = off ]; then
      args=(--double-layer off --steps 2000)
    else
      args=(--quadrature "$q" --steps 400)
    fi
    v=$(taskset -c "$core" "$exe" bench ddl --platelets "$n" --threads 1 "${args[@]}" |
      sed -n 's/^platelet_steps_per_s=//p')
    best[$q]=$(awk -v a="${best[$q]}" -v b="$v" 'BEGIN { print (b > a ? b : a) }')
  done
done
echo "platelets=$n rounds=$rounds best platelet-steps/s: pieces=${best[pieces]}" \
  "panels=${best[panels]} contact_only=${best[off]}"
awk -v p="${best[pieces]}" -v q="${best[panels]}" -v c="${best[off]}" \
  'BEGIN { printf "cost over contact only: pieces %.0fx, panels %.0fx\n", c / p, c / q }'
