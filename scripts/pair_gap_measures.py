#!/usr/bin/env python3
"""Other pair energies for the DEM, scored on the map (docs/validation.md, "The map").

    /usr/bin/python3 scripts/pair_gap_measures.py CLAYDEM MAP_DIR

MAP_DIR holds the 1 mM NaCl outputs of `scripts/pair_map.py CLAYDEM MAP_DIR --full`
(map_NaCl_1e-3_L*_out.csv). Two families of isolated-pair energies are scored:

- local gaps, modelled as the DEM does (both faces sample the gap at half weight, the hit
  platelet's end taper t/2, no cutoff, the exact PB gap energy V(h)), with three measures of the
  gap: along the source's normal (the DEM's own; it reproduces the DEM's columns of the map), the
  perpendicular distance to the other platelet's line, and the chord across the bisector of the
  two axes; each also with an outward fringe beyond the source's ends;
- a pair kernel k(r) between points of the two facing faces, the Abel inversion of the PB
  pressure, so that an infinite plate pair has exactly the PB energy; raw, scaled by the
  stacked pairs' 2D / kernel force ratio at the same kernel energy, and with end terms: a
  second kernel q(r) between each platelet's two face ends and the other face, calibrated so
  that the map's stacked pairs 5 Debye lengths long have the 2D PB's normal force at each
  half-gap (as `claydem pb pair --kernel-model` does, with its own 2D solves); and the same
  with a face kernel of obliquity exponent m (each point pair weighed by the cosine of its
  angle to the other face's normal to the power m, the kernel rescaled so that infinite plates
  keep the PB energy; claydem's kernel has m = 0.5). The double integrals here are 300-point
  Gauss rules, coarse where the gap is much smaller than the spacing of the points (long pairs
  at the smallest gaps); claydem integrates each line exactly (scripts/score_pair_models.py).

Forces and torque are central differences of the energy. For the pairs at least 2 Debye lengths
long it prints how often the lateral force and the torque have the 2D PB's sign, and how often
each component meets the targets of the issue (5 % normal, 20 % lateral and torque). A lateral
force or torque is scored only where the 2D solve resolves it: above 1e-3 of the normal force
(of Fy L for the torque) and above 3 times the solve's error estimate (a fraction of the whole
force, (Fx, Fy, torque / (L/2))); stacked pairs have neither, by symmetry. The pairs left out
are counted on the last line.
"""
import csv
import functools
import glob
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

T = 1e-9
DEBYE = 9.622e-9  # 1 mM NaCl


def pressure_law(claydem, salt="NaCl", conc="1e-3", h_max_nm=120.0):
    """Half-gaps h (m) and the exact PB pressure Pi(h) (Pa), montmorillonite in the fluid (by
    default 1 mM NaCl), from 0.05 nm to h_max_nm."""
    with tempfile.TemporaryDirectory() as d:
        src, out = os.path.join(d, "h.csv"), os.path.join(d, "out.csv")
        with open(src, "w") as f:
            f.write("electrolyte,conc_molL,epsr,T_K,bc,bc_value,half_spacing_nm\n")
            for h in np.geomspace(0.05, h_max_nm, 500):
                f.write(f"{salt},{conc},78.54,298.15,charge,-0.120607,{h:.6g}\n")
        subprocess.run([claydem, "pb", "--input", src, "--output", out], check=True,
                       capture_output=True)
        rows = list(csv.DictReader(open(out)))
    h = np.array([float(r["half_spacing_nm"]) for r in rows]) * 1e-9
    return h, np.array([float(r["pressure_Pa"]) for r in rows])


def gap_energy(h, p):
    """V(h) = int_h^inf 2 Pi dh' of the exact PB law."""
    lh = np.log(h)
    seg = 0.5 * (p[1:] * h[1:] + p[:-1] * h[:-1]) * np.diff(lh) * 2.0
    v = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]]) + p[-1] * DEBYE  # + the far tail
    return lambda x: np.exp(np.interp(np.log(np.clip(x, h[0], None)), lh, np.log(v),
                                      right=-np.inf))


def abel_inverse(rho, r_min):
    """The kernel q(r) with int q(sqrt(D^2 + s^2)) ds = R(D) for every D, where R' = -rho:
    q(r) = (1/pi) int_0^inf rho(r cosh u) du."""
    u = np.linspace(0.0, 12.0, 4000)
    r = np.geomspace(r_min, 250e-9, 800)
    lq = np.log(np.maximum([np.trapz(rho(ri * np.cosh(u)), u) / math.pi for ri in r], 1e-300))
    lr = np.log(r)
    return lambda x: np.exp(np.interp(np.log(np.clip(x, r[0], None)), lr, lq, right=-np.inf))


def pair_kernel(h, p):
    """The pair kernel k(r) whose line integral over an infinite plate is the PB energy.

    With D = 2h the separation, W(D) = int k(sqrt(D^2 + s^2)) ds holds for every D when
    k(r) = (1/pi) int_0^inf Pi(r cosh u) du (the Abel inversion of W' = -Pi).
    """
    ld, lp = np.log(2 * h), np.log(p)
    return abel_inverse(
        lambda x: np.exp(np.interp(np.log(np.clip(x, 2 * h[0], None)), ld, lp, right=-np.inf)),
        0.01e-9)


def faces(xb, yb, th, L, n):
    """Gauss-Legendre points and weights of the two facing faces, and their ends."""
    g, w = np.polynomial.legendre.leggauss(n)
    s, w = g * 0.5 * L, w * 0.5 * L
    ub, nb = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    pa = np.stack([s, np.full(n, 0.5 * T)], axis=1)
    cb = np.array([xb, yb]) - 0.5 * T * nb
    pb = cb[None, :] + s[:, None] * ub[None, :]
    ends_a = np.array([[-0.5 * L, 0.5 * T], [0.5 * L, 0.5 * T]])
    ends_b = np.stack([cb - 0.5 * L * ub, cb + 0.5 * L * ub])
    return pa, pb, w, ends_a, ends_b


def distances(x, y):
    return np.linalg.norm(x[:, None, :] - y[None, :, :], axis=2)


def kernel_energy(k, xb, yb, th, L, n=300):
    """Double integral of k over the two facing faces (Gauss-Legendre, n points each)."""
    pa, pb, w, _, _ = faces(xb, yb, th, L, n)
    return w @ k(distances(pa, pb)) @ w


def end_energy(q, xb, yb, th, L, n=300):
    """Half of q between each face end of one platelet and the other's facing face, summed."""
    pa, pb, w, ends_a, ends_b = faces(xb, yb, th, L, n)
    return 0.5 * ((q(distances(ends_a, pb)) @ w).sum() + (q(distances(ends_b, pa)) @ w).sum())


def end_kernel(p_of, separations, ratio):
    """q(r) for an end correction rho(D) = ratio(D) Pi(D / 2), ratio interpolated in log D
    between the calibration separations (held beyond them)."""
    ld = np.log(separations)
    return abel_inverse(lambda x: np.interp(np.log(x), ld, ratio) * p_of(0.5 * x), 0.02e-9)


def calibrate_ends(k, p_of, stacked, face=None):
    """End terms for which the model's normal force of each stacked pair is the 2D PB's (the
    face energy `face`, by default the kernel k's double integral).

    The force of the end terms is linear in the node values of the ratio, so one basis kernel
    per node and a linear solve give them."""
    face = face or functools.partial(kernel_energy, k)
    stacked = sorted(stacked, key=lambda r: float(r["h_debye"]))
    sep = np.array([2.0 * float(r["h_debye"]) * DEBYE for r in stacked])
    need = np.array([float(r["normal_force_N_per_m"]) - forces(face, *pose(r))[0]
                     for r in stacked])
    basis = np.zeros((len(sep), len(sep)))
    for j in range(len(sep)):
        qj = end_kernel(p_of, sep, np.eye(len(sep))[j])
        for i, r in enumerate(stacked):
            basis[i, j] = forces(functools.partial(end_energy, qj), *pose(r))[0]
    ratio = np.linalg.solve(basis, need)
    return end_kernel(p_of, sep, ratio), sep, ratio


def kernel_with_ends(k, q, xb, yb, th, L):
    return kernel_energy(k, xb, yb, th, L) + end_energy(q, xb, yb, th, L)


def oblique_kernel(V, p_of, m):
    """The face kernel k_m of obliquity exponent m (dem/pair_kernel.hpp): the Abel inversion of
    rho = -d/dD (W / D^m), so that D^m int k_m(sqrt(D^2 + s^2)) ds = W(D)."""
    W = lambda d: V(0.5 * d)
    return abel_inverse(lambda d: p_of(0.5 * d) / d ** m + m * W(d) / d ** (m + 1), 0.01e-9)


def oblique_energy(k, m, xb, yb, th, L, n=300):
    """1/2 int_A int_B k_m(|a - b|) (D_B(a)^m + D_A(b)^m), D_B(a) the distance of a from the
    line of B's face: each point pair weighs k_m(r) r^m cos^m of its angle to the other
    face's normal (as claydem's pair kernel, DoubleLayer::kernel_obliquity_exponent)."""
    pa, pb, w, _, _ = faces(xb, yb, th, L, n)
    kk = k(distances(pa, pb))
    nb = np.array([-math.sin(th), math.cos(th)])
    cb = np.array([xb, yb]) - 0.5 * T * nb
    da, db = np.abs((pa - cb) @ nb), np.abs(pb[:, 1] - 0.5 * T)
    return 0.5 * (w * da ** m) @ kk @ w + 0.5 * w @ kk @ (w * db ** m)


def smooth(z):
    z = np.clip(z, 0, 1)
    return z * z * z * (10 - 15 * z + 6 * z * z)


def face_energy(V, ca, ua, la, cb, ub, lb, measure, fringe, n=3000):
    na, nb = np.array([-ua[1], ua[0]]), np.array([-ub[1], ub[0]])
    span = la + 2 * fringe
    s = (np.arange(n) + 0.5) / n * span - 0.5 * span
    w_src = np.where(np.abs(s) > 0.5 * la, smooth((0.5 * span - np.abs(s)) / max(fringe, 1e-30)), 1.0)
    x = ca[None, :] + s[:, None] * ua[None, :]
    if measure == "perpendicular":
        r = x - cb[None, :]
        lam, mu = np.abs(r @ nb), r @ ub
    else:
        if measure == "normal":
            m = na if (cb - ca) @ na > 0 else -na
        else:  # chord across the bisector of the acute angle
            bis = ua + (ub if ub @ ua >= 0 else -ub)
            bis /= np.linalg.norm(bis)
            m = np.array([-bis[1], bis[0]])
            m = m if (cb - ca) @ m > 0 else -m
        det = m[0] * ub[1] - m[1] * ub[0]
        r = cb[None, :] - x
        lam = (r[:, 0] * ub[1] - r[:, 1] * ub[0]) / det
        mu = (r[:, 0] * m[1] - r[:, 1] * m[0]) / det
    w = smooth((0.5 * lb - np.abs(mu)) / min(0.5 * T, 0.5 * lb))
    ok = (lam > T) & (w > 0)
    e = np.where(ok, w_src * w * V(np.where(ok, 0.5 * (lam - T), 1.0)), 0.0)
    return e.sum() * span / n


def local_energy(V, measure, fringe, x, y, t, L):
    ca, ua = np.zeros(2), np.array([1.0, 0.0])
    cb, ub = np.array([x, y]), np.array([math.cos(t), math.sin(t)])
    return 0.5 * (face_energy(V, ca, ua, L, cb, ub, L, measure, fringe) +
                  face_energy(V, cb, ub, L, ca, ua, L, measure, fringe))


def forces(energy, xb, yb, th, L):
    """Normal and lateral force and torque on B: central differences of energy(x, y, t, L)."""
    energy = functools.partial(energy, L=L)
    d, dt = 1e-12, 1e-4
    fy = -(energy(xb, yb + d, th) - energy(xb, yb - d, th)) / (2 * d)
    fx = -(energy(xb + d, yb, th) - energy(xb - d, yb, th)) / (2 * d)
    tq = -(energy(xb, yb, th + dt) - energy(xb, yb, th - dt)) / (2 * dt)
    return fy, fx, tq


def values(r, *keys):
    return [float(r[k]) for k in keys]


def resolved(r):
    """Whether the 2D solve resolves the pair's lateral force and its torque (module doc)."""
    fn, fl, tq, L, err = values(r, "normal_force_N_per_m", "lateral_force_N_per_m", "torque_N",
                                "length_nm", "error_estimate")
    half = 0.5 * L * 1e-9
    floor = 3.0 * err * math.sqrt(fn * fn + fl * fl + (tq / half) ** 2)
    stacked = r["kind"] == "stacked"
    return (not stacked and abs(fl) > max(1e-3 * abs(fn), floor),
            not stacked and abs(tq) / half > max(2e-3 * abs(fn), floor))


def score(pairs, model):
    """Sign and accuracy counts of model(r) = (Fy, Fx, torque) against the 2D PB of each pair."""
    lat_bad = lat_n = lat_ok = tq_bad = tq_n = tq_ok = 0
    normal = []
    for r in pairs:
        fn, fl, tq = values(r, "normal_force_N_per_m", "lateral_force_N_per_m", "torque_N")
        n_, l_, t_ = model(r)
        normal.append(abs(n_ / fn - 1))
        lateral_resolved, torque_resolved = resolved(r)
        if lateral_resolved:
            lat_n += 1
            lat_bad += l_ * fl <= 0
            lat_ok += abs(l_ / fl - 1) <= 0.2
        if torque_resolved:
            tq_n += 1
            tq_bad += t_ * tq <= 0
            tq_ok += abs(t_ / tq - 1) <= 0.2
    normal = np.array(normal)
    return (f"{lat_bad} of {lat_n} | {tq_bad} of {tq_n} | {np.median(normal):.3f} | "
            f"{np.sum(normal <= 0.05)} of {len(normal)} | {lat_ok} of {lat_n} | {tq_ok} of {tq_n}")


def pose(r):
    x, y, t = values(r, "offset_nm", "center_distance_nm", "angle_deg")
    return x * 1e-9, y * 1e-9, math.radians(t), float(r["length_nm"]) * 1e-9


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    h, p = pressure_law(sys.argv[1])
    V, k = gap_energy(h, p), pair_kernel(h, p)
    lh, lp = np.log(h), np.log(p)
    p_of = lambda x: np.exp(np.interp(np.log(np.clip(x, h[0], None)), lh, lp, right=-np.inf))
    pairs = []
    for f in sorted(glob.glob(os.path.join(sys.argv[2], "map_NaCl_1e-3_L*_out.csv"))):
        pairs += [r for r in csv.DictReader(open(f)) if float(r["L_debye"]) >= 2]
    if not pairs:
        sys.exit(f"no map_NaCl_1e-3_L*_out.csv with L >= 2 Debye lengths in {sys.argv[2]}")
    lengths = sorted({float(r["L_debye"]) for r in pairs})
    print(f"{len(pairs)} pairs, 1 mM NaCl, L = {', '.join(f'{x:g}' for x in lengths)} Debye "
          f"lengths\n")
    header = ("| pair energy | lateral sign wrong | torque sign wrong | median normal error | "
              "normal within 5 % | lateral within 20 % | torque within 20 % |\n"
              "|---|---|---|---|---|---|---|")
    print(header)
    for measure, fringe in [("normal", 0), ("perpendicular", 0), ("chord", 0),
                            ("normal", 3e-9), ("perpendicular", 1e-9), ("perpendicular", 3e-9),
                            ("perpendicular", 6e-9)]:
        energy = functools.partial(local_energy, V, measure, fringe)
        print(f"| local gap, {measure}, fringe {fringe * 1e9:g} nm | "
              f"{score(pairs, lambda r: forces(energy, *pose(r)))} |")
    energy = functools.partial(kernel_energy, k)
    print(f"| pair kernel | {score(pairs, lambda r: forces(energy, *pose(r)))} |")
    # The kernel scaled by the stacked pairs' 2D / kernel force ratio at the same kernel energy
    # (one curve per length): the stacked pairs calibrate, the other pairs are scored.
    ratio = {}
    for r in (r for r in pairs if r["kind"] == "stacked"):
        e = kernel_energy(k, *pose(r))
        ratio.setdefault(r["L_debye"], []).append(
            (math.log(e), float(r["normal_force_N_per_m"]) / forces(energy, *pose(r))[0]))

    def scaled(r):
        x, c = zip(*sorted(ratio[r["L_debye"]]))
        return [np.interp(math.log(kernel_energy(k, *pose(r))), x, c) * f
                for f in forces(energy, *pose(r))]
    others = [r for r in pairs if r["kind"] != "stacked"]
    print(f"| pair kernel, scaled on the stacked pairs (the {len(others)} others scored) | "
          f"{score(others, scaled)} |")
    # The kernel with end terms, calibrated on the stacked pairs 5 Debye lengths long (or the
    # nearest length with all five half-gaps), as claydem's calibrate_kernel_ends: one
    # calibration for every length. (On longer pairs the end terms are a smaller part of the
    # force, and the 2D solve's 1 % error weighs more in what they must add.)
    full = [x for x in lengths
            if len([r for r in pairs if r["kind"] == "stacked" and float(r["L_debye"]) == x]) >= 5]
    cal = min(full, key=lambda x: abs(math.log(x / 5.0)))
    q, sep, node_ratio = calibrate_ends(
        k, p_of, [r for r in pairs if r["kind"] == "stacked" and float(r["L_debye"]) == cal])
    ends = functools.partial(kernel_with_ends, k, q)
    model = {id(r): forces(ends, *pose(r)) for r in pairs}
    print(f"| pair kernel with end terms, calibrated on the stacked pairs of L = {cal:g} | "
          f"{score(pairs, lambda r: model[id(r)])} |")
    # The face kernel with an obliquity exponent m, end terms calibrated the same way.
    oblique = {}
    for m in (0.5, 0.75, 1.0, 2.0):
        face = functools.partial(oblique_energy, oblique_kernel(V, p_of, m), m)
        qm, _, ratio_m = calibrate_ends(
            None, p_of,
            [r for r in pairs if r["kind"] == "stacked" and float(r["L_debye"]) == cal], face)
        model_m = {id(r): forces(lambda x, y, t, L: face(x, y, t, L) + end_energy(qm, x, y, t, L),
                                 *pose(r)) for r in pairs}
        oblique[m] = (model_m, ratio_m)
        print(f"| pair kernel of obliquity exponent {m:g} with end terms, calibrated as above | "
              f"{score(pairs, lambda r: model_m[id(r)])} |")
    print(f"\nEnd terms: rho / Pi = {', '.join(f'{x * 1e9:.3g}' for x in node_ratio)} nm at "
          f"h = {', '.join(f'{x / 2 / DEBYE:g}' for x in sep)} Debye lengths (m = 0.5: "
          f"{', '.join(f'{x * 1e9:.3g}' for x in oblique[0.5][1])} nm)\n")
    print("By length: the DEM's local gap, then the kernel with end terms\n")
    print(header.replace("pair energy", "L (Debye lengths), pair energy"))
    dem = lambda r: values(r, "dem_normal_force_N_per_m", "dem_lateral_force_N_per_m",
                           "dem_torque_N")
    for x in lengths:
        some = [r for r in pairs if float(r["L_debye"]) == x]
        print(f"| {x:g}, the DEM's (claydem pb pair) | {score(some, dem)} |")
        print(f"| {x:g}, kernel with end terms | {score(some, lambda r: model[id(r)])} |")
    left = [r for r in pairs if r["kind"] != "stacked"]
    lat = sum(not resolved(r)[0] for r in left)
    tor = sum(not resolved(r)[1] for r in left)
    print(f"\nNot resolved by the 2D solve (left out): {lat} lateral forces and {tor} torques "
          f"of the {len(left)} pairs that are not stacked")


if __name__ == "__main__":
    main()
