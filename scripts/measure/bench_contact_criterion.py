# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""CPU time of DepthTimeStepper's contact criterion per step, on the ~10^4-sphere bed of bench_stepper_overhead.py.

    scripts/yade-nsd -j1 -n -x scripts/measure/bench_contact_criterion.py [--friction 0.5] [--motion 0.05] [--interval 1]
        [--steps 40] [--rounds 3] [--n 22 --layers 21]

The bed is compacted as in bench_stepper_overhead.py (radii inflated 3 %) and warmed up; then batches of
--steps steps are run with O.timingEnabled, and the stepper's execTime (ns, CPU of the one thread) is
reported per step and as a share of the other engines' (collider left out, as there). --motion V gives every
sphere a random velocity of magnitude V before each batch (contacts loading and unloading: 'in motion').
The collision criterion is off (nCollision=0) unless --n-collision is given: this measures the contact
criterion alone (gather, ordering, bodies, power iteration, Gershgorin, damping). --interval 0: automatic.
"""
import argparse
import random
import statistics
import sys

from yade import O, Vector3
from yade.wrapper import DepthTimeStepper

from yade_nsd import scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--n", type=int, default=22)
p.add_argument("--layers", type=int, default=21)
p.add_argument("--rounds", type=int, default=3)
p.add_argument("--steps", type=int, default=40)
p.add_argument("--warmup", type=int, default=300)
p.add_argument("--friction", type=float, default=0.0)
p.add_argument("--motion", type=float, default=0.0, help="random speed given to every sphere before each batch [m/s]")
p.add_argument("--interval", type=int, default=1)
p.add_argument("--n-collision", type=float, default=0.0)
a = p.parse_args(sys.argv[1:])

ids = scenes.compacted_bed(a.n, a.layers, friction=a.friction)
ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, nCollision=a.n_collision))
O.run(a.warmup, True)
ts.timeStepUpdateInterval = a.interval
contacts = sum(1 for i in O.interactions if i.isReal)
print(f"{len(ids)} spheres, {contacts} contacts, dt {O.dt:.3e}, governing {ts.governing}", flush=True)
O.timingEnabled = True
rnd = random.Random(1)
per_step, share = [], []
for r in range(a.rounds):
    if a.motion > 0:
        for i in ids:
            v = Vector3(rnd.gauss(0, 1), rnd.gauss(0, 1), rnd.gauss(0, 1))
            O.bodies[i].state.vel = a.motion * v / v.norm()
    for e in O.engines:
        e.execTime = 0
    u0 = ts.updates
    O.run(a.steps, True)
    others = sum(e.execTime for e in O.engines if e is not ts and type(e).__name__ != "InsertionSortCollider")
    per_step.append(ts.execTime / a.steps / 1e6)
    share.append(ts.execTime / others)
    print(f"  round {r + 1}: stepper {per_step[-1]:.3f} ms/step, {100 * share[-1]:.2f} % of the other engines; "
          f"updates {ts.updates - u0} sweeps {ts.sweeps} converged {ts.converged} governing {ts.governing} contacts {ts.contacts}", flush=True)
print(f"RESULT stepper_ms_per_step={statistics.median(per_step):.3f} share={100 * statistics.median(share):.2f}%")
O.exitNoBacktrace()
