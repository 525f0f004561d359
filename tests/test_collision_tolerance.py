# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper.collisionTolerance: the step is also capped at t_c(v)/n(tol, e, xi)
per collision, n from the error model fitted to binary collisions (pkg/nsd/kernels/CollisionErrorModel.hpp, fit in
yade_nsd.study.accuracy, docs/accuracy.md). Without it the only collision criterion is nCollision (7 steps per
collision): a collision of en = 0.3 realises e up to ~2x en, of en = 0.9 within 2-3 %.
"""
import csv
import math
import os

import pytest

from yade_nsd.study import accuracy

TOL = 0.01
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NEEDED = {}


def kernels():
    import _nsd_kernels
    return _nsd_kernels


def steps_needed(en, xi=0.25, tol=TOL):
    """Fresh measurement (bisection over fixed steps, 20 phases, seed 2: not the fit's 24 phases) of the
    fewest steps per collision time that keep the worst-phase error within tol."""
    key = (en, xi, tol)
    if key not in NEEDED:
        NEEDED[key] = accuracy.steps_needed(tol, en=en, xi=xi, nphases=20, rel=0.03, seed=2)[0]
    return NEEDED[key]


def test_error_model_matches_the_studys_independent_bisections():
    """docs/data/steps_needed.csv (the earlier study's bisections, not used in the fit): the model asks for at
    least 0.95x the steps they found (the bisection's 2 % width) and at most 1.6x (measured: 1.02-1.51; the
    model's margin of 1.2 in the tolerance and the envelope over the error's sawtooth in n, which a
    bisection crosses at one of its teeth, ask for more: CollisionErrorModel.hpp)."""
    K = kernels()
    rows = list(csv.DictReader(open(os.path.join(ROOT, "docs", "data", "steps_needed.csv"))))
    checked = 0
    for r in rows:
        n = float(r["steps_needed"])
        if not math.isfinite(n) or n <= 3:  # inf: beyond the study's 2000; <= 3: below the model's first node
            continue
        m = K.collisionStepsForTolerance(float(r["tolerance"]), float(r["en"]), float(r["xi"]))
        assert 0.95 * n <= m <= 1.6 * n, (r, m)
        checked += 1
    assert checked >= 30


@pytest.mark.slow
@pytest.mark.parametrize("en,xi", [(0.3, 0.25), (0.7, 0.25), (0.5, 0.375)])
def test_error_model_predicts_fresh_measurements_between_its_nodes(yade, en, xi):
    """en = 0.3, 0.7 and xi = 3/8 are not nodes of the fit: its interpolation must still ask for enough
    steps (>= 0.95x, as against the study's bisections) and not many more (<= 1.6x)."""
    n = steps_needed(en, xi)
    m = kernels().collisionStepsForTolerance(TOL, en, xi)
    assert 0.95 * n <= m <= 1.6 * n, (n, m)


def test_error_model_is_monotone():
    """More accuracy or more damping never needs fewer steps."""
    K = kernels()
    for xi in (0.25, 0.375, 0.5):
        for tol in (0.1, 0.01, 0.001):
            ns = [K.collisionStepsForTolerance(tol, en, xi) for en in (0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.97, 1.0)]
            assert ns == sorted(ns, reverse=True), (xi, tol, ns)
        ns = [K.collisionStepsForTolerance(tol, 0.5, xi) for tol in (0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 1e-4)]
        assert ns == sorted(ns), (xi, ns)


@pytest.mark.slow
@pytest.mark.parametrize("pair", accuracy.PAIRS)
@pytest.mark.parametrize("v", [0.01, 0.5, 10.0])
@pytest.mark.parametrize("en", [0.3, 0.9])
def test_tolerance_keeps_binary_collisions_within_it(yade, pair, v, en):
    """Every onset phase realises e within 1 %, and the step of the contact is no smaller than half the
    largest fixed step that does (t_c / steps needed, measured fresh)."""
    r = accuracy.depth_stepper_collision(pair, v, en, 0.25, nphases=12, collisionTolerance=TOL)
    assert r["e_err_worst"] <= TOL, r
    assert r["dt_contact_min"] >= 0.5 * r["tc"] / steps_needed(en), r


def test_tolerance_attributes_are_readable_and_validated(yade):
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    accuracy.build("sphere-wall", 0.5, 1e-6, 0.5, en=0.3)
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, collisionTolerance=TOL))
    for _ in range(3):
        yade.O.step()
    assert s.governing == "collision", s.governing
    assert s.collisionSteps == pytest.approx(kernels().collisionStepsForTolerance(TOL, 0.3, 0.25), rel=1e-9)
    assert s.collisionRestitution == pytest.approx(0.3, rel=1e-9)  # the functor's en (xi = 1/4: any speed)
    assert s.dtCollision == pytest.approx(yade.O.dt)
    for bad in (-0.01, 1.0, 2.0, float("nan")):
        with pytest.raises(ValueError, match="collisionTolerance"):
            DepthTimeStepper(collisionTolerance=bad)
    assert DepthTimeStepper().collisionTolerance == 0  # off by default


def test_tolerance_uses_the_contacts_own_damping(yade):
    """In contact, e comes from the contact's NSDPhys (eta_n, xi at its impact speed): for xi = 1/2 and an
    impact at 2 vRef the realised restitution is below en (Kuwabara-Kono: more damping at higher speed), and
    collisionRestitution must be that value, computed here independently from the dimensionless ODE."""
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes, restitution
    v, vRef, en, xi = 1.0, 0.5, 0.5, 0.5
    ids = accuracy.build("sphere-wall", v, 1e-7, 0.5, en=en, xi=xi)
    yade.O.engines[2].physDispatcher.functors[0].vRef = vRef
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, collisionTolerance=TOL))
    while not (yade.O.interactions.has(*ids) and yade.O.interactions[ids[0], ids[1]].isReal):
        yade.O.step()
    yade.O.step()
    assert s.collisionSource == "contact", s.collisionSource
    Pi = restitution.damping_for(en, xi) * (s.collisionSpeed / vRef) ** ((4 * xi - 1) / 5)
    expected = restitution.restitution(Pi, xi)
    assert expected < en
    assert s.collisionRestitution == pytest.approx(expected, rel=3e-3)  # the memo's 0.5 % bins of damping


def test_a_settled_bed_is_not_changed_by_the_tolerance(yade):
    from test_collision_step import _settled_bed, _dt_sequence
    _settled_bed(yade)
    on, s = _dt_sequence(yade, 7, collisionTolerance=TOL)
    assert "collision" not in s.governing and s.collisionSource == ""
    off, _ = _dt_sequence(yade, 7)
    assert on == pytest.approx(off, rel=1e-12, abs=0)


@pytest.mark.slow
def test_tolerance_holds_between_the_models_nodes(yade):
    """Random (en, xi, tol) off the fit's nodes (another seed than docs/data/error_model_check.csv's) and the
    worst point of the check without the model's margin (1.141 tol there: en 0.8399, xi 0.2706, tol 0.003466;
    38 of its 405 points exceeded tol): the stepper keeps every binary collision's worst-phase error within
    tol (CollisionErrorModel.hpp's MODEL_MARGIN)."""
    pts = [(0.8399, 0.2706, 0.003466)] + accuracy.check_points(ens=(), xis=(), tols=(), samples=30, seed=99)
    rows = accuracy.model_check_rows(pts, nphases=20)
    worst = max(rows, key=lambda r: r["ratio"])
    assert worst["ratio"] <= 1, worst
