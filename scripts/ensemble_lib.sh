# Sourced by solver_check.sh and reference_spread.sh, which run copies of
# cases/quasi-static-ensemble under OUT.

# The edits both scripts make (sed expressions): the case at its default rate only (inertial
# number 0.1, not its sweep of 0.1 and 0.05), and FIRE as the quickstart runs it (the case's
# solver line gives way to holds of up to 16 steps).
one_rate='s/^inertial_number = .*/inertial_number = 0.1/'
fire_as_quickstart='s/^solver = "dynamics".*/double_layer_max_interval = 16/'

# ensemble_args NAME ARGS...: checks ARGS (OUT [THREADS]) and sets root, exe (claydem, or
# $CLAYDEM), out, threads and case_file (the ensemble's case file), or exits 2.
ensemble_args() {
  local name=$1 f
  shift
  if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: $name.sh OUT [THREADS]" >&2
    exit 2
  fi
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  exe=${CLAYDEM:-$root/build/claydem}
  out=$1
  threads=${2:-$(nproc)}
  case_file=$root/cases/quasi-static-ensemble/case.toml
  for f in "$exe" "$case_file"; do
    if [ ! -e "$f" ]; then
      echo "$name: $f is missing (build claydem first: bash scripts/setup.sh quickstart)" >&2
      exit 2
    fi
  done
}

# ensemble_needs NAME PATTERN...: exits 2 unless the case file has a line matching each PATTERN
# (the lines that the calling script edits).
ensemble_needs() {
  local name=$1 line
  shift
  for line in "$@"; do
    grep -q "$line" "$case_file" || {
      echo "$name: $case_file has no line matching '$line' (this script edits it)" >&2
      exit 2
    }
  done
}

# ensemble_copy NAME SED...: writes OUT/NAME-case/case.toml, the case file edited by the sed
# expressions SED, in order.
ensemble_copy() {
  local name=$1 e args=()
  shift
  for e in "$@"; do args+=(-e "$e"); done
  mkdir -p "$out/$name-case"
  sed "${args[@]}" "$case_file" > "$out/$name-case/case.toml"
}

# ensemble_run NAME: runs the case OUT/NAME-case into OUT/NAME; a run begun before goes on
# where it stopped (claydem run --restart).
ensemble_run() {
  local resume=()
  compgen -G "$out/$1/*/checkpoint" >/dev/null && resume=(--restart)
  "$exe" run "$out/$1-case" --out "$out/$1" --threads "$threads" -q "${resume[@]}"
}
