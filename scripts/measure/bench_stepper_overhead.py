# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The whole cost of DepthTimeStepper as a fraction of a step, on a ~10^4-sphere bed.

    scripts/yade-nsd -j2 -n -x scripts/measure/bench_stepper_overhead.py [--n 22 --layers 21] [--rounds 6] [--steps 40]
    scripts/yade-nsd -j2 -n -x scripts/measure/bench_stepper_overhead.py --quick      # a tiny bed: checks that it runs

The bed: yade_nsd.scenes.bed_3d, compacted by inflating the radii 3 % so that every sphere has several
contacts from the start, NewtonIntegrator's damping 0.8, settled for --settle steps (the bed at rest; saved
by yade_nsd.scenes.settled_compacted_bed under $YADE_NSD_CACHE/beds/, default ~/.cache/yade-nsd, on first use:
about 10 min per friction on one thread; --settle 0: the compacted bed as built, which relaxes throughout the
timing - with --warmup 300, the "rest" of the relaxing-bed tables in docs/cost.md), then --warmup steps at update
interval 1. Four YADE scenes (O.addScene) hold it frictionless and
frictional (--friction), each at rest and in motion ("motion": every batch starts by giving every sphere a
random velocity of rms --kick, the same in every batch of a round: impacts and closing contacts everywhere).

The stepper's whole cost is its engine time plus what it adds to InteractionLoop: its ContactCollector (it
reads the contacts there, in the loop before each update). Rounds run, for every scene and thread count,
batches of --steps steps (rounded up to whole update intervals; auto: at least 100) with the stepper at update intervals 1, 10, 100
and auto (timeStepUpdateInterval=0, if this build accepts it) and one batch with the stepper dead (O.dt
fixed: no engine time, no collector). In every batch, from the engines' execTime (O.timingEnabled, wall
ns, per batch):

    fraction = (stepper's execTime + InteractionLoop's execTime - InteractionLoop's in the dead batch of
                the same round) / (all engines' execTime)

per step, median over rounds (and min-max). The batches of a round follow each other closely, so the
machine's drift affects them alike; InteractionLoop's difference is still a difference of two noisy
times: its spread says what it is worth on a loaded machine (the instruction counts of callgrind do not
depend on the load, README).

Threads: the steps are run by O.step() in this (the main) thread, whose OpenMP thread count is set by
omp_set_num_threads (libgomp through ctypes) before each batch, so 1 and 2 threads interleave in one run
(start YADE with -j2; with -j1 only 1 thread is measured). YADE's ForceContainer keeps the per-thread
buffers of its start-up thread count at 1 thread too.
Instructions instead of time (independent of the load, one thread):
    scripts/callgrind-yade out.callgrind 'yade::Scene::moveToNextTimeStep*' -j1 -n -x \
        scripts/measure/bench_stepper_overhead.py --n 10 --layers 8 --warmup 100 --steps 100 --profile 1 [--friction 0]
(run it once without callgrind first with the same --n, --layers, --friction and --settle, so that the settled
bed is cached, or add --settle 0; --profile warms up at its own interval)
then callgrind_annotate --inclusive=yes: the stepper's share is the inclusive count of
DepthTimeStepper::computeTimeStep plus ContactCollector::collect and stepInit over moveToNextTimeStep's
(warm-up included: all steps at the profiled interval).
The last line is `RESULT overhead_interval1=<max over the cases> overhead_auto=<max, nan if not available>`.
"""
import argparse
import ctypes
import math
import random
import statistics
import sys

from yade import O, utils
from yade.wrapper import DepthTimeStepper, InteractionLoop

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22, help="spheres per layer side")
p.add_argument("--layers", type=int, default=21, help="layers")
p.add_argument("--rounds", type=int, default=6)
p.add_argument("--steps", type=int, default=20, help="steps per batch (rounded up to whole update intervals)")
p.add_argument("--settle", type=int, default=10000,
               help="steps the compacted bed settles first (at update interval 10; cached: yade_nsd.scenes.settled_compacted_bed;"
                    " 0: the compacted bed as built, relaxing throughout)")
p.add_argument("--warmup", type=int, default=200, help="steps at update interval 1 before timing (--profile: at its interval)")
p.add_argument("--friction", type=float, default=0.5, help="friction angle [rad] of the frictional scenes")
p.add_argument("--kick", type=float, default=0.05, help="rms speed [m/s] given at the start of a batch in motion")
p.add_argument("--max-sweeps", type=int, default=None, help="DepthTimeStepper.maxSweeps (default: its own)")
p.add_argument("--scan", action="store_true", help="DepthTimeStepper.collect=False: scan all interactions")
p.add_argument("--collision-tolerance", type=float, default=0.0,
               help="also run every batch with this collisionTolerance (not in RESULT)")
p.add_argument("--quick", action="store_true", help="tiny bed, 1 round, few steps, settled 100 steps, nothing cached: checks that the script runs")
p.add_argument("--profile", type=int, default=None, metavar="INTERVAL",
               help="only build the bed of --friction and run --steps steps at this interval (no timing), for callgrind")
a = p.parse_args(sys.argv[1:])
if a.quick:
    a.n, a.layers, a.rounds, a.steps, a.warmup, a.settle = 4, 3, 1, 4, 20, 100

gomp = ctypes.CDLL("libgomp.so.1")
THREADS = (1, 2) if gomp.omp_get_max_threads() >= 2 else (1,)
if len(THREADS) == 1:
    print("one OpenMP thread available (start with -j2 for 2 threads): 1 thread only", flush=True)
try:
    DepthTimeStepper(timeStepUpdateInterval=0)
    INTERVALS = (1, 10, 100, 0)
except ValueError:
    print("auto: not available (DepthTimeStepper rejects timeStepUpdateInterval=0)", flush=True)
    INTERVALS = (1, 10, 100)
TOLERANCES = (0.0, a.collision_tolerance) if a.collision_tolerance > 0 else (0.0,)


def label(interval):
    return "auto" if interval == 0 else str(interval)


def build(friction, interval=1):
    if a.settle > 0:
        ids = scenes.settled_compacted_bed(a.n, a.layers, friction=friction, steps=a.settle, cache=not a.quick,
                                           progress=lambda i: print(f"  settling, friction {friction:g}: {i}/{a.settle} steps",
                                                                    flush=True))
        ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
        ts.timeStepUpdateInterval = interval
    else:
        ids = scenes.compacted_bed(a.n, a.layers, friction=friction)
        ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=interval, label="stepper"))
    if a.max_sweeps:
        ts.maxSweeps = a.max_sweeps
    ts.collect = not a.scan
    if a.warmup > 0:
        O.run(a.warmup, True)  # at this interval
    print(f"friction {friction:g}: {len(ids)} spheres, {sum(1 for i in O.interactions if i.isReal)} contacts, dt = {O.dt:.3e} s,"
          f" kinetic energy {utils.kineticEnergy():.2e} J, unbalancedForce {utils.unbalancedForce():.2e}", flush=True)
    return O.sceneToString(), ids


if a.profile is not None:  # one scene, one interval, for callgrind (module docstring)
    build(a.friction, a.profile)  # the warm-up too is profiled, at this interval
    for _ in range(a.steps):
        O.step()
    print(f"profiled {a.steps} steps at interval {a.profile}, friction {a.friction:g}", flush=True)
    O.exitNoBacktrace()
saved = [(f, *build(f)) for f in (0.0, a.friction)]
O.reset()
SCENES = []  # (name, slot, sphere ids, in motion)
for friction, s, ids in saved:
    for motion in (False, True):
        slot = 0 if not SCENES else O.addScene()
        O.switchToScene(slot)
        O.stringToScene(s)
        SCENES.append((f"{'motion' if motion else 'rest'}, friction {friction:g}", slot, ids, motion))
O.timingEnabled = True


def batch(slot, ids, motion, threads, interval, tol, seed):
    """One batch; returns (stepper time, InteractionLoop time, all engines' time) per step [ns]."""
    O.switchToScene(slot)
    gomp.omp_set_num_threads(threads)
    ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
    loop = next(e for e in O.engines if isinstance(e, InteractionLoop))
    ts.dead = False
    if interval is None:
        # the baseline: an update at interval 1 (its collector reads this step's loop at most), then the stepper is
        # dead
        ts.timeStepUpdateInterval = 1
        O.step()
        ts.dead = True
    else:
        ts.timeStepUpdateInterval = interval
        ts.collisionTolerance = tol
    # Untimed: the step after an update, so that the collector is armed for the new interval's schedule
    # (a stale one makes the next update scan) and the batch holds whole update intervals.
    O.step()
    while interval and interval > 1 and O.iter % interval != 1:
        O.step()
    if motion:
        rnd = random.Random(seed)
        s = a.kick / math.sqrt(3)
        for i in ids:
            O.bodies[i].state.vel = (rnd.gauss(0, s), rnd.gauss(0, s), rnd.gauss(0, s))
    for e in O.engines:
        e.execTime = 0
    steps = max(a.steps, 100) if interval == 0 else -(-a.steps // (interval or 1)) * (interval or 1)
    for _ in range(steps):
        O.step()
    return ts.execTime / steps, loop.execTime / steps, sum(e.execTime for e in O.engines) / steps


CONFIGS = [(i, t) for i in INTERVALS for t in TOLERANCES]
frac = {(name, th, c): [] for name, *_ in SCENES for th in THREADS for c in CONFIGS}
engine = {k: [] for k in frac}
for r in range(a.rounds):
    for name, slot, ids, motion in SCENES:
        for th in THREADS:
            _, loop0, _ = batch(slot, ids, motion, th, None, 0.0, r)
            for c in CONFIGS:
                own, loop, total = batch(slot, ids, motion, th, *c, r)
                frac[(name, th, c)].append((own + loop - loop0) / total)
                engine[(name, th, c)].append(own / total)
    print(f"  round {r + 1}/{a.rounds} done", flush=True)

print(f"\nDepthTimeStepper's whole cost / step (engine + collector in InteractionLoop; median [min, max] over {a.rounds} rounds),"
      f" engine alone in ():")
for name, *_ in SCENES:
    for th in THREADS:
        cells = []
        for c in CONFIGS:
            v, w = frac[(name, th, c)], engine[(name, th, c)]
            tol = f" tol {c[1]:g}" if len(TOLERANCES) > 1 else ""
            cells.append(f"{label(c[0])}{tol}: {100 * statistics.median(v):6.2f} % [{100 * min(v):.2f}, {100 * max(v):.2f}]"
                         f" ({100 * statistics.median(w):.2f} %)")
        print(f"  {name:20s} {th} thread{'s' if th > 1 else ' '}  " + "   ".join(cells))


def worst(interval):
    v = [statistics.median(frac[(name, th, (interval, 0.0))]) for name, *_ in SCENES for th in THREADS]
    return max(v) if v else math.nan


auto = worst(0) if 0 in INTERVALS else math.nan
print(f"RESULT overhead_interval1={worst(1):.4f} overhead_auto={auto:.4f}")
sys.stdout.flush()
O.exitNoBacktrace()
