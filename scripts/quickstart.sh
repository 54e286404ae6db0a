#!/usr/bin/env bash
# The quickstart demonstration: until the DEM lands, a tour of `claydem pb` for montmorillonite
# (CEC 1 meq/g, 800 m^2/g) in 1 mM NaCl. Usage: quickstart.sh path/to/claydem
set -euo pipefail
exe=${1:-build/claydem}
out=out/quickstart
mkdir -p "$out"
echo "== one point: montmorillonite plates 2 x 5 nm apart in 1 mM NaCl"
"$exe" pb --salt NaCl --conc 1e-3 --cec 1 --ssa 800 --half-spacing-nm 5
echo
echo "== a batch of points (cases/pb-demo/points.csv -> $out/points_out.csv)"
"$exe" pb --input cases/pb-demo/points.csv --output "$out/points_out.csv"
echo
echo "== how good is the weak-overlap law u = 8 tanh(z/4) exp(-Kd)?"
"$exe" pb check-fit --fit weak-overlap --z 4:16 --kd 0.05:10 --nz 4 --nkd 40 \
  --output "$out/check_fit.csv" --plot "$out/check_fit.png"
