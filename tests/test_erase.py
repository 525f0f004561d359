# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Erasing bodies the stepper has seen: a collision in progress, part of a bed, a factory's outflow through a
DomainLimiter. The stepper keeps ids from one step to the next (collisions held, contacts read by the loop, the
law's impacts, the kick correction's bodies); an erased body must leave no dangling id - YADE kept running, the
step finite and positive."""
import math

import pytest

from yade_nsd import scenes
from yade_nsd.study import startup


def stepper_at(yade, placement, **kw):
    ts = yade.wrapper.DepthTimeStepper(**kw)
    yade.O.engines = startup.insert(list(yade.O.engines), ts, placement)
    yade.O.dynDt = True
    return ts


def assert_running(yade, ts, steps=50):
    yade.O.run(steps, True)
    assert math.isfinite(yade.O.dt) and yade.O.dt > 0
    assert ts.contactError == ""


@pytest.mark.parametrize("law", ["nsd", "hm"])
@pytest.mark.parametrize("collect", [True, False])
@pytest.mark.parametrize("placement", ["before", "after"])
def test_erasing_a_body_in_a_collision(yade, law, collect, placement):
    """A 2 m/s binary collision held by the stepper (collisionSource 'contact'): one sphere erased mid-contact."""
    O = yade.O
    ids = scenes.binary_collision(2.0, law=scenes.law_functors(law, en=0.5))
    ts = stepper_at(yade, placement, collect=collect, collisionTolerance=0.01)
    while ts.collisionSource != "contact" and O.iter < 10**5:
        O.step()
    assert ts.collisionSource == "contact", "the collision never became the stepper's own"
    O.bodies.erase(ids[1])
    assert_running(yade, ts)


@pytest.mark.parametrize("law", ["nsd", "hm"])
@pytest.mark.parametrize("collect", [True, False])
def test_erasing_part_of_a_loading_bed(yade, law, collect):
    """A just-touching lattice loading under gravity (impacts everywhere), then 40 of its spheres erased."""
    O = yade.O
    startup.build("ortho", "walls", "before", law)
    ts = next(e for e in O.engines if type(e).__name__ == "DepthTimeStepper")
    ts.collect = collect
    O.run(300, True)
    spheres = [b.id for b in O.bodies if isinstance(b.shape, yade.wrapper.Sphere)]
    for i in spheres[::max(1, len(spheres) // 40)][:40]:
        O.bodies.erase(i)
    assert_running(yade, ts, 200)


@pytest.mark.parametrize("law", ["nsd", "hm"])
@pytest.mark.parametrize("collect", [True, False])
def test_a_factory_and_a_domain_limiter(yade, law, collect):
    """YADE's inlet example shrunk: a BoxFactory shoots spheres at 20 m/s onto a facet floor, a DomainLimiter
    erases those that leave the domain every 20 steps, the stepper before the loop."""
    from yade import geom
    from yade.wrapper import (BoxFactory, Bo1_Facet_Aabb, Bo1_Sphere_Aabb, DomainLimiter, ForceResetter, FrictMat,
                              Ig2_Facet_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
                              InteractionLoop, NewtonIntegrator)
    O = yade.O
    shots = O.materials.append(FrictMat(young=5e8, density=6000, poisson=0.2, label="shots"))
    steel = O.materials.append(FrictMat(young=2e9, density=7800, poisson=0.3, label="steel"))
    O.bodies.append(geom.facetBox(center=(0, 0, 0), extents=(6e-3, 6e-3, 0), wallMask=32, material=steel))
    ip2, law2 = scenes.law_functors(law, en=0.4)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()], verletDist=0.05 * 0.29e-3),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [ip2], [law2]),
                 NewtonIntegrator(damping=0, gravity=(0, 0, -9.81)),
                 BoxFactory(maxParticles=400, extents=(2e-3, 2e-3, 2e-3), center=(0, -2e-3, 3e-3), rMin=0.28e-3, rMax=0.29e-3,
                            vMin=20, vMax=20, vAngle=0, massFlowRate=0.2, normal=(0, 1.5, -1), materialId=shots, label="factory"),
                 DomainLimiter(lo=(-6e-3, -6e-3, -1e-3), hi=(6e-3, 6e-3, 8e-3), iterPeriod=20)]
    limiter = O.engines[-1]
    O.dt = 1e-8
    ts = stepper_at(yade, "before", collect=collect)
    O.run(3000, True)
    assert limiter.nDeleted > 0, "the limiter erased nothing: the test would not test erasing"
    assert math.isfinite(O.dt) and O.dt > 0


G = 9.81


def resting_column(yade, law, floor, placement, collect):
    """Three spheres in a column (scenes.column_1d: x, y and rotations blocked) settled on a floor - the builder's
    Wall, or two facets in its place - and a side wall that touches nothing; the stepper at a placement.
    Returns (floor ids, side wall id, sphere ids bottom first)."""
    O = yade.O
    ids = scenes.column_1d(3, en=0.5, law=scenes.law_functors(law, en=0.5), g=G)
    floors = [0]
    if floor == "facet":
        O.bodies.erase(0)  # before any step: nothing has seen it
        mat = O.bodies[ids[0]].material
        a = 2e-3
        floors = O.bodies.append([yade.utils.facet([(-a, -a, 0), (a, -a, 0), (a, a, 0)], material=mat),
                                  yade.utils.facet([(-a, -a, 0), (a, a, 0), (-a, a, 0)], material=mat)])
        O.engines = scenes.engines(*scenes.law_functors(law, en=0.5), gravity=(0, 0, -G), facets=True)
    side = O.bodies.append(yade.utils.wall(10e-3, axis=0, sense=-1, material=O.bodies[ids[0]].material))
    ts = stepper_at(yade, placement, collect=collect)
    O.run(2000, True)
    touching = [i.id2 if i.id1 in floors else i.id1 for f in floors for i in O.bodies[f].intrs() if i.isReal]
    assert ids[0] in touching, "the column does not rest on its floor: the test would not erase a loaded body"
    assert not O.bodies[side].intrs(), "the side wall touches something"
    return floors, side, ids, ts


def momentum_z(yade, ids):
    return sum(yade.O.bodies[i].state.mass * yade.O.bodies[i].state.vel[2] for i in ids)


@pytest.mark.slow
@pytest.mark.parametrize("law", ["nsd", "hm"])
@pytest.mark.parametrize("collect", [True, False])
@pytest.mark.parametrize("placement", ["before", "after", "newton"])
@pytest.mark.parametrize("floor", ["wall", "facet"])
def test_erasing_the_floor_a_column_rests_on(yade, law, collect, placement, floor):
    """The floor erased under a settled column (a wall or facets: bodies the collision criterion's table holds, whose
    last owner was O.bodies - the table releasing one in the simulation thread aborted YADE, with any placement):
    the scene keeps running and the column falls freely - its momentum changes by exactly -M g t (gravity is the
    only external force left: the contacts between the spheres cancel), its bottom sphere at least as much as free
    fall from rest (its floor contact's spring pushes it on)."""
    O = yade.O
    floors, side, ids, ts = resting_column(yade, law, floor, placement, collect)
    mass = sum(O.bodies[i].state.mass for i in ids)
    p0, t0, dt0, z0 = momentum_z(yade, ids), O.time, O.dt, O.bodies[ids[0]].state.pos[2]
    for f in floors:
        O.bodies.erase(f)
    assert_running(yade, ts, 300)
    # the time NewtonIntegrator integrated over: O.time advances by the step set in the same step, which after
    # NewtonIntegrator is the next step's
    t = O.time - t0 - (O.dt - dt0 if placement == "newton" else 0)
    assert momentum_z(yade, ids) - p0 == pytest.approx(-mass * G * t, rel=1e-6)
    assert z0 - O.bodies[ids[0]].state.pos[2] > 0.99 * G * t * t / 2
    assert not any(i.isReal for i in O.interactions if i.id1 in floors or i.id2 in floors)


@pytest.mark.parametrize("law", ["nsd", "hm"])
@pytest.mark.parametrize("collect", [True, False])
@pytest.mark.parametrize("placement", ["before", "after", "newton"])
def test_erasing_a_wall_without_contacts(yade, law, collect, placement):
    """A side wall that touches nothing erased: the scene keeps running, the column still rests on its floor."""
    O = yade.O
    floors, side, ids, ts = resting_column(yade, law, "wall", placement, collect)
    mass = sum(O.bodies[i].state.mass for i in ids)
    O.bodies.erase(side)
    assert_running(yade, ts, 300)
    assert O.bodies[0].intrs(), "the column left its floor"
    # at rest: far below the momentum a free fall would have reached over that time
    assert abs(momentum_z(yade, ids)) < 0.05 * mass * G * 300 * O.dt


@pytest.mark.parametrize("law", ["nsd", "hm"])
def test_replacing_a_shape(yade, law):
    """A sphere's shape replaced between runs (the old one's last owner was the body): the table releases the old
    shape without destroying it in the simulation thread, and reads the new one - the column keeps resting."""
    O = yade.O
    floors, side, ids, ts = resting_column(yade, law, "wall", "before", True)
    top = O.bodies[ids[-1]]
    top.shape = yade.wrapper.Sphere(radius=top.shape.radius)
    del top
    assert_running(yade, ts, 300)
    assert O.bodies[0].intrs(), "the column left its floor"
