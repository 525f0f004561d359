# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""How far DepthTimeStepper's full estimate moves from step to step on a settled bed (docs/cost.md).

    scripts/yade-nsd -j1 -n -x scripts/measure/check_sweeps_at_rest.py [N LAYERS] [--friction 0] [--updates 200]

Loads yade_nsd.scenes.settled_compacted_bed(N, LAYERS) (default 10 x 10 x 8, 800 spheres; settled here on first use,
cached), updates at every step (interval 1) and prints, over --updates updates after
50 more, how many power-iteration sweeps each took (the minimum is 2), how many converged, and the relative change
of dtSpectral from one update to the next (median and largest).
"""
import argparse
import collections
import statistics
import sys

from yade import O, utils
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("n", type=int, nargs="?", default=10, help="spheres per layer side")
p.add_argument("layers", type=int, nargs="?", default=8)
p.add_argument("--friction", type=float, default=0.0)
p.add_argument("--updates", type=int, default=200)
a = p.parse_args(sys.argv[1:])
scenes.settled_compacted_bed(a.n, a.layers, friction=a.friction,
                             progress=lambda i: print(f"  settling: {i}/10000 steps", flush=True))
ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
ts.timeStepUpdateInterval = 1
O.run(50, True)
sweeps, converged, dts = collections.Counter(), 0, []
for _ in range(a.updates):
    O.step()
    sweeps[ts.sweeps] += 1
    converged += ts.converged
    dts.append(ts.dtSpectral)
change = [abs(y / x - 1) for x, y in zip(dts, dts[1:])]
print(f"{len(O.bodies)} bodies, {ts.contacts} contacts, friction {a.friction:g}, kinetic energy {utils.kineticEnergy():.2e} J:"
      f" sweeps per update {dict(sorted(sweeps.items()))}, converged {converged} of {a.updates};"
      f" dtSpectral's change per update: median {statistics.median(change):.2e}, largest {max(change):.2e}", flush=True)
O.exitNoBacktrace()
