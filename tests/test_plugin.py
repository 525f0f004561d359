# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The plugin's classes behave like YADE's own: help(), class hierarchy, engines, save/load."""
import math

import pytest


def test_classes_registered_like_builtin(yade):
    import yade.system
    assert "Ip2_FrictMat_FrictMat_NSDPhys" in yade.system.childClasses("IPhysFunctor")
    assert "Law2_ScGeom_NSDPhys_NSD" in yade.system.childClasses("LawFunctor")
    assert yade.O.isChildClassOf("NSDPhys", "FrictPhys")
    assert "nonlinear spring-dashpot" in yade.wrapper.Law2_ScGeom_NSDPhys_NSD.__doc__.lower()
    assert "restitution" in yade.wrapper.Ip2_FrictMat_FrictMat_NSDPhys.__doc__


def test_attributes_survive_save_load(yade, tmp_path):
    from yade_nsd import scenes
    scenes.column_1d(3, en=0.3, xi=0.5, vRef=0.7)
    f = str(tmp_path / "s.yade")
    yade.O.save(f)
    yade.O.reset()
    yade.O.load(f)
    ip2 = yade.O.engines[2].physDispatcher.functors[0]
    assert type(ip2).__name__ == "Ip2_FrictMat_FrictMat_NSDPhys"
    assert (ip2.en(0, 0), ip2.xi, ip2.vRef) == (0.3, 0.5, 0.7)


def test_running_scene_continues_identically_after_save_load(yade, tmp_path):
    """Mid-collision state (contacts, NSDPhys, shear springs) is saved: continuing after O.load reaches the
    same state as continuing without it."""
    from yade_nsd import scenes
    scenes.column_1d(12, en=0.4, material=scenes.Material(friction=0.4))
    O = yade.O
    for b in O.bodies:  # let the spheres (not the floor) move sideways and spin so that friction works
        if b.id > 0:
            b.state.blockedDOFs = ""
    O.bodies[5].state.vel = (0.01, 0.0, 0.02)
    O.bodies[5].state.angVel = (0, 30.0, 0)
    O.run(300, True)
    f = str(tmp_path / "run.yade.bz2")
    O.save(f)
    O.run(500, True)
    ref = [(b.state.pos, b.state.vel, b.state.angVel) for b in O.bodies]
    assert any(i.phys.shearForce.norm() > 0 for i in O.interactions)
    O.load(f)
    assert O.iter == 300
    O.run(500, True)
    for b, (p, v, w) in zip(O.bodies, ref):
        assert (b.state.pos - p).norm() <= 1e-12 * max(1.0, p.norm())
        assert (b.state.vel - v).norm() <= 1e-9 * max(1e-6, v.norm())
        assert (b.state.angVel - w).norm() <= 1e-9 * max(1e-3, w.norm())
