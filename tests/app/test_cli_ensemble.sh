#!/usr/bin/env bash
# Ensembles (docs/user-guide.md, "Ensembles"). 1. `claydem compare` against a hand computation:
# four seeds whose paired differences are 1, 3, 2 and 0 % give a mean of +1.50 %, SD 1.29 %,
# SE 0.65 % and, with t(3) = 3.182, the 95 % interval [-0.55 %, +3.55 %]. 2. A run with
# `sample.seeds = 3` at two loading rates: its ensemble.csv and report against an independent
# computation (Python's statistics, t(2) = 4.303) from the variants' own e_logp.csv, and
# compare against the same from the variants' tables. 3. Bad input exits 2 and writes nothing.
# Usage: test_cli_ensemble.sh CLAYDEM
set -u
exe=$1
source "$(dirname "$0")/check.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# 1. The hand computation, on a sweep.csv written here.
mkdir -p "$dir/good" "$dir/near" "$dir/bad"
{
  echo "variant,sample.seed,numerics.inertial_number,stage,sigma_v_kPa,void_ratio,converged,void_ratio_theory,K0,coordination,order_parameter"
  seed=1
  for pair in "10 10.1 0.80" "11 11.33 0.82" "12 12.24 0.84" "13 13 0.86"; do
    set -- $pair
    echo "a$seed,$seed,0.1,1,20,$1,true,9,0.8,2,0.1"
    echo "b$seed,$seed,0.05,1,20,$2,$([ "$seed" = 4 ] && echo false || echo true),9,$3,2.5,0.1"
    seed=$((seed + 1))
  done
} > "$dir/good/sweep.csv"
out=$("$exe" compare "$dir/good" "$dir/good" --select-a inertial_number=0.1 \
      --select-b numerics.inertial_number=0.05 -o "$dir/good/compare.csv")
check "compare runs" test $? -eq 0
row=$(printf '%s\n' "$out" | grep '^| 1 |')
has() { printf '%s' "$1" | grep -q -- "$2"; }
check "mean" has "$row" '| +1.50 % |'
check "sd and se" has "$row" '| 1.29 % | 0.65 % |'
check "interval" has "$row" '\[-0.55 %, +3.55 %\]'
check "converged count" has "$row" '| 7 of 8 |'
check "verdict" has "$out" '3.55 % (NOT within'
check "no seed count reaches 1 % at a 1.5 % mean" has "$row" 'none (|mean| >= 1 %)'
check "csv written" test -s "$dir/good/compare.csv"
# K0 differences 0, 0.02, 0.04 and 0.06: mean +0.03, SD 0.0258, interval +-3.182 x 0.0129;
# every Z differs by 0.5 and no order parameter at all (an interval of zero width).
fabric=$(printf '%s\n' "$out" | grep '^| 1 | 0.8000 |')
check "K0 of both sides and their paired difference" has "$fabric" \
  '| 0.8000 | 0.8300 | +0.0300 \[-0.0111, +0.0711\] |'
check "coordination" has "$fabric" '| 2.0000 | 2.5000 | +0.5000 \[+0.5000, +0.5000\] |'
check "order parameter" has "$fabric" '| 0.1000 | 0.1000 | +0.0000 \[+0.0000, +0.0000\] |'
check "the fabric in the csv" grep -q ',0.8,0.83,0.03,' "$dir/good/compare.csv"
check "a sweep.csv without the sample column: not checked, and said" has "$out" \
  'The samples could not be checked'
# The same table with each row's sample named: the same for seeds 1, 2 and 4 on both sides,
# two samples of seed 3 (a warning, on stderr and in the table, and the stage's count in the
# csv); the same numbers either way.
mkdir -p "$dir/samples"
awk -F, -v OFS=, 'NR == 1 { print $0, "sample"; next }
  { s = sprintf("%016x", $2); if ($2 == 3 && $3 == "0.05") s = "00000000000000ff"; print $0, s }' \
  "$dir/good/sweep.csv" > "$dir/samples/sweep.csv"
err=$("$exe" compare "$dir/samples" "$dir/samples" --select-a inertial_number=0.1 \
      --select-b inertial_number=0.05 -o "$dir/samples/compare.csv" 2>&1 >"$dir/samples/out.md")
check "two samples of a seed: still compared" test $? -eq 0
check "... with a warning that names the seed and both samples" has "$err" \
  "claydem: warning: .* placed different samples for 1 of the 4 seeds they both name (seed 3: sample 0000000000000003 in A, 00000000000000ff in B)"
check "... and in the table" grep -q '^\*\*Not paired by sample.\*\*' "$dir/samples/out.md"
check "... the same numbers" grep -q '| +1.50 % | 1.29 % | 0.65 % |' "$dir/samples/out.md"
check "... the count in the csv" python3 -c "
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
assert [x['different_samples'] for x in r] == ['1'], r" "$dir/samples/compare.csv"
# Differences 0.5, 0, 1 and 0.5 %: mean 0.50 %, SD 0.41 %; the interval's half-width
# t(n-1) 0.41 % / sqrt(n) first falls below the 0.5 % left at n = 6 (2.571 x 0.408 / 2.449).
{
  echo "variant,sample.seed,numerics.inertial_number,stage,sigma_v_kPa,void_ratio,converged,void_ratio_theory"
  seed=1
  for pair in "10 10.05" "10 10" "10 10.1" "10 10.05"; do
    set -- $pair
    echo "a$seed,$seed,0.1,1,20,$1,true,9"
    echo "b$seed,$seed,0.05,1,20,$2,true,9"
    seed=$((seed + 1))
  done
} > "$dir/near/sweep.csv"
row=$("$exe" compare "$dir/near" "$dir/near" --select-a inertial_number=0.1 \
      --select-b inertial_number=0.05 | grep '^| 1 |')
check "seeds for 1 %" has "$row" '| +0.50 % | 0.41 % | .* | 6 |'
out=$("$exe" compare "$dir/near" "$dir/near" --select-a inertial_number=0.1 \
      --select-b inertial_number=0.05)
check "a sweep.csv without the fabric columns says so" has "$out" \
  "No K0, coordination or order parameter: $dir/near/sweep.csv has no such columns"

# 3. Bad input: exit 2, a message naming the file or flag, nothing written.
echo "variant,numerics.inertial_number,stage,sigma_v_kPa,void_ratio,converged" > "$dir/bad/sweep.csv"
expect_error() {  # expect_error NAME TEXT ARGS...: exit 2 and TEXT in the message
  local name=$1 text=$2; shift 2
  local err
  err=$("$exe" "$@" 2>&1 >/dev/null)
  check "$name exits 2" test $? -eq 2
  check "$name says why" has "$err" "$text"
}
expect_error "no seed column" "$dir/bad/sweep.csv: no column sample.seed" \
  compare "$dir/bad" "$dir/bad" -o "$dir/bad/compare.csv"
check "nothing written" test ! -e "$dir/bad/compare.csv"
expect_error "missing folder" "$dir/missing/sweep.csv" compare "$dir/missing" "$dir/good"
expect_error "two ensembles in one run" "seed 1 is in two variants" compare "$dir/good" "$dir/good"
expect_error "unknown key" "rate is not a swept key" compare "$dir/good" "$dir/good" --select-a rate=1
expect_error "no value" "give KEY=VALUE" compare "$dir/good" "$dir/good" --select-a rate

# 2. A real ensemble: 3 seeds at two loading rates, two stages on a small budget.
mkdir -p "$dir/case"
cat > "$dir/case/case.toml" <<'TOML'
title = "ensemble test"
[clay]
length_distribution = "uniform"
length_min_nm = 10
length_max_nm = 20
[fluid]
electrolyte = "NaCl"
concentration_mol_per_l = 1e-2
[double_layer]
law = "pb"
quadrature = "panels"
panels = 2
cutoff_pressure_fraction = 3e-2
[contact]
stiffness_to_stress = 1000
[sample]
generation = "random"
platelets = 72
seed = 5
seeds = 3
initial_void_ratio = 24
[loading]
stages_kpa = [20, 40, 80]
[numerics]
max_steps_per_stage = 1000
min_steps_per_stage = 200
inertial_number = [0.1, 0.05]
[output]
pictures = "none"
TOML
"$exe" run "$dir/case" --out "$dir/run" -q --threads 2
check "the ensemble runs" test $? -eq 0
check "six variants, seeds 5 to 7" test "$(ls -d "$dir"/run/seed=[567]__* | wc -l)" -eq 6
check "ensemble.csv" test -s "$dir/run/ensemble.csv"
check "the report's section" grep -q '^## Ensembles' "$dir/run/report.md"
check "the report names the seeds" grep -q 'inertial_number=0.05: 3 seeds (5, 6, 7)' "$dir/run/report.md"
check "e_logp.png" test -s "$dir/run/e_logp.png"
"$exe" compare "$dir/run" "$dir/run" --select-a inertial_number=0.1 \
  --select-b inertial_number=0.05 -o "$dir/run/compare.csv" >/dev/null
check "compare on the run" test $? -eq 0
check "each seed placed one sample at both rates, and the seeds three" python3 - "$dir/run/sweep.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by_seed = {}
for r in rows:
    assert len(r["sample"]) == 16 and int(r["sample"], 16) != 0, r
    by_seed.setdefault(r["sample.seed"], set()).add(r["sample"])
assert all(len(v) == 1 for v in by_seed.values()), by_seed
assert len(set.union(*by_seed.values())) == 3, by_seed
PY
check "compare says the samples pair" grep -q 'Each of the 3 seeds placed the same sample in both runs' \
  <("$exe" compare "$dir/run" "$dir/run" --select-a inertial_number=0.1 --select-b inertial_number=0.05)
check "a run's report names its sample" grep -q "| platelets | 72 (random), t = 0.9091 nm, sample $(
  awk -F, 'NR == 2 { print $NF }' "$dir/run/sweep.csv") |" "$dir/run/$(awk -F, 'NR == 2 { print $1 }' "$dir/run/sweep.csv")/report.md"
# The same seeds stopped after 40 kPa: a random sample's cell follows the stage list (109.1 nm
# wide here against 97.9 through 80 kPa), so these are other samples, and compare says so.
mkdir -p "$dir/short"
sed -e 's/^stages_kpa = \[20, 40, 80\]$/stages_kpa = [20, 40]/' \
    -e 's/^inertial_number = \[0.1, 0.05\]$/inertial_number = 0.1/' \
    -e 's/^max_steps_per_stage = 1000$/max_steps_per_stage = 400/' \
    "$dir/case/case.toml" > "$dir/short/case.toml"
"$exe" run "$dir/short" --out "$dir/short/run" -q --threads 2
check "the shorter path runs" test $? -eq 0
err=$("$exe" compare "$dir/run" "$dir/short/run" --select-a inertial_number=0.1 2>&1 >/dev/null)
check "another stage list: other samples, and compare warns" has "$err" \
  'placed different samples for 3 of the 3 seeds'
python3 - "$dir/run" <<'PY'
import csv, math, os, statistics, sys
run = sys.argv[1]
T975 = {2: 4.302652729911275}  # Student t, 97.5 %, 2 degrees of freedom
def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
# e_logp.csv of each variant folder, named seed=S__inertial_number=R
tables, stages = {}, {}
for d in os.listdir(run):
    if os.path.isdir(os.path.join(run, d)):
        parts = dict(p.split("=") for p in d.split("__"))
        tables[(parts["seed"], parts["inertial_number"])] = rows(os.path.join(run, d, "e_logp.csv"))
        stages[(parts["seed"], parts["inertial_number"])] = rows(os.path.join(run, d, "stages.csv"))
assert len(tables) == 6, tables.keys()
def close(a, b, what, scale=0.0):
    # The tables hold 6 significant digits: a spread of values is good to about 1e-5 of them.
    assert math.isclose(a, b, rel_tol=2e-5, abs_tol=2e-5 * scale + 1e-12), (what, a, b)
def check_interval(values, mean, lo, hi, what, scale=None):
    m = statistics.mean(values)
    half = T975[len(values) - 1] * statistics.stdev(values) / math.sqrt(len(values))
    scale = scale or max(abs(v) for v in values)
    close(m, mean, what + " mean", scale)
    close(m - half, lo, what + " lo", scale)
    close(m + half, hi, what + " hi", scale)
checked = 0
for r in rows(os.path.join(run, "ensemble.csv")):
    rate, stage = r["group"].split("=")[1], int(r["stage"])
    mine = [tables[(s, rate)] for s in ("5", "6", "7")]
    e = [float(t[stage - 1]["void_ratio"]) for t in mine]
    check_interval(e, float(r["void_ratio_mean"]), float(r["void_ratio_ci95_lo"]),
                   float(r["void_ratio_ci95_hi"]), f"e {rate} {stage}")
    close(statistics.stdev(e), float(r["void_ratio_sd"]), "sd", max(e))
    close(statistics.stdev(e) / math.sqrt(3), float(r["void_ratio_se"]), "se", max(e))
    k0 = [float(t[stage - 1]["sigma_h_kPa"]) / float(t[stage - 1]["sigma_v_kPa"]) for t in mine]
    check_interval(k0, float(r["K0_mean"]), float(r["K0_ci95_lo"]), float(r["K0_ci95_hi"]), "K0")
    assert int(r["seeds"]) == 3
    assert int(r["converged"]) == sum(t[stage - 1]["converged"] == "true" for t in mine)
    if stage == 1:
        assert r["Cc_mean"] == "nan", r
    else:
        cc = [-(float(t[stage - 1]["void_ratio"]) - float(t[stage - 2]["void_ratio"])) /
              math.log10(float(t[stage - 1]["sigma_v_kPa"]) / float(t[stage - 2]["sigma_v_kPa"]))
              for t in mine]
        # (a slope of rounded values: good to about 1e-5 of e over the step in log10 sigma)
        step = min(abs(math.log10(float(t[stage - 1]["sigma_v_kPa"]) /
                                  float(t[stage - 2]["sigma_v_kPa"]))) for t in mine)
        check_interval(cc, float(r["Cc_mean"]), float(r["Cc_ci95_lo"]), float(r["Cc_ci95_hi"]),
                       "Cc", 3 * max(e) / step)
    checked += 1
assert checked == 6, checked
# The paired comparison, from the same tables.
for r in rows(os.path.join(run, "compare.csv")):
    stage = int(r["stage"])
    d = [(float(tables[(s, "0.05")][stage - 1]["void_ratio"]) -
          float(tables[(s, "0.1")][stage - 1]["void_ratio"])) /
         float(tables[(s, "0.1")][stage - 1]["void_ratio"]) for s in ("5", "6", "7")]
    check_interval(d, float(r["difference_mean"]), float(r["difference_ci95_lo"]),
                   float(r["difference_ci95_hi"]), f"difference {stage}")
    # K0, coordination and order parameter from each variant's stages.csv
    for q in ("K0", "coordination", "order_parameter"):
        st = {(s, rate): float(stages[(s, rate)][stage - 1][q])
              for s in ("5", "6", "7") for rate in ("0.1", "0.05")}
        d = [st[(s, "0.05")] - st[(s, "0.1")] for s in ("5", "6", "7")]
        scale = max(abs(v) for v in st.values())
        close(statistics.mean(st[(s, "0.1")] for s in ("5", "6", "7")), float(r[q + "_mean_a"]),
              q + " a", scale)
        close(statistics.mean(st[(s, "0.05")] for s in ("5", "6", "7")), float(r[q + "_mean_b"]),
              q + " b", scale)
        check_interval(d, float(r[q + "_difference_mean"]), float(r[q + "_difference_ci95_lo"]),
                       float(r[q + "_difference_ci95_hi"]), f"{q} difference {stage}", scale)
print("independent statistics agree")
PY
check "statistics against an independent computation" test $? -eq 0

# Seeds given twice, or too few: exit 2 before anything is written.
sed 's/^seed = 5$/seed = [5, 6]/' "$dir/case/case.toml" > "$dir/bad/case.toml"
expect_error "seeds and a seed list" "sample.seeds: give the seeds once" run "$dir/bad" --out "$dir/bad/run"
sed 's/^seeds = 3$/seeds = 1/' "$dir/case/case.toml" > "$dir/bad/case.toml"
expect_error "one seed" "allowed: 2 to 1000" run "$dir/bad" --out "$dir/bad/run"
check "no results folder" test ! -e "$dir/bad/run"
summary
