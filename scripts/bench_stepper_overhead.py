"""Overhead of DepthTimeStepper, relative to one simulation step, on a ~10^4-sphere bed.

    scripts/yade-nsd -n -x scripts/bench_stepper_overhead.py [--n 22 --layers 21] [--rounds 6] [--steps 20]

A 3-D bed (yade_nsd.scenes.bed_3d) is compacted by inflating the radii 3 % so that every sphere has
several contacts from the start; NewtonIntegrator's damping keeps the motion small. With
O.timingEnabled the engines' execTime (ns) is summed per step. This machine's speed drifts by up to 2x
between batches of steps (shared cores), so each batch's step time is expressed in units of the
NewtonIntegrator's time in the same batch (10^4 bodies: a work that the stepper does not change). Rounds
interleave runs with the stepper inactive (the baseline: O.dt fixed, nothing collected) and active at
update intervals 1, 10 and 100; the overhead is (normalised step time with) / (without) - 1, medians over
rounds; the stepper's own share (its time over the other engines' in the same batch) is printed too. It includes
the ContactCollector's work inside InteractionLoop (DepthTimeStepper.collect, on by default); with
--scan the stepper scans all interactions instead. The goal of issue 3 is <= 3 % at interval 1.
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
p.add_argument("--rounds", type=int, default=10)
p.add_argument("--steps", type=int, default=40, help="steps per batch (at least 2 update intervals)")
p.add_argument("--friction", type=float, default=0.0, help="friction angle [rad]")
p.add_argument("--max-sweeps", type=int, default=None, help="DepthTimeStepper.maxSweeps (default: its own)")
p.add_argument("--scan", action="store_true", help="DepthTimeStepper.collect=False: scan all interactions")
a = p.parse_args(sys.argv[1:])

ids = scenes.bed_3d(a.n, a.layers, material=scenes.Material(friction=a.friction), en=0.5, damping=0.8)
for i in ids:  # compaction: overlaps with the neighbours from the first step
    b = O.bodies[i]
    b.shape.radius *= 1.03
ts = DepthTimeStepper(timeStepUpdateInterval=1)
if a.max_sweeps:
    ts.maxSweeps = a.max_sweeps
ts.collect = not a.scan
O.engines = O.engines[:1] + [ts] + O.engines[1:]
O.dynDt = True
print(f"{len(ids)} spheres; warming up ...", flush=True)
O.run(300, True)  # let the compacted bed calm down
contacts = sum(1 for i in O.interactions if i.isReal)
print(f"{contacts} contacts ({2 * contacts / len(ids):.1f} per sphere), dt = {O.dt:.3e} s, governing {ts.governing}", flush=True)

O.timingEnabled = True


newton = O.engines[-1]


def step_time(steps):
    """(time per step of all engines but the collider, in units of NewtonIntegrator's time; the stepper's
    share of the others' time) over the next `steps` steps. The collider runs only when spheres have
    moved far enough, at random steps: its cost does not depend on the stepper and would only add noise."""
    for e in O.engines:
        e.execTime = 0
    O.run(steps, True)
    timed = [e for e in O.engines if type(e).__name__ != "InsertionSortCollider"]
    total = sum(e.execTime for e in timed)
    return total / newton.execTime, ts.execTime / (total - ts.execTime)


over = {1: [], 10: [], 100: []}
share = {1: [], 10: [], 100: []}
source = {}
t0 = time.time()
for r in range(a.rounds):
    for interval in over:
        steps = max(a.steps, 2 * interval)
        ts.active = False
        base, _ = step_time(steps)
        ts.active = True
        ts.timeStepUpdateInterval = interval
        with_ts, own = step_time(steps)
        over[interval].append(with_ts / base - 1)
        share[interval].append(own)
        source[interval] = ts.contactSource
    print(f"  round {r + 1}/{a.rounds}: " + ", ".join(f"interval {k}: {100 * v[-1]:+.2f} %" for k, v in over.items())
          + f"  ({time.time() - t0:.0f} s)", flush=True)
print("\nDepthTimeStepper overhead per step, medians over rounds:")
print("  interval   step time with/without - 1   stepper's own time / other engines'   contacts read by")
for k in over:
    print(f"  {k:8d}   {100 * statistics.median(over[k]):+25.2f} %   {100 * statistics.median(share[k]):33.2f} %   {source[k]}")
print(f"last update: {ts.governing}, sweeps {ts.sweeps}, converged {ts.converged}, contacts {ts.contacts}")
sys.stdout.flush()
O.exitNoBacktrace()
