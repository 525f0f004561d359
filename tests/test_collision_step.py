# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper's default must not create energy in a collision (binary ones, and the stability matrix's 10 m/s impact).

Loading Hertz contacts are linearised at the overlap they will reach (their peak stiffness), and the step is
capped at t_c(v)/nCollision (default 7) for contacts in an impact phase and pairs about to collide (pkg/nsd/
LoadingContact.hpp, CollisionHold.hpp). Without them an elastic collision realises e up to 1.05 at
0.5 m/s, 1.6-1.8 at 10 m/s and up to 8 for en = 0.1; the 10 m/s impact onto a settled bed gains 13 % of
the impactor's energy.
"""
import pytest

from yade_nsd.study import accuracy


FIXED_N = {}


def fixed_step_worst(en):
    """Worst realised e over 20 onset phases at a fixed step of t_c/nCollision (its default), for the sphere
    onto a wall at 0.5 m/s: the same for every pair and speed (dimensional analysis, tests/test_accuracy.py)."""
    from yade.wrapper import DepthTimeStepper
    if en not in FIXED_N:
        FIXED_N[en] = accuracy.errors("sphere-wall", 0.5, DepthTimeStepper().nCollision, en=en, nphases=20)["e_worst"]
    return FIXED_N[en]


def damped_bounds(en):
    """Realised e accepted for a damped collision under the default: at most en x 1.5 + 0.01, or the worst e of a
    fixed step of t_c/nCollision where that is higher (a strong dashpot resolved in a few steps is first-order
    inaccurate: for en = 0.1, e up to 0.48 at 6 steps, 0.19 at 7; the criterion promises a collision resolved
    in nCollision steps, not a damped restitution within 50 %); at least 0.4 en (nor far below it)."""
    return 0.4 * en, max(en * 1.5 + 0.01, 1.02 * fixed_step_worst(en))  # 2 %: its phases are not quite the same


@pytest.mark.parametrize("pair", accuracy.PAIRS)
@pytest.mark.parametrize("v", [0.01, 0.5, 10.0])
@pytest.mark.parametrize("en", [1.0, 0.5, 0.1])
def test_depth_stepper_collisions_keep_their_restitution(yade, pair, v, en):
    r = accuracy.depth_stepper_collision(pair, v, en, 0.25, nphases=20)
    lo, hi = (0.98, 1.01) if en == 1.0 else damped_bounds(en)
    assert lo <= r["e_worst"] <= hi, r
    # t_c over the step after the contact: a damped contact ends early, the step may have grown by maxGrowth twice
    assert r["steps_per_contact"] >= 7.0 / 1.05**2, r


def _settled_bed(yade):
    """The quick 5 x 5 x 5 bed settled until its kinetic energy is 1e-6 of its largest: at hard_cases' 1e-4 it still
    relaxes, and a pair closes within the 300 steps after its velocities are zeroed (a collision, not a bed at rest)."""
    from yade_nsd.study import hard_cases
    hard_cases._poured_bed("nsd", True, hard_cases.DEFAULT, settled=False)
    hard_cases.settle(60000, rest=1e-6)
    yade.O.saveTmp("t.settled")


def _dt_sequence(yade, nCollision, steps=300, **attrs):
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    yade.O.loadTmp("t.settled")
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, nCollision=nCollision, **attrs))
    dts = []
    for _ in range(steps):
        yade.O.step()
        dts.append(yade.O.dt)
    return dts, s


def test_a_settled_bed_is_not_slowed_by_the_collision_criterion(yade):
    _settled_bed(yade)
    on, s = _dt_sequence(yade, 7)
    assert "collision" not in s.governing and s.collisionSource == ""
    off, _ = _dt_sequence(yade, 0)
    assert on == pytest.approx(off, rel=1e-12, abs=0)


def test_collision_attributes_are_readable_and_validated(yade):
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    accuracy.build("sphere-wall", 10.0, 1e-6, 0.5, en=1.0)
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
    assert s.nCollision == 7
    for _ in range(3):
        yade.O.step()
    assert s.governing == "collision" and s.collisionSource in ("pair", "unseen", "contact")
    assert s.dtCollision == pytest.approx(yade.O.dt) and s.collisionSpeed >= 10.0 * 0.99
    assert s.collisionPair[0] >= 0
    for bad in (0.5, -1.0, float("nan")):
        with pytest.raises(ValueError, match="nCollision"):
            DepthTimeStepper(nCollision=bad)
    DepthTimeStepper(nCollision=0)  # off


@pytest.mark.slow
def test_an_impact_at_10ms_onto_a_settled_bed_stays_stable(yade):
    """The stability matrix's case: the step stays below the exact limit of the state the stepper read through the
    impact (12 samples over the run, the quick grid takes 1) and the energy tracker's total does not grow
    by more than 5 % of the impactor's kinetic energy above the model's own drift."""
    from yade_nsd.study import matrix
    rows = matrix.run_case("impact_10ms", "nsd", ("depth",), samples=12)
    r = rows[0]
    assert r["verdict"] == "stable", r
    assert r["dt_over_limit"] <= 1.0, r
