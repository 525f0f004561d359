# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""One policy on one scene of the time-to-solution benchmark, from its start, for a given number of steps: for
instruction counts under callgrind, and what DepthTimeStepper's updates were.

    scripts/callgrind-yade OUT 'yade::Scene::moveToNextTimeStep*' -j1 -n -x scripts/measure/probe_time_to_solution.py pour-5-4 depth 1500
    scripts/yade-nsd -j1 -n -x scripts/measure/probe_time_to_solution.py facet_pour-300 gsts:0.8@100 932

SCENE: the label of a scene of the quick grid (yade_nsd.time_to_solution.GRIDS), law nsd unless --law; POLICY: as
the benchmark names them ('depth', 'gsts:0.8@100', ...; a fixed step is a fraction of the scene's own O.dt, not of
the benchmark's base step). Prints one line `PROBE ...` with the steps, simulated time and, for DepthTimeStepper,
its updates, full estimates, collections, why the others were full (fullReason) and the power-iteration sweeps of
the full estimates.
"""
import argparse
import collections
import sys

from yade import O

from yade_nsd.study import time_to_solution as T

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("scene")
p.add_argument("policy")
p.add_argument("steps", type=int)
p.add_argument("--law", default="nsd")
a = p.parse_args(sys.argv[1:])
scene = next((s for s in T.GRIDS["quick"] if s.label == a.scene and s.law == a.law), None)
if scene is None:
    sys.exit(f"probe_time_to_solution.py: no quick scene {a.scene!r} with law {a.law!r}: "
             + ", ".join(sorted({s.label for s in T.GRIDS['quick']})))
scene.build()
st = T.install(a.policy, O.dt)
depth = st is not None and hasattr(st, "fullUpdates")
reasons, sweeps, updates = collections.Counter(), collections.Counter(), 0
for _ in range(a.steps):
    O.step()
    if depth and st.updates != updates:
        updates = st.updates
        reasons["checked" if st.checked else st.fullReason] += 1
        if not st.checked:
            sweeps[st.sweeps] += 1
line = f"PROBE {a.scene} {a.law} {a.policy}: {a.steps} steps to {O.time:.6g} s"
if depth:
    line += (f"; {st.updates} updates, {st.fullUpdates} full, {st.collections} collections; updates by kind "
             f"{dict(reasons.most_common())}; full estimates by sweeps {dict(sorted(sweeps.items()))}")
print(line, flush=True)
O.exitNoBacktrace()
