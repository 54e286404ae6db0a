#!/usr/bin/env python3
"""A probe of the pair kernel's misses at steep tilts (docs/validation.md, "Other pair
energies, and the pair kernel with end terms"): does B's back face, which near B's closer end
faces A around B's corner and which the kernel never pairs with A, carry what is missing?

    /usr/bin/python3 scripts/kernel_back_faces.py CLAYDEM SALT CONC DEBYE_NM MAP_CHUNK_out.csv ...

For the map chunks of one fluid (scripts/pair_map.py), it scores two isolated-pair energies by
the rules of scripts/pair_gap_measures.py (its double integrals, 300-point Gauss rules, and
central differences): the facing faces' kernel of obliquity exponent 0.5 with end terms
calibrated on the chunks' stacked pairs of 5 Debye lengths (claydem's model), and the same plus
the other three face pairs, each point pair weighted as the facing ones times a visibility
that fades to zero (quintic, over a cosine of 0.1) where the line between the points grazes
either face, so that it is zero through a platelet. It prints both scores and the tilted
pairs' ratios to the 2D PB.
"""
import csv
import functools
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pair_gap_measures as g  # noqa: E402

M = 0.5  # claydem's obliquity exponent


def face_points(c, u, length, n):
    """Gauss-Legendre points and weights along a face of the length through c along u."""
    x, w = np.polynomial.legendre.leggauss(n)
    s, w = x * 0.5 * length, w * 0.5 * length
    return c[None, :] + s[:, None] * u[None, :], w


def pair_energy(k, x, y, th, L, back, n=300):
    """The kernel energy of A (at the origin, along x) and B (centre x, y, turned by th): the
    facing faces (A's upper, B's lower) and, with back, the other three face pairs."""
    t = g.T
    ua, na = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    ub, nb = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    cb = np.array([x, y])
    faces_a = [(0.5 * t * na, na), (-0.5 * t * na, -na)]  # (face line's centre, outward normal)
    faces_b = [(cb + 0.5 * t * nb, nb), (cb - 0.5 * t * nb, -nb)]
    e = 0.0
    for ia, (ca, oa) in enumerate(faces_a):
        pa, wa = face_points(ca, ua, L, n)
        for ib, (cf, ob) in enumerate(faces_b):
            facing = ia == 0 and ib == 1
            if not facing and not back:
                continue
            pb, wb = face_points(cf, ub, L, n)
            d = pb[None, :, :] - pa[:, None, :]
            r = np.linalg.norm(d, axis=2)
            da = np.abs((pa - cf) @ ob)[:, None]  # a from B's face line
            db = np.abs((pb - ca) @ oa)[None, :]  # b from A's face line
            weight = 0.5 * (da ** M + db ** M)
            if not facing:  # each face must look at the other point
                weight = weight * g.smooth((d @ oa) / r / 0.1) * g.smooth(-(d @ ob) / r / 0.1)
            e += wa @ (k(r) * weight) @ wb
    return e


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    claydem, salt, conc = sys.argv[1:4]
    debye, files = float(sys.argv[4]) * 1e-9, sys.argv[5:]
    g.DEBYE = debye  # the far tail of the gap energy
    h, p = g.pressure_law(claydem, salt, conc, 12.5 * debye * 1e9)
    lh, lp = np.log(h), np.log(p)
    p_of = lambda x: np.exp(np.interp(np.log(np.clip(x, h[0], None)), lh, lp, right=-np.inf))
    k = g.oblique_kernel(g.gap_energy(h, p), p_of, M)
    pairs = []
    for f in files:
        pairs += [r for r in csv.DictReader(open(f)) if float(r["L_debye"]) >= 2]
    stacked = [r for r in pairs if r["kind"] == "stacked" and float(r["L_debye"]) == 5]
    if len(stacked) < 2:
        sys.exit("no stacked pairs of 5 Debye lengths among the chunks: nothing to calibrate on")
    facing = functools.partial(pair_energy, k, back=False)
    q, _, ratio = g.calibrate_ends(None, p_of, stacked, facing)
    print("end terms rho / Pi = " + ", ".join(f"{v * 1e9:.3g}" for v in ratio) + " nm")
    for back in (False, True):
        face = functools.partial(pair_energy, k, back=back)
        energy = lambda x, y, t, L: face(x, y, t, L) + g.end_energy(q, x, y, t, L)
        model = {id(r): g.forces(energy, *g.pose(r)) for r in pairs}
        print(("with the back faces" if back else "facing faces only") + " | " +
              g.score(pairs, lambda r: model[id(r)]))
        for r in pairs:
            if r["kind"].startswith("tilted"):
                fn, fl, tq = g.values(r, "normal_force_N_per_m", "lateral_force_N_per_m",
                                      "torque_N")
                a, b, c = model[id(r)]
                print(f"   L {r['L_debye']} h {r['h_debye']} {r['kind']}: Fy {a / fn:.3f} "
                      f"Fx {b / fl:.3f} T {c / tq:.3f}")


if __name__ == "__main__":
    main()
