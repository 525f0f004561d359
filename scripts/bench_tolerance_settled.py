"""What DepthTimeStepper.collisionTolerance costs on a settled bed (issue 9 item 2's goal: < 2 %): the
stepper's own time over the other engines' time (execTime, median of 8 alternating rounds of 200 steps at
interval 1) with collisionTolerance 0 and 0.01, on hard_cases' quick settled bed (130 bodies).

    scripts/yade-nsd -n -x scripts/bench_tolerance_settled.py
"""
import statistics
from yade import O
from yade.wrapper import DepthTimeStepper
from yade_nsd import hard_cases, scenes
hard_cases._poured_bed("nsd", True, hard_cases.DEFAULT)
O.saveTmp("t.settled")
O.timingEnabled = True
share = {0.0: [], 0.01: []}
for r in range(8):
    for tol in share:
        O.loadTmp("t.settled")
        O.timingEnabled = True
        ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, collisionTolerance=tol))
        O.run(20, True)
        for e in O.engines:
            e.execTime = 0
        O.run(200, True)
        others = sum(e.execTime for e in O.engines if e is not ts and type(e).__name__ != "InsertionSortCollider")
        share[tol].append(ts.execTime / others)
for tol, v in share.items():
    print("settled bed, interval 1, collisionTolerance", tol, "stepper/others median %.2f %%" % (100 * statistics.median(v)), "n", len(O.bodies), flush=True)
