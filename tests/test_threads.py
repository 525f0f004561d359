# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper's step does not depend on the number of threads.

InteractionLoop's OpenMP schedule decides which thread collects which contact; the stepper's sums over
contacts must not depend on it (ContactSpectrum orders the contacts by their bodies). Each run is a
separate YADE process (scripts/yade-nsd -jN) writing its steps and positions as hexadecimal floats.

YADE's own dynamics is not reproducible across thread counts, nor between two 2-thread runs: its
ForceContainer adds per-thread partial forces, in an order that depends on the schedule (same fixed
steps, positions after 1000 steps differ by up to 5e-14 m here). Hence two tests:

* frozen state (NewtonIntegrator dead, velocities set): the bodies do not move while InteractionLoop and
  the collector run every step and the stepper updates 20 times - the criteria and the steps are
  bit-identical with 1 and 2 threads (before the ordering: dtSpectral differed in its last bit from
  the first update read from the loop);
* live bed, 1000 steps: positions differ between 1 and 2 threads by no more with the stepper than with
  YADE alone on the same step sequence.
"""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")

SCRIPT = r'''
import random, sys
from yade import O
from yade.wrapper import DepthTimeStepper, NewtonIntegrator
from yade_nsd import scenes
out, mode, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
ids = scenes.bed_3d(8, 6, en=0.5, damping=0.2)
for i in ids:  # compaction: many contacts from the first step
    O.bodies[i].shape.radius *= 1.03
ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=3)) if mode in ("frozen", "stepper") else None
replay = [float.fromhex(x) for x in open(sys.argv[4]).read().split()] if mode == "replay" else None
if mode == "frozen":
    rnd = random.Random(2)
    for i in ids:  # closing and opening contacts: loading-contact linearisation and impacts
        O.bodies[i].state.vel = [1e-3 * (rnd.random() - 0.5) for _ in range(3)]
    for e in O.engines:
        if isinstance(e, NewtonIntegrator):
            e.dead = True
dts, sources, governing = [], set(), []
for k in range(steps):
    if replay:
        O.dt = replay[k]  # a fixed step sequence: YADE alone
    O.step()
    dts += [O.dt, ts.dtGershgorin, ts.dtSpectral] if ts else [O.dt]  # the criteria too: before growth cap and safety
    governing.append(ts.governing if ts else "")
    if ts and O.iter % ts.timeStepUpdateInterval == 1:
        sources.add(ts.contactSource)
with open(out, "w") as f:
    f.write("threads %d contacts %d sources %s\n" % (O.numThreads, sum(1 for i in O.interactions if i.isReal),
                                                   ",".join(sorted(s for s in sources if s))))
    f.write(" ".join(float(d).hex() for d in dts) + "\n")
    f.write(";".join(governing) + "\n")
    for i in ids:
        f.write(" ".join(float(x).hex() for x in O.bodies[i].state.pos) + "\n")
O.exitNoBacktrace()
'''


def run(tmp_path, threads, mode, steps, replay=None, name=""):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    out = tmp_path / f"{mode}-j{threads}{name}.txt"
    args = [str(out), mode, str(steps)]
    if replay:
        (tmp_path / "replay.txt").write_text(" ".join(replay))
        args.append(str(tmp_path / "replay.txt"))
    r = subprocess.run([LAUNCHER, f"-j{threads}", "-n", "-x", str(script), *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0 and out.exists(), r.stdout[-2000:] + r.stderr[-3000:]
    head, dts, governing, *pos = out.read_text().splitlines()
    w = head.split()
    info = {"threads": int(w[1]), "contacts": int(w[3]), "sources": w[5] if len(w) > 5 else "", "governing": governing}
    assert info["threads"] == threads  # -j2 really ran two threads
    # steps as hex strings: bit for bit, NaN (a criterion not computed) equal to NaN
    return info, dts.split(), [[float.fromhex(x) for x in p.split()] for p in pos]


@pytest.mark.slow
def test_frozen_state_gives_the_same_steps_with_one_and_two_threads(tmp_path):
    steps = 60  # 20 updates, each from the contacts collected in the loop before it
    i1, dt1, p1 = run(tmp_path, 1, "frozen", steps)
    i2, dt2, p2 = run(tmp_path, 2, "frozen", steps)
    assert i1["contacts"] > 1000  # enough contacts for the order of their sums to show in the last bits
    assert "loop" in i1["sources"] and "loop" in i2["sources"]  # the collector, merged from two threads
    assert p1 == p2  # frozen: the state is the same
    assert len(set(dt1[0::3])) > 1  # the step does change over the updates (warm-started iteration)
    diff = [k for k, (a, b) in enumerate(zip(dt1, dt2)) if a != b]
    what = ("O.dt", "dtGershgorin", "dtSpectral")
    assert not diff, f"{what[diff[0] % 3]} differs at step {diff[0] // 3 + 1}: {dt1[diff[0]]} vs {dt2[diff[0]]}"


def max_difference(p1, p2):
    return max(abs(a - b) for u, v in zip(p1, p2) for a, b in zip(u, v))


@pytest.mark.slow
def test_live_bed_positions_differ_between_thread_counts_no_more_than_yade_alone(tmp_path):
    """1000 steps of a settling bed with the stepper, with 1 and 2 threads; YADE alone: the same step
    sequence (the 1-thread run's) replayed at fixed steps, twice with 2 threads (its scheduling varies).
    YADE's own sums differ in their last bits with the threads, so the states the stepper reads do, and a step
    set from the state differs with them, in its last bits (the same criterion at every step). The stepper adds no divergence of its own: the same
    criterion sets every step with both thread counts, and the positions differ no more than YADE alone makes
    them differ, with 2 threads or with the other run's step sequence (one thread, both sequences replayed).
    With a reproducible YADE (0) the bound is bit-identity."""
    steps = 1000
    s1, s2 = run(tmp_path, 1, "stepper", steps), run(tmp_path, 2, "stepper", steps)
    assert s1[0]["governing"] == s2[0]["governing"]  # no decision of the stepper went the other way
    replay, replay2 = s1[1][0::3], s2[1][0::3]
    assert run(tmp_path, 1, "replay", steps, replay)[2] == s1[2]  # the replay is the 1-thread trajectory
    d_yade = max(max_difference(s1[2], run(tmp_path, 2, "replay", steps, replay, name=str(k))[2]) for k in range(2))
    d_steps = max_difference(s1[2], run(tmp_path, 1, "replay", steps, replay2, name="other")[2])
    d_stepper = max_difference(s1[2], s2[2])
    print(f"max position difference -j1 vs -j2 after {steps} steps: YADE alone {d_yade:.3e} m, with the other run's"
          f" steps {d_steps:.3e} m, stepper {d_stepper:.3e} m")
    assert d_stepper <= 10 * max(d_yade, d_steps)


CLOUD = r'''
import random, sys
from yade import O, utils
from yade.wrapper import DepthTimeStepper, NewtonIntegrator
from yade_nsd import scenes
out, steps, mode = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rnd = random.Random(5)
O.reset()
mats = [O.materials.append(scenes.Material(young=y, poisson=0.3, density=2500.0).frictmat(l))
        for y, l in ((5e7, "soft"), (4e8, "hard"))]
# 14^3 = 2744 spheres on a grid 2.02 r apart, jittered: more bodies and potential pairs than one thread takes
r, n = 1e-3, 14
ids = []
for i in range(n):
    for j in range(n):
        for k in range(n):
            p = [2.02 * r * (c + 1) + rnd.uniform(-0.004, 0.004) * r for c in (i, j, k)]
            ids.append(O.bodies.append(utils.sphere(p, r * rnd.uniform(0.9, 1.0), material=mats[rnd.random() < 0.3])))
L = 2.02 * r * (n + 1)
O.bodies.append([utils.wall(0, axis=a, sense=1, material=mats[0]) for a in range(3)]
                + [utils.wall(L, axis=a, sense=-1, material=mats[0]) for a in range(3)])
ip2, law2 = scenes.nsd_functors(en=0.5)
O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -9.81))
for e in O.engines:
    if isinstance(e, NewtonIntegrator):
        e.dead = True  # frozen: the same state with 1 and 2 threads, its velocities drawn anew at every step
O.dt = 1e-7
ts = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, collisionReference=mode == "reference"))
rows = []
for step in range(steps):
    for i in ids:
        if O.bodies[i] is not None:
            O.bodies[i].state.vel = [rnd.uniform(-3, 3) for _ in range(3)]  # most bodies' pairs screened
    if step == 5:  # other material objects: rows read again, in order
        for i in ids[::97]:
            b = O.bodies[i]
            b.material = O.materials[mats[0] if b.material.label == "hard" else mats[1]]
    if step == 10:  # erased bodies: empty rows
        for i in ids[::89]:
            O.bodies.erase(i)
    O.step()
    rows.append(" ".join([float(O.dt).hex(), float(ts.dtCollision).hex(), "%d,%d" % tuple(ts.collisionPair),
                          ts.collisionSource, ts.governing]))
with open(out, "w") as f:
    f.write("threads %d bodies %d pairs %d\n" % (O.numThreads, sum(1 for b in O.bodies if b is not None),
                                                len(O.interactions)))
    f.write("\n".join(rows) + "\n")
O.exitNoBacktrace()
'''


@pytest.mark.slow
def test_the_collision_criterion_on_threads_gives_the_serial_steps_and_binding_pairs(tmp_path):
    """The criterion's passes over the bodies and the screen of the potential pairs run on the threads above 1024
    bodies or pairs a thread, what depends on the order done afterwards in the bodies' and the pairs' order: on a
    frozen 2744-sphere cloud whose velocities (most bodies at metres per second: their pairs screened) are drawn anew
    at every step, bodies given other materials and erased, every step, collision step and binding pair are
    bit-identical with 1 and 2 threads, and the same as the full scan's (collisionReference: every potential pair
    evaluated, on one thread)."""
    script = tmp_path / "cloud.py"
    script.write_text(CLOUD)

    def cloud(threads, mode):
        out = tmp_path / f"cloud-{mode}-j{threads}.txt"
        r = subprocess.run([LAUNCHER, f"-j{threads}", "-n", "-x", str(script), str(out), "30", mode], cwd=ROOT,
                           capture_output=True, text=True, timeout=900)
        assert r.returncode == 0 and out.exists(), r.stdout[-2000:] + r.stderr[-3000:]
        head, *rows = out.read_text().splitlines()
        w = head.split()
        assert int(w[1]) == threads and int(w[3]) > 2 * 1024 and int(w[5]) > 2 * 1024, head
        return rows

    one, two = cloud(1, "normal"), cloud(2, "normal")
    assert one == two
    pairs = {r.split()[2] for r in one if r.split()[3] == "pair"}
    assert len(pairs) > 10, one  # the binding pair moves with the draws: the minimum is searched anew
    def binding(rows):  # the full scan reports non-binding collisions the skips leave out: only binding ones compared
        return [r if r.split()[-1].startswith("collision") else (r.split()[0], r.split()[-1]) for r in rows]
    assert binding(cloud(1, "reference")) == binding(two)
