# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A binary collision resolved to the accuracy asked for: DepthTimeStepper(collisionTolerance=tol).

    scripts/yade-nsd -n -x examples/collision_tolerance.py [--en 0.3] [--tol 0.01] [--speed 1]

Two equal spheres meet head-on; the realised restitution (rebound over approach speed) is printed beside the
en asked for, for the default stepper and with the tolerance, with the steps each spent in contact."""
import argparse
import sys

from yade import *

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--en", type=float, default=0.3, help="normal restitution asked for")
p.add_argument("--tol", type=float, default=0.01, help="collisionTolerance")
p.add_argument("--speed", type=float, default=1.0, help="approach speed [m/s]")
a = p.parse_args(sys.argv[1:])

R = 1e-3


def collide(**stepper):
    """Realised restitution and steps of one head-on collision under DepthTimeStepper(**stepper)."""
    O.reset()
    O.materials.append(FrictMat(young=1e8, poisson=0.3, density=2500, frictionAngle=0))
    # a gap to close first, so that the collision starts between two steps, as in a real scene
    gap = 0.2 * R
    O.bodies.append([sphere((0, 0, 0), R), sphere((2 * R + gap, 0, 0), R)])
    O.bodies[0].state.vel = (a.speed / 2, 0, 0)
    O.bodies[1].state.vel = (-a.speed / 2, 0, 0)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_NSDPhys(en=a.en)], [Law2_ScGeom_NSDPhys_NSD()]),
        DepthTimeStepper(**stepper),
        NewtonIntegrator(gravity=(0, 0, 0), damping=0),
    ]
    O.dt = 1e-9
    contactSteps = 0
    while O.iter < 10**6:
        O.step()
        if O.interactions.countReal() > 0:
            contactSteps += 1
        elif contactSteps:
            break
    rebound = O.bodies[1].state.vel[0] - O.bodies[0].state.vel[0]
    return rebound / a.speed, contactSteps


for label, kw in (("default", {}), (f"collisionTolerance={a.tol}", {"collisionTolerance": a.tol})):
    e, steps = collide(**kw)
    print(f"RESULT {label:28s} e={e:.5f} (en {a.en}, error {e / a.en - 1:+.2%}) steps_in_contact={steps}")
