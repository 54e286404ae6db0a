#!/usr/bin/env bash
# Nothing lost, nothing silently wrong (docs/user-guide.md, "Result folders and checkpoints"):
# a run replaces only what its own manifest says it wrote; a kill -9 at any step of a checkpoint
# leaves a pair that --restart continues to the same bits; a damaged checkpoint is exit 2 (or,
# where the damage is in bytes no one reads, the same bits), never a crash or another result;
# one process at a time in a result folder; a restart on other threads goes on to the same bits;
# SIGTERM checkpoints like Ctrl-C. Usage: test_cli_reliability.sh CLAYDEM SOURCE_DIR
# [STRIDE]: with STRIDE k (the sanitizer build's pass), every k-th fault point and flip only.
set -u
exe=$1
src=$2
stride=${3:-1}
source "$(dirname "$0")/check.sh"
contains() { printf '%s' "$1" | grep -qF -- "$2"; }
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT

# A parallel stack of 27 platelets, three stages (0.3 s; 2 s under the sanitizers), with a
# checkpoint at each stage's end. A closed-form law: no PB table to build.
small() {  # small DIR [extra numerics lines]
  mkdir -p "$1"
  cat > "$1/case.toml" <<TOML
[clay]
length_distribution = "fixed"
length_nm = 100
[fluid]
electrolyte = "NaCl"
concentration_mol_per_l = 1e-1
[double_layer]
law = "weak-overlap"
[contact]
normal_stiffness_pa = 1e5
friction = 0.0
[sample]
generation = "stack"
[loading]
stages_kpa = [10, 100, 1000]
[numerics]
inertial_number = 20
servo_band = 0.1
servo_tolerance = 0.002
min_steps_per_stage = 200
check_every = 100
checkpoint_every_s = 1
solver = "dynamics"
${2:-}
[output]
pictures = "none"
plots = false
TOML
}

# ---- 1. a run removes only what it can prove it wrote, for this case -----------------------
small "$tmp/caseA"
small "$tmp/caseB"
sed -i 's/stages_kpa = \[10, 100, 1000\]/stages_kpa = [10, 100]/' "$tmp/caseB/case.toml"
"$exe" run "$tmp/caseA" --out "$tmp/out/caseA" -q --threads 1
"$exe" run "$tmp/caseB" --out "$tmp/out/caseB" -q --threads 1
err=$("$exe" run "$tmp/caseA" --out "$tmp/out" -q --threads 1 2>&1)
check "a folder holding other runs is refused" test $? -eq 2
check "... saying it is no result folder" contains "$err" "is not a claydem result folder"
check "... and caseA's run is kept" test -s "$tmp/out/caseA/checkpoint/world.ckpt"
check "... and caseB's run is kept" test -s "$tmp/out/caseB/checkpoint/world.ckpt"
err=$("$exe" run "$tmp/caseA" --out "$tmp/out/caseB" -q --threads 1 2>&1)
check "another case's result folder is refused" test $? -eq 2
check "... naming the case that owns it" contains "$err" "holds the results of another case ($tmp/caseB/case.toml"
check "... and left as it was" test -s "$tmp/out/caseB/checkpoint/world.ckpt"
err=$("$exe" run "$tmp/caseA" --out "$tmp/caseA" -q --threads 1 2>&1)
check "the case folder itself is refused as --out" test $? -eq 2
check "... and its case.toml is kept" test -s "$tmp/caseA/case.toml"
"$exe" run "$tmp/caseA" --out "$tmp/out/caseA" -q --threads 1
check "a run of the same case replaces its own results" test $? -eq 0
# A sweep replaces the variant folders its earlier run made, and nothing else: not a folder
# that only looks like claydem's (a checkpoint inside), not another run's unfinished one.
small "$tmp/sweep"
sed -i 's/concentration_mol_per_l = 1e-1/concentration_mol_per_l = [1e-1, 2e-1]/' "$tmp/sweep/case.toml"
"$exe" run "$tmp/sweep" -q --threads 2
mkdir -p "$tmp/sweep/results/mine/checkpoint"
echo keep > "$tmp/sweep/results/mine/checkpoint/progress.bin"
sed -i 's/concentration_mol_per_l = \[1e-1, 2e-1\]/concentration_mol_per_l = [1e-1, 3e-1]/' "$tmp/sweep/case.toml"
"$exe" run "$tmp/sweep" -q --threads 2
check "a sweep reruns in its default folder" test $? -eq 0
check "... removing its own old variant" test ! -e "$tmp/sweep/results/concentration_mol_per_l=0.2"
check "... writing the new one" test -s "$tmp/sweep/results/concentration_mol_per_l=0.3/e_logp.csv"
check "... and keeping a folder it did not write" test -s "$tmp/sweep/results/mine/checkpoint/progress.bin"

# ---- hostile inputs: exit 2 with the file or key named, no crash, no hang --------------------
hostile() {  # hostile NAME DIR TEXT: validate DIR exits 2 within 20 s, saying TEXT
  local err
  err=$(timeout 20 "$exe" validate "$2" 2>&1)
  local rc=$?
  check "$1 exits 2" test "$rc" -eq 2
  check "$1 says why" contains "$err" "$3"
}
mkdir -p "$tmp/deep"
{ printf '[a'; for _ in $(seq 40000); do printf '.a'; done; printf ']\n'; } > "$tmp/deep/case.toml"
hostile "40000 key parts" "$tmp/deep" "nested or dotted more than 64 levels deep"
small "$tmp/stages"
sed -i 's/^stages_kpa = .*/first_kpa = 1e-300\nlast_kpa = 1e6\nfactor = 1.0000001/' "$tmp/stages/case.toml"
hostile "a million stages" "$tmp/stages" "more than 200 stages"
for f in /dev/zero fifo; do
  small "$tmp/sample_$f"
  [ "$f" = fifo ] && mkfifo "$tmp/sample_fifo/fifo"
  sed -i -e '/^length_distribution/d; /^length_nm/d' \
    -e "s|^generation = \"stack\"|generation = \"csv\"\nfile = \"$f\"\nwidth_nm = 300\nheight_nm = 300|" "$tmp/sample_$f/case.toml"
  hostile "sample.file $f" "$tmp/sample_$f" "not a regular file"
done
for expr in "u = sqrt(-1)" "u = 1/(kd-kd)"; do
  small "$tmp/fit"
  sed -i "s|^law = \"weak-overlap\"|law = \"fit\"\nfit = \"$expr\"|" "$tmp/fit/case.toml"
  hostile "fit '$expr'" "$tmp/fit" "case.toml:9:7: double_layer.fit: '$expr' does not give a positive, finite pressure"
done
small "$tmp/tiny_charge"
sed -i 's/^\[fluid\]/surface_charge_c_per_m2 = -1e-300\n[fluid]/' "$tmp/tiny_charge/case.toml"
hostile "a charge of -1e-300 C/m^2" "$tmp/tiny_charge" "below the supported range: 1e-6 <= |sigma|"
small "$tmp/heavy" "mass_scale = 1e10"
err=$(timeout 60 "$exe" run "$tmp/heavy" -q --threads 1 2>&1)
check "mass_scale 1e10 diverges (exit 3)" test $? -eq 3
check "... and -q still says so" contains "$err" "the run diverged and was stopped"
check "... naming mass_scale" grep -q "lower numerics.mass_scale" "$tmp/heavy/results/run.log"
# A write that fails (a full disk; here a file-size limit, which fails it with EFBIG): the
# error names the file and the reason, and no partial temporary is left.
small "$tmp/full"
err=$( (trap '' XFSZ; ulimit -f 8; "$exe" run "$tmp/full" -q --threads 1) 2>&1)
check "a failed checkpoint write is an error" test $? -ne 0
check "... naming the file and why" contains "$err" "checkpoint/world.ckpt: cannot write (File too large)"
check "... leaving no temporary" test -z "$(ls "$tmp/full/results/checkpoint")"
mkdir -p "$tmp/loop"
ln -s "$tmp/loop/case.toml" "$tmp/loop/case.toml"
hostile "a symlink loop" "$tmp/loop" "$tmp/loop/case.toml"

# ---- 2. crash consistency: kill -9 at every step of every checkpoint, then --restart ---------
small "$tmp/crash"
"$exe" run "$tmp/crash" --out "$tmp/ref" -q --threads 1
n=1 tried=0 killed=0 same=0 other=0
while [ "$n" -le 400 ]; do
  rm -rf "$tmp/c"
  CLAYDEM_FAULT_KILL_AT=$n "$exe" run "$tmp/crash" --out "$tmp/c" -q --threads 1 2>/dev/null
  rc=$?
  [ "$rc" -eq 0 ] && break  # past the last fault point: every one has been tried
  tried=$((tried + 1))
  [ "$rc" -eq 137 ] && killed=$((killed + 1))
  if [ -e "$tmp/c/checkpoint/progress.bin" ]; then
    "$exe" run "$tmp/crash" --out "$tmp/c" -q --threads 1 --restart 2>/dev/null
  else  # killed before the first pair was complete: nothing to go on from, so a new run
    "$exe" run "$tmp/crash" --out "$tmp/c" -q --threads 1 --fresh 2>/dev/null
  fi
  if [ $? -eq 0 ] && cmp -s "$tmp/ref/checkpoint/world.ckpt" "$tmp/c/checkpoint/world.ckpt" &&
     cmp -s "$tmp/ref/e_logp.csv" "$tmp/c/e_logp.csv"; then
    same=$((same + 1))
  else
    other=$((other + 1))
    echo "kill at fault point $n: the continued run differs"
  fi
  n=$((n + stride))
done
echo "crash consistency: $tried fault points tried (every ${stride}), $killed kills, $same continued to the same bits, $other differ"
check "every fault point tried was reached and killed" test "$killed" -ge $((20 / stride)) -a "$killed" -eq "$tried"
check "every killed run continues to the same bits" test "$other" -eq 0 -a "$same" -eq "$tried"
check "a restart leaves no temporaries" test -z "$(ls "$tmp/c/checkpoint" | grep -v '^world.ckpt$\|^progress.bin$')"

# ---- 3. a damaged checkpoint: exit 2 naming the file, or the same bits ----------------------
# A checkpoint inside the run: killed at the first step of its third checkpoint (after the
# first stage), so a restart must read both files.
rm -rf "$tmp/mid"
first3=0
for k in $(seq 1 60); do
  rm -rf "$tmp/probe"
  CLAYDEM_FAULT_KILL_AT=$k "$exe" run "$tmp/crash" --out "$tmp/probe" -q --threads 1 2>/dev/null
  if [ -s "$tmp/probe/e_logp.csv" ] && [ "$(tail -n +2 "$tmp/probe/e_logp.csv" | wc -l)" -ge 1 ] &&
     [ -e "$tmp/probe/checkpoint/progress.bin" ]; then
    first3=$k
    mv "$tmp/probe" "$tmp/mid"
    break
  fi
done
check "a checkpoint after the first stage" test "$first3" -gt 0
crashes=0 clean=0 silent=0 flips=0
for file in world.ckpt progress.bin; do
  size=$(stat -c %s "$tmp/mid/checkpoint/$file")
  for i in $(seq 0 "$stride" 19); do
    off=$(( (size - 1) * i / 19 ))
    rm -rf "$tmp/bad"
    cp -r "$tmp/mid" "$tmp/bad"
    byte=$(od -An -tu1 -j "$off" -N1 "$tmp/bad/checkpoint/$file" | tr -d ' ')
    printf "\\$(printf %03o $(( byte ^ (1 << (i % 8)) )))" |
      dd of="$tmp/bad/checkpoint/$file" bs=1 seek="$off" count=1 conv=notrunc 2>/dev/null
    flips=$((flips + 1))
    err=$("$exe" run "$tmp/crash" --out "$tmp/bad" -q --threads 1 --restart 2>&1)
    rc=$?
    if [ "$rc" -eq 2 ] && contains "$err" "$file" && contains "$err" "--fresh"; then
      clean=$((clean + 1))
    elif [ "$rc" -eq 0 ] && cmp -s "$tmp/ref/checkpoint/world.ckpt" "$tmp/bad/checkpoint/world.ckpt"; then
      :  # a byte no one reads
    elif [ "$rc" -gt 128 ]; then
      crashes=$((crashes + 1)); echo "flip in $file at $off: signal (rc $rc)"
    else
      silent=$((silent + 1)); echo "flip in $file at $off: rc $rc, $err"
    fi
  done
done
echo "corruption: $flips single-bit flips, $clean clear errors, $crashes crashes, $silent other results"
check "no damaged checkpoint crashes" test "$crashes" -eq 0
check "no damaged checkpoint restarts into other results" test "$silent" -eq 0
check "damaged checkpoints are refused" test "$clean" -eq "$flips"

# ---- 5. a restart on other threads ----------------------------------------------------------
# The thread count changes no bit of a run (docs/numerics.md, "Threads"): a run killed on one
# thread goes on on the case's three to the bits of one never interrupted, on two.
small "$tmp/thr" "threads = 3"
rm -rf "$tmp/t" "$tmp/t2"
"$exe" run "$tmp/thr" --out "$tmp/t2" -q --threads 2
CLAYDEM_FAULT_KILL_AT=$first3 "$exe" run "$tmp/thr" --out "$tmp/t" -q --threads 1 2>/dev/null
check "the run on one thread was killed" test $? -eq 137
err=$("$exe" run "$tmp/thr" --out "$tmp/t" -q --restart 2>&1)
check "a restart on other threads goes on" test $? -eq 0
check "... without a warning" test -z "$err"
check "... to the bits of an uninterrupted run on two threads" cmp -s "$tmp/t2/e_logp.csv" "$tmp/t/e_logp.csv"

# ---- 4 and 6. one process per folder; SIGTERM checkpoints -----------------------------------
"$exe" run "$src/cases/quickstart" --out "$tmp/long" -q --threads 1 2>"$tmp/long.err" &
pid=$!
for _ in $(seq 600); do [ -e "$tmp/long/checkpoint/progress.bin" ] && break; sleep 0.1; done
err=$("$exe" run "$src/cases/quickstart" --out "$tmp/long" -q --restart --threads 1 2>&1)
check "a second process in the folder is refused" test $? -eq 2
check "... naming the first" contains "$err" "another claydem (pid $pid) is running in $tmp/long"
err=$("$exe" run "$src/cases/quickstart" --out "$tmp/long" -q --fresh --threads 1 2>&1)
check "... also with --fresh" test $? -eq 2
check "... which deletes nothing" test -s "$tmp/long/checkpoint/world.ckpt"
sleep 1
kill -TERM "$pid"
wait "$pid"
check "SIGTERM stops the run with 143" test $? -eq 143
check "... after a checkpoint" grep -q "checkpoint written" "$tmp/long/run.log"
check "... and says how to go on" grep -qF "stopped by SIGTERM; continue with: claydem run $src/cases/quickstart --restart --out $tmp/long" "$tmp/long.err"
check "... as its run.log does, with the folder" grep -qF "continue with claydem run $src/cases/quickstart --restart --out $tmp/long" "$tmp/long/run.log"

summary
