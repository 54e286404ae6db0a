#!/usr/bin/env bash
# The quickstart: the case cases/quickstart (240 platelets in 1 mM NaCl, four stages, under a
# minute on two cores), then a short tour of `claydem pb`. Usage: quickstart.sh path/to/claydem
set -euo pipefail
exe=${1:-build/claydem}
echo "== claydem run cases/quickstart  (results in cases/quickstart/results/, ignored by git)"
"$exe" run cases/quickstart --fresh
echo
out=out/quickstart
mkdir -p "$out"
echo "== one point: montmorillonite plates 2 x 5 nm apart in 1 mM NaCl"
"$exe" pb --salt NaCl --conc 1e-3 --cec 1 --ssa 800 --half-spacing-nm 5
echo
echo "== how good is the weak-overlap law u = 8 tanh(z/4) exp(-Kd)?"
"$exe" pb check-fit --fit weak-overlap --z 4:16 --kd 0.05:10 --nz 4 --nkd 40 \
  --output "$out/check_fit.csv" --plot "$out/check_fit.png"
echo
echo "quickstart done: open cases/quickstart/results/report.md"
