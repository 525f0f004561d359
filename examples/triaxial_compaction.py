# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Isotropic compaction of a sphere cloud by TriaxialStressController, as in YADE's triax tutorial, with
DepthTimeStepper() where the tutorial has GlobalStiffnessTimeStepper.

    scripts/yade-nsd -n -x examples/triaxial_compaction.py [--n 300] [--stepper depth|gsts]

Ends when the mean stress is within 1 % of the goal and the unbalanced force below 0.01; prints the steps,
the porosity and the wall time."""
import argparse
import sys
import time

from yade import *
from yade import pack, utils

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=300, help="number of spheres")
p.add_argument("--stepper", choices=("depth", "gsts"), default="depth", help="the time stepper")
p.add_argument("--goal", type=float, default=-1e4, help="confining stress [Pa] (negative: compression)")
a = p.parse_args(sys.argv[1:])

young = 5e6
O.materials.append(FrictMat(young=young, poisson=0.5, frictionAngle=0.5, density=2600, label="spheres"))
O.materials.append(FrictMat(young=young, poisson=0.5, frictionAngle=0, density=0, label="walls"))
mn, mx = Vector3(0, 0, 0), Vector3(1, 1, 1)
O.bodies.append(utils.aabbWalls([mn, mx], thickness=0, material="walls"))
sp = pack.SpherePack()
sp.makeCloud(mn, mx, -1, 0.3, a.n, False, 0.95, seed=1)
O.bodies.append([sphere(c, r, material="spheres") for c, r in sp])

triax = TriaxialStressController(
    maxMultiplier=1. + 2e4 / young, finalMaxMultiplier=1. + 2e3 / young, thickness=0, stressMask=7,
    internalCompaction=True, goal1=a.goal, goal2=a.goal, goal3=a.goal)
stepper = (DepthTimeStepper() if a.stepper == "depth" else
           GlobalStiffnessTimeStepper(active=1, timeStepUpdateInterval=100, timestepSafetyCoefficient=0.8))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    stepper,  # where the tutorial has GlobalStiffnessTimeStepper
    triax,
    NewtonIntegrator(damping=0.2),
]
O.dt = 1e-9 if a.stepper == "depth" else 0.5 * utils.PWaveTimeStep()

t0 = time.time()
while True:
    O.run(1000, True)
    unb = utils.unbalancedForce()
    print(f"iter {O.iter:6d}  dt={O.dt:.2e} s  mean stress {triax.meanStress:.4g} Pa  unbalanced {unb:.3f}", flush=True)
    if unb < 0.01 and abs(a.goal - triax.meanStress) / abs(a.goal) < 0.01:
        break
    if O.iter > 300_000:
        sys.exit("did not reach the goal")
print(f"RESULT stepper={a.stepper} steps={O.iter} porosity={triax.porosity:.4f} "
      f"mean_stress={triax.meanStress:.5g} wall_s={time.time() - t0:.1f}")
