# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Wall time of DepthTimeStepper's full estimate on the settled 10^4-sphere bed, 1 and 2 threads interleaved.

    scripts/yade-nsd -j2 -n -x scripts/measure/bench_full_estimate.py [--n 22 --layers 21] [--rounds 9] [--steps 10]
        [--warmup 5] [--friction 0]

The bed: yade_nsd.scenes.settled_compacted_bed(n, layers, friction) (cached after its first settling), its
DepthTimeStepper at timeStepUpdateInterval=1: every step a full estimate (contacts read,
ordered, the bound, the power iteration, the collision criterion). Time: O.timingEnabled, the stepper engine's
execTime (wall ns) per step, in rounds of --steps steps with 1 and then 2 OpenMP threads, interleaved in this one
process (libgomp's omp_set_num_threads through ctypes, as bench_openmp.py); a round's speed-up is T(1)/T(2) of
that round; medians over the rounds, with their range. On a machine shared with other jobs a round where another
process holds a core shows as a low speed-up: the median is the figure, the range what the load did. Where another
job holds a core, libgomp's default (active) wait makes each parallel region cost a time slice; OMP_WAIT_POLICY=passive
in the environment measures the threads without it.

Instructions (independent of the load, one thread): docs/cost.md (callgrind through scripts/callgrind-yade on
bench_stepper_overhead.py). The last line is `RESULT ms_1_thread=... ms_2_threads=... speedup_2_threads=...`.
"""
import argparse
import ctypes
import statistics
import sys

from yade import O
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22)
p.add_argument("--layers", type=int, default=21)
p.add_argument("--friction", type=float, default=0.0, help="friction angle of the settled bed (0: 3 dofs a body)")
p.add_argument("--rounds", type=int, default=9)
p.add_argument("--steps", type=int, default=10, help="steps (= full estimates) per round and thread count")
p.add_argument("--warmup", type=int, default=5)
a = p.parse_args(sys.argv[1:])

gomp = ctypes.CDLL("libgomp.so.1")
if gomp.omp_get_max_threads() < 2:
    sys.exit("bench_full_estimate.py: run with scripts/yade-nsd -j2")
ids = scenes.settled_compacted_bed(a.n, a.layers, friction=a.friction)
ts = next(e for e in O.engines if isinstance(e, DepthTimeStepper))
ts.timeStepUpdateInterval = 1
O.run(a.warmup, True)
print(f"{len(ids)} spheres, {ts.contacts} contacts, dt {O.dt:.3e}, governing {ts.governing}, sweeps {ts.sweeps}", flush=True)
O.timingEnabled = True


def batch(threads):
    gomp.omp_set_num_threads(threads)
    ts.execTime = 0
    u0 = ts.updates
    sweeps = []
    for _ in range(a.steps):
        O.step()
        sweeps.append(ts.sweeps)
    assert ts.updates - u0 == a.steps, "every step must be an update"
    return ts.execTime / a.steps / 1e6, statistics.mean(sweeps)


t1s, t2s, speedups = [], [], []
for r in range(a.rounds):
    t1, sw1 = batch(1)
    t2, sw2 = batch(2)
    t1s.append(t1)
    t2s.append(t2)
    speedups.append(t1 / t2)
    print(f"  round {r + 1}/{a.rounds}: 1 thread {t1:.3f} ms/estimate (sweeps {sw1:.1f}), 2 threads {t2:.3f} ms"
          f" (sweeps {sw2:.1f}), speed-up {t1 / t2:.2f}", flush=True)
gomp.omp_set_num_threads(2)
m1, m2, ms = statistics.median(t1s), statistics.median(t2s), statistics.median(speedups)
print(f"full estimate: 1 thread {m1:.3f} ms, 2 threads {m2:.3f} ms (medians over {a.rounds} rounds);"
      f" speed-up {ms:.2f} [{min(speedups):.2f}, {max(speedups):.2f}]", flush=True)
print(f"RESULT ms_1_thread={m1:.3f} ms_2_threads={m2:.3f} speedup_2_threads={ms:.3f}", flush=True)
O.exitNoBacktrace()
