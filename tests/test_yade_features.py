# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The YADE the project builds has what YADE users' scripts import: GTS packings and VTKRecorder."""
import glob
import math
import re

import pytest


def test_gts_packing_and_vtk_output(yade, tmp_path):
    gts = pytest.importorskip("gts", reason="YADE built without GTS (YADE_NSD_EXTRA_CMAKE_OPTIONS)")
    from yade import pack
    O = yade.O
    O.materials.append(yade.FrictMat(young=1e7, poisson=0.3, density=2500, frictionAngle=0.3))
    surf = gts.sphere(3)  # a geodesic sphere of radius 1
    inside = pack.regularHexa(pack.inGtsSurface(surf), radius=0.1, gap=0)
    assert 0.96 * 4 / 3 * math.pi < surf.volume() < 4 / 3 * math.pi  # inscribed in the unit sphere
    # every sphere inside it (the pad is tested at the polyhedron's vertices: about 1 % of R), and about as many
    # as the exact sphere holds (lattices aligned to the two bounding boxes differ by a few per cent)
    assert all(b.state.pos.norm() + b.shape.radius <= 1.02 for b in inside)
    exact = pack.regularHexa(pack.inSphere((0, 0, 0), 1), radius=0.1, gap=0)
    assert len(inside) == pytest.approx(len(exact), rel=0.05)
    O.bodies.append(inside)
    O.engines = [
        yade.ForceResetter(),
        yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb()]),
        yade.InteractionLoop([yade.Ig2_Sphere_Sphere_ScGeom()], [yade.Ip2_FrictMat_FrictMat_NSDPhys(en=0.5)],
                             [yade.Law2_ScGeom_NSDPhys_NSD()]),
        yade.DepthTimeStepper(),
        yade.NewtonIntegrator(gravity=(0, 0, -9.81)),
        yade.VTKRecorder(fileName=str(tmp_path / "out-"), recorders=["spheres"], iterPeriod=5),
    ]
    O.dt = 1e-9
    O.run(10, True)
    files = sorted(glob.glob(str(tmp_path / "out-spheres*.vtu")))
    assert len(files) == 2  # iterations 0 and 5
    text = open(files[-1]).read()
    assert int(re.search(r'NumberOfPoints="(\d+)"', text).group(1)) == len(inside)
