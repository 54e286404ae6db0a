#!/usr/bin/env python3
"""Writes a LAMMPS data file for the claydem contact benchmark scene (bench/README.md):
N rods of length 10 t (body rounded/polygon with two vertices, rounded diameter t) on the same
brick lattice as `claydem bench contact`, rows 0.99 t apart, tilted by a 1 degree spread.
LJ units with t = 1. Usage: make_data.py N > data.rods"""
import math
import random
import sys

n = int(sys.argv[1])
t, length = 1.0, 10.0
columns = max(4, round(math.sqrt(n / 2.0)))
rows = max(24, (n + columns - 1) // columns)
dx, dy = length + 1.2 * t, 0.99 * t
rng = random.Random(1)
width, height = columns * dx, rows * dy
mass = length * t  # density 1 per unit area
izz = mass * length * length / 12.0
out = [f"LAMMPS data file: claydem contact benchmark, {n} rods", f"{n} atoms", f"{n} bodies",
       "1 atom types", f"0 {width:.10g} xlo xhi", f"0 {height:.10g} ylo yhi", "-0.5 0.5 zlo zhi",
       "", "Atoms", ""]
k = 0
bodies = ["", "Bodies", ""]
for r in range(rows):
    for c in range(columns):
        if k == n:
            break
        x = (c + 0.5 * (r % 2) + 0.25) * dx
        y = (r + 0.5) * dy
        a = rng.gauss(0.0, math.pi / 180.0)
        out.append(f"{k + 1} 1 1 {mass:.10g} {x:.10g} {y:.10g} 0")
        hx, hy = 0.5 * length * math.cos(a), 0.5 * length * math.sin(a)
        bodies += [f"{k + 1} 1 13", "2",
                   f"0 0 {izz:.10g} 0 0 0",
                   f"{-hx:.10g} {-hy:.10g} 0", f"{hx:.10g} {hy:.10g} 0", f"{t:.10g}"]
        k += 1
print("\n".join(out + bodies))
