# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Clumps: a clump's dofs are its own mass and principal inertia; its members' contacts
act on them through the lever arm to the clump's centre - in Ip2's damping calibration, in DepthTimeStepper
and in the exact reference yade_nsd.stability. A body whose translations are blocked is a wall."""
import math
import random

import pytest

from yade_nsd import analytic, measure, scenes  # imports yade: run through scripts/run-tests

R = 0.5e-3
MAT = scenes.Material(1e7, 0.3, 2500.0, friction=0.5)


def clump_bed(yade, nx=3, layers=2, en=0.5):
    """nx x nx x layers clumps, 2-sphere dumbbells and 4-sphere tetrahedra alternately, settled on a floor
    in a box of walls (numerical damping for the settling only, then off, velocities zeroed)."""
    O, utils = yade.O, yade.utils
    pmat = O.materials.append(MAT.frictmat("particles"))
    side = 4 * R * nx
    scenes._box_walls((0, 0, 0), (side, side, 0), [0, 1], pmat)
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=pmat))
    rnd = random.Random(5)
    k = 0
    for layer in range(layers):
        for i in range(nx):
            for j in range(nx):
                c = (2 * R + 4 * R * i, 2 * R + 4 * R * j, 2 * R + 4.5 * R * layer)
                if k % 2 == 0:  # overlapping members 1.2 R apart
                    members = [utils.sphere((c[0] - 0.6 * R, c[1], c[2]), R, material=pmat),
                               utils.sphere((c[0] + 0.6 * R, c[1], c[2]), R, material=pmat)]
                else:
                    d, r = 0.7 * R, 0.8 * R
                    members = [utils.sphere((c[0] + d * sx, c[1] + d * sy, c[2] + d * sz), r, material=pmat)
                               for sx, sy, sz in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))]
                cid = O.bodies.appendClumped(members)[0]
                O.bodies[cid].state.angVel = tuple(50 * (rnd.random() - 0.5) for _ in range(3))
                k += 1
    O.engines = scenes.engines(*scenes.law_functors("nsd", en=en), gravity=(0, 0, -9.81), damping=0.4)
    O.dt = 0.1 * analytic.rayleigh_time(0.8 * R, MAT.young, MAT.poisson, MAT.density)
    measure.settle_still(1e-7, 100)
    O.engines[-1].damping = 0.0
    for b in O.bodies:
        if b.dynamic:
            b.state.vel = b.state.angVel = (0, 0, 0)
    O.step()  # contacts at rest: their dashpots and kn as the law keeps them
    return [b.id for b in O.bodies if b.isClump]


_BUILT = []


@pytest.fixture
def bed(yade):
    """The settled clump bed (built once per session, restored from memory: O.reset keeps O.saveTmp's)."""
    if not _BUILT:
        clump_bed(yade)
        yade.O.saveTmp("clump_bed")
        _BUILT.append(True)
    yade.O.loadTmp("clump_bed")
    return [b.id for b in yade.O.bodies if b.isClump]


def exact_limit(yade):
    from yade_nsd import stability
    return stability.scene_critical_dt(yade.O)


@pytest.mark.slow
def test_stability_reference_uses_clump_dofs(bed, yade):
    """The reference's dofs are the clumps' (members have none), with rotations (off-centre normal forces),
    and clumps' masses and principal inertias."""
    from yade_nsd import stability
    sm = stability.scene_matrices(yade.O)
    bodies = {b for b, _ in sm.dofs}
    assert bodies <= set(bed) and len(bodies) == len(bed)
    assert {c for _, c in sm.dofs} == {"x", "y", "z", "rx", "ry", "rz"}
    m = sm.M.diagonal()
    for (b, c), mi in zip(sm.dofs, m):
        st = yade.O.bodies[b].state
        assert mi == (st.mass if c in "xyz" else st.inertia["rx ry rz".split().index(c)])


def test_stepper_limit_equals_exact_limit_of_clump_bed(bed, yade):
    """DepthTimeStepper's damped spectral limit on the settled bed equals the exact limit (clump dofs,
    inertia principal in each clump's frame) within 1 %."""
    O = yade.O
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, nCollision=0))
    O.run(40, True)
    exact = exact_limit(yade)
    assert ts.rotations and ts.governing.startswith("spectral"), ts.governing
    assert O.dt / ts.safety == pytest.approx(exact, rel=0.01)


def run_kicked(yade, dt, steps, speed=1e-9):
    """Kick the clumps (random velocities), run at a fixed dt, return (kinetic energy put in, largest seen)."""
    O = yade.O
    O.dynDt = False
    O.dt = dt
    k0 = scenes_kick(yade, speed)
    worst = k0
    for _ in range(steps // 50):
        O.run(50, True)
        kin = measure.kinetic_energy(rotational=True)
        worst = max(worst, kin) if math.isfinite(kin) else math.inf
        if worst > 1e6 * k0:
            break
    return k0, worst


def scenes_kick(yade, speed):
    rnd = random.Random(7)
    for b in yade.O.bodies:
        if b.isClump:
            b.state.vel = tuple(speed * (2 * rnd.random() - 1) for _ in range(3))
            b.state.angVel = tuple(speed / R * (2 * rnd.random() - 1) for _ in range(3))
    return measure.kinetic_energy(rotational=True)


def test_clump_bed_stable_below_exact_limit_and_grows_above(bed, yade):
    """The exact limit is the leapfrog's: 3 % below it a kicked clump bed stays bounded for 3000 steps,
    3 % above it the kick grows by many orders of magnitude within 500 steps (until the oscillation opens the
    least loaded contact of the unstable mode, overlap ~1e-7 m, whose nonlinearity then bounds it: hence a
    kick far smaller than that)."""
    exact = exact_limit(yade)
    k0, worst = run_kicked(yade, 0.97 * exact, 3000)
    assert worst < 3 * k0
    yade.O.loadTmp("clump_bed")
    k0, worst = run_kicked(yade, 1.03 * exact, 500)
    assert worst > 1e6 * k0


def drop_on_wall(yade, members, v=0.1, en=0.5):
    """Bodies (a list of sphere (centre, radius) pairs, clumped if more than one) moving down at v onto a
    floor wall, no gravity, at a fine fixed step; returns (speed after / speed before, the clump's id)."""
    O, utils = yade.O, yade.utils
    mat = O.materials.append(scenes.Material(1e7, 0.3, 2500.0).frictmat())
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=mat))
    spheres = [utils.sphere(c, r, material=mat) for c, r in members]
    bid = O.bodies.appendClumped(spheres)[0] if len(spheres) > 1 else O.bodies.append(spheres[0])
    O.bodies[bid].state.vel = (0, 0, -v)
    O.engines = scenes.engines(*scenes.law_functors("nsd", en=en), gravity=(0, 0, 0))
    m = O.bodies[bid].state.mass
    Kn = analytic.sphere_pair_kn(2 * R, 1e7, 0.3)  # flat wall: R_r = R, as a pair of radius 2 R
    O.dt = analytic.collision_time(Kn, m, v) / 400
    touched = False
    for _ in range(100000):
        O.step()
        real = [I for I in O.interactions if I.isReal]
        touched = touched or bool(real)
        if touched and not real:
            break
    assert touched and not real
    return O.bodies[bid].state.vel[2] / v, bid


def test_clump_hitting_a_wall_realises_en(yade):
    """A dumbbell falling along its axis hits the wall with one member: a 1-dof collision of the clump's
    mass (the normal through its centre). Ip2 calibrates eta with that mass, so the clump rebounds with en;
    the member's mass (half of it) would give e = 0.60 instead of 0.5 (yade_nsd.restitution, Pi/sqrt(2))."""
    e, bid = drop_on_wall(yade, [((0, 0, 1.01 * R), R), ((0, 0, 2.21 * R), R)])
    assert yade.O.bodies[bid].isClump
    assert e == pytest.approx(0.5, rel=0.01)
    assert yade.O.bodies[bid].state.angVel.norm() < 1e-9 * 0.1 / R  # nothing turned it


def test_single_sphere_on_wall_realises_en(yade):
    """The same drop with one sphere (the calibration's reference case) realises en."""
    e, _ = drop_on_wall(yade, [((0, 0, 1.01 * R), R)])
    assert e == pytest.approx(0.5, rel=0.01)


def test_body_with_blocked_translations_is_a_wall(yade):
    """A sphere hits a dynamic sphere whose three translations are blocked: NewtonIntegrator never moves it,
    so the pair collides as with a wall (m_r = the free sphere's mass) and the free one rebounds with en
    (m_r = m/2 would give e = 0.60)."""
    O, utils = yade.O, yade.utils
    mat = O.materials.append(scenes.Material(1e7, 0.3, 2500.0).frictmat())
    fixed = utils.sphere((0, 0, 0), R, material=mat)
    fixed.state.blockedDOFs = "xyz"
    ball = utils.sphere((0, 0, 2.01 * R), R, material=mat)
    v = 0.1
    ball.state.vel = (0, 0, -v)
    O.bodies.append([fixed, ball])
    assert fixed.dynamic
    O.engines = scenes.engines(*scenes.law_functors("nsd", en=0.5), gravity=(0, 0, 0))
    Kn = analytic.sphere_pair_kn(R, 1e7, 0.3)
    O.dt = analytic.collision_time(Kn, ball.state.mass, v) / 400
    for _ in range(100000):
        O.step()
        if ball.state.vel[2] > 0 and not any(I.isReal for I in O.interactions):
            break
    assert ball.state.vel[2] / v == pytest.approx(0.5, rel=0.01)
