# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""collisionTolerance in a gas: a collision must stay within the tolerance while another collision
elsewhere changes the step. YADE's leapfrog takes v += a dt_new across a change of the step (the variable-step
leapfrog: a (dt_old + dt_new)/2), so each change kicks the collision in progress by a (dt_new - dt_old)/2;
a slow collision (0.009 m/s, its step t_c/37 for 1 % at en = 0.5) whose step a fast one (1 m/s) cuts to
about a third realised e up to 1.4 % off in the 32-sphere gas of bench_collision_tolerance.py, and more here.
"""
import pytest

from yade_nsd.study import accuracy

EN = 0.5


def overlapping(offset, tol, interval=1, **attrs):
    """Realised e of the slow and the fast collision of accuracy.overlapping_collisions under
    DepthTimeStepper(collisionTolerance=tol), and the steps the slow one took."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    slow, fast = accuracy.overlapping_collisions(offset, en=EN)
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=interval, collisionTolerance=tol, **attrs))
    rec = accuracy.CollisionRecorder(s)
    while len(rec.collisions) < 2 and O.iter < 10**6:
        O.step()
        rec()
    got = {c["pair"]: c for c in rec.collisions}
    assert set(got) == {slow, fast}, got.keys()
    return got[slow], got[fast]


@pytest.mark.parametrize("tol", [0.01, 0.003])
@pytest.mark.parametrize("offset", [0.1, 0.3, 0.5, 0.7])
def test_a_slow_collision_keeps_its_tolerance_while_a_fast_one_changes_the_step(yade, tol, offset):
    """The fast collision starts `offset` slow collision times after the slow one: both realise e within
    tol (the binary-collision model's promise), and the step did change by more than 2x during the slow one
    (else the test would not test anything). Failed before StepChange and the reserve: the slow one realised
    up to 2.0 % at tol 0.01 and 0.58 % at 0.003."""
    slow, fast = overlapping(offset, tol)
    assert max(slow["steps"]) > 2 * min(slow["steps"]), slow["steps"]
    for c in (slow, fast):
        assert abs(c["e"] - EN) / EN <= tol, (c["pair"], c["e"], len(c["steps"]))


@pytest.mark.parametrize("offset", [0.3, 0.5])
def test_the_correction_runs_between_updates(yade, offset):
    """timeStepUpdateInterval = 2: the step after a change is not an update, the stepper runs in it all the
    same to undo the kick (measured: both collisions within 0.6 % at tol 0.01; not run before the change)."""
    slow, fast = overlapping(offset, 0.01, interval=2)
    assert max(slow["steps"]) > 2 * min(slow["steps"]), slow["steps"]
    for c in (slow, fast):
        assert abs(c["e"] - EN) / EN <= 0.01, (c["pair"], c["e"], len(c["steps"]))
