# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Bad input gives a Python exception naming the attribute: no crash, no NaN."""
import math

import pytest


@pytest.mark.parametrize("kw,name", [
    (dict(young=0.0), "young"), (dict(young=-1e7), "young"), (dict(poisson=0.5), "poisson"),
    (dict(poisson=-1.0), "poisson"), (dict(density=0.0), "density"), (dict(young=float("nan")), "young")])
def test_material_checked_by_builders(yade, kw, name):
    from yade_nsd import scenes
    with pytest.raises(ValueError, match=name):
        scenes.Material(**kw)


@pytest.mark.parametrize("kw,name", [(dict(en=0.0), "en"), (dict(en=1.2), "en"), (dict(xi=-0.1), "xi"),
                                     (dict(xi=1.01), "xi"), (dict(radius=0.0), "radius"), (dict(radius=-1e-3), "radius"),
                                     (dict(vRef=0.0), "vRef")])
def test_column_arguments_checked(yade, kw, name):
    from yade_nsd import scenes
    with pytest.raises(ValueError, match=name):
        scenes.column_1d(5, **kw)


@pytest.mark.parametrize("kw,name", [(dict(en=0.0), "en"), (dict(en=1.5), "en"), (dict(en=-0.2), "en"),
                                     (dict(xi=-0.5), "xi"), (dict(xi=2.0), "xi"), (dict(vRef=0.0), "vRef"),
                                     (dict(vRef=float("inf")), "vRef")])
def test_ip2_attributes_validated_in_cpp(yade, kw, name):
    with pytest.raises(ValueError, match=name):
        yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys(**kw)
    ip2 = yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys()
    with pytest.raises(ValueError, match=name):
        setattr(ip2, *next(iter(kw.items())))


def raw_pair(yade, young=1e7, poisson=0.3, radius=0.5e-3, frictionAngle=0.0):
    """Two touching spheres built with plain YADE calls, bypassing the project's builders."""
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    O.reset()
    mat = O.materials.append(yade.wrapper.FrictMat(young=young, poisson=poisson, density=2500, frictionAngle=frictionAngle))
    O.bodies.append([utils.sphere((0, 0, 0), 0.5e-3, material=mat), utils.sphere((0.99e-3, 0, 0), radius, material=mat)])
    O.engines = scenes.engines(yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys(en=0.5), yade.wrapper.Law2_ScGeom_NSDPhys_NSD())
    O.dt = 1e-7
    return O


@pytest.mark.parametrize("kw,name", [(dict(young=-1e7), "young"), (dict(poisson=0.7), "poisson"),
                                     (dict(radius=-0.5e-3), "radius")])
def test_bad_material_in_plain_yade_scene_raises_outside_the_loop(yade, kw, name):
    """Creating the contact explicitly (no OpenMP loop around) raises ValueError naming the attribute."""
    O = raw_pair(yade, **kw)
    with pytest.raises(ValueError, match=name):
        yade.utils.createInteraction(0, 1)


BAD_MATERIALS = [(dict(young=-1e7), "young"), (dict(poisson=0.7), "poisson"), (dict(frictionAngle=-0.3), "frictionAngle"),
                 (dict(frictionAngle=math.pi / 2), "frictionAngle"), (dict(frictionAngle=float("nan")), "frictionAngle")]


@pytest.mark.parametrize("kw,name", BAD_MATERIALS[2:])
def test_bad_friction_angle_in_plain_yade_scene_raises_outside_the_loop(yade, kw, name):
    """tan(phi) < 0 would flip the shear force, tan(pi/2) is infinite: both are refused."""
    raw_pair(yade, **kw)
    with pytest.raises(ValueError, match=name):
        yade.utils.createInteraction(0, 1)


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("kw,name", BAD_MATERIALS)
def test_bad_material_inside_the_loop_raises_from_run(yade, kw, name, threads):
    """Inside InteractionLoop no exception may leave OpenMP: the error is recorded there and raised by
    O.run(n, True) at the start of the next step, before anything moves again; it names the attribute, and
    nothing became NaN."""
    O = raw_pair(yade, **kw)
    O.engines[2].ompThreads = threads
    with pytest.raises(RuntimeError, match=name):
        O.run(50, True)
    assert O.iter == 1
    ip2 = O.engines[2].physDispatcher.functors[0]
    assert name in ip2.inputError
    assert all(math.isfinite(c) for b in O.bodies for c in list(b.state.pos) + list(b.state.vel))
    assert [type(e).__name__ for e in O.engines][:3] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop"]
    O.run(5, True)  # reported once: the run can go on (the contact is inert)
    assert O.iter == 6


def test_bad_material_met_by_o_step_raises_at_the_next_step(yade):
    O = raw_pair(yade, young=-1e7)
    O.step()  # the step that meets it completes (nothing may leave the OpenMP loop) ...
    with pytest.raises(ValueError, match="young"):
        O.step()  # ... and the next one raises before anything moves
    assert O.iter == 1


@pytest.mark.parametrize("value", [-0.1, math.pi / 2, float("nan")])
def test_ip2_friction_angle_validated_in_cpp(yade, value):
    from yade.wrapper import MatchMaker
    with pytest.raises(ValueError, match="frictAngle"):
        yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys(frictAngle=MatchMaker(algo="val", val=value))
    with pytest.raises(ValueError, match="frictAngle"):
        yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys(frictAngle=MatchMaker(matches=[(0, 1, value)], algo="min"))
