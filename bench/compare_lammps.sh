#!/usr/bin/env bash
# The contact benchmark scene in claydem and in LAMMPS (Debian package `lammps`), side by side,
# one core each. Usage: bench/compare_lammps.sh [claydem] [platelets] [steps]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exe=${1:-build/claydem}
n=${2:-2048}
steps=${3:-2000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "== claydem (1 thread, pinned to CPU 0)"
taskset -c 0 "$exe" bench contact --platelets "$n" --steps "$steps" --threads 1 | tail -1
if ! command -v lmp >/dev/null; then
  echo "== LAMMPS: not installed (apt-get install lammps); skipped"
  exit 0
fi
python3 "$here/lammps/make_data.py" "$n" > "$work/data.rods"
(cd "$work" && taskset -c 0 lmp -in "$here/lammps/contact.in" -var data data.rods -var steps "$steps" -log log.lammps >/dev/null)
loop=$(awk '/^Loop time of/ {print $4}' "$work/log.lammps")
echo "== LAMMPS, Debian package $(dpkg-query -W -f='${Version}' lammps) (1 MPI task, pinned to CPU 0)"
awk -v n="$n" -v s="$steps" -v t="$loop" 'BEGIN {printf "loop %.3f s\nrod_steps_per_s=%.6g\n", t, n * s / t}'
