# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Speed-up of a whole step from 1 to 2 OpenMP threads: NSD and Hertz-Mindlin on the same 3-D bed, one run.

    scripts/yade-nsd -j2 -n -x scripts/measure/bench_openmp.py [--n 22 --layers 21] [--rounds 8] [--steps 20] [--friction 0.5]

The bed of bench_stepper_overhead.py (yade_nsd.scenes.bed_3d, radii inflated 3 %, warmed up) is built three
times, each in its own YADE scene (O.addScene): NSD at a fixed step, NSD with DepthTimeStepper at update
interval 1 (its collector in InteractionLoop every step), and YADE's Hertz-Mindlin at the same fixed step.
Rounds run --steps steps of every scene with 1 and then 2 threads, interleaved (scene, threads) so that
the machine's drift hits all alike. The threads are switched inside this one process: the steps are run
by O.step() in this (the main) thread, whose OpenMP thread count omp_set_num_threads sets (libgomp through
ctypes), so every parallel region of YADE and of the plugin follows it (YADE's ForceContainer keeps its 2
per-thread buffers, and sums both, at 1 thread too). A step's time is the sum of the engines' execTime
(O.timingEnabled, wall ns); the speed-up of a round is T(1 thread)/T(2 threads) of the same round. Medians
over rounds, with min-max. On a machine shared by other jobs a 2-thread step is often preempted: the spread
says how far the numbers can be trusted. Instructions (independent of the load): with --profile CASE it
only runs that case at YADE's -j thread count, e.g.
    OMP_WAIT_POLICY=passive scripts/callgrind-yade out 'yade::Scene::moveToNextTimeStep*' -j2 -n -x \
        scripts/measure/bench_openmp.py --n 10 --layers 8 --warmup 50 --steps 50 --profile hm
(passive: idle threads sleep instead of spinning, so that callgrind counts work only); the ratio of the
counts at -j2 and -j1 is the extra work of the second thread, and 2 / that ratio bounds the speed-up.
"""
import argparse
import ctypes
import statistics
import sys

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22, help="spheres per layer side")
p.add_argument("--layers", type=int, default=21, help="layers")
p.add_argument("--rounds", type=int, default=8)
p.add_argument("--steps", type=int, default=20, help="steps per scene, thread count and round")
p.add_argument("--warmup", type=int, default=300, help="steps before timing (the compacted bed calms down)")
p.add_argument("--friction", type=float, default=0.5, help="friction angle [rad] of spheres")
p.add_argument("--profile", choices=[c[0] for c in (("nsd",), ("nsd-stepper",), ("hm",))], default=None,
               help="only build this case and run --steps steps at yade's -j threads (no timing), for callgrind")
a = p.parse_args(sys.argv[1:])

gomp = ctypes.CDLL("libgomp.so.1")
if gomp.omp_get_max_threads() < 2 and not a.profile:
    sys.exit("run with scripts/yade-nsd -j2")


def build(law, stepper):
    ids = scenes.compacted_bed(a.n, a.layers, friction=a.friction,
                               law=scenes.law_functors(law, en=0.5) if law == "hm" else None)
    if stepper:
        scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
    return len(ids)


CASES = (("NSD", "nsd", False), ("NSD + DepthTimeStepper(interval 1)", "nsd", True), ("Hertz-Mindlin", "hm", False))
if a.profile:  # instructions: the extra work of 2 threads, whatever the load (module docstring)
    build("hm" if a.profile == "hm" else "nsd", a.profile == "nsd-stepper")
    for _ in range(a.warmup + a.steps):
        O.step()
    print(f"profiled {a.profile}: {a.warmup + a.steps} steps on {gomp.omp_get_max_threads()} threads", flush=True)
    O.exitNoBacktrace()
saved = []
dt = None
for name, law, stepper in CASES:
    n = build(law, stepper)
    dt = dt or O.dt
    if not stepper:
        O.dt = dt  # the same fixed step for both laws
    O.run(a.warmup, True)
    saved.append(O.sceneToString())
    print(f"{name}: {n} spheres, {sum(1 for i in O.interactions if i.isReal)} contacts, dt {O.dt:.3e} s", flush=True)
O.reset()
slots = []
for k, s in enumerate(saved):
    slots.append(k if k == 0 else O.addScene())
    O.switchToScene(slots[-1])
    O.stringToScene(s)
    O.timingEnabled = True


def batch(slot, threads):
    O.switchToScene(slot)
    gomp.omp_set_num_threads(threads)
    for e in O.engines:
        e.execTime = 0
    for _ in range(a.steps):
        O.step()
    return sum(e.execTime for e in O.engines) / a.steps


speedup = {c[0]: [] for c in CASES}
step1 = {c[0]: [] for c in CASES}
for r in range(a.rounds):
    for (name, _, _), slot in zip(CASES, slots):
        t1 = batch(slot, 1)
        t2 = batch(slot, 2)
        speedup[name].append(t1 / t2)
        step1[name].append(t1)
    print(f"  round {r + 1}/{a.rounds}: " + ", ".join(f"{k} {v[-1]:.2f}" for k, v in speedup.items()), flush=True)
gomp.omp_set_num_threads(2)

print("\nspeed-up of a whole step, 1 -> 2 threads (median over rounds [min, max]); 1-thread step time (median):")
for name, v in speedup.items():
    print(f"  {name:38s} {statistics.median(v):5.2f} [{min(v):.2f}, {max(v):.2f}]   {statistics.median(step1[name]) / 1e6:8.2f} ms")
rel = [s / h for s, h in zip(speedup["NSD"], speedup["Hertz-Mindlin"])]
rels = [s / h for s, h in zip(speedup[CASES[1][0]], speedup["Hertz-Mindlin"])]
print(f"NSD's speed-up / Hertz-Mindlin's, per round: median {statistics.median(rel):.3f} [{min(rel):.3f}, {max(rel):.3f}];"
      f" with the stepper {statistics.median(rels):.3f} [{min(rels):.3f}, {max(rels):.3f}]")
print(f"RESULT speedup_nsd={statistics.median(speedup['NSD']):.3f} speedup_nsd_stepper={statistics.median(speedup[CASES[1][0]]):.3f}"
      f" speedup_hm={statistics.median(speedup['Hertz-Mindlin']):.3f}")
sys.stdout.flush()
O.exitNoBacktrace()
