# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time, the two 3-D problems of the study: the energy balance of an elastic bed
in motion, and the trajectory error of a frictional pour. Rows in the study's format (COST_COLUMNS, one per run
of a case under a policy or a fixed step).

Common protocol (SI, as the benchmark suite): spheres of radius R = 0.5 mm (radii R (1 - 0.3 U(0,1)), fixed
seed), E = 1e7 Pa, nu = 0.3, rho = 2500 kg/m^3, g = 9.81 m/s^2, NewtonIntegrator damping 0, in a box (floor and
four side walls, no lid) built by scenes.bed_3d from a loose lattice (pitch 1.2 x 2R): the spheres fall and
collide from the start. Each case runs over a fixed simulated time T at fixed steps, fractions of the problem's
**measured** stability limit (the largest fixed step whose run over [0, T] does not grow, bisected to
LIMIT_REL_TOL: a moving bed's limit is set by its collisions' peak stiffness, not by a state at rest, so the
exact-limit tools of stability.py do not give it), and under the benchmark suite's steppers.

* **energy_balance**: elastic (en = 1) and frictionless, each sphere given a random velocity of magnitude SPEED.
  YADE's energy tracker's total (kinetic + elastPotential + gravWork; the law reports its elastic energy
  2/5 Kn d^(5/2), and nothing is dissipated) is conserved by the physics. error = max over the run of
  |E_total(t) - E_total(0)| / E_moved, E_moved = E_kin(0) + the largest work of gravity over the run (the
  potential energy released): the energy the integrator moves between kinetic, elastic and potential forms
  (verdict.EnergyWatch's energy_in; E_total itself contains the arbitrary zero of the potential energy).
* **pour_trajectory**: en = 0.5, friction 0.5 (walls too). error = rms over the spheres of |x_i(T) - x_i,ref(T)|
  / the mean diameter, the reference the same run at REF_DIVISOR times finer than the finest fixed step of the
  sweep; x(T) interpolated linearly between the two steps around T (a leapfrog moves each body on a straight
  line over a step, so that is the trajectory it computes), at T_error, a sample time of the run over T.
  pour_order_rows: the observed order p of convergence (error ~ dt^p) between consecutive fixed steps and
  fitted over them, at every sample time, so that T_error is seen to be early enough (the error converges
  there; later, chaos decorrelates the runs).

Stability by growth (verdict's rule, see run()): the synchronised total energy (with the dissipated energies)
must not drift up by more than verdict.ENERGY_DRIFT_UNSTABLE of the energy put in at SUSTAINED consecutive
checks or at the end, and no body may leave the box's neighbourhood or become NaN. cpu_s: time.process_time() around each O.run or loop of
O.step() (run YADE with -j1), not the checks done in Python between them.
"""
import math
import time

import numpy as np

from .. import analytic, policies, scenes, validate, verdict
from . import benchmarks

try:
    from .cost import COST_COLUMNS
except ImportError:  # without cost.py (the study helper's): the schema's columns, same order
    COST_COLUMNS = ("problem", "case", "policy", "dt", "dt_over_limit", "steps", "sim_time", "cpu_s", "cpu_per_sim_s",
                    "error", "error_kind", "stable")

ORDER_COLUMNS = ("problem", "case", "T", "kind", "dt_over_limit_hi", "dt_over_limit_lo", "error_hi", "error_lo", "order")

R, NU, RHO, G, E = benchmarks.R, benchmarks.NU, benchmarks.RHO, benchmarks.G, 1e7
POLYDISPERSITY, SPACING = 0.3, 1.2
SPEED = 0.1             # energy balance: speed given to every sphere [m/s]
REF_DIVISOR = 16        # pour: the reference step is the finest fixed step / REF_DIVISOR
LIMIT_REL_TOL = 0.03    # bisection of the measured limit: hi/lo <= 1 + LIMIT_REL_TOL
SUSTAINED = 3           # checks in a row above ENERGY_DRIFT_UNSTABLE: growth (as verdict.settle)
RUNAWAY = 1.0           # a run stops once it has created the energy put in (growth runs on to T otherwise, so
#                         that their error and cost are known)
CHECKS = 200            # energy checks per run, evenly spaced in simulated time
RUN_MIN = 1000          # fewer steps are taken by O.step() in a loop: O.run(k, True) costs ~250 us of CPU per
#                         call (measured at -j1 on 48 and 216 spheres, 7.5 and 30 us per step), O.step() ~1 us
STEPPERS = ("depth", "gsts", "rayleigh:0.2")
# DepthTimeStepper(collisionTolerance=0.01), policies.parse's 'depthtol:T'; install() builds it directly where
# parse does not read that spelling
TOLERANCE = 0.01
TOLERANCE_POLICY = f"depthtol:{TOLERANCE:g}"

GRIDS = {
    "quick": dict(
        energy=[dict(n=4, layers=3, T=0.01)],
        # T_error = 0.01, as the full grid's: by 0.015 s chaos has begun to decorrelate the runs, and the order
        # between two steps there scatters with the bed's seed (tests/test_accuracy_beds.py)
        pour=[dict(n=4, layers=3, T=0.015, samples=(0.005, 0.01, 0.015), T_error=0.01)],
        fractions=(1.0, 0.4, 0.1),
        policies=STEPPERS + (TOLERANCE_POLICY,),
    ),
    "full": dict(
        energy=[dict(n=8, layers=6, T=0.05)],
        # T_error = 0.01: the error converges at first order there (fitted order 1.01 over 1 .. 0.02 of the
        # limit), at 0.02 s and 0.03 s chaos has begun to decorrelate the runs (orders 0.59 and 0.38, the finest
        # pairs 0.33 and 0.15): measured by a --full run (docs/accuracy.md)
        pour=[dict(n=5, layers=5, T=0.03, samples=(0.005, 0.01, 0.02, 0.03), T_error=0.01)],
        fractions=(1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01),
        policies=STEPPERS + (TOLERANCE_POLICY,),
    ),
}


def _O():
    from yade import O
    return O


def _grid(grid):
    if grid not in GRIDS:
        raise ValueError(f"grid must be one of {sorted(GRIDS)}, got {grid!r}")
    return GRIDS[grid]


# ---------------------------------------------------------------------------------------------------
# scenes

def elastic_bed(n, layers, speed=SPEED, seed=1):
    """Reset O and build the energy-balance bed: n x n x layers spheres on a loose lattice in a frictionless box,
    en = 1, no friction, each sphere moving at `speed` in a random direction (fixed seed). Returns the ids."""
    validate.positive("speed", speed)
    ids = scenes.bed_3d(n, layers, radius=R, material=benchmarks.material(E, 0.0), en=1.0, g=G, damping=0.0,
                        polydispersity=POLYDISPERSITY, spacing=SPACING, wall_friction=0.0, seed=seed)
    rng = np.random.default_rng(seed)
    O = _O()
    for i in ids:
        d = rng.normal(size=3)
        O.bodies[i].state.vel = tuple(speed * d / np.linalg.norm(d))
    return ids


def pour(n, layers, en=0.5, friction=0.5, seed=1):
    """Reset O and build the pour: n x n x layers spheres on a loose lattice at rest, falling into a box whose
    walls and floor have the particles' friction; restitution en. Returns the ids."""
    return scenes.bed_3d(n, layers, radius=R, material=benchmarks.material(E, friction), en=en, g=G, damping=0.0,
                         polydispersity=POLYDISPERSITY, spacing=SPACING, wall_friction=friction, seed=seed)


def _bounds(ids, margin=10 * R):
    """The box a body must stay in: the spheres' initial extent widened by `margin` and, upwards, by the
    height a sphere thrown up at SPEED could reach."""
    O = _O()
    lo = [min(O.bodies[i].state.pos[a] for i in ids) - margin for a in range(3)]
    hi = [max(O.bodies[i].state.pos[a] for i in ids) + margin for a in range(3)]
    hi[2] += SPEED ** 2 / G
    return lo, hi


# ---------------------------------------------------------------------------------------------------
# one run

def install(policy, limit):
    """Install a policy name (policies.parse's spelling, fixed:F relative to `limit`, or TOLERANCE_POLICY) on
    the built scene."""
    if policy == TOLERANCE_POLICY:
        try:
            policies.parse(policy).install(reference_dt=limit)
        except ValueError:  # not spelled in policies.py: install it directly
            from yade.wrapper import DepthTimeStepper
            scenes.add_stepper(DepthTimeStepper(collisionTolerance=TOLERANCE))
        return
    policies.parse(policy).install(reference_dt=limit)


def _positions(ids):
    O = _O()
    return np.array([tuple(O.bodies[i].state.pos) for i in ids])


def synchronised_kinetic(ids):
    """Kinetic energy at the velocities of the integer step whose forces were just computed. YADE's tracker
    books 1/2 m v^2 at the half step v_(n-1/2) (NewtonIntegrator reads the velocity before updating it) while
    the elastic energy and the work of gravity are at x_n, which makes its total differ from a conserved one by
    about (dt/2) sum_i F_i.v_i during collisions: first order in dt. Here v_n = v_(n+1/2) - a_n dt/2 and
    w_n = w_(n+1/2) - (T_n/I) dt/2 (O.dt is the step just taken; spheres: isotropic inertia)."""
    O = _O()
    h, g = 0.5 * O.dt, np.array([0.0, 0.0, -G])
    k = 0.0
    for i in ids:
        s = O.bodies[i].state
        v = np.array(tuple(s.vel)) - h * (np.array(tuple(O.forces.f(i))) / s.mass + g)
        w = np.array(tuple(s.angVel)) - h * np.array(tuple(O.forces.t(i))) / np.array(tuple(s.inertia))
        k += 0.5 * s.mass * float(v @ v) + 0.5 * float(np.array(tuple(s.inertia)) @ (w * w))
    return k


class RunResult:
    """Outcome of run(): steps, sim_time, cpu_s, dt (mean step), stable, ran_away (stopped before T), energy_error (max |E_total - E_total(0)|
    / energy_in over the checks), sync_error (the same with synchronised_kinetic instead of the tracker's
    kinetic energy), energy_in (verdict.EnergyWatch's), positions {sample time: array of x_i(t)}."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return "RunResult(" + ", ".join(f"{k}={v!r}" for k, v in self.__dict__.items() if k != "positions") + ")"


def run(ids, T, samples=(), checks=CHECKS, bounds=None, max_steps=10**7):
    """Run the built scene (its policy installed) over the simulated time T with the energy tracker on.

    Energy checks every T/checks of simulated time (the first after one step: the energies at the start).
    Growth (verdict's rule, stable=False): the synchronised total (the tracker's total with
    synchronised_kinetic instead of its half-step kinetic energy, i.e. the energy of the leapfrog's state at
    the integer step) drifts up by more than verdict.ENERGY_DRIFT_UNSTABLE of the energy put in at SUSTAINED
    checks in a row or at the end; a NaN, a body outside `bounds` or energy created beyond RUNAWAY x the energy put
    in (these stop the run, ran_away=True). The tracker's own total would call its
    bookkeeping error growth: on the elastic bed its error is 1.3 to 230 x the synchronised one, e.g. 0.237
    against 0.091 on the quick bed at its limit (docs/accuracy.md, energy balance). samples: times at which the spheres' positions are
    interpolated between the two steps around them. Returns a RunResult."""
    validate.positive("T", T)
    O = _O()
    samples = sorted(float(t) for t in samples)
    if samples and not (0 < samples[0] and samples[-1] <= T):
        raise ValueError(f"samples must lie in (0, T={T}], got {samples}")
    watch = verdict.EnergyWatch()
    cpu = [0.0]

    def advance(k):
        k = int(k)
        c0 = time.process_time()
        if k < RUN_MIN:
            for _ in range(k):
                O.step()
        else:
            O.run(k, True)
        cpu[0] += time.process_time() - c0

    def totals():
        total = verdict.energy_total()
        return total, total - watch.kinetic() + synchronised_kinetic(ids)

    for e in O.engines:  # one thread: the same contact order, hence the same (chaotic) trajectories, in any YADE
        e.ompThreads = 1
    t0, it0 = O.time, O.iter
    advance(1)
    watch.check()
    total0, sync0 = totals()
    err = sync_err = 0.0
    over, stable, ran_away = 0, True, False
    positions = {}
    pending = list(samples)
    every = T / checks
    next_check = every
    while (O.time - t0 < T * (1 - 1e-12) or pending) and O.iter - it0 < max_steps:
        t = O.time - t0
        target = min([next_check, T] + pending[:1])
        left = target - t
        if pending and pending[0] == target and left <= 4 * O.dt:
            prev, tp = _positions(ids), t  # stepping across a sample time one step at a time
            advance(1)
            t = O.time - t0
            if t >= target * (1 - 1e-12):
                positions[pending.pop(0)] = prev + (_positions(ids) - prev) * ((target - tp) / (t - tp))
        else:
            # halve the distance to a sample time (a stepper may grow its step); reach a check time in one go
            k = left / O.dt / (2 if pending and pending[0] == target else 1)
            advance(max(1, int(k)))
        if O.time - t0 < next_check * (1 - 1e-9) and O.time - t0 < T * (1 - 1e-12):
            continue
        next_check += every
        watch.check()
        total, sync = totals()
        if not (math.isfinite(total) and math.isfinite(sync) and math.isfinite(O.dt)):
            stable = False
            break
        err = max(err, abs(total - total0))
        sync_err = max(sync_err, abs(sync - sync0))
        drift = (sync - sync0) / watch.energy_in
        over = over + 1 if drift > verdict.ENERGY_DRIFT_UNSTABLE else 0
        if over >= SUSTAINED:
            stable = False
        if drift > RUNAWAY or (bounds is not None and verdict.count_escaped(bounds)):
            stable, ran_away = False, True
            break
    if over:  # drifting up at the end
        stable = False
    steps, sim_time = O.iter - it0, O.time - t0
    return RunResult(steps=steps, sim_time=sim_time, cpu_s=cpu[0], dt=sim_time / steps if steps else math.nan,
                     stable=stable, ran_away=ran_away, energy_error=err / watch.energy_in, sync_error=sync_err / watch.energy_in,
                     energy_in=watch.energy_in, positions=positions)


# ---------------------------------------------------------------------------------------------------
# the stability limit

def measured_limit(build, T, guess, rel_tol=LIMIT_REL_TOL, progress=None, checks=CHECKS):
    """(lo, hi, trials): the largest fixed step found stable over [0, T] on the scene `build()` makes (returns
    its ids), and the smallest found unstable, by verdict.measured_limit from `guess` (a bracket of x0.5..2,
    widened by 2: the guess is only an estimate); `checks` as the sweep's runs (the verdict counts checks)."""
    def is_stable(dt):
        ids = build()
        O = _O()
        O.dynDt = False
        O.dt = dt
        r = run(ids, T, bounds=_bounds(ids), checks=checks)
        if progress:
            print(f"    limit trial dt={dt:.4g}: {'stable' if r.stable else 'growth'} (energy error: tracker "
                  f"{r.energy_error:.3g}, synchronised {r.sync_error:.3g})", flush=True)
        return r.stable
    return verdict.measured_limit(is_stable, guess, rel_tol=rel_tol, bracket=(0.5, 2.0), expand=2.0)


def limit_guess(radius=R * (1 - POLYDISPERSITY), v=2 * SPEED + math.sqrt(2 * G * 2 * R * SPACING)):
    """A first guess of the moving bed's limit: the undamped leapfrog limit at the peak stiffness of a head-on
    collision of the smallest spheres at speed v (accuracy.peak_limit_dt)."""
    from . import accuracy
    m = analytic.sphere_mass(radius, RHO)
    Kn = analytic.sphere_pair_kn(radius, E, NU)
    return accuracy.peak_limit_dt(Kn, m / 2, v)


# ---------------------------------------------------------------------------------------------------
# rows

def _row(problem, case, policy, r, limit, error, kind):
    return dict(problem=problem, case=case, policy=policy, dt=r.dt, dt_over_limit=r.dt / limit, steps=r.steps,
                sim_time=r.sim_time, cpu_s=r.cpu_s, cpu_per_sim_s=r.cpu_s / r.sim_time if r.sim_time > 0 else math.nan,
                error=error, error_kind=kind, stable=bool(r.stable))


def _sweep(build, T, limit, fractions, g, progress, label, **run_kw):
    """[(policy name, RunResult)] for fixed `fractions` of `limit` and the grid's policies."""
    out = []
    names = [f"fixed:{f:g}" for f in fractions] + list(g["policies"])
    for name in names:
        ids = build()
        install(name, limit)
        r = run(ids, T, bounds=_bounds(ids), **run_kw)
        out.append((name, r))
        if progress:
            print(f"    {label} {name:14s} dt/limit {r.dt / limit:.4f} steps {r.steps} cpu {r.cpu_s:.3g} s "
                  f"energy error {r.energy_error:.3g} (synchronised {r.sync_error:.3g}) {'stable' if r.stable else 'GROWTH'}", flush=True)
    return out


ENERGY_KIND = "max |E_total(t)-E_total(0)| / (E_kin(0) + max gravity work)"


def energy_case_label(case):
    return f"elastic bed {case['n']}x{case['n']}x{case['layers']} v{SPEED:g} T{case['T']:g}"


def _progress(progress, what):
    if progress:
        progress.start(what)


def _done(progress):
    if progress:
        progress.done()


def _limit_and_sweep(label, build, T, fractions, g, progress, kind, checks=CHECKS, **run_kw):
    """(limit, smallest unstable step, sweep runs) of one case: the measured limit, then _sweep."""
    _progress(progress, f"{label}: measured limit")
    lo, hi, _ = measured_limit(build, T, limit_guess(), progress=progress, checks=checks)
    _done(progress)
    _progress(progress, f"{label}: sweep (limit {lo:.4g} s)")
    runs = _sweep(build, T, lo, fractions, g, progress, kind, checks=checks, **run_kw)
    _done(progress)
    return lo, hi, runs


_ENERGY_CACHE = {}


def energy_runs(grid, progress=None):
    """{case label: dict(limit, hi, runs [(policy, RunResult)], case)} of the energy-balance grid (computed once
    per grid)."""
    if grid in _ENERGY_CACHE:
        return _ENERGY_CACHE[grid]
    g = _grid(grid)
    out = {}
    for case in g["energy"]:
        label = energy_case_label(case)
        lo, hi, runs = _limit_and_sweep(label, lambda: elastic_bed(case["n"], case["layers"]), case["T"], g["fractions"],
                                        g, progress, "energy")
        out[label] = dict(limit=lo, hi=hi, runs=runs, case=case)
    _ENERGY_CACHE[grid] = out
    return out


def energy_balance_cost_rows(grid, progress=None):
    """Rows (COST_COLUMNS) of the energy balance of an elastic bed in motion, grid 'quick' or 'full';
    progress: a report.Progress of energy_balance_cost_rows.cases(grid) stages, or None."""
    rows = []
    for label, p in energy_runs(grid, progress).items():
        rows += [_row("energy_balance", label, name, r, p["limit"], r.energy_error, ENERGY_KIND) for name, r in p["runs"]]
    return rows


def energy_order_rows(grid, progress=None):
    """ORDER_COLUMNS rows of the energy errors against the fixed steps: the tracker's error ('tracker') and the
    one with the kinetic energy synchronised to the integer steps ('synchronised')."""
    rows = []
    for label, p in energy_runs(grid, progress).items():
        fixed = [(r.dt / p["limit"], r) for name, r in p["runs"] if name.startswith("fixed:") and r.stable]
        T = p["case"]["T"]
        for kind, attr in (("tracker", "energy_error"), ("synchronised", "sync_error")):
            rows += order_rows("energy_balance", label, T, [(x, getattr(r, attr)) for x, r in fixed], kind)
    return rows


def order_rows(problem, case, T, points, kind):
    """ORDER_COLUMNS rows from (dt_over_limit, error) points: the local order between consecutive steps
    ('<kind> pair') and the least-squares order over all of them ('<kind> fit')."""
    pts = sorted((x, e) for x, e in points if e > 0 and math.isfinite(e))
    rows = []
    for (x_lo, e_lo), (x_hi, e_hi) in zip(pts, pts[1:]):
        rows.append(dict(problem=problem, case=case, T=T, kind=f"{kind} pair", dt_over_limit_hi=x_hi, dt_over_limit_lo=x_lo,
                         error_hi=e_hi, error_lo=e_lo, order=math.log(e_hi / e_lo) / math.log(x_hi / x_lo)))
    if len(pts) >= 2:
        p = float(np.polyfit(np.log([x for x, _ in pts]), np.log([e for _, e in pts]), 1)[0])
        rows.append(dict(problem=problem, case=case, T=T, kind=f"{kind} fit", dt_over_limit_hi=pts[-1][0],
                         dt_over_limit_lo=pts[0][0], error_hi=pts[-1][1], error_lo=pts[0][1], order=p))
    return rows


# ---------------------------------------------------------------------------------------------------
# pour

POUR_KIND = "rms over spheres of |x(T) - x_ref(T)| / mean diameter"


def pour_case_label(case):
    return f"pour {case['n']}x{case['n']}x{case['layers']} en0.5 mu0.5 T{case['T_error']:g}"


def trajectory_error(x, x_ref, diameter):
    """rms over the spheres of |x_i - x_ref,i| / diameter."""
    d = np.linalg.norm(np.asarray(x) - np.asarray(x_ref), axis=1)
    return float(np.sqrt(np.mean(d ** 2)) / diameter)


_POUR_CACHE = {}
POUR_CHECKS = 100  # the pour's energy serves the growth verdict only


def _pour_fractions(g):
    """The pour's fixed fractions (a grid may give it fewer: its reference costs REF_DIVISOR / the finest)."""
    return g.get("pour_fractions", g["fractions"])


def pour_runs(grid, progress=None):
    """{case label: dict(limit, hi, ref (RunResult), runs [(policy, RunResult)], diameter, case)} of the pour
    grid (computed once per grid)."""
    if grid in _POUR_CACHE:
        return _POUR_CACHE[grid]
    g = _grid(grid)
    out = {}
    for case in g["pour"]:
        label = pour_case_label(case)
        build = lambda: pour(case["n"], case["layers"])
        samples, fractions = tuple(case["samples"]), _pour_fractions(g)
        lo, hi, runs = _limit_and_sweep(label, build, case["T"], fractions, g, progress, "pour", samples=samples,
                                        checks=POUR_CHECKS)
        _progress(progress, f"{label}: reference at {min(fractions):g}/{REF_DIVISOR} of the limit")
        ids = build()
        O = _O()
        diameter = 2 * float(np.mean([O.bodies[i].shape.radius for i in ids]))
        install(f"fixed:{min(fractions) / REF_DIVISOR:g}", lo)
        ref = run(ids, case["T"], samples=samples, bounds=_bounds(ids), checks=POUR_CHECKS)
        _done(progress)
        if not ref.stable:
            raise RuntimeError(f"{label}: the reference run grew (energy error {ref.energy_error:.3g})")
        out[label] = dict(limit=lo, hi=hi, ref=ref, runs=runs, diameter=diameter, case=case)
    _POUR_CACHE[grid] = out
    return out


def _pour_error(p, r, t):
    if t not in r.positions:  # stopped before t
        return math.nan
    return trajectory_error(r.positions[t], p["ref"].positions[t], p["diameter"])


def pour_trajectory_cost_rows(grid, progress=None):
    """Rows (COST_COLUMNS) of the trajectory error of a frictional pour at the case's T_error (a sample time
    early enough that the error converges with the step: pour_order_rows; the cost is that of the whole run
    over T), grid 'quick' or 'full'; progress: a report.Progress of pour_trajectory_cost_rows.cases(grid)
    stages, or None."""
    rows = []
    for label, p in pour_runs(grid, progress).items():
        T = p["case"]["T_error"]
        rows += [_row("pour_trajectory", label, name, r, p["limit"], _pour_error(p, r, T), POUR_KIND) for name, r in p["runs"]]
    return rows


def pour_order_rows(grid, progress=None):
    """ORDER_COLUMNS rows of the pour's trajectory error against the fixed steps at each sample time."""
    rows = []
    for label, p in pour_runs(grid, progress).items():
        for t in p["case"]["samples"]:
            pts = [(r.dt / p["limit"], _pour_error(p, r, t)) for name, r in p["runs"] if name.startswith("fixed:")]
            rows += order_rows("pour_trajectory", label, t, pts, "trajectory")
    return rows


# progress stages per grid, for cost.case_count (the study's Progress of a problem): limit and sweep per
# energy case, limit, sweep and reference per pour case
energy_balance_cost_rows.cases = lambda grid: 2 * len(_grid(grid)["energy"])
pour_trajectory_cost_rows.cases = lambda grid: 3 * len(_grid(grid)["pour"])
