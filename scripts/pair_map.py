#!/usr/bin/env python3
"""A sample of the map of the DEM's pair force against the 2D PB solve (docs/validation.md).

Writes the pairs to OUT/pairs.csv, runs `claydem pb pair --input` on them and prints a Markdown
table of DEM / 2D PB per component, with the sign agreement. Usage:
    scripts/pair_map.py CLAYDEM OUT_DIR
"""
import csv
import math
import os
import subprocess
import sys

FLUIDS = [("NaCl", "1e-3", 9.622), ("NaCl", "1e-1", 0.9622), ("CaCl2", "1e-3", 5.555)]


def pairs():
    t = 1.0
    for salt, conc, debye in FLUIDS:
        for length_debye in ([1, 2, 4.7] if conc == "1e-3" else [2, 10, 20]):
            length = length_debye * debye
            for h_debye in (0.1, 0.3, 1.0):
                h = h_debye * debye
                for kind, offset, angle in (("stacked", 0, 0), ("offset", length / 2, 0),
                                            ("tilted 10", 0, 10), ("tilted 30", 0, 30)):
                    # B's lower end keeps the half-gap h from A's face
                    lift = 0.5 * length * math.sin(math.radians(angle)) + 0.5 * t * (math.cos(math.radians(angle)) - 1)
                    yield dict(electrolyte=salt, conc_molL=conc, epsr=78.54, T_K=298.15, bc="charge",
                               bc_value=-0.120607, length_nm=round(length, 4), thickness_nm=t,
                               offset_nm=round(offset, 4), center_distance_nm=round(t + 2 * h + lift, 4),
                               angle_deg=angle, kind=kind, h_debye=h_debye, L_debye=length_debye)


def main():
    exe, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    rows = list(pairs())
    cols = ["electrolyte", "conc_molL", "epsr", "T_K", "bc", "bc_value", "length_nm", "thickness_nm",
            "offset_nm", "center_distance_nm", "angle_deg"]
    src = os.path.join(out, "pairs.csv")
    with open(src, "w", newline="") as f:
        w = csv.DictWriter(f, cols + ["kind", "h_debye", "L_debye"])
        w.writeheader()
        w.writerows(rows)
    res = os.path.join(out, "pairs_out.csv")
    subprocess.run([exe, "pb", "pair", "--input", src, "--output", res], check=True)
    print("| fluid | L / Debye | h / Debye | pair | Fy DEM/PB | Fx DEM/PB | torque DEM/PB | error est. |")
    print("|---|---|---|---|---|---|---|---|")
    for r in csv.DictReader(open(res)):
        def ratio(dem, pb, scale):
            d, p = float(r[dem]), float(r[pb])
            if abs(p) < 1e-6 * scale:
                return "-"
            return f"{d / p:.2f}"
        fy = abs(float(r["normal_force_N_per_m"]))
        print(f"| {r['electrolyte']} {r['conc_molL']} M | {r['L_debye']} | {r['h_debye']} | {r['kind']} | "
              f"{ratio('dem_normal_force_N_per_m', 'normal_force_N_per_m', fy)} | "
              f"{ratio('dem_lateral_force_N_per_m', 'lateral_force_N_per_m', fy)} | "
              f"{ratio('dem_torque_N', 'torque_N', fy * float(r['length_nm']) * 1e-9)} | "
              f"{100 * float(r['error_estimate']):.2f} % |")


if __name__ == "__main__":
    main()
