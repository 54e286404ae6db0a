#!/usr/bin/env bash
# A sweep over MPI ranks (docs/user-guide.md, "On a cluster"): `mpirun -n 2 claydem run` gives
# every variant the bits of a one-process run, and the same combined sweep.csv; a job killed
# with SIGKILL (one rank, then all of them), or stopped by SIGTERM to mpirun (every rank
# checkpoints), and restarted ends in the same bits as one never killed. Usage: test_cli_mpi.sh CLAYDEM [STEPS_PER_STAGE] (8000; the sanitizer pass, 4 times
# slower, gives 2000: stages that last as long, so that checkpoints fall inside them).
set -u
exe=$1
steps=${2:-8000}
source "$(dirname "$0")/check.sh"
tmp=$(mktemp -d)
trap 'pkill -KILL -f "^$exe run $tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
mpi=(mpirun --allow-run-as-root --oversubscribe -n 2)

# Four variants (two salts by two permittivities) of the tests' parallel stack, two stages,
# each on a fixed budget of steps (a tolerance no stage meets), checkpointed every second.
source "$(dirname "$0")/stack_case.sh"
stack_case "$tmp/case"
sed -i 's/^concentration_mol_per_l = 1e-3/concentration_mol_per_l = [1e-3, 1e-2]\neps_r = [78.54, 40]/;
        s/^stages_kpa = .*/stages_kpa = [10, 100]/; s/^servo_tolerance = .*/servo_tolerance = 1e-12/;
        s/^max_kinetic_energy_ratio = .*/max_kinetic_energy_ratio = 1e-300/;
        s/^max_steps_per_stage = .*/max_steps_per_stage = '"$steps"'\ncheckpoint_every_s = 1/' \
  "$tmp/case/case.toml"

# same_results A B: every variant's final checkpoint, e_logp.csv and stages.csv (but for the
# wall times) are the same, and so is the sweep's sweep.csv.
same_results() {
  python3 - "$1" "$2" "$steps" <<'PY'
import csv, filecmp, os, sys
a, b, steps = sys.argv[1:]
variants = sorted(d for d in os.listdir(a) if os.path.isdir(os.path.join(a, d)))
assert len(variants) == 4, variants
for v in variants:
    for f in ("checkpoint/world.ckpt", "e_logp.csv"):
        assert filecmp.cmp(os.path.join(a, v, f), os.path.join(b, v, f), shallow=False), (v, f)
    rows = lambda d: [{k: x for k, x in r.items() if k != "wall_s"}
                      for r in csv.DictReader(open(os.path.join(d, v, "stages.csv")))]
    assert rows(a) == rows(b) and len(rows(a)) == 2, v
    assert all(r["steps"] == steps for r in rows(a)), v
assert filecmp.cmp(os.path.join(a, "sweep.csv"), os.path.join(b, "sweep.csv"), shallow=False)
PY
}

"$exe" run "$tmp/case" --out "$tmp/single" --threads 2 -q
check "one-process sweep exits 0" test $? -eq 0
"${mpi[@]}" "$exe" run "$tmp/case" --out "$tmp/mpi" -q
check "mpirun -n 2 exits 0" test $? -eq 0
check "each variant has the one-process bits" same_results "$tmp/single" "$tmp/mpi"
check "both ranks ran variants" bash -c "cat $tmp/mpi/*/run.log | grep -q 'rank 1 of 2' &&
                                        cat $tmp/mpi/*/run.log | grep -q 'rank 2 of 2'"
check "rank 0 wrote the report" grep -q "sweep of 4 variants" "$tmp/mpi/report.md"

# kill_midway OUT WHO: start the job, and once a variant has checkpointed inside a stage
# SIGKILL one rank (WHO = one) or mpirun and every rank (WHO = all).
kill_midway() {
  "${mpi[@]}" "$exe" run "$tmp/case" --out "$1" -q >/dev/null 2>&1 &
  local job=$!
  # Until a variant has checkpointed inside its second stage (its progress file newer than
  # the table its first stage wrote); for SIGTERM, until two unfinished variants, one a rank,
  # have checkpointed within the last second and a half, so that both ranks are inside one
  # (under load one rank may finish its share long before the other).
  for _ in $(seq 1200); do
    if [ "$2" = term ]; then
      local running=0
      for v in "$1"/*/; do
        [ -n "$(find "$v/checkpoint/progress.bin" -newermt '-1.5 seconds' 2>/dev/null)" ] &&
          ! grep -q '^2,' "$v/e_logp.csv" 2>/dev/null && running=$((running + 1))
      done
      [ "$running" -ge 2 ] && break
    else
      for v in "$1"/*/; do
        [ -e "$v/e_logp.csv" ] && [ "$v/checkpoint/progress.bin" -nt "$v/e_logp.csv" ] && break 2
      done
    fi
    sleep 0.05
  done
  if [ "$2" = one ]; then
    pkill -KILL -o -f "^$exe run $tmp/case" 
  elif [ "$2" = term ]; then
    kill -TERM "$job"  # what a batch scheduler sends at its time limit
  else
    kill -KILL "$job"
    pkill -KILL -f "^$exe run $tmp/case"
  fi
  { wait "$job"; } 2>/dev/null
  # mpirun may end before its ranks have: the restart waits for them (a rank still writing
  # holds its variant's lock, and the restart would say so and exit 2).
  for _ in $(seq 600); do pgrep -f "^$exe run $tmp/case" >/dev/null || break; sleep 0.1; done
}
for who in one all; do
  kill_midway "$tmp/killed_$who" "$who"
  check "killed ($who) left a variant unfinished" bash -c \
    "test \$(cat $tmp/killed_$who/*/e_logp.csv 2>/dev/null | grep -c '^2,') -lt 4"
  "${mpi[@]}" "$exe" run "$tmp/case" --out "$tmp/killed_$who" --restart -q
  check "restart after killing $who exits 0" test $? -eq 0
  # (All killed at once, the variant that had checkpointed inside a stage goes on from there;
  # with one rank killed, mpirun stops the other, which may first finish its stage.)
  if [ "$who" = all ]; then
    check "a variant went on from inside a stage" bash -c \
      "cat $tmp/killed_all/*/run.log | grep -q 'restarting in stage'"
  fi
  check "restart after killing $who ends in the same bits" same_results "$tmp/mpi" "$tmp/killed_$who"
done

# SIGTERM to mpirun: every rank running a variant checkpoints it, and the restart ends in the
# same bits, stages.csv too. (A SIGTERM that came in a stage's last check once left a stage
# resumed at its budget, with a stages.csv row of zero ratios: the monitor is now kept off the
# budget, test Stage.ResumedAtAnyCheckEndsWithTheRecordOfOneNeverInterrupted.) The timing is
# the scheduler's: a job that finished before the signal, or had fewer than two variants
# running, proves nothing, so a second job is tried before the case is judged.
term_job() {  # term_job OUT: 0 when every check of the SIGTERM case holds
  kill_midway "$1" term
  test "$(cat "$1"/*/e_logp.csv 2>/dev/null | grep -c '^2,')" -lt 4 || { echo "  all finished"; return 1; }
  "${mpi[@]}" "$exe" run "$tmp/case" --out "$1" --restart -q || { echo "  restart failed"; return 1; }
  test "$(cat "$1"/*/run.log | grep -c 'interrupted in stage')" -ge 2 ||
    { echo "  fewer than 2 variants checkpointed on SIGTERM"; return 1; }
  same_results "$tmp/mpi" "$1" || { echo "  other bits"; return 1; }
}
if ! term_job "$tmp/killed_term_1" >"$tmp/term_1.txt" 2>&1; then
  echo "SIGTERM case, first job: $(tr '\n' ' ' < "$tmp/term_1.txt" | tail -c 300); trying again"
  check "SIGTERM: every running rank checkpoints, and the restart ends in the same state" \
    term_job "$tmp/killed_term_2"
else
  check "SIGTERM: every running rank checkpoints, and the restart ends in the same state" true
fi

summary
