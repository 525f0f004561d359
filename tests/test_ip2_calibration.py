# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Ip2_FrictMat_FrictMat_NSDPhys's restitution calibration when InteractionLoop creates many contacts at once
on two threads (the calibrated damping is looked up without a lock).

Each run is a YADE process (scripts/yade-nsd -j2): a compact block of spheres of 12 materials, every pair of
materials with its own restitution (78 values, more than the lock-free table holds: the rest go to its
locked overflow), all contacts created in the first step by two threads. Every contact's kno and etan must
equal, bit for bit, the kernels' own formulas evaluated here (_nsd_kernels, one call per contact, no
cache): what Ip2 computed before the table. The restitution of a pair changed in place afterwards
(en.val, which does not reach Ip2's postLoad) is calibrated at its first use.
"""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")

SCRIPT = r'''
import random, sys
from yade import O, utils
from yade.wrapper import FrictMat, Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD, MatchMaker
from yade_nsd import scenes
out, xi, vRef = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rnd = random.Random(3)
NMAT, R = 12, 0.5e-3
mats = [O.materials.append(FrictMat(young=1e7 * (1 + 4 * rnd.random()), poisson=0.2 + 0.15 * rnd.random(),
                                    density=2000 + 1000 * rnd.random(), frictionAngle=0.3)) for _ in range(NMAT)]
pairs = [(i, j) for i in range(NMAT) for j in range(i, NMAT)]
# pairs without a match fall back to en.val (changed in place below)
en = MatchMaker(matches=[(i, j, 0.2 + 0.7 * k / len(pairs)) for k, (i, j) in enumerate(pairs) if (i, j) != (0, 1)],
                algo="val", val=0.45)
ip2 = Ip2_FrictMat_FrictMat_NSDPhys(en=en, xi=xi, vRef=vRef)
n = 9
for a in range(n):
    for b in range(n):
        for c in range(n):  # pitch 0.97 of the largest diameter: every neighbour overlaps
            O.bodies.append(utils.sphere((0.97e-3 * a, 0.97e-3 * b, 0.97e-3 * c), R * (1 + 0.02 * rnd.random()),
                                         material=mats[rnd.randrange(NMAT)]))
O.engines = scenes.engines(ip2, Law2_ScGeom_NSDPhys_NSD(), gravity=(0, 0, 0))
O.dt = 1e-8
def dump(f, tag):
    for I in O.interactions:
        if not I.isReal:
            continue
        b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
        f.write("%s %d %d " % (tag, b1.material.id, b2.material.id) + " ".join(float(x).hex() for x in (
            I.phys.kno, I.phys.etan, I.geom.refR1, I.geom.refR2, b1.state.mass, b2.state.mass)) + "\n")
with open(out, "w") as f:
    O.step()
    f.write("threads %d\n" % O.numThreads)
    dump(f, "first")
    en.val = 0.8  # not seen by Ip2's postLoad: calibrated when first met
    for I in O.interactions:
        if I.isReal:
            I.phys = None  # recreated by Ip2 in the next loop
    O.step()
    dump(f, "second")
O.exitNoBacktrace()
'''


@pytest.mark.slow
@pytest.mark.parametrize("xi,vRef", [(0.25, 1.0), (0.5, 2.0)])
def test_calibration_identical_to_the_kernels_on_many_pairs_created_at_once(tmp_path, xi, vRef):
    import _nsd_kernels as k
    from yade.wrapper import FrictMat
    script = tmp_path / "ip2.py"
    script.write_text(SCRIPT)
    out = tmp_path / "out.txt"
    r = subprocess.run([LAUNCHER, "-j2", "-n", "-x", str(script), str(out), str(xi), str(vRef)], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0 and out.exists(), r.stdout[-2000:] + r.stderr[-3000:]
    head, *rows = out.read_text().splitlines()
    assert head == "threads 2"
    # the materials again, from the same seed
    import random
    rnd = random.Random(3)
    mats = [dict(young=1e7 * (1 + 4 * rnd.random()), poisson=0.2 + 0.15 * rnd.random(), density=2000 + 1000 * rnd.random())
            for _ in range(12)]
    pairs = [(i, j) for i in range(12) for j in range(i, 12)]
    matched = {(i, j): 0.2 + 0.7 * n / len(pairs) for n, (i, j) in enumerate(pairs) if (i, j) != (0, 1)}
    seen = {"first": set(), "second": set()}
    count = {"first": 0, "second": 0}
    for row in rows:
        tag, m1, m2, kno, etan, R1, R2, ms1, ms2 = row.split()
        m1, m2 = int(m1), int(m2)
        kno, etan, R1, R2, ms1, ms2 = (float.fromhex(x) for x in (kno, etan, R1, R2, ms1, ms2))
        key = (min(m1, m2), max(m1, m2))
        e = matched.get(key, 0.45 if tag == "first" else 0.8)
        a, b = mats[m1], mats[m2]
        kno_ref = k.hertzCoefficient(k.effectiveModulus(a["young"], a["poisson"], b["young"], b["poisson"]), k.effectiveRadius(R1, R2))
        assert kno == kno_ref
        assert etan == k.etaForRestitution(e, xi, kno, k.effectiveMass(ms1, ms2), vRef), (tag, key, e)
        seen[tag].add(key)
        count[tag] += 1
    # many contacts, most pairs of materials (beyond the table's 64 entries), and the fallback pair
    for tag in seen:  # 9^3 spheres: 3 * 8 * 81 face neighbours
        assert count[tag] == 1944 and len(seen[tag]) > 70 and (0, 1) in seen[tag]


MISSING_MATCH = r'''
import sys
from yade import O, utils
from yade.wrapper import FrictMat, Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD, MatchMaker
from yade_nsd import scenes
m0 = O.materials.append(FrictMat(young=1e7, poisson=0.3, density=2500))
m1 = O.materials.append(FrictMat(young=2e7, poisson=0.3, density=2500))
O.bodies.append([utils.sphere((0, 0, 0), 0.5e-3, material=m0), utils.sphere((0.99e-3, 0, 0), 0.5e-3, material=m1)])
# algo 'avg' needs per-material values, which FrictMat has none of: the pair (0, 1) has no restitution
O.engines = scenes.engines(Ip2_FrictMat_FrictMat_NSDPhys(en=MatchMaker(matches=[(0, 0, 0.5)], algo="avg")),
                           Law2_ScGeom_NSDPhys_NSD(), gravity=(0, 0, 0))
O.dt = 1e-7
try:
    O.run(5, True)
    print("NOT RAISED")
except RuntimeError as err:
    print("RAISED", O.iter, err)
O.exitNoBacktrace()
'''


@pytest.mark.parametrize("threads", [1, 2])
def test_pair_without_restitution_raises_instead_of_aborting(tmp_path, threads):
    """A pair that en (a MatchMaker) has no value for is an input error raised from the next step, naming en
    (before: MatchMaker's exception left the OpenMP loop and std::terminate aborted YADE)."""
    script = tmp_path / "missing.py"
    script.write_text(MISSING_MATCH)
    r = subprocess.run([LAUNCHER, f"-j{threads}", "-n", "-x", str(script)], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    line = [x for x in r.stdout.splitlines() if x.startswith(("RAISED", "NOT RAISED"))]
    assert line and line[0].startswith("RAISED 1 ") and "Ip2_FrictMat_FrictMat_NSDPhys.en" in line[0], r.stdout[-2000:]
