"""Overhead of DepthTimeStepper, relative to one simulation step, on a ~10^4-sphere bed.

    scripts/yade-nsd -n -x scripts/bench_stepper_overhead.py [--n 22 --layers 21] [--rounds 6] [--steps 20]

A 3-D bed (yade_nsd.scenes.bed_3d) is compacted by inflating the radii 3 % so that every sphere has
several contacts from the start; NewtonIntegrator's damping keeps the motion small. With
O.timingEnabled the engines' execTime (ns) is read per batch of steps; rounds alternate the update
interval (1, 10, 100) and report the stepper's own time over the time of all the other engines in the
same batch (medians over rounds). A ratio within one batch is robust to this shared machine's speed
drift (up to 2x between batches), which makes A/B comparisons of whole steps meaningless here. Not in
that ratio: the ContactCollector's work inside InteractionLoop (DepthTimeStepper.collect, on by
default), done only in the step before each update; its cost is measured in instructions by callgrind
(README). With --scan the stepper scans all interactions instead of collecting.
The goal of issue 3 is <= 3 % at interval 1. With --collision-tolerance T every batch is run with
DepthTimeStepper.collisionTolerance 0 and T in turn (issue 9 item 2: on a settled bed it should cost nothing).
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
p.add_argument("--collision-tolerance", type=float, default=0.0, help="also run each batch with this collisionTolerance")
a = p.parse_args(sys.argv[1:])
tolerances = (0.0, a.collision_tolerance) if a.collision_tolerance > 0 else (0.0,)

ids = scenes.bed_3d(a.n, a.layers, material=scenes.Material(friction=a.friction), en=0.5, damping=0.8)
for i in ids:  # compaction: overlaps with the neighbours from the first step
    b = O.bodies[i]
    b.shape.radius *= 1.03
ts = DepthTimeStepper(timeStepUpdateInterval=1)
if a.max_sweeps:
    ts.maxSweeps = a.max_sweeps
ts.collect = not a.scan
scenes.add_stepper(ts)
print(f"{len(ids)} spheres; warming up ...", flush=True)
O.run(300, True)  # let the compacted bed calm down
contacts = sum(1 for i in O.interactions if i.isReal)
print(f"{contacts} contacts ({2 * contacts / len(ids):.1f} per sphere), dt = {O.dt:.3e} s, governing {ts.governing}", flush=True)

O.timingEnabled = True


share = {(i, tol): [] for i in (1, 10, 100) for tol in tolerances}
t0 = time.time()
for r in range(a.rounds):
    for interval, tol in share:
        ts.timeStepUpdateInterval = interval
        ts.collisionTolerance = tol
        for e in O.engines:
            e.execTime = 0
        O.run(max(a.steps, 2 * interval), True)
        # the collider runs only at the steps where spheres have moved far enough: leave it out
        others = sum(e.execTime for e in O.engines if e is not ts and type(e).__name__ != "InsertionSortCollider")
        share[(interval, tol)].append(ts.execTime / others)
    print(f"  round {r + 1}/{a.rounds}: " + ", ".join(f"interval {k[0]} tol {k[1]:g}: {100 * v[-1]:.2f} %" for k, v in share.items())
          + f"  ({time.time() - t0:.0f} s)", flush=True)
print(f"\nDepthTimeStepper's own time / other engines' time per step (median over rounds), contacts read by {ts.contactSource}:")
for k, v in share.items():
    print(f"  timeStepUpdateInterval={k[0]:4d} collisionTolerance={k[1]:g}: {100 * statistics.median(v):6.2f} %")
print(f"last update: {ts.governing}, sweeps {ts.sweeps}, converged {ts.converged}, contacts {ts.contacts}")
sys.stdout.flush()
O.exitNoBacktrace()
