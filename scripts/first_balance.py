#!/usr/bin/env python3
"""Where a damped-dynamics run first passes FIRE's balance test (docs/validation.md, "FIRE
against damped dynamics"):

    /usr/bin/python3 scripts/first_balance.py RUN_DIR [RUN_DIR ...]

RUN_DIR is the output folder of a run of cases/quasi-static-ensemble (or a copy) under
numerics.solver = "dynamics": one folder per seed, each with its run.log. For every stage of
every seed it finds the first progress line of run.log with the stress within the servo's
tolerance (1 %) and the unbalanced-force ratio below FIRE's limit (0.01), and prints, per
stage, the mean over the seeds of e there over the stage's final e, minus 1, with its 95 %
interval, and how far into the stage's steps that line was. FIRE's drift test is left out:
the progress lines carry e to four digits, too few for a drift of 1e-4.

The progress lines come every few seconds of wall time, not every so many steps, so the
numbers depend a little on the machine's speed: a line 1000-1500 steps later may be the first.
"""
import glob
import re
import statistics
import sys

PROGRESS = re.compile(r"stage (\d+)/\d+  target ([0-9.]+) kPa  sigma_v ([0-9.]+) kPa  e ([0-9.]+)"
                      r"  unbalanced ([0-9.e+-]+) .* step (\d+) of")
FINAL = re.compile(r"stage (\d+)/\d+ converged: sigma_v [0-9.]+ kPa, e ([0-9.]+) .*?, (\d+) steps")
SERVO_TOLERANCE, FORCE_LIMIT = 0.01, 0.01


def first_balance(log_path):
    """{stage: (e at the first balanced line / final e - 1, its step / the stage's steps)}"""
    first, out = {}, {}
    with open(log_path) as f:
        for line in f:
            m = PROGRESS.search(line)
            if m:
                stage, target, sigma = int(m[1]), float(m[2]), float(m[3])
                if (stage not in first and abs(sigma / target - 1) < SERVO_TOLERANCE
                        and float(m[5]) < FORCE_LIMIT):
                    first[stage] = (float(m[4]), int(m[6]))
            m = FINAL.search(line)
            if m and int(m[1]) in first:
                e, step = first[int(m[1])]
                out[int(m[1])] = (e / float(m[2]) - 1, step / int(m[3]))
    return out


def main(dirs):
    if not dirs:
        print("usage: first_balance.py RUN_DIR [RUN_DIR ...]", file=sys.stderr)
        return 2
    for d in dirs:
        logs = sorted(glob.glob(f"{d}/*/run.log"))
        if not logs:
            print(f"first_balance.py: {d} holds no */run.log", file=sys.stderr)
            return 2
        per_stage = {}
        for log in logs:
            for stage, value in first_balance(log).items():
                per_stage.setdefault(stage, []).append(value)
        print(d)
        for stage in sorted(per_stage):
            rel = [v[0] for v in per_stage[stage]]
            where = statistics.mean(v[1] for v in per_stage[stage])
            mean = statistics.mean(rel)
            half = 1.96 * statistics.stdev(rel) / len(rel) ** 0.5 if len(rel) > 1 else float("nan")
            print(f"  stage {stage}: {len(rel)} seeds, e there / final e - 1: {100 * mean:+.2f} % "
                  f"({100 * (mean - half):+.2f} to {100 * (mean + half):+.2f}), largest "
                  f"{100 * max(rel):+.2f} %; at {where:.2f} of the stage's steps")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
