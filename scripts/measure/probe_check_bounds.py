# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""How far DepthTimeStepper's checked updates' bounds fall below the last full estimate's limit, and the windows
that follow them, on one scene of the time-to-solution benchmark run from its start to a simulated time.

    scripts/yade-nsd -j1 -n -x scripts/measure/probe_check_bounds.py facet_pour-300 0.02
    scripts/yade-nsd -j1 -n -x scripts/measure/probe_check_bounds.py pour-5-4 0.02264 --interval 1

SCENE: the label of a scene of the grid (yade_nsd.time_to_solution.GRIDS, --grid quick or full), law nsd unless
--law; TIME: the simulated time [s] to run to. --interval: DepthTimeStepper.timeStepUpdateInterval (0, the default's
automatic one). A window is the steps from an update to the next one. The last full estimate's limit is its
estimateLimit (damped where the contacts are). Prints lines `CHECKS ...`: the
updates by kind, the windows of one step and what preceded them, the deciles of a checked update's checkLimit over the
last full estimate's limit, and of a full estimate's limit over the one before it (those with a finite ratio: not the
first), and the windows by length.
"""
import argparse
import collections
import math
import sys

from yade import O

from yade_nsd.study import time_to_solution as T

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("scene")
p.add_argument("until", type=float)
p.add_argument("--law", default="nsd")
p.add_argument("--grid", default="quick", choices=sorted(T.GRIDS))
p.add_argument("--interval", type=int, default=0)
a = p.parse_args(sys.argv[1:])
try:
    scene = T.grid_scene(a.scene, a.law, a.grid)
except ValueError as e:
    sys.exit(f"probe_check_bounds.py: {e}")
scene.build()
st = T.install("depth", O.dt)
st.timeStepUpdateInterval = a.interval


def deciles(xs):
    xs = sorted(x for x in xs if math.isfinite(x))
    if not xs:
        return "none"
    return " ".join(f"{xs[min(len(xs) - 1, int(q * len(xs)))]:.3f}" for q in (0.1, 0.5, 0.9)) + f" (min {xs[0]:.3f}, {len(xs)})"


updates, last_limit = st.updates, math.nan
rows = []  # (iteration of the update, 'checked' or the full reason, its ratio)
while O.time < a.until:
    O.step()
    if st.updates == updates:
        continue
    updates = st.updates
    it = O.iter - 1  # the update ran in the step just taken
    if st.checked:
        rows.append((it, "checked", st.checkLimit / last_limit))
    else:
        limit = st.estimateLimit
        rows.append((it, st.fullReason, limit / last_limit))
        last_limit = limit
kinds = collections.Counter(r[1] for r in rows)
# the window after each update: the steps to the next one
one_step = [rows[k] for k in range(len(rows) - 1) if rows[k + 1][0] - rows[k][0] == 1]
after_check = [r for r in one_step if r[1] == "checked"]
print(f"CHECKS {a.scene} {a.law} interval {a.interval}: {O.iter} steps to {O.time:.6g} s, {len(rows)} updates "
      f"{dict(kinds.most_common())}", flush=True)
print(f"CHECKS windows of one step: {len(one_step)} of {len(rows) - 1}; after a checked update {len(after_check)}, "
      f"of them with the bound under 0.7 of the last limit {sum(1 for r in after_check if r[2] < 0.7)}", flush=True)
lengths = collections.Counter(rows[k + 1][0] - rows[k][0] for k in range(len(rows) - 1))
print(f"CHECKS windows by length (steps: count): {dict(sorted(lengths.items()))}", flush=True)
print(f"CHECKS checked bound / last limit, deciles 10 50 90 %: {deciles(r[2] for r in rows if r[1] == 'checked')}", flush=True)
full = [r[2] for r in rows if r[1] != "checked"]
print(f"CHECKS full limit / the one before, deciles 10 50 90 %: {deciles(full)}; within 5 %: "
      f"{sum(1 for x in full if x >= 0.95)}", flush=True)
O.exitNoBacktrace()
