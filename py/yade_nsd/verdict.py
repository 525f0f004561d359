# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Stability verdicts by growth, and the measured stability limit (bisection on a fixed step).

Two ways to judge a run, both by growth, never by a NaN/explosion threshold alone (a clipped Hertz
column above its limit often does not explode: it 'boils', its top spheres bouncing at thousands of
times the perturbation's speed, which is unstable too):

* perturbation growth (Perturbation, growth, measured_limit): a scene at rest gets a tiny velocity
  kick along the mode that goes unstable first (stability.critical_mode), then runs at a fixed step;
  the run is unstable when the kinetic energy exceeds GROWTH_UNSTABLE x the kick's. Why 1e4: a stable
  leapfrog mode at h omega = 2(1 - eps) started at x = 0 shows half-step velocities up to
  1/cos(theta/2) times the kick's (cos theta = 1 - h^2 omega^2 / 2), i.e. a kinetic energy amplified by
  1/(1 - h^2 omega^2/4) ~ 1/(2 eps): 1e4 is reached only within 5e-5 of the limit, far inside the 1 %
  of the bisection, while an unstable mode grows without bound (by |lambda|^n, e.g. 1.2 per step at
  1 % above an undamped limit) until the contacts clip.
* energy balance (EnergyWatch, settle): YADE's energy tracker's total (kinetic + elastic + work of
  gravity + dissipated) of a stable run grows by at most ENERGY_DRIFT_UNSTABLE of the energy put in (here
  the work of gravity, the potential energy released): an unstable step creates energy, and so does a step
  below the limit that takes the start or end of a collision in too few steps (an accuracy effect).

Verdicts of a run that settles or runs for a fixed time (judge; describe gives the sentence):

* 'unstable' (UNSTABLE): something grew without bound or the run broke: a NaN, a body out of the box,
  energy created beyond ENERGY_RUNAWAY x the energy put in, kinetic energy grown by KINETIC_GROWTH x
  (an order of magnitude) over a reference, or the balance drifting above its allowance with the step
  above the (measured or exact) stability limit.
* 'energy_gain' (ENERGY_GAIN): the balance drifted above its allowance (ENERGY_DRIFT_UNSTABLE, plus the
  model's own drift where a reference run gives one) while the step stayed at or below the limit, or
  the limit is not known, and nothing grew without bound: an accuracy effect, not an instability.
* 'stable' (STABLE): neither.
"""
import math
import time

import numpy as np

GROWTH_UNSTABLE = 1e4
ENERGY_DRIFT_UNSTABLE = 0.05   # the balance's allowance: energy created, as a fraction of the energy put in
ENERGY_RUNAWAY = 1.0           # energy created beyond the energy put in: grown without bound, whatever the step
KINETIC_GROWTH = 10.0          # kinetic energy over a reference run's (an order of magnitude): grown without bound
STABLE, ENERGY_GAIN, UNSTABLE = "stable", "energy_gain", "unstable"
VERDICTS = (STABLE, ENERGY_GAIN, UNSTABLE)


def _O():
    from yade import O
    return O


def kinetic_energy():
    """Kinetic energy of the scene, translational and rotational (measure.kinetic_energy) [J]."""
    from .measure import kinetic_energy as ke
    return ke(rotational=True)


# ---------------------------------------------------------------------------------------------------
# perturbation growth

class Perturbation:
    """A scene at rest, kicked along its critical mode, saved so that trials at several steps start from
    the same state (O.saveTmp/O.loadTmp under `slot`).

    rel: the kick's displacement amplitude (speed / omega of the mode) as a fraction of the smallest
    contact overlap: 1e-3 (the default) keeps the contacts in their linear regime.
    A scene settled numerically is not exactly in equilibrium: its residual motion (the kinetic energy
    after `probe` steps at half the exact limit without a kick, k_residual) must stay far below the
    kick's, so the kick is enlarged, if needed, to k0 >= 100 k_residual (an analytic static column needs
    no enlargement). Attributes after construction: dt_exact (stability.scene_critical_dt of the state, the
    mode's limit), omega (of the mode), speed (largest velocity component of the kick), k0 (kinetic energy
    put in), k_residual."""

    def __init__(self, rel=1e-3, slot="verdict.kick", probe=200):
        from . import stability
        O = _O()
        self.slot = slot
        sm = stability.scene_matrices(O)
        if sm.K.shape[0] == 0:
            raise ValueError("the scene has no contacts: nothing to perturb")
        self.dt_exact, x = stability.critical_mode(sm.M, sm.K, sm.C)
        self.omega = math.sqrt(float(x @ (sm.K @ x)) / float(x @ (sm.M @ x)))
        x = x / np.abs(x).max()
        overlaps = [I.geom.penetrationDepth for I in O.interactions if I.isReal]
        overlaps = [d for d in overlaps if math.isfinite(d) and d > 0]
        if not overlaps:
            raise ValueError("no contact with a finite overlap (a scene just loaded by O.load/O.loadTmp has NaN "
                             "overlaps until a step has run)")
        delta = min(overlaps)
        self.speed = validate_rel(rel) * delta * self.omega
        O.saveTmp(slot + ".unkicked")
        dt0 = O.dt
        O.dt = 0.5 * self.dt_exact
        O.run(probe, True)
        self.k_residual = kinetic_energy()
        O.loadTmp(slot + ".unkicked")
        O.dt = dt0
        k_kick = 0.5 * float(x @ (sm.M @ x)) * self.speed ** 2
        if k_kick < 100 * self.k_residual:
            self.speed *= math.sqrt(100 * self.k_residual / k_kick)
        k_before = kinetic_energy()
        comps = ("x", "y", "z", "rx", "ry", "rz")
        for (body, comp), a in zip(sm.dofs, x):
            st = O.bodies[body].state
            k = comps.index(comp)
            if k < 3:
                v = st.vel
                v[k] += self.speed * a
                st.vel = v
            else:
                w = st.angVel
                w[k - 3] += self.speed * a
                st.angVel = w
        self.k0 = kinetic_energy() - k_before
        if not self.k0 > 0:
            raise RuntimeError("the kick put no kinetic energy in")
        O.saveTmp(self.slot)

    def growth(self, dt, steps=2000, chunk=20, stop=GROWTH_UNSTABLE):
        """Run from the kicked state at the fixed step dt; return max kinetic energy / k0 (inf on NaN).
        Stops early once the ratio exceeds `stop`."""
        O = _O()
        O.loadTmp(self.slot)
        O.dynDt = False
        O.dt = dt
        worst = 0.0
        for _ in range(max(1, int(math.ceil(steps / chunk)))):
            O.run(chunk, True)
            k = kinetic_energy()
            if not math.isfinite(k):
                return math.inf
            worst = max(worst, k / self.k0)
            if worst > stop:
                break
        return worst

    def is_stable(self, dt, steps=2000):
        """Stable at dt: the kick's energy does not grow beyond GROWTH_UNSTABLE x."""
        return self.growth(dt, steps) <= GROWTH_UNSTABLE


def validate_rel(rel):
    from . import validate
    return validate.in_range("rel", rel, 0.0, 1.0)


def measured_limit(is_stable, guess, rel_tol=0.01, bracket=(0.93, 1.04), expand=1.25, max_trials=40):
    """Bisection for the largest stable fixed step: is_stable(dt) -> bool (a run at dt), guess: where to
    look. The bracket [guess*bracket[0], guess*bracket[1]] (asymmetric, so that no trial falls on the guess
    itself) is verified by runs (widened by `expand` until its lower end is stable and its upper end
    unstable), then halved geometrically until hi/lo <= 1 + rel_tol.
    Returns (lo, hi, trials): lo the largest step found stable, hi the smallest found unstable."""
    from . import validate
    validate.positive("guess", guess)
    validate.in_range("rel_tol", rel_tol, 0.0, 1.0)
    trials = 0
    lo, hi = guess * bracket[0], guess * bracket[1]
    while True:
        trials += 1
        if is_stable(lo):
            break
        hi, lo = lo, lo / expand
        if trials > max_trials:
            raise RuntimeError("no stable step found")
    while True:
        trials += 1
        if trials > max_trials:
            raise RuntimeError("no unstable step found")
        if not is_stable(hi):
            break
        lo, hi = hi, hi * expand
    while hi / lo > 1 + rel_tol:
        mid = math.sqrt(lo * hi)
        trials += 1
        if is_stable(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi, trials


# ---------------------------------------------------------------------------------------------------
# energy balance and rest

def _laws(name):
    """The Law2 functors of class `name` in the engines' law dispatchers."""
    O = _O()
    for e in O.engines:
        for f in getattr(getattr(e, "lawDispatcher", None), "functors", []):
            if type(f).__name__ == name:
                yield f


def _mindlin_laws():
    return _laws("Law2_ScGeom_MindlinPhys_Mindlin")


def _mindlin_energy_laws(purpose):
    """The Hertz-Mindlin laws, each with calcEnergy on (its energies exist only then): ValueError naming it otherwise."""
    for law in _mindlin_laws():
        if not law.calcEnergy:
            raise ValueError(f"Law2_ScGeom_MindlinPhys_Mindlin.calcEnergy must be True for {purpose}")
        yield law


def energy_total():
    """YADE's energy tracker's total, plus the terms YADE's Hertz-Mindlin law keeps to itself: that law
    puts neither its elastic energy nor its dissipation into O.energy (with calcEnergy=True it keeps shear
    energy and dissipations in its own accumulators, and computes the normal elastic energy on demand), so
    without them the total of a Hertz-Mindlin scene is kinetic + gravity work alone, which is not conserved.
    A Hertz-Mindlin law without calcEnergy cannot be balanced: ValueError naming the attribute."""
    O = _O()
    total = float(O.energy.total())
    for law in _mindlin_energy_laws("an energy balance"):
        total += (law.normElastEnergy() + float(law.shearEnergy) + float(law.frictionDissipation)
                  + float(law.normDampDissip) + float(law.shearDampDissip))
    return total


def motion():
    """The dynamic bodies' positions, velocities and angular velocities now: {id: (pos, vel, angVel)}, for
    mechanical_energy one step later."""
    from yade.minieigenHP import Vector3  # (copies: a State's vectors are views that the next step overwrites)
    O = _O()
    return {b.id: (Vector3(b.state.pos), Vector3(b.state.vel), Vector3(b.state.angVel)) for b in O.bodies
            if b is not None and b.dynamic and not b.isClumpMember}


def mechanical_energy(before):
    """The leapfrog's mechanical energy at the last step's start [J], from the current state: kinetic
    1/2 m v(-).v(+) of the velocities before that step (`before`, motion() taken one step earlier) and after
    it, the laws' elastic energies of the contacts that step read (NSD's elastPotential; Hertz-Mindlin's
    normElastEnergy() and shearEnergy) and the gravitational potential -m g.x at the positions that step started
    from. At a fixed step it is conserved exactly by a free flight and by a linear spring (the half-step kinetic
    energy and the tracker's gravWork, m g.v(-) dt, each drift by 1/2 m g^2 dt^2 a step); energy created shows as a
    rise of it, whatever a law's dissipation counters say. Inside a Hertz contact it reads low by a few per cent of
    the collision's kinetic energy at 7 steps per contact (0.3 % at 30): a comparison at one instant can hide a gain
    of that size. Bodies not in `before` (new ones) are not counted. Gravity: NewtonIntegrator's and GravityEngines'.
    An NSD law's elastic energy needs O.trackEnergy: ValueError naming it otherwise."""
    O = _O()
    g = None
    for eng in O.engines:
        if type(eng).__name__ in ("NewtonIntegrator", "GravityEngine") and not getattr(eng, "dead", False):
            g = eng.gravity if g is None else g + eng.gravity
    if not O.trackEnergy and any(True for _ in _laws("Law2_ScGeom_NSDPhys_NSD")):
        raise ValueError("O.trackEnergy must be True for the NSD law's elastic energy (elastPotential)")
    e = 0.0
    for b in O.bodies:
        if b is None or not b.dynamic or b.isClumpMember or b.id not in before:
            continue
        s = b.state
        x0, v0, w0 = before[b.id]
        e += 0.5 * s.mass * s.vel.dot(v0)
        w, w_ = s.ori.conjugate() * s.angVel, s.ori.conjugate() * w0
        e += 0.5 * (s.inertia[0] * w[0] * w_[0] + s.inertia[1] * w[1] * w_[1] + s.inertia[2] * w[2] * w_[2])
        if g is not None:
            e -= s.mass * g.dot(x0)
    try:
        e += float(O.energy["elastPotential"])
    except (KeyError, IndexError):
        pass
    for law in _mindlin_energy_laws("its elastic energy"):
        e += law.normElastEnergy() + float(law.shearEnergy)
    return e


class EnergyWatch:
    """Energy balance of a run with YADE's energy tracker (turned on here, O.energy cleared).

    YADE's Hertz-Mindlin law (Law2_ScGeom_MindlinPhys_Mindlin) does not report to the tracker: with its
    calcEnergy on (scenes.hertz_mindlin_functors) its own terms are added to the total (energy_total), normElastEnergy()
    + shearEnergy + normDampDissip + shearDampDissip + frictionDissipation (their sum with the tracker's
    total is conserved to 1e-3 of the energies in an undamped column; without them the total would miss
    the elastic energy and never grow).
    energy_in: the largest work of gravity seen so far (the potential energy released) plus the initial
    kinetic energy; drift: (total - total at start) / energy_in; max_drift: its largest value over the
    checks taken once energy_in is established (>= 1e-3 of its final value is not known in advance, so
    checks start when energy_in exceeds the initial kinetic energy or any gravity work at all)."""

    def __init__(self):
        O = _O()
        O.trackEnergy = True
        O.energy.clear()
        self.k_start = kinetic_energy()
        self.total0 = None
        self.energy_in = self.k_start
        self.max_drift = 0.0
        self.last_drift = 0.0

    def kinetic(self):
        O = _O()
        try:
            return float(O.energy["kinetic"])
        except (KeyError, IndexError):
            return kinetic_energy()

    def check(self):
        """Update and return the current drift."""
        O = _O()
        total = energy_total()
        if self.total0 is None:  # the tracker's first step: the energies at the start
            self.total0 = total
        try:
            work = abs(float(O.energy["gravWork"]))
        except (KeyError, IndexError):
            work = 0.0
        self.energy_in = max(self.energy_in, work + self.k_start)
        if not math.isfinite(total):
            self.last_drift = math.inf
        elif self.energy_in > 0:
            self.last_drift = (total - self.total0) / self.energy_in
        self.max_drift = max(self.max_drift, self.last_drift)
        return self.last_drift


class SettleResult:
    """Outcome of settle(): verdict, steps_to_rest (NaN if not at rest within the budget, or unstable),
    wall_s to rest, sim_time to rest, dt at the end, max_drift of the energy balance, energy_in, steps run,
    escaped bodies."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return "SettleResult(" + ", ".join(f"{k}={v!r}" for k, v in self.__dict__.items()) + ")"


def settle(rest_fraction=1e-3, max_steps=10**6, chunk=100, min_hold=0.0, hold_factor=0.5, max_wall=math.inf,
           bounds=None, sustained=3, dt_limit=None):
    """Run the current scene from its initial state until it is at rest, or the budget is spent, judging
    stability by the energy balance (judge).

    Rest: kinetic energy below rest_fraction x the energy put in (EnergyWatch.energy_in), at every check
    (each `chunk` steps) over a hold of max(min_hold, hold_factor x the time to rest) of simulated time,
    so that the turning points of a slow oscillation are not taken for rest. steps_to_rest counts the
    steps up to the start of the hold. Gain: the energy balance drifts up by more than
    ENERGY_DRIFT_UNSTABLE of the energy put in at `sustained` consecutive checks or at the end (energy
    created stays in the total, while the half-step kinetic energy's error of a stable run passes); the
    run goes on, to rest or to the end of the budget, to see whether it stays bounded. Unstable: a NaN, a
    body outside `bounds` ((lo, hi) corners) or energy created beyond ENERGY_RUNAWAY x the energy put in
    (these stop the run), or a gain with the step at the end above dt_limit (the stability limit of the
    settled scene, which a loose scene's step may exceed on the way; None: not known, a bounded gain is
    then energy_gain).
    max_wall: seconds of wall time at most (the run stops unrested). Returns a SettleResult."""
    O = _O()
    watch = EnergyWatch()
    t_wall0 = time.time()
    start_iter, start_time = O.iter, O.time
    rest_iter = rest_time = rest_wall = None
    runaway, gain, escaped, over = False, False, 0, 0
    while O.iter - start_iter < max_steps:
        O.run(chunk, True)
        drift = watch.check()
        k = watch.kinetic()
        over = over + 1 if drift > ENERGY_DRIFT_UNSTABLE else 0
        gain = gain or over >= sustained
        if not math.isfinite(k) or not math.isfinite(drift) or drift > ENERGY_RUNAWAY:
            runaway = True
            break
        if bounds is not None:
            escaped = count_escaped(bounds)
            if escaped:
                runaway = True
                break
        at_rest = k < rest_fraction * watch.energy_in and watch.energy_in > watch.k_start
        if not at_rest:
            rest_iter = None
        elif rest_iter is None:
            rest_iter, rest_time, rest_wall = O.iter, O.time, time.time() - t_wall0
        elif O.time - rest_time >= max(min_hold, hold_factor * (rest_time - start_time)):
            break
        if time.time() - t_wall0 > max_wall:
            break
    gain = gain or over > 0  # drifting up at the end
    verdict = judge(gain, O.dt / dt_limit if dt_limit is not None else math.nan, runaway)
    rested = verdict != UNSTABLE and rest_iter is not None and \
        O.time - rest_time >= max(min_hold, hold_factor * (rest_time - start_time))
    return SettleResult(verdict=verdict, steps_to_rest=(rest_iter - start_iter) if rested else math.nan,
                        wall_s=rest_wall if rested else math.nan, sim_time=(rest_time - start_time) if rested else math.nan,
                        dt=O.dt, max_drift=watch.max_drift, energy_in=watch.energy_in, steps=O.iter - start_iter,
                        escaped=escaped, wall_total=time.time() - t_wall0)


# ---------------------------------------------------------------------------------------------------
# verdicts

def judge(gain, dt_over_limit=math.nan, runaway=False):
    """The verdict of a run from what it showed (module docstring).

    gain: the energy balance drifted above its allowance; dt_over_limit: the step over the stability limit
    (NaN: not known); runaway: something grew without bound or the run broke (a NaN, a body out of the
    box, energy created beyond ENERGY_RUNAWAY x the energy put in, kinetic energy beyond KINETIC_GROWTH x
    a reference's). Returns UNSTABLE, ENERGY_GAIN or STABLE."""
    if runaway:
        return UNSTABLE
    if gain:
        return UNSTABLE if dt_over_limit > 1.0 else ENERGY_GAIN
    return STABLE


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _drift(d):
    if not _finite(d):
        return "a NaN in the energy balance"
    if abs(d) >= ENERGY_RUNAWAY:
        return f"energy created {d:.3g} x the energy put in"
    return f"{100 * d:+.1f} % drift"


def _at(r):
    """' at 0.26 of the limit', ' at 1.30 x the limit' or ', limit not known' (to follow a drift)."""
    if not _finite(r):
        return ", limit not known"
    return f" at {r:.2f} of the limit" if r <= 1.0 else f" at {r:.2f} x the limit"


def describe(verdict, energy_drift, dt_over_limit, kinetic_growth=math.nan, escaped=None, note="", floor=0.0):
    """The verdict as a phrase with the numbers that gave it, e.g. 'energy_gain (+5.5 % drift at 0.26 of the
    limit; not an instability)'. energy_drift: the balance's largest drift (fraction of the energy put
    in; inf after a NaN); dt_over_limit (NaN: not known); kinetic_growth over a reference run (NaN: none);
    escaped: bodies out of the box (None: not recorded); note: the run's note (a 'NaN' in it is named);
    floor: the model's own drift added to the allowance."""
    over_floor = f" over a floor of {100 * floor:+.1f} %" if _finite(floor) and floor > 0 else ""
    if verdict == STABLE:
        return f"stable ({_at(dt_over_limit).lstrip(', ')})"
    if verdict == ENERGY_GAIN:
        tail = "; not an instability" if _finite(dt_over_limit) else "; nothing grew without bound"
        return f"energy_gain ({_drift(energy_drift)}{over_floor}{_at(dt_over_limit)}{tail})"
    if verdict != UNSTABLE:  # a verdict of another judge: named as it is, with the numbers
        return f"{verdict} ({_drift(energy_drift)}{over_floor}{_at(dt_over_limit)})"
    if "NaN" in (note or "") or not _finite(energy_drift):
        why = "a NaN"
    elif escaped:
        why = f"{escaped} bodies escaped"
    elif _finite(kinetic_growth) and kinetic_growth >= KINETIC_GROWTH:
        why = f"kinetic energy {kinetic_growth:.3g} x the reference run's"
    elif energy_drift > ENERGY_RUNAWAY:
        why = _drift(energy_drift)
    elif _finite(dt_over_limit) and dt_over_limit > 1.0:
        return f"unstable ({_drift(energy_drift)}{over_floor}{_at(dt_over_limit)})"
    elif escaped is None:
        why = "a body out of the box"
    else:
        why = note or "see the run's note"
    return f"unstable ({why}, {_at(dt_over_limit).lstrip(', ')})"


def count_escaped(bounds):
    """Dynamic bodies whose position is outside the box bounds = ((x0, y0, z0), (x1, y1, z1)) or not finite."""
    O = _O()
    lo, hi = bounds
    n = 0
    for b in O.bodies:
        if b is None or not b.dynamic:
            continue
        p = b.state.pos
        if not all(math.isfinite(p[i]) and lo[i] <= p[i] <= hi[i] for i in range(3)):
            n += 1
    return n
