# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Realised restitution of binary head-on collisions in YADE: NSD (xi = 1/4 at several impact speeds,
xi = 1/2 at its reference speed) beside YADE's Hertz-Mindlin with the same en, on the same scene and dt.

    scripts/yade-nsd -n -x scripts/study/restitution_table.py [--dt-fraction 0.0005]
"""
import argparse
import sys

from yade.wrapper import Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin

from yade_nsd import measure, scenes

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--dt-fraction", type=float, default=1 / 2000, help="O.dt as a fraction of the elastic collision time")
p.add_argument("--speeds", type=float, nargs="+", default=[0.05, 0.5, 5.0], help="impact speeds [m/s] for xi = 1/4")
a = p.parse_args(sys.argv[1:])


def realised(v, **kw):
    return measure.collision(scenes.binary_collision(v, dt_fraction=a.dt_fraction, **kw))[0]


def fmt(e, en):
    return f"{e:.5f} ({100 * (e / en - 1):+.3f}%)"


print(f"dt = {a.dt_fraction:g} x collision time; entries: realised e (deviation from en)")
head = [f"NSD xi=1/4 v={v:g}" for v in a.speeds] + ["NSD xi=1/2 v=vRef=0.3", "Hertz-Mindlin v=0.5"]
print(f"{'en':>5} | " + " | ".join(f"{h:>22}" for h in head))
for en in (0.05, 0.1, 0.3, 0.5, 0.7, 0.9):
    row = [realised(v, en=en) for v in a.speeds]
    row.append(realised(0.3, en=en, xi=0.5, vRef=0.3))
    row.append(realised(0.5, law=(Ip2_FrictMat_FrictMat_MindlinPhys(en=en), Law2_ScGeom_MindlinPhys_Mindlin())))
    print(f"{en:5.2f} | " + " | ".join(f"{fmt(e, en):>22}" for e in row), flush=True)
