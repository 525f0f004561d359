# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Chung & Ooi's particle-impact benchmark (Granular Matter 13 (2011) 643-656), tests 1-4, for the NSD law and
DepthTimeStepper, with YADE's Hertz-Mindlin beside them (run inside scripts/yade-nsd, or python with the plugin).

* test 1 - elastic normal impact of two equal spheres (glass; limestone): the largest overlap, the largest force
  and the contact time against Hertz's solution;
* test 2 - elastic normal impact of a sphere on a plane (aluminium alloy; magnesium alloy): the same;
* test 3 - normal impact of a sphere on a plane with damping (aluminium oxide; cast iron), restitution en from
  0.2 to 1: the realised restitution against en (for NSD, en is what the calibration of
  Ip2_FrictMat_FrictMat_NSDPhys aims at; Hertz-Mindlin: Ip2_FrictMat_FrictMat_MindlinPhys(en=en), which
  damps the tangential spring with es = en too);
* test 4 - oblique impact of a sphere on a plane at 3.9 m/s, incidence angle theta from the normal 5-85 deg,
  friction mu = 0.092, en = 0.98 (aluminium oxide; aluminium alloy): tangential restitution et = vt'/vt of the
  centre, rebound spin omega' (scaled: omega' R / (v sin theta)) and the rebound angle of the contact point, against
  the rigid-body Coulomb solution (exact where the sphere slides throughout the contact: tan theta >
  7/2 mu (1+e) for a solid sphere) and against a fine-step reference of the same law (everywhere: where the
  contact sticks, the tangential compliance decides what the rigid-body solution cannot).

The plane is a YADE Wall seen through Ig2_Wall_Sphere_ScGeom(hertzian=True) (R_r = R), 1000 times stiffer
than the sphere (same poisson and density), as in the examples YADE ships with the benchmark; its Hertz
solution is computed for that wall (a rigid one would have 0.1 % larger Y_r: 0.04 % less overlap).

Configurations (CONFIGS): 'hm' and 'nsd' at the fixed step FINE_FRACTION x the Rayleigh time of the sphere
(the examples' step), the bodies starting in touch; 'nsd-default' and 'nsd-tolT' under DepthTimeStepper()
(defaults, or collisionTolerance=T), inserted right after ForceResetter with O.dynDt on, at PHASES onset phases:
the bodies start a gap phase x u x dt1 apart (u the normal approach speed, dt1 the stepper's first step;
phase 0 is the examples' start in touch); 'nsd-fine'/'hm-fine' at REFERENCE_FRACTION x the Rayleigh time, the
references of test 4.

Measurements (impact): the realised normal restitution (normal relative speed after / before); the largest
overlap and normal force over the contact's steps (sampled at the steps: at n steps per contact the samples
of a smooth peak may miss it by up to about 1 - cos(pi/(2n)), 2.5 % of the overlap at n = 7); the contact time from
the free flights before and after (the time between the zero crossings of the gap that the straight
trajectories before and after the contact give: the step boundaries do not quantise it); the steps during which
the contact existed; the wall time of the run (scene built, steps, measurements).
"""
import math
import time

import numpy as np

from .. import analytic, validate
from . import accuracy

# --- the benchmark's set-ups ---------------------------------------------------------------------------------

# per test: the materials (young [Pa], poisson, density [kg/m^3]), the first the default of YADE's example
MATERIALS = {
    1: {"glass": (4.8e10, 0.20, 2800.0), "limestone": (2.0e10, 0.25, 2500.0)},
    2: {"aluminium_alloy": (7.0e10, 0.30, 2699.0), "magnesium_alloy": (4.0e10, 0.35, 1800.0)},
    3: {"aluminium_oxide": (3.8e11, 0.23, 4000.0), "cast_iron": (1.0e11, 0.25, 7000.0)},
    4: {"aluminium_oxide": (3.8e11, 0.23, 4000.0), "aluminium_alloy": (7.0e10, 0.33, 2700.0)},
}
WALL_STIFFNESS = 1000.0  # the plane's young over the sphere's
# radius [m], approach speed [m/s] (test 1: the two spheres at 10 m/s each, head on), partner, friction mu
SETUPS = {
    1: dict(radius=0.010, speed=20.0, partner="sphere", mu=0.35),
    2: dict(radius=0.10, speed=0.2, partner="wall", mu=0.0),
    3: dict(radius=0.0025, speed=3.9, partner="wall", mu=0.0),
    4: dict(radius=0.0025, speed=3.9, partner="wall", mu=0.092),
}
TEST3_ENS = (0.2, 0.4, 0.6, 0.8, 1.0)
TEST4_EN = 0.98
TEST4_ANGLES = tuple(range(5, 90, 5))  # deg, from the normal
XI = 0.25

FINE_FRACTION = 0.01  # of the Rayleigh time: the fixed step of 'hm' and 'nsd', as YADE's examples
REFERENCE_FRACTION = 1e-4  # the fine-step references of test 4 (reference_error_rows: their own error)
PHASES = 8  # onset phases of the stepper's configurations: k/PHASES, k = 0..PHASES-1

# name -> (law, fixed step as a fraction of the Rayleigh time or None, DepthTimeStepper attributes or None)
CONFIGS = {
    "hm": ("hm", FINE_FRACTION, None),
    "nsd": ("nsd", FINE_FRACTION, None),
    "nsd-default": ("nsd", None, {}),
    "nsd-tol0.1": ("nsd", None, {"collisionTolerance": 0.1}),
    "nsd-tol0.01": ("nsd", None, {"collisionTolerance": 0.01}),
    "nsd-tol0.001": ("nsd", None, {"collisionTolerance": 0.001}),
    "nsd-all0.1": ("nsd", None, {"collisionTolerance": 0.1, "collisionQuantities": "all"}),
    "nsd-all0.01": ("nsd", None, {"collisionTolerance": 0.01, "collisionQuantities": "all"}),
    "nsd-all0.001": ("nsd", None, {"collisionTolerance": 0.001, "collisionQuantities": "all"}),
    "hm-default": ("hm", None, {}),
    "hm-tol0.01": ("hm", None, {"collisionTolerance": 0.01}),
    "nsd-fine": ("nsd", REFERENCE_FRACTION, None),
    "hm-fine": ("hm", REFERENCE_FRACTION, None),
}
RUN_CONFIGS = ("hm", "nsd", "nsd-default", "nsd-tol0.1", "nsd-tol0.01", "nsd-tol0.001", "nsd-all0.1", "nsd-all0.01",
               "nsd-all0.001")  # what --full runs
REFERENCES = {"nsd": "nsd-fine", "hm": "hm-fine"}  # test 4: each law's reference

GRIDS = {
    "quick": dict(configs=("nsd", "nsd-default", "nsd-tol0.01"), materials=1, ens=(0.2, 0.6, 1.0),
                  angles=(5, 15, 25, 35, 45, 60, 75, 85)),
    "full": dict(configs=RUN_CONFIGS, materials=2, ens=TEST3_ENS, angles=TEST4_ANGLES),
}
QUANTITY_TOLERANCES = (0.1, 0.01, 0.001)  # of the every-quantity comparison (quantity_rows)


class Impact:
    """One impact of the benchmark: test (1-4), material (a name of MATERIALS[test]), en (the law's
    restitution) and, for test 4, the incidence angle [deg] from the normal."""

    def __init__(self, test, material=None, en=1.0, angle=0.0):
        if test not in SETUPS:
            raise ValueError(f"test must be one of {sorted(SETUPS)}, got {test!r}")
        mats = MATERIALS[test]
        material = material or next(iter(mats))
        if material not in mats:
            raise ValueError(f"material of test {test} must be one of {sorted(mats)}, got {material!r}")
        self.test, self.material = test, material
        self.young, self.poisson, self.density = mats[material]
        s = SETUPS[test]
        self.radius, self.speed, self.partner, self.mu = s["radius"], s["speed"], s["partner"], s["mu"]
        self.en = validate.in_range("en", en, 0.0, 1.0, hi_open=False)
        self.angle = validate.in_range("angle", angle, -1e-12, 90.0, lo_open=False)
        th = math.radians(self.angle)
        self.vn, self.vt = self.speed * math.cos(th), self.speed * math.sin(th)  # normal approach, tangential

    def mass(self):
        return analytic.sphere_mass(self.radius, self.density)

    def kn_mr(self):
        """(Kn, m_r) of the pair: two equal spheres (R_r = R/2, m_r = m/2) or a sphere on the plane."""
        if self.partner == "sphere":
            return analytic.sphere_pair_kn(self.radius, self.young, self.poisson), self.mass() / 2
        return analytic.floor_kn(self.radius, self.young, self.poisson, WALL_STIFFNESS * self.young), self.mass()

    def rayleigh_time(self):
        return analytic.rayleigh_time(self.radius, self.young, self.poisson, self.density)


# --- analytic values -------------------------------------------------------------------------------------------

def hertz(imp):
    """Hertz's elastic impact at the normal approach speed: largest overlap (5 m_r u^2 / (4 Kn))^(2/5), largest
    force Kn d_max^(3/2), contact time (eq. 9, analytic.collision_time)."""
    Kn, mr = imp.kn_mr()
    d = accuracy.peak_overlap(Kn, mr, imp.vn)
    return {"max_overlap": d, "max_force": Kn * d ** 1.5, "contact_time": analytic.collision_time(Kn, mr, imp.vn)}


def sliding_threshold(mu, e):
    """Incidence angle [deg] above which a solid sphere slides throughout the impact: tan theta = 7/2 mu (1+e)
    (the contact point's tangential speed v sin theta falls by mu (1+e) v cos theta (1 + m R^2/I), m R^2/I = 5/2,
    and does not reach zero)."""
    return math.degrees(math.atan(3.5 * mu * (1 + e)))


def rigid_oblique(angle, mu, e):
    """Rigid-body Coulomb solution of a solid sphere's oblique impact on a plane (incidence angle [deg] from the
    normal): (et, omega' R / (v sin theta), rebound angle [deg], regime). Sliding throughout (regime 'sliding'):
    the tangential impulse is mu (1+e) m v cos theta, so et = 1 - mu (1+e) / tan theta, the spin 5/2 mu (1+e) /
    tan theta and the contact point's rebound angle atan((tan theta - 7/2 mu (1+e)) / e). Below the threshold
    (regime 'sticking') the contact point stops and the sphere rolls off: et = omega' = 5/7, angle 0 - what a
    compliant sphere does there depends on its tangential stiffness (Maw, Barber & Fawcett 1976), which this
    solution leaves out."""
    t = math.tan(math.radians(angle))
    q = mu * (1 + e)
    if angle > sliding_threshold(mu, e):
        return 1 - q / t, 2.5 * q / t, math.degrees(math.atan((t - 3.5 * q) / e)), "sliding"
    return 5.0 / 7.0, 5.0 / 7.0, 0.0, "sticking"


# --- scenes and runs -------------------------------------------------------------------------------------------

def build(imp, law, en, gap=0.0):
    """Reset O and set up the impact with the bodies `gap` apart along x (0: in touch), no gravity, the law's
    functors ('nsd': NSD with xi = XI; 'hm': Hertz-Mindlin). The bodies move along +x towards each other: the
    left one first in the ids (the sphere of tests 2-4, whose partner is the wall at x = 0). O.dt is not set."""
    from yade import O, utils
    from .. import scenes
    validate.in_range("gap", gap, 0.0, math.inf, lo_open=False)
    O.reset()
    phi = math.atan(imp.mu)
    mat = O.materials.append(scenes.Material(imp.young, imp.poisson, imp.density, phi).frictmat("sphere"))
    R = imp.radius
    if imp.partner == "sphere":
        a = utils.sphere((-(R + gap / 2), 0, 0), R, material=mat)
        b = utils.sphere((R + gap / 2, 0, 0), R, material=mat)
        a.state.vel, b.state.vel = (imp.vn / 2, 0, 0), (-imp.vn / 2, 0, 0)
    else:
        wmat = O.materials.append(scenes.Material(imp.young, imp.poisson, imp.density, phi).frictmat(
            "plane", young=WALL_STIFFNESS * imp.young))
        a = utils.sphere((-(R + gap), 0, 0), R, material=mat)
        a.state.vel = (imp.vn, imp.vt, 0)
        b = utils.wall(0, axis=0, sense=-1, material=wmat)
    ids = O.bodies.append([a, b])
    ip2, law2 = scenes.law_functors(law, en, XI)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    return tuple(ids)


def _gap(imp, ids):
    from yade import O
    a, b = (O.bodies[i].state for i in ids)
    far = b.pos[0] - (imp.radius if imp.partner == "sphere" else 0.0)
    return far - (a.pos[0] + imp.radius)


def run_impact(imp, config, gap=0.0, record=False, max_steps=10**7, fraction=None):
    """One impact under a configuration (CONFIGS), the bodies `gap` apart. Returns a dict: dt_first (the step the
    first step took), steps (steps during which the contact existed), steps_total, wall_s, e (realised normal
    restitution), et, omega (omega' R / (v sin theta); rad/s in omega_rad_s), rebound [deg] (tests 2-4: the sphere's;
    nan at normal incidence), max_overlap, max_force, contact_time, dt_min, dt_max (the contact's steps) and with
    record=True curve: [(overlap, normal force)] at the contact's steps. fraction: another fixed step (a fraction
    of the Rayleigh time) for a fixed-step configuration."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from .. import scenes
    if config not in CONFIGS:
        raise ValueError(f"config must be one of {sorted(CONFIGS)}, got {config!r}")
    law, own, attrs = CONFIGS[config]
    if fraction is not None and attrs is not None:
        raise ValueError(f"{config} has no fixed step to replace")
    fraction = own if fraction is None else validate.positive("fraction", fraction)
    t0 = time.time()
    ids = build(imp, law, imp.en, gap)
    if attrs is None:
        O.dt = fraction * imp.rayleigh_time()
    else:
        O.dt = FINE_FRACTION * imp.rayleigh_time()  # replaced by the stepper's at its first update
        scenes.add_stepper(DepthTimeStepper(**attrs))
    a, b = (O.bodies[i].state for i in ids)
    u0 = (a.vel - b.vel)[0]
    steps = steps_total = 0
    dmax = fmax = 0.0
    dts, curve = [], []
    dt_first = None
    started = ended = False
    for _ in range(int(max_steps)):
        O.step()
        steps_total += 1
        if dt_first is None:
            dt_first = O.dt  # the step this first step took (the stepper set it before NewtonIntegrator)
        I = O.interactions[ids[0], ids[1]] if O.interactions.has(ids[0], ids[1]) else None
        if I is not None and I.isReal:
            started = True
            steps += 1
            d, f = I.geom.penetrationDepth, I.phys.normalForce.norm()
            dmax, fmax = max(dmax, d), max(fmax, f)
            dts.append(O.dt)
            if record:
                curve.append((d, f))
        elif started:
            ended = True
            break
    if not ended:
        raise RuntimeError(f"{config}: the contact of test {imp.test} did not end within {max_steps} steps")
    rel = a.vel - b.vel
    u1 = -rel[0]  # normal rebound speed
    # free flights: the gap closed at u0 from `gap` at t = 0, and opens at u1 from the contact's end
    t_exit = O.time - _gap(imp, ids) / u1 if u1 > 0 else math.nan
    out = {"dt_first": dt_first, "steps": steps, "steps_total": steps_total, "e": u1 / u0, "max_overlap": dmax,
           "max_force": fmax, "contact_time": t_exit - gap / u0, "dt_min": min(dts), "dt_max": max(dts),
           "et": math.nan, "omega": math.nan, "omega_rad_s": math.nan, "rebound": math.nan}
    if imp.partner == "wall":
        w = -a.angVel[2]  # positive: the spin of rolling along +y on the plane at the sphere's +x side
        out["omega_rad_s"] = w
        if imp.vt > 0:
            out["et"] = a.vel[1] / imp.vt
            out["omega"] = w * imp.radius / imp.vt
        out["rebound"] = math.degrees(math.atan2(a.vel[1] - w * imp.radius, -a.vel[0]))
    out["wall_s"] = time.time() - t0
    if record:
        out["curve"] = curve
    return out


def phase_grid(n=PHASES):
    """The onset phases k/n, k = 0..n-1 (0: in touch)."""
    return [k / n for k in range(validate.count("phases", n))]


def first_step(imp, config):
    """The step the configuration's first step takes on the impact's scene, the bodies in touch."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from .. import scenes
    law, fraction, attrs = CONFIGS[config]
    if attrs is None:
        return fraction * imp.rayleigh_time()
    build(imp, law, imp.en, 0.0)
    O.dt = FINE_FRACTION * imp.rayleigh_time()
    scenes.add_stepper(DepthTimeStepper(**attrs))
    O.step()
    return O.dt


def run_config(imp, config, phases=PHASES, record=False):
    """The impact under a configuration: one run in touch at a fixed step, or one per onset phase
    (phase_grid(phases)) under a stepper, the gap phase x u x the stepper's first step (first_step). Returns the
    run_impact dicts, each with its phase."""
    law, fraction, attrs = CONFIGS[config]
    if attrs is None:
        return [dict(run_impact(imp, config, 0.0, record), phase=0.0)]
    dt1 = first_step(imp, config)
    return [dict(run_impact(imp, config, ph * imp.vn * dt1, record), phase=ph) for ph in phase_grid(phases)]


# --- the tests' rows -------------------------------------------------------------------------------------------

COMMON = ("test", "material", "config", "phase", "dt_first", "steps", "steps_total", "wall_s")
ELASTIC_COLUMNS = COMMON + ("e", "max_overlap", "max_force", "contact_time", "hertz_overlap", "hertz_force",
                            "hertz_time", "err_overlap", "err_force", "err_time")
RESTITUTION_COLUMNS = COMMON + ("en", "e", "err_e", "contact_time")
OBLIQUE_COLUMNS = COMMON + ("angle", "e", "et", "omega", "omega_rad_s", "rebound", "regime", "et_an", "omega_an",
                            "rebound_an", "err_et_an", "err_omega_an", "err_rebound_an", "et_ref", "omega_ref",
                            "rebound_ref", "err_et_ref", "err_omega_ref", "err_rebound_ref")
COLUMNS = {1: ELASTIC_COLUMNS, 2: ELASTIC_COLUMNS, 3: RESTITUTION_COLUMNS, 4: OBLIQUE_COLUMNS}
# error columns: relative (signed: measured / reference - 1), except the rebound angle's, in degrees
ERRORS = {1: ("err_overlap", "err_force", "err_time"), 2: ("err_overlap", "err_force", "err_time"), 3: ("err_e",),
          4: ("err_et_an", "err_omega_an", "err_rebound_an", "err_et_ref", "err_omega_ref", "err_rebound_ref")}


def _common(imp, config, r):
    return {"test": imp.test, "material": imp.material, "config": config, "phase": r["phase"], "dt_first": r["dt_first"],
            "steps": r["steps"], "steps_total": r["steps_total"], "wall_s": r["wall_s"]}


def _materials(test, materials):
    names = list(MATERIALS[test])
    return names[:materials] if isinstance(materials, int) else list(materials)


def _runs(progress, label, n):
    if progress is None:
        return None
    from . import report
    return report.Progress(label, n)


def elastic_rows(test, configs, materials=1, phases=PHASES, curves=None, progress=False):
    """Tests 1 and 2: per material (the first `materials` of MATERIALS[test], or a list of names) and
    configuration, one row per run (ELASTIC_COLUMNS) against hertz(). curves: a dict to which the force-overlap
    curve of each (material, config) at phase 0 is added."""
    if test not in (1, 2):
        raise ValueError(f"elastic_rows is for tests 1 and 2, got {test!r}")
    mats = _materials(test, materials)
    prog = _runs(progress or None, f"test {test}", len(mats) * len(configs))
    rows = []
    for m in mats:
        imp = Impact(test, m, en=1.0)
        h = hertz(imp)
        for c in configs:
            if prog:
                prog.start(f"{m} {c}")
            for r in run_config(imp, c, phases, record=curves is not None):
                if curves is not None and r["phase"] == 0.0:
                    curves[(m, c)] = r["curve"]
                rows.append({**_common(imp, c, r), "e": r["e"], "max_overlap": r["max_overlap"],
                             "max_force": r["max_force"], "contact_time": r["contact_time"],
                             "hertz_overlap": h["max_overlap"], "hertz_force": h["max_force"],
                             "hertz_time": h["contact_time"], "err_overlap": r["max_overlap"] / h["max_overlap"] - 1,
                             "err_force": r["max_force"] / h["max_force"] - 1,
                             "err_time": r["contact_time"] / h["contact_time"] - 1})
            if prog:
                prog.done()
    return rows


def test1_rows(configs, materials=1, phases=PHASES, curves=None, progress=False):
    """Test 1: two equal spheres, head on at 10 m/s each (elastic_rows)."""
    return elastic_rows(1, configs, materials, phases, curves, progress)


def test2_rows(configs, materials=1, phases=PHASES, curves=None, progress=False):
    """Test 2: a sphere on the plane at 0.2 m/s (elastic_rows)."""
    return elastic_rows(2, configs, materials, phases, curves, progress)


def test3_rows(configs, ens=TEST3_ENS, materials=1, phases=PHASES, progress=False):
    """Test 3: a sphere on the plane at 3.9 m/s with restitution en (RESTITUTION_COLUMNS): the realised normal
    restitution against en."""
    mats = _materials(3, materials)
    prog = _runs(progress or None, "test 3", len(mats) * len(ens) * len(configs))
    rows = []
    for m in mats:
        for en in ens:
            imp = Impact(3, m, en=en)
            for c in configs:
                if prog:
                    prog.start(f"{m} en={en:g} {c}")
                for r in run_config(imp, c, phases):
                    rows.append({**_common(imp, c, r), "en": en, "e": r["e"], "err_e": r["e"] / en - 1,
                                 "contact_time": r["contact_time"]})
                if prog:
                    prog.done()
    return rows


def test4_rows(configs, angles=TEST4_ANGLES, materials=1, phases=PHASES, progress=False):
    """Test 4: a sphere on the plane at 3.9 m/s, at each incidence angle [deg], mu = 0.092, en = 0.98
    (OBLIQUE_COLUMNS): et, omega' and the rebound angle against rigid_oblique() (errors only where the sphere
    slides) and against the fine-step reference of the same law (REFERENCES; its rows come first, their own
    err_*_ref nan)."""
    mats = _materials(4, materials)
    refs = [REFERENCES[CONFIGS[c][0]] for c in configs]
    order = list(dict.fromkeys(refs)) + [c for c in configs if c not in refs]
    prog = _runs(progress or None, "test 4", len(mats) * len(angles) * len(order))
    rows = []
    for m in mats:
        for ang in angles:
            imp = Impact(4, m, en=TEST4_EN, angle=ang)
            et_an, w_an, th_an, regime = rigid_oblique(ang, imp.mu, TEST4_EN)
            ref = {}
            for c in order:
                if prog:
                    prog.start(f"{m} {ang:g} deg {c}")
                for r in run_config(imp, c, phases):
                    if c in REFERENCES.values():
                        ref[c] = r
                    rr = ref.get(REFERENCES[CONFIGS[c][0]])
                    sliding = regime == "sliding"
                    row = {**_common(imp, c, r), "angle": ang, "e": r["e"], "et": r["et"], "omega": r["omega"],
                           "omega_rad_s": r["omega_rad_s"], "rebound": r["rebound"], "regime": regime,
                           "et_an": et_an, "omega_an": w_an, "rebound_an": th_an,
                           "err_et_an": r["et"] / et_an - 1 if sliding else math.nan,
                           "err_omega_an": r["omega"] / w_an - 1 if sliding else math.nan,
                           "err_rebound_an": r["rebound"] - th_an if sliding else math.nan}
                    own = c in REFERENCES.values()
                    for q, err in (("et", lambda x, y: x / y - 1), ("omega", lambda x, y: x / y - 1),
                                   ("rebound", lambda x, y: x - y)):
                        row[f"{q}_ref"] = rr[q] if rr else math.nan
                        row[f"err_{q}_ref"] = err(r[q], rr[q]) if rr and not own else math.nan
                    rows.append(row)
                if prog:
                    prog.done()
    return rows


IN_TOUCH_COLUMNS = ("test", "material", "config", "en", "offset", "steps", "e", "err_e")


def in_touch_rows(configs, ens=TEST3_ENS, materials=2, offsets=(0.0, 1e-9, 1e-6)):
    """How the start in touch (phase 0) differs from starts just apart: the realised e of test 3 (each en) and of
    test 1 (elastic) with the bodies offset x u x the first step apart, per configuration (IN_TOUCH_COLUMNS)."""
    rows = []
    cases = [(3, m, en) for m in _materials(3, materials) for en in ens] + [(1, m, 1.0) for m in _materials(1, materials)]
    for test, m, en in cases:
        imp = Impact(test, m, en=en)
        for c in configs:
            dt1 = first_step(imp, c)
            for off in offsets:
                r = run_impact(imp, c, off * imp.vn * dt1)
                rows.append({"test": test, "material": m, "config": c, "en": en, "offset": off, "steps": r["steps"],
                             "e": r["e"], "err_e": r["e"] / en - 1})
    return rows


# --- summaries -------------------------------------------------------------------------------------------------

def worst_errors(rows, test, where=None):
    """Per configuration (in the rows' order): the worst (largest in magnitude, sign kept) of each error column
    of the test and where it was found (material, case, phase); where: a predicate selecting the rows (e.g. one
    regime of test 4)."""
    out = []
    rows = [r for r in rows if where is None or where(r)]
    for c in dict.fromkeys(r["config"] for r in rows):
        sub = [r for r in rows if r["config"] == c]
        row = {"config": c}
        for col in ERRORS[test]:
            vals = [r for r in sub if isinstance(r[col], float) and math.isfinite(r[col])]
            if not vals:
                row[col], row[col + "_at"] = math.nan, ""
                continue
            w = max(vals, key=lambda r: abs(r[col]))
            row[col] = w[col]
            case = {3: f" en={w.get('en', 0):g}", 4: f" {w.get('angle', 0):g} deg"}.get(test, "")
            row[col + "_at"] = f"{w['material']}{case} phase {w['phase']:g}"
        out.append(row)
    return out


def restitution_table(rows):
    """Test 3 per configuration: the largest over-restitution max(e/en - 1) and the worst |e/en - 1| at each en
    (over the materials and onset phases), in the columns over and en=<value>."""
    ens = sorted({r["en"] for r in rows})
    out = []
    for c in dict.fromkeys(r["config"] for r in rows):
        sub = [r for r in rows if r["config"] == c]
        row = {"config": c, "over": max(r["err_e"] for r in sub)}
        for en in ens:
            row[f"en={en:g}"] = max((r["err_e"] for r in sub if r["en"] == en), key=abs)
        out.append(row)
    return out


REFERENCE_ERROR_COLUMNS = ("material", "angle", "config", "fraction", "et", "omega", "rebound", "et_coarse",
                           "omega_coarse", "rebound_coarse", "err_et", "err_omega", "err_rebound")


def reference_error_rows(angles, materials=1, laws=("nsd",), ratio=3.0):
    """The fine-step references' own error (test 4): each law's reference at REFERENCE_FRACTION and at `ratio`
    times that step; the tangential response converges at first order in the step (measured: the difference
    falls by the ratio of the steps), so the reference's error is estimated as the difference over (ratio - 1)
    (Richardson): err_et, err_omega relative, err_rebound in degrees."""
    rows = []
    for m in _materials(4, materials):
        for ang in angles:
            imp = Impact(4, m, en=TEST4_EN, angle=ang)
            for law in laws:
                ref = REFERENCES[law]
                fine = run_impact(imp, ref)
                coarse = run_impact(imp, ref, fraction=ratio * REFERENCE_FRACTION)
                rows.append({"material": m, "angle": ang, "config": ref, "fraction": REFERENCE_FRACTION,
                             "et": fine["et"], "omega": fine["omega"], "rebound": fine["rebound"],
                             "et_coarse": coarse["et"], "omega_coarse": coarse["omega"],
                             "rebound_coarse": coarse["rebound"],
                             "err_et": (fine["et"] - coarse["et"]) / (ratio - 1) / fine["et"],
                             "err_omega": (fine["omega"] - coarse["omega"]) / (ratio - 1) / fine["omega"],
                             "err_rebound": (fine["rebound"] - coarse["rebound"]) / (ratio - 1)})
    return rows


# --- every quantity: collisionQuantities = 'all' against 'normal' and the best fixed step -------------------------

# The quantities of quantity_errors, on the scales of DepthTimeStepper.collisionQuantities: relative errors but the
# spin's, in units of its rigid-body rolling-off value (omega' R/(v sin theta) = 5/7 on the plane), and the rebound
# angle's, relative to the incidence angle.
QUANTITIES = ("max_overlap", "max_force", "contact_time", "e", "et", "omega_roll", "rebound")
ROLLING_SPIN = 5.0 / 7.0


def quantity_reference(imp):
    """The reference of every quantity: Hertz's peaks and contact time and e = 1 (elastic head on), else the fine
    step of the same law (nsd-fine, the bodies in touch) with e = en (what the calibration realises)."""
    if imp.en == 1.0 and imp.angle == 0:
        return {**hertz(imp), "e": 1.0}
    ref = run_impact(imp, "nsd-fine")
    return {**ref, "e": imp.en}


def quantity_errors(imp, r, ref):
    """|errors| of the run r against quantity_reference ref (QUANTITIES; the tangential ones nan head on)."""
    out = {q: abs(r[q] / ref[q] - 1) for q in ("max_overlap", "max_force", "contact_time", "e")}
    oblique = imp.vt > 0 and imp.mu > 0
    out["et"] = abs(r["et"] / ref["et"] - 1) if oblique else math.nan
    out["omega_roll"] = abs(r["omega"] - ref["omega"]) / ROLLING_SPIN if oblique else math.nan
    out["rebound"] = abs(r["rebound"] - ref["rebound"]) / imp.angle if oblique else math.nan
    return out


def quantity_impacts(grid):
    """The impacts of the every-quantity comparison: tests 1 and 2, test 3 at the grid's en below 1 (the first
    material of each: the dimensionless normal collision is the same for any Hertz pair at a given en), test 4 at its
    angles for the grid's materials (the stiffness ratio kappa, which the tangential quantities depend on, differs)."""
    g = GRIDS[grid]
    return ([Impact(1), Impact(2)] + [Impact(3, en=en) for en in g["ens"] if en < 1]
            + [Impact(4, m, en=TEST4_EN, angle=a) for m in list(MATERIALS[4])[:g["materials"]] for a in g["angles"]])


def impact_name(imp):
    """T1, T2, T3 en=.., T4 .. deg; test 4's second material named after the angle."""
    second = imp.material != next(iter(MATERIALS[imp.test]))
    return (f"T{imp.test}" + (f" en={imp.en:g}" if imp.test == 3 else "") + (f" {imp.angle:g} deg" if imp.test == 4 else "")
            + (f" {imp.material}" if second else ""))


def _worst(imp, runs, ref):
    w = {q: 0.0 for q in QUANTITIES}
    for r in runs:
        for q, v in quantity_errors(imp, r, ref).items():
            w[q] = max(w[q], v) if math.isfinite(v) else math.nan
    return w


def fixed_runs(imp, n, phases=PHASES):
    """The impact at the fixed step t_c/n (t_c: the elastic collision time at the normal approach speed), one run
    per onset phase (the gap phase x u x dt)."""
    Kn, mr = imp.kn_mr()
    dt = analytic.collision_time(Kn, mr, imp.vn) / n
    return [dict(run_impact(imp, "nsd", ph * imp.vn * dt, fraction=dt / imp.rayleigh_time()), phase=ph)
            for ph in phase_grid(phases)]


def best_fixed(imp, ref, tol, phases=PHASES, n0=4.0, coarse=1.1, fine=1.02, span=2.0):
    """The largest fixed steps at which every quantity is within tol at every phase: n from n0 up by the factor
    `coarse` to the first n that meets it, then from the last one that did not up by `fine`: the first n met
    (`first`; the error is a sawtooth in n, so it may be a dip of it), and scanning on by `fine` up to span x that
    n, the first n from which on every n scanned meets it (`from_on`). Returns {kind: (n, its runs)}."""
    def ok(n):
        runs = fixed_runs(imp, n, phases)
        return all(not (v > tol) for v in _worst(imp, runs, ref).values()), runs
    lo, n = None, n0
    while True:
        good, runs = ok(n)
        if good:
            break
        lo, n = n, n * coarse
    first = (n, runs)
    m = lo * fine if lo is not None else n
    while lo is not None and m < n:
        good, r = ok(m)
        if good:
            first = (m, r)
            break
        m *= fine
    top, m, on = first[0] * span, first[0], first
    while m < top:
        good, r = ok(m)
        if not good:
            on = None
        elif on is None:
            on = (m, r)
        m *= fine
    return {"first": first, "from_on": on if on is not None else (math.inf, [])}


QUANTITY_COLUMNS = ("case", "tolerance", "config", "n", "steps_mean", "wall_mean_s") + QUANTITIES
FIXED_LABELS = {"first": "best fixed", "from_on": "best fixed from on"}


def quantity_rows(grid="quick", tolerances=QUANTITY_TOLERANCES, phases=PHASES, progress=False):
    """Per impact (quantity_impacts) and tolerance: 'normal' (nsd-tolT) and 'all' (nsd-allT) under the stepper and
    the best fixed steps (best_fixed, FIXED_LABELS; n = t_c/dt), each with the steps its contacts lasted (mean over the phases),
    the wall time of a run and the worst |error| of every quantity over the phases (QUANTITY_COLUMNS)."""
    imps = quantity_impacts(grid)
    prog = _runs(progress or None, "quantities", len(imps))
    rows = []
    for imp in imps:
        if prog:
            prog.start(impact_name(imp))
        ref = quantity_reference(imp)
        Kn, mr = imp.kn_mr()
        tc = analytic.collision_time(Kn, mr, imp.vn)
        for tol in tolerances:
            for label, cfg in (("normal", f"nsd-tol{tol:g}"), ("all", f"nsd-all{tol:g}")):
                runs = run_config(imp, cfg, phases)
                rows.append({"case": impact_name(imp), "tolerance": tol, "config": label,
                             "n": float(np.mean([tc * r["steps"] / r["contact_time"] for r in runs])),
                             "steps_mean": float(np.mean([r["steps"] for r in runs])),
                             "wall_mean_s": float(np.mean([r["wall_s"] for r in runs])), **_worst(imp, runs, ref)})
            for kind, (n, runs) in best_fixed(imp, ref, tol, phases).items():
                rows.append({"case": impact_name(imp), "tolerance": tol, "config": FIXED_LABELS[kind], "n": n,
                             "steps_mean": float(np.mean([r["steps"] for r in runs])) if runs else math.inf,
                             "wall_mean_s": float(np.mean([r["wall_s"] for r in runs])) if runs else math.nan,
                             **(_worst(imp, runs, ref) if runs else {q: math.nan for q in QUANTITIES})})
        if prog:
            prog.done()
    return rows


def cost_rows(rows):
    """Per (test, configuration): runs, the steps the contacts lasted (mean, min, max) and the wall time (mean per
    run, total)."""
    out = []
    for key in dict.fromkeys((r["test"], r["config"]) for r in rows):
        sub = [r for r in rows if (r["test"], r["config"]) == key]
        steps = [r["steps"] for r in sub]
        walls = [r["wall_s"] for r in sub]
        out.append({"test": key[0], "config": key[1], "runs": len(sub), "steps_mean": float(np.mean(steps)),
                    "steps_min": min(steps), "steps_max": max(steps), "wall_mean_s": float(np.mean(walls)),
                    "wall_total_s": float(sum(walls))})
    return out


COST_COLUMNS = ("test", "config", "runs", "steps_mean", "steps_min", "steps_max", "wall_mean_s", "wall_total_s")


# --- plots -----------------------------------------------------------------------------------------------------

DPI = 80
STYLES = {"hm": dict(color="C0", ls="-", marker="none"), "nsd": dict(color="C1", ls="--", marker="none"),
          "nsd-default": dict(color="C3", ls=":", marker="o"), "nsd-tol0.1": dict(color="C4", ls="none", marker="v"),
          "nsd-tol0.01": dict(color="C2", ls="none", marker="s"), "nsd-tol0.001": dict(color="C5", ls="none", marker="D"),
          "nsd-all0.1": dict(color="C6", ls="none", marker="^"), "nsd-all0.01": dict(color="C8", ls="none", marker="P"),
          "nsd-all0.001": dict(color="C9", ls="none", marker="X"),
          "nsd-fine": dict(color="k", ls="-", marker="none"), "hm-fine": dict(color="0.5", ls="-", marker="none")}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_force_overlap(test, curves, path, material=None):
    """Normal force against overlap of the test's impact (1 or 2) in each configuration of curves (phase 0), with
    Hertz's F = Kn d^(3/2) up to the largest overlap."""
    plt = _plt()
    imp = Impact(test, material)
    h = hertz(imp)
    Kn, _ = imp.kn_mr()
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    d = np.linspace(0, h["max_overlap"], 200)
    ax.plot(d * 1e6, Kn * d ** 1.5 / 1e3, color="0.75", lw=5, label="Hertz")
    for (m, c), cv in curves.items():
        if m != imp.material or not cv:
            continue
        st = STYLES.get(c, {})
        xs, ys = [p[0] * 1e6 for p in cv], [p[1] / 1e3 for p in cv]
        ax.plot(xs, ys, color=st.get("color"), ls=st.get("ls", "-") if st.get("ls") != "none" else "-",
                marker=st.get("marker") if len(cv) < 60 else "none", ms=4, lw=1, label=f"{c} ({len(cv)} steps)")
    ax.set_xlabel("overlap [µm]")
    ax.set_ylabel("normal force [kN]")
    ax.set_title(f"Test {test}: {imp.material}, {'sphere-sphere' if imp.partner == 'sphere' else 'sphere-plane'}, "
                 f"{imp.vn:g} m/s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_restitution(rows, path):
    """Test 3: the realised restitution's relative error e/en - 1 against en, every configuration (the stepper's:
    every onset phase; filled: phase 0, the bodies in touch at the start), whole range and zoomed to +-1.2 %."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.9))
    ens = sorted({r["en"] for r in rows})
    configs = list(dict.fromkeys(r["config"] for r in rows))
    for ax in axes:
        for k, c in enumerate(configs):
            st = STYLES.get(c, {})
            for mk, m in zip(("o", "^"), dict.fromkeys(r["material"] for r in rows)):
                sub = [r for r in rows if r["config"] == c and r["material"] == m]
                dx = (k - (len(configs) - 1) / 2) * 0.012
                for filled in (False, True):
                    pts = [r for r in sub if (r["phase"] == 0.0) == filled]
                    ax.plot([r["en"] + dx for r in pts], [100 * r["err_e"] for r in pts], ls="none", marker=mk,
                            mfc=st.get("color") if filled else "none", color=st.get("color"), ms=5,
                            label=f"{c} {m}" if not filled and ax is axes[0] else None)
        ax.axhline(0, color="0.6", lw=1)
        for y in (-0.5, 0.5):
            ax.axhline(y, color="0.6", lw=0.8, ls=":")
        ax.set_xticks(ens)
        ax.set_xlabel("en (target)")
        ax.set_ylabel("e / en - 1 [%]")
    axes[1].set_ylim(-1.2, 1.2)
    axes[1].set_title("zoom", fontsize=9)
    axes[0].legend(fontsize=6, ncol=2)
    fig.suptitle("Test 3: realised restitution (every onset phase of the stepper's runs; filled: phase 0, the bodies "
                 "in touch at the start)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_oblique(rows, path, material=None):
    """Test 4: et, omega' R/(v sin theta) and the contact point's rebound angle against the incidence angle:
    the rigid-body solution (sliding: line; sticking: its rolling values, dashed), the fine-step references
    (lines) and the other configurations (markers; every onset phase)."""
    plt = _plt()
    material = material or next(iter(MATERIALS[4]))
    rows = [r for r in rows if r["material"] == material]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.9))
    th0 = sliding_threshold(SETUPS[4]["mu"], TEST4_EN)
    grid = np.linspace(1, 89, 400)
    an = [rigid_oblique(a, SETUPS[4]["mu"], TEST4_EN) for a in grid]
    for ax, q, k, label in zip(axes, ("et", "omega", "rebound"), (0, 1, 2),
                               ("tangential restitution et", "omega' R / (v sin theta)", "rebound angle [deg]")):
        sl = grid > th0
        ax.plot(grid[sl], [a[k] for a, s in zip(an, sl) if s], color="0.7", lw=4, label="rigid, sliding")
        ax.plot(grid[~sl], [a[k] for a, s in zip(an, sl) if not s], color="0.7", lw=2, ls="--",
                label="rigid, rolling off")
        ax.axvline(th0, color="0.8", lw=0.8)
        for c in dict.fromkeys(r["config"] for r in rows):
            st = STYLES.get(c, {})
            sub = [r for r in rows if r["config"] == c]
            if c in REFERENCES.values():
                ax.plot([r["angle"] for r in sub], [r[q] for r in sub], color=st.get("color"), lw=1, label=c)
            else:
                ax.plot([r["angle"] for r in sub], [r[q] for r in sub], ls="none", marker=st.get("marker", "o")
                        if st.get("marker") != "none" else "x", mfc="none", color=st.get("color"), ms=5, label=c)
        ax.set_xlabel("incidence angle [deg]")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Test 4: oblique impact, {material}, mu = {SETUPS[4]['mu']:g}, en = {TEST4_EN:g} "
                 f"(sliding above {th0:.1f} deg)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
