# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""NewtonIntegrator's (Cundall's) damping D in the step: it multiplies a body's acceleration by 1 + D where it
opposes the velocity, as at every step of the leapfrog's sign-flipping mode, so that mode's limit is the
exact one of the masses m / (1 + D)."""
import numpy as np
import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R, E, NU, RHO, G = 0.5e-3, 1e7, 0.3, 2500.0, 9.81


def column(yade, N, damping, preloaded):
    from yade_nsd import scenes
    ids = scenes.column_1d(N, radius=R, material=scenes.Material(E, NU, RHO), en=0.5, damping=damping,
                           preloaded=preloaded)
    yade.O.dt = 1e-9
    return ids


def exact_with_damping(yade, D):
    """The exact damped limit of the linearised scene with each mass divided by 1 + D."""
    from yade_nsd import stability
    sm = stability.scene_matrices(yade.O)
    m = np.asarray(sm.M.diagonal() if hasattr(sm.M, "diagonal") else sm.M, dtype=float)
    return stability.critical_dt(m / (1 + D), sm.K, sm.C)


@pytest.mark.parametrize("D", [0.0, 0.2, 0.5])
def test_step_is_close_below_the_limit_with_newtons_damping(yade, D):
    from yade_nsd import scenes
    column(yade, 30, D, preloaded=True)
    yade.O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    for _ in range(40):
        yade.O.step()
    exact = exact_with_damping(yade, D)
    assert ts.governing.startswith("spectral")
    assert 0.85 <= yade.O.dt / exact <= 1.0, yade.O.dt / exact


def test_column_settled_under_damping_stays_at_rest(yade):
    """examples/column_settling.py's column (just touching, D = 0.5): at rest by 4000 steps and still at rest
    8000 steps later (at a step above the (1 + D) limit it went into a period-2 oscillation of one sphere,
    unbalanced force 0.2-0.3)."""
    from yade import utils
    from yade_nsd import scenes
    column(yade, 30, 0.5, preloaded=False)
    scenes.add_stepper(yade.wrapper.DepthTimeStepper())
    seen = []
    for _ in range(6):
        yade.O.run(2000, True)
        seen.append(utils.unbalancedForce())
    assert max(seen[1:]) < 1e-6, seen
