# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The stepper with YADE's other laws: ViscElPhys's dashpots read and its contact time as the a-priori step, a
class whose damping it cannot read named in unreadDamping, and NSD contacts of a FrictMat with young = 0 without
force."""
import math

import pytest

from helpers import cohesive_pair

R, TC, EN = 0.5e-3, 1e-3, 0.3


def viscel_drop(yade, speed=1.0, stepper=True):
    """A ViscElMat sphere (tc, en: its young, the default, not used by its law) falling at `speed` onto a wall of
    the same material, through YADE's viscoelastic law; returns (sphere id, stepper or None)."""
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, DepthTimeStepper, ForceResetter, Ig2_Sphere_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                              Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic, NewtonIntegrator, ViscElMat)
    O = yade.O
    mat = O.materials.append(ViscElMat(density=2500, frictionAngle=0.0, tc=TC, en=EN, et=EN))
    O.bodies.append(utils.wall(0, axis=2, material=mat))
    s = O.bodies.append(utils.sphere((0, 0, R * 1.01), R, material=mat))
    O.bodies[s].state.vel = (0, 0, -speed)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                                 [Law2_ScGeom_ViscElPhys_Basic()]),
                 NewtonIntegrator(gravity=(0, 0, 0))]
    ts = None
    if stepper:
        ts = DepthTimeStepper()
        O.engines = O.engines[:1] + [ts] + O.engines[1:]
        O.dynDt = True
    O.dt = 1e-9
    return s, ts


def rebound(yade, s, max_steps=100000):
    O = yade.O
    while O.bodies[s].state.vel[2] < 0 and O.iter < max_steps:
        O.step()
    while O.interactions.countReal() and O.iter < max_steps:
        O.step()
    return O.bodies[s].state.vel[2]


def test_viscel_contact_time_is_the_a_priori_step_and_its_collision_rebounds_at_en(yade):
    s, ts = viscel_drop(yade)
    yade.O.step()
    assert ts.governing == "contact time"
    assert yade.O.dt == pytest.approx(ts.safety * TC / ts.nCollision, rel=1e-9)
    assert math.isnan(ts.dtRayleigh)  # the young its law does not use gives no step to go by
    v = rebound(yade, s)
    # YADE's viscoelastic law realises e above its en (0.41 at tc/100: its dashpot is calibrated without the clip),
    # more at coarse steps; the stepper's rebound is no faster than at the step YADE's examples take (0.2 tc)
    fine, shipped = fixed_step_rebound(yade, TC / 100), fixed_step_rebound(yade, 0.2 * TC)
    assert fine < v <= shipped, (fine, v, shipped)


def fixed_step_rebound(yade, dt):
    yade.O.reset()
    s, _ = viscel_drop(yade, stepper=False)
    yade.O.dt = dt
    return rebound(yade, s)


def test_viscel_damping_is_read(yade):
    """Resting on the wall, pressed by gravity: the contact's dashpot enters (dampingFactor below 1)."""
    s, ts = viscel_drop(yade, speed=1e-3)
    yade.O.engines[-1].gravity = (0, 0, -9.81)
    yade.O.run(2000, True)
    assert ts.contacts == 1 and ts.unreadDamping == ""
    assert ts.dampingFactor < 0.99, ts.dampingFactor
    from yade_nsd import stability
    assert yade.O.dt <= stability.scene_critical_dt(yade.O)


def test_a_class_whose_damping_is_not_read_is_named(yade):
    """CohFrictPhys (YADE's cohesive-frictional law) is not one the stepper reads the dashpots of."""
    ts = cohesive_pair(yade, R, 1.99 * R)
    O.step()
    O.step()  # the stepper, before the loop, reads the first loop's contact
    assert ts.contacts == 1 and ts.unreadDamping == "CohFrictPhys"


def test_a_material_with_young_zero_gives_contacts_without_force(yade):
    """A FrictMat(young=0) wall (decoration, as YADE's scripts use it): the NSD contact exists, carries no force,
    and nothing raises."""
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    ip2, law2 = scenes.nsd_functors(en=0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    ghost = O.materials.append(yade.wrapper.FrictMat(young=0, density=1000))
    mat = O.materials.append(scenes.Material().frictmat())
    O.bodies.append(utils.wall(0, axis=2, material=ghost))
    s = O.bodies.append(utils.sphere((0, 0, 0.9 * R), R, material=mat))
    O.dt = 1e-6
    O.run(3, True)
    I = O.interactions[0, s]
    assert I.isReal and I.phys.kno == 0 and I.phys.normalForce.norm() == 0
    assert O.bodies[s].state.vel.norm() == 0
