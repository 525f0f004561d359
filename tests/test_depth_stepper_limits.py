# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper against the exact stability limit of the linearised leapfrog (yade_nsd.stability)."""
import math

import numpy as np
import pytest

from yade_nsd import measure  # imports yade: run through scripts/run-tests

R, NU, RHO = 0.5e-3, 0.3, 2500.0


def add_stepper(yade, **kw):
    from yade_nsd import scenes
    return scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, **kw))


def preloaded_column(yade, N, E, en):
    """A 1-D column placed at its analytic static overlaps, contacts created, stepper warmed up."""
    from yade_nsd import scenes
    scenes.column_1d(N, radius=R, material=scenes.Material(E, NU, RHO), en=en, preloaded=True)
    yade.O.dt = 1e-9
    yade.O.step()
    ts = add_stepper(yade)
    for _ in range(40):
        yade.O.step()
    return ts


@pytest.mark.slow
@pytest.mark.parametrize("E", [1e6, 1e8])
@pytest.mark.parametrize("en", [0.1, 0.5, 0.9])
@pytest.mark.parametrize("N", [10, 100, 1000])
def test_column_dt_close_below_exact_damped_limit(yade, N, E, en):
    from yade_nsd import stability
    ts = preloaded_column(yade, N, E, en)
    exact = stability.scene_critical_dt(yade.O)
    assert 0.85 <= yade.O.dt / exact <= 1.0, (ts.governing, yade.O.dt / exact)
    assert ts.governing.startswith("spectral") and ts.dampingFactor < 1



def kick_in_critical_mode(yade, size):
    """Velocity perturbation along the mode that goes unstable first (from the reference)."""
    from yade_nsd import stability
    sm = stability.scene_matrices(yade.O)
    _, mode = stability.critical_mode(sm.M, sm.K, sm.C)
    mode = mode / np.abs(mode).max()
    for (body, comp), a in zip(sm.dofs, mode):
        v = yade.O.bodies[body].state.vel
        v["xyz".index(comp)] += size * a  # a 1-D column: translational dofs only
        yade.O.bodies[body].state.vel = v


@pytest.mark.parametrize("en", [0.1, 0.9])
def test_nonlinear_column_stable_at_engine_dt_and_blows_up_above_exact(yade, en):
    from yade_nsd import stability
    N = 100
    ts = preloaded_column(yade, N, 1e7, en)
    exact = stability.scene_critical_dt(yade.O)
    kick_in_critical_mode(yade, 1e-5)
    k0 = measure.kinetic_energy()
    worst = 0.0
    for _ in range(30):  # 3000 steps: hundreds of periods of the top mode, several of the column
        yade.O.run(100, True)
        worst = max(worst, measure.kinetic_energy())
    assert worst < 2 * k0
    # the failing side: the same column at 1.05 x the exact limit, stepper off
    preloaded_column(yade, N, 1e7, en)
    yade.O.dynDt = False
    yade.O.dt = 1.05 * exact
    kick_in_critical_mode(yade, 1e-5)
    k0 = measure.kinetic_energy()
    yade.O.run(300, True)
    assert measure.kinetic_energy() > 1e4 * k0


def settle(yade, tol):
    for _ in range(300):
        yade.O.run(1000, True)
        if yade.utils.unbalancedForce() < tol:
            break
    yade.O.engines[-1].damping = 0.0


def test_2d_column_below_exact_limit(yade):
    from yade_nsd import scenes, stability
    scenes.column_2d(6, 30, radius=R, en=0.5, damping=0.5)
    settle(yade, 1e-4)
    ts = add_stepper(yade)
    yade.O.run(40, True)
    exact = stability.scene_critical_dt(yade.O)
    assert 0.85 <= yade.O.dt / exact <= 1.0
    assert not ts.rotations


@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_3d_bed_below_exact_limit(yade, friction):
    from yade_nsd import scenes, stability
    scenes.bed_3d(4, 5, radius=R, material=scenes.Material(friction=friction), en=0.5, damping=0.5)
    settle(yade, 1e-3)
    ts = add_stepper(yade)
    yade.O.run(40, True)
    exact = stability.scene_critical_dt(yade.O)
    assert 0.85 <= yade.O.dt / exact <= 1.0
    assert ts.rotations == (friction > 0)  # rotational terms only when friction is on


def test_contacts_read_in_the_loop_equal_the_scan(yade):
    """The ContactCollector inside InteractionLoop sees the same contacts as a scan of all interactions
    (two consecutive updates of a settled bed, one from each source)."""
    from yade_nsd import scenes
    scenes.bed_3d(4, 5, radius=R, material=scenes.Material(friction=0.5), en=0.5, damping=0.5)
    settle(yade, 1e-3)
    ts = add_stepper(yade, maxSweeps=500, tolerance=1e-10)
    yade.O.run(20, True)
    assert ts.contactSource == "loop"
    loop = (ts.contacts, ts.dtGershgorin, ts.dtSpectral, ts.zeta)
    ts.collect = False
    yade.O.step()
    assert ts.contactSource == "scan"
    scan = (ts.contacts, ts.dtGershgorin, ts.dtSpectral, ts.zeta)
    assert scan[0] == loop[0]
    # a step apart: the weakest contacts' dashpots (c ~ d^(1/4)) move by a few 1e-4 in a step of a bed this settled
    assert scan[1:] == pytest.approx(loop[1:], rel=1e-3)


@pytest.mark.slow
def test_a_scan_sees_moving_spheres_centred(yade):
    """A scan reads the positions a step after the loop computed the geometry, so a moving sphere's lever arm
    is off its normal by that step's motion. A sphere is centred by its shape (as the law decides): a
    frictionless bed in motion, read by scans only, keeps 3 dofs per body (no rotational terms), as the loop's
    reading does. (Judged by the lever arm, 'turned' by 1e-4 of a radius, every update had rotations.)"""
    import random
    from yade_nsd import scenes
    O = yade.O
    ids = scenes.bed_3d(4, 5, radius=R, material=scenes.Material(friction=0.0), en=0.5, damping=0.5)
    settle(yade, 1e-3)
    rnd = random.Random(1)
    for i in ids:
        O.bodies[i].state.vel = (rnd.gauss(0, 0.01), rnd.gauss(0, 0.01), rnd.gauss(0, 0.01))
    ts = add_stepper(yade, collect=False)
    for _ in range(30):
        O.step()
        assert not ts.rotations and ts.contactSource == "scan" and ts.contacts > 0


@pytest.mark.slow
def test_impact_on_a_settled_bed_stays_below_exact_limit(yade):
    """A sphere hitting a settled bed at 2 m/s creates a new stiff, localised mode that a warm-started power
    iteration hardly sees: at every update during the impact the step stays below the exact limit."""
    from yade import utils
    from yade_nsd import scenes, stability
    ids = scenes.bed_3d(4, 5, radius=R, en=0.5, damping=0.5)
    settle(yade, 1e-3)
    add_stepper(yade)
    O = yade.O
    O.run(40, True)
    top = max(ids, key=lambda i: O.bodies[i].state.pos[2])
    ball = utils.sphere(O.bodies[top].state.pos + yade.Vector3(0, 0, 2.0001 * R), R, material=O.bodies[top].material)
    ball.state.vel = (0, 0, -2.0)
    O.bodies.append(ball)
    hit = False
    for k in range(120):
        O.step()
        touching = O.interactions.has(ball.id, top) and O.interactions[ball.id, top].isReal
        hit = hit or touching
        if touching or k % 10 == 0:
            assert O.dt <= stability.scene_critical_dt(O), k
    assert hit


@pytest.mark.parametrize("sweeps", [20, 2000])  # the default, and converged to the stiffest mode
def test_damping_mix_column_below_exact_limit(yade, sweeps):
    """en per material pair (MatchMaker): the stiff bottom of a column is nearly undamped (en = 0.99), its
    softer top strongly damped (en = 0.05). A softer, more damped mode sets the limit, which the damping ratio
    of the stiffest mode alone misses; the exact damped criterion does not."""
    from yade.wrapper import MatchMaker
    from yade_nsd import scenes, stability
    N = 100
    ids = scenes.column_1d(N, radius=R, material=scenes.Material(1e7, NU, RHO), preloaded=True)
    O = yade.O
    top = O.materials.append(scenes.Material(1e7, NU, RHO).frictmat("top"))
    for i in ids[N // 2:]:
        O.bodies[i].material = O.materials[top]
    O.engines[2].physDispatcher.functors[0].en = MatchMaker(matches=[(0, 0, 0.99), (top, top, 0.05), (0, top, 0.5)])
    O.dt = 1e-9
    O.step()
    ts = add_stepper(yade, maxSweeps=sweeps, tolerance=1e-3 if sweeps == 20 else 1e-9)
    for _ in range(40):
        O.step()
    exact = stability.scene_critical_dt(O)
    undamped_top = stability.undamped_critical_dt(stability.scene_matrices(O)[:3])
    assert exact < 0.8 * undamped_top  # the situation: damping, not the stiffest mode, sets the limit
    assert 0.85 <= O.dt / exact <= 1.0, (ts.governing, O.dt / exact)
