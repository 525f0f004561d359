# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper.collisionQuantities: 'normal' (default) resolves each collision for its restitution e alone,
'all' for every quantity of it (largest overlap and force, contact time, e, et, rebound spin and angle), from the
error model of pkg/nsd/kernels/CollisionQuantityModel.hpp (fit in yade_nsd.study.quantity_model).

Predictions: the model's n meets the tolerance in an independent replay (other onset phases than the fit's) and
n/1.5 does not (the model is not loose by more than that); the sampled peak force of an elastic impact misses
Hertz's by about (1/2)(omega t_c)^2 (3/2)/(2n)^2 at worst (the sample half a step from the peak, omega^2 = Kn
sqrt(d_max)/m_r: 2.02/n^2), so 1 % needs about 14 steps; where the shear spring sticks at the onset (kappa tan
theta < mu) the tangential quantities need more than any normal one; under the stepper, 'all' keeps every quantity
of test 4 within the tolerance where 'normal' misses the spin by far; 'normal' gives the default's steps.
"""
import math

import pytest

from yade_nsd.study import quantity_model as Q
from yade_nsd.study import tangential_accuracy as T

TOL = 0.01


def kernels():
    import _nsd_kernels
    return _nsd_kernels


def worst_error(case, n, quantities, seed=7, phases=12):
    return Q.worst(case, n, Q.reference(case), phases, seed, quantities)["e_err_worst"]


@pytest.mark.yade_free
def test_elastic_peak_force_needs_what_sampling_predicts():
    """The sampled peak is the normal quantity that governs an elastic impact: the model's n is within 1.3x of
    sqrt(2.02/tol), what a sample half a step from Hertz's peak misses by."""
    K = kernels()
    for tol in (0.1, 0.01, 0.001):
        n = K.collisionStepsNormalQuantities(tol, 1.0, 0.25)
        assert math.sqrt(2.02 / tol) <= 1.3 * n and n <= 1.3 * math.sqrt(2.02 / tol), (tol, n)
        assert n > K.collisionStepsForTolerance(tol, 1.0, 0.25)


@pytest.mark.yade_free
@pytest.mark.parametrize("en,xi", [(1.0, 0.25), (0.5, 0.25), (0.7, 0.375)])
def test_normal_model_meets_tolerance_and_not_at_fewer_steps(en, xi):
    K = kernels()
    case = Q.normal_case(en, xi)
    n = K.collisionStepsNormalQuantities(TOL, en, xi)
    assert worst_error(case, n, Q.NORMAL) <= TOL
    assert worst_error(case, n / 1.5, Q.NORMAL) > TOL


@pytest.mark.yade_free
@pytest.mark.parametrize("angle", [5, 20])
def test_tangential_model_meets_tolerance_and_not_at_fewer_steps(angle):
    """5 deg: the spring sticks at the onset (kappa tan theta < mu); 20 deg: it slips at the onset, then micro-slips."""
    K = kernels()
    case = T.Case(4, "wall", angle, T.EN_OBLIQUE)
    psi = Q.angle_psi(angle)
    assert psi == pytest.approx(case.kappa() * math.tan(math.radians(angle)) / case.mu)
    n = K.collisionStepsTangential(TOL, psi)
    assert worst_error(case, n, Q.TANGENTIAL) <= TOL
    assert worst_error(case, n / 1.5, Q.TANGENTIAL) > TOL


@pytest.mark.yade_free
@pytest.mark.parametrize("angle", [0.5, 5, 20])
def test_tangential_model_holds_for_the_softer_shear_spring(angle):
    """Test 4's aluminium alloy (kappa = 0.802 against the oxide's 0.870): at the same psi its sticking regime needs
    more steps (0.5 and 5 deg), its micro-slip fewer (20 deg); the model's n meets the tolerance at each, and where
    the alloy's own needs set the table (sticking) n/1.5 does not."""
    K = kernels()
    case = T.Case(4, "wall", angle, T.EN_OBLIQUE, material="aluminium_alloy")
    assert case.kappa() == pytest.approx(0.802, abs=5e-4)
    n = K.collisionStepsTangential(TOL, Q.angle_psi(angle, "aluminium_alloy"))
    assert worst_error(case, n, Q.TANGENTIAL) <= TOL
    if angle == 5:
        assert worst_error(case, n / 1.5, Q.TANGENTIAL) > TOL


@pytest.mark.yade_free
def test_sticking_at_the_onset_is_the_costliest_regime():
    """Over the angles the tangential need is largest where kappa tan theta <= mu, and in gross sliding (beyond
    tan theta = 7/2 mu (1+e)) below the normal quantities' need."""
    K = kernels()
    case = T.Case(4, "wall", 10, T.EN_OBLIQUE)
    kappa, mu = case.kappa(), case.mu
    need = {a: K.collisionStepsAllQuantities(TOL, T.EN_OBLIQUE, 0.25, math.tan(math.radians(a)), mu, kappa)
            for a in (2, 5, 10, 20, 45, 60)}
    normal = K.collisionStepsNormalQuantities(TOL, T.EN_OBLIQUE, 0.25)
    assert need[5] > need[10] > need[20] > normal
    assert need[2] > need[20]
    assert need[45] == normal and need[60] == normal
    # head on, frictionless, or a lower bound 0 of the angle (not known: the most over all angles)
    assert K.collisionStepsAllQuantities(TOL, T.EN_OBLIQUE, 0.25, 0.0, mu, kappa) == normal
    assert K.collisionStepsAllQuantities(TOL, T.EN_OBLIQUE, 0.25, 0.1, 0.0, kappa) == normal
    assert K.collisionStepsAllQuantities(TOL, T.EN_OBLIQUE, 0.25, 0.0, mu, kappa, False) >= max(need.values())


def test_bad_collision_quantities_names_the_attribute(yade):
    from yade.wrapper import DepthTimeStepper
    for ok in ("normal", "all"):
        assert DepthTimeStepper(collisionQuantities=ok).collisionQuantities == ok
    with pytest.raises(Exception, match="collisionQuantities"):
        DepthTimeStepper(collisionQuantities="tangential")
    s = DepthTimeStepper()
    assert s.collisionQuantities == "normal"
    with pytest.raises(Exception, match="collisionQuantities"):
        s.collisionQuantities = "ALL"


def step_sequence(attrs, angle=20, steps=400):
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    from yade_nsd.study import validation as V
    imp = V.Impact(4, en=V.TEST4_EN, angle=angle)
    V.build(imp, "nsd", imp.en, gap=3 * imp.radius * 1e-3)
    O.dt = V.FINE_FRACTION * imp.rayleigh_time()
    scenes.add_stepper(DepthTimeStepper(**attrs))
    out = []
    for _ in range(steps):
        O.step()
        out.append(O.dt)
    return out


def test_normal_is_the_default(yade):
    """'normal' is the restitution model alone: the same steps, bit for bit, as without the attribute."""
    for tol in (0.01, 0.001):
        a = step_sequence({"collisionTolerance": tol})
        b = step_sequence({"collisionTolerance": tol, "collisionQuantities": "normal"})
        assert a == b
        assert step_sequence({"collisionTolerance": tol, "collisionQuantities": "all"}) != a


@pytest.mark.slow
@pytest.mark.parametrize("angle", [5, 20])
def test_all_meets_the_tolerance_under_the_stepper(yade, angle):
    """Test 4 under DepthTimeStepper(collisionTolerance=0.01): with 'all' every quantity within 1 % of the fine step
    (the spin in rolling-off units, the rebound angle over the incidence angle) at every onset phase; with 'normal'
    the spin is not."""
    from yade_nsd.study import validation as V
    imp = V.Impact(4, en=V.TEST4_EN, angle=angle)
    ref = V.quantity_reference(imp)
    worst = {}
    for c in ("nsd-tol0.01", "nsd-all0.01"):
        errs = [V.quantity_errors(imp, r, ref) for r in V.run_config(imp, c, 4)]
        worst[c] = {q: max(e[q] for e in errs) for q in V.QUANTITIES}
    assert max(worst["nsd-all0.01"].values()) <= TOL, worst
    assert worst["nsd-tol0.01"]["omega_roll"] > 2 * TOL
