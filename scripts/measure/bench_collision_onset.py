# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Cost of DepthTimeStepper's collision criterion on the ~10^4-sphere compacted bed of
scripts/measure/bench_stepper_overhead.py, at interval 1: the stepper's own time with the criterion on (nCollision 7,
collisionTolerance 0 and 0.01) and off (nCollision 0), over the other engines' time, in alternating batches.

    scripts/yade-nsd -j1 -n -x scripts/measure/bench_collision_onset.py [--state rest|motion] [--friction 0.5] [--rounds 4]

rest: the bed after 300 steps of calming (NewtonIntegrator damping 0.8). motion: the same bed with every sphere
given a random velocity of --speed (default 0.05 m/s, fixed seed) and the damping off, at the start of each batch
(so that every batch sees the same motion). Times: engines' execTime (wall ns) of a -j1 run, in ratios within a
batch (robust to the shared machine's drift); the criterion's cost is the difference of the stepper's time with
and without it in the same round. For CPU-time shares per function, run it under `perf record -g`.
The warmed bed is cached in /tmp (--cache) so that profilers can attach to the measured steps only.
"""
import argparse
import os
import random
import statistics
import sys
import time

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22)
p.add_argument("--layers", type=int, default=21)
p.add_argument("--rounds", type=int, default=4)
p.add_argument("--steps", type=int, default=20)
p.add_argument("--friction", type=float, default=0.0)
p.add_argument("--states", default="rest,motion", help="rest, motion or both (comma-separated)")
p.add_argument("--speed", type=float, default=0.05)
p.add_argument("--cases", default="0:0,7:0,7:0.01", help="nCollision:collisionTolerance,...")
p.add_argument("--cache", default="/tmp")
a = p.parse_args(sys.argv[1:])
cases = [tuple(float(x) for x in c.split(":")) for c in a.cases.split(",")]

path = os.path.join(a.cache, f"onset_bed_{a.n}_{a.layers}_{a.friction:g}.yade.gz")
if not os.path.exists(path):
    scenes.compacted_bed(a.n, a.layers, friction=a.friction)
    scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
    O.run(300, True)
    O.save(path)
O.load(path)
O.saveTmp("warm")
print(f"{len(O.bodies)} bodies, {sum(1 for i in O.interactions if i.isReal)} contacts, "
      f"{len(O.interactions)} interactions (potential too), dt {O.dt:.3e}", flush=True)


def batch(state, nc, tol):
    O.loadTmp("warm")
    ts = [e for e in O.engines if isinstance(e, DepthTimeStepper)][0]
    ts.nCollision, ts.collisionTolerance, ts.timeStepUpdateInterval = nc, tol, 1
    if state == "motion":
        rnd = random.Random(3)
        for b in O.bodies:
            if b.dynamic:
                b.state.vel = (rnd.gauss(0, a.speed), rnd.gauss(0, a.speed), rnd.gauss(0, a.speed))
        for e in O.engines:
            if type(e).__name__ == "NewtonIntegrator":
                e.damping = 0
    O.run(2, True)
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    c0 = time.process_time()
    O.run(a.steps, True)
    cpu = time.process_time() - c0
    others = sum(e.execTime for e in O.engines if e is not ts and type(e).__name__ != "InsertionSortCollider")
    O.timingEnabled = False
    return ts.execTime / a.steps, others / a.steps, cpu / a.steps, ts.governing, ts.collisionSource


res = {(st, c): [] for st in a.states.split(",") for c in cases}
for r in range(a.rounds):
    for k in res:
        res[k].append(batch(k[0], *k[1]))
    print(f"round {r + 1}: " + ", ".join(f"{k}: stepper {v[-1][0] / 1e6:.2f} ms, others {v[-1][1] / 1e6:.1f} ms, "
                                         f"{v[-1][3]} {v[-1][4]}" for k, v in res.items()), flush=True)
for st in a.states.split(","):
    base = res[(st, cases[0])]
    print(f"\n{st}, friction {a.friction:g}, interval 1, medians over {a.rounds} rounds of {a.steps} steps (execTime, ms per step):")
    for c in cases:
        v = res[(st, c)]
        t = statistics.median(x[0] for x in v) / 1e6
        ot = statistics.median(x[1] for x in v) / 1e6
        share = statistics.median(x[0] / x[1] for x in v)
        crit = statistics.median((x[0] - b[0]) / x[1] for x, b in zip(v, base))
        print(f"  nCollision {c[0]:g} tol {c[1]:g}: stepper {t:.3f} ms, others {ot:.1f} ms, stepper/others {100 * share:.2f} %, "
              f"(stepper - stepper at nCollision {cases[0][0]:g} tol {cases[0][1]:g}) / others {100 * crit:.2f} %")
sys.stdout.flush()
O.exitNoBacktrace()
