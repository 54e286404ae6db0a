#!/usr/bin/env bash
# scripts/check_trends.py against hand-made results. Each variant's e is a straight line in
# log10(sigma_v) over 100-1600 kPa, e = e100 - Cc log10(sigma_v / 100 kPa), so its Cc over
# 100-1000 kPa is the slope exactly, and where the lines start 4 apart and end 1.59 apart the
# curves converge (1.59 <= 4 / 2). Then one case at a time is broken: two curves that cross
# (from 800 kPa on), curves that do not converge, low-stress Cc in the wrong order, an unfinished
# run, a valence pair at unequal normality, and two cations of the same valence.
# Usage: test_script_trends.sh SCRIPT
set -u
script=$1
source "$(dirname "$0")/check.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# write ROOT CASE VARIANT E100 CC: a finished run of five loading stages, 100 to 1600 kPa.
write() {
  local d="$1/cases/$2/results/$3"
  mkdir -p "$d"
  python3 - "$d" "$4" "$5" <<'EOF'
import math, sys
d, e100, c = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
stages = [100, 200, 400, 800, 1600]
with open(f"{d}/e_logp.csv", "w") as f:
    f.write("stage,sigma_v_kPa,sigma_h_kPa,void_ratio,converged,target_kPa,K0\n")
    for k, p in enumerate(stages, 1):
        f.write(f"{k},{p},{0.8 * p},{e100 - c * math.log10(p / 100)},{str(k % 2 == 1).lower()},{p},0.8\n")
with open(f"{d}/theory.csv", "w") as f:
    f.write("stage,sigma_v_kPa,void_ratio,half_gap_nm\n")
    for k, p in enumerate(stages, 1):
        f.write(f"{k},{p},{e100 + 1 - (c + 1) * math.log10(p / 100)},1\n")
EOF
}
good() {
  write "$1" concentration concentration_mol_per_l=0.001 10 4
  write "$1" concentration concentration_mol_per_l=0.01 8 3
  write "$1" concentration concentration_mol_per_l=0.1 6 2
  write "$1" valence electrolyte=NaCl_1e-3 10 4
  write "$1" valence electrolyte=CaCl2_5e-4 6 2
  write "$1" dielectric eps_r=78.54 10 4
  write "$1" dielectric eps_r=40 8 3
  write "$1" dielectric eps_r=20 6 2
}
run() { out=$(python3 "$script" "$1" 2>&1); rc=$?; }
has() { printf '%s\n' "$out" | grep -qF -- "$1"; }

good "$dir/ok"
run "$dir/ok"
check "trends hold: exit 0" test $rc -eq 0
check "verdict" has "all trends hold"
check "Cc is the slope, theory next to it" has "| concentration | concentration_mol_per_l=0.01 | 3 of 5 | 3.000 | 4.000 |"
check "valence Cc" has "| valence | electrolyte=CaCl2_5e-4 | 3 of 5 | 2.000 | 3.000 |"
check "dielectric ordered by falling eps_r" has "ordered as eps_r=78.54, eps_r=40, eps_r=20"
check "low-stress Cc" has "Cc over 100-200 kPa falls as the concentration rises: 4.00, 3.00, 2.00"
check "spread" has "spread of e 4.000 at 100 kPa, 1.592 at 1600 kPa"

good "$dir/cross"
write "$dir/cross" dielectric eps_r=40 8 1.2   # above eps_r 78.54 from 800 kPa on
run "$dir/cross"
check "crossing curves: exit 1" test $rc -eq 1
check "names the stages" has "FAIL  dielectric: e falls with eps_r, at every stage; not at 800 kPa: "
check "and the values" has "; 1600 kPa: 5.184, 6.555, 3.592"
check "the other cases still checked" has "PASS  valence: e falls with the cation's valence"

good "$dir/apart"
write "$dir/apart" valence electrolyte=CaCl2_5e-4 6 4   # parallel lines: the spread stays 4
run "$dir/apart"
check "curves that stay apart: exit 1" test $rc -eq 1
check "says so" has "FAIL  valence: the curves converge: spread of e 4.000 at 100 kPa, 4.000 at 1600 kPa"

good "$dir/lowcc"
# Still ordered at every stage, and converging (spread 3 to 1.32), but Cc 4.0, 2.4, 2.6.
write "$dir/lowcc" concentration concentration_mol_per_l=0.01 8 2.4
write "$dir/lowcc" concentration concentration_mol_per_l=0.1 7 2.6
run "$dir/lowcc"
check "low-stress Cc out of order: exit 1" test $rc -eq 1
check "names the Cc" has "FAIL  concentration: Cc over 100-200 kPa falls as the concentration rises: 4.00, 2.40, 2.60"
check "only that" has "PASS  concentration: e falls as the concentration rises, at every stage (5 stages)"
check "converging" has "PASS  concentration: the curves converge"

good "$dir/short"
sed -i '$d' "$dir/short/cases/concentration/results/concentration_mol_per_l=0.1/e_logp.csv"
run "$dir/short"
check "unfinished run: exit 2" test $rc -eq 2
check "names the file" has "concentration_mol_per_l=0.1/e_logp.csv: 4 of 5 stages; the run is not finished"

good "$dir/norm"
rm -r "$dir/norm/cases/valence/results/electrolyte=CaCl2_5e-4"
write "$dir/norm" valence electrolyte=CaCl2_1e-3 6 2
run "$dir/norm"
check "unequal normality: exit 2" test $rc -eq 2
check "says why" has "valence: the variants are not at one normality"

good "$dir/same"
write "$dir/same" valence electrolyte=KCl_1e-3 9 3.5
run "$dir/same"
check "two cations of one valence: exit 2" test $rc -eq 2
check "says so" has "valence: two variants have cations of the same valence"

run "$dir/none"
check "no results: exit 2" test $rc -eq 2
check "names the folder" has "none/cases/concentration/results: not found"
summary
