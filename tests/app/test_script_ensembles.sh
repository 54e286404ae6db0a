#!/usr/bin/env bash
# scripts/solver_check.sh and scripts/reference_spread.sh without their hours of runs: each
# with a stand-in for claydem that only records what it was asked to run, so that the copies of
# cases/quasi-static-ensemble they write can be checked. Every copy must be a valid case (the
# real claydem validates it), differ from the shipped case in the lines its setting names and no
# other, and be run once into its own folder under OUT. Bad arguments and a missing claydem exit
# 2 with a message; a second call resumes the runs begun (--restart).
# Usage: test_script_ensembles.sh CLAYDEM SCRIPTS_DIR
set -u
claydem=$(realpath "$1")
scripts=$(realpath "$2")
source "$(dirname "$0")/check.sh"
case_file=$scripts/../cases/quasi-static-ensemble/case.toml
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
# The stand-in: appends its arguments to calls.txt; "run DIR --out OUT" leaves OUT/seed=1/checkpoint.
cat > fake.sh <<'EOF'
#!/usr/bin/env bash
echo "$*" >> "$(dirname "$0")/calls.txt"
if [ "$1" = run ]; then mkdir -p "$4/seed=1" && touch "$4/seed=1/checkpoint"; fi
EOF
chmod +x fake.sh

# changed COPY: the lines of COPY that the shipped case does not have, one per line, sorted.
changed() { diff <(sort "$case_file") <(sort "$1") | sed -n 's/^> //p' | sort | tr '\n' '|'; }

check "solver_check: no OUT, usage, exit 2" \
  expect_rc 2 bash "$scripts/solver_check.sh"
check "reference_spread: three arguments, usage, exit 2" \
  expect_rc 2 bash "$scripts/reference_spread.sh" a b c
check "the usage names the script" grep -q "usage: reference_spread.sh OUT \[THREADS\]" err.txt
check "reference_spread: a missing claydem, exit 2" \
  expect_rc 2 env CLAYDEM="$dir/none" bash "$scripts/reference_spread.sh" out
check "the message names the missing file" grep -q "$dir/none is missing" err.txt
check "nothing written for it" test ! -e out

check "reference_spread with the stand-in" \
  expect_rc 0 env CLAYDEM="$dir/fake.sh" bash "$scripts/reference_spread.sh" rs 2
settings="fire fire-drift fire-rate dynamics dynamics-0.9 dynamics-ke"
for s in $settings; do
  check "$s: a valid case" expect_rc 0 "$claydem" validate "rs/$s-case"
  check "$s: run once into rs/$s" test "$(grep -c "^run rs/$s-case --out rs/$s --threads 2 -q$" calls.txt)" -eq 1
done
stages='stages_kpa = [20, 40]|'
rate='inertial_number = 0.1|'
fire_lines='double_layer_max_interval = 16|'
check "dynamics: the stages and the rate only" test "$(changed rs/dynamics-case/case.toml)" = "$rate$stages"
check "dynamics-0.9: and the damping" test "$(changed rs/dynamics-0.9-case/case.toml)" = \
  "damping_coefficient = 0.9|$rate$stages"
check "dynamics-ke: and the kinetic-energy ratio" test "$(changed rs/dynamics-ke-case/case.toml)" = \
  "$rate"'max_kinetic_energy_ratio = 1e-7|'"$stages"
check "fire: the holds in place of the solver" test "$(changed rs/fire-case/case.toml)" = \
  "$fire_lines$rate$stages"
check "fire: no solver line" bash -c "! grep -q '^solver' rs/fire-case/case.toml"
check "fire-drift: and the drift" test "$(changed rs/fire-drift-case/case.toml)" = \
  "$fire_lines$rate"'max_void_ratio_drift = 1e-5|'"$stages"
check "fire-rate: the servo at 0.2" test "$(changed rs/fire-rate-case/case.toml)" = \
  "$fire_lines"'inertial_number = 0.2|'"$stages"
for pair in dynamics-0.9:dynamics dynamics-ke:dynamics fire:dynamics fire:dynamics-0.9 \
    fire:dynamics-ke fire-drift:fire fire-rate:fire fire-drift:dynamics-ke; do
  b=${pair%%:*} a=${pair#*:}
  check "compare $b against $a" grep -q "^compare rs/$a rs/$b -o rs/$b-vs-$a.csv$" calls.txt
done
check "a second call resumes every run" \
  expect_rc 0 env CLAYDEM="$dir/fake.sh" bash "$scripts/reference_spread.sh" rs 2
check "  with --restart" test "$(grep -c -- "-q --restart$" calls.txt)" -eq 6

rm -f calls.txt
check "solver_check with the stand-in" \
  expect_rc 0 env CLAYDEM="$dir/fake.sh" bash "$scripts/solver_check.sh" sc 1
for s in fire fire-true dynamics; do
  check "solver_check $s: a valid case" expect_rc 0 "$claydem" validate "sc/$s-case"
  check "solver_check $s: run" grep -q "^run sc/$s-case --out sc/$s --threads 1 -q$" calls.txt
done
check "solver_check dynamics: the rate only" test "$(changed sc/dynamics-case/case.toml)" = "$rate"
check "solver_check fire: and the holds" test "$(changed sc/fire-case/case.toml)" = "$fire_lines$rate"
check "solver_check fire-true: and the true masses" \
  test "$(changed sc/fire-true-case/case.toml)" = "$fire_lines"'fire_masses = "true"|'"$rate"
check "solver_check compares fire against dynamics" \
  grep -q "^compare sc/dynamics sc/fire -o sc/compare.csv$" calls.txt
check "solver_check compares fire-true against dynamics" \
  grep -q "^compare sc/dynamics sc/fire-true -o sc/fire-true-vs-dynamics.csv$" calls.txt
check "solver_check compares fire-true against fire" \
  grep -q "^compare sc/fire sc/fire-true -o sc/fire-true-vs-fire.csv$" calls.txt
summary
