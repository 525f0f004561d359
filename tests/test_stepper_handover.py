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
    # (collect off: every update scans, and the scan reads the NaN set from Python)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, collect=False))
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


def test_a_non_finite_stiffness_the_law_computes_is_reported_from_the_loops_collection(yade):
    """A contact whose stiffness the law computes as NaN (a NaN Hertz coefficient) in the loop that collects for the
    next update: that update reads it from the collection, reports it and keeps O.dt."""
    from yade_nsd import scenes
    settled_bed(yade)
    O = yade.O
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    O.run(30, True)
    assert ts.contactError == "" and ts.contactSource == "loop"
    bad = next(I for I in O.interactions if I.isReal)
    kno, bad.phys.kno = bad.phys.kno, float("nan")
    O.step()  # the update (before the loop) as before; then the loop computes a NaN kn
    dt = O.dt
    O.step()  # the update reads it
    assert ts.contactSource == "loop"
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
    # and the hand-over resumes: the next update (iteration 5) reads the loop's collection
    while ts.contactSource != "loop" and O.iter <= 6:
        O.step()
    assert ts.contactSource == "loop" and O.dt <= stability.scene_critical_dt(O), (O.iter, ts.contactSource)


def test_a_revived_stepper_reads_the_contacts_of_its_own_iteration(yade):
    """A stepper made dead while its collector waits for the next loop, its contacts made 100 times stiffer while it
    is dead: revived, its first update scans (the collection it had asked for is of a loop long past) and sets a step
    below the exact limit, and the next one reads the loop's collection again. The failing side: the step it kept
    through the dead steps is above the exact limit."""
    from yade_nsd import scenes, stability
    settled_bed(yade)
    O = yade.O
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1))
    O.run(30, True)
    ts.dead = True
    O.run(5, True)
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= 100
            I.phys.kn *= 100  # what the stepper before the loop reads; the law keeps it so
    assert O.dt > stability.scene_critical_dt(O)  # the failing side
    ts.dead = False
    O.step()
    assert ts.contactSource == "scan" and O.dt <= stability.scene_critical_dt(O)
    O.step()
    assert ts.contactSource == "loop" and O.dt <= stability.scene_critical_dt(O)


@pytest.mark.parametrize("position", ["before", "after"])
def test_at_interval_10_each_update_reads_the_loop_before_it(yade, position):
    """At a fixed interval the collector reads only the loop the next update follows (iteration N - 1 with the stepper
    before InteractionLoop, N after it): every update after the first reads it - an off-by-one would make every
    update scan."""
    settled_bed(yade)
    O = yade.O
    ts = insert_stepper(yade, yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=10), position)
    O.run(1, True)
    updates, collections = ts.updates, ts.collections
    for _ in range(60):
        O.step()
        if ts.updates > updates:
            updates = ts.updates
            assert ts.contactSource == "loop", O.iter
            assert ts.nextUpdate == (O.iter - 1) // 10 * 10 + 10  # (the update ran at O.iter - 1)
    assert ts.collections - collections == 6
