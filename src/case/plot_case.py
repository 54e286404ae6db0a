# Plots of a claydem case result folder; run by `claydem run` (fed on standard input).
#   plot_case.py variant DIR TITLE EXPERIMENTAL_CSV PICTURE_STAGES   (one run)
#   plot_case.py sweep   DIR TITLE EXPERIMENTAL_CSV ""              (the combined sweep plot)
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection

mode, folder, title, experimental, stages = sys.argv[1:6]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def add_experimental(ax):
    if experimental and os.path.exists(experimental):
        rows = read(experimental)
        ax.plot([float(r["sigma_v_kPa"]) for r in rows], [float(r["void_ratio"]) for r in rows],
                "k^", ms=6, label="experiment")


def finish(ax, path):
    ax.set_xscale("log")
    ax.set_xlabel("vertical stress sigma_v (kPa)")
    ax.set_ylabel("void ratio e")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.figure.tight_layout()
    ax.figure.savefig(path, dpi=130)
    plt.close(ax.figure)


if mode == "variant":
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    theory = read(os.path.join(folder, "theory.csv"))
    ax.plot([float(r["sigma_v_kPa"]) for r in theory], [float(r["void_ratio"]) for r in theory],
            "b--", label="parallel plates, exact PB (Gouy-Chapman)")
    if theory and "void_ratio_case_law" in theory[0]:
        ax.plot([float(r["sigma_v_kPa"]) for r in theory],
                [float(r["void_ratio_case_law"]) for r in theory], "g:",
                label="parallel plates, the case's u-Kd law")
    rows = read(os.path.join(folder, "e_logp.csv"))
    s = [float(r["sigma_v_kPa"]) for r in rows]
    e = [float(r["void_ratio"]) for r in rows]
    ax.plot(s, e, "ro-", label="DEM")
    bad = [(a, b) for a, b, r in zip(s, e, rows) if r["converged"] != "true"]
    if bad:
        ax.plot([a for a, _ in bad], [b for _, b in bad], "x", color="k", ms=9,
                label="stage not converged")
    add_experimental(ax)
    ax.set_title(title, fontsize=10)
    finish(ax, os.path.join(folder, "e_logp.png"))
    if stages:
        import h5py

        with h5py.File(os.path.join(folder, "results.h5"), "r") as h5:
            for k in [int(x) for x in stages.split(",")]:
                g = h5["snapshots"][f"stage_{k:03d}"]
                ends = g["endpoints_m"][...].reshape(-1, 2, 2) * 1e9
                angle = g["angle_rad"][...]
                w = g.attrs["cell_width_m"] * 1e9
                h = g.attrs["cell_height_m"] * 1e9
                fig, ax = plt.subplots(figsize=(6.4, 6.4 * min(2.5, max(0.4, h / w))))
                segs, cols = [], []
                for (a, b), th in zip(ends, angle):
                    for dx in (-w, 0, w):  # periodic images across the cell edges
                        for dy in (-h, 0, h):
                            segs.append([(a[0] + dx, a[1] + dy), (b[0] + dx, b[1] + dy)])
                            cols.append((th % math.pi) / math.pi)
                lc = LineCollection(segs, array=cols, cmap="hsv", linewidths=1.2)
                lc.set_clim(0, 1)
                ax.add_collection(lc)
                ax.plot([0, w, w, 0, 0], [0, 0, h, h, 0], "k-", lw=0.8)
                ax.set_xlim(0, w)
                ax.set_ylim(0, h)
                ax.set_aspect("equal")
                ax.set_xlabel("x (nm)")
                ax.set_ylabel("y (nm)")
                sig = g.attrs["sigma_yy_pa"] / 1e3
                ax.set_title(f"{title}: stage {k}, sigma_v = {sig:.4g} kPa\n"
                             "colour: platelet angle (0 to 180 degrees)", fontsize=9)
                cb = fig.colorbar(lc, ax=ax, fraction=0.04)
                cb.set_ticks([0, 0.25, 0.5, 0.75, 1])
                cb.set_ticklabels(["0", "45", "90", "135", "180"])
                fig.tight_layout()
                fig.savefig(os.path.join(folder, f"config_stage_{k:03d}.png"), dpi=130)
                plt.close(fig)
elif os.path.exists(os.path.join(folder, "ensemble.csv")):
    # Ensembles: each seed thin, the mean with its 95 % interval as a band, the theory dashed.
    rows = read(os.path.join(folder, "sweep.csv"))
    ens = read(os.path.join(folder, "ensemble.csv"))
    columns = list(rows[0].keys())
    swept = columns[1:columns.index("stage")]

    def group_of(r):
        return ",".join(k.rsplit(".", 1)[-1] + "=" + r[k] for k in swept if k != "sample.seed")

    groups = []
    for r in ens:
        if r["group"] not in groups:
            groups.append(r["group"])
    fig, ax = plt.subplots(figsize=(7, 5))
    colours = plt.cm.viridis([i / max(1, len(groups) - 1) for i in range(len(groups))])
    for g, c in zip(groups, colours):
        mine = [r for r in rows if group_of(r) == g]
        seeds = []
        for r in mine:
            if r["variant"] not in seeds:
                seeds.append(r["variant"])
        for v in seeds:
            sel = [r for r in mine if r["variant"] == v]
            ax.plot([float(r["sigma_v_kPa"]) for r in sel], [float(r["void_ratio"]) for r in sel],
                    "-", color=c, lw=0.5, alpha=0.35)
        st = [r for r in ens if r["group"] == g]
        s = [float(r["sigma_v_kPa_mean"]) for r in st]
        mean = [float(r["void_ratio_mean"]) for r in st]
        lo = [float(r["void_ratio_ci95_lo"]) for r in st]
        hi = [float(r["void_ratio_ci95_hi"]) for r in st]
        label = (g + ": " if g else "") + f"mean of {len(seeds)} seeds"
        ax.plot(s, mean, "o-", color=c, label=label)
        if all(math.isfinite(x) for x in lo + hi):
            ax.fill_between(s, lo, hi, color=c, alpha=0.25, lw=0, label="95 % interval")
        first = [r for r in mine if r["variant"] == seeds[0]]
        ax.plot([float(r["sigma_v_kPa"]) for r in first],
                [float(r["void_ratio_theory"]) for r in first], "--", color=c, lw=1)
    add_experimental(ax)
    ax.set_title(title + " (dashed: parallel-plate theory)", fontsize=10)
    finish(ax, os.path.join(folder, "e_logp.png"))
else:
    rows = read(os.path.join(folder, "sweep.csv"))
    fig, ax = plt.subplots(figsize=(7, 5))
    variants = []
    for r in rows:
        if r["variant"] not in variants:
            variants.append(r["variant"])
    colours = plt.cm.viridis([i / max(1, len(variants) - 1) for i in range(len(variants))])
    for v, c in zip(variants, colours):
        sel = [r for r in rows if r["variant"] == v]
        s = [float(r["sigma_v_kPa"]) for r in sel]
        ax.plot(s, [float(r["void_ratio"]) for r in sel], "o-", color=c, label=f"DEM {v}")
        ax.plot(s, [float(r["void_ratio_theory"]) for r in sel], "--", color=c, lw=1)
    add_experimental(ax)
    ax.set_title(title + " (dashed: parallel-plate theory)", fontsize=10)
    finish(ax, os.path.join(folder, "e_logp.png"))
