#!/usr/bin/env python3
"""Vectorised numpy baseline of the parallel update (benchmark only).

Bool occupancy array, np.roll for the cell ahead, one uniform per site per step:
    movable = occ & ~roll(occ, -1); hop = movable & (u < p)
    occ = (occ & ~hop) | roll(hop, 1)
Prints the site updates per second at L = 10^6, rho = 0.3, p = 0.9.
Usage: python3 benches/numpy_parallel.py [L] [steps]
"""
import sys
import time

import numpy as np

L = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
STEPS = int(sys.argv[2]) if len(sys.argv) > 2 else 200
RHO, P = 0.3, 0.9

rng = np.random.default_rng(1)
occ = np.zeros(L, dtype=bool)
occ[rng.choice(L, int(RHO * L), replace=False)] = True
n0 = int(occ.sum())
hops = 0
t0 = time.perf_counter()
for _ in range(STEPS):
    u = rng.random(L)
    movable = occ & ~np.roll(occ, -1)
    hop = movable & (u < P)
    occ = (occ & ~hop) | np.roll(hop, 1)
    hops += int(hop.sum())
elapsed = time.perf_counter() - t0
assert int(occ.sum()) == n0
print(f"numpy_parallel L={L} steps={STEPS} flow={hops / (L * STEPS):.5f} "
      f"site_updates_per_s={L * STEPS / elapsed:.4e}")
