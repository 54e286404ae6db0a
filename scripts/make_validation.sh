#!/usr/bin/env bash
# Regenerates the figures and tables of docs/validation.md from case runs:
#   bash scripts/make_validation.sh            # parallel-stack and quasi-static (minutes)
#   bash scripts/make_validation.sh --all      # also the trend cases, the whole path and the
#                                              # 16-seed quasi-static ensemble (hours on 2 cores)
#   bash scripts/make_validation.sh --no-run   # only redraw from existing results
# Writes docs/img/validation_*.png and docs/validation-results.md; a case with no results in
# this checkout keeps its figure and its section of validation-results.md as they were.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=build/claydem
cases="parallel-stack quasi-static"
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
  "$py" scripts/quasi_static_ensemble.py cases/quasi-static-ensemble >/dev/null
fi
"$py" scripts/validation_figures.py
