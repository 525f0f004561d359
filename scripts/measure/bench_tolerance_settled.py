# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What DepthTimeStepper.collisionTolerance costs on a settled bed (goal: < 2 % of a step):
hard_cases' quick settled bed (130 bodies), the stepper at interval 1 with collisionTolerance 0 and 0.01 in
alternating batches of --steps steps on the same scene, from the engines' execTime (wall ns, O.timingEnabled).

    scripts/yade-nsd -j1 -n -x scripts/measure/bench_tolerance_settled.py [--rounds 40] [--steps 200]

Per round and tolerance: the stepper's time per step and the whole step's (all engines). The tolerance's cost
is (stepper with 0.01 - stepper with 0) / (whole step with 0) of the same round; printed per round, then the
median, and last `RESULT tolerance_cost=<median fraction of a step>`.
Instructions instead of time (independent of the machine's load), the stepper's and the whole step's:
    scripts/callgrind-yade out.TOL 'yade::Scene::moveToNextTimeStep*' -j1 -n -x \\
        scripts/measure/bench_tolerance_settled.py --profile TOL --steps 300
for TOL 0 and 0.01 (the 20 steps of the stepper's first estimates are counted too), then `callgrind_annotate --inclusive=yes out.TOL | grep -E 'TOTALS|DepthTimeStepper::action'`.
"""
import argparse
import statistics
import sys

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes
from yade_nsd.study import hard_cases

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--rounds", type=int, default=40)
p.add_argument("--steps", type=int, default=200, help="steps per batch")
p.add_argument("--profile", type=float, default=None, metavar="TOL",
               help="only run --steps steps at this collisionTolerance (no timing), for callgrind")
a = p.parse_args(sys.argv[1:])
TOLS = (0.0, 0.01)

hard_cases._poured_bed("nsd", True, hard_cases.DEFAULT)
# one scene for both: its steps are the same with and without the tolerance (tests/test_collision_tolerance.py),
# so the attribute is switched between batches and both run on the same bodies in the same memory
ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
O.run(20, True)  # its first full estimates


def batch(tol, steps):
    """(stepper, whole step) [ns per step] over `steps` steps at interval 1."""
    ts.collisionTolerance = tol
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    O.run(steps, True)
    O.timingEnabled = False
    return ts.execTime / steps, sum(e.execTime for e in O.engines) / steps


if a.profile is not None:
    batch(a.profile, a.steps)
    print(f"profiled {a.steps} steps at collisionTolerance {a.profile:g}", flush=True)
    O.exitNoBacktrace()

cost = []
print(f"settled bed ({len(O.bodies)} bodies), interval 1, {a.steps} steps per batch; ns per step:", flush=True)
for r in range(a.rounds):
    got = {tol: batch(tol, a.steps) for tol in (TOLS if r % 2 == 0 else TOLS[::-1])}
    (own0, step0), (own1, step1) = got[0.0], got[0.01]
    cost.append((own1 - own0) / step0)
    if r < 10 or r % 10 == 9:
        print(f"  round {r + 1}: stepper {own0:8.0f} (tol 0) {own1:8.0f} (tol 0.01); whole step {step0:8.0f} / {step1:8.0f};"
              f" the tolerance costs {100 * cost[-1]:5.2f} % of a step", flush=True)
print(f"the tolerance's cost: median {100 * statistics.median(cost):.2f} % of a step [{100 * min(cost):.2f}, {100 * max(cost):.2f}]"
      f" over {a.rounds} rounds (goal < 2 %)")
print(f"RESULT tolerance_cost={statistics.median(cost):.4f}")
sys.stdout.flush()
O.exitNoBacktrace()
