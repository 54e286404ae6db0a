#!/usr/bin/env bash
# The stage solver against damped dynamics on the 16 seeds of cases/quasi-static-ensemble
# (docs/validation.md, "FIRE against damped dynamics"):
#
#   bash scripts/solver_check.sh OUT [THREADS]
#
# Makes three copies of that case's file under OUT, all at its default rate (inertial number
# 0.1): OUT/dynamics-case (numerics.solver = "dynamics", the double layer every step, as the
# case ships), OUT/fire-case (FIRE, the default, holding the double layer up to 16 steps as
# the quickstart does) and OUT/fire-true-case (the same with FIRE's masses in their true
# ratios, numerics.fire_masses = "true"). Runs the three (OUT/dynamics, OUT/fire,
# OUT/fire-true) and pairs them seed by seed: OUT/compare.md and OUT/compare.csv (claydem
# compare, A = dynamics, B = FIRE: the paired difference of e, and K0, coordination and
# orientation order parameter of both), OUT/fire-true-vs-dynamics.md/.csv and
# OUT/fire-true-vs-fire.md/.csv. A run stopped part way goes on where it stopped when the
# script is called again (claydem run --restart). About 110 minutes on 2 cores. Writes nothing
# outside OUT.
set -euo pipefail
source "$(dirname "$0")/ensemble_lib.sh"
ensemble_args solver_check "$@"
ensemble_needs solver_check '^inertial_number = \[0.1, 0.05\]$' '^solver = "dynamics"'
ensemble_copy dynamics "$one_rate"
ensemble_copy fire "$one_rate" "$fire_as_quickstart"
ensemble_copy fire-true "$one_rate" "$fire_as_quickstart" \
  '/^double_layer_max_interval = 16$/a fire_masses = "true"'
for s in fire fire-true dynamics; do
  ensemble_run "$s"
done
"$exe" compare "$out/dynamics" "$out/fire" -o "$out/compare.csv" | tee "$out/compare.md"
"$exe" compare "$out/dynamics" "$out/fire-true" -o "$out/fire-true-vs-dynamics.csv" \
  > "$out/fire-true-vs-dynamics.md"
"$exe" compare "$out/fire" "$out/fire-true" -o "$out/fire-true-vs-fire.csv" \
  > "$out/fire-true-vs-fire.md"
