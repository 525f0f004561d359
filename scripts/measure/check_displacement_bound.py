# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""How long a rigorous displacement bound would keep DepthTimeStepper's step safe between updates (docs/physics.md §12).

    scripts/yade-nsd -n -x scripts/measure/check_displacement_bound.py [--keep 0.95]

On the settled 1000-sphere bed (yade_nsd.scenes.settled_compacted_bed(10, 10), settled on first use), at rest and
then every 10 steps of a 10 m/s impact on its top: at an update of the stepper, the largest displacement budget
for which lambda(K + dK) <= lambda(K) + 2 max_i sum_c dk_c |S_i w_c|^2 (Weyl, per-body blocks; dk_c from Hertz
concavity over the body's contacts and the collider's potential ones, closing by D_i + D_j) keeps the step within
`keep` of the bound's limit; printed as steps at the fastest and the median speed (one budget for all), and as
steps of a budget proportional to each body's speed. Normal terms only (a frictionless bed)."""
import argparse
import math
import sys

import numpy as np
from yade import O, utils
from yade.wrapper import DepthTimeStepper, NSDPhys, Sphere

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--keep", type=float, default=0.95, help="the step must stay below keep x the bound's limit")
a = p.parse_args(sys.argv[1:])


def pairs(law):
    """(id1, id2, overlap or minus the gap) of every contact and potential one between a sphere and anything."""
    out = []
    for I in O.interactions.all(onlyReal=False):
        b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
        s1, s2 = isinstance(b1.shape, Sphere), isinstance(b2.shape, Sphere)
        if I.isReal and isinstance(I.phys, NSDPhys):
            out.append((I.id1, I.id2, max(I.geom.penetrationDepth, 0.0)))
        elif s1 and s2:
            out.append((I.id1, I.id2, -((b1.state.pos - b2.state.pos).norm() - b1.shape.radius - b2.shape.radius)))
        elif s1 or s2:
            w, s = (b1, b2) if s2 else (b2, b1)
            ax = w.shape.axis
            out.append((I.id1, I.id2, -(abs(s.state.pos[ax] - w.state.pos[ax]) - s.shape.radius)))
    return out


def change_bound(rows, budget, mass, law):
    """2 max_i sum_c dk_c / m_i and the same for the dashpots, each pair closing by budget_i + budget_j."""
    sk, sc = np.zeros(len(mass)), np.zeros(len(mass))
    for i, j, d in rows:
        d2 = d + budget[i] + budget[j]
        if d2 <= 0:
            continue
        dk = 1.5 * law.kno * (math.sqrt(d2) - math.sqrt(max(d, 0.0)))
        dc = law.etan * (d2 ** law.xi - max(d, 0.0) ** law.xi)
        for b in (i, j):
            if mass[b] > 0:
                sk[b] += dk / mass[b]
                sc[b] += dc / mass[b]
    return 2 * sk.max(), 2 * sc.max()


def bounded_limit(l0, fk, fc):
    """Smallest root of h^2 fK + h (4/l0 + 2 fC) = 4: the limit with the change (lambda(B(h)) <= 4h/l0 for h <= l0)."""
    b = 4 / l0 + 2 * fc
    return 8 / (b + math.sqrt(b * b + 16 * fk))


def window(rows, rate, mass, law, l0):
    """Largest tau (s) with the bound's limit >= O.dt / keep for budgets rate * tau (0 if none)."""
    ok = lambda tau: bounded_limit(l0, *change_bound(rows, rate * tau, mass, law)) >= O.dt / a.keep
    if not ok(1e-12 * O.dt):
        return 0.0
    lo, hi = 1e-12 * O.dt, 1e4 * O.dt
    while hi / lo > 1.01:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def report(tag, ts):
    law = next(I.phys for I in O.interactions if isinstance(I.phys, NSDPhys))
    l0 = (ts.dtSpectral if ts.converged else ts.dtGershgorin) * ts.dampingFactor
    mass = np.array([b.state.mass if b.dynamic else 0.0 for b in O.bodies])
    speed = np.array([b.state.vel.norm() if b.dynamic else 0.0 for b in O.bodies])
    rows = pairs(law)
    one = window(rows, np.ones(len(mass)), mass, law, l0)  # tau is then the budget D itself
    own = window(rows, speed + 1e-3 * speed.max(), mass, law, l0)
    vmax, vmed = speed.max(), np.median(speed[mass > 0])
    print(f"{tag}: dt/limit {O.dt / l0:.3f} ({ts.governing}); one budget D = {one:.3g} m = {one / (vmax * O.dt):.3g} steps at"
          f" the fastest speed {vmax:.3g} m/s, {one / (vmed * O.dt):.3g} at the median {vmed:.3g}; budgets by speed:"
          f" {own / O.dt:.3g} steps", flush=True)


ids = scenes.settled_compacted_bed(10, 10, progress=lambda i: print(f"  settling: {i}/10000 steps", flush=True))
ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
ts.timeStepUpdateInterval = 1  # an update at every step: the limit of the state read
for e in O.engines:
    if type(e).__name__ == "NewtonIntegrator":
        e.damping = 0.0
O.run(20, True)
report("at rest", ts)
top = max(ids, key=lambda i: O.bodies[i].state.pos[2])
b = O.bodies[top]
O.bodies.append(utils.sphere(b.state.pos + (0, 0, 2.05 * b.shape.radius), b.shape.radius, material=b.material))
O.bodies[-1].state.vel = (0, 0, -10)
for k in range(1, 7):
    O.run(10, True)
    report(f"impact +{10 * k} steps", ts)
