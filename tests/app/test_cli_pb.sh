#!/usr/bin/env bash
# The `claydem pb` command line as a user drives it. Checks exit codes, that bad input names the
# file, line and column and writes nothing, and the CSV/JSON contracts. Usage: test_cli_pb.sh CLAYDEM
set -u
exe=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
source "$(dirname "$0")/check.sh"
# bad_batch NAME FILE.csv MESSAGE: the batch exits 2, says MESSAGE, and writes no output.
bad_batch() {
  check "$1" expect_rc 2 "$exe" pb --input "$2" --output "${2%.csv}_out.csv"
  check "$1 message" grep -q "$3" err.txt
  check "$1 writes nothing" test ! -e "${2%.csv}_out.csv"
}

# One point, three formats. The pressure at 5 nm for montmorillonite in 1 mM NaCl is ~76 kPa.
check "text point" expect_rc 0 "$exe" pb --salt NaCl --conc 1e-3 --cec 1 --ssa 800 --half-spacing-nm 5
check "text has pressure" grep -q "^pressure  *7[0-9][0-9][0-9][0-9]\." out.txt
check "json point" expect_rc 0 "$exe" pb --half-spacing-nm 5 --format json
check "json parses" python3 -c "import json,sys; d=json.load(open('out.txt')); assert 7e4 < d['pressure_Pa'] < 8e4"
check "csv point" expect_rc 0 "$exe" pb --half-spacing-nm 5 --format csv
check "csv header" grep -q "^half_spacing_nm,kappa_inv_nm,psi_mid_mV,psi_surf_mV,pressure_Pa$" out.txt

# The inverse: the half-spacing for a pressure (Gouy-Chapman e = 2.20 per nm: 9.58 at 100 kPa).
check "inverse" expect_rc 0 "$exe" pb --pressure-pa 1e5 --format json
check "inverse half-spacing" python3 -c "import json; d=json.load(open('out.txt')); assert abs(d['pressure_Pa']/1e5-1) < 1e-9 and abs(2.2*d['half_spacing_nm']/9.58-1) < 0.01, d"
check "inverse out of range" expect_rc 2 "$exe" pb --pressure-pa 1e13
check "inverse and gap conflict" expect_rc 2 "$exe" pb --pressure-pa 1e5 --half-spacing-nm 3

# Bad flags: exit 2 with a message naming the problem.
check "unknown salt" expect_rc 2 "$exe" pb --salt NaBr --half-spacing-nm 5
check "unknown salt message" grep -q "unknown salt 'NaBr'" err.txt
check "not neutral" expect_rc 2 "$exe" pb --electrolyte "Na+:1e-3,Cl-:2e-3" --half-spacing-nm 5
check "net charge shown" grep -q "sum z_i c_i = -0.001 mol/L" err.txt
check "eps out of range" expect_rc 2 "$exe" pb --epsr 1 --half-spacing-nm 5
check "gap out of range" expect_rc 2 "$exe" pb --half-spacing-nm 0.01
check "bad flag" expect_rc 2 "$exe" pb --no-such-flag
check "bad format" expect_rc 2 "$exe" pb --half-spacing-nm 5 --format xml
check "conflicting bc" expect_rc 2 "$exe" pb --half-spacing-nm 5 --sigma -0.1 --psi-mv -50

# Batch CSV: quoted ion lists, mixtures, both boundary conditions.
cat > points.csv <<'CSV'
electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm
NaCl,1e-3,78.54,298.15,charge,-0.1206,5
"Na+:1e-3,Ca2+:1e-4,Cl-:1.2e-3",,78.54,298.15,charge,-0.1206,2
NaCl:1e-3+CaCl2:1e-4,,40,310,potential,-0.1,1.5
CSV
check "batch" expect_rc 0 "$exe" pb --input points.csv --output out.csv
check "batch header" grep -q "^electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,psi_mid_mV,psi_surf_mV,pressure_Pa,kappa_inv_nm$" out.csv
check "batch rows" test "$(wc -l < out.csv)" -eq 4
# A spreadsheet's CSV: a UTF-8 byte-order mark and CRLF line ends read as plain CSV.
printf '\xef\xbb\xbfelectrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\r\nNaCl,1e-3,78.54,298.15,charge,-0.1206,5\r\n' > bom.csv
check "byte-order mark and CRLF" expect_rc 0 "$exe" pb --input bom.csv --output bom_out.csv
check "byte-order mark and CRLF: the header read" grep -q "^electrolyte,conc_molL," bom_out.csv
check "byte-order mark and CRLF: the same pressure" test "$(cut -d, -f10 bom_out.csv | tail -1)" = "$(cut -d, -f10 out.csv | sed -n 2p)"
# A column named twice is an error naming it (the second would be silently ignored).
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,epsr\nNaCl,1e-3,78.54,298.15,charge,-0.1206,5,40\n' > twice.csv
check "column named twice" expect_rc 2 "$exe" pb --input twice.csv --output twice_out.csv
check "column named twice: named" grep -q "twice.csv:1: the header names column 'epsr' twice" err.txt
# A flag that would do nothing is refused (exit 2, its name), not ignored.
check "fluid flag with --input" expect_rc 2 "$exe" pb --input points.csv --output o2.csv --salt CaCl2
check "fluid flag with --input named" grep -q -- "--electrolyte,--salt: with --input the fluid" err.txt
check "fluid flag with --input writes nothing" test ! -e o2.csv
check "--format with --input" expect_rc 2 "$exe" pb --input points.csv --output o2.csv --format json
check "--output for one point" expect_rc 2 "$exe" pb --half-spacing-nm 5 --output o2.csv
check "--output for one point says why" grep -q -- "--output writes the results of --input" err.txt
check "--output for one point writes nothing" test ! -e o2.csv
check "--solver without --dimensionless" expect_rc 2 "$exe" pb --half-spacing-nm 5 --solver elliptic
check "batch quoting kept" grep -q '^"Na+:1e-3,Ca2+:1e-4,Cl-:1.2e-3",' out.csv
check "batch full precision" python3 -c "
import csv; r=list(csv.DictReader(open('out.csv')))
p=r[0]['pressure_Pa']; assert len(p.replace('.','').replace('e','').replace('+','').replace('-','')) >= 15, p"

# A bad row names file, line and column, and leaves no output file.
cat > bad.csv <<'CSV'
electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm
NaCl,1e-3,78.54,298.15,charge,-0.1206,5
NaCl,1e-3,abc,298.15,charge,-0.1206,5
CSV
check "bad row" expect_rc 2 "$exe" pb --input bad.csv --output bad_out.csv
check "bad row message" grep -q "bad.csv:3: column 'epsr': 'abc' is not a number" err.txt
check "no half-written output" test ! -e bad_out.csv
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,1e-3,78.54,298.15,pressure,1,5\n' > bad2.csv
bad_batch "bad bc" bad2.csv "bad2.csv:2: column 'bc': 'pressure' is not allowed; use 'charge'"
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,-1e-3,78.54,298.15,charge,-0.1206,5\n' > bad3.csv
bad_batch "negative conc" bad3.csv "bad3.csv:2: column 'conc_molL': '-1e-3' is not a positive concentration"
# Hostile cells: hex and an embedded NUL are not numbers; a huge bad field is not echoed whole.
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,1e-3,0x4e,298.15,charge,-0.1206,5\n' > hex.csv
check "hex number" expect_rc 2 "$exe" pb --input hex.csv --output bad_out.csv
check "hex number message" grep -q "hex.csv:2: column 'epsr': '0x4e' is not a number" err.txt
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,1e-3,78.54\0abc,298.15,charge,-0.1206,5\n' > nul.csv
check "NUL in a number" expect_rc 2 "$exe" pb --input nul.csv --output bad_out.csv
check "NUL in a number message" grep -q "nul.csv:2: column 'epsr': '78.54?abc' is not a number" err.txt
{ printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,1e-3,'; head -c 500000 /dev/zero | tr '\0' 'x'; printf ',298.15,charge,-0.1206,5\n'; } > huge.csv
check "a 500 kB field" expect_rc 2 "$exe" pb --input huge.csv --output bad_out.csv
check "... is not echoed whole" test "$(wc -c < err.txt)" -lt 400
check "... and says how long it is" grep -q "(500000 bytes) is not a number" err.txt
{ printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\nNaCl,1e-3,'; head -c 5000000 /dev/zero | tr '\0' 'x'; printf ',298.15,charge,-0.1206,5\n'; } > huge.csv
check "a 5 MB line" expect_rc 2 "$exe" pb --input huge.csv --output bad_out.csv
check "... is refused by its length" grep -q "huge.csv:2: a line of 5000034 bytes; at most 1048576" err.txt
check "--output equal to --input" expect_rc 2 "$exe" pb --input points.csv --output ./points.csv
check "... says so" grep -q "is the --input file" err.txt
check "... and keeps the input" grep -q "^electrolyte" points.csv
cp points.csv extra.csv
sed -i '1s/$/,stern_thicknes_nm/; 2,$s/$/,0.5/' extra.csv
check "an unread column runs" expect_rc 0 "$exe" pb --input extra.csv --output extra_out.csv
check "... with a warning naming it" grep -q "column 'stern_thicknes_nm' is not one claydem reads" err.txt
check "negative --conc" expect_rc 2 "$exe" pb --salt NaCl --conc=-1e-3 --half-spacing-nm 5
check "negative --conc names the flag" grep -q -- "--conc: -0.001 is not a positive concentration" err.txt

# Dimensionless grids, solved by CVODE and by the elliptic oracle: they must agree.
printf 'z,kd\n2,1.177704853084\n4,0.883777081331\n' > zgrid.csv
check "dimensionless potential" expect_rc 0 "$exe" pb --dimensionless --input zgrid.csv --output zout.csv
check "published u values" python3 -c "
import csv; r=list(csv.DictReader(open('zout.csv')))
assert abs(float(r[0]['u'])/1 - 1) < 1e-10 and abs(float(r[1]['u'])/2 - 1) < 1e-10, r"
printf 's,kd\n10,0.5\n100,2\n' > sgrid.csv
check "dimensionless charge cvode" expect_rc 0 "$exe" pb --dimensionless --input sgrid.csv --output s1.csv
check "dimensionless charge elliptic" expect_rc 0 "$exe" pb --dimensionless --solver elliptic --input sgrid.csv --output s2.csv
check "cvode equals elliptic" python3 -c "
import csv; a=list(csv.DictReader(open('s1.csv'))); b=list(csv.DictReader(open('s2.csv')))
assert all(abs(float(x['u'])/float(y['u'])-1) < 1e-10 and abs(float(x['z'])/float(y['z'])-1) < 1e-10 for x,y in zip(a,b))"

# Profile and check-fit.
check "profile" expect_rc 0 "$exe" pb profile --salt CaCl2 --conc 1e-3 --half-spacing-nm 3 --points 21 --output prof.csv
# A count that would not fit in memory (or one too small to hold the midplane) is refused.
check "profile --points too many" expect_rc 2 "$exe" pb profile --salt NaCl --conc 1e-3 --half-spacing-nm 3 --points 1000000000 --output big.csv
check "profile --points names the flag" grep -q -- "--points: Value 1000000000 not in range 3 to 100001" err.txt
check "profile --points too few" expect_rc 2 "$exe" pb profile --salt NaCl --conc 1e-3 --half-spacing-nm 3 --points 1 --output big.csv
check "no profile written" test ! -e big.csv
check "profile rows" test "$(wc -l < prof.csv)" -eq 22
check "profile columns" grep -q "^x_nm,psi_mV,c_Ca2+_molL,c_Cl-_molL$" prof.csv
check "check-fit" expect_rc 0 "$exe" pb check-fit --fit "u = 8*tanh(z/4)*exp(-kd)" --z 4:12 --kd 0.1:20 --nz 3 --nkd 20 --output fit.csv --plot ""
check "check-fit table" grep -q "both errors < 1 % for every z: Kd" out.txt
check "check-fit csv" test "$(wc -l < fit.csv)" -eq 61
check "check-fit grid too large" expect_rc 2 "$exe" pb check-fit --fit "u = 8*exp(-kd)" --nz 100000 --nkd 100000 --output huge.csv --plot ""
check "check-fit grid too large names the flags" grep -q -- "--nz 100000 and --nkd 100000: each must be 1..1000" err.txt
check "check-fit bad formula" expect_rc 2 "$exe" pb check-fit --fit "u = kd +" --plot ""

# The 2D pair solve: one pair in three formats; the 2D force on B is repulsive (+y), within
# 10 % of the parallel-plate P(h) L of the 1D module for a 200 nm pair (the end spill-over
# adds, a 2 nm half-gap is 0.2 Debye lengths), and A feels the opposite force.
check "pair json" expect_rc 0 "$exe" pb pair --length-nm 200 --center-distance-nm 5 --format json --tolerance 0.05
check "pair json values" python3 -c "
import json; d=json.load(open('out.txt'))
assert abs(d['on_a']['normal_force_N_per_m'] + d['normal_force_N_per_m']) < 1e-3 * d['normal_force_N_per_m'], d
assert 0 < d['error_estimate'] <= 0.05 and d['converged'], d
open('f.txt','w').write(repr(d['normal_force_N_per_m']))"
check "pair 1D pressure" expect_rc 0 "$exe" pb --half-spacing-nm 2 --format json
check "pair force near P L" python3 -c "
import json; p=json.load(open('out.txt'))['pressure_Pa']; f=float(open('f.txt').read())
assert 1.0 < f / (p * 200e-9) < 1.1, (f, p)"
check "pair text" expect_rc 0 "$exe" pb pair --length-nm 20 --center-distance-nm 6 --angle-deg 20 --tolerance 0.05
check "pair text rows" grep -q "^lateral force (x)" out.txt
check "pair csv" expect_rc 0 "$exe" pb pair --length-nm 20 --center-distance-nm 6 --format csv --tolerance 0.05
check "pair csv header" grep -q "^normal_force_N_per_m,lateral_force_N_per_m,torque_N,error_estimate,dem_normal_force_N_per_m,dem_lateral_force_N_per_m,dem_torque_N,converged,levels,nodes$" out.txt
check "pair overlap" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 0.5
check "pair overlap message" grep -q "the platelets overlap" err.txt
check "pair needs geometry" expect_rc 2 "$exe" pb pair --length-nm 20
check "pair output without input" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --output x.csv
check "pair bad tolerance" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --tolerance 0
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,length_nm,thickness_nm,offset_nm,center_distance_nm,angle_deg\nNaCl,1e-3,78.54,298.15,charge,-0.1,20,1,0,5,0\nNaCl,1e-1,78.54,298.15,potential,-0.05,10,1,5,3,10\n' > pairs.csv
check "pair batch" expect_rc 0 "$exe" pb pair --input pairs.csv --output pairs_out.csv --tolerance 0.05
check "pair batch rows" python3 -c "
import csv; r=list(csv.DictReader(open('pairs_out.csv'))); assert len(r) == 2
assert all(float(x['normal_force_N_per_m']) > 0 and float(x['dem_normal_force_N_per_m']) > 0 for x in r), r"
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,length_nm,thickness_nm,offset_nm,center_distance_nm,angle_deg\nNaCl,1e-3,78.54,298.15,charge,-0.1,20,1,0,0.8,0\n' > bad_pairs.csv
check "pair batch overlap" expect_rc 2 "$exe" pb pair --input bad_pairs.csv --output bad_out.csv
check "pair batch names the line" grep -q "bad_pairs.csv:2" err.txt
check "pair batch writes nothing" test ! -e bad_out.csv
check "pair batch refuses a geometry flag" expect_rc 2 "$exe" pb pair --input pairs.csv --output o.csv --angle-deg 3
check "an output fed back as input" expect_rc 2 "$exe" pb pair --input pairs_out.csv --output again.csv --models-only
check "... names the column" grep -q "pairs_out.csv: column 'normal_force_N_per_m' is one that this batch writes" err.txt
check "... and writes nothing" test ! -e again.csv

# A third platelet C (--third X,Y,ANGLE): stacked symmetrically above B, it leaves B balanced
# in the 2D solve and in the local-gap model, and C's normal force is A's, reversed (2D PB:
# the sum of the three forces is printed, zero for an isolated assembly).
check "pair third csv" expect_rc 0 "$exe" pb pair --length-nm 10 --center-distance-nm 4 --third 0,8,0 --format csv --tolerance 0.05
check "pair third csv values" python3 -c "
import csv; r=next(csv.DictReader(open('out.txt')))
c=float(r['c_normal_force_N_per_m']); assert c > 0, r
assert abs(float(r['normal_force_N_per_m'])) < 1e-3 * c, r
assert abs(float(r['dem_normal_force_N_per_m'])) < 1e-9 * c and float(r['dem_c_normal_force_N_per_m']) > 0, r"
check "pair third text" expect_rc 0 "$exe" pb pair --length-nm 10 --center-distance-nm 4 --third 3,8,10 --tolerance 0.05
check "pair third text sums" grep -q "^2D PB sum of forces" out.txt
check "pair third json" expect_rc 0 "$exe" pb pair --length-nm 10 --center-distance-nm 4 --third 3,8,10 --format json --tolerance 0.05
check "pair third json on C" python3 -c "
import json; d=json.load(open('out.txt')); assert d['on_c']['normal_force_N_per_m'] > 0 and d['dem_on_c']['normal_force_N_per_m'] > 0, d"
check "pair third overlap" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --third 2,5.5,0
check "pair third overlap message" grep -q "platelet C (centre 2, 5.5 nm) overlaps platelet B" err.txt
check "pair third needs three numbers" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --third 2,5.5
check "pair third is for one configuration" expect_rc 2 "$exe" pb pair --input pairs.csv --output o.csv --third 0,10,0

# A Stern layer and van der Waals (docs/pb.md): the flag and column contract. Constant charge: the
# diffuse layer is Gouy-Chapman's at h - delta, so at h = 1.5 nm with delta = 0.5 nm the pressure
# is the plain one at 1 nm; the surface lies sigma delta / (eps0 eps_S) below the OHP; the van
# der Waals pressure is -A/(6 pi) (D^-3 - 2 (D+t)^-3 + (D+2t)^-3) at D = 2h.
check "stern point" expect_rc 0 "$exe" pb --half-gap-nm 1.5 --stern-thickness-nm 0.5 --stern-eps-r 6 --hamaker-j 2.2e-20 --thickness-nm 0.96 --format json
cp out.txt stern.json
check "plain point at h - delta" expect_rc 0 "$exe" pb --half-gap-nm 1 --format json
check "stern shifts the diffuse layer" python3 -c "
import json, math
s = json.load(open('stern.json')); g = json.load(open('out.txt'))
assert abs(s['pressure_Pa'] / g['pressure_Pa'] - 1) < 1e-12, (s, g)
assert abs(s['psi_ohp_mV'] / g['psi_surf_mV'] - 1) < 1e-12
sigma = -1e-3 * 96485.33212 / 800
drop = sigma * 0.5e-9 / (8.8541878128e-12 * 6) * 1e3
assert abs((s['psi_surf_mV'] - s['psi_ohp_mV']) / drop - 1) < 1e-6, (s, drop)
D, t, A = 3e-9, 0.96e-9, 2.2e-20
p = -A / (6 * math.pi) * (D**-3 - 2 * (D + t)**-3 + (D + 2 * t)**-3)
assert abs(s['vdw_pressure_Pa'] / p - 1) < 1e-12 and abs(s['total_pressure_Pa'] - s['pressure_Pa'] - p) < 1e-6 * abs(p)"
check "stern csv columns" expect_rc 0 "$exe" pb --half-gap-nm 1.5 --stern-thickness-nm 0.5 --stern-eps-r 6 --hamaker-j 2.2e-20 --thickness-nm 0.96 --format csv
check "stern csv header" grep -q "^half_spacing_nm,kappa_inv_nm,psi_mid_mV,psi_surf_mV,pressure_Pa,psi_ohp_mV,sigma_diffuse_C_per_m2,sigma_adsorbed_C_per_m2,vdw_pressure_Pa,total_pressure_Pa$" out.txt
check "stern needs eps" expect_rc 2 "$exe" pb --half-gap-nm 1.5 --stern-thickness-nm 0.5
check "stern needs eps message" grep -q "stern-eps-r" err.txt
check "gap inside the stern reach" expect_rc 2 "$exe" pb --half-gap-nm 0.5 --stern-thickness-nm 0.5 --stern-eps-r 6
check "hamaker needs thickness" expect_rc 2 "$exe" pb --half-gap-nm 1 --hamaker-j 2e-20
check "hamaker with inverse refused" expect_rc 2 "$exe" pb --pressure-pa 1e5 --hamaker-j 2e-20 --thickness-nm 1
check "pair refuses a stern layer" expect_rc 2 "$exe" pb pair --length-nm 20 --center-distance-nm 5 --stern-thickness-nm 0.5 --stern-eps-r 6
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,stern_thickness_nm,stern_eps_r,hamaker_j,thickness_nm\nNaCl,1e-3,78.54,298.15,charge,-0.120607,1.5,0.5,6,2.2e-20,0.96\nNaCl,1e-3,78.54,298.15,potential,-0.1,2,0,0,0,0\n' > stern.csv
check "stern batch" expect_rc 0 "$exe" pb --input stern.csv --output stern_out.csv
check "stern batch columns" python3 -c "
import csv; r = list(csv.DictReader(open('stern_out.csv'))); assert len(r) == 2
assert float(r[0]['vdw_pressure_Pa']) < 0 and float(r[1]['vdw_pressure_Pa']) == 0
assert float(r[0]['psi_surf_mV']) < float(r[0]['psi_ohp_mV']) and r[1]['psi_ohp_mV'] == r[1]['psi_surf_mV'], r"
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,stern_thickness_nm,stern_eps_r\nNaCl,1e-3,78.54,298.15,charge,-0.12,1,0.5,0\n' > bad_stern.csv
bad_batch "stern batch bad eps" bad_stern.csv "bad_stern.csv:2: column 'stern_eps_r'"
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,hamaker_j\nNaCl,1e-3,78.54,298.15,charge,-0.12,1,1e-20\n' > bad_vdw.csv
bad_batch "vdw batch needs thickness" bad_vdw.csv "column 'hamaker_j' needs column 'thickness_nm'"

# Adsorption: Ca2+ bound in the layer screens the surface (a smaller diffuse charge, a lower
# pressure); a co-ion cannot adsorb; the batch names the row.
check "adsorption point" expect_rc 0 "$exe" pb --electrolyte "NaCl:1e-3+CaCl2:1e-3" --sigma -0.12 --half-gap-nm 2 --stern-thickness-nm 0.5 --stern-eps-r 20 --stern-sites-per-nm2 0.3 --stern-adsorption-kt 2 --format json
cp out.txt ads.json
check "no adsorption point" expect_rc 0 "$exe" pb --electrolyte "NaCl:1e-3+CaCl2:1e-3" --sigma -0.12 --half-gap-nm 2 --stern-thickness-nm 0.5 --stern-eps-r 20 --format json
check "adsorption screens" python3 -c "
import json; a = json.load(open('ads.json')); g = json.load(open('out.txt'))
assert a['sigma_adsorbed_C_per_m2'] > 0 and abs(a['sigma_diffuse_C_per_m2'] + 0.12 - a['sigma_adsorbed_C_per_m2']) < 1e-9
assert a['pressure_Pa'] < g['pressure_Pa'] and g['sigma_adsorbed_C_per_m2'] == 0, (a, g)"
check "co-ion cannot adsorb" expect_rc 2 "$exe" pb --half-gap-nm 2 --stern-thickness-nm 0.5 --stern-eps-r 20 --stern-sites-per-nm2 0.3 --stern-adsorption-kt 2 --stern-ion Cl-
check "adsorption energy needs sites" expect_rc 2 "$exe" pb --half-gap-nm 2 --stern-thickness-nm 0.5 --stern-eps-r 20 --stern-adsorption-kt 2
printf 'electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm,stern_thickness_nm,stern_eps_r,stern_sites_per_nm2,stern_adsorption_kt,stern_ion\nNaCl,1e-3,78.54,298.15,charge,-0.12,2,0.5,20,0.3,2,Na+\nNaCl,1e-3,78.54,298.15,charge,-0.12,2,0.5,20,0.3,2,Cl-\n' > bad_ads.csv
bad_batch "adsorbing co-ion in a batch" bad_ads.csv "bad_ads.csv:3: Stern adsorption: 'Cl-' is a co-ion"

# check-fit against the exact solution with a Stern layer (reduced: K delta, eps_r / eps_S).
check "check-fit with a Stern layer" expect_rc 0 "$exe" pb check-fit --fit weak-overlap --nz 2 --nkd 5 --stern-kdelta 0.05 --stern-eps-ratio 13 --output fit_stern.csv --plot ""
check "check-fit names the Stern reference" grep -q "with a Stern layer (K delta 0.05" out.txt
check "check-fit eps ratio needs kdelta" expect_rc 2 "$exe" pb check-fit --fit weak-overlap --stern-eps-ratio 13
check "check-fit bad kdelta" expect_rc 2 "$exe" pb check-fit --fit weak-overlap --nz 1 --nkd 2 --stern-kdelta -1 --plot ""

summary
