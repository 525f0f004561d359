# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What the collision criterion costs in steps on the time-to-solution benchmark's scenes: DepthTimeStepper() against
DepthTimeStepper(nCollision=0) (no collision criterion) and GSTS@100, from the same state to the same simulated time,
judged against the references of an earlier benchmark run (its oracle_cache.json):

    scripts/yade-nsd -n -x scripts/measure/probe_collision_share.py CACHE SCENE [SCENE...] [--law hm]

SCENE: a label of the quick grid (pour-5-4, facet_pour-300, ...). Prints one line per run: steps, verdict, energy
drift, outcome_err, wall time and the stepper's share (docs/cost.md, "Pours").
"""
import argparse
import json
import sys

from yade_nsd import scenes
from yade_nsd.study import time_to_solution as T

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("cache", help="oracle_cache.json of a bench_time_to_solution.py run")
p.add_argument("scenes", nargs="+")
p.add_argument("--law", default=None, help="only this law (default: every law of the scene)")
a = p.parse_args(sys.argv[1:])
cache = json.load(open(a.cache))
NO_COLLISION = "depth:no-collision"
POLICIES = (T.DEFAULT, NO_COLLISION, "gsts:0.8@100")
install = T.install


def install_with_no_collision(name, base_dt, oracle_fraction=None):
    if name == NO_COLLISION:
        from yade.wrapper import DepthTimeStepper
        return scenes.add_stepper(DepthTimeStepper(nCollision=0))
    return install(name, base_dt, oracle_fraction)


T.install = install_with_no_collision
for s in T.GRIDS["quick"]:
    if s.label not in a.scenes or (a.law and s.law != a.law):
        continue
    if s.key() not in cache:
        sys.exit(f"probe_collision_share.py: {s.key()!r} is not in {a.cache}")
    info, prep = T.prepare(s, cache)
    for pol in POLICIES:
        r = T.run(info, pol, prep["duration"], prep["base_dt"], ref=prep["ref"])
        print(f"{s.label} {s.law} {pol}: steps={r['steps']} verdict={r['verdict']} drift={r['energy_drift']:+.4f}"
              f" outcome_err={r['outcome_err']:.4f} wall={r['wall_s']:.4f} share={r['stepper_share']:.3f}", flush=True)
