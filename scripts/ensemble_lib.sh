# Sourced by solver_check.sh and reference_spread.sh, which run copies of
# cases/quasi-static-ensemble under OUT.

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

# ensemble_run NAME: runs the case OUT/NAME-case into OUT/NAME; a run begun before goes on
# where it stopped (claydem run --restart).
ensemble_run() {
  local resume=()
  compgen -G "$out/$1/*/checkpoint" >/dev/null && resume=(--restart)
  "$exe" run "$out/$1-case" --out "$out/$1" --threads "$threads" -q "${resume[@]}"
}
