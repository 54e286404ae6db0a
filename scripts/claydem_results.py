"""Reading a case's results: the helpers scripts/validation_figures.py and check_trends.py share."""
import csv
import math


def read(path):
    """The rows of a CSV file as dicts."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def loading(rows):
    """The rows of the loading branch: up to the first stage whose target falls."""
    out, peak = [], 0.0
    for r in rows:
        target = float(r.get("target_kPa", r["sigma_v_kPa"]))
        if target < peak:
            break
        peak = target
        out.append(r)
    return out


def cc(rows, lo=100.0, hi=1000.0, key="void_ratio"):
    """Cc = -de/dlog10(sigma_v), the least-squares slope over the loading stages whose target
    lies in [lo, hi] kPa (stages chosen by target; the measured stress enters the fit)."""
    pts = [(math.log10(float(r["sigma_v_kPa"])), float(r[key])) for r in loading(rows)
           if lo * (1 - 1e-9) <= float(r.get("target_kPa", r["sigma_v_kPa"])) <= hi * (1 + 1e-9)]
    if len(pts) < 2:
        return float("nan")
    n = len(pts)
    sx = sum(p[0] for p in pts)
    sy = sum(p[1] for p in pts)
    sxx = sum(p[0] ** 2 for p in pts)
    sxy = sum(p[0] * p[1] for p in pts)
    return -(n * sxy - sx * sy) / (n * sxx - sx * sx)
