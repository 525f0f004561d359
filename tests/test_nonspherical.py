# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Moving non-spherical bodies: a box or facet is pushed at the contact point (torque
(cp - pos) x F), its spin enters the approach rate, and DepthTimeStepper and yade_nsd.stability see its
rotations with its inertia principal in its own frame."""
import math

import numpy as np
import pytest

from yade_nsd import analytic, measure, scenes  # imports yade: run through scripts/run-tests

R = 0.5e-3
E, NU, RHO = 1e7, 0.3, 2500.0


def engines(yade, en=0.5, gravity=(0, 0, 0), damping=0.0):
    w = yade.wrapper
    ip2, law2 = scenes.law_functors("nsd", en=en)
    return [w.ForceResetter(),
            w.InsertionSortCollider([w.Bo1_Sphere_Aabb(), w.Bo1_Wall_Aabb(), w.Bo1_Box_Aabb(), w.Bo1_Facet_Aabb()]),
            w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Wall_Sphere_ScGeom(hertzian=True),
                               w.Ig2_Box_Sphere_ScGeom(), w.Ig2_Facet_Sphere_ScGeom()], [ip2], [law2]),
            w.NewtonIntegrator(gravity=gravity, damping=damping, label="newton")]


def dynamic_facet(yade, mat, z):
    """A square-ish triangle at height z, dynamic, with the mass and inertia of a thin plate."""
    f = yade.utils.facet(((-4 * R, -4 * R, z), (4 * R, -4 * R, z), (0, 4 * R, z)), material=mat, fixed=False)
    f.state.mass = 1e-6
    f.state.inertia = (1e-12, 2e-12, 3e-12)
    return f


def off_centre_hit(yade, kind, spin=(0, 0, 0)):
    """A sphere touching a dynamic box/facet below it 1.5 R off its centre (frictionless), moving down
    at 0.05 m/s; one step. Returns (body, sphere, interaction)."""
    O = yade.O
    mat = O.materials.append(scenes.Material(E, NU, RHO).frictmat())
    if kind == "box":
        body = yade.utils.box((0, 0, -R), (3 * R, 2 * R, R), material=mat, fixed=False)  # top face at z = 0
    else:
        body = dynamic_facet(yade, mat, 0.0)
    body.state.angVel = spin
    ball = yade.utils.sphere((1.5 * R, 0.5 * R, 0.99 * R), R, material=mat)
    ball.state.vel = (0, 0, -0.05)
    O.bodies.append([body, ball])
    O.engines = engines(yade)
    O.dt = 1e-7
    O.step()
    I = O.interactions[body.id, ball.id]
    assert I.isReal and I.geom.penetrationDepth > 0
    return body, ball, I


@pytest.mark.parametrize("kind", ["box", "facet"])
def test_off_centre_contact_torque(yade, kind):
    """The frictionless normal force on a non-spherical body acts at the contact point: its torque is
    (cp - pos) x F, not zero; the sphere's own torque stays (cp - pos) x F, which is ~0 for it."""
    O = yade.O
    body, ball, I = off_centre_hit(yade, kind)
    F = np.array(O.forces.f(body.id))
    T = np.array(O.forces.t(body.id))
    arm = np.array(I.geom.contactPoint) - np.array(body.state.pos)
    expected = np.cross(arm, F)
    assert np.linalg.norm(F) > 0 and np.linalg.norm(expected) > 0.5 * np.linalg.norm(arm) * np.linalg.norm(F)
    assert T == pytest.approx(expected, rel=1e-9, abs=1e-12 * np.linalg.norm(expected))
    Fb = np.array(O.forces.f(ball.id))
    assert Fb == pytest.approx(-F, rel=1e-12)
    assert np.linalg.norm(O.forces.t(ball.id)) <= 1e-9 * np.linalg.norm(expected)


def test_spin_of_a_box_enters_the_approach_rate(yade):
    """A box spinning under a sphere moves the contact point along the normal: the dashpot sees the normal
    relative velocity at the contact point, vel + angVel x (cp - pos) of each body."""
    import _nsd_kernels as k
    spin = np.array([0, -200.0, 0])
    body, ball, I = off_centre_hit(yade, "box", spin=tuple(spin))
    assert I.id1 == body.id  # the normal points from the box to the sphere
    cp = np.array(I.geom.contactPoint)
    n = np.array(I.geom.normal)
    # the velocities and positions the law saw (set before the step; the step moved them after the law)
    v1 = np.cross(spin, cp - np.array([0, 0, -R]))
    v2 = np.array([0, 0, -0.05])
    ddot = float(n @ (v1 - v2))
    spinless = float(n @ -v2)
    assert ddot > 2 * spinless > 0  # the spin matters here: the contact point rises into the sphere
    d = I.geom.penetrationDepth
    total, _, _, _ = k.normalForce(d, ddot, I.phys.kno, I.phys.etan, I.phys.xi)
    assert I.phys.etan > 0
    assert np.linalg.norm(I.phys.normalForce) == pytest.approx(total, rel=1e-9)


def box_on_spheres(yade, angle=0.4, friction=0.0):
    """A box (extents 2.5 R x 2 R x 0.5 R, turned by angle about z: its principal axes are not the global
    ones) resting on four spheres on a floor wall, settled under gravity, at rest."""
    O, utils = yade.O, yade.utils
    mat = O.materials.append(scenes.Material(E, NU, RHO, friction=friction).frictmat())
    # a light box: its own modes (rocking on the spheres, about axes that mix its principal ones) are the stiffest
    light = O.materials.append(scenes.Material(E, NU, RHO / 25, friction=friction).frictmat())
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=mat))
    for sx in (-1, 1):
        for sy in (-1, 1):
            O.bodies.append(utils.sphere((1.4 * R * sx, 1.1 * R * sy, R), R, material=mat))
    box = utils.box((0, 0, 2.5 * R), (2.5 * R, 2 * R, 0.5 * R), orientation=yade.Quaternion((0, 0, 1), angle),
                    material=light, fixed=False)
    O.bodies.append(box)
    O.engines = engines(yade, gravity=(0, 0, -9.81), damping=0.4)
    O.dt = 0.1 * analytic.rayleigh_time(R, E, NU, RHO)
    for _ in range(40):
        O.run(500, True)
    O.engines[-1].damping = 0.0
    for b in O.bodies:
        if b.dynamic:
            b.state.vel = b.state.angVel = (0, 0, 0)
    O.step()
    return box


@pytest.mark.slow
@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_stepper_limit_with_a_moving_box_equals_exact(yade, friction):
    """A dynamic aspherical box turned about z on four spheres: DepthTimeStepper's limit equals the exact one
    (the box's rotations about its principal axes; off-centre normal forces bring rotations in even without
    friction) within 1 %."""
    from yade_nsd import stability
    O = yade.O
    box = box_on_spheres(yade, friction=friction)
    assert box.aspherical and len({round(x / box.state.inertia[0], 6) for x in box.state.inertia}) == 3
    assert sum(1 for I in O.interactions if I.isReal and box.id in (I.id1, I.id2)) == 4
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, nCollision=0, maxSweeps=200))
    O.run(40, True)
    exact = stability.scene_critical_dt(O)
    assert ts.rotations and ts.governing.startswith("spectral"), ts.governing
    assert O.dt / ts.safety == pytest.approx(exact, rel=0.01)
    # and the exact limit is the leapfrog's: a small kick stays bounded 3 % below it, grows 3 % above it
    O.saveTmp("box")
    assert kicked_growth(yade, box, 0.97 * exact) < 3
    O.loadTmp("box")
    assert not kicked_growth(yade, box, 1.03 * exact) < 1e3


def kicked_growth(yade, box, dt, steps=600):
    """Largest kinetic energy over the kick's when the box is kicked and the scene run at a fixed dt."""
    O = yade.O
    O.dynDt = False
    O.dt = dt
    box = O.bodies[box.id]
    box.state.vel = (1e-6, -2e-6, 1e-6)
    box.state.angVel = (1e-3, 2e-3, -1e-3)
    k0 = measure.kinetic_energy(rotational=True)
    worst = k0
    for _ in range(steps // 50):
        O.run(50, True)
        kin = measure.kinetic_energy(rotational=True)
        worst = max(worst, kin) if math.isfinite(kin) else math.inf
    return worst / k0
