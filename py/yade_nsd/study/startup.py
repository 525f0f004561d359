# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Start-up states a YADE user builds, with DepthTimeStepper placed where users place it.

A start-up run builds one initial state in one container with one law, inserts `DepthTimeStepper()` (no
arguments) at one place of O.engines, runs a fixed number of steps and reports what a user would look at:
whether every sphere stayed in its container, the energy balance (verdict.EnergyWatch) and, at sampled
updates, the step against the exact linearised limit of the state the stepper read (stability.scene_critical_dt,
computed by a PyRunner right after the stepper, which sees the contacts the stepper just read).

States (STATES): 'ortho' and 'hexa' (pack.regularOrtho / regularHexa with zero gap: every contact at zero
overlap, just touching), 'column2d' (a hexagonal 2-D column, horizontal neighbours exactly 2R apart, layers
1.0001 sqrt(3) R apart, motion in x-z), 'cloud' (utils.makeCloud, falling), 'loaded' (a lattice run for a while,
saved with O.save and loaded with O.load) and 'overlap' (a lattice created with overlaps of 1 % of R).
Containers (CONTAINERS): 'walls' (utils.wall), 'facets' (geom.facetBox), 'box' (utils.aabbWalls' boxes).
Placements (PLACEMENTS): 'before' (after ForceResetter, before InteractionLoop), 'after' (after InteractionLoop,
where YADE's examples place GlobalStiffnessTimeStepper), 'newton' (after NewtonIntegrator).
"""
import math
import os
import tempfile

from .. import scenes, validate, verdict

STATES = ("ortho", "hexa", "column2d", "cloud", "loaded", "overlap")
CONTAINERS = ("walls", "facets", "box")
PLACEMENTS = ("before", "after", "newton")
LAWS = scenes.LAWS

R = 0.5e-3
MATERIAL = scenes.Material(young=1e7, poisson=0.3, density=2500.0, friction=0.4)
EN = 0.4
MECH_GAIN = 0.01  # of the energy put in: more mechanical energy than the scene was given is energy created
# iterations (from the first) at which the step is compared with the exact limit of the state just read
SAMPLES = (0, 1, 2, 3, 5, 10, 20, 50, 100, 200, 400, 800)


def verdict_of(escaped, worst, mech_gain):
    """The verdict of a run (Run): 'unstable', 'above_limit', 'energy_gain' or 'stable'."""
    if escaped:
        return "unstable"
    if worst > 1 + 1e-9:
        return "above_limit"
    return "energy_gain" if mech_gain > MECH_GAIN else "stable"


class Run:
    """Outcome of one start-up run: state, container, placement, law; first_dt and first_governing (the step of
    the first update and the criterion that set it); escaped (spheres outside the container); drift (largest
    energy-balance drift, fraction of the energy put in: the initial elastic and kinetic energy plus the work of
    gravity); mech_gain (the largest rise of the mechanical energy, kinetic + elastic + gravitational potential at the
    bodies' positions (verdict.mechanical_energy), above its start, same fraction: what the scene holds beyond what
    it was given, whatever the dissipation's accounting);
    worst (largest O.dt / exact limit of the state read over the samples); steps; verdict ('unstable': a sphere
    escaped or the energy is not finite; 'above_limit': a step above the exact limit; 'energy_gain': the mechanical
    gain above MECH_GAIN; else 'stable'). The drift is reported, not judged here: it also measures how the laws count
    their dashpots' work (docs/physics.md §2.1)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def row(self):
        return {k: getattr(self, k) for k in ("state", "container", "placement", "law", "verdict", "first_dt",
                                              "first_governing", "worst", "drift", "mech_gain", "escaped", "steps")}


def _box_extent(state):
    """(lo, hi) of the packing's region for a state (a 2-D column is one sphere thick in y)."""
    if state == "column2d":
        return (0.0, -R, 0.0), (16 * R, R, 36 * R)
    return (0.0, 0.0, 0.0), (10 * R, 10 * R, 12 * R)


def _spheres(state, mat):
    from yade import pack, utils
    lo, hi = _box_extent(state)
    if state == "column2d":
        out = []
        for layer in range(20):
            z = R + layer * 1.0001 * math.sqrt(3) * R
            off = R if layer % 2 == 0 else 2 * R
            for i in range(8 if layer % 2 == 0 else 7):
                s = utils.sphere((off + 2 * R * i, 0, z), R, material=mat)
                s.state.blockedDOFs = "yXYZ"
                out.append(s)
        return out
    if state == "cloud":
        sp = pack.SpherePack()
        sp.makeCloud(lo, (hi[0], hi[1], 2 * hi[2]), rMean=R, rRelFuzz=0.2, num=150, seed=5)
        return [utils.sphere(c, r, material=mat) for c, r in sp]
    builder = pack.regularHexa if state == "hexa" else pack.regularOrtho
    gap = -0.02 * R if state == "overlap" else 0.0
    return builder(pack.inAlignedBox(lo, hi), radius=R, gap=gap, material=mat)


def _container(kind, lo, hi, mat):
    """The container's bodies: a floor at lo[2] and the four sides at lo/hi in x and y (open at the top)."""
    from yade import geom, utils
    top = hi[2] * 3
    if kind == "walls":
        return [utils.wall(lo[2], axis=2, sense=1, material=mat)] + [
            utils.wall(v, axis=a, sense=s, material=mat) for a in (0, 1) for v, s in ((lo[a], 1), (hi[a], -1))]
    if kind == "facets":
        c = tuple((lo[i] + hi[i]) / 2 for i in range(2)) + ((lo[2] + top) / 2,)
        ext = tuple((hi[i] - lo[i]) / 2 for i in range(2)) + ((top - lo[2]) / 2,)
        return geom.facetBox(c, ext, wallMask=31, material=mat)  # no top facet
    if kind == "box":
        walls = utils.aabbWalls([lo, (hi[0], hi[1], top)], thickness=2 * R, material=mat)
        return walls[:5]  # aabbWalls' last box is the top one
    raise ValueError(f"container must be one of {CONTAINERS}, got {kind!r}")


def _engines(law, damping):
    from yade.wrapper import (Bo1_Box_Aabb, Bo1_Facet_Aabb, Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter,
                              Ig2_Box_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop, NewtonIntegrator)
    ip2, law2 = scenes.law_functors(law, en=EN)
    return [ForceResetter(),
            InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb(), Bo1_Facet_Aabb(), Bo1_Box_Aabb()]),
            InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(hertzian=True),
                             Ig2_Facet_Sphere_ScGeom(hertzian=True), Ig2_Box_Sphere_ScGeom()], [ip2], [law2]),
            NewtonIntegrator(gravity=(0, 0, -9.81), damping=damping)]


def insert(engines, stepper, placement):
    """engines with the stepper at a placement (PLACEMENTS), by the engines' types."""
    names = [type(e).__name__ for e in engines]
    where = {"before": names.index("ForceResetter") + 1, "after": names.index("InteractionLoop") + 1,
             "newton": names.index("NewtonIntegrator") + 1}
    if placement not in where:
        raise ValueError(f"placement must be one of {PLACEMENTS}, got {placement!r}")
    k = where[placement]
    return engines[:k] + [stepper] + engines[k:]


def build(state, container, placement, law, stepper=None):
    """Reset O and build the scene (see the module docstring); returns (stepper, (lo, hi)): the stepper
    inserted (DepthTimeStepper() unless given) and the container's inner corners."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    for name, value, allowed in (("state", state, STATES), ("container", container, CONTAINERS),
                                 ("placement", placement, PLACEMENTS), ("law", law, LAWS)):
        if value not in allowed:
            raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    O.reset()
    mat = O.materials.append(MATERIAL.frictmat("particles"))
    wall_mat = O.materials.append(scenes.Material(MATERIAL.young, MATERIAL.poisson, MATERIAL.density, 0.0).frictmat("walls"))
    lo, hi = _box_extent(state)
    O.bodies.append(_container(container, lo, hi, wall_mat))
    O.bodies.append(_spheres(state, mat))
    stepper = stepper if stepper is not None else DepthTimeStepper()
    O.engines = insert(_engines(law, 0.3 if state == "column2d" else 0.0), stepper, placement)
    O.dt = 1e-9  # what a script sets before the stepper takes over
    O.dynDt = True
    return stepper, (lo, hi)


def _stepper():
    from yade import O
    return next(e for e in O.engines if type(e).__name__ == "DepthTimeStepper")


def _reload():
    """O.save the scene and O.load it back, as a user resuming a saved simulation."""
    from yade import O
    fd, path = tempfile.mkstemp(suffix=".yade.gz")
    os.close(fd)
    try:
        O.save(path)
        O.load(path)
    finally:
        os.remove(path)


def run(state, container, placement, law, steps=1000, samples=SAMPLES):
    """Build and run one start-up case; returns a Run. 'loaded' runs steps/2 first, then saves, loads and runs."""
    from yade import O
    from yade.wrapper import PyRunner
    from .. import stability
    validate.count("steps", steps)
    _, (lo, hi) = build("ortho" if state == "loaded" else state, container, placement, law)
    if state == "loaded":
        O.run(steps // 2, True)
        _reload()
    ratios = []
    start = O.iter
    targets = {start + s for s in samples}

    def sample():
        if O.iter in targets and O.dt > 0:
            ratios.append(O.dt / stability.scene_critical_dt(O))
    # the probe runs right after the stepper: it sees the contacts the stepper just read
    k = next(i for i, e in enumerate(O.engines) if type(e).__name__ == "DepthTimeStepper")
    probe = PyRunner(command="yade_nsd_startup_probe()", iterPeriod=1)
    import builtins
    builtins.yade_nsd_startup_probe = sample
    O.engines = O.engines[:k + 1] + [probe] + O.engines[k + 1:]
    watch = verdict.EnergyWatch()
    before = verdict.motion()
    O.step()
    watch.check()  # the energies at the start
    watch.energy_in = max(watch.energy_in, watch.total0)  # an overlapping packing's elastic energy is put in too
    mech0, mech_gain = verdict.mechanical_energy(before), 0.0
    first = dict(first_dt=O.dt, first_governing=_stepper().governing)
    bounds = ((lo[0] - 0.5 * R, lo[1] - 0.5 * R, lo[2] - 0.5 * R), (hi[0] + 0.5 * R, hi[1] + 0.5 * R, math.inf))
    escaped, drift = 0, 0.0
    done = 1
    while done < steps:
        chunk = min(100, steps - done)
        if chunk > 1:
            O.run(chunk - 1, True)
        before = verdict.motion()
        O.step()
        done += chunk
        drift = watch.check()
        mech_gain = max(mech_gain, (verdict.mechanical_energy(before) - mech0) / watch.energy_in)
        escaped = verdict.count_escaped(bounds)
        if escaped or not math.isfinite(drift):
            break
    del builtins.yade_nsd_startup_probe
    worst = max(ratios) if ratios else math.nan
    v = verdict_of(escaped, worst, mech_gain) if math.isfinite(drift) else "unstable"
    return Run(state=state, container=container, placement=placement, law=law, verdict=v, worst=worst,
               drift=watch.max_drift, mech_gain=mech_gain, escaped=escaped, steps=O.iter - start, **first)
