# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The untidy scenes that break time steppers (the stability matrix's hard cases), as builders.

Each case builds a scene ready to be run from t = 0 (settled first where the case is about a bed at
rest, with a fixed safe step and numerical damping that are then removed), with one law ('nsd': this
project's NSD law, 'hm': YADE's Hertz-Mindlin) and without a time stepper: the matrix installs the policy
under test (yade_nsd.policies) and judges the run by YADE's energy tracker (yade_nsd.verdict).

A case knows what it puts in (energy_in: the impactor's kinetic energy, the kick's, or the gravity work
the tracker counts), how long to run it (steps, in units of the settling step: shorter in the quick grid)
and the box its bodies must stay in.

Cases (CASES):
  column_deep        1-D column of N spheres at its static overlaps, kicked (N = 300 quick, 10^4 full)
  bed_steel, bed_soft  3-D beds of E = 2e11 and 1e6 Pa poured and settled, kicked
  en_0.05            a bed with en = 0.05 (strong damping)
  xi_0, xi_0.25, xi_0.5  the NSD law's damping exponent (NSD only)
  polydisperse       radius ratio 10 (mass ratio 1000), poured
  heavy_on_light     a steel sphere dropped on a settled glass bed
  impact_10ms        a sphere 4x the bed's radius hitting a settled bed at 10 m/s
  clumps             a bed of 2- and 4-sphere clumps, poured
  periodic           a periodic cell of spheres compressed by the cell's velocity gradient
  facets             spheres settled on a facet plate that then moves up
"""
import math
import random

from .. import analytic, scenes

GLASS = dict(young=6e10, poisson=0.23, density=2500.0)
STEEL = dict(young=2e11, poisson=0.3, density=7800.0)
SOFT = dict(young=1e6, poisson=0.3, density=2500.0)
DEFAULT = dict(young=1e7, poisson=0.3, density=2500.0)
QUICK_STEPS = 1000


class Case:
    """A hard case: name, the laws it applies to, and build(law, quick) -> info (builds O)."""

    def __init__(self, name, builder, laws=("nsd", "hm")):
        self.name, self.builder, self.laws = name, builder, tuple(laws)

    def build(self, law, quick=True):
        if law not in self.laws:
            raise ValueError(f"case {self.name!r} applies to the laws {self.laws}, not {law!r}")
        self.info = self.builder(law, quick) or {}
        return self.info

    def __repr__(self):
        return f"Case({self.name!r})"


# --- helpers -------------------------------------------------------------------------------------------

def _material(props, friction=0.5):
    return scenes.Material(props["young"], props["poisson"], props["density"], friction=friction)


def _functors(law, en, xi=0.25):
    """The law's functors (scenes.law_functors); Hertz-Mindlin with the tangential restitution es = en."""
    return scenes.law_functors(law, en=en, xi=xi, es=en)


def settle(max_steps, damping=0.4, rest=1e-4, chunk=200):
    """Settle the current scene with NewtonIntegrator damping and a temporary DepthTimeStepper (safety 0.5,
    updated every 10 steps: preparation only, not under test) until the kinetic energy is below rest x its
    largest value (or max_steps); then remove both, zero the velocities and reset time and energies: the
    scene is a bed at rest at t = 0, its step left at the settling stepper's last one."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from ..measure import run_until_still
    newton = [e for e in O.engines if type(e).__name__ == "NewtonIntegrator"][0]
    newton.damping = damping
    engines = list(O.engines)
    scenes.add_stepper(DepthTimeStepper(safety=0.5, timeStepUpdateInterval=10))
    run_until_still(rest, max(1, max_steps // chunk), chunk)
    O.engines = engines
    O.dynDt = False
    newton.damping = 0.0
    for b in O.bodies:
        if b.dynamic:
            b.state.vel = (0, 0, 0)
            b.state.angVel = (0, 0, 0)
    O.resetTime()
    O.energy.clear()


def kick(speed, seed=3):
    """Random velocities of the given magnitude (each component uniform in [-speed, speed]) on the free
    dynamic bodies (spheres and clumps, not clump members, which move with their clump): a small
    perturbation of a bed at rest. Returns the kinetic energy put in."""
    from yade import O
    from ..measure import kinetic_energy
    rnd = random.Random(seed)
    for b in O.bodies:
        if b.dynamic and not b.isClumpMember:
            b.state.vel = tuple(speed * (2 * rnd.random() - 1) for _ in range(3))
    return kinetic_energy()


def _rayleigh(props, R):
    return analytic.rayleigh_time(R, props["young"], props["poisson"], props["density"])


def _poured_bed(law, quick, props, en=0.5, xi=0.25, n=None, fuzz=0.05, R=0.5e-3, friction=0.5, settled=True):
    """A bed in a box, settled: for small fuzz a slightly disordered lattice that is nearly in place
    (scenes.bed_3d: stiff materials settle in a few thousand steps), else poured from a random cloud
    (yade.pack.SpherePack.makeCloud) with radii R (1 +- fuzz)."""
    from yade import O, pack, utils
    if fuzz <= 0.1:
        side_n, layers = (5, 5) if quick else (11, 12)
        scenes.bed_3d(side_n, layers, radius=R, material=_material(props, friction), law=_functors(law, en, xi),
                            wall_friction=friction, polydispersity=fuzz)
        if settled:
            settle(60000 if quick else 200000)
        side = 2 * R * side_n + R
        return {"side": side, "height": layers * 2 * R, "R": R}
    n = n or (120 if quick else 1500)
    mat = _material(props, friction)
    ip2, law2 = _functors(law, en, xi)
    O.reset()
    pmat = O.materials.append(mat.frictmat("particles"))
    # a cloud of solid fraction 0.2, 2.5 x as high as wide (the mean sphere volume grows with fuzz)
    side = R * (n * 4 / 3 * math.pi * (1 + fuzz**2) / (0.2 * 2.5)) ** (1 / 3)
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, side, 2.5 * side), rMean=R, rRelFuzz=fuzz, num=n, seed=1)
    walls = scenes._box_walls((0, 0, 0), (side, side, 0), [0, 1], pmat)
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=pmat))
    sp.toSimulation(material=pmat)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -9.81))
    if settled:
        settle(60000 if quick else 200000)
    return {"side": side, "height": 2.5 * side, "R": R, "walls": walls}


def _steps(quick, full):
    """How long a case runs, in steps of its settling step: QUICK_STEPS in the quick grid (short enough
    that the reference run at a fifth of that step fits in the quick grid's step cap), else `full`."""
    return min(full, QUICK_STEPS) if quick else full


def _box(side, height):
    return (-0.1 * side, -0.1 * side, -0.1 * side), (1.1 * side, 1.1 * side, 4 * height)


# --- the cases -----------------------------------------------------------------------------------------

def _column_deep(law, quick):
    from yade import O
    N = 300 if quick else 10000
    scenes.column_1d(N, material=_material(DEFAULT, 0.0), en=0.5, law=_functors(law, 0.5), preloaded=True)
    O.step()  # the contacts' stiffnesses exist after a step: the exact limit of the start state needs them
    O.resetTime()
    k = kick(1e-5)
    return {"energy_in": k, "steps": _steps(quick, 3000), "bounds": ((-1, -1, -1e-3), (1, 1, 2 * N * 1e-3))}


def _bed(props, en=0.5, xi=0.25, fuzz=0.05):
    def build(law, quick):
        info = _poured_bed(law, quick, props, en=en, xi=xi, fuzz=fuzz)
        k = kick(1e-3)
        info.update(energy_in=k, steps=_steps(quick, 2000), bounds=_box(info["side"], info["height"]))
        return info
    return build


def _heavy_on_light(law, quick):
    from yade import O, utils
    info = _poured_bed(law, quick, GLASS)
    top = max(b.state.pos[2] + b.shape.radius for b in O.bodies if b.dynamic)
    steel = O.materials.append(_material(STEEL).frictmat("steel"))
    s = info["side"]
    # radius ratio 6, but clear of the side walls: the quick bed is 11 R wide, and a 12 R sphere would
    # start squeezed between the walls, its elastic energy ~3000 x the drop's
    Rs = min(6 * info["R"], 0.4 * s)
    b = utils.sphere((s / 2, s / 2, top + Rs * 1.01), Rs, material=steel)
    b.state.vel = (0, 0, -1.0)
    O.bodies.append(b)
    info.update(energy_in=0.5 * b.state.mass * 1.0, steps=_steps(quick, 4000), bounds=_box(s, info["height"]))
    return info


def _impact(law, quick):
    from yade import O, utils
    info = _poured_bed(law, quick, DEFAULT, fuzz=0.3)
    top = max(b.state.pos[2] + b.shape.radius for b in O.bodies if b.dynamic)
    Ri = 4 * info["R"]
    s = info["side"]
    b = utils.sphere((s / 2, s / 2, top + Ri * 1.001), Ri, material=O.materials[0])
    b.state.vel = (0, 0, -10.0)
    O.bodies.append(b)
    lo, hi = _box(s, info["height"])
    # the impactor may rebound by up to v^2/(2g) = 5 m
    info.update(energy_in=0.5 * b.state.mass * 100.0, steps=_steps(quick, 3000), bounds=(lo, (hi[0], hi[1], 8.0)))
    return info


def _clumps(law, quick):
    """2- and 4-sphere clumps (alternately), poured and settled, kicked."""
    from yade import O, utils
    n = 80 if quick else 500
    mat = _material(DEFAULT, 0.5)
    ip2, law2 = _functors(law, 0.5)
    O.reset()
    pmat = O.materials.append(mat.frictmat("particles"))
    R = 0.5e-3
    side = 12 * R * math.ceil(math.sqrt(n / 6.0)) / 2
    per_layer = max(1, int(side / (4 * R))) ** 2
    layers = math.ceil(n / per_layer)
    scenes._box_walls((0, 0, 0), (side, side, 0), [0, 1], pmat)
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=pmat))
    rnd = random.Random(2)
    k = 0
    cells = int(side / (4 * R))
    for layer in range(layers):
        for i in range(cells):
            for j in range(cells):
                if k >= n:
                    break
                c = (2 * R + 4 * R * i, 2 * R + 4 * R * j, 2 * R + 4.5 * R * layer)
                if k % 2 == 0:  # a dumbbell: two spheres 1.2 R apart (overlapping members)
                    members = [utils.sphere((c[0] - 0.6 * R, c[1], c[2]), R, material=pmat),
                               utils.sphere((c[0] + 0.6 * R, c[1], c[2]), R, material=pmat)]
                else:  # a tetrahedron of four spheres of radius 0.8 R
                    r = 0.8 * R
                    d = 0.7 * R
                    members = [utils.sphere((c[0] + d * sx, c[1] + d * sy, c[2] + d * sz), r, material=pmat)
                               for sx, sy, sz in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))]
                cid = O.bodies.appendClumped(members)[0]
                O.bodies[cid].state.angVel = tuple(50 * (rnd.random() - 0.5) for _ in range(3))
                k += 1
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -9.81))
    settle(60000 if quick else 200000)
    return {"energy_in": kick(1e-3), "steps": _steps(quick, 2000), "bounds": _box(side, 4.5 * R * layers), "side": side}


def _periodic(law, quick):
    """A periodic cell of spheres under isotropic compression by the cell's velocity gradient (no
    gravity): contacts form and stiffen while the cell shrinks (strain rate 30/s; 90/s over the quick grid's third of the time)."""
    from yade import O, pack
    from yade.minieigenHP import Matrix3
    n = 150 if quick else 2000  # quick: the exact limit of the jammed cell (6 dofs a sphere, dense) costs n^3
    mat = _material(DEFAULT, 0.3)
    ip2, law2 = _functors(law, 0.5)
    O.reset()
    O.periodic = True
    R = 0.5e-3
    side = R * (n * 4 / 3 * math.pi * 1.04 / 0.3) ** (1 / 3)
    O.cell.hSize = Matrix3(side, 0, 0, 0, side, 0, 0, 0, side)
    pmat = O.materials.append(mat.frictmat("particles"))
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, side, side), rMean=R, rRelFuzz=0.2, num=n, periodic=True, seed=1)
    sp.toSimulation(material=pmat)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    # from solid fraction 0.3 the cell jams (~0.6, half the volume) at about 2/3 of the run and is then
    # compressed further: contacts form and stiffen while the policy runs
    steps = _steps(quick, 3000)
    rate = 30.0 * 3000 / steps  # the same strain in the quick run's shorter time
    O.cell.velGrad = Matrix3(-rate, 0, 0, 0, -rate, 0, 0, 0, -rate)
    O.dt = 0.1 * _rayleigh(DEFAULT, 0.8 * R)
    # the work of the cell on the spheres is not in YADE's energy tracker: judged by kinetic-energy growth
    return {"energy_in": None, "steps": steps, "bounds": None, "side": side, "judge": "kinetic"}


def _facets(law, quick):
    """Spheres settled on a plate of two facets, which then moves up at 0.05 m/s."""
    from yade import O, utils
    info = _poured_bed(law, quick, DEFAULT, settled=False)
    s = info["side"]
    pmat = O.materials[0]
    z = -1e-4  # just below the floor wall, which is removed
    floor = [b.id for b in O.bodies if b.shape.__class__.__name__ == "Wall" and b.shape.axis == 2]
    for i in floor:
        O.bodies.erase(i)
    plate = O.bodies.append([utils.facet(((0, 0, z), (s, 0, z), (s, s, z)), material=pmat, fixed=True),
                             utils.facet(((0, 0, z), (s, s, z), (0, s, z)), material=pmat, fixed=True)])
    ip2, law2 = _functors(law, 0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -9.81), facets=True)
    settle(60000 if quick else 200000)
    for i in plate:
        O.bodies[i].state.vel = (0, 0, 0.05)
    info.update(energy_in=None, steps=_steps(quick, 3000), bounds=_box(s, info["height"]), judge="kinetic", plate=plate)
    return info


CASES = {c.name: c for c in (
    Case("column_deep", _column_deep),
    Case("bed_steel", _bed(STEEL)),
    Case("bed_soft", _bed(SOFT)),
    Case("en_0.05", _bed(DEFAULT, en=0.05)),
    Case("xi_0", _bed(DEFAULT, xi=0.0), laws=("nsd",)),
    Case("xi_0.25", _bed(DEFAULT, xi=0.25), laws=("nsd",)),
    Case("xi_0.5", _bed(DEFAULT, xi=0.5), laws=("nsd",)),
    Case("polydisperse", _bed(DEFAULT, fuzz=9 / 11)),
    Case("heavy_on_light", _heavy_on_light),
    Case("impact_10ms", _impact),
    Case("clumps", _clumps),
    Case("periodic", _periodic),
    Case("facets", _facets),
)}


def case(name):
    """The case of that name (ValueError listing the names otherwise)."""
    if name not in CASES:
        raise ValueError(f"case must be one of {sorted(CASES)}, got {name!r}")
    return CASES[name]
