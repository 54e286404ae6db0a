#!/usr/bin/env bash
# Running the main job never changes a tracked file: on a fresh clone, the quickstart run,
# interrupted by Ctrl-C and then continued (and interrupted again), leaves `git status` clean,
# its shipped reference results included. Skipped (77) where the source is not a git checkout.
# Usage: test_clean_checkout.sh CLAYDEM SOURCE_DIR
set -u
exe=$1
src=$2
source "$(dirname "$0")/check.sh"
command -v git >/dev/null && git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1 || {
  echo "not a git checkout: skipped"
  exit 77
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git clone -q "$src" "$tmp/clone" || exit 1
cd "$tmp/clone" || exit 1
check "the clone starts clean" test -z "$(git status --porcelain)"
check "the quickstart ships a reference result" test -s cases/quickstart/reference/e_logp.csv
check "... and no checkpoints or HDF5 in git" test -z "$(git ls-files | grep -E 'checkpoint/|\.h5$|\.ckpt$')"
# Ctrl-C two seconds after a checkpoint is there (longer under the sanitizers).
interrupt() {  # interrupt ARGS...: claydem run ARGS in the background, then SIGINT
  "$exe" run "$@" 2>/dev/null &
  local pid=$!
  for _ in $(seq 1200); do
    [ -e cases/quickstart/results/checkpoint/progress.bin ] && break
    sleep 0.1
  done
  sleep 2
  kill -INT "$pid"
  wait "$pid"
}
interrupt cases/quickstart --threads 1 -q
check "the quickstart ran (and was interrupted)" test -s cases/quickstart/results/checkpoint/progress.bin
check "an interrupted run leaves the checkout clean" test -z "$(git status --porcelain)"
interrupt cases/quickstart --threads 1 -q --restart
check "a continued run leaves the checkout clean" test -z "$(git status --porcelain)"
git status --porcelain
summary
