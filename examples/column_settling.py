# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A 1-D column of N spheres settles under the NSD law; the measured contact overlaps
are printed beside the analytic static ones (i m g / Kn)^(2/3) and plotted.

    scripts/yade-nsd -n -x scripts/column_demo.py [--N 100] [--E 1e7] [--en 0.5] [--out out/column_demo.png]
"""
import argparse
import sys
import time

import numpy as np
from yade import O, utils

from yade_nsd import analytic, measure, scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--N", type=int, default=100, help="number of spheres")
p.add_argument("--radius", type=float, default=0.5e-3, help="sphere radius [m]")
p.add_argument("--E", type=float, default=1e7, help="Young's modulus [Pa]")
p.add_argument("--nu", type=float, default=0.3, help="Poisson's ratio")
p.add_argument("--rho", type=float, default=2500.0, help="density [kg/m^3]")
p.add_argument("--en", type=float, default=0.5, help="restitution coefficient")
p.add_argument("--tol", type=float, default=1e-6, help="settled when utils.unbalancedForce() < tol")
p.add_argument("--out", default="out/column_demo.png", help="plot file ('' for none)")
a = p.parse_args(sys.argv[1:])

g = 9.81
mat = scenes.Material(a.E, a.nu, a.rho)
ids = scenes.column_1d(a.N, radius=a.radius, material=mat, en=a.en, damping=0.5, g=g)
print(f"column of {a.N} spheres, R={a.radius} m, E={a.E} Pa, en={a.en}; dt={O.dt:.3e} s; settling...")
t0 = time.time()
while True:
    O.run(2000, True)
    uf = utils.unbalancedForce()
    print(f"  iter {O.iter:7d}  t={O.time:.4e} s  unbalanced force {uf:.2e}  ({time.time() - t0:.0f} s)", flush=True)
    if uf < a.tol:
        break
    if O.iter > 2_000_000:
        sys.exit("did not settle")

m = analytic.sphere_mass(a.radius, a.rho)
Kn = analytic.sphere_pair_kn(a.radius, a.E, a.nu)
Kn_floor = analytic.floor_kn(a.radius, a.E, a.nu)
got = np.array(measure.column_overlaps(ids))
want = analytic.static_column_overlaps(a.N, m, g, Kn, Kn_floor)
err = got / want - 1
print(f"\n{'i':>4} {'measured overlap [m]':>22} {'analytic [m]':>14} {'rel. diff':>10}")
for i in sorted(set(list(range(1, a.N + 1, max(1, a.N // 10))) + [a.N])):
    tag = "  (floor contact)" if i == a.N else ""
    print(f"{i:4d} {got[i - 1]:22.6e} {want[i - 1]:14.6e} {err[i - 1]:+10.2e}{tag}")
print(f"\nmax |rel. diff| over all {a.N} contacts: {np.abs(err).max():.2e}")

if a.out:
    import os

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    i = np.arange(1, a.N + 1)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(i, want, "-", color="0.6", lw=3, label=r"analytic $(i\,m\,g/K_n)^{2/3}$")
    ax.plot(i, got, ".", color="C0", label="NSD law in YADE, settled")
    ax.set_xlabel("particle i from the top (contact below it)")
    ax.set_ylabel("overlap [m]")
    ax.set_title(f"1-D column, N={a.N}, E={a.E:g} Pa, en={a.en}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"plot: {a.out}")
