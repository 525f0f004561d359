# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Time to solution: the wall time each time-step policy takes to bring a scene from the same saved state to
the same simulated time, against the best fixed step found afterwards (the oracle).

Protocol for one scene and law (prepare, then rounds):

* The scene is built (SCENES: builders over yade_nsd.scenes) and saved in memory (O.saveTmp); every run starts
  from it (O.loadTmp), with YADE's energy tracker on in every run (the verdicts need it; it costs every policy
  alike) and O.timingEnabled on.
* Duration: the default policy (DEFAULT, `DepthTimeStepper()` as a user writes it, placed by scenes.add_stepper)
  runs `steps` steps (or a scene's own simulated time `duration`); the simulated time it reached is the duration
  of every run of that scene, and its mean step (duration / steps) is the **base step** of the fixed fractions.
  The base is the default's mean step, not the exact limit: the exact limit (yade_nsd.stability) is not
  computable beyond ~1500 bodies and changes along a pour; it is computed where it can be, at the end of the
  reference run, for the verdicts' dt_over_limit.
* Reference: a fine fixed step, REFERENCE_FRACTION (0.1) x the base, to the same time. Its outcome
  (outcome()) is the one the others are compared with (outcome_err), its largest kinetic energy the one
  growth is measured against (verdict.KINETIC_GROWTH), its energy drift the model's own (allowed on top of
  verdict.ENERGY_DRIFT_UNSTABLE, as in the stability matrix).
* Oracle: the largest fixed fraction F of the base step whose run is not `unstable` (stable or energy_gain,
  as verdict.judge says), found by verdict.measured_limit (bracket around F = 1, then bisection to
  ORACLE_REL_TOL): `fixed:F` of the base. Its lower end is the oracle; the upper end was found unstable.
* Accurate oracle: the largest fixed fraction of the base step whose run is not unstable AND whose outcome_err
  is no larger than the default's own (the default run once against the reference, default_err), found by the
  same bisection (accurate()): the same answer at the same accuracy. REFERENCE_FRACTION counts as accurate
  without a run (it is the reference), so the search ends there at the lowest. The oracle above may give another
  answer (an energy_gain run is not unstable); this one may not.
* Rounds: round r runs every policy of POLICIES once, in an order shuffled by random.Random(r); wall_s is the
  median over rounds of the run's wall time in its engines: the sum of every engine's execTime (wall-clock ns that
  YADE measures per engine with O.timingEnabled), i.e. the steps' time without the harness around them (the
  checks between chunks, and YADE's start of its run thread at each O.run: ~4 ms a call, which would weigh on the
  short runs). run_s in time_to_solution_runs.csv is the wall time around the O.run calls, that latency included.

Verdicts (verdict.judge): 'unstable' for a NaN, a body out of the scene's box, energy created beyond
verdict.ENERGY_RUNAWAY x the energy put in, kinetic energy KINETIC_GROWTH x the reference's largest, or an
energy gain with the step at the end above the exact limit of the reference's end state; 'energy_gain' for a drift above its allowance
otherwise; else 'stable'. A run that broke stops early: its wall time does not reach the duration. The gain of a
Hertz-Mindlin scene is not read from the balance: that law counts its dashpots' work at the previous half step's
rate and over-counts it at coarse steps (its pour's balance drifts +2 % at a fixed 0.2 T_R, +7 % at the default,
while its mechanical energy stays below the fine step's), so its gain is its mechanical energy (kinetic + elastic
+ gravitational potential at the bodies' positions, verdict.mechanical_energy) above the reference's at the same
simulated time by more than verdict.ENERGY_DRIFT_UNSTABLE of the energy put in (mech_excess()).

outcome_err: the largest difference from the reference of these dimensionless numbers: final kinetic energy
over the energy put in, final energy drift (Hertz-Mindlin: final change of the mechanical energy) (fractions of
the energy put in), for pours the fraction of spheres
below the reference's median height, for the impact the impactor's final vertical velocity over its initial
speed (its rebound).

stepper_share: the stepper engine's execTime over all engines' execTime (O.timingEnabled) of the run. The
ContactCollector callback runs inside InteractionLoop, whose execTime does not separate it (YADE times the
engine as a whole): it is NOT included, so the share is a lower bound of the stepper's whole cost
(scripts/measure/bench_stepper_overhead.py measures it against a dead stepper). 0 for fixed steps.

Per (scene, law, threads): wall_over_oracle = wall_s / the oracle's; wall_over_accurate_oracle = wall_s / the
accurate oracle's; wall_over_best_safe_peer = wall_s / the fastest of PEERS whose verdict is 'stable' (NaN if
none); wall_over_best_accurate_peer = the same over the peers that are 'stable' and whose outcome_err is no
larger than the default's row's. RESULT line (result_line): the maxima over the default's rows.
"""
import json
import math
import os
import random
import statistics
import sys
import time

from .. import policies, scenes, verdict
from . import report

COLUMNS = ("scene", "law", "threads", "policy", "verdict", "steps", "wall_s", "wall_over_oracle",
           "wall_over_best_safe_peer", "stepper_share", "outcome_err", "wall_over_accurate_oracle",
           "wall_over_best_accurate_peer")
RUN_COLUMNS = ("scene", "law", "threads", "round", "policy", "verdict", "steps", "sim_time", "wall_s", "run_s", "dt_mean", "dt_max",
               "dt_over_limit", "energy_drift", "kinetic_growth", "stepper_share", "outcome_err", "governing", "note")
DEFAULT = "depth"
PEERS = ("gsts:0.8@1", "gsts:0.8@100", "pwave:0.3", "rayleigh:0.2")
ORACLE = "oracle"
ACCURATE = "accurate_oracle"
POLICIES = (DEFAULT,) + PEERS + (ORACLE, ACCURATE)
REFERENCE_FRACTION = 0.1
ORACLE_REL_TOL = 0.03
CHECKS = 20            # energy / escape checks per run (at least)
EXACT_MAX_BODIES = 1500
R = 0.5e-3
EN = 0.5
POLL = 1e-3
MAX_STEP_FACTOR = 100  # a run stops after this many times the default's steps


def _O():
    from yade import O
    return O


def threads():
    """OpenMP threads of this process (YADE's -jN)."""
    import ctypes
    try:
        return int(ctypes.CDLL("libgomp.so.1").omp_get_max_threads())
    except OSError:
        return 1


# ---------------------------------------------------------------------------------------------------
# scenes

def _newton():
    return next(e for e in _O().engines if type(e).__name__ == "NewtonIntegrator")


def _spheres():
    from yade.wrapper import Sphere
    return [b.id for b in _O().bodies if b is not None and isinstance(b.shape, Sphere) and b.dynamic]


def _box_of(ids, margin):
    O = _O()
    lo = [min(O.bodies[i].state.pos[a] for i in ids) - margin for a in range(3)]
    hi = [max(O.bodies[i].state.pos[a] for i in ids) + margin for a in range(3)]
    return lo, hi


def build_column_1d(law, N):
    ids = scenes.column_1d(N, radius=R, en=EN, law=scenes.law_functors(law, EN))
    h = 2 * R * N
    return dict(ids=ids, bounds=((-1, -1, -R), (1, 1, 2 * h)), kind="rest")


def build_column_2d(law, layers, width):
    ids = scenes.column_2d(width, layers, radius=R, en=EN, law=scenes.law_functors(law, EN))
    w, h = 2 * R * width, 2 * R * layers
    return dict(ids=ids, bounds=((-R, -1, -R), (w + R, 1, 3 * h)), kind="rest")


def build_pour(law, n, layers):
    """scenes.bed_3d spread 1.2x (a pour onto the floor of a walled box), radii -30 %, friction angle 0.5 rad,
    no numerical damping (as benchmarks.SceneSpec's pour_3d)."""
    ids = scenes.bed_3d(n, layers, radius=R, material=scenes.Material(friction=0.5), en=EN, law=scenes.law_functors(law, EN),
                        polydispersity=0.3, spacing=1.2, wall_friction=0.5)
    lo, hi = _box_of(ids, 4 * R)
    return dict(ids=ids, bounds=(lo, [hi[0], hi[1], hi[2] + 10 * R]), kind="pour")


FACET_FRICTION = math.atan(0.4)  # friction coefficient 0.4


def build_facet_pour(law, n):
    """n spheres, radii R (1 +- 0.3) (SpherePack.makeCloud, solid fraction ~0.2), friction coefficient 0.4
    (angle atan 0.4) on spheres and facets, poured into an open-topped box of facets (geom.facetBox)."""
    from yade import geom, pack
    O = _O()
    O.reset()
    mat = O.materials.append(scenes.Material(friction=FACET_FRICTION).frictmat("particles"))
    side = R * (n * 4 / 3 * math.pi * 1.09 / (0.2 * 2.0)) ** (1 / 3)
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, side, 2.0 * side), rMean=R, rRelFuzz=0.3, num=n, seed=1)
    facets = geom.facetBox((side / 2, side / 2, side), (side / 2, side / 2, side), wallMask=31, material=mat)
    O.bodies.append(facets)
    sp.toSimulation(material=mat)
    ip2, law2 = scenes.law_functors(law, EN)
    O.engines = scenes.engines(ip2, law2, facets=True)
    O.dt = scenes.Material().default_dt(0.7 * R)
    ids = _spheres()
    return dict(ids=ids, bounds=((-side, -side, -side), (2 * side, 2 * side, 4 * side)), kind="pour")


def _settled_bed(n, layers, progress=None):
    """scenes.settled_compacted_bed without its stepper and NewtonIntegrator's damping, O.dt left at its last step."""
    from yade.wrapper import TimeStepper
    O = _O()
    ids = scenes.settled_compacted_bed(n, layers, progress=progress)
    dt = O.dt
    O.engines = [e for e in O.engines if not isinstance(e, TimeStepper)]
    O.dynDt = False
    O.dt = dt
    _newton().damping = 0.0
    O.resetTime()
    return ids


def build_bed(law, n, layers, progress=None):
    """The compacted bed settled (scenes.settled_compacted_bed; NSD, frictionless), its damping removed, each sphere
    given a random velocity of up to 1 mm/s a component (hard_cases.kick): a bed at rest, slightly perturbed so that
    the energy balance has something to be measured against."""
    from . import hard_cases
    if law != "nsd":
        raise ValueError("bed: the cached settled bed is NSD only, law must be 'nsd'")
    ids = _settled_bed(n, layers, progress)
    hard_cases.kick(1e-3)
    lo, hi = _box_of(ids, 4 * R)
    return dict(ids=ids, bounds=(lo, hi), kind="rest")


def build_impact(law, n, layers, progress=None, speed=10.0):
    """The settled bed (damping removed) hit at its top centre by a sphere of 4 R at `speed` m/s (as
    hard_cases' impact_10ms)."""
    from yade import utils
    if law != "nsd":
        raise ValueError("impact: the cached settled bed is NSD only, law must be 'nsd'")
    O = _O()
    ids = _settled_bed(n, layers, progress)
    lo, hi = _box_of(ids, 4 * R)
    top = max(O.bodies[i].state.pos[2] + O.bodies[i].shape.radius for i in ids)
    Ri = 4 * R
    b = utils.sphere(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, top + Ri * 1.001), Ri, material=O.materials[0])
    b.state.vel = (0, 0, -speed)
    imp = O.bodies.append(b)
    return dict(ids=ids + [imp], bounds=(lo, (hi[0], hi[1], 8.0)), kind="impact", impactor=imp, speed=speed)


BUILDERS = dict(column_1d=build_column_1d, column_2d=build_column_2d, pour=build_pour, facet_pour=build_facet_pour,
                bed=build_bed, impact=build_impact)


class Scene:
    """A scene of the benchmark: name (a BUILDERS key), law, builder arguments, and how long it runs: `steps`
    steps of the default policy (duration = the simulated time they reach) or `duration` seconds."""

    def __init__(self, name, law, steps=None, duration=None, **kw):
        if name not in BUILDERS:
            raise ValueError(f"scene must be one of {sorted(BUILDERS)}, got {name!r}")
        if law not in scenes.LAWS:
            raise ValueError(f"law must be one of {scenes.LAWS}, got {law!r}")
        if (steps is None) == (duration is None):
            raise ValueError(f"scene {name!r}: give steps or duration, not both or neither")
        self.name, self.law, self.steps, self.duration, self.kw = name, law, steps, duration, kw

    @property
    def label(self):
        return self.name + "".join(f"-{v}" for v in self.kw.values())

    def key(self):
        return f"{self.label}|{self.law}|{self.steps}|{self.duration}"

    def build(self, progress=None):
        kw = dict(self.kw)
        if self.name in ("bed", "impact"):
            kw["progress"] = progress
        self.info = BUILDERS[self.name](self.law, **kw)
        return self.info

    def __repr__(self):
        return f"Scene({self.label!r}, {self.law!r})"


# Durations in simulated seconds, so that a scene does not move with the default's steps (the full grid's columns
# and pours: the default's steps)
GRIDS = {
    "quick": [Scene("column_1d", "nsd", duration=0.03946, N=100), Scene("column_1d", "hm", duration=0.03819, N=100),
              Scene("column_2d", "nsd", duration=0.04736, layers=10, width=4),
              Scene("pour", "nsd", duration=0.02754, n=5, layers=4), Scene("pour", "hm", duration=0.02109, n=5, layers=4),
              Scene("bed", "nsd", duration=0.00194, n=10, layers=10), Scene("impact", "nsd", duration=1.5e-3, n=10, layers=10),
              Scene("facet_pour", "nsd", duration=0.02, n=300)],
    "full": [Scene("column_1d", "nsd", steps=20000, N=1000), Scene("column_1d", "hm", steps=20000, N=1000),
             Scene("column_2d", "nsd", steps=10000, layers=30, width=6),
             Scene("pour", "nsd", steps=10000, n=8, layers=8), Scene("pour", "hm", steps=10000, n=8, layers=8),
             Scene("bed", "nsd", duration=0.008134, n=22, layers=21), Scene("impact", "nsd", duration=3e-3, n=22, layers=21),
             Scene("facet_pour", "nsd", duration=0.06, n=3000)],
    # the test's: seconds
    "tiny": [Scene("column_1d", "nsd", steps=1500, N=10)],
}
ROUNDS = dict(quick=2, full=3, tiny=1)


def grid_scene(label, law="nsd", grid="quick"):
    """The scene of GRIDS[grid] with this label and law; ValueError naming the grid's labels if none."""
    if grid not in GRIDS:
        raise ValueError(f"grid must be one of {sorted(GRIDS)}, got {grid!r}")
    for s in GRIDS[grid]:
        if s.label == label and s.law == law:
            return s
    raise ValueError(f"no {grid} scene {label!r} with law {law!r}: " + ", ".join(sorted({s.label for s in GRIDS[grid]})))


# ---------------------------------------------------------------------------------------------------
# one run

def install(name, base_dt, oracle_fraction=None):
    """Install policy `name` (POLICIES, or any policies.parse name) on the loaded scene; 'depth' is
    DepthTimeStepper() as a user writes it, placed by scenes.add_stepper; 'oracle' and 'accurate_oracle' are
    fixed:oracle_fraction of the base step (the caller passes the one of each). Returns the stepper engine or None."""
    if name == DEFAULT:
        from yade.wrapper import DepthTimeStepper
        return scenes.add_stepper(DepthTimeStepper())
    if name in (ORACLE, ACCURATE):
        if oracle_fraction is None:
            raise ValueError("oracle_fraction is needed for the oracle policy")
        name = f"fixed:{oracle_fraction!r}"
    pol = policies.parse(name)
    pol.install(reference_dt=base_dt)
    return pol.stepper() if pol.is_stepper else None


def outcome(info, h_ref=None):
    """The dimensionless outcome numbers of the current state (module docstring); h_ref: the height of the
    pours' 'below' fraction (None: the median sphere height of this state, which is then also returned as 'h')."""
    O = _O()
    out = {}
    if info["kind"] == "pour":
        zs = sorted(O.bodies[i].state.pos[2] for i in info["ids"])
        h = zs[len(zs) // 2] if h_ref is None else h_ref
        out["below"] = sum(1 for z in zs if z < h) / len(zs)
        out["h"] = h
    if info["kind"] == "impact":
        out["rebound"] = O.bodies[info["impactor"]].state.vel[2] / info["speed"]
    return out


def outcome_err(a, b):
    """Largest difference of the outcome numbers common to a and b (the height 'h' excluded); inf if one is
    not finite."""
    keys = [k for k in a if k in b and k != "h"]
    d = [abs(a[k] - b[k]) for k in keys]
    return max(d) if all(math.isfinite(x) for x in d) else math.inf


def _run(n):
    """O.run(n) and wait, polling every POLL seconds (O.run(n, True) polls every 40 ms: 40 ms lost per call)."""
    O = _O()
    O.run(n)
    while O.running:
        time.sleep(POLL)


def chunk_steps(remaining, dt, chunk, adaptive):
    """Steps of a run's next chunk (at most `chunk`) with `remaining` simulated time left at the step dt: all the
    steps left at a fixed step; half of them where a stepper may change its step (adaptive), so that the run ends
    within one step of its duration unless the step more than doubles within a chunk."""
    left = int(math.ceil(remaining / dt - 1e-9))
    if adaptive:
        left = (left + 1) // 2
    return max(1, min(chunk, left))


def run(info, name, duration, base_dt, oracle_fraction=None, ref=None, max_steps=None, slot="tts.scene"):
    """One run of policy `name` from the saved state `slot` to `duration` of simulated time; a dict of
    RUN_COLUMNS' measured fields plus 'outcome', 'kmax', 'broke'. ref: the reference's dict (prepare) for the
    verdict and outcome_err (None: the reference run itself)."""
    O = _O()
    O.loadTmp(slot)
    stepper = install(name, base_dt, oracle_fraction)
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    watch = verdict.EnergyWatch()
    t_start, i_start = O.time, O.iter
    end = t_start + duration
    bounds = info["bounds"]
    out0 = verdict.count_escaped(bounds)
    # about CHECKS checks a run: chunks of that many steps of the base step (of this fixed step)
    step = O.dt if stepper is None else (base_dt or 0.0)
    chunk = max(10, int(math.ceil(duration / step / CHECKS))) if step > 0 else 50
    wall, kmax, dt_max, broke, note = 0.0, watch.kinetic(), 0.0, False, ""
    first = True
    # Hertz-Mindlin's own dissipation counters over-count at coarse steps: its energy is judged by the mechanical
    # energy against the reference's at the same times (mech), not by the balance
    balance = not any(True for _ in verdict._mindlin_laws())
    # the energy of the start: the first step's, from the saved state (timed as any step)
    before = verdict.motion()
    t0 = time.perf_counter()
    _run(1)
    wall += time.perf_counter() - t0
    mech0, mech = verdict.mechanical_energy(before), []
    while O.time < end * (1 - 1e-12):
        if max_steps and O.iter - i_start >= max_steps:
            note = f"capped at {max_steps} steps ({(O.time - t_start) / duration:.2f} of the time)"
            break
        n = chunk if first and stepper is not None else chunk_steps(end - O.time, O.dt, chunk, stepper is not None)
        first = False
        t0 = time.perf_counter()
        if n > 1:
            _run(n - 1)
        wall += time.perf_counter() - t0
        before, t_before = verdict.motion(), O.time - t_start  # (outside the timed part: the energy needs the step's velocities)
        t0 = time.perf_counter()
        _run(1)
        wall += time.perf_counter() - t0
        dt_max = max(dt_max, O.dt)
        drift = watch.check()
        k = watch.kinetic()
        kmax = max(kmax, k) if math.isfinite(k) else math.inf
        mech.append((t_before, verdict.mechanical_energy(before) - mech0))  # (the energy at that step's start)
        if not (math.isfinite(k) and math.isfinite(drift)):
            broke, note = True, "NaN"
            break
        esc = verdict.count_escaped(bounds) - out0
        if esc > 0:
            broke, note = True, f"{esc} bodies escaped"
            break
        if drift > verdict.ENERGY_RUNAWAY:
            broke, note = True, f"energy created {drift:.3g} x the energy put in"
            break
    total = sum(e.execTime for e in O.engines)
    share = stepper.execTime / total if stepper is not None and total > 0 else 0.0
    steps = O.iter - i_start
    row = dict(policy=name, steps=steps, sim_time=O.time - t_start, wall_s=total * 1e-9, run_s=wall,
               dt_mean=(O.time - t_start) / steps if steps else math.nan, dt_max=dt_max, energy_drift=watch.max_drift,
               stepper_share=share, governing=getattr(stepper, "governing", "") if stepper is not None else "", note=note,
               kmax=kmax, broke=broke, last_drift=watch.last_drift)
    k_end = watch.kinetic()
    oc = outcome(info, None if ref is None else ref["outcome"].get("h"))
    oc["ke"] = k_end / watch.energy_in if watch.energy_in > 0 else math.nan
    energy_in = watch.energy_in if watch.energy_in > 0 else math.nan
    if balance:
        oc["drift"] = watch.last_drift
    else:
        oc["mech"] = mech[-1][1] / energy_in if mech else math.nan
    if broke:
        oc = {k: math.inf for k in oc}
    row["outcome"] = oc
    row["mech"], row["energy_in"], row["balance"] = mech, energy_in, balance
    if ref is not None:
        row["mech_excess"] = mech_excess(mech, ref)
        limit = ref.get("limit", math.nan)
        row["dt_over_limit"] = O.dt / limit if limit > 0 else math.nan  # the end's step, the end's limit
        row["kinetic_growth"] = kmax / ref["kmax"] if ref["kmax"] > 0 else math.nan
        row["verdict"] = judge(row, ref)
        row["outcome_err"] = outcome_err(oc, ref["outcome"])
    return row


def mech_excess(mech, ref):
    """The largest excess of a run's mechanical energy (its (t, E - E0) list) over the reference's at the same
    simulated time (linear between the reference's checks, from E - E0 = 0 at its start), over the reference's
    energy put in; NaN without a reference history."""
    import numpy as np
    rm = ref.get("mech")
    if not rm or not mech or not ref.get("energy_in", 0) > 0:
        return math.nan
    ts = np.array([0.0] + [t for t, _ in rm])
    es = np.array([0.0] + [e for _, e in rm])
    t, e = np.array([t for t, _ in mech]), np.array([e for _, e in mech])
    inside = t <= ts[-1] * (1 + 1e-9)
    if not inside.any():
        return math.nan
    return float(np.max(e[inside] - np.interp(t[inside], ts, es)) / ref["energy_in"])


def judge(row, ref):
    """verdict.judge of a run against the reference (module docstring)."""
    runaway = row["broke"] or not row["kinetic_growth"] < verdict.KINETIC_GROWTH
    if row.get("balance", True):
        gain = row["energy_drift"] > verdict.ENERGY_DRIFT_UNSTABLE + max(0.0, ref["drift_floor"])
    elif runaway:
        gain = False  # (unstable whatever the energy says)
    else:
        if not math.isfinite(row["mech_excess"]):
            raise ValueError("a Hertz-Mindlin run is judged by its mechanical energy against the reference's: the reference has none")
        gain = row["mech_excess"] > verdict.ENERGY_DRIFT_UNSTABLE
    return verdict.judge(gain, row["dt_over_limit"], runaway)


def exact_limit(info):
    """stability.scene_critical_dt of the current state, NaN beyond EXACT_MAX_BODIES bodies or when not computable."""
    from .. import stability
    if len(info["ids"]) > EXACT_MAX_BODIES:
        return math.nan
    try:
        return float(stability.scene_critical_dt())
    except (ValueError, NotImplementedError, RuntimeError):
        return math.nan


# ---------------------------------------------------------------------------------------------------
# preparing a scene: duration, reference, oracle

def prepare(scene, cache=None, progress=None, slot="tts.scene"):
    """Build `scene`, save it in `slot`, and measure (or take from the dict `cache`, keyed by scene.key(); filled
    here) its duration, base step, reference and oracle fraction. Returns (info, prep) with prep a JSON-able dict:
    duration, base_dt, default_steps, ref (outcome, kmax, drift_floor, limit, steps), oracle_fraction,
    oracle_unstable (the smallest fraction found unstable), oracle_trials, and those of the accurate oracle
    (accurate()): default_err, accurate_fraction, accurate_unstable, accurate_trials. A cached entry without the
    accurate oracle gets it added (the rest kept)."""
    say = progress or (lambda s: None)
    info = scene.build(progress=lambda i: say(f"  settling the bed: {i} steps"))
    O = _O()
    O.saveTmp(slot)
    if cache is not None and scene.key() in cache:
        prep = cache[scene.key()]
        if "mech" not in prep["ref"]:  # a cache without the reference's mechanical energy: the reference again
            r = run(info, f"fixed:{REFERENCE_FRACTION!r}", prep["duration"], prep["base_dt"], slot=slot)
            prep["ref"].update(mech=r["mech"], energy_in=r["energy_in"], outcome=r["outcome"])
            prep.pop("accurate_fraction", None)  # its default_err was measured with the old outcome
        if "accurate_fraction" not in prep:
            prep.update(accurate(info, prep, say, slot))
        return info, prep
    t0 = time.time()
    # duration and base step: the default's run
    if scene.steps is not None:
        O.loadTmp(slot)
        install(DEFAULT, None)
        t_start = O.time
        O.run(scene.steps, True)
        duration = O.time - t_start
        default_steps = scene.steps
    else:
        duration = scene.duration
        d = run(info, DEFAULT, duration, None, slot=slot)
        default_steps = d["steps"]
    base = duration / default_steps
    say(f"  duration {duration:.4g} s, default's mean step {base:.4g} s ({default_steps} steps)")
    # the reference: a tenth of the base step
    r = run(info, f"fixed:{REFERENCE_FRACTION!r}", duration, base, slot=slot)
    if r["broke"]:
        raise RuntimeError(f"{scene}: the reference run at {REFERENCE_FRACTION} x the default's mean step broke ({r['note']})")
    ref = dict(outcome=r["outcome"], kmax=r["kmax"], drift_floor=r["energy_drift"], limit=exact_limit(info),
               steps=r["steps"], mech=r["mech"], energy_in=r["energy_in"])
    say(f"  reference: {r['steps']} steps, drift {r['energy_drift']:+.4f}, exact limit at its end {ref['limit']:.4g} s"
        f" ({ref['limit'] / base:.3f} x the base)")
    # the oracle: bisection over fixed fractions of the base step
    max_steps = MAX_STEP_FACTOR * default_steps

    def stable(f):
        row = run(info, "fixed:1", duration, f * base, ref=ref, max_steps=max_steps, slot=slot)
        say(f"    oracle trial {f:.4f} x base: {row['verdict']} ({row['note'] or 'ran to the end'}, drift {row['energy_drift']:+.3f})")
        return row["verdict"] != verdict.UNSTABLE

    lo, hi, trials = verdict.measured_limit(stable, 1.0, rel_tol=ORACLE_REL_TOL)
    prep = dict(duration=duration, base_dt=base, default_steps=default_steps, ref=ref, oracle_fraction=lo,
                oracle_unstable=hi, oracle_trials=trials, prepare_s=time.time() - t0)
    say(f"  oracle: {lo:.4f} x the base stable, {hi:.4f} unstable ({trials} trials, {time.time() - t0:.0f} s)")
    prep.update(accurate(info, prep, say, slot))
    if cache is not None:
        cache[scene.key()] = prep
    return info, prep


def accurate_enough(row, default_err):
    """Whether a fixed-step run counts for the accurate oracle: not unstable, and its outcome_err no larger than the
    default's."""
    return row["verdict"] != verdict.UNSTABLE and row["outcome_err"] <= default_err


def accurate(info, prep, progress=None, slot="tts.scene"):
    """The accurate oracle of a prepared scene (module docstring): the default run once against the reference for
    its outcome_err, then verdict.measured_limit over fixed fractions with accurate_enough (at or below
    REFERENCE_FRACTION: accurate without a run). Returns dict(default_err, accurate_fraction, accurate_unstable,
    accurate_trials)."""
    say = progress or (lambda s: None)
    ref, base, duration = prep["ref"], prep["base_dt"], prep["duration"]
    max_steps = MAX_STEP_FACTOR * prep["default_steps"]
    d = run(info, DEFAULT, duration, base, ref=ref, max_steps=max_steps, slot=slot)
    err = d["outcome_err"]
    say(f"  the default's outcome_err {err:.3g} ({d['verdict']})")

    def ok(f):
        if f <= REFERENCE_FRACTION * (1 + 1e-12):
            return True
        row = run(info, "fixed:1", duration, f * base, ref=ref, max_steps=max_steps, slot=slot)
        say(f"    accurate-oracle trial {f:.4f} x base: {row['verdict']}, outcome_err {row['outcome_err']:.3g}")
        return accurate_enough(row, err)

    lo, hi, trials = verdict.measured_limit(ok, 1.0, rel_tol=ORACLE_REL_TOL)
    lo = max(lo, REFERENCE_FRACTION)  # (found below it: the reference is the largest known)
    say(f"  accurate oracle: {lo:.4f} x the base, {hi:.4f} not ({trials} trials)")
    return dict(default_err=err, accurate_fraction=lo, accurate_unstable=hi, accurate_trials=trials)


# ---------------------------------------------------------------------------------------------------
# rounds and the table

def measure_scene(scene, rounds, names=POLICIES, cache=None, progress=None, runs_out=None):
    """prepare(scene), then `rounds` interleaved rounds of every policy in `names`; returns the rows of the CSV
    (COLUMNS, ratios filled by ratios()) and appends every run's row (RUN_COLUMNS) to the list runs_out."""
    say = progress or (lambda s: None)
    info, prep = prepare(scene, cache, say)
    nth = threads()
    per = {n: [] for n in names}
    for r in range(rounds):
        order = list(names)
        random.Random(r).shuffle(order)
        for name in order:
            row = run(info, name, prep["duration"], prep["base_dt"],
                      prep["accurate_fraction"] if name == ACCURATE else prep["oracle_fraction"], prep["ref"],
                      max_steps=MAX_STEP_FACTOR * prep["default_steps"])
            per[name].append(row)
            say(f"  round {r + 1}/{rounds} {name:13s} {row['verdict']:11s} {row['steps']:7d} steps {row['wall_s']:7.3f} s"
                f"  dt_mean/base {row['dt_mean'] / prep['base_dt']:.3f}  share {row['stepper_share']:.3f}"
                f"  err {row['outcome_err']:.3g}" + (f"  governing {row['governing']}" if row["governing"] else "")
                + (f"  ({row['note']})" if row["note"] else ""))
            if runs_out is not None:
                runs_out.append({c: row.get(c, "") for c in RUN_COLUMNS} | dict(scene=scene.label, law=scene.law, threads=nth,
                                                                                   round=r))
    rows = []
    rank = {v: i for i, v in enumerate(verdict.VERDICTS)}
    for name in names:
        rs = per[name]
        worst = max((x["verdict"] for x in rs), key=lambda v: rank.get(v, len(rank)))
        label = (f"oracle:{prep['oracle_fraction']:.3f}" if name == ORACLE
                 else f"{ACCURATE}:{prep['accurate_fraction']:.3f}" if name == ACCURATE else name)
        rows.append(dict(scene=scene.label, law=scene.law, threads=nth, policy=label, verdict=worst,
                         steps=int(statistics.median(x["steps"] for x in rs)),
                         wall_s=statistics.median(x["wall_s"] for x in rs), wall_over_oracle=math.nan,
                         wall_over_best_safe_peer=math.nan, wall_over_accurate_oracle=math.nan,
                         wall_over_best_accurate_peer=math.nan,
                         stepper_share=statistics.median(x["stepper_share"] for x in rs),
                         outcome_err=max(x["outcome_err"] for x in rs)))
    return ratios(rows), prep


def is_oracle(policy):
    return str(policy).startswith(ORACLE + ":") or str(policy) == ORACLE


def is_accurate_oracle(policy):
    return str(policy).startswith(ACCURATE)


def ratios(rows):
    """Fill wall_over_oracle, wall_over_accurate_oracle, wall_over_best_safe_peer and wall_over_best_accurate_peer
    per (scene, law, threads) (module docstring)."""
    groups = {}
    for r in rows:
        groups.setdefault((r["scene"], r["law"], r["threads"]), []).append(r)

    def wall_of(rs):
        return min(r["wall_s"] for r in rs) if rs else math.nan

    for sub in groups.values():
        o = wall_of([r for r in sub if is_oracle(r["policy"])])
        a = wall_of([r for r in sub if is_accurate_oracle(r["policy"])])
        peers = [r for r in sub if r["policy"] != DEFAULT and not is_oracle(r["policy"]) and not is_accurate_oracle(r["policy"])
                 and r["verdict"] == verdict.STABLE]
        d = [r.get("outcome_err", math.nan) for r in sub if r["policy"] == DEFAULT]
        err = d[0] if d else math.nan
        best = wall_of(peers)
        best_acc = wall_of([r for r in peers if r.get("outcome_err", math.inf) <= err])
        for r in sub:
            r["wall_over_oracle"] = r["wall_s"] / o if o > 0 else math.nan
            r["wall_over_accurate_oracle"] = r["wall_s"] / a if a > 0 else math.nan
            r["wall_over_best_safe_peer"] = r["wall_s"] / best if best > 0 else math.nan
            r["wall_over_best_accurate_peer"] = r["wall_s"] / best_acc if best_acc > 0 else math.nan
    return rows


def _nanmax(vals):
    vals = [v for v in vals if isinstance(v, (int, float)) and math.isfinite(v)]
    return max(vals) if vals else math.nan


RESULT_FIELDS = ("wall_over_oracle", "wall_over_best_safe_peer", "stepper_share", "wall_over_accurate_oracle",
                 "wall_over_best_accurate_peer")


def _result_name(field):
    return "stepper_share_default_max" if field == "stepper_share" else field + "_max"


def result_line(rows):
    """'RESULT wall_over_oracle_max=<x> wall_over_best_safe_peer_max=<x> stepper_share_default_max=<x>
    wall_over_accurate_oracle_max=<x> wall_over_best_accurate_peer_max=<x>' over the default's rows (a field a row
    lacks, as in a CSV written before it existed: nan)."""
    d = [r for r in rows if r["policy"] == DEFAULT]
    return "RESULT " + " ".join(f"{_result_name(f)}={_nanmax(r.get(f, math.nan) for r in d):.4f}" for f in RESULT_FIELDS)


def parse_result(line):
    """The numbers of a RESULT line as a dict (ValueError if it is not one)."""
    import re
    if not line.startswith("RESULT "):
        raise ValueError(f"not a RESULT line: {line!r}")
    return {k: float(v) for k, v in re.findall(r"(\w+)=(\S+)", line)}


def plot(rows, path):
    """Bars of wall_over_oracle per (scene, law, threads) group and policy; unstable bars hatched, energy_gain
    dotted; the oracle's line at 1."""
    from .plots import DPI, _plt
    plt = _plt()
    groups = list(dict.fromkeys((r["scene"], r["law"], r["threads"]) for r in rows))
    pols = [DEFAULT] + list(PEERS) + [ORACLE, ACCURATE]
    kind = lambda p: ORACLE if is_oracle(p) else ACCURATE if is_accurate_oracle(p) else p
    cell = {(r["scene"], r["law"], r["threads"], kind(r["policy"])): r for r in rows}
    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(groups) + 2), 4.2))
    w = 0.8 / len(pols)
    for j, p in enumerate(pols):
        xs, ys, hs = [], [], []
        for i, g in enumerate(groups):
            r = cell.get(g + (p,))
            if r is None or not (isinstance(r["wall_over_oracle"], float) and math.isfinite(r["wall_over_oracle"])):
                continue
            xs.append(i - 0.4 + (j + 0.5) * w)
            ys.append(r["wall_over_oracle"])
            hs.append(r["verdict"])
        bars = ax.bar(xs, ys, w, label=p, color=f"C{j}")
        for b, v in zip(bars, hs):
            if v == verdict.UNSTABLE:
                b.set_hatch("xx")
                b.set_edgecolor("k")
            elif v == verdict.ENERGY_GAIN:
                b.set_hatch("..")
                b.set_edgecolor("k")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([f"{s}\n{l} j{t}" for s, l, t in groups], fontsize=7)
    ax.set_ylabel("wall time / oracle's")
    ax.set_title("time to solution (hatched: unstable, dotted: energy_gain; the oracle = 1)", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def write(out, rows, runs=None):
    """DIR/time_to_solution.csv (COLUMNS), DIR/time_to_solution_runs.csv (every run) and the PNG."""
    report.write_csv(os.path.join(out, "time_to_solution.csv"), COLUMNS, rows)
    if runs is not None:
        report.write_csv(os.path.join(out, "time_to_solution_runs.csv"), RUN_COLUMNS, runs)
    plot(rows, os.path.join(out, "time_to_solution.png"))


def load_cache(path):
    if path and os.path.isfile(path):
        with open(path) as f:
            return json.load(f)
    return {}


def save_cache(path, cache):
    if path:
        tmp = path + f".{os.getpid()}.tmp"
        with open(tmp, "w") as f:
            json.dump(cache, f, indent=1, default=float)
        os.replace(tmp, path)


def run_grid(grid, out, scene_filter=None, cache_path=None, progress=None):
    """Every scene of GRIDS[grid] (those whose label or name contains one of scene_filter), ROUNDS[grid] rounds, at
    this process's thread count; writes part files into out (time_to_solution.j<threads>.csv and the runs') and
    returns the rows."""
    say = progress or (lambda s: print(s, file=sys.stderr, flush=True))
    todo = [s for s in GRIDS[grid] if not scene_filter or any(f in s.label for f in scene_filter)]
    nth = threads()
    rows, runs = [], []
    cache = load_cache(cache_path)
    t0 = time.time()
    for i, s in enumerate(todo):
        say(f"[time_to_solution j{nth}] scene {i + 1}/{len(todo)}: {s.label} {s.law} (elapsed {report.fmt_seconds(time.time() - t0)})")
        sub, _ = measure_scene(s, ROUNDS[grid], cache=cache, progress=say, runs_out=runs)
        rows += sub
        save_cache(cache_path, cache)
        report.write_csv(os.path.join(out, f"time_to_solution.j{nth}.csv"), COLUMNS, rows)
        report.write_csv(os.path.join(out, f"time_to_solution_runs.j{nth}.csv"), RUN_COLUMNS, runs)
    return rows


def prep_note(cache):
    """Lines (markdown) with each prepared scene's duration, base step, oracle bracket and reference."""
    out = ["| scene (key) | duration [s] | base step [s] | default steps | oracle fraction (stable / unstable) | trials |"
           " exact limit at the reference's end / base | reference drift | default's outcome_err |"
           " accurate oracle fraction (accurate / not) | trials |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for k, p in cache.items():
        acc = (f"{p['default_err']:.3g} | {p['accurate_fraction']:.4f} / {p['accurate_unstable']:.4f} | {p['accurate_trials']}"
               if "accurate_fraction" in p else "- | - | -")
        out.append(f"| {k} | {p['duration']:.4g} | {p['base_dt']:.4g} | {p['default_steps']} | {p['oracle_fraction']:.4f} / "
                   f"{p['oracle_unstable']:.4f} | {p['oracle_trials']} | {p['ref']['limit'] / p['base_dt']:.3f} | "
                   f"{p['ref']['drift_floor']:+.4f} | {acc} |")
    return "\n".join(out) + "\n"
