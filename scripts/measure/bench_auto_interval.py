# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Updates and CPU time of DepthTimeStepper over a pour-then-rest run, automatic interval against interval 1.

    scripts/yade-nsd -j1 -n -x scripts/measure/bench_auto_interval.py [--n 6 --layers 6] [--friction 0.5] [--intervals 0 1]

The scene of tests/test_auto_interval.py: n x n x layers spheres poured into a box (lattice spread by 1.1,
NewtonIntegrator damping 0.9), phases 'pour' (3000 steps), 'settle' (14000), 'rest' (3000). Per phase and
interval: the stepper's updates, its CPU time (O.timingEnabled execTime of
the one thread) over the other engines' (collider left out), and the stepper's time per step.
"""
import argparse
import sys

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=6)
p.add_argument("--layers", type=int, default=6)
p.add_argument("--friction", type=float, default=0.0)
p.add_argument("--intervals", type=int, nargs="+", default=[0, 1])
a = p.parse_args(sys.argv[1:])

for interval in a.intervals:
    ids = scenes.bed_3d(a.n, a.layers, radius=0.5e-3, material=scenes.Material(friction=a.friction), en=0.5,
                        damping=0.9, spacing=1.1)
    ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=interval))
    O.timingEnabled = True
    for phase, steps in (("pour", 3000), ("settle", 14000), ("rest", 3000)):
        for e in O.engines:
            e.execTime = 0
        u0, t0 = ts.updates, O.time
        O.run(steps, True)
        others = sum(e.execTime for e in O.engines if e is not ts and type(e).__name__ != "InsertionSortCollider")
        print(f"interval {interval} {phase:6s}: {ts.updates - u0:5d} updates, "
              f"stepper {100 * ts.execTime / others:6.2f} % of the other engines, {ts.execTime / steps / 1e3:8.1f} us/step, "
              f"mean dt {(O.time - t0) / steps:.3e} s, contacts {sum(1 for i in O.interactions if i.isReal)}", flush=True)
O.exitNoBacktrace()
