# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Friction is computed only when the scene calls for it; energies are reported with O.trackEnergy."""
import math

import pytest

from yade_nsd import measure  # imports yade: run through scripts/run-tests


def bed(yade, friction, n=4):
    """A small 3-D stack: square layers, each shifted into the hollows of the one below and overlapping it
    slightly, so that inclined contacts push the spheres apart and sideways from the first step."""
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    O.reset()
    mat = O.materials.append(scenes.Material(friction=friction).frictmat())
    R = 0.5e-3
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=mat))
    for axis in (0, 1):  # side walls keep the stack dense
        O.bodies.append([utils.wall(-R, axis=axis, sense=1, material=mat), utils.wall(2 * R * n, axis=axis, sense=-1, material=mat)])
    for i in range(n):
        for j in range(n):
            for k in range(n):
                x = 2 * R * i + R * (k % 2)
                y = 2 * R * j + R * (k % 2)
                O.bodies.append(utils.sphere((x, y, R * (1 + 1.4085 * k)), R, material=mat))
    ip2, law2 = scenes.nsd_functors(en=0.5)
    O.engines = scenes.engines(ip2, law2)
    O.dt = 0.1 * utils.PWaveTimeStep()
    O.run(2000, True)
    return O


def test_frictionless_scene_has_exactly_zero_shear(yade):
    O = bed(yade, friction=0.0)
    contacts = [i for i in O.interactions if i.isReal]
    assert len(contacts) > 50
    assert all(i.phys.shearForce == yade.Vector3(0, 0, 0) and i.phys.ks == 0 for i in contacts)
    assert all(b.state.angVel == yade.Vector3(0, 0, 0) for b in O.bodies)
    assert max(b.state.vel.norm() for b in O.bodies) > 1e-4  # the bed did move: something was computed


def test_frictional_scene_obeys_coulomb(yade):
    O = bed(yade, friction=0.5)
    contacts = [i for i in O.interactions if i.isReal]
    fs = [i.phys.shearForce.norm() for i in contacts]
    assert max(fs) > 0  # friction does act here, so the test above could fail
    tan = math.tan(0.5)
    for i, f in zip(contacts, fs):
        assert f <= tan * i.phys.normalForce.norm() * (1 + 1e-9)
        assert i.phys.ks == pytest.approx(i.phys.kso * math.sqrt(i.geom.penetrationDepth), rel=1e-12)



@pytest.mark.parametrize("en", [1.0, 0.3])
def test_energy_balance_of_a_collision(yade, en):
    from yade_nsd import measure, scenes
    ids = scenes.binary_collision(0.5, en=en)
    O = yade.O
    O.trackEnergy = True
    k0 = measure.kinetic_energy()
    # at maximum compression the elastic energy holds what the kinetic energy lost minus the dissipation
    while not (O.interactions.has(*ids) and O.interactions[ids[0], ids[1]].isReal):
        O.step()
    while (O.bodies[0].state.vel - O.bodies[1].state.vel)[0] > 0:
        O.step()
    E = O.energy
    assert E["elastPotential"] > 0.5 * k0 * en**2
    assert measure.kinetic_energy() + E["elastPotential"] + (E["viscDissip"] if "viscDissip" in E.keys() else 0.0) == pytest.approx(k0, rel=2e-3)
    e, _ = measure.collision(ids)
    k1 = measure.kinetic_energy()
    assert k1 == pytest.approx(en**2 * k0, rel=2e-3)
    if en < 1:
        assert E["viscDissip"] == pytest.approx(k0 - k1, rel=5e-3)
    else:
        assert "viscDissip" not in E.keys()  # no damping term without damping
