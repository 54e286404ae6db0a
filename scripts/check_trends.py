#!/usr/bin/env python3
"""The trends of the random assemblies (issue 4, check 3), checked on the case results.

    python3 scripts/check_trends.py [ROOT]

ROOT (default: this repository) holds cases/concentration, cases/valence and cases/dielectric,
each with results/<variant>/e_logp.csv and theory.csv of finished runs. On the loading stages,
it checks:
  concentration  the higher the concentration, the lower e at every stage, and the lower Cc
                 over 100-200 kPa (the compressibility at low stress);
  valence        at the same normality, the cation of higher valence gives the lower e at
                 every stage;
  dielectric     the lower eps_r, the lower e at every stage;
  each of them   the curves converge at high stress: the spread of e over the variants at the
                 last stage is at most half of that at the first.
It prints each check with its numbers, then Cc over 100-1000 kPa of each variant next to the
parallel-plate theory. Void ratios are as reported: a stage that spent its step budget counts
with the e it ended at (the table says how many stages converged).
Exit status 0 when every check holds, 1 when one fails, 2 when none fails but a case could not
be checked (results missing or unfinished, or variants of a kind this check does not compare).
"""
import math
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claydem_results import cc, loading, read  # noqa: E402

CATION_VALENCE = {"H": 1, "Li": 1, "Na": 1, "K": 1, "Rb": 1, "Cs": 1, "NH4": 1,
                  "Mg": 2, "Ca": 2, "Sr": 2, "Ba": 2, "La": 3, "Al": 3}


class Unusable(Exception):
    pass


def variant_value(case, name):
    """The swept quantity of a variant folder, as a number the trend orders by; for valence,
    (cation valence, normality in eq/L)."""
    key, _, value = name.partition("=")
    if case == "concentration" and key == "concentration_mol_per_l":
        return float(value)
    if case == "dielectric" and key == "eps_r":
        return float(value)
    if case == "valence" and key == "electrolyte":
        m = re.fullmatch(r"(NH4|[A-Z][a-z]?)(\d*)Cl(\d*)_([0-9.eE+-]+)", value)
        if not m or m.group(1) not in CATION_VALENCE:
            raise Unusable(f"valence: variant {name}: not a single chloride salt of a known cation")
        n_cation = int(m.group(2) or 1)
        z = CATION_VALENCE[m.group(1)]
        return (z, float(m.group(4)) * n_cation * z)
    raise Unusable(f"{case}: variant {name}: not a sweep of the quantity this check orders by")


def load(root, case):
    base = root / "cases" / case / "results"
    if not base.is_dir():
        raise Unusable(f"{base}: not found (run the case first: claydem run cases/{case})")
    out = []
    for d in sorted(p for p in base.iterdir() if p.is_dir() and "=" in p.name):
        e_path, t_path = d / "e_logp.csv", d / "theory.csv"
        for p in (e_path, t_path):
            if not p.is_file():
                raise Unusable(f"{p}: not found (the variant has not run)")
        rows, theory = read(e_path), read(t_path)
        if len(rows) < len(theory):  # theory.csv has a row for every stage of the case
            raise Unusable(f"{e_path}: {len(rows)} of {len(theory)} stages; the run is not "
                           f"finished (claydem run cases/{case} --restart)")
        out.append((variant_value(case, d.name), d.name, loading(rows), theory))
    if len(out) < 2:
        raise Unusable(f"{base}: {len(out)} variant(s) with results; the trend needs two or more")
    return sorted(out)


def shared_stages(variants):
    """Targets (kPa) of the loading stages every variant has, in order."""
    sets = [[float(r.get("target_kPa", r["sigma_v_kPa"])) for r in rows] for _, _, rows, _ in variants]
    return [k for k in sets[0] if all(k in s for s in sets[1:])]


def e_at(rows, target):
    return next(float(r["void_ratio"]) for r in rows
                if float(r.get("target_kPa", r["sigma_v_kPa"])) == target)


def check_case(case, variants, report):
    ok = True
    stages = shared_stages(variants)
    if len(stages) < 2:
        raise Unusable(f"{case}: the variants share {len(stages)} loading stage(s); need two or more")

    def verdict(passed, text):
        nonlocal ok
        ok &= passed
        report.append(f"{'PASS' if passed else 'FAIL'}  {case}: {text}")

    if case == "valence":
        normality = {round(v[0][1], 12) for v in variants}
        if len(normality) != 1:
            raise Unusable(f"valence: the variants are not at one normality ({sorted(normality)} eq/L)")
        if len({v[0][0] for v in variants}) != len(variants):
            raise Unusable("valence: two variants have cations of the same valence")
        order = "e falls with the cation's valence at every stage"
    elif case == "concentration":
        order = "e falls as the concentration rises, at every stage"
    else:
        order = "e falls with eps_r, at every stage"
    # Ordered so that e should fall along the list: rising concentration or valence, falling eps_r.
    seq = variants if case != "dielectric" else variants[::-1]
    bad = []
    for k in stages:
        es = [e_at(v[2], k) for v in seq]
        if any(b >= a for a, b in zip(es, es[1:])):
            bad.append(f"{k:g} kPa: " + ", ".join(f"{e:.3f}" for e in es))
    verdict(not bad, order + (f" ({len(stages)} stages)" if not bad else "; not at " + "; ".join(bad)))
    if case == "concentration":
        low = [cc(v[2], 100, 200) for v in seq]
        fine = all(math.isfinite(c) for c in low) and all(b < a for a, b in zip(low, low[1:]))
        verdict(fine, "Cc over 100-200 kPa falls as the concentration rises: "
                + ", ".join(f"{c:.2f}" for c in low))
    first = [e_at(v[2], stages[0]) for v in variants]
    last = [e_at(v[2], stages[-1]) for v in variants]
    s0, s1 = max(first) - min(first), max(last) - min(last)
    verdict(s1 <= 0.5 * s0, f"the curves converge: spread of e {s0:.3f} at {stages[0]:g} kPa, "
            f"{s1:.3f} at {stages[-1]:g} kPa (at most half required)")
    report.append(f"      ordered as {', '.join(v[1] for v in seq)}")
    table = []
    for _, name, rows, theory in variants:
        conv = sum(r["converged"] == "true" for r in rows)
        table.append(f"| {case} | {name} | {conv} of {len(rows)} | {cc(rows):.3f} | {cc(theory):.3f} |")
    return ok, table


def main():
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent
    if len(sys.argv) > 2:
        print("usage: check_trends.py [ROOT]", file=sys.stderr)
        return 2
    report, missing, ok = [], 0, True
    tables = ["| case | variant | stages converged | Cc 100-1000 kPa DEM | theory |",
              "|---|---|---|---|---|"]
    for case in ("concentration", "valence", "dielectric"):
        try:
            passed, table = check_case(case, load(root, case), report)
        except Unusable as e:
            report.append(f"NOT CHECKED  {e}")
            missing += 1
            continue
        ok &= passed
        tables += table
    print("\n".join(report))
    print()
    print("\n".join(tables))
    print()
    if not ok:
        print("a trend does NOT hold")
        return 1
    if missing:
        print(f"{missing} case(s) not checked")
        return 2
    print("all trends hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())
