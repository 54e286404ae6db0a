#!/usr/bin/env bash
# Regenerates the figures and tables of docs/validation.md from case runs:
#   bash scripts/make_validation.sh            # parallel-stack, stern, dlvo, quasi-static-stack and
#                                              # quasi-static (about 40 minutes on 2 cores)
#   bash scripts/make_validation.sh --all      # also the trend cases, the whole path and the
#                                              # 16-seed quasi-static ensemble (hours on 2 cores)
#   bash scripts/make_validation.sh --no-run   # only redraw from existing results
# Writes docs/img/validation_*.png and docs/validation-results.md; a case with no results in
# this checkout keeps its figure and its section of validation-results.md as they were. Ends
# with scripts/check_trends.py where the trend cases have results, and returns its status.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=build/claydem
cases="parallel-stack stern dlvo quasi-static-stack quasi-static"
run=1
for a in "$@"; do
  case "$a" in
    --all) cases="$cases valence dielectric concentration semi-empirical unloading full-path quasi-static-ensemble" ;;
    --no-run) run=0 ;;
    *) echo "make_validation: unknown option $a" >&2; exit 2 ;;
  esac
done
if [ "$run" = 1 ]; then
  for c in $cases; do "$exe" run "cases/$c" --fresh -q; done
fi
py=${CLAYDEM_PYTHON:-/usr/bin/python3}
if [ -f cases/quasi-static-ensemble/results/sweep.csv ]; then
  "$exe" compare cases/quasi-static-ensemble/results cases/quasi-static-ensemble/results \
    --select-a inertial_number=0.1 --select-b inertial_number=0.05 \
    > cases/quasi-static-ensemble/results/compare.md
fi
"$py" scripts/validation_figures.py
# The trends of the random assemblies (docs/validation.md), where their cases have results:
# the script's status is check_trends.py's (1 if a trend fails, 2 if a case cannot be checked).
if [ -d cases/concentration/results ] || [ -d cases/valence/results ] || [ -d cases/dielectric/results ]; then
  status=0
  "$py" scripts/check_trends.py || status=$?
  exit "$status"
fi
echo "make_validation: no results of the trend cases here, so no trend check (--all runs them)"
