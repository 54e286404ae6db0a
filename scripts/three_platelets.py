#!/usr/bin/env python3
"""The DEM's double-layer models against the 2D Poisson-Boltzmann solve with a third platelet
beside a pair (docs/validation.md, "Three platelets"): how each model treats the region that a
third platelet shields or fills.

A and B are a stacked pair of 20 nm platelets (1 nm thick) at a half-gap of 2 nm in 1 mM NaCl
(0.21 Debye lengths); C is placed above B, offset, tilted, at the pair's gap exit and in line
with A. Each configuration is one `claydem pb pair --third X,Y,ANGLE --kernel-model --format
csv` (the kernel's end terms calibrated first, on stacked pairs of 2 and 5 Debye lengths). A component
is scored only where the 2D solve resolves it: above 3 times its error estimate times the
largest force in the assembly (torques over half a length).

Usage: three_platelets.py CLAYDEM [OUT.csv]
"""
import csv
import io
import subprocess
import sys

LENGTH_NM, CENTRE_NM = 20.0, 5.0
CONFIGS = [  # (label, x_nm, y_nm, angle_deg) of C
    ("C stacked above B", 0.0, 10.0, 0.0),
    ("C above B, offset by L/2", 10.0, 10.0, 0.0),
    ("C above B, turned 20 deg", 0.0, 10.0, 20.0),
    ("C at the pair's gap exit, 2 nm from the ends", 22.0, 2.5, 0.0),
    ("C in line with A, 5 nm end to end", 25.0, 0.0, 0.0),
]
COMPONENTS = [("normal", "Fy"), ("lateral", "Fx"), ("torque", "T")]


def columns(platelet, model):
    """The CSV columns of one platelet's (normal, lateral, torque) for a model."""
    tag = "" if platelet == "b" else platelet + "_"
    names = ["normal_force_N_per_m", "lateral_force_N_per_m", "torque_N"]
    prefix = {"2d": "", "dem": "dem_", "kernel": "kernel_"}[model]
    return [prefix + tag + n for n in names]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    exe = sys.argv[1]
    rows = []
    for label, x, y, angle in CONFIGS:
        cmd = [exe, "pb", "pair", "--length-nm", str(LENGTH_NM), "--center-distance-nm",
               str(CENTRE_NM), "--third", f"{x},{y},{angle}", "--kernel-model", "--format", "csv"]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        r = next(csv.DictReader(io.StringIO(out)))
        err = float(r["error_estimate"])
        values = {(p, m): [float(r[c]) for c in columns(p, m)]
                  for p in "abc" for m in ("2d", "dem", "kernel")}
        half = 0.5 * LENGTH_NM * 1e-9
        scale = max(max(abs(v[0]), abs(v[1]), abs(v[2]) / half) for v in
                    (values[(p, "2d")] for p in "abc"))
        for p in "abc":
            for k, (name, _) in enumerate(COMPONENTS):
                ref = values[(p, "2d")][k]
                size = abs(ref) / (half if k == 2 else 1.0)
                if size <= 3.0 * err * scale:
                    continue
                rows.append({"configuration": label, "platelet": p.upper(), "component": name,
                             "pb2d": ref, "local_gap_ratio": values[(p, "dem")][k] / ref,
                             "kernel_ratio": values[(p, "kernel")][k] / ref,
                             "error_estimate": err})
    print("| configuration | platelet | component | 2D PB | local gap / 2D | kernel / 2D |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        unit = "N" if row["component"] == "torque" else "N/m"
        print(f"| {row['configuration']} | {row['platelet']} | {row['component']} | "
              f"{row['pb2d']:.3e} {unit} | {row['local_gap_ratio']:.3f} | "
              f"{row['kernel_ratio']:.3f} |")
    if len(sys.argv) > 2:
        with open(sys.argv[2], "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
