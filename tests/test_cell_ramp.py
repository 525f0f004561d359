# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A periodic cell whose strain rate PeriTriaxController (dynCell) accelerates toward its maxStrainRate: the
controller integrates that ramp explicitly, so the cell's strain is off by R dt/2 over a ramp at step dt
(RateRamp.hpp). A loose cloud (no contact: the stress stays 0) gives the exact ramp in closed form."""
import math

import pytest

R, T_RAMP = 1.0, 2e-3  # the clamp [1/s] and the ramp time R/a [s]


def cell_strain_error(yade, ramp_steps, quiet_steps=0):
    """The cell's log strain at 3 T_RAMP after the ramp's start from the closed-form ramp, its steps, governing
    names and the step before the ramp; quiet_steps: steps with the goal at the stress (0: no ramp) before the goal is
    set, between two updates."""
    from yade import O, pack, utils, Vector3, Matrix3
    from yade.wrapper import DepthTimeStepper, PeriTriaxController
    from yade_nsd import scenes
    O.periodic = True
    L0 = 0.2
    O.cell.hSize = Matrix3(L0, 0, 0, 0, L0, 0, 0, 0, L0)
    material = scenes.Material(young=1e7, poisson=0.3, density=2600.0)
    mat = O.materials.append(material.frictmat("m"))
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (L0, L0, L0), rMean=0.01, num=40, periodic=True, seed=1)
    sp.toSimulation(material=mat)
    mass = sum(b.state.mass for b in O.bodies)
    gd = 0.25  # the controller's growDamping: its acceleration while the rate grows is (1 - gd) goal / mass
    goal = -(R / T_RAMP) * mass / (1 - gd)
    ip2, law2 = scenes.nsd_functors(en=0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    # (PeriTriaxController before NewtonIntegrator, as in YADE's examples)
    newton = O.engines[-1]
    ctrl = PeriTriaxController(dynCell=True, mass=mass, goal=(goal, goal, goal), stressMask=7,
                               maxStrainRate=(R, R, R), growDamping=gd, maxUnbalanced=1e-9, relStressTol=1e-9)
    s = DepthTimeStepper(rampSteps=ramp_steps)
    O.engines = O.engines[:-1] + [s, ctrl, newton]
    O.dt = 1e-9
    governing = set()
    if quiet_steps:
        ctrl.goal = (0, 0, 0)
        O.run(quiet_steps, True)
        updates = s.updates
        O.run(5, True)
        assert s.updates == updates  # between two updates of a long window
    quiet_dt = O.dt if quiet_steps else None
    t0, L0 = O.time, O.cell.hSize[0, 0]
    ctrl.goal = (goal, goal, goal)
    end = t0 + 3 * T_RAMP
    while O.time < end:
        O.step()
        governing.add(s.governing)
    assert O.interactions.countReal() == 0  # the cloud stays loose: the stress is 0, the ramp the closed form's
    t = O.time - t0
    exact = -(0.5 * R * T_RAMP + R * (t - T_RAMP))  # r(t) = -R min(t / T_RAMP, 1)
    strain = math.log(O.cell.hSize[0, 0] / L0)
    return strain - exact, O.iter, governing, quiet_dt


def test_the_ramp_gets_its_steps_and_the_strain_its_accuracy(yade):
    ramp_strain = 0.5 * R * T_RAMP  # what the ramp itself makes
    # the error is R dt/2 over the ramp: 1/n of the ramp's own strain (within the steps' growth back after it)
    for n in (25, 100):
        yade.O.reset()
        err, steps, governing, _ = cell_strain_error(yade, n)
        assert "ramp" in governing
        # the cell moves with a step's rate at the start of the next: it lags the ramp (less compressed)
        assert 0.5 * ramp_strain / n <= err <= 1.5 * ramp_strain / n, (n, err, steps)
    # the failing side: without the ramp's steps the step is the cloud's a-priori one, a good part of T_RAMP
    yade.O.reset()
    err0, steps0, governing0, _ = cell_strain_error(yade, 0)
    assert "ramp" not in governing0
    assert abs(err0) > 10 * ramp_strain / 100, (err0, steps0)
    assert steps0 < steps


def test_a_ramp_that_starts_between_updates_gets_its_steps_at_once(yade):
    """The cell at rest for 400 steps (the automatic interval's window grows), then the goal set: the update comes
    at the next step, and the ramp's error is that of rampSteps = 100."""
    err, steps, governing, quiet_dt = cell_strain_error(yade, 100, quiet_steps=400)
    assert "ramp" in governing
    bound = 0.5 * R * T_RAMP / 100
    assert 0 < err <= 1.5 * bound, (err, steps)
    # the failing side: the ramp at the window's step would lag by R dt / 2
    assert 0.5 * R * quiet_dt > 10 * bound, quiet_dt


def test_rampSteps_is_checked(yade):
    from yade.wrapper import DepthTimeStepper
    for bad in (-1, math.inf, math.nan):
        with pytest.raises(Exception, match="rampSteps"):
            DepthTimeStepper(rampSteps=bad)
