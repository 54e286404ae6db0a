#!/usr/bin/env python3
"""claydem's two pair models scored on the map (docs/validation.md, "Other pair energies").

    /usr/bin/python3 scripts/score_pair_models.py CLAYDEM MAP_DIR

MAP_DIR holds the chunks of `scripts/pair_map.py CLAYDEM MAP_DIR --full`
(map_<salt>_<conc>_L<L>_out.csv, the 2D solve and the local-gap model). For each chunk of pairs
at least 2 Debye lengths long, the pair-kernel model's forces come from `claydem pb pair --input
map_..._L<L>.csv --output map_..._L<L>_kernel.csv --kernel-model --models-only` (run where
missing or older than CLAYDEM, kept beside the chunk; the end terms are calibrated for each
fluid). Both models are scored as
scripts/pair_gap_measures.py scores (the same rules: a lateral force or torque only where the
2D solve resolves it), one row per fluid, length and model.
"""
import glob
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pair_gap_measures import score, values  # noqa: E402
from pair_map import with_kernel  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, out = sys.argv[1:]
    chunks = []
    for f in glob.glob(os.path.join(out, "map_*_L*_out.csv")):
        m = re.match(r"map_(\w+)_([0-9e.-]+)_L([0-9.]+)_out\.csv$", os.path.basename(f))
        if m and float(m.group(3)) >= 2:
            chunks.append((m.group(1), float(m.group(2)), float(m.group(3)), f))
    if not chunks:
        sys.exit(f"no map chunks of L >= 2 Debye lengths in {out}")
    print("| pairs | model | lateral sign wrong | torque sign wrong | median normal error | "
          "normal within 5 % | lateral within 20 % | torque within 20 % |")
    print("|---|---|---|---|---|---|---|---|")
    for salt, conc, length, f in sorted(chunks):
        pairs = with_kernel(exe, f[: -len("_out.csv")])
        label = f"{conc * 1e3:g} mM {salt}, L = {length:g}"
        local = lambda r: values(r, "dem_normal_force_N_per_m", "dem_lateral_force_N_per_m",
                                 "dem_torque_N")
        kern = lambda r: values(r, "kernel_normal_force_N_per_m", "kernel_lateral_force_N_per_m",
                                "kernel_torque_N")
        print(f"| {label} | local gap | {score(pairs, local)} |")
        print(f"| {label} | pair kernel with end terms | {score(pairs, kern)} |")


if __name__ == "__main__":
    main()
