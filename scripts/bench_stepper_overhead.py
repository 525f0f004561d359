"""Overhead of DepthTimeStepper per update, relative to one simulation step, on a ~10^4-sphere bed.

    scripts/yade-nsd -n -x scripts/bench_stepper_overhead.py [--n 22 --layers 21] [--rounds 6] [--steps 20]

A 3-D bed (yade_nsd.scenes.bed_3d) is compacted by inflating the radii 3 % so that every sphere has
several contacts from the start; NewtonIntegrator's damping keeps the motion small. With
O.timingEnabled the engines' execTime is read; rounds alternate the update interval (1, 10, 100) and
report, for each, the stepper's time per step over the time of all the other engines per step, measured
in the same rounds. The goal of issue 3 is <= 3 % at interval 1.
"""
import argparse
import statistics
import sys
import time

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22, help="spheres per layer side")
p.add_argument("--layers", type=int, default=21, help="layers")
p.add_argument("--rounds", type=int, default=6)
p.add_argument("--steps", type=int, default=20, help="steps per interval per round")
p.add_argument("--friction", type=float, default=0.0, help="friction angle [rad]")
p.add_argument("--max-sweeps", type=int, default=None, help="DepthTimeStepper.maxSweeps (default: its own)")
a = p.parse_args(sys.argv[1:])

ids = scenes.bed_3d(a.n, a.layers, material=scenes.Material(friction=a.friction), en=0.5, damping=0.8)
for i in ids:  # compaction: overlaps with the neighbours from the first step
    b = O.bodies[i]
    b.shape.radius *= 1.03
ts = DepthTimeStepper(timeStepUpdateInterval=1)
if a.max_sweeps:
    ts.maxSweeps = a.max_sweeps
O.engines = O.engines[:1] + [ts] + O.engines[1:]
O.dynDt = True
print(f"{len(ids)} spheres; warming up ...", flush=True)
O.run(50, True)
contacts = sum(1 for i in O.interactions if i.isReal)
print(f"{contacts} contacts ({2 * contacts / len(ids):.1f} per sphere), dt = {O.dt:.3e} s, governing {ts.governing}", flush=True)

O.timingEnabled = True
share = {1: [], 10: [], 100: []}
t0 = time.time()
for r in range(a.rounds):
    for interval in share:
        ts.timeStepUpdateInterval = interval
        steps = max(a.steps, interval)
        for e in O.engines:
            e.execTime = 0
        O.run(steps, True)
        own = ts.execTime
        rest = sum(e.execTime for e in O.engines if e is not ts)
        share[interval].append(own / rest)
    print(f"  round {r + 1}/{a.rounds}: " + ", ".join(f"interval {k}: {100 * v[-1]:.2f} %" for k, v in share.items())
          + f"  ({time.time() - t0:.0f} s)", flush=True)
print("\nDepthTimeStepper time / time of all other engines, per step (median over rounds):")
for k, v in share.items():
    print(f"  timeStepUpdateInterval={k:4d}: {100 * statistics.median(v):6.2f} %")
print(f"last update: {ts.governing}, sweeps {ts.sweeps}, converged {ts.converged}, contacts {ts.contacts}")
sys.stdout.flush()
O.exitNoBacktrace()
