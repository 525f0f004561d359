# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Scenes several test files build the same way."""


def cohesive_pair(yade, R, distance):
    """Two spheres of radius R, centres `distance` apart, under YADE's cohesive-frictional law (a law the stepper
    neither reads the dashpots of nor predicts the contacts of), DepthTimeStepper() before the collider. Returns it."""
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, CohFrictMat, DepthTimeStepper, ForceResetter, Ig2_Sphere_Sphere_ScGeom6D,
                              InsertionSortCollider, InteractionLoop, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                              Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator)
    O = yade.O
    mat = O.materials.append(CohFrictMat(young=1e7, density=2500))
    O.bodies.append([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((distance, 0, 0), R, material=mat)])
    ts = DepthTimeStepper()
    O.engines = [ForceResetter(), ts, InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
                                 [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
                 NewtonIntegrator(gravity=(0, 0, 0))]
    O.dt, O.dynDt = 1e-9, True
    return ts
