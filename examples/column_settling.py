# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A column of spheres settles on a wall under the NSD law and DepthTimeStepper; its overlaps are compared
with the analytic static ones, (i m g / Kn)^(2/3), and plotted.

    scripts/yade-nsd -n -x examples/column_settling.py [--n 100] [--out out/column_settling.png]
"""
import argparse
import sys

import numpy as np
from yade import *
from yade import utils

from yade_nsd import analytic

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=100, help="number of spheres")
p.add_argument("--tol", type=float, default=1e-6, help="settled when utils.unbalancedForce() < tol")
p.add_argument("--out", default="out/column_settling.png", help="plot file ('' for none)")
a = p.parse_args(sys.argv[1:])

R, E, nu, rho, g = 0.5e-3, 1e7, 0.3, 2500.0, 9.81
mat = O.materials.append(FrictMat(young=E, poisson=nu, density=rho, frictionAngle=0))
O.bodies.append(utils.wall(0, axis=2, sense=1, material=mat))
# just touching: no contact carries any load yet
ids = O.bodies.append([sphere((0, 0, R + 2 * R * k), R, material=mat) for k in range(a.n)])
for i in ids:
    O.bodies[i].state.blockedDOFs = "xyXYZ"

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(hertzian=True)],
        [Ip2_FrictMat_FrictMat_NSDPhys(en=0.5)],
        [Law2_ScGeom_NSDPhys_NSD()],
    ),
    DepthTimeStepper(),
    NewtonIntegrator(gravity=(0, 0, -g), damping=0.5),  # numerical damping, to settle sooner
]
O.dt = 1e-9

while True:
    O.run(2000, True)
    uf = utils.unbalancedForce()
    print(f"iter {O.iter:7d}  t={O.time:.4e} s  dt={O.dt:.3e} s ({O.engines[3].governing})  unbalanced force {uf:.2e}", flush=True)
    if uf < a.tol:
        break
    if O.iter > 2_000_000:
        sys.exit("did not settle")

m = analytic.sphere_mass(R, rho)
want = analytic.static_column_overlaps(a.n, m, g, analytic.sphere_pair_kn(R, E, nu), analytic.floor_kn(R, E, nu))
z = [O.bodies[i].state.pos[2] for i in ids]
# overlap of the contact below sphere i counted from the top (the floor contact last), as the analytic list
got = np.array([2 * R - (z[k] - z[k - 1]) if k else R - z[0] for k in range(a.n)][::-1])
err = got / want - 1
print(f"RESULT spheres={a.n} steps={O.iter} max_rel_diff={np.abs(err).max():.2e}")

if a.out:
    import os

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    i = np.arange(1, a.n + 1)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(i, want, "-", color="0.6", lw=3, label=r"analytic $(i\,m\,g/K_n)^{2/3}$")
    ax.plot(i, got, ".", color="C0", label="NSD law under DepthTimeStepper, settled")
    ax.set_xlabel("particle i from the top (contact below it)")
    ax.set_ylabel("overlap [m]")
    ax.set_title(f"column of {a.n} spheres settled, E={E:g} Pa")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"plot: {a.out}")
