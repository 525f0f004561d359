# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A frictional NSD bed split into subdomains under YADE's MPI module (yade.mpy), for DepthTimeStepper's
parallelMode: the same scene runs serially (one process) or with mpy (master + workers), and each run
writes what the comparison needs: the step of every iteration on every process, and the final positions.

Run it with scripts/study/mpi_bed.py (its docstring has the commands)."""
import json
import math
import os
import time

from yade import O, pack
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, DepthTimeStepper, ForceResetter, FrictMat,
                          Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD, NewtonIntegrator, PyRunner)

from .. import validate


def mpi_world():
    """(rank, size) of this process in mpiexec's world ((0, 1) without mpiexec)."""
    return int(os.environ.get("OMPI_COMM_WORLD_RANK", "0")), int(os.environ.get("OMPI_COMM_WORLD_SIZE", "1"))


def build(n=2000, radius=0.5e-3, young=1e7, en=0.5, impact=0.0, seed=1, workers=None, exact_every=0):
    """A loose polydisperse cloud of about n spheres (radius +-30 %) over a fixed box floor, gravity, friction
    0.5, NSD with `en`, DepthTimeStepper at interval 1. impact > 0 adds a steel-density sphere of 3 radius
    falling at that speed [m/s] onto the cloud, in the first worker's half only. workers: the number of
    subdomains (None: mpiexec's world size - 1; 0 or 1: no split); spheres are assigned by x (slabs).
    exact_every > 0 (serial runs): every that many iterations, the exact linearised limit of the scene as the
    stepper saw it (yade_nsd.stability.scene_critical_dt, between the stepper and NewtonIntegrator)."""
    validate.positive("n", n)
    validate.positive("radius", radius)
    validate.positive("young", young)
    validate.in_range("en", en, 0.0, 1.0, lo_open=True, hi_open=False)
    if impact < 0:
        raise ValueError(f"impact must be >= 0 m/s, got {impact}")
    rank, size = mpi_world()
    workers = max(size - 1, 0) if workers is None else workers
    O.reset()
    mat = O.materials.append(FrictMat(young=young, poisson=0.3, density=2500, frictionAngle=0.5, label="grains"))
    lx = ly = (n * (4 / 3) * math.pi * radius ** 3 / 0.3) ** (1 / 3)  # a cube at solid fraction 0.3
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (lx, ly, lx), rMean=radius, rRelFuzz=0.3, num=n, seed=seed)
    ids = list(sp.toSimulation(material=mat))
    if impact > 0:
        steel = O.materials.append(FrictMat(young=young, poisson=0.3, density=7800, frictionAngle=0.5, label="impactor"))
        from yade import utils
        ids.append(O.bodies.append(utils.sphere((0.25 * lx, 0.5 * ly, 1.3 * lx), 3 * radius, material=steel)))
        O.bodies[ids[-1]].state.vel = (0, 0, -impact)
    if workers > 1:
        for i in ids:
            b = O.bodies[i]
            b.subdomain = 1 + min(int(b.state.pos[0] / lx * workers), workers - 1)
    from yade import utils
    O.bodies.append(utils.box((lx / 2, ly / 2, -radius), (lx, ly, radius), fixed=True, material=mat))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], label="collider", verletDist=0.3 * radius),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                        [Ip2_FrictMat_FrictMat_NSDPhys(en=en)], [Law2_ScGeom_NSDPhys_NSD()], label="interactionLoop"),
        DepthTimeStepper(timeStepUpdateInterval=1, label="timeStepper"),
    ] + ([PyRunner(iterPeriod=exact_every, command="import yade_nsd.study.mpibed as m; m.record_exact()", label="exact")]
         if exact_every > 0 else []) + [
        NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.2, label="newton"),
        PyRunner(iterPeriod=1, initRun=True, command="import yade_nsd.study.mpibed as m; m.record()", label="recorder"),
    ]
    O.dt = 1e-9  # DepthTimeStepper sets the step from iteration 0
    global _dts, _exact, _why
    _dts, _exact, _why = [], [], []
    return workers


_dts, _exact, _why = [], [], []


def record_exact():
    """PyRunner hook: (iteration, O.dt, exact limit) of the scene the stepper has just read."""
    from .. import stability
    _exact.append((O.iter, O.dt, stability.scene_critical_dt(O)))


def record():
    """PyRunner hook: the step of this iteration (after the stepper), and what set it (governing, collisionSource)."""
    _dts.append(O.dt)
    ts = next(e for e in O.engines if e.label == "timeStepper")
    _why.append((ts.governing, ts.collisionSource))


def run(steps, out, workers=None):
    """Run `steps` iterations (with mpy when there are workers), then write into directory `out`:
    dt_rank<r>.json (the steps of this process) and, on rank 0, positions.json (all bodies, after mpy's merge)
    and timing.json (wall time per step)."""
    rank, size = mpi_world()
    os.makedirs(out, exist_ok=True)
    O.timingEnabled = True  # each engine's time on this process: the stepper's share, its reductions included
    t0 = time.time()
    if workers and workers > 1:
        from yade import mpy as mp
        mp.VERBOSE_OUTPUT = False
        mp.NO_OUTPUT = True
        mp.YADE_TIMING = False
        mp.ERASE_REMOTE_MASTER = True
        mp.mpirun(steps, workers + 1, True)
    else:
        O.run(steps, True)
    wall = time.time() - t0
    engines = {(e.label or type(e).__name__): e.execTime * 1e-9 for e in O.engines}
    json.dump(dict(rank=rank, dts=_dts, why=_why, exact=_exact, wall_s=wall, engine_s=engines), open(os.path.join(out, f"dt_rank{rank}.json"), "w"))
    if rank == 0:
        json.dump({str(b.id): list(b.state.pos) for b in O.bodies}, open(os.path.join(out, "positions.json"), "w"))
        json.dump(dict(steps=steps, wall_s=wall, s_per_step=wall / steps, processes=size), open(os.path.join(out, "timing.json"), "w"))
    if workers and workers > 1 and rank == 0:
        from yade import mpy as mp
        mp.disconnect()
    return wall
