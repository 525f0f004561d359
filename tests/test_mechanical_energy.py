# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""verdict.mechanical_energy, the leapfrog's own energy 1/2 m v(-).v(+) + U(x) of a step, read from the state: what
the start-up matrix and the time-to-solution benchmark judge a Hertz-Mindlin scene's energy by (that law's dissipation
counters over-count at coarse steps). Against what the leapfrog conserves exactly, and against a collision that
does create energy."""
import math

import pytest

G = 9.81


def fall(yade, steps, dt_of):
    """One sphere in free flight, NewtonIntegrator without damping, the step set by a PyRunner before it from
    dt_of(iter) (as a time stepper sets it); returns (mechanical energy change, tracker's total change, drop)."""
    import builtins

    from yade import utils
    from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner
    from yade_nsd import verdict
    O = yade.O
    O.bodies.append(utils.sphere((0, 0, 0), 0.01))
    builtins.yade_nsd_dt_of = lambda: setattr(O, "dt", dt_of(O.iter))
    O.engines = [ForceResetter(), PyRunner(command="yade_nsd_dt_of()", iterPeriod=1),
                 NewtonIntegrator(gravity=(0, 0, -G), damping=0)]
    O.trackEnergy, O.dt = True, dt_of(0)
    before = verdict.motion()
    O.step()
    e0, t0 = verdict.mechanical_energy(before), O.energy.total()
    for _ in range(steps):
        before = verdict.motion()
        O.step()
    b = O.bodies[0].state
    drop = -b.mass * G * b.pos[2]
    del builtins.yade_nsd_dt_of
    return verdict.mechanical_energy(before) - e0, O.energy.total() - t0, drop


def test_a_free_flight_at_a_fixed_step_keeps_it_exactly_where_the_tracker_drifts(yade):
    """v(+) = v(-) - g dt, z += v(+) dt conserve 1/2 m v(-) v(+) + m g z to rounding; the tracker's kinetic energy
    at the half step plus its gravWork (m g.v(-) dt) drifts by 1/2 m g^2 dt^2 a step: 1/(2N) of the drop."""
    N = 2000
    de, dtrack, drop = fall(yade, N, lambda i: 1e-3)
    assert abs(de) < 1e-10 * drop, de / drop
    assert dtrack / drop == pytest.approx(-1 / (N + 2), rel=0.01)  # the failing side of the tracker, independently


def test_an_elastic_collision_at_a_coarse_step_shows_as_a_rise(yade):
    """The energy created by a collision resolved in three or four steps (a linear spring, onset and release between
    steps: the rebound faster than the approach at some onset phases) is a rise of the mechanical energy by what
    the rebound's speed says."""
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
                              InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                              NewtonIntegrator)
    from yade_nsd import verdict
    O = yade.O
    R, E, v0 = 0.01, 1e7, 1.0
    best = None
    for phase in [i / 10 for i in range(10)]:
        O.reset()
        mat = O.materials.append(FrictMat(young=E, poisson=0.3, density=2600, frictionAngle=0))
        b = utils.sphere((0, 0, 0), R, material=mat)
        O.bodies.append([utils.sphere((0, 0, 0), R, material=mat, fixed=True), b])
        s = O.bodies[1].state
        k = E * R  # FrictPhys kn of two equal spheres: 2 E R E R / (E R + E R)
        tc = math.pi * math.sqrt(s.mass / k)
        O.dt = 0.3 * tc
        s.pos, s.vel = (2 * R + (2 + phase) * v0 * O.dt, 0, 0), (-v0, 0, 0)
        O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                     InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                     [Law2_ScGeom_FrictPhys_CundallStrack()]),
                     NewtonIntegrator(gravity=(0, 0, 0), damping=0)]
        before = verdict.motion()
        O.step()
        e0 = verdict.mechanical_energy(before)
        for _ in range(20):
            before = verdict.motion()
            O.step()
        v1 = s.vel.norm()
        if best is None or v1 > best[0]:
            best = (v1, verdict.mechanical_energy(before) - e0, 0.5 * s.mass * (v1 ** 2 - v0 ** 2))
    v1, rise, want = best
    assert v1 > 1.05 * v0  # the collision created energy
    assert rise == pytest.approx(want, rel=1e-9)
