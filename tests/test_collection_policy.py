# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Which updates DepthTimeStepper has its ContactCollector read the contacts for (nsd::UpdatePredictor): only those
predicted to be full estimates. A collection for an update that is then checked is wasted (a third of a step at
rest: docs/cost.md); a full estimate without one scans."""
from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)


def replay(kinds, tolerance, refresh):
    """The documented rule, computed independently of the C++: per update (iteration, full, collision, margin,
    checkable), whether the loop before the next update (at interval 1: the next iteration) collects. Certainly
    full: the last full estimate not checkable (DepthTimeStepper.checkable), or refreshInterval steps since it. Else, after a full
    estimate: the kind that followed the last full estimate of the same collision state (at first: a full one); after
    a checked update: a full estimate if its margin minus its fall since the update before is not positive (a full
    estimate's margin: checkTolerance)."""
    full_after, last, margin, fall, collect, full_it, checkable = [True, True], None, 0.0, 0.0, [], None, False
    for it, full, collision, m, ok in kinds:
        if last is not None and last[0]:
            full_after[int(last[1])] = full
        if full:
            full_it, checkable = it, ok
        m = tolerance if full else m
        fall = 0.0 if full else margin - m
        margin, last = m, (full, collision)
        predicted = full_after[int(collision)] if full else not (margin - fall > 0)
        collect.append(not checkable or it + 1 - full_it >= refresh or predicted)
    return collect


def test_the_loop_collects_only_for_updates_predicted_full(yade, tmp_path, monkeypatch):
    """A settled bed at interval 1, from the stepper's first update after O.load: an update has a collection exactly
    where the rule predicted one, a full estimate reads the loop's collection where there is one and scans where
    there is none, and the updates are both full and checked (the rule is exercised both ways)."""
    from yade_nsd import scenes
    from yade.wrapper import DepthTimeStepper
    O = yade.O
    monkeypatch.setenv("YADE_NSD_CACHE", str(tmp_path))
    scenes.settled_compacted_bed(6, 5, steps=3000)  # saved, then loaded: the stepper starts afresh
    ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
    ts.timeStepUpdateInterval = 1
    kinds, had = [], []
    for _ in range(300):
        c0, it = ts.collections, O.iter
        O.step()
        had.append(ts.collections - c0)
        kinds.append((it, not ts.checked, ts.governing == "collision", ts.checkMargin, ts.checkable))
        if not ts.checked:
            assert ts.contactSource == ("loop" if had[-1] else "scan")
    predicted = replay(kinds, ts.checkTolerance, ts.refreshInterval)
    assert had[0] == 0  # the first update installs the collector: nothing was collected for it
    assert had[1:] == [int(p) for p in predicted[:-1]]
    full = [k[1] for k in kinds]
    assert 0 < sum(full) < len(kinds), (sum(full), len(kinds))
    # both ways: a collection skipped after a full estimate, one made after a checked update
    assert any(f and not p for f, p in zip(full, predicted)) and any(not f and p for f, p in zip(full, predicted))
    # the old rule (collect after every full estimate) on the same updates wastes more collections
    old_waste = sum(1 for a, b in zip(full, full[1:]) if a and not b)
    new_waste = sum(1 for p, b in zip(predicted, full[1:]) if p and not b)
    scans, old_scans = (sum(1 for p, b in zip(rule, full[1:]) if not p and b) for rule in (predicted, full))
    print(f"{sum(full)} full of {len(kinds)}; wasted collections: old rule {old_waste}, predicted {new_waste};"
          f" scans: old rule {old_scans}, predicted {scans}")
    assert new_waste < old_waste
