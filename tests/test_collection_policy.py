# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Which updates DepthTimeStepper's ContactCollector reads the contacts for: the loop before every scheduled update
(at interval 1 the next iteration's, in automatic mode the end of the window), so that no such update scans the
interactions; every update with collect=False scans."""
from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)


def test_every_scheduled_update_reads_the_loops_collection(yade, tmp_path, monkeypatch):
    """A settled bed loaded (the stepper starts afresh): the first update installs the collector and scans; every
    later update, at interval 1 and then automatic, reads the loop's collection. The failing side: with collect off
    every update scans (interval 1)."""
    from yade_nsd import scenes
    from yade.wrapper import DepthTimeStepper
    O = yade.O
    monkeypatch.setenv("YADE_NSD_CACHE", str(tmp_path))
    scenes.settled_compacted_bed(6, 5, steps=3000)  # saved, then loaded: the stepper starts afresh
    ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
    sources = []
    for interval, steps in ((1, 60), (0, 400)):
        ts.timeStepUpdateInterval = interval
        for _ in range(steps):
            u = ts.updates
            O.step()
            if ts.updates > u:
                sources.append(ts.contactSource)
    print(f"{len(sources)} updates in 460 steps: {sources.count('loop')} from the loop")
    assert sources[0] == "scan" and set(sources[1:]) == {"loop"}, sources
    assert ts.collections == len(sources) - 1
    assert len(sources) < 460  # the automatic interval's windows are longer than a step
    ts.collect, ts.timeStepUpdateInterval, c = False, 1, ts.collections
    for _ in range(20):
        O.step()
        assert ts.contactSource == "scan"
    assert ts.collections == c
