# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Settled 1-D columns: static overlaps, and YADE's GlobalStiffnessTimeStepper reading NSD's tangent kn."""
import math

import numpy as np
import pytest

from yade_nsd import analytic

R, E, NU, RHO, G = 0.5e-3, 1e7, 0.3, 2500.0, 9.81


def settle(yade, N, tol=1e-7, **kw):
    from yade_nsd import scenes
    ids = scenes.column_1d(N, radius=R, material=scenes.Material(E, NU, RHO), en=0.5, damping=0.5, g=G, **kw)
    for _ in range(400):
        yade.O.run(500, True)
        if yade.utils.unbalancedForce() < tol:
            return ids
    raise AssertionError(f"column did not settle: unbalancedForce={yade.utils.unbalancedForce()}")


@pytest.fixture(scope="module")
def expected():
    m = analytic.sphere_mass(R, RHO)
    Kn = analytic.sphere_pair_kn(R, E, NU)
    Kn_floor = analytic.floor_kn(R, E, NU)  # flat floor, same material
    return m, Kn, Kn_floor


@pytest.mark.slow
def test_settled_column_overlaps_match_analytic(yade, expected):
    from yade_nsd import measure
    m, Kn, Kn_floor = expected
    N = 50
    ids = settle(yade, N)
    got = np.array(measure.column_overlaps(ids))
    want = analytic.static_column_overlaps(N, m, G, Kn, Kn_floor)
    np.testing.assert_allclose(got, want, rtol=0.005)
    # the floor contact is genuinely stiffer: its overlap is smaller than its neighbour's would be
    assert got[-1] < (N * m * G / Kn) ** (2 / 3)


def test_global_stiffness_time_stepper_reads_tangent_kn(yade, expected):
    """GSTS's dt equals its own formula 1.41044*safety*sqrt(m/K_max) evaluated by hand from the analytic
    tangent stiffnesses 1.5*Kn*sqrt(d) of the settled column (frictionless: no rotational terms)."""
    from yade.wrapper import GlobalStiffnessTimeStepper
    m, Kn, Kn_floor = expected
    N = 20
    settle(yade, N)
    d = analytic.static_column_overlaps(N, m, G, Kn, Kn_floor)
    k = np.append(1.5 * Kn * np.sqrt(d[:-1]), 1.5 * Kn_floor * math.sqrt(d[-1]))  # contact below particle i
    K = k + np.append(0.0, k[:-1])                                                  # below + above, per body
    safety = 0.8
    dt_hand = 1.41044 * safety * math.sqrt(m / K.max())
    gsts = GlobalStiffnessTimeStepper(timestepSafetyCoefficient=safety, timeStepUpdateInterval=1, previousDt=1.0)
    yade.O.engines = yade.O.engines + [gsts]
    yade.O.dynDt = True
    yade.O.step()
    yade.O.step()
    assert yade.O.dt == pytest.approx(dt_hand, rel=0.01)
    # and the law's kn is the tangent stiffness itself
    I = yade.O.interactions[0, 1]
    assert I.phys.kn == pytest.approx(1.5 * I.phys.kno * math.sqrt(I.geom.penetrationDepth), rel=1e-12)
