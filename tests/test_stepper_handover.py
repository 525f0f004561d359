# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper reads the current contacts in every situation: after O.load (no penetration depth yet),
with the stepper before or after InteractionLoop, at iteration 0 and after O.resetTime(); a criterion that
cannot be computed is reported, never silently replaced."""
import math

import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R = 0.5e-3


def settled_bed(yade, friction=0.5):
    from yade_nsd import scenes
    scenes.bed_3d(4, 5, radius=R, material=scenes.Material(friction=friction), en=0.5, damping=0.5)
    for _ in range(300):
        yade.O.run(1000, True)
        if yade.utils.unbalancedForce() < 1e-3:
            break
    yade.O.engines[-1].damping = 0.0


def contact_governed(ts):
    return ts.governing.split("+")[0] in ("spectral", "gershgorin")


def test_frictional_bed_after_load_keeps_the_contact_criterion(yade, tmp_path):
    """After O.load, ScGeom.penetrationDepth is NaN until a step has run: the lever arms come from the
    contact points, so the first update still sees the contacts and their rotations."""
    from yade_nsd import scenes, stability
    settled_bed(yade)
    O = yade.O
    scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    O.run(20, True)
    assert contact_governed(O.engines[1]) and O.engines[1].rotations
    f = str(tmp_path / "bed.yade")
    O.save(f)
    O.load(f)
    assert any(math.isnan(I.geom.penetrationDepth) for I in O.interactions if I.isReal)  # the situation
    ts = O.engines[1]
    O.step()
    assert ts.rotations and ts.contacts == sum(1 for I in O.interactions if I.isReal)
    assert contact_governed(ts), ts.governing
    assert ts.contactError == ""
    assert O.dt <= stability.scene_critical_dt(O)


def test_a_criterion_that_cannot_be_computed_is_reported_and_dt_kept(yade):
    from yade_nsd import scenes
    settled_bed(yade)
    O = yade.O
    # every update a full estimate (refreshInterval 1): a scan reads the NaN (a checked update reads no kn)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, collect=False, refreshInterval=1))
    O.run(5, True)
    assert ts.contactError == ""
    dt = O.dt
    bad = next(I for I in O.interactions if I.isReal)
    bad.phys.kn = float("nan")
    O.step()  # the stepper, before InteractionLoop, scans the NaN
    assert "kn" in ts.contactError and f"{bad.id1}-{bad.id2}" in ts.contactError
    assert ts.governing == "" and O.dt == dt  # not replaced by Rayleigh or anything else
    O.step()  # the law has recomputed kn: the report clears
    assert ts.contactError == "" and contact_governed(ts)


def test_a_non_finite_stiffness_the_law_computes_ends_the_checks(yade):
    """Between full estimates the law's check reads each contact's stiffness: one that is not finite (a NaN
    Hertz coefficient here) bounds nothing, so the next update is a full estimate, which reports it and
    keeps O.dt. The failing side: with the NaN dropped by the check's max(), the update would stay a
    checked one and report nothing."""
    from yade_nsd import scenes
    settled_bed(yade)
    O = yade.O
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    O.run(30, True)
    assert ts.checked and ts.contactError == ""
    bad = next(I for I in O.interactions if I.isReal)
    kno, bad.phys.kno = bad.phys.kno, float("nan")
    O.step()  # the update (before the loop) as before; then the loop computes a NaN kn
    dt = O.dt
    O.step()  # the update sees it
    assert not ts.checked and ts.fullReason == "new contacts"
    assert "kn" in ts.contactError and f"{bad.id1}-{bad.id2}" in ts.contactError
    assert O.dt == dt
    bad.phys.kno = kno


def column_with_stepper(yade, position, interval):
    """A preloaded 1-D column whose contacts exist, with a stepper before (position 'before') or after
    ('after') InteractionLoop."""
    from yade_nsd import scenes
    scenes.column_1d(20, radius=R, en=0.5, preloaded=True)
    O = yade.O
    O.dt = 1e-9
    return insert_stepper(yade, yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=interval), position)


def insert_stepper(yade, ts, position):
    """ts in O.engines right before ('before') or after ('after') InteractionLoop, O.dynDt on."""
    O = yade.O
    loop = next(i for i, e in enumerate(O.engines) if type(e).__name__ == "InteractionLoop")
    at = loop if position == "before" else loop + 1
    O.engines = O.engines[:at] + [ts] + O.engines[at:]
    O.dynDt = True
    return ts


def freeze(yade):
    """NewtonIntegrator dead: the bodies stay where they are, so do the contacts (the check holds)."""
    next(e for e in yade.O.engines if isinstance(e, yade.wrapper.NewtonIntegrator)).dead = True


def frozen_checked_bed(yade):
    """The settled bed under a stepper at interval 1, run 30 steps, then frozen for 3: its updates are checked ones.
    Returns the stepper."""
    from yade_nsd import scenes
    settled_bed(yade)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    yade.O.run(30, True)
    freeze(yade)
    yade.O.run(3, True)
    return ts


@pytest.mark.parametrize("position", ["before", "after"])
def test_first_updates_at_iteration_0_read_the_contacts(yade, position):
    from yade_nsd import stability
    O = yade.O
    ts = column_with_stepper(yade, position, 1)
    for _ in range(3):
        seen = sum(1 for I in O.interactions if I.isReal)  # what a stepper before the loop finds
        O.step()
        real = seen if position == "before" else sum(1 for I in O.interactions if I.isReal)
        if real:  # before the loop, iteration 0 has no interaction yet (the collider creates them)
            assert ts.contacts == real and contact_governed(ts)
            assert O.dt <= stability.scene_critical_dt(O)
    assert ts.contactSource == "loop"


@pytest.mark.parametrize("position", ["before", "after"])
def test_update_after_reset_time_reads_the_current_contacts(yade, position):
    """O.resetTime() in the middle of an update interval puts the next update at iteration 0; a buffer
    collected (and handed over) before must not be taken for it. The contacts are made 100 times stiffer
    in between, so a stale buffer gives a step 10 times above the exact limit."""
    from yade_nsd import stability
    O = yade.O
    ts = column_with_stepper(yade, position, 5)
    O.run(9, True)  # updates at iterations 0 (first), 5; iteration 9 is mid-interval
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= 100
            I.phys.kn *= 100  # what the stepper before the loop reads; the law keeps it so
    O.resetTime()
    assert O.iter == 0
    O.step()
    assert ts.contacts == sum(1 for I in O.interactions if I.isReal)
    assert contact_governed(ts)
    assert O.dt <= stability.scene_critical_dt(O)
    assert ts.contactSource == "scan"
    # and the hand-over resumes: a later full estimate (one predicted, a refresh at the latest) reads the loop's collection
    while ts.contactSource != "loop" and O.iter <= ts.refreshInterval + 5:
        O.step()
    assert ts.contactSource == "loop" and O.dt <= stability.scene_critical_dt(O), (O.iter, ts.contactSource)


def test_a_dead_stepper_stops_the_watch_and_a_revived_one_estimates_again(yade):
    """The law's watch (the check's side of the law, about a third of its work: docs/cost.md) runs only up to
    the loop the stepper's next update follows (watchUntil), so a dead stepper's lapses within one update
    interval. Revived after loops that were not watched, the stepper cannot check against its last estimate:
    a full estimate ('last loop not seen'), then checks again. The failing side: with the watch running on
    while the stepper is dead, the revived update of this frozen bed is a checked one."""
    O = yade.O
    ts = frozen_checked_bed(yade)
    assert ts.checked, ts.fullReason
    assert ts.watchUntil == O.iter - 1  # the stepper runs before the loop: its next update follows this loop
    ts.dead = True
    O.run(5, True)  # loops the stepper does not read: not watched
    ts.dead = False
    O.step()
    assert not ts.checked and ts.fullReason == "last loop not seen"
    O.step()
    assert ts.checked, ts.fullReason


def test_reset_time_right_after_an_estimate_at_iteration_0_is_not_checked(yade):
    """O.resetTime() before any loop the check reads has been watched (interval 5, the stepper before the loop:
    only the loop of iteration 4 is watched) finds the watch's slots empty, as fresh as the iteration: the
    update at the new iteration 0 must not be checked against the estimate made at the old iteration 0 (the
    contacts are made 100 times stiffer in between: a checked update would keep a step 10 times above the limit)."""
    from yade_nsd import scenes, stability
    settled_bed(yade)
    O = yade.O
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=5))
    O.run(50, True)  # converged
    O.resetTime()
    O.run(2, True)  # a full estimate at iteration 0 (before the last one's: refresh), checkable; then loop 1
    assert ts.fullUpdates and ts.converged and ts.watchUntil == 4
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= 100
            I.phys.kn *= 100
    O.resetTime()
    O.step()
    assert not ts.checked, ts.governing
    assert O.dt <= stability.scene_critical_dt(O)


@pytest.mark.parametrize("position", ["before", "after"])
def test_at_interval_10_the_loop_before_each_update_is_watched_and_checks_pass(yade, position):
    """At a fixed interval the law watches only the loop the next update follows (watchUntil: iteration
    N - 1 with the stepper before InteractionLoop, N after it). On a frozen bed the checks then hold: an
    off-by-one in that window would make every update a full estimate ('last loop not seen')."""
    settled_bed(yade)
    O = yade.O
    freeze(yade)
    ts = insert_stepper(yade, yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=10), position)
    O.run(1, True)
    updates, checked = ts.updates, 0
    for _ in range(60):
        O.step()
        if ts.updates > updates:
            updates = ts.updates
            checked += ts.checked
            nxt = (O.iter - 1) // 10 * 10 + 10  # the next update's iteration
            assert ts.watchUntil == (nxt - 1 if position == "before" else nxt)
    assert checked >= 4, ts.fullReason


def test_raising_the_interval_above_1_makes_the_next_update_a_full_estimate(yade):
    """At interval 1 the check's bound holds for the next step only (closing contacts at their current stiffness);
    at a larger interval it must hold until the next update (closing contacts at the overlap they will reach,
    lookAhead, set at a full estimate). Raised to an interval whose first update follows the one loop watched,
    the check would pass without looking ahead: it is a full estimate ('interval changed'), then checks again."""
    O = yade.O
    ts = frozen_checked_bed(yade)
    while O.iter % 10:
        O.step()
    assert ts.checked, ts.fullReason
    ts.timeStepUpdateInterval = 10  # the next step's iteration is a multiple: an update there, after the loop watched
    O.step()
    assert not ts.checked and ts.fullReason == "interval changed"
    O.run(10, True)
    assert ts.checked, ts.fullReason
