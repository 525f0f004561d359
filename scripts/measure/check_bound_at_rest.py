# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""How fast DepthTimeStepper's check bound moves on the settled 10^4-sphere bed (docs/cost.md).

    scripts/yade-nsd -j1 -n -x scripts/measure/check_bound_at_rest.py [--friction 0] [--steps 40]

Loads yade_nsd.scenes.settled_compacted_bed (cached by scripts/measure/bench_stepper_overhead.py; settled here on first
use), runs 100 steps at update interval 1 and reports how many of the next 100 updates were full estimates and why,
at interval 1 and in auto mode. Then, with checkTolerance 0.5 so that the checks go on (refreshInterval 1000), it
prints per step after a full estimate the largest stiffness ratio (checkRatio) and the check's bound over that
estimate's limit (checkLimit / (dtSpectral * dampingFactor)).
"""
import argparse
import collections
import sys

from yade import O, utils
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--friction", type=float, default=0.0)
p.add_argument("--steps", type=int, default=40, help="steps traced with checkTolerance 0.5")
p.add_argument("--settle", type=int, default=10000, help="as bench_stepper_overhead.py")
a = p.parse_args(sys.argv[1:])
scenes.settled_compacted_bed(22, 21, friction=a.friction, steps=a.settle,
                             progress=lambda i: print(f"  settling: {i}/{a.settle} steps", flush=True))
ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
for interval in (1, 0):
    ts.timeStepUpdateInterval = interval
    O.run(100, True)
    why, n0, f0 = collections.Counter(), ts.updates, ts.fullUpdates
    for _ in range(100):
        O.step()
        why["checked" if ts.checked else ts.fullReason] += 1
    print(f"interval {interval or 'auto'}: {ts.updates - n0} updates in 100 steps, {ts.fullUpdates - f0} full;"
          f" {dict(why)}; kinetic energy {utils.kineticEnergy():.2e} J", flush=True)
ts.timeStepUpdateInterval, ts.checkTolerance, ts.refreshInterval = 1, 0.5, 1000
limit, trace = None, []
for k in range(a.steps):
    O.step()
    if not ts.checked:
        limit = ts.dtSpectral * ts.dampingFactor if ts.converged else None
        trace.append(f"{k}: full ({ts.fullReason})")
    else:
        trace.append(f"{k}: ratio {ts.checkRatio:.3f} bound {ts.checkLimit / limit if limit else float('nan'):.3f}")
print("\n".join(trace))
O.exitNoBacktrace()
