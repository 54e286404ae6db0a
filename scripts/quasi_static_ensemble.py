#!/usr/bin/env python3
"""The quasi-static check on an ensemble of seeds (cases/quasi-static-ensemble).

Reads results/sweep.csv of a case that sweeps sample.seed and one rate key (inertial_number or
mass_scale) over two values, pairs the two runs of each seed, and prints per stage the mean
void ratio at each rate and the mean paired relative difference with its standard error and
95 % confidence interval (Student t), and how many seeds would bring that interval within
+-1 % if the mean and SD stayed as measured. Writes the same table to results/ensemble.md.

    python3 scripts/quasi_static_ensemble.py cases/quasi-static-ensemble
"""
import csv
import math
import statistics
import sys
from collections import defaultdict
from pathlib import Path

# Two-sided 97.5 % quantiles of Student's t for n - 1 degrees of freedom (n = 2 .. 31).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def seeds_needed(mean, sd):
    """The fewest seeds n whose 95 % interval, mean +- t(n-1) sd / sqrt(n), lies within +-1 %;
    None when |mean| >= 1 % (no number of seeds does it)."""
    margin = 0.01 - abs(mean)
    if margin <= 0:
        return None
    for n in range(2, len(T975) + 2):
        if T975[n - 2] * sd / math.sqrt(n) <= margin:
            return n
    return max(len(T975) + 2, math.ceil((1.96 * sd / margin) ** 2))  # normal quantile beyond


def fail(message):
    print(f"quasi_static_ensemble: {message}", file=sys.stderr)
    sys.exit(2)


def main():
    if len(sys.argv) != 2:
        fail("usage: quasi_static_ensemble.py CASE_FOLDER")
    results = Path(sys.argv[1]) / "results"
    sweep = results / "sweep.csv"
    if not sweep.is_file():
        fail(f"{sweep}: not found (run the case first)")
    with sweep.open() as f:
        rows = list(csv.DictReader(f))
    if not rows or "sample.seed" not in rows[0]:
        fail(f"{sweep}: no column sample.seed; the case must sweep the seed")
    rate_keys = [k for k in ("numerics.inertial_number", "numerics.mass_scale") if k in rows[0]]
    if len(rate_keys) != 1:
        fail(f"{sweep}: sweep exactly one of numerics.inertial_number and numerics.mass_scale")
    rate_key = rate_keys[0]
    rates = sorted({float(r[rate_key]) for r in rows}, reverse=True)
    if len(rates) != 2:
        fail(f"{sweep}: {rate_key} must take two values, found {rates}")
    e = defaultdict(dict)  # (stage, seed) -> rate -> (void ratio, converged)
    for r in rows:
        e[(int(r["stage"]), int(r["sample.seed"]))][float(r[rate_key])] = (
            float(r["void_ratio"]), r["converged"] == "true")
    stages = sorted({s for s, _ in e})
    lines = [f"Rate key `{rate_key}`: {rates[0]:g} (base) against {rates[1]:g}. Per stage: mean "
             "void ratio over the seeds at each value, and the paired relative difference "
             "e(second) / e(base) - 1 over the seeds: mean, standard deviation, standard error "
             "and 95 % confidence interval; and the seeds that would bring that interval "
             "within +-1 % if the mean and SD stayed as they are (none where the mean itself "
             "is 1 % or more).",
             "",
             "| stage | seeds | converged | mean e (base) | mean e (second) | mean difference "
             "| SD | SE | 95 % interval | seeds for +-1 % |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    worst_bound = 0.0
    for s in stages:
        pairs = [v for (st, _), v in sorted(e.items()) if st == s and len(v) == 2]
        if len(pairs) < 2:
            fail(f"stage {s}: fewer than two seeds with both runs")
        d = [p[rates[1]][0] / p[rates[0]][0] - 1.0 for p in pairs]
        n = len(d)
        mean, sd = statistics.fmean(d), statistics.stdev(d)
        se = sd / math.sqrt(n)
        t = T975[min(n - 2, len(T975) - 1)]
        lo, hi = mean - t * se, mean + t * se
        worst_bound = max(worst_bound, abs(lo), abs(hi))
        converged = sum(p[r][1] for p in pairs for r in rates)
        base = statistics.fmean(p[rates[0]][0] for p in pairs)
        second = statistics.fmean(p[rates[1]][0] for p in pairs)
        lines.append(f"| {s} | {n} | {converged} of {2 * n} | {base:.4g} | {second:.4g} | "
                     f"{100 * mean:+.2f} % | {100 * sd:.2f} % | {100 * se:.2f} % | "
                     f"[{100 * lo:+.2f} %, {100 * hi:+.2f} %] | "
                     f"{seeds_needed(mean, sd) or 'none'} |")
    verdict = "within" if worst_bound < 0.01 else "NOT within"
    lines += ["", f"Largest |bound| of the 95 % intervals: {100 * worst_bound:.2f} % ({verdict} "
              "the 1 % of the quasi-static check)."]
    text = "\n".join(lines) + "\n"
    (results / "ensemble.md").write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
