# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Spheres poured into a facet box under the NSD law, the step set by DepthTimeStepper().

    scripts/yade-nsd -n -x examples/pour_facet_box.py [--n 300] [--time 0.3]

A YADE script with Hertz-Mindlin and GlobalStiffnessTimeStepper becomes this one by swapping three lines
(marked below). At the end it prints the energy balance and checks that every sphere is in the box."""
import argparse
import sys

from yade import *
from yade import geom, pack, utils

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=300, help="number of spheres")
p.add_argument("--time", type=float, default=0.3, help="simulated time [s]")
a = p.parse_args(sys.argv[1:])

L = 0.02  # box side [m]
O.materials.append(FrictMat(young=5e7, poisson=0.3, density=2500, frictionAngle=0.4))
O.bodies.append(geom.facetBox((L / 2, L / 2, L), (L / 2, L / 2, L), wallMask=31))
sp = pack.SpherePack()
sp.makeCloud((0, 0, 0.2 * L), (L, L, 2 * L), rMean=L / 25, rRelFuzz=0.3, num=a.n, seed=1)
sp.toSimulation()

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(hertzian=True)],
        [Ip2_FrictMat_FrictMat_NSDPhys(en=0.5)],  # was: Ip2_FrictMat_FrictMat_MindlinPhys(en=0.5)
        [Law2_ScGeom_NSDPhys_NSD()],  # was: Law2_ScGeom_MindlinPhys_Mindlin()
    ),
    DepthTimeStepper(),  # was: GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8)
    NewtonIntegrator(gravity=(0, 0, -9.81), damping=0),
]
O.dt = 1e-9  # the stepper sets it at its first update
O.trackEnergy = True

while O.time < a.time:
    O.run(500, True)
    print(f"t={O.time:.3f} s  dt={O.dt:.2e} s ({O.engines[3].governing})  kinetic {utils.kineticEnergy():.3e} J", flush=True)

spheres = [b for b in O.bodies if isinstance(b.shape, Sphere)]
out = [b.id for b in spheres if not all(-1e-3 < b.state.pos[k] < L + 1e-3 for k in (0, 1)) or b.state.pos[2] < -1e-3]
put_in = -O.energy["gravWork"] if "gravWork" in O.energy.keys() else float("nan")
drift = O.energy.total() / put_in if put_in > 0 else float("nan")
print(f"RESULT spheres={len(spheres)} outside={len(out)} steps={O.iter} energy_drift={drift:+.4f} (of the work gravity did)")
