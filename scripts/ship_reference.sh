#!/usr/bin/env bash
# Copies the small, deliberate part of a run's results into a case's shipped reference folder:
#   bash scripts/ship_reference.sh RESULTS_DIR CASE_DIR
# takes from RESULTS_DIR (and from each variant folder of a sweep below it) report.md, run.log,
# the CSV tables (e_logp.csv, stages.csv, theory.csv, sweep.csv) and the PNG figures, and puts
# them in CASE_DIR/reference/, which it replaces. Checkpoints, results.h5 and results.xdmf stay
# out of git: they are large and a rerun makes them again. `claydem run` never writes into
# reference/; shipping a result is this explicit step.
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: ship_reference.sh RESULTS_DIR CASE_DIR" >&2
  exit 2
fi
src=$1 case_dir=$2
if [ ! -f "$src/report.md" ]; then
  echo "ship_reference: $src/report.md is missing: not the results of a finished run" >&2
  exit 2
fi
if [ ! -f "$case_dir/case.toml" ]; then
  echo "ship_reference: $case_dir/case.toml is missing: not a case folder" >&2
  exit 2
fi
staging="$case_dir/reference.tmp.$$"
rm -rf "$staging"
mkdir -p "$staging"
copy_one() {  # copy_one FROM TO
  local from=$1 to=$2 f
  mkdir -p "$to"
  for f in report.md run.log e_logp.csv stages.csv theory.csv sweep.csv "$from"/*.png; do
    f=$(basename "$f")
    [ -f "$from/$f" ] && cp "$from/$f" "$to/$f"
  done
  return 0
}
copy_one "$src" "$staging"
for d in "$src"/*/; do
  d=${d%/}
  [ -f "$d/report.md" ] && copy_one "$d" "$staging/$(basename "$d")"
done
rm -rf "$case_dir/reference"
mv "$staging" "$case_dir/reference"
echo "ship_reference: $case_dir/reference/ now holds $(find "$case_dir/reference" -type f | wc -l) files from $src"
