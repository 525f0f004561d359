# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""One policy on one scene of the time-to-solution benchmark, stepped one step at a time from its start to a
simulated time: the mechanical energy's change since the first step and the kinetic energy there, for comparing
policies (and a fine fixed step) at the same simulated time, where the benchmark's chunked runs may end a few steps
apart.

    scripts/yade-nsd -j1 -n -x scripts/measure/probe_outcome_at_time.py column_1d-100 hm 0.03819 depth
    scripts/yade-nsd -j1 -n -x scripts/measure/probe_outcome_at_time.py column_1d-100 hm 0.03819 fixed:0.05

SCENE LAW: a scene of the quick grid (yade_nsd.time_to_solution.GRIDS) and its law; TIME [s]: the run stops at the
first step reaching it; POLICY: as the benchmark names them (a fixed step is a fraction of the scene's own O.dt).
Prints one line `OUTCOME ...`: the steps, the time of the last step's start, the mechanical energy's change
(verdict.mechanical_energy, at that step's start) and the kinetic energy after it.
"""
import argparse
import sys

from yade import O

from yade_nsd import measure, verdict
from yade_nsd.study import time_to_solution as T

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("scene")
p.add_argument("law")
p.add_argument("time", type=float)
p.add_argument("policy")
a = p.parse_args(sys.argv[1:])
label, law, until, policy = a.scene, a.law, a.time, a.policy
try:
    scene = T.grid_scene(label, law)
except ValueError as e:
    sys.exit(f"probe_outcome_at_time.py: {e}")
scene.build()
T.install(policy, O.dt)
O.trackEnergy = True  # (the NSD law's elastic energy, which mechanical_energy reads)
before = verdict.motion()
O.step()
mech0, n = verdict.mechanical_energy(before), 1
while True:
    before, start = verdict.motion(), O.time
    O.step()
    n += 1
    if O.time >= until:
        break
kinetic = measure.kinetic_energy()  # translational
print(f"OUTCOME {label} {law} {policy}: {n} steps, last step from {start:.7g} s, mechanical energy change "
      f"{verdict.mechanical_energy(before) - mech0:.6e} J, kinetic energy {kinetic:.6e} J", flush=True)
O.exitNoBacktrace()
