#!/usr/bin/env bash
# How far the void ratio of a loose random assembly depends on the settings of the solver that
# relaxes it (docs/validation.md, "What the reference depends on"):
#
#   bash scripts/reference_spread.sh OUT [THREADS]
#
# The 16 seeds of cases/quasi-static-ensemble at inertial number 0.1, first two stages (20 and
# 40 kPa), each under six settings, one copy of the case file each under OUT:
#   dynamics       damped dynamics, local damping 0.7, the double layer every step (as shipped)
#   dynamics-0.9   the same with local damping 0.9
#   dynamics-ke    the same (0.7) with max_kinetic_energy_ratio 1e-7 (10 times tighter)
#   fire           FIRE, the double layer held up to 16 steps (as the quickstart)
#   fire-drift     the same with max_void_ratio_drift 1e-5 (10 times tighter)
#   fire-rate      the same with the servo at inertial number 0.2
# and pairs them seed by seed with claydem compare: OUT/<B>-vs-<A>.md and .csv for the pairs
# dynamics-0.9/dynamics, dynamics-ke/dynamics, fire/dynamics, fire/dynamics-0.9,
# fire/dynamics-ke, fire-drift/fire, fire-rate/fire and fire-drift/dynamics-ke. A run stopped
# part way goes on where it stopped when the script is called again (claydem run --restart).
# About 3.5 hours on 2 cores (the three dynamics runs take 2.5 of them). Writes nothing outside
# OUT. Stopped after 40 kPa, each seed is another sample than in the case's four stages (a
# random sample's cell follows the stage list): pair these runs with each other only.
set -euo pipefail
source "$(dirname "$0")/ensemble_lib.sh"
ensemble_args reference_spread "$@"
ensemble_needs reference_spread '^inertial_number = \[0.1, 0.05\]$' '^solver = "dynamics"' \
  '^stages_kpa = ' '^max_steps_per_stage = '
# The edits every copy shares, then each setting's own (sed expressions, ; separated).
common="$one_rate; s/^stages_kpa = .*/stages_kpa = [20, 40]/"
fire=$fire_as_quickstart
declare -A edits=(
  [dynamics]=''
  [dynamics-0.9]='s/^solver = "dynamics".*/&\ndamping_coefficient = 0.9/'
  [dynamics-ke]='s/^solver = "dynamics".*/&\nmax_kinetic_energy_ratio = 1e-7/'
  [fire]="$fire"
  [fire-drift]="$fire; s/^max_steps_per_stage = .*/&\nmax_void_ratio_drift = 1e-5/"
  [fire-rate]="$fire; s/^inertial_number = 0.1$/inertial_number = 0.2/"
)
for s in fire fire-drift fire-rate dynamics dynamics-0.9 dynamics-ke; do
  ensemble_copy "$s" "$common" "${edits[$s]}"
  ensemble_run "$s"
done
for pair in dynamics-0.9:dynamics dynamics-ke:dynamics fire:dynamics fire:dynamics-0.9 \
    fire:dynamics-ke fire-drift:fire fire-rate:fire fire-drift:dynamics-ke; do
  b=${pair%%:*} a=${pair#*:}
  "$exe" compare "$out/$a" "$out/$b" -o "$out/$b-vs-$a.csv" > "$out/$b-vs-$a.md"
  echo "== $b against $a"
  sed -n '/^| 1 |/p; /^| 2 |/p' "$out/$b-vs-$a.md" | head -2
done
