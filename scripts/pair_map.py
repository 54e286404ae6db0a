#!/usr/bin/env python3
"""The map of the DEM's pair force against the 2D PB solve (docs/validation.md).

    scripts/pair_map.py CLAYDEM OUT_DIR            # the 108-pair sample: a Markdown table
    scripts/pair_map.py CLAYDEM OUT_DIR --full     # the whole map: OUT_DIR/map.csv, figures
                                                   # docs/img/pair_map_*.png, summary table
    scripts/pair_map.py CLAYDEM OUT_DIR --full --no-run   # redraw from OUT_DIR/map_out.csv

Each pair goes through `claydem pb pair --input` (the 2D solve and the DEM's own model for the
same isolated pair). With --full the figures also draw the pair kernel with end terms, whose
columns each chunk gets once from `--kernel-model --models-only` (with_kernel). Montmorillonite
platelets: constant charge -0.1206 C/m^2, t = 1 nm.
"""
import csv
import math
import os
import subprocess
import sys

FLUIDS = [("NaCl", "1e-3", 9.622), ("NaCl", "1e-1", 0.9622), ("CaCl2", "1e-3", 5.555)]
T_NM = 1.0
COLS = ["electrolyte", "conc_molL", "epsr", "T_K", "bc", "bc_value", "length_nm", "thickness_nm",
        "offset_nm", "center_distance_nm", "angle_deg"]


def pair(salt, conc, length, h, kind, offset, angle, **tags):
    # B's lower end keeps the half-gap h from A's face
    a = math.radians(angle)
    lift = 0.5 * length * math.sin(a) + 0.5 * T_NM * (math.cos(a) - 1)
    return dict(electrolyte=salt, conc_molL=conc, epsr=78.54, T_K=298.15, bc="charge",
                bc_value=-0.120607, length_nm=round(length, 4), thickness_nm=T_NM,
                offset_nm=round(offset, 4), center_distance_nm=round(T_NM + 2 * h + lift, 4),
                angle_deg=angle, kind=kind, **tags)


def sample_pairs():
    for salt, conc, debye in FLUIDS:
        for length_debye in ([1, 2, 4.7] if conc == "1e-3" else [2, 10, 20]):
            length = length_debye * debye
            for h_debye in (0.1, 0.3, 1.0):
                for kind, offset, angle in (("stacked", 0, 0), ("offset", length / 2, 0),
                                            ("tilted 10", 0, 10), ("tilted 30", 0, 30)):
                    yield pair(salt, conc, length, h_debye * debye, kind, offset, angle,
                               h_debye=h_debye, L_debye=length_debye)


MAP_L = [0.5, 1, 2, 5, 10, 20, 50]
MAP_H = [0.05, 0.1, 0.3, 1.0, 3.0]
MAP_KINDS = [("stacked", 0.0, 0), ("offset L/4", 0.25, 0), ("offset L/2", 0.5, 0),
             ("tilted 10", 0.0, 10), ("tilted 30", 0.0, 30), ("tilted 60", 0.0, 60)]


def map_pairs():
    for salt, conc, debye in FLUIDS:
        for length_debye in MAP_L:
            length = length_debye * debye
            if length < 2 * T_NM:  # shorter than twice the thickness: not a platelet
                continue
            for h_debye in MAP_H:
                if h_debye * debye < 0.06:  # the 2D solve needs a gap of 0.1 nm at least
                    continue
                for kind, offset, angle in MAP_KINDS:
                    if length_debye == 50 and kind not in ("stacked", "tilted 10"):
                        continue  # the longest: the two that show the limit, to bound the cost
                    yield pair(salt, conc, length, h_debye * debye, kind, offset * length, angle,
                               h_debye=h_debye, L_debye=length_debye)


def stacked_long_pairs():
    """Stacked pairs of 5-30 Debye lengths at four half-gaps: where the normal force comes
    within 5 % (the length `claydem validate` warns below)."""
    for salt, conc, debye in FLUIDS:
        for length_debye in (5, 10, 20, 30):
            for h_debye in (0.1, 0.3, 1.0, 3.0):
                yield pair(salt, conc, length_debye * debye, h_debye * debye, "stacked", 0.0, 0,
                           h_debye=h_debye, L_debye=length_debye)


def solve(exe, out, rows, name):
    src = os.path.join(out, name + ".csv")
    with open(src, "w", newline="") as f:
        w = csv.DictWriter(f, COLS + ["kind", "h_debye", "L_debye"])
        w.writeheader()
        w.writerows(rows)
    res = os.path.join(out, name + "_out.csv")
    subprocess.run([exe, "pb", "pair", "--input", src, "--output", res], check=True)
    return res


def read(res):
    return list(csv.DictReader(open(res)))


KERNEL_COLS = ("kernel_normal_force_N_per_m", "kernel_lateral_force_N_per_m", "kernel_torque_N")


def with_kernel(exe, base):
    """The rows of chunk BASE (BASE_out.csv: the 2D solve and the local gap) with the pair
    kernel's columns beside them, from BASE_kernel.csv: `claydem pb pair --input BASE.csv
    --kernel-model --models-only` (the end terms calibrated for the chunk's fluid), run if it
    is missing or older than CLAYDEM, and kept beside the chunk."""
    kernel_file = base + "_kernel.csv"
    if not os.path.exists(kernel_file) or os.path.getmtime(kernel_file) < os.path.getmtime(exe):
        subprocess.run([exe, "pb", "pair", "--input", base + ".csv", "--output", kernel_file,
                        "--kernel-model", "--models-only"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pairs, kernel = read(base + "_out.csv"), read(kernel_file)
    if len(kernel) != len(pairs):
        sys.exit(f"{kernel_file}: {len(kernel)} rows, {base}_out.csv: {len(pairs)}")
    key = lambda r: tuple(float(r[c]) for c in ("length_nm", "offset_nm", "angle_deg",
                                                "center_distance_nm"))
    for r, k in zip(pairs, kernel):  # the same input rows, in order
        if key(r) != key(k):
            sys.exit(f"{kernel_file} and {base}_out.csv do not hold the same pairs")
        r.update({c: k[c] for c in KERNEL_COLS})
    return pairs


def ratio(r, dem, pb, scale):
    d, p = float(r[dem]), float(r[pb])
    return None if abs(p) < 1e-3 * scale else d / p  # below: zero by symmetry, but for the mesh


def ratios(r, model="dem"):
    """Model / 2D PB for the normal force, the lateral force and the torque; model "dem" (the
    local gap) or "kernel" (the pair kernel with end terms)."""
    fy = abs(float(r["normal_force_N_per_m"]))
    scale_t = fy * float(r["length_nm"]) * 1e-9
    return (ratio(r, f"{model}_normal_force_N_per_m", "normal_force_N_per_m", fy),
            ratio(r, f"{model}_lateral_force_N_per_m", "lateral_force_N_per_m", fy),
            ratio(r, f"{model}_torque_N", "torque_N", scale_t))


def fluid_name(r):
    return f"{r['electrolyte']} {r['conc_molL']} M"


def sample_table(res):
    print("| fluid | L / Debye | h / Debye | pair | Fy DEM/PB | Fx DEM/PB | torque DEM/PB | error est. |")
    print("|---|---|---|---|---|---|---|---|")
    for r in read(res):
        fy, fx, tq = ratios(r)
        cell = lambda v: "-" if v is None else f"{v:.2f}"
        print(f"| {fluid_name(r)} | {r['L_debye']} | {r['h_debye']} | {r['kind']} | {cell(fy)} | "
              f"{cell(fx)} | {cell(tq)} | {100 * float(r['error_estimate']):.2f} % |")


def map_summary(rows):
    """Per fluid and pair kind: the range of the normal-force ratio at each L, and the sign
    agreement of the lateral force and torque, for L >= 2 Debye lengths and for all."""
    print("| fluid | pair | Fy DEM/PB, L = 0.5-1 / 2-5 / 10-20 / 50 Debye | Fx, same sign as the 2D PB | torque, same sign |")
    print("|---|---|---|---|---|")
    for fluid in dict.fromkeys(fluid_name(r) for r in rows):
        for kind, _, _ in MAP_KINDS:
            sel = [r for r in rows if fluid_name(r) == fluid and r["kind"] == kind]
            if not sel:
                continue
            bands = []
            for lo, hi in ((0.5, 1), (2, 5), (10, 20), (50, 50)):
                v = [ratios(r)[0] for r in sel if lo <= float(r["L_debye"]) <= hi]
                v = [x for x in v if x is not None]
                bands.append(f"{min(v):.2f}-{max(v):.2f}" if v else "-")
            def agree(k):
                if kind == "stacked":
                    return "zero by symmetry (2D: below 1e-3 of Fy at h < 3 Debye)"
                parts = []
                for name, test in (("L < 2", lambda L: L < 2), ("L >= 2", lambda L: L >= 2)):
                    sub = [r for r in sel if test(float(r["L_debye"]))]
                    v = [x for x in (ratios(r)[k] for r in sub) if x is not None]
                    if sub:
                        parts.append(f"{name}: {sum(1 for x in v if x > 0)} of {len(v)}" if v
                                     else f"{name}: zero by symmetry")
                return "; ".join(parts) if parts else "-"
            print(f"| {fluid} | {kind} | {' / '.join(bands)} | {agree(1)} | {agree(2)} |")


def five_percent_length(rows):
    """Per fluid: the shortest L (in Debye lengths) from which on every stacked pair of the map
    has a DEM normal force within 5 % of the 2D PB's."""
    out = {}
    for fluid in dict.fromkeys(fluid_name(r) for r in rows):
        sel = [r for r in rows if fluid_name(r) == fluid and r["kind"] == "stacked"]
        lengths = sorted({float(r["L_debye"]) for r in sel})
        ok = None
        for L in reversed(lengths):
            v = [ratios(r)[0] for r in sel if float(r["L_debye"]) == L]
            if all(x is not None and abs(x - 1) <= 0.05 for x in v):
                ok = L
            else:
                break
        out[fluid] = ok
    return out


def figures(rows, img_dir):
    from pair_gap_measures import resolved
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(img_dir, exist_ok=True)
    names = []
    for fluid in dict.fromkeys(fluid_name(r) for r in rows):
        fig, axes = plt.subplots(3, len(MAP_KINDS), figsize=(3.0 * len(MAP_KINDS), 8.2),
                                 sharex=True, squeeze=False)
        for j, (kind, _, _) in enumerate(MAP_KINDS):
            for h in MAP_H:
                # one pair per length (the stacked pairs of 5-20 Debye lengths are in both
                # the map and its longer stacked set)
                by_length = {}
                for r in rows:
                    if fluid_name(r) == fluid and r["kind"] == kind and float(r["h_debye"]) == h:
                        by_length.setdefault(float(r["L_debye"]), r)
                sel = [by_length[x] for x in sorted(by_length)]
                if not sel:
                    continue
                L = [float(r["L_debye"]) for r in sel]
                color = f"C{MAP_H.index(h)}"
                for i in range(3):
                    for model, style, label in (("dem", "o--", f"h = {h}, local gap"),
                                                ("kernel", "s-", f"h = {h}, kernel")):
                        # the lateral force and torque where the 2D solve resolves them (the
                        # rule the scores use: scripts/pair_gap_measures.py)
                        y = [ratios(r, model)[i] if i == 0 or resolved(r)[i - 1] else None
                             for r in sel]
                        pts = [(a, b) for a, b in zip(L, y) if b is not None]
                        if pts:
                            axes[i][j].plot(*zip(*pts), style, ms=3, color=color, label=label,
                                            lw=0.8 if model == "dem" else 1.4,
                                            mfc="none" if model == "dem" else color)
            titles = ("normal force", "lateral force", "torque")
            for i in range(3):
                ax = axes[i][j]
                ax.set_xscale("log")
                ax.set_xticks(MAP_L)
                ax.set_xticklabels([f"{v:g}" for v in MAP_L], fontsize=8)
                ax.minorticks_off()
                ax.axhline(1.0, color="k", lw=0.8)
                ax.axhline(0.0, color="0.6", lw=0.6)
                if i == 0:
                    ax.axhspan(0.95, 1.05, color="g", alpha=0.15)
                    ax.set_title(kind, fontsize=10)
                else:
                    ax.axhspan(0.8, 1.2, color="g", alpha=0.15)
                    ax.set_ylim(-3, 3)
                if j == 0:
                    ax.set_ylabel(f"{titles[i]}: model / 2D PB")
                if i == 2:
                    ax.set_xlabel("L / Debye length")
        axes[0][0].legend(fontsize=6, ncol=1)
        fig.suptitle(f"The DEM's pair models against the 2D PB solve: {fluid} (half-gap h in "
                     "Debye lengths; dashed, open: the local gap; solid: the pair kernel with "
                     "end terms; green: the targets)", fontsize=10)
        fig.tight_layout()
        name = "pair_map_" + fluid.replace(" ", "_").replace("-", "m") + ".png"
        fig.savefig(os.path.join(img_dir, name), dpi=80, pil_kwargs={"optimize": True})
        plt.close(fig)
        names.append(name)
    return names


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    flags = {a for a in sys.argv[1:] if a.startswith("--")}
    if len(args) != 2 or not flags <= {"--full", "--no-run"}:
        sys.exit(__doc__)
    exe, out = args
    os.makedirs(out, exist_ok=True)
    if "--full" not in flags:
        sample_table(solve(exe, out, list(sample_pairs()), "pairs"))
        return
    # In chunks of one fluid and one length, each written as it is done: the longest pairs
    # take minutes each, and a stopped map keeps what it has (--no-run draws from it).
    chunks = {}
    for p in map_pairs():
        chunks.setdefault((p["electrolyte"], p["conc_molL"], p["L_debye"]), []).append(p)
    rows = []
    work = [(f"map_{salt}_{conc}_L{length}", chunk)
            for (salt, conc, length), chunk in sorted(chunks.items(), key=lambda kv: kv[0][2])]
    work.insert(0, ("map_stacked_long", list(stacked_long_pairs())))
    for name, chunk in work:
        res = os.path.join(out, name + "_out.csv")
        if "--no-run" not in flags and not os.path.exists(res):
            res = solve(exe, out, chunk, name)
        if os.path.exists(res):
            rows += with_kernel(exe, res[: -len("_out.csv")])
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    names = figures(rows, os.path.join(root, "docs", "img"))
    print(f"{len(rows)} pairs; largest error estimate "
          f"{100 * max(float(r['error_estimate']) for r in rows):.2f} %; "
          f"not converged: {sum(1 for r in rows if r['converged'] != 'true')}")
    map_summary(rows)
    print()
    for fluid, L in five_percent_length(rows).items():
        print(f"{fluid}: stacked normal force within 5 % for L >= {L} Debye lengths")
    print("figures: " + ", ".join("docs/img/" + n for n in names))


if __name__ == "__main__":
    main()
