# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The C++ physics kernels alone (module _nsd_kernels) against independent scipy computations."""
import math

import pytest

import _nsd_kernels as K
from yade_nsd import analytic, restitution

pytestmark = pytest.mark.yade_free


@pytest.mark.parametrize("xi", [0.0, 0.25, 0.5, 1.0])
@pytest.mark.parametrize("e", [0.05, 0.1, 0.3, 0.5, 0.7, 0.9])
def test_calibration_matches_scipy(e, xi):
    assert K.dampingForRestitution(e, xi) == pytest.approx(restitution.damping_for(e, xi), rel=1e-6)


@pytest.mark.parametrize("target,realised", [(0.1, 0.253), (0.3, 0.397), (0.5, 0.550), (0.7, 0.718), (0.9, 0.902)])
def test_eq8_with_clipped_force_overshoots_as_documented(target, realised):
    """The paper's eq. 8 assumes an unclipped force: with clipping it realises the higher e of docs/physics.md §3."""
    alpha = restitution.eq8_alpha(target)
    assert K.restitutionOfDamping(alpha, 0.25) == pytest.approx(realised, abs=1.5e-3)
    assert restitution.restitution(alpha, 0.25) == pytest.approx(realised, abs=1.5e-3)


def test_hertz_constant_is_the_beta_function_value():
    """docs/physics.md §4: t_c = 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) (m_r/Kn)^(2/5) v^(-1/5)."""
    exact = 2 * (5 / 4) ** 0.4 * 0.4 * math.sqrt(math.pi) * math.gamma(0.4) / math.gamma(0.9)
    assert analytic.HERTZ_TC == pytest.approx(exact, rel=1e-12)
    assert K.hertzCollisionTime(2.0, 3.0, 0.7) == pytest.approx(analytic.collision_time(2.0, 3.0, 0.7), rel=1e-12)


@pytest.mark.parametrize("Kn,mr,v", [(1.0, 1.0, 1.0), (1.2e5, 3.3e-7, 0.05), (1.2e5, 3.3e-7, 5.0), (1e9, 1e-3, 2.0)])
def test_collision_time_against_scipy_integration(Kn, mr, v):
    """Integrate the elastic Hertz collision m_r d'' = -Kn d^(3/2), d(0) = 0, d'(0) = v, until d returns to 0."""
    from scipy.integrate import solve_ivp
    ended = lambda t, s: s[0] if t > 0 else 1.0
    ended.terminal, ended.direction = True, -1
    T = (mr / Kn) ** 0.4 * v**-0.2
    sol = solve_ivp(lambda t, s: [s[1], -Kn / mr * max(s[0], 0.0) ** 1.5], (0, 10 * T), [0.0, v], method="DOP853",
                    events=ended, rtol=1e-13, atol=1e-25, first_step=1e-8 * T)
    assert sol.t_events[0][0] == pytest.approx(analytic.collision_time(Kn, mr, v), rel=1e-10)


def test_elastic_contact_duration_is_hertz_constant():
    assert K.contactDurationOfDamping(0.0, 0.25) == pytest.approx(analytic.HERTZ_TC, rel=1e-9)
    assert K.restitutionOfDamping(0.0, 0.25) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("xi", [0.0, 0.25, 0.5, 0.7, 1.0])
def test_normal_force_formula_and_clipping(xi):
    Kn, eta, d = 1.2e5, 3.0, 2e-6
    for ddot in (0.3, -0.01):
        total, elastic, kt, c = K.normalForce(d, ddot, Kn, eta, xi)
        assert elastic == pytest.approx(Kn * d**1.5, rel=1e-14)
        assert kt == pytest.approx(1.5 * Kn * d**0.5, rel=1e-14)
        assert c == pytest.approx(eta * d**xi, rel=1e-14)
        assert total == pytest.approx(max(0.0, elastic + c * ddot), rel=1e-14)
    assert K.normalForce(d, -1e3, Kn, eta, xi)[0] == 0.0  # no attraction
    assert K.normalForce(d, -1e3, Kn, 0.0, xi)[0] == pytest.approx(Kn * d**1.5)  # no damping term at all


def test_eta_scaling_for_xi_half():
    """eta for xi=1/2 realises e at vRef: Pi = alpha (m/K)^(1/10) vRef^(1/5)."""
    Kn, mr, vRef, e = 1e5, 6.5e-7, 0.4, 0.3
    eta = K.etaForRestitution(e, 0.5, Kn, mr, vRef)
    Pi = eta / math.sqrt(mr * Kn) * (mr / Kn) ** 0.1 * vRef**0.2
    assert restitution.restitution(Pi, 0.5) == pytest.approx(e, rel=1e-6)


@pytest.mark.parametrize("args", [(0.0, 0.25), (1.2, 0.25), (0.5, -0.1), (0.5, 1.5), (float("nan"), 0.25)])
def test_bad_calibration_input_raises(args):
    with pytest.raises(ValueError):
        K.dampingForRestitution(*args)


# --- a contact still loading (pkg/nsd/kernels/LoadingContact.hpp) --------------------------------------------------

@pytest.mark.parametrize("d,u", [(1e-7, 0.5), (1e-5, 0.01), (3e-6, 2.0), (1e-9, 10.0)])
def test_peak_overlap_of_a_loading_contact_against_scipy(d, u):
    """A Hertz contact at overlap d closing at u reaches the overlap where the elastic ODE m_r d'' = -Kn d^(3/2)
    stops it; its kinetic share and equivalent impact speed follow from the same energy."""
    from scipy.integrate import solve_ivp
    Kn, mr = 1.2e5, 3.3e-7
    kt = 1.5 * Kn * math.sqrt(d)
    dd, dmax, share, v, stiff, impact = K.loadingContact(kt, Kn, mr, u)
    assert dd == pytest.approx(d, rel=1e-12)
    stop = lambda t, s: s[1]
    stop.terminal, stop.direction = True, -1
    T = 10 * (mr / Kn) ** 0.4 * u**-0.2
    sol = solve_ivp(lambda t, s: [s[1], -Kn / mr * s[0] ** 1.5], (0, T), [d, u], events=stop, method="DOP853", rtol=1e-12, atol=1e-20)
    assert dmax == pytest.approx(sol.y_events[0][0][0], rel=1e-7)
    assert stiff == pytest.approx(math.sqrt(dmax / d), rel=1e-12)
    kin = 0.5 * mr * u * u
    assert share == pytest.approx(kin / (kin + 0.4 * Kn * d**2.5), rel=1e-12)
    assert v == pytest.approx(math.sqrt(u * u + 0.8 * Kn * d**2.5 / mr), rel=1e-12)
    assert impact == (share > 0.5)


def test_an_opening_or_standing_contact_is_not_stiffened():
    Kn, mr, d = 1.2e5, 3.3e-7, 1e-6
    kt = 1.5 * Kn * math.sqrt(d)
    for u in (-0.3, 0.0):
        dd, dmax, share, v, stiff, impact = K.loadingContact(kt, Kn, mr, u)
        assert dmax == dd and stiff == 1.0
    # a rebound is an impact phase as well when most of its energy is kinetic; a static load is not
    assert K.loadingContact(1.5 * Kn * math.sqrt(1e-9), Kn, mr, -0.5)[5]
    assert not K.loadingContact(kt, Kn, mr, 0.0)[5]


def test_pairs_about_to_collide():
    assert K.mayCollideWithin(1e-6, 1.0, 1e-6)       # closes within the horizon
    assert K.mayCollideWithin(1.9e-6, 1.0, 1e-6)     # within twice that
    assert not K.mayCollideWithin(2.1e-6, 1.0, 1e-6)
    assert K.mayCollideWithin(-1e-7, 1.0, 1e-6)      # already overlapping, not yet a contact
    assert not K.mayCollideWithin(1e-9, -1.0, 1e-6)  # moving apart
    assert not K.mayCollideWithin(1e-9, 0.0, 1e-6)
