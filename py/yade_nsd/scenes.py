# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE scene builders for the NSD law (run inside scripts/yade-nsd, or python with the plugin loaded).

Convention: a floor is a YADE Wall seen through Ig2_Wall_Sphere_ScGeom(hertzian=True), i.e. a flat
surface (R_r = R), with its own material (by default the particles' one: Y_r = E/(2(1-nu^2))).
"""
import hashlib
import math
import os
import re

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, FrictMat, ForceResetter, Ig2_Sphere_Sphere_ScGeom,
                          Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD, NewtonIntegrator)

from . import analytic, validate


class Material:
    """Particle material: young [Pa], poisson, density [kg/m^3], friction angle [rad]."""

    def __init__(self, young=1e7, poisson=0.3, density=2500.0, friction=0.0):
        validate.material(young, poisson, density)
        self.young, self.poisson, self.density, self.friction = float(young), float(poisson), float(density), float(friction)

    def default_dt(self, radius):
        """The builders' default step: 0.1 of the Rayleigh time of a sphere of this radius."""
        return 0.1 * analytic.rayleigh_time(radius, self.young, self.poisson, self.density)

    def frictmat(self, label=None, young=None):
        return FrictMat(young=self.young if young is None else young, poisson=self.poisson, density=self.density,
                        frictionAngle=self.friction, label=label or "")


def nsd_functors(en=1.0, xi=0.25, vRef=1.0):
    """Ip2 + Law2 pair of the NSD law (validated arguments)."""
    validate.nsd_parameters(en, xi)
    validate.positive("vRef", vRef)
    return Ip2_FrictMat_FrictMat_NSDPhys(en=en, xi=xi, vRef=vRef), Law2_ScGeom_NSDPhys_NSD()


def hertz_mindlin_functors(en=1.0, es=None):
    """Ip2 + Law2 pair of YADE's Hertz-Mindlin law with restitution en (Ip2_FrictMat_FrictMat_MindlinPhys(en=en),
    and the tangential es when given), its energy tracking on."""
    from yade.wrapper import Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin
    validate.in_range("en", en, 0.0, 1.0, hi_open=False)
    ip2 = Ip2_FrictMat_FrictMat_MindlinPhys(en=en) if es is None else Ip2_FrictMat_FrictMat_MindlinPhys(en=en, es=es)
    return ip2, Law2_ScGeom_MindlinPhys_Mindlin(calcEnergy=True)


LAWS = ("nsd", "hm")


def law_functors(law, en=1.0, xi=0.25, es=None):
    """(ip2, law2) of a law by name: 'nsd' (this project's NSD, with xi) or 'hm' (YADE's Hertz-Mindlin, with
    es if given)."""
    if law == "nsd":
        return nsd_functors(en, xi)
    if law == "hm":
        return hertz_mindlin_functors(en, es)
    raise ValueError(f"law must be one of {LAWS}, got {law!r}")


def engines(ip2, law2, gravity=(0, 0, -9.81), damping=0.0, facets=False):
    """The standard DEM loop for spheres and walls (and facets, with facets=True) with the given physics/law
    functors."""
    from yade.wrapper import Bo1_Facet_Aabb, Ig2_Facet_Sphere_ScGeom
    bounds = [Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()] + ([Bo1_Facet_Aabb()] if facets else [])
    geoms = [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(hertzian=True)] + ([Ig2_Facet_Sphere_ScGeom()] if facets else [])
    return [
        ForceResetter(),
        InsertionSortCollider(bounds),
        InteractionLoop(geoms, [ip2], [law2]),
        NewtonIntegrator(gravity=gravity, damping=damping, label="newton"),
    ]


def column_1d(N, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, floor_young=None, g=9.81,
              damping=0.0, dt=None, law=None, preloaded=False):
    """Reset O and build a vertical column of N equal spheres on a floor (1-D: x, y and rotations blocked).

    Spheres start just touching (no overlap) and settle under gravity g (along -z), or with preloaded=True
    at the analytic static overlaps of a Hertzian column (analytic.static_column_overlaps). floor_young=None gives
    the floor the particles' material. damping is NewtonIntegrator's (numerical) damping, for settling only.
    law: (ip2, law2) pair to use instead of NSD (e.g. YADE's Hertz-Mindlin). dt defaults to 0.1 of the
    Rayleigh time. Returns the list of sphere ids, bottom first."""
    N = int(N)
    if N < 1:
        raise ValueError(f"N must be >= 1, got {N}")
    validate.positive("radius", radius)
    material = material or Material()
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    fmat = O.materials.append(material.frictmat("floor", young=floor_young)) if floor_young is not None else mat
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=fmat))
    ids = []
    # gaps[k]: overlap of the contact below sphere k counted from the bottom (0: none yet)
    gaps = [0.0] * N
    if preloaded:
        m = analytic.sphere_mass(radius, material.density)
        Kn = analytic.sphere_pair_kn(radius, material.young, material.poisson)
        Kf = analytic.floor_kn(radius, material.young, material.poisson, floor_young)
        gaps = list(analytic.static_column_overlaps(N, m, g, Kn, Kf)[::-1])
    z = radius - gaps[0]
    for k in range(N):
        if k:
            z += 2 * radius - gaps[k]
        b = utils.sphere((0, 0, z), radius, material=mat)
        b.state.blockedDOFs = "xyXYZ"
        ids.append(O.bodies.append(b))
    ip2, law2 = law if law is not None else nsd_functors(en, xi, vRef)
    O.engines = engines(ip2, law2, gravity=(0, 0, -g), damping=damping)
    O.dt = dt if dt is not None else material.default_dt(radius)
    return ids


def binary_collision(v, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, dt_fraction=1 / 2000.0, law=None):
    """Reset O and set two equal free spheres approaching head-on at relative speed v (no gravity).

    O.dt = dt_fraction times the elastic collision time of eq. 9. Returns the two ids."""
    validate.positive("v", v)
    validate.positive("radius", radius)
    material = material or Material()
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    a = utils.sphere((0, 0, 0), radius, material=mat)
    b = utils.sphere((2 * radius * (1 + 1e-6), 0, 0), radius, material=mat)
    a.state.vel, b.state.vel = (0.5 * v, 0, 0), (-0.5 * v, 0, 0)
    ids = O.bodies.append([a, b])
    ip2, law2 = law if law is not None else nsd_functors(en, xi, vRef)
    O.engines = engines(ip2, law2, gravity=(0, 0, 0))
    m = a.state.mass
    Kn = analytic.sphere_pair_kn(radius, material.young, material.poisson)
    O.dt = dt_fraction * analytic.collision_time(Kn, m / 2, v)
    return ids


def _box_walls(lo, hi, axes, material):
    """Frictionless-or-not walls (material decides) at lo[a] and hi[a] for the given axes."""
    out = []
    for a in axes:
        out.append(utils.wall(lo[a], axis=a, sense=1, material=material))
        out.append(utils.wall(hi[a], axis=a, sense=-1, material=material))
    return O.bodies.append(out)


def _setup(material, wall_friction, law, en, xi, vRef, g, damping):
    """Common part of the packed-bed builders: materials and engines; returns (particle, wall) materials."""
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    wmat = O.materials.append(Material(material.young, material.poisson, material.density, wall_friction).frictmat("walls"))
    ip2, law2 = law if law is not None else nsd_functors(en, xi, vRef)
    O.engines = engines(ip2, law2, gravity=(0, 0, -g), damping=damping)
    return mat, wmat


def column_2d(width, rows, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, g=9.81, damping=0.0,
              dt=None, law=None):
    """Reset O and build the paper's 2-D column: a hexagonal packing in the x-z plane, `rows` rows of
    alternately `width` and `width`-1 spheres, between frictionless side walls, on a frictionless floor.
    Spheres move in x-z and spin about y only. Returns the sphere ids."""
    width, rows = int(width), int(rows)
    if width < 2 or rows < 1:
        raise ValueError(f"width must be >= 2 and rows >= 1, got {width}, {rows}")
    validate.positive("radius", radius)
    material = material or Material()
    mat, wmat = _setup(material, 0.0, law, en, xi, vRef, g, damping)
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=wmat))
    _box_walls((0, 0, 0), (2 * radius * width, 0, 0), [0], wmat)
    ids = []
    h = math.sqrt(3.0) * radius
    for r in range(rows):
        n, x0 = (width, radius) if r % 2 == 0 else (width - 1, 2 * radius)
        for i in range(n):
            b = utils.sphere((x0 + 2 * radius * i, 0, radius + r * h), radius, material=mat)
            b.state.blockedDOFs = "yXZ"
            ids.append(O.bodies.append(b))
    O.dt = dt if dt is not None else material.default_dt(radius)
    return ids


def bed_3d(n, layers, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, g=9.81, damping=0.0, dt=None,
           law=None, wall_friction=0.0, seed=1, polydispersity=0.05, spacing=1.0):
    """Reset O and build a 3-D bed: `layers` square layers of n x n spheres, each layer over the hollows of
    the one below, in a box (floor and four side walls), radii radius*(1 - polydispersity*U(0,1)) with a
    fixed seed so that the bed is slightly disordered. spacing > 1 spreads the lattice (pitch 2*radius*spacing)
    so that the spheres fall into place: a pour. Returns the sphere ids."""
    import random
    n, layers = int(n), int(layers)
    if n < 1 or layers < 1:
        raise ValueError(f"n and layers must be >= 1, got {n}, {layers}")
    validate.positive("radius", radius)
    validate.in_range("polydispersity", polydispersity, 0.0, 1.0, lo_open=False)
    validate.in_range("spacing", spacing, 1.0, math.inf, lo_open=False)
    material = material or Material()
    mat, wmat = _setup(material, wall_friction, law, en, xi, vRef, g, damping)
    rnd = random.Random(seed)
    p = 2 * radius * spacing  # horizontal pitch
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=wmat))
    _box_walls((0, 0, 0), (p * n + radius, p * n + radius, 0), [0, 1], wmat)
    ids = []
    h = math.sqrt(2.0) * radius * spacing * 1.001  # square-layer stacking height, slightly loose
    for k in range(layers):
        off = radius + 0.5 * p * (k % 2)
        for i in range(n):
            for j in range(n):
                r = radius * (1 - polydispersity * rnd.random())
                ids.append(O.bodies.append(utils.sphere((off + p * i, off + p * j, radius + k * h), r,
                                                        material=mat)))
    O.dt = dt if dt is not None else material.default_dt(radius * (1 - polydispersity))
    return ids


COMPACTION = 1.03  # radius inflation of compacted_bed


def compacted_bed(n, layers, friction=0.0, law=None, inflate=COMPACTION):
    """Reset O and build the cost benchmarks' compacted 3-D bed: bed_3d (en = 0.5, NewtonIntegrator damping
    0.8, `friction` on the spheres, `law` as for bed_3d) with every sphere's radius then inflated by `inflate`,
    so that each sphere has several contacts from the first step (its mass stays that of the built radius).
    Used by scripts/measure/bench_stepper_overhead.py, bench_openmp.py, bench_ip2_creation.py,
    bench_contact_criterion.py and bench_collision_onset.py. Returns the sphere ids."""
    validate.in_range("inflate", inflate, 1.0, 1.5, lo_open=False)
    ids = bed_3d(n, layers, material=Material(friction=friction), en=0.5, damping=0.8, law=law)
    for i in ids:
        O.bodies[i].shape.radius *= inflate
    return ids


def cache_dir():
    """Where the project keeps what it computed once (the YADE build too): $YADE_NSD_CACHE, else
    ~/.cache/yade-nsd, as scripts/common.sh."""
    return os.environ.get("YADE_NSD_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "yade-nsd")


# What a cached settled bed depends on besides its arguments: this format, and the saved form of the plugin's
# classes (a binary archive of other attributes is misread, not refused): each class's name and base and its
# attributes' types, names and whether they are saved, read from their declarations (docstrings and defaults
# do not enter an archive: changing them keeps the beds).
BED_FORMAT = 1
SAVED_CLASSES = ("law/NSDPhys.hpp", "stepper/DepthTimeStepper.hpp", "stepper/ContactCollector.hpp",
                 "law/Ip2_FrictMat_FrictMat_NSDPhys.hpp", "law/Law2_ScGeom_NSDPhys_NSD.hpp")
_CLASS_DECL = re.compile(r"YADE_CLASS_BASE_DOC\w*\(\s*(\w+)\s*,\s*(\w+)")
_ATTR_DECL = re.compile(r"^\s*\(\(\s*([^,]+?)\s*,\s*(\w+)\s*,")


def saved_form(declaration):
    """The part of a class declaration (a header's text) its binary archive depends on, as lines: the class and
    base names of each YADE_CLASS_BASE_DOC* macro, then the type and name of each attribute that is saved (an
    Attr::noSave one, a report, is not in the archive)."""
    lines = [" ".join(m.groups()) for m in _CLASS_DECL.finditer(declaration)]
    for line in declaration.splitlines():
        m = _ATTR_DECL.match(line)
        if m and "Attr::noSave" not in line:
            lines.append(" ".join(m.groups()))
    return lines


def _bed_key():
    h = hashlib.sha256(f"{BED_FORMAT} {COMPACTION}".encode())
    pkg = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "pkg", "nsd")
    for name in SAVED_CLASSES:
        with open(os.path.join(pkg, name), encoding="utf-8") as f:
            h.update(("\n".join([name] + saved_form(f.read())) + "\n").encode())
    return h.hexdigest()[:10]


def settled_bed_path(n, layers, friction=0.0, steps=10000):
    """The file settled_compacted_bed caches this bed in: cache_dir()/beds/, named by the arguments and by a key of
    what else the bed depends on (BED_FORMAT, COMPACTION, the plugin's saved classes)."""
    n, layers, steps = validate.count("n", n), validate.count("layers", layers), validate.count("steps", steps)
    friction = validate.in_range("friction", friction, 0.0, math.pi / 2, lo_open=False)
    return os.path.join(cache_dir(), "beds", f"compacted-{n}x{n}x{layers}-friction{friction!r}-settled{steps}-{_bed_key()}.yade.gz")


def settled_compacted_bed(n, layers, friction=0.0, steps=10000, cache=True, progress=None):
    """Reset O and load compacted_bed(n, layers, friction) after `steps` steps under a DepthTimeStepper at update
    interval 10 (labelled "stepper"; O.dynDt on): the compacted bed at rest (its relaxation takes thousands of
    steps: 10^4 spheres, 22 x 22 x 21, at 10000 steps kinetic energy ~1e-8 J, unbalancedForce ~0.005). With cache,
    the settled scene is saved in settled_bed_path() on first use and loaded from there, the first time too (a
    run starts from the saved state, whether it settled the bed or not; delete the file to settle again).
    progress(iter) is called every 1000 steps. Returns the sphere ids (the spheres of O)."""
    from yade.wrapper import DepthTimeStepper, Sphere
    path = settled_bed_path(n, layers, friction, steps)  # (validates)
    n, layers, steps = int(n), int(layers), int(steps)
    if not (cache and os.path.exists(path)):
        if cache:
            os.makedirs(os.path.dirname(path), exist_ok=True)  # before minutes of settling, not after
        compacted_bed(n, layers, friction=float(friction))
        add_stepper(DepthTimeStepper(timeStepUpdateInterval=10, label="stepper"))
        while O.iter < steps:
            O.run(min(1000, steps - O.iter), True)
            if progress:
                progress(O.iter)
        if cache:
            tmp = path + f".{os.getpid()}.tmp.yade.gz"  # whole or not at all: another run may read it
            try:
                O.save(tmp)
                os.replace(tmp, path)
            finally:
                if os.path.exists(tmp):
                    os.remove(tmp)
    if cache:
        O.load(path)
    return [b.id for b in O.bodies if isinstance(b.shape, Sphere)]


def add_stepper(stepper):
    """Insert a time stepper right after ForceResetter (before InteractionLoop, as YADE's examples place
    GlobalStiffnessTimeStepper), turn O.dynDt on, and return the stepper."""
    O.engines = O.engines[:1] + [stepper] + O.engines[1:]
    O.dynDt = True
    return stepper
