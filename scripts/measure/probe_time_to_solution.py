# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""One policy on one scene of the time-to-solution benchmark, from its start, for a given number of steps or to a
simulated time: for instruction counts under callgrind, and what DepthTimeStepper's updates were.

    scripts/callgrind-yade OUT 'yade::Scene::moveToNextTimeStep*' -j1 -n -x scripts/measure/probe_time_to_solution.py pour-5-4 depth 1500
    scripts/callgrind-yade OUT 'yade::Scene::moveToNextTimeStep*' -j1 -n -x scripts/measure/probe_time_to_solution.py pour-5-4 depth --until 0.02264 --law hm
    scripts/yade-nsd -j1 -n -x scripts/measure/probe_time_to_solution.py facet_pour-3000 depth 5000 --grid full --every 500
    scripts/yade-nsd -j1 -n -x scripts/measure/probe_time_to_solution.py facet_pour-300 gsts:0.8@100 932

SCENE: the label of a scene of the grid (yade_nsd.time_to_solution.GRIDS, --grid quick or full), law nsd unless
--law; POLICY: as the benchmark names them ('depth', 'gsts:0.8@100', ...; a fixed step is a fraction of the scene's
own O.dt, not of the benchmark's base step). STEPS, or --until a simulated time [s] (the first step at or past it).
Prints one line `PROBE ...` with the steps, simulated time, the kinetic energy at the end and, for
DepthTimeStepper, its updates, collections, what governed them and the power-iteration sweeps of the updates. --every N: a line `SHARE ...` per N steps, the stepper engine's
execTime over all engines' (O.timingEnabled) in them, with the contacts at their end and the updates in them.
--trace: a line `TRACE ...` per DepthTimeStepper update: its iteration, the steps to the next update, O.dt, governing,
sweeps, converged and estimateLimit.
"""
import argparse
import collections
import sys

from yade import O

from yade_nsd.study import time_to_solution as T

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("scene")
p.add_argument("policy")
p.add_argument("steps", type=int, nargs="?", default=None)
p.add_argument("--until", type=float, default=None, help="run to this simulated time [s] instead of STEPS")
p.add_argument("--law", default="nsd")
p.add_argument("--grid", default="quick", choices=sorted(T.GRIDS))
p.add_argument("--every", type=int, default=0, help="print the stepper's share of the engines' time every N steps")
p.add_argument("--trace", action="store_true", help="print a line per DepthTimeStepper update")
a = p.parse_args(sys.argv[1:])
if (a.steps is None) == (a.until is None):
    sys.exit("probe_time_to_solution.py: give STEPS or --until TIME (one of them)")
try:
    scene = T.grid_scene(a.scene, a.law, a.grid)
except ValueError as e:
    sys.exit(f"probe_time_to_solution.py: {e}")
scene.build()
st = T.install(a.policy, O.dt)
depth = st is not None and hasattr(st, "startUp")
if a.every:
    O.timingEnabled = True
governing, sweeps, updates = collections.Counter(), collections.Counter(), 0
chunk_updates = 0


def share_line():
    total = sum(e.execTime for e in O.engines)
    own = st.execTime if st is not None else 0
    contacts = sum(1 for i in O.interactions if i.isReal)
    print(f"SHARE {O.iter} steps, {O.time:.6g} s: stepper {own / total if total else float('nan'):.3f} of the engines' "
          f"time, {contacts} contacts, {chunk_updates} updates", flush=True)
    for e in O.engines:
        e.execTime = 0


n = 0
while (O.time < a.until) if a.until is not None else (n < a.steps):
    O.step()
    n += 1
    if depth and st.updates != updates:
        updates = st.updates
        chunk_updates += 1
        governing[st.governing] += 1
        if a.trace:  # (the update ran at O.iter - 1)
            print(f"TRACE {O.iter - 1} next {st.nextUpdate - (O.iter - 1)} dt {O.dt:.4e} {st.governing}; sweeps {st.sweeps} "
                  f"converged {st.converged} estimateLimit {st.estimateLimit:.4e}", flush=True)
        sweeps[st.sweeps] += 1
    if a.every and n % a.every == 0:
        share_line()
        chunk_updates = 0
kinetic = sum(0.5 * b.state.mass * b.state.vel.squaredNorm() for b in O.bodies if b and b.dynamic)
line = f"PROBE {a.scene} {a.law} {a.policy}: {n} steps to {O.time:.6g} s, kinetic energy {kinetic:.8g} J"
if depth:
    line += (f"; {st.updates} updates, {st.collections} collections; updates by governing "
             f"{dict(governing.most_common())}; updates by sweeps {dict(sorted(sweeps.items()))}")
print(line, flush=True)
O.exitNoBacktrace()
