#!/usr/bin/env bash
# Case folders as a user drives them: validation errors (file:line:column, closest key, exit 2,
# nothing written), the theory against the published Gouy-Chapman curve, sweeps, a run and its
# files, Ctrl-C with a checkpoint and --restart. Usage: test_cli_case.sh CLAYDEM SOURCE_DIR
set -u
exe=$1
src=$2
source "$(dirname "$0")/check.sh"
contains() { printf '%s' "$1" | grep -qF -- "$2"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The shipped cases are valid.
for c in "$src"/cases/*/; do
  [ -f "$c/case.toml" ] || continue
  "$exe" validate "$c" >/dev/null 2>"$tmp/err"
  check "shipped case $(basename "$c") validates" test $? -eq 0
done

# Platelets shorter than the map's 5 % length are warned of (exit 0), long ones are not.
err=$("$exe" validate "$src/cases/quickstart" 2>&1 >/dev/null)
check "short platelets: validate still passes" test $? -eq 0
check "short platelets are warned of" contains "$err" "warning: $src/cases/quickstart/case.toml: platelets as short as"
# A sweep warns once per fluid, not once per variant (the ensemble: 16 seeds x 2 rates).
err=$("$exe" validate "$src/cases/quasi-static-ensemble" 2>&1 >/dev/null)
check "a sweep of one fluid warns once" test "$(printf '%s\n' "$err" | grep -c 'warning:')" -eq 1
check "... naming its variants" contains "$err" "quasi-static-ensemble/case.toml [all 32 variants]: platelets as short as"
err=$("$exe" validate "$src/cases/concentration" 2>&1 >/dev/null)
check "a sweep of three fluids warns three times" test "$(printf '%s\n' "$err" | grep -c 'warning:')" -eq 3
err=$("$exe" validate "$src/cases/parallel-stack" 2>&1 >/dev/null)
check "2 um platelets are not" test -z "$err"

# Every key of the schema is documented in docs/cases.md.
keys=$("$exe" validate --keys | sed -n 's/^| `\([a-z_0-9]*\)`.*/\1/p')
check "keys listed" test "$(printf '%s\n' "$keys" | wc -l)" -gt 50
missing=0
for k in $keys; do grep -q "\`$k\`" "$src/docs/cases.md" || { echo "undocumented key: $k"; missing=1; }; done
check "docs/cases.md lists every key" test "$missing" -eq 0
# ... with the row that `validate --keys` prints (default, range and text), so the two agree.
stale=0
while IFS= read -r row; do
  grep -qxF -- "$row" "$src/docs/cases.md" || { echo "docs/cases.md differs from validate --keys: $row"; stale=1; }
done < <("$exe" validate --keys | grep '^| `')
check "docs/cases.md rows are those of validate --keys" test "$stale" -eq 0

# The base case (tests/app/stack_case.sh) and its broken variants.
source "$(dirname "$0")/stack_case.sh"
bad() {  # name, sed expression, expected text
  local d="$tmp/bad_$1"
  stack_case "$d"
  sed -i "$2" "$d/case.toml"
  local err
  err=$("$exe" run "$d" --out "$d/out" 2>&1 >/dev/null)
  local rc=$?
  check "$1 exits 2" test "$rc" -eq 2
  check "$1 message" contains "$err" "$3"
  check "$1 writes nothing" test ! -e "$d/out"
}
# refused NAME DIR TEXT [ARGS...]: `claydem run DIR ARGS` exits 2, says TEXT, and writes no
# DIR/results.
refused() {
  local name=$1 dir=$2 text=$3; shift 3
  local err
  err=$("$exe" run "$dir" -q "$@" 2>&1)
  check "$name: run exits 2" test $? -eq 2
  check "$name: run says why" contains "$err" "$text"
  check "$name: run writes nothing" test ! -e "$dir/results"
}
bad typo 's/concentration_mol_per_l/concentraton_mol_per_l/' \
  "case.toml:6:1: unknown key 'fluid.concentraton_mol_per_l' (did you mean 'fluid.concentration_mol_per_l'?)"
bad range 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = -1/' \
  "case.toml:6:27: fluid.concentration_mol_per_l: -1 is out of range: allowed (0, 5]"
bad type 's/generation = "stack"/generation = 3/' "sample.generation: expected a string, got a number"
bad fit_law 's/^\[contact\]/[double_layer]\nlaw = "fit"\nfit = "u = -kd"\n[contact]/' \
  "case.toml:9:7: double_layer.fit: the law cannot carry the stage at 10 kPa"
bad eps 's/^\[fluid\]/[fluid]\neps_r = 1/' "fluid.eps_r: 1 is out of range: allowed [2, 100]"
bad unload 's/^stages_kpa = .*/stages_kpa = [10, 100]\nunload_kpa = [10, 50]/' \
  "case.toml:14:19: loading.unload_kpa: 50 kPa is not below the stage before it (10 kPa); unloading stages decrease"
# Errors found after reading (the fluid, the surface, the PB range of a stage) name the line
# and column of the value too.
bad stage_range 's/^stages_kpa = .*/stages_kpa = [10, 900000]/' \
  "case.toml:13:19: loading.stages_kpa: 900000 kPa is outside what the PB module covers"
bad surface 's/^\[clay\]/[clay]\ncec_meq_per_g = 5/' \
  "case.toml:2:17: clay.cec_meq_per_g: surface charge -0.603"
bad choice 's/generation = "stack"/generation = "heap"/' "'heap' is not allowed: one of random, stack, csv"
bad thickness 's/^\[clay\]/[clay]\nthickness_nm = 2/' "disagrees with 2 / (rho_s S) = 0.9091 nm"
bad charge 's/^\[clay\]/[clay]\nsurface_charge_c_per_m2 = -0.1\ncec_meq_per_g = 1/' "not both"
bad section 's/^\[loading\]/[loadin]/' "unknown section [loadin] (did you mean 'loading'?)"
bad far_key 's/^\[loading\]/[loading]\nfoo = 1/' \
  "unknown key 'loading.foo' ([loading] takes stages_kpa, first_kpa, last_kpa, factor, unload_kpa; see docs/cases.md)"
bad far_section 's/^\[loading\]/[xyzzy]/' "unknown section [xyzzy] (allowed at the top level: title, clay,"
bad syntax 's/^\[loading\]/[loading/' "case.toml:12:"
bad salt 's/electrolyte = "NaCl"/electrolyte = "NaBr"/' "case.toml:5:15: fluid.electrolyte: unknown salt 'NaBr'"
bad unused 's/^\[sample\]/[sample]\nclearance_nm = 3/' "sample.clearance_nm: not used with generation = 'stack'"
# A setting that the chosen mode does not use is refused (it would do nothing) ...
bad unused_quadrature 's/^\[contact\]/[double_layer]\nlaw = "none"\nquadrature = "panels"\n[contact]/' \
  'double_layer.quadrature: not used with double_layer.law = "none"'
bad unused_panels 's/^\[contact\]/[double_layer]\npanels = 8\n[contact]/' \
  'double_layer.panels: not used with quadrature = "pieces"'
# The pair kernel needs what it is calibrated with (docs/dem.md, "Pair kernel").
bad kernel_points 's/^\[contact\]/[double_layer]\nkernel_piece_points = 6\n[contact]/' \
  'double_layer.kernel_piece_points: not used unless pair = "kernel" and quadrature = "pieces"'
bad kernel_fit 's/^\[contact\]/[double_layer]\npair = "kernel"\nquadrature = "panels"\nlaw = "weak-overlap"\n[contact]/' \
  'it needs law = "pb"'
bad kernel_vdw 's/^\[contact\]/[double_layer]\npair = "kernel"\nquadrature = "panels"\nhamaker_j = 2e-20\n[contact]/' \
  'has no Stern layer, adsorption or van der Waals'
bad unused_damping 's/^check_every = 250/check_every = 250\ndamping = "none"\ndamping_coefficient = 0.5/' \
  'numerics.damping_coefficient: not used with damping = "none"'
# ... but not where the key that makes it act is swept.
stack_case "$tmp/swept_rule"
sed -i 's/^\[contact\]/[double_layer]\nquadrature = ["pieces", "panels"]\npanels = 8\n[contact]/' "$tmp/swept_rule/case.toml"
"$exe" validate "$tmp/swept_rule" >/dev/null 2>&1
check "panels with a swept quadrature validate" test $? -eq 0
bad pictures_twice 's/^pictures = "none"/pictures = "all"\npicture_stages = [1]/; s/^plots = false/plots = true/' \
  "output.picture_stages: give output.pictures or output.picture_stages, not both"
bad pictures_unplotted 's/^pictures = "none"/pictures = "all"/' \
  'output.pictures: draws nothing with output.plots = false'
# A boolean can be swept, and values that differ only past the sixth digit are two variants.
stack_case "$tmp/swept_bool"
sed -i 's/^plots = false/plots = [false, true]/; s/^concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1.0000001e-3]/' "$tmp/swept_bool/case.toml"
out=$("$exe" validate "$tmp/swept_bool" 2>&1)
check "a swept boolean and close values validate" test $? -eq 0
check "... as four variants" contains "$out" "valid (4 variants)"
check "... named apart" contains "$out" "concentration_mol_per_l=0.0010000001,plots=true"
# bad_with_file NAME FILE CONTENT SED TEXT: a broken case with FILE (CONTENT, a printf format)
# beside its case.toml: validate exits 2 and says TEXT.
bad_with_file() {
  local d="$tmp/bad_$1"
  stack_case "$d"
  printf "$3" > "$d/$2"
  sed -i "$4" "$d/case.toml"
  local err
  err=$("$exe" validate "$d" 2>&1)
  check "$1 exits 2" test $? -eq 2
  check "$1 message" contains "$err" "$5"
}
# A csv sample's cell too small for the double layer's reach (though not for the platelets
# themselves): the error names the case file's width key.
bad_with_file csv_cell s.csv 'x_m,y_m,angle_rad,length_m\n1e-6,2e-7,0,2e-6\n3e-6,6e-7,0,2e-6\n' \
  '/^length_distribution/d; /^length_nm/d; s/^generation = "stack"/generation = "csv"\nfile = "s.csv"\nwidth_nm = 4100\nheight_nm = 1000/' \
  "case.toml:11:12: sample.width_nm: the periodic cell"
# The file sets the lengths and places the platelets: length and seed keys do nothing there.
bad_with_file csv_lengths s.csv 'x_m,y_m,angle_rad,length_m\n1e-6,2e-7,0,2e-6\n3e-6,6e-7,0,2e-6\n' \
  's/^generation = "stack"/generation = "csv"\nfile = "s.csv"\nwidth_nm = 40000\nheight_nm = 40000/' \
  "clay.length_distribution: not used with generation = 'csv'"
# One platelet carries no load: refused, not a run that reports K0 = nan.
bad_with_file csv_one s.csv 'x_m,y_m,angle_rad,length_m\n1e-5,2e-5,0,2e-6\n' \
  '/^length_distribution/d; /^length_nm/d; s/^generation = "stack"/generation = "csv"\nfile = "s.csv"\nwidth_nm = 40000\nheight_nm = 40000/' \
  "1 platelet(s); a sample needs at least 2"
bad stiffness 's/friction = 0.0/friction = 0.0\nstiffness_to_stress = 100/' "not both"
bad pictures 's/^pictures = "none"/picture_stages = [2, 9]/' "output.picture_stages: 9 is not a stage number (1 to 4)"
bad threads 's/^check_every = 250/check_every = 250\nthreads = [1, 2]/' \
  "case.toml:22:11: numerics.threads cannot be swept"
bad experiment 's/^plots = false/plots = false\nexperimental_csv = "exp.csv"/' "exp.csv: no such file"
bad_with_file experimental_row exp.csv 'sigma_v_kPa,void_ratio\n100,3.1\n200,abc\n' \
  's/^plots = false/plots = false\nexperimental_csv = "exp.csv"/' "exp.csv:3: column 'void_ratio'"
"$exe" run "$tmp/nonexistent" >/dev/null 2>&1
check "missing folder exits 2" test $? -eq 2
stack_case "$tmp/unwritable"
touch "$tmp/a_file"
refused "unwritable --out" "$tmp/unwritable" "a_file/results: cannot create the result folder" \
  --out "$tmp/a_file/results"
# A sample that cannot be made for its loading (a random one with too few platelets for the
# double layer's reach): bad input for run as for validate, found before anything is written.
stack_case "$tmp/few"
sed -i 's/^length_distribution = "fixed"/length_distribution = "uniform"\nlength_min_nm = 10\nlength_max_nm = 20/; /^length_nm/d; s/^generation = "stack"/generation = "random"\nplatelets = 60/; s/^stages_kpa = .*/stages_kpa = [20, 40]/' "$tmp/few/case.toml"
refused "too few platelets" "$tmp/few" "error: $tmp/few/case.toml:13:13: sample.platelets: 60 platelets are too few"
"$exe" validate "$tmp/few" >/dev/null 2>&1
check "too few platelets: validate exits 2" test $? -eq 2

# Stages that miss 100-1000 kPa: each report gives Cc over the run's own loading stages too,
# the stack's (by least squares over its e-log p rows) against the theory's, and so does the
# sweep's table.
stack_case "$tmp/low"
sed -i 's/^stages_kpa = .*/stages_kpa = [10, 20, 40]/; s/^concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1e-2]/' "$tmp/low/case.toml"
"$exe" run "$tmp/low" -q
check "low stages run" test $? -eq 0
check "low stages: Cc over the run's own stages" python3 - "$tmp/low/results" <<'PY'
import csv, math, re, sys
top = open(sys.argv[1] + "/report.md").read()
for v in ["concentration_mol_per_l=0.001", "concentration_mol_per_l=0.01"]:
    d = sys.argv[1] + "/" + v
    m = re.search(r"over this run's loading stages, 10-40 kPa: DEM ([0-9]+\.[0-9]+), "
                  r"theory ([0-9]+\.[0-9]+)", open(d + "/report.md").read())
    assert m, "no Cc over the run's own stages"
    rows = list(csv.DictReader(open(d + "/e_logp.csv")))
    x = [math.log10(float(r["sigma_v_kPa"])) for r in rows]
    y = [float(r["void_ratio"]) for r in rows]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    cc = -sum((a - mx) * (b - my) for a, b in zip(x, y)) / sum((a - mx) ** 2 for a in x)
    assert abs(float(m.group(1)) - cc) < 2e-3 * cc, (m.group(1), cc)
    assert abs(float(m.group(1)) / float(m.group(2)) - 1) < 5e-3, m.groups()
    row = re.search(r"\| " + re.escape(v) + r" \| 3 of 3 \| n/a \(10-40 kPa: ([0-9.]+)\)", top)
    assert row and abs(float(row.group(1)) / cc - 1) < 1e-3, (v, row and row.group(1), cc)
PY

# A run that diverges (contact only, contacts far too soft for 10 MPa) stops with exit 3, names
# the case keys that act on it, and keeps the tables and the last good checkpoint.
d="$tmp/diverge"
stack_case "$d"
sed -i 's/^\[fluid\]/[double_layer]\nlaw = "none"\n[fluid]/; s/normal_stiffness_pa = 1e5/normal_stiffness_pa = 1e3/; /^quadrature_reference_panels/d' "$d/case.toml"
"$exe" run "$d" -q >/dev/null 2>&1
check "diverged run exits 3" test $? -eq 3
check "diverged run says why" grep -q "runaway overlap" "$d/results/run.log"
check "diverged run names the key" grep -q "raise contact.stiffness_to_stress" "$d/results/run.log"
check "diverged run says to start over" grep -q "then run it again with --fresh" "$d/results/run.log"
check "diverged run keeps its checkpoint" test -f "$d/results/checkpoint/world.ckpt"
check "diverged run keeps its tables" test -f "$d/results/stages.csv"

# The theory against the reference Gouy-Chapman curve (constant charge, S 800 m^2/g, CEC
# 1 meq/g, rho_s 2.75 g/cm^3, NaCl 1e-3 M: e = 27.0, 9.58, 2.67, 0.531 at 10 kPa .. 10 MPa).
stack_case "$tmp/ok"
out=$("$exe" theory "$tmp/ok")
check "theory exits 0" test $? -eq 0
check "theory header" contains "$out" "stage,sigma_v_kPa,void_ratio,half_gap_nm"
check "theory values" python3 - "$out" <<'PY'
import csv, io, sys
rows = list(csv.DictReader(io.StringIO(sys.argv[1])))
ref = {10: 27.0, 100: 9.58, 1000: 2.67, 10000: 0.531}
ok = len(rows) == 4 and all(abs(float(r["void_ratio"]) / ref[round(float(r["sigma_v_kPa"]))] - 1) < 0.01 for r in rows)
sys.exit(0 if ok else 1)
PY
"$exe" theory "$tmp/ok" --output "$tmp/theory.csv"
check "theory to a file" test -s "$tmp/theory.csv"

# A Stern layer in a case (docs/pb.md, 5a): under constant charge the theory's half-gap is the
# Gouy-Chapman one plus the layer's thickness, exactly; its keys need each other.
stack_case "$tmp/stern"
printf '[stern]\nthickness_nm = 0.5\neps_r = 6\n' >> "$tmp/stern/case.toml"
stern_out=$("$exe" theory "$tmp/stern")
check "stern theory exits 0" test $? -eq 0
check "stern theory is GC shifted by delta" python3 - "$out" "$stern_out" <<'PY'
import csv, io, sys
gc, st = (list(csv.DictReader(io.StringIO(a))) for a in sys.argv[1:3])
ok = len(gc) == len(st) == 4 and all(
    abs(float(b["half_gap_nm"]) - float(a["half_gap_nm"]) - 0.5) < 1e-6 for a, b in zip(gc, st))
sys.exit(0 if ok else 1)
PY
# Van der Waals in a case: the theory follows the outer branch of the total pressure, below the
# Gouy-Chapman one, and collapses to contact (e = 0) above the barrier (2 MPa at 0.3 M NaCl).
stack_case "$tmp/vdw"
sed -i 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = 0.3/; s/^\[contact\]/[double_layer]\nhamaker_j = 2.2e-20\n[contact]/' "$tmp/vdw/case.toml"
stack_case "$tmp/vdw_off"
sed -i 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = 0.3/' "$tmp/vdw_off/case.toml"
check "vdw theory" python3 - "$("$exe" theory "$tmp/vdw")" "$("$exe" theory "$tmp/vdw_off")" <<'PY'
import csv, io, sys
on, off = (list(csv.DictReader(io.StringIO(a))) for a in sys.argv[1:3])
e_on = {round(float(r["sigma_v_kPa"])): float(r["void_ratio"]) for r in on}
e_off = {round(float(r["sigma_v_kPa"])): float(r["void_ratio"]) for r in off}
ok = 0 < e_on[10] < e_off[10] and 0 < e_on[100] < e_off[100] and e_on[10000] == 0 and e_off[10000] > 0
sys.exit(0 if ok else 1)
PY
bad vdw_no_law 's/^\[contact\]/[double_layer]\nlaw = "none"\nhamaker_j = 2.2e-20\n[contact]/; /^quadrature_reference_panels/d' \
  "van der Waals needs a double-layer law"
bad stern_no_eps 's/^\[contact\]/[stern]\nthickness_nm = 0.5\n[contact]/' \
  "stern.thickness_nm: a Stern layer needs stern.eps_r"
bad stern_eps_alone 's/^\[contact\]/[stern]\neps_r = 6\n[contact]/' \
  "stern.eps_r"
bad stern_energy_alone 's/^\[contact\]/[stern]\nadsorption_kt = 2\n[contact]/' \
  "without adsorption (stern.sites_per_nm2 > 0)"
bad stern_floor 's/^\[contact\]/[stern]\nthickness_nm = 0.5\neps_r = 6\n[double_layer]\nfloor_half_gap_nm = 0.3\n[contact]/' \
  "double_layer.floor_half_gap_nm: must be at least 0.55 nm"
bad stern_ukd 's/^\[contact\]/[stern]\nthickness_nm = 0.5\neps_r = 6\n[double_layer]\nlaw = "weak-overlap"\n[contact]/' \
  "a u-Kd law knows no Stern layer"
bad stern_co_ion 's/^\[contact\]/[stern]\nsites_per_nm2 = 0.1\nadsorption_kt = 2\nion = "Cl-"\n[contact]/' \
  "stern.ion: Stern adsorption: 'Cl-' is a co-ion"

# A sweep: two variants, a variant column in the theory.
stack_case "$tmp/sweep"
sed -i 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1e-2]/' "$tmp/sweep/case.toml"
out=$("$exe" validate "$tmp/sweep")
check "sweep has two variants" contains "$out" "valid (2 variants)"
out=$("$exe" theory "$tmp/sweep")
check "sweep theory has a variant column" contains "$out" "concentration_mol_per_l=0.01,4,10000"
# A value swept twice (1e-3 and 0.001 are one value), or values that differ only in
# characters a folder name does not keep, would run into one folder: refused, nothing written.
stack_case "$tmp/twice"
sed -i 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1e-2, 0.001]/' "$tmp/twice/case.toml"
refused "a value swept twice" "$tmp/twice" "case.toml:6:40: fluid.concentration_mol_per_l: the sweep lists 0.001 twice"
stack_case "$tmp/folders"
printf 'title = ["a b", "a_b"]\n%s\n' "$(cat "$tmp/folders/case.toml")" > "$tmp/folders/case.toml"
err=$("$exe" validate "$tmp/folders" 2>&1)
check "variants sharing a folder: validate exits 2" test $? -eq 2
check "variants sharing a folder: named" contains "$err" "the variants title=a b and title=a_b would share the result folder title=a_b"
refused "variants sharing a folder" "$tmp/folders" "would share the result folder title=a_b"
# --variant runs one variant of a sweep (by folder name or label) and keeps the others' results.
"$exe" run "$tmp/sweep" --out "$tmp/sweep/part" --variant concentration_mol_per_l=0.01 -q
check "--variant run exits 0" test $? -eq 0
check "--variant runs the chosen one" test -s "$tmp/sweep/part/concentration_mol_per_l=0.01/e_logp.csv"
check "--variant runs no other" test ! -e "$tmp/sweep/part/concentration_mol_per_l=0.001"
out=$("$exe" quadrature "$tmp/sweep" --out "$tmp/sweep/part" --panels 0 --reference 16)
check "quadrature of a part-run sweep exits 0" test $? -eq 0
check "quadrature covers the variant run" contains "$out" "(concentration_mol_per_l=0.01)"
check "quadrature names the one left out" contains "$out" "concentration_mol_per_l=0.001/checkpoint/world.ckpt, are left out"
check "--variant sweep table lists the one run" test "$(grep -c ',0.01,' "$tmp/sweep/part/sweep.csv")" -eq 4
check "--variant report names the one not run" contains "$(cat "$tmp/sweep/part/report.md")" "| concentration_mol_per_l=0.001 | not run |"
kept=$(md5sum <"$tmp/sweep/part/concentration_mol_per_l=0.01/stages.csv")
# (its number written in another form: 1e-3 is the variant named 0.001)
"$exe" run "$tmp/sweep" --out "$tmp/sweep/part" --variant concentration_mol_per_l=1e-3 -q
check "second --variant run exits 0" test $? -eq 0
check "second --variant runs the one named 0.001" test -s "$tmp/sweep/part/concentration_mol_per_l=0.001/e_logp.csv"
check "the first variant's results are kept" test "$(md5sum <"$tmp/sweep/part/concentration_mol_per_l=0.01/stages.csv")" = "$kept"
check "the sweep table has both" test "$(tail -n +2 "$tmp/sweep/part/sweep.csv" | wc -l)" -eq 8
check "each variant's stack on its own theory" python3 - "$tmp/sweep/part/sweep.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = len(rows) == 8 and all(r["converged"] == "true" and abs(float(r["void_ratio"]) / float(r["void_ratio_theory"]) - 1) < 0.005 for r in rows)
sys.exit(0 if ok else 1)
PY
"$exe" run "$tmp/sweep" --out "$tmp/sweep/bad" --variant concentration_mol_per_l=0.1 -q 2>"$tmp/err"
check "unknown --variant exits 2" test $? -eq 2
check "unknown --variant lists the variants" contains "$(cat "$tmp/err")" "its variants are concentration_mol_per_l=0.001, concentration_mol_per_l=0.01"
check "unknown --variant writes nothing" test ! -e "$tmp/sweep/bad"
"$exe" run "$tmp/ok" --out "$tmp/ok/bad" --variant concentration_mol_per_l=0.01 -q 2>"$tmp/err"
check "--variant on a case without a sweep exits 2" test $? -eq 2
check "--variant on a case without a sweep says so" contains "$(cat "$tmp/err")" "is not a sweep"

# A run: the files, their columns, and the stack on the theory within 0.5 %, loading and
# unloading (a frictionless stack is reversible).
sed -i 's/^stages_kpa = \[10, 100, 1000, 10000\]/stages_kpa = [10, 100, 1000, 10000]\nunload_kpa = [1000, 100]/' "$tmp/ok/case.toml"
"$exe" run "$tmp/ok" --out "$tmp/ok/out" -q
check "run exits 0" test $? -eq 0
for f in e_logp.csv stages.csv theory.csv results.h5 results.xdmf report.md run.log; do
  check "run wrote $f" test -s "$tmp/ok/out/$f"
done
check "e_logp columns" contains "$(head -1 "$tmp/ok/out/e_logp.csv")" "stage,sigma_v_kPa,sigma_h_kPa,void_ratio,converged"
check "stack matches theory" python3 - "$tmp/ok/out" <<'PY'
import csv, sys
e = list(csv.DictReader(open(sys.argv[1] + "/e_logp.csv")))
t = list(csv.DictReader(open(sys.argv[1] + "/theory.csv")))
ok = len(e) == 6 and all(a["converged"] == "true" and abs(float(a["void_ratio"]) / float(b["void_ratio"]) - 1) < 0.005 for a, b in zip(e, t))
sys.exit(0 if ok else 1)
PY
# Each stage's quadrature-error estimate (the default pieces, against the case's 256 panels).
check "stages.csv has the quadrature estimate" python3 - "$tmp/ok/out" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/stages.csv")))
ok = len(rows) == 6 and all(r["quadrature_reference_panels"] == "256" and
    all(math.isfinite(float(r[k])) for k in ("quadrature_stress_error", "quadrature_force_error",
                                             "quadrature_torque_error")) for r in rows)
sys.exit(0 if ok else 1)
PY
# Each stage's cutoff cost: a stack shields the rows behind the adjacent one, so widening the
# cutoff (to a tenth of its pressure, or as far as the cell allows) changes next to nothing.
check "stages.csv has the cutoff's cost" python3 - "$tmp/ok/out" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/stages.csv")))
ok = len(rows) == 6 and all(abs(float(r["cutoff_stress_error"])) < 1e-6 and
    0 < float(r["cutoff_reference_pressure_kPa"]) < float(r["cutoff_pressure_kPa"]) for r in rows)
sys.exit(0 if ok else 1)
PY
check "report gives the cutoff's cost" grep -q "What it cost, at the end of 6 of 6 stages" "$tmp/ok/out/report.md"
# The same stack with the fixed panels (4), at the lowest and the highest stress only: on the
# theory too, checked against the rule's default reference, max(256, 16 x 4) panels.
cp -r "$tmp/ok" "$tmp/panels" && rm -rf "$tmp/panels/out"
sed -i 's/^\[contact\]/[double_layer]\nquadrature = "panels"\n[contact]/; /^quadrature_reference_panels/d;
        s/^stages_kpa = .*/stages_kpa = [10, 10000]/; /^unload_kpa/d' "$tmp/panels/case.toml"
"$exe" run "$tmp/panels" --out "$tmp/panels/out" -q
check "panels run exits 0" test $? -eq 0
check "panels stack matches theory" python3 - "$tmp/panels/out" <<'PY'
import csv, sys
e = list(csv.DictReader(open(sys.argv[1] + "/e_logp.csv")))
t = list(csv.DictReader(open(sys.argv[1] + "/theory.csv")))
s = list(csv.DictReader(open(sys.argv[1] + "/stages.csv")))
ok = len(e) == 2 and all(a["converged"] == "true" and abs(float(a["void_ratio"]) / float(b["void_ratio"]) - 1) < 0.005 for a, b in zip(e, t))
ok = ok and all(r["quadrature_reference_panels"] == "256" and abs(float(r["quadrature_stress_error"])) < 1e-2 for r in s)
sys.exit(0 if ok else 1)
PY
out=$("$exe" quadrature "$tmp/ok" --out "$tmp/ok/out" --panels 0,4,64 --reference 256)
check "quadrature exits 0" test $? -eq 0
check "quadrature tables the panels" contains "$out" "| 64 | "
check "quadrature gives the cutoff's cost" contains "$out" "Cutoff (where Pi falls to"
check "quadrature tables the pieces" contains "$out" "| pieces | "
"$exe" quadrature "$tmp/sweep" >"$tmp/out" 2>"$tmp/err"
check "quadrature without a run exits 2" test $? -eq 2
check "quadrature without a run says why" contains "$(cat "$tmp/err")" "no checkpoint"
"$exe" quadrature "$tmp/ok" --out "$tmp/ok/out" --panels 4,64 --reference 64 >"$tmp/out" 2>"$tmp/err"
check "quadrature reference no finer than a rule exits 2" test $? -eq 2
check "quadrature reference no finer than a rule says why" contains "$(cat "$tmp/err")" "--reference 64: must be finer than every --panels count"
"$exe" quadrature "$tmp/ok" --out "$tmp/ok/out" --panels -1 >"$tmp/out" 2>"$tmp/err"
check "quadrature --panels -1 exits 2" test $? -eq 2
check "quadrature --panels -1 names the flag" contains "$(cat "$tmp/err")" "--panels"

# Plots: PNGs when a Python with matplotlib and h5py is there; without one, a warning and the
# data files all the same.
stack_case "$tmp/plots"
sed -i 's/^pictures = "none"/picture_stages = [1, 4]/; s/^plots = false/plots = true/' "$tmp/plots/case.toml"
CLAYDEM_PYTHON=/bin/false "$exe" run "$tmp/plots" -q 2>"$tmp/err"
check "no plotting Python still exits 0" test $? -eq 0
check "no plotting Python warns" contains "$(cat "$tmp/err")" "warning: no Python with matplotlib"
check "no plotting Python keeps the data" test -s "$tmp/plots/results/e_logp.csv"
check "no plotting Python draws nothing" test ! -e "$tmp/plots/results/e_logp.png"
check "... and its report links no figure" test -z "$(grep -F '.png)' "$tmp/plots/results/report.md")"
if /usr/bin/python3 -c 'import matplotlib, h5py' 2>/dev/null; then
  "$exe" run "$tmp/plots" -q --fresh 2>"$tmp/err"
  check "plots drawn" test -s "$tmp/plots/results/e_logp.png"
  check "pictures of the chosen stages" test -s "$tmp/plots/results/config_stage_004.png"
  check "no picture of other stages" test ! -e "$tmp/plots/results/config_stage_002.png"
fi

# interrupted_run DIR: a four-stage stack case in DIR whose every stage runs its 2000-step
# budget, started and stopped by Ctrl-C as soon as its first checkpoint is written; rc is the
# run's status.
interrupted_run() {
  stack_case "$1"
  sed -i 's/servo_tolerance = 0.002/servo_tolerance = 1e-9/; s/max_kinetic_energy_ratio = 1e-9/max_kinetic_energy_ratio = 1e-300/; s/max_steps_per_stage = 40000/max_steps_per_stage = 2000/' "$1/case.toml"
  "$exe" run "$1" -q &
  local pid=$!
  for _ in $(seq 600); do [ -e "$1/results/checkpoint/progress.bin" ] && break; sleep 0.1; done
  kill -INT "$pid"
  wait "$pid"
  rc=$?
}
# Ctrl-C: a checkpoint and exit 130; --restart finishes the run; a plain rerun is refused.
interrupted_run "$tmp/long"
check "interrupted run exits 130" test "$rc" -eq 130
check "checkpoint written" test -s "$tmp/long/results/checkpoint/world.ckpt"
"$exe" run "$tmp/long" -q >/dev/null 2>"$tmp/err"
check "unfinished run needs --restart" test $? -eq 2
check "says how" contains "$(cat "$tmp/err")" "--restart"
"$exe" run "$tmp/long" -q --restart
check "restart exits 0" test $? -eq 0
check "restart completes all stages" test "$(tail -n +2 "$tmp/long/results/e_logp.csv" | wc -l)" -eq 4
check "budget-limited stages are not converged" contains "$(cat "$tmp/long/results/e_logp.csv")" ",false,"
check "restart goes on inside the stage" grep -q "restarting in stage 1 of 4, at step" "$tmp/long/results/run.log"
# ... and gives the bits of a run never interrupted: the same final state, and the same stage
# table but for the wall times.
"$exe" run "$tmp/long" --out "$tmp/long_ref" -q
check "uninterrupted run exits 0" test $? -eq 0
# same_stages A B STEPS: the result folders A and B hold the same four stages (but for the
# wall times), each of STEPS steps.
same_stages() {
  python3 - "$@" <<'PY'
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(open(d + "/stages.csv"))] for d in sys.argv[1:3])
sys.exit(0 if a == b and len(a) == 4 and all(r["steps"] == sys.argv[3] for r in a) else 1)
PY
}
check "restarted run ends in the same state" cmp -s "$tmp/long/results/checkpoint/world.ckpt" "$tmp/long_ref/checkpoint/world.ckpt"
check "restarted run has the same stages" same_stages "$tmp/long/results" "$tmp/long_ref" 2000
# A restart of a case edited since its checkpoint is refused, and the results are left as
# they were.
sed -i 's/^concentration_mol_per_l = 1e-3/concentration_mol_per_l = 2e-3/' "$tmp/long/case.toml"
"$exe" run "$tmp/long" -q --restart >/dev/null 2>"$tmp/err"
check "restart of an edited case exits 2" test $? -eq 2
check "restart of an edited case says why" contains "$(cat "$tmp/err")" "the case changed since the checkpoint"
check "restart of an edited case leaves the results" cmp -s "$tmp/long/results/checkpoint/world.ckpt" "$tmp/long_ref/checkpoint/world.ckpt"
# A restart may change the step budget (and comments): the stage in progress and the later
# ones run to the new budget, to the bits of a run made with it from the start (the budget only
# ends a stage).
interrupted_run "$tmp/budget"
check "budget run interrupted" test "$rc" -eq 130
sed -i 's/max_steps_per_stage = 2000/max_steps_per_stage = 3000  # raised/' "$tmp/budget/case.toml"
echo "# a comment added" >>"$tmp/budget/case.toml"
"$exe" run "$tmp/budget" -q --restart 2>"$tmp/err"
check "restart under a raised budget exits 0" test $? -eq 0
check "restart names the new budget" grep -q "numerics.max_steps_per_stage is 3000 since the checkpoint (was 2000)" "$tmp/budget/results/run.log"
"$exe" run "$tmp/budget" --out "$tmp/budget_ref" -q
check "raised-budget run from the start exits 0" test $? -eq 0
check "restart under a raised budget ends in the same state" cmp -s "$tmp/budget/results/checkpoint/world.ckpt" "$tmp/budget_ref/checkpoint/world.ckpt"
check "restart under a raised budget has the same stages" same_stages "$tmp/budget/results" "$tmp/budget_ref" 3000
# A sweep interrupted before its second variant began (one thread: one variant at a time):
# --restart goes on with the first and runs the second.
stack_case "$tmp/sweep_stop"
sed -i 's/concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1e-2]/; s/servo_tolerance = 0.002/servo_tolerance = 1e-9/; s/max_steps_per_stage = 40000/max_steps_per_stage = 1500/' "$tmp/sweep_stop/case.toml"
"$exe" run "$tmp/sweep_stop" --threads 1 -q &
pid=$!
for _ in $(seq 600); do [ -e "$tmp/sweep_stop/results/concentration_mol_per_l=0.001/checkpoint/progress.bin" ] && break; sleep 0.1; done
kill -INT "$pid"
wait "$pid"
check "interrupted sweep exits 130" test $? -eq 130
check "its second variant had not begun" test ! -e "$tmp/sweep_stop/results/concentration_mol_per_l=0.01/checkpoint/progress.bin"
"$exe" run "$tmp/sweep_stop" --threads 1 -q --restart
check "sweep restart exits 0" test $? -eq 0
check "sweep restart completes both variants" test "$(tail -n +2 "$tmp/sweep_stop/results/sweep.csv" | wc -l)" -eq 8
"$exe" run "$tmp/ok" --out "$tmp/none" --restart >/dev/null 2>&1
check "restart without checkpoint exits 2" test $? -eq 2

summary
