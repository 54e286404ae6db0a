#!/usr/bin/env bash
# An 8-variant sweep (the tests' parallel stack, tests/app/stack_case.sh, in four salt
# concentrations by two permittivities) on one core, on one rank of 2 threads, and on 2 ranks
# of 1 thread: wall time and parallel efficiency, speedup over one core / 2 (bench/RESULTS.md).
# Usage: bash bench/run_mpi_sweep.sh CLAYDEM [WORK_DIR]
set -euo pipefail
exe=$(readlink -f "$1")
work=${2:-$(mktemp -d)}
source "$(dirname "$0")/../tests/app/stack_case.sh"
stack_case "$work/case"
sed -i 's/^concentration_mol_per_l = 1e-3/concentration_mol_per_l = [3e-4, 1e-3, 3e-3, 1e-2]\neps_r = [78.54, 40]/' \
  "$work/case/case.toml"
mpi=(mpirun --allow-run-as-root --oversubscribe --bind-to none)  # (bound, a rank of 2 threads gets 1 core)
seconds() { local t0=$EPOCHREALTIME; "$@" >/dev/null; awk "BEGIN { print $EPOCHREALTIME - $t0 }"; }
rm -rf "$work"/out_*
t1=$(seconds "$exe" run "$work/case" --out "$work/out_serial" --threads 1 -q)
t12=$(seconds "${mpi[@]}" -n 1 "$exe" run "$work/case" --out "$work/out_1x2" --threads 2 -q)
t21=$(seconds "${mpi[@]}" -n 2 "$exe" run "$work/case" --out "$work/out_2x1" -q)
printf '| layout | wall s | efficiency |\n|---|---|---|\n'
printf '| 1 process, 1 thread | %.1f | 1 |\n' "$t1"
eff() { awk "BEGIN { print $t1 / (2 * $1) }"; }
printf '| mpirun -n 1, --threads 2 | %.1f | %.2f |\n' "$t12" "$(eff "$t12")"
printf '| mpirun -n 2, 1 thread each | %.1f | %.2f |\n' "$t21" "$(eff "$t21")"
