# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Hertz-Mindlin acts with point forces at the steps a contact starts and ends in: at DepthTimeStepper's nCollision
(7 steps per collision time) a binary collision rebounds faster than its restitution at some onset phases (+0.7 %
elastic, +6 % at e = 0.5). Under a collisionTolerance the criterion gives its pairs and contacts at least the steps
of pkg/nsd/kernels/PointForceTable.hpp (yade_nsd.study.point_force), at which none over-restitutes by more than
0.5 %: the table against the dimensionless leapfrog it was built from, and YADE's Hertz-Mindlin under
DepthTimeStepper(collisionTolerance=0.01) at every onset phase, against the same collision at a fixed step of
t_c/nCollision (the failing side, which the default takes: docs/stepper.md, nCollision)."""
import pytest

from yade_nsd.study import point_force as P
from yade_nsd.study import validation as V


@pytest.mark.parametrize("xi", P.XI)
@pytest.mark.parametrize("en", [0.2, 0.5, 0.8, 1.0])
def test_the_table_holds_and_nCollision_alone_over_restitutes(yade, en, xi):
    import _nsd_kernels as K
    n = K.pointForceSteps(en, xi)
    for m in (n, n * 1.05, n * 1.3, n * 2):  # from the table's n on, whatever the step
        assert P.worst_over(m, en, xi) <= P.OVER * P.MARGIN, (en, xi, m)
    if (en, xi) != (0.2, 0.5):  # its damping lags enough to under-restitute at 7 steps
        assert P.worst_over(7.0, en, xi) > P.OVER, (en, xi)


def _fixed_n_fraction(imp, n):
    """The fixed step t_c(v)/n as a fraction of the Rayleigh time (t_c the elastic collision time at the impact)."""
    import _nsd_kernels as K
    Kn, mr = imp.kn_mr()
    return K.hertzCollisionTime(Kn, mr, imp.vn) / n / imp.rayleigh_time()


@pytest.mark.parametrize("en", [0.5, 1.0])
def test_hertz_mindlin_under_a_tolerance_never_over_restitutes(yade, en):
    from yade.wrapper import DepthTimeStepper
    imp = V.Impact(3, en=en)
    runs = V.run_config(imp, "hm-tol0.01", V.PHASES)
    worst = max(r["e"] for r in runs) / en - 1
    assert worst <= P.OVER, (en, worst, [r["steps"] for r in runs])
    # the failing side: the same collision at t_c/nCollision, the step the criterion gave it before, at the same phases
    frac = _fixed_n_fraction(imp, DepthTimeStepper().nCollision)
    dt = frac * imp.rayleigh_time()
    fixed = [V.run_impact(imp, "hm", ph * imp.vn * dt, fraction=frac)["e"] for ph in V.phase_grid(V.PHASES)]
    assert max(fixed) / en - 1 > P.OVER, (en, max(fixed) / en - 1)


def test_a_material_pair_the_matchmaker_does_not_know_is_no_collision_to_resolve(yade):
    """spheresFactory's en MatchMaker knows the shot-shot and shot-steel pairs only; its steel floor's facets never
    meet each other: the criterion, which reads every pair of the scene's materials for its bound, must not raise
    for steel-steel (the Ip2 would, for a contact that cannot happen)."""
    from yade import O, utils
    from yade.wrapper import (DepthTimeStepper, FrictMat, Ip2_FrictMat_FrictMat_MindlinPhys,
                              Law2_ScGeom_MindlinPhys_Mindlin, MatchMaker)
    from yade_nsd import scenes
    O.reset()
    shots = O.materials.append(FrictMat(young=200e9, poisson=.3, density=7800, frictionAngle=.5))
    steel = O.materials.append(FrictMat(young=200e9, poisson=.3, density=7800, frictionAngle=.5))
    O.bodies.append(utils.facet(((-1e-2, -1e-2, 0), (1e-2, -1e-2, 0), (0, 1e-2, 0)), material=steel))
    b = O.bodies.append(utils.sphere((0, 0, 1.2e-3), 1e-3, material=shots))
    O.bodies[b].state.vel = (0, 0, -10)
    ip2 = Ip2_FrictMat_FrictMat_MindlinPhys(en=MatchMaker(matches=((steel, shots, .4), (shots, shots, 1))))
    O.engines = scenes.engines(ip2, Law2_ScGeom_MindlinPhys_Mindlin(), gravity=(0, 0, 0), facets=True)
    O.dt = 1e-9
    ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, collisionTolerance=0.01))
    most = 0.0
    for _ in range(5000):  # the sphere hits the facet and rebounds
        O.step()
        most = max(most, ts.collisionSteps)
        if O.bodies[b].state.vel[2] > 0 and O.interactions.countReal() == 0:
            break
    assert O.bodies[b].state.vel[2] > 0
    import _nsd_kernels as K
    assert most >= K.pointForceSteps(0.4, 0.25)  # the steel-shot pair's floor (the tolerance may ask more)
