#!/usr/bin/env bash
# The stage solver against damped dynamics on the 16 seeds of cases/quasi-static-ensemble
# (docs/validation.md, "FIRE against damped dynamics"):
#
#   bash scripts/solver_check.sh OUT [THREADS]
#
# Makes two copies of that case's file under OUT, both at its default rate (inertial number
# 0.1): OUT/dynamics-case (numerics.solver = "dynamics", the double layer every step, as the
# case ships) and OUT/fire-case (FIRE, the default, holding the double layer up to 16 steps as
# the quickstart does). Runs both (OUT/dynamics, OUT/fire) and pairs them seed by seed:
# OUT/compare.md and OUT/compare.csv (claydem compare, A = dynamics, B = FIRE: the paired
# difference of e, and K0, coordination and orientation order parameter of both). A run
# stopped part way goes on where it stopped when the script is called again (claydem run
# --restart). About 85 minutes on 2 cores. Writes nothing outside OUT.
set -euo pipefail
source "$(dirname "$0")/ensemble_lib.sh"
ensemble_args solver_check "$@"
ensemble_needs solver_check '^inertial_number = \[0.1, 0.05\]$' '^solver = "dynamics"'
ensemble_copy dynamics "$one_rate"
ensemble_copy fire "$one_rate" "$fire_as_quickstart"
for s in fire dynamics; do
  ensemble_run "$s"
done
"$exe" compare "$out/dynamics" "$out/fire" -o "$out/compare.csv" | tee "$out/compare.md"
