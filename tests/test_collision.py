# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Binary head-on collisions under the NSD law against eq. 9 and the restitution calibration."""
import pytest

from yade_nsd import analytic, restitution


@pytest.fixture
def collide(yade):
    from yade_nsd import measure, scenes

    def run(v, **kw):
        ids = scenes.binary_collision(v, **kw)
        return measure.collision(ids)

    return run


@pytest.mark.slow
@pytest.mark.parametrize("v", [0.05, 0.5, 5.0])
def test_elastic_collision_time_matches_eq9(collide, v):
    """Eq. 9 with the exact constant 3.2181 (docs/physics.md §4). The measured duration is a whole number of
    steps of dt = t_c/2000, so the tolerance is 1.5 steps (7.5e-4): the rounded 3.2145 (-0.11 %) would fail."""
    from yade_nsd.scenes import Material
    mat = Material(young=1e7, poisson=0.3, density=2500)
    e, tc = collide(v, material=mat, en=1.0)
    R = 0.5e-3
    m = analytic.sphere_mass(R, mat.density)
    Kn = analytic.sphere_pair_kn(R, mat.young, mat.poisson)
    assert tc == pytest.approx(analytic.collision_time(Kn, m / 2, v), rel=7.5e-4)
    assert e == pytest.approx(1.0, abs=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("en", [0.05, 0.1, 0.5, 0.9])
@pytest.mark.parametrize("v", [0.05, 0.5, 5.0])
def test_realised_restitution_xi_quarter(collide, en, v):
    e, _ = collide(v, en=en, xi=0.25)
    assert e == pytest.approx(en, rel=0.005)


@pytest.mark.parametrize("en", [0.1, 0.5, 0.9])
def test_realised_restitution_xi_half_at_reference_speed(collide, en):
    e, _ = collide(0.3, en=en, xi=0.5, vRef=0.3)
    assert e == pytest.approx(en, rel=0.005)


def test_xi_half_restitution_depends_on_speed_as_predicted(collide):
    """Away from vRef, e follows the dimensionless law with Pi scaled by (v/vRef)^(1/5)."""
    en, vRef, v = 0.5, 0.3, 3.0
    Pi_ref = restitution.damping_for(en, 0.5)
    expected = restitution.restitution(Pi_ref * (v / vRef) ** 0.2, 0.5)
    e, _ = collide(v, en=en, xi=0.5, vRef=vRef)
    assert expected < en - 0.05  # faster impacts dissipate more for xi = 1/2
    assert e == pytest.approx(expected, rel=0.005)
