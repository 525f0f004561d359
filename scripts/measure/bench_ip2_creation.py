# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Contact creation on 1 and 2 threads: Ip2_FrictMat_FrictMat_NSDPhys when a bed creates all its contacts at once.

    scripts/yade-nsd -j2 -n -x scripts/measure/bench_ip2_creation.py [--n 22 --layers 21] [--rounds 10]

The compacted bed of bench_stepper_overhead.py (about 4 10^4 contacts, frictional, en = 0.5) at a fixed
step. A creation step: every real contact's phys is removed (Interaction.phys = None), so that
InteractionLoop's next pass calls Ip2 for every contact (the calibrated damping looked up for each) and
the law on a fresh phys; a steady step follows. Ip2's share = InteractionLoop's execTime of the creation
step minus the steady one's (O.timingEnabled, wall ns). The thread count of a step is set by
omp_set_num_threads in this thread, which runs the steps (O.step()); rounds alternate 1 and 2 threads.
The speed-up of a round is Ip2's share at 1 thread over that at 2; medians [min, max] over rounds.
With --creations N it only runs N creation steps (no timing), for profilers, e.g. Ip2's instructions per
created contact: valgrind --tool=callgrind scripts/yade-nsd -j1 -n -x scripts/measure/bench_ip2_creation.py --n 8
--layers 6 --creations 20 (README).
"""
import argparse
import ctypes
import statistics
import sys

from yade import O
from yade.wrapper import InteractionLoop

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22)
p.add_argument("--layers", type=int, default=21)
p.add_argument("--rounds", type=int, default=10)
p.add_argument("--friction", type=float, default=0.5)
p.add_argument("--creations", type=int, default=0, help="only run this many creation steps (no timing)")
a = p.parse_args(sys.argv[1:])
gomp = ctypes.CDLL("libgomp.so.1")
if gomp.omp_get_max_threads() < 2 and not a.creations:
    sys.exit("run with scripts/yade-nsd -j2")

ids = scenes.compacted_bed(a.n, a.layers, friction=a.friction)
O.run(50, True)
loop = next(e for e in O.engines if isinstance(e, InteractionLoop))
real = [i for i in O.interactions if i.isReal]
print(f"{len(ids)} spheres, {len(real)} contacts", flush=True)
if a.creations:  # for profilers
    for _ in range(a.creations):
        for i in O.interactions:
            if i.isReal:
                i.phys = None
        O.step()
    print(f"{a.creations} creation steps on {gomp.omp_get_max_threads()} threads", flush=True)
    O.exitNoBacktrace()
O.timingEnabled = True


def step():
    loop.execTime = 0
    O.step()
    return loop.execTime


ip2 = {1: [], 2: []}
for r in range(a.rounds):
    for th in (1, 2):
        gomp.omp_set_num_threads(th)
        real = [i for i in O.interactions if i.isReal]
        for i in real:
            i.phys = None
        create = step()
        steady = step()
        ip2[th].append((create - steady) / len(real))
    print(f"  round {r + 1}: Ip2 per contact {ip2[1][-1]:.0f} ns (1 thread), {ip2[2][-1]:.0f} ns (2 threads)", flush=True)
gomp.omp_set_num_threads(2)
s = [x / y for x, y in zip(ip2[1], ip2[2])]
print(f"Ip2 + first law call per created contact: 1 thread {statistics.median(ip2[1]):.0f} ns, 2 threads {statistics.median(ip2[2]):.0f} ns"
      f" (wall, per contact, medians); speed-up {statistics.median(s):.2f} [{min(s):.2f}, {max(s):.2f}]")
print(f"RESULT ip2_speedup={statistics.median(s):.3f}")
sys.stdout.flush()
O.exitNoBacktrace()
