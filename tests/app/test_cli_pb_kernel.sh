#!/usr/bin/env bash
# `claydem pb pair --kernel-model`: the pair-kernel model beside the 2D Poisson-Boltzmann solve.
# Its end terms are calibrated on stacked pairs 2 and 5 Debye lengths long (19.2 and 48.1 nm in
# 1 mM NaCl) at five half-gaps; the pairs here are 20 nm long, at other gaps, offset or
# tilted, so the 2D solve checks it where it was not fitted: the normal force within 7 % (item
# 4's 5 % plus the 2 % tolerance of these 2D solves; measured 1.3-4.8 %), the lateral force and
# torque within 20 % (1.2-11 %) and with the 2D PB's sign, which the local-gap model gets wrong in
# tilted pairs. --models-only gives the same model columns without the 2D solve.
# Usage: test_cli_pb_kernel.sh CLAYDEM
set -u
exe=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
source "$(dirname "$0")/check.sh"
{
  echo "electrolyte,conc_molL,epsr,T_K,bc,bc_value,length_nm,thickness_nm,offset_nm,center_distance_nm,angle_deg"
  echo "NaCl,1e-3,78.54,298.15,charge,-0.120607,20,1,0,5,0"
  echo "NaCl,1e-3,78.54,298.15,charge,-0.120607,20,1,0,6.42,20"
  echo "NaCl,1e-3,78.54,298.15,charge,-0.120607,20,1,5,4,0"
  echo "NaCl,1e-3,78.54,298.15,charge,-0.120607,20,1,0,9,10"
} > pairs.csv
check "kernel batch" expect_rc 0 "$exe" pb pair --input pairs.csv --output full.csv --kernel-model --tolerance 0.02
check "kernel calibrates once" test "$(grep -c calibrating err.txt)" -eq 1
check "kernel: end terms at two lengths" test "$(grep -c "end terms at L = " err.txt)" -eq 2
check "kernel against the 2D PB" python3 -c "
import csv
for r in csv.DictReader(open('full.csv')):
    fy, fx, tq = (float(r[k]) for k in ('normal_force_N_per_m', 'lateral_force_N_per_m', 'torque_N'))
    ky, kx, kt = (float(r[k]) for k in ('kernel_normal_force_N_per_m', 'kernel_lateral_force_N_per_m', 'kernel_torque_N'))
    assert abs(ky / fy - 1) < 0.07, r
    if float(r['angle_deg']) != 0 or float(r['offset_nm']) != 0:  # not stacked
        assert kx * fx > 0 and kt * tq > 0, r
        assert abs(kx / fx - 1) < 0.2 and abs(kt / tq - 1) < 0.2, r"
check "models only" expect_rc 0 "$exe" pb pair --input pairs.csv --output models.csv --kernel-model --models-only
check "models only: the same model columns, no 2D" python3 -c "
import csv, math
a, b = list(csv.DictReader(open('full.csv'))), list(csv.DictReader(open('models.csv')))
assert len(a) == len(b) == 4
for x, y in zip(a, b):
    assert math.isnan(float(y['normal_force_N_per_m'])), y
    for k in x:
        if k.startswith('kernel_') or k.startswith('dem_'):
            assert x[k] == y[k], (k, x[k], y[k])"
check "models only needs --input" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --models-only
check "models only message" grep -q -- "--models-only applies to --input" err.txt
check "kernel one pair" expect_rc 0 "$exe" pb pair --length-nm 20 --center-distance-nm 6.42 --angle-deg 20 --kernel-model --tolerance 0.05
check "kernel one pair row" grep -q "^kernel model " out.txt
summary
