# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time: binary collisions resolved with a given number of steps per contact.

A Hertz collision lasting t_c resolved with a step dt has n = t_c/dt steps. The leapfrog integrates the
contact force with a second-order error while the contact lasts, but the contact starts and ends on
step boundaries: the first overlapping step finds an overlap anywhere in (0, v dt] depending on where
the approach falls between two steps (its *phase*), and the last step ends the contact up to one step
late. Those are first-order effects in 1/n, so the realised restitution e and the contact duration
converge like 1/n at worst over the phases, faster on average (the onset errors of different phases
partly cancel). The study measures that, at every phase, against the law's own target (calibration of
Ip2_FrictMat_FrictMat_NSDPhys, exact to 1e-6: restitution.py) and eq. 9's elastic collision time.

Scenes (no gravity, E = 5e7 Pa by default):
* ``sphere-sphere``: radii 1 mm and 0.5 mm (unequal masses), head on;
* ``sphere-wall``: a 1 mm sphere onto a fixed flat wall (Ig2_Wall_Sphere_ScGeom(hertzian=True)).

The phase is set by the initial gap: gap = (k + phase) v dt for a whole number k of free steps, so
that the first overlapping step has an overlap (1 - phase) v dt.
"""
import math
import random

import numpy as np

from .. import analytic, validate

PAIRS = ("sphere-sphere", "sphere-wall")
RADII = {"sphere-sphere": (1e-3, 0.5e-3), "sphere-wall": (1e-3, math.inf)}
FREE_STEPS = 2  # whole steps of approach before the onset step (the collider sees the pair in time)


def pair_properties(pair, material):
    """(Kn, m_r, R_r) of a pair of PAIRS made of material (scenes.Material)."""
    if pair not in RADII:
        raise ValueError(f"pair must be one of {PAIRS}, got {pair!r}")
    R1, R2 = RADII[pair]
    m1 = analytic.sphere_mass(R1, material.density)
    m2 = analytic.sphere_mass(R2, material.density) if math.isfinite(R2) else math.inf
    Rr = analytic.effective_radius(R1, R2)
    Yr = analytic.effective_modulus(material.young, material.poisson)
    return analytic.hertz_kn(Yr, Rr), analytic.effective_mass(m1, m2), Rr


def peak_overlap(Kn, mr, v):
    """Largest overlap of an elastic Hertz collision at approach speed v: (5 m_r v^2 / (4 Kn))^(2/5)
    (the kinetic energy m_r v^2/2 stored as 2/5 Kn d^(5/2))."""
    return (1.25 * mr * v * v / Kn) ** 0.4


def peak_limit_dt(Kn, mr, v):
    """Undamped leapfrog limit 2/omega of the collision's stiffest moment, omega^2 = 1.5 Kn sqrt(d_max)/m_r."""
    return 2.0 / math.sqrt(1.5 * Kn * math.sqrt(peak_overlap(Kn, mr, v)) / mr)


# t_c / (2/omega_max): steps per contact at the collision's peak-stiffness stability limit, the same for
# every Hertz collision (both scale as (m_r^2/(Kn^2 v))^(1/5))
STEPS_AT_PEAK_LIMIT = analytic.collision_time(1.0, 1.0, 1.0) / peak_limit_dt(1.0, 1.0, 1.0)


def build(pair, v, dt, phase, en=0.5, xi=0.25, material=None, law=None):
    """Reset O and set up one collision of `pair` at approach speed v with the step dt and onset phase in
    [0, 1); the NSD law (vRef = v, so that the target restitution is en for every xi) unless law=(ip2, law2).
    Returns the ids (a, b) with b the moving sphere's partner first: measure.collision reads them."""
    from yade import O, utils
    from .. import scenes
    validate.positive("v", v)
    validate.positive("dt", dt)
    validate.in_range("phase", phase, 0.0, 1.0, lo_open=False)
    material = material or scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    if pair not in RADII:
        raise ValueError(f"pair must be one of {PAIRS}, got {pair!r}")
    R1, R2 = RADII[pair]
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    gap = (FREE_STEPS + phase) * v * dt
    if math.isfinite(R2):
        a = utils.sphere((0, 0, 0), R2, material=mat)
        b = utils.sphere((0, 0, R2 + R1 + gap), R1, material=mat)
        ma, mb = a.state.mass, b.state.mass
        # centre of mass at rest: the approach speed v shared in inverse proportion to the masses
        a.state.vel, b.state.vel = (0, 0, v * mb / (ma + mb)), (0, 0, -v * ma / (ma + mb))
        ids = O.bodies.append([a, b])
    else:
        a = utils.wall(0, axis=2, sense=1, material=mat)
        b = utils.sphere((0, 0, R1 + gap), R1, material=mat)
        b.state.vel = (0, 0, -v)
        ids = O.bodies.append([a, b])
    ip2, law2 = law if law is not None else scenes.nsd_functors(en, xi, vRef=v)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    O.dt = dt
    return ids


def phases(count, seed=1):
    """count onset phases in [0, 1): one uniformly at random in each of count equal strata."""
    rnd = random.Random(seed)
    return [(k + rnd.random()) / count for k in range(int(count))]


def collide(pair, v, dt, phase, en=0.5, xi=0.25, material=None, law=None, stepper=None):
    """(realised restitution, contact duration, step at the onset) of one collision; stepper: a
    callable installing a time-step policy on the built scene (it then chooses dt)."""
    from yade import O
    from .. import measure
    ids = build(pair, v, dt, phase, en, xi, material, law)
    if stepper is not None:
        stepper()
    e, tc = measure.collision(ids, max_steps=10**7)
    return e, tc, O.dt


def restitution_stats(es, en):
    """Realised restitutions es over the onset phases against the target en: e_mean, e_worst (the one
    farthest from en), e_err_mean (mean of |e - en|/en) and e_err_worst (its largest value)."""
    es = np.asarray(es, float)
    err = np.abs(es - en) / en
    worst = int(np.argmax(err))
    return {"e_mean": float(es.mean()), "e_worst": float(es[worst]), "e_err_mean": float(err.mean()),
            "e_err_worst": float(err[worst])}


def errors(pair, v, n, en=0.5, xi=0.25, nphases=20, material=None, seed=1):
    """Restitution and duration errors of a collision resolved with n steps per (elastic) contact time,
    over nphases onset phases. Returns a dict: dt, steps_per_contact, dt_over_peak_limit, e_target,
    e_mean, e_worst (the realised e farthest from the target), e_err_mean (mean over the phases of
    |e - en|/en), e_err_worst (its largest value), tc_error (relative error of the mean duration against eq. 9, elastic only)."""
    from .. import scenes
    validate.positive("n", n)
    material = material or scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    Kn, mr, _ = pair_properties(pair, material)
    tc = analytic.collision_time(Kn, mr, v)
    dt = tc / n
    es, tcs = [], []
    for ph in phases(nphases, seed):
        e, t, _ = collide(pair, v, dt, ph, en, xi, material)
        es.append(e)
        tcs.append(t)
    return {
        "dt": dt, "steps_per_contact": n, "dt_over_peak_limit": dt / peak_limit_dt(Kn, mr, v), "e_target": en,
        **restitution_stats(es, en),
        "tc_error": float(np.mean(tcs) / tc - 1) if en == 1.0 else math.nan,
    }


def convergence_order(ns, errs):
    """Least-squares slope p of log(err) = log C - p log n, and C: err ~ C n^-p (errors > 0 only)."""
    ns, errs = np.asarray(ns, float), np.asarray(errs, float)
    ok = errs > 0
    if ok.sum() < 2:
        return math.nan, math.nan
    slope, intercept = np.polyfit(np.log(ns[ok]), np.log(errs[ok]), 1)
    return float(-slope), float(math.exp(intercept))


def steps_needed(tolerance, en=0.5, xi=0.25, nphases=20, n_lo=2.0, n_hi=2000.0, rel=0.02, pair="sphere-wall", seed=1):
    """Smallest steps per contact n at which the worst relative restitution error over nphases onset
    phases is <= tolerance, by bisection in log n to a relative width rel (the error is taken to fall
    with n, as measured: errors() at growing n). Returns (n, error at n); (inf, error at n_hi) if even n_hi
    steps are not enough."""
    validate.positive("tolerance", tolerance)

    def err(n):
        return errors(pair, 0.5, n, en=en, xi=xi, nphases=nphases, seed=seed)["e_err_worst"]
    e_hi = err(n_hi)
    if e_hi > tolerance:
        return math.inf, e_hi  # not reached within n_hi steps per contact
    lo, hi = n_lo, n_hi
    if err(lo) <= tolerance:
        return lo, err(lo)
    while hi / lo > 1 + rel:
        mid = math.sqrt(lo * hi)
        e = err(mid)
        if e <= tolerance:
            hi, e_hi = mid, e
        else:
            lo = mid
    return hi, e_hi


# --- the study (scripts/study/accuracy.py) ---------------------------------------------------------------------

COLLISION_COLUMNS = ("pair", "en", "xi", "v", "policy", "steps_per_contact", "dt", "dt_over_peak_limit", "e_target",
                     "e_mean", "e_worst", "e_err_mean", "e_err_worst", "tc_error", "phases")
STEPS_COLUMNS = ("en", "xi", "tolerance", "steps_needed", "error_at_steps", "cost_vs_stability")  # inf: > 2000
ORDER_COLUMNS = ("pair", "en", "xi", "v", "order_worst", "order_mean", "n_from")

# fixed steps of the study: fractions F of the problem's stability limit (here the collision's peak-stiffness
# limit, so that n = STEPS_AT_PEAK_LIMIT / F steps per contact: 2 at F = 1, 200 at F = 0.01)
FRACTIONS = {"quick": (1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01),
             "full": (1.0, 0.85, 0.7, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01)}

GRIDS = {
    "quick": dict(pairs=("sphere-sphere",), ens=(0.5, 1.0), xis=(0.25,), vs=(0.5,), fractions=FRACTIONS["quick"],
                  phases=20, tolerances=(0.1, 0.01), policies=("depth", "gsts", "rayleigh:0.2", "depthtol:0.01")),
    "full": dict(pairs=PAIRS, ens=(0.1, 0.5, 0.9, 1.0), xis=(0.25, 0.5), vs=(0.01, 0.5, 10.0),
                 fractions=FRACTIONS["full"], phases=24, tolerances=(0.1, 0.03, 0.01, 0.003, 0.001),
                 policies=None),  # None: policies.STANDARD + policies.TOLERANCES
}


def grid_policies(grid):
    """The policies (names) a grid runs besides its fixed steps: the benchmark suite's and the tolerances."""
    from .. import policies
    p = GRIDS[grid]["policies"]
    return list(p) if p is not None else list(policies.STANDARD) + list(policies.TOLERANCES)


def collision_cases(grid):
    """(pair, en, xi, v) of a grid; xi only 1/4 for en = 1 (no dashpot: xi plays no part)."""
    g = GRIDS[grid]
    return [(p, en, xi, v) for p in g["pairs"] for en in g["ens"] for xi in g["xis"] for v in g["vs"]
            if en < 1 or xi == g["xis"][0]]


def phase_runs(pair, v, en=0.5, xi=0.25, dt=None, install=None, nphases=20, seed=1, material=None):
    """One collision per onset phase (phases(nphases, seed)) at the fixed step dt, or under `install` (a
    callable setting the step on the built scene: a policy's install, or one adding a stepper): its step
    before contact is taken first (one step of the scene), and the gap placed for it. Returns
    (measure.collision_run dicts, the step the gaps were placed for)."""
    from yade import O
    from .. import measure
    if dt is None:
        build(pair, v, 1e-9, 0.0, en, xi, material)
        install()
        O.step()
        dt = O.dt
    out = []
    for ph in phases(nphases, seed):
        ids = build(pair, v, dt, ph, en, xi, material)
        if install is not None:
            install()
        out.append(measure.collision_run(ids, max_steps=10**7))
    return out, dt


def depth_stepper_collision(pair, v, en, xi, nphases=20, seed=1, material=None, **attrs):
    """The same collision under DepthTimeStepper (interval 1, defaults but for attrs, e.g.
    collisionTolerance=0.01): the steps its contact lasted (mean over the phases), the realised restitution
    over nphases onset phases (the gap set for the first step it takes), and dt_contact_min, the smallest
    mean step of a contact (its duration over its steps) against tc, the elastic collision time."""
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from .. import scenes
    material = material or scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    Kn, mr, _ = pair_properties(pair, material)
    runs, _ = phase_runs(pair, v, en, xi, install=lambda: scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, **attrs)),
                         nphases=nphases, seed=seed, material=material)
    es = [r["e"] for r in runs]
    ns = [r["steps"] for r in runs]  # the steps the contact lasted (the step varies: counted, not t_c/dt)
    dts = [r["duration"] / r["steps"] for r in runs]
    return {"pair": pair, "en": en, "xi": xi, "v": v, "policy": "depth", "steps_per_contact": float(np.mean(ns)),
            "dt": O.dt, "dt_over_peak_limit": O.dt / peak_limit_dt(Kn, mr, v), "e_target": en,
            **restitution_stats(es, en), "tc_error": math.nan, "phases": nphases,
            "dt_contact_min": float(min(dts)), "tc": analytic.collision_time(Kn, mr, v)}


ENERGY_CREATED_UNSTABLE = 0.05  # as verdict.ENERGY_DRIFT_UNSTABLE: e_max^2 - 1 above this, the step created energy


def collision_case_rows(pair, v, en, xi, fractions, policy_names, nphases=20, seed=1, material=None):
    """One case of the collision problem: (cost rows, collisions.csv rows), at the fixed steps F x the peak-
    stiffness limit (peak_limit_dt) for F in fractions and under each policy of policy_names. error: the
    worst relative restitution error over the phases; cost: CPU of the contact steps but the first over their
    simulated time (the first creates the contact: a cost per contact, measure.collision_run); stable: no phase created more than ENERGY_CREATED_UNSTABLE of the approach's kinetic energy."""
    from .. import policies, scenes
    from . import cost
    material = material or scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    Kn, mr, _ = pair_properties(pair, material)
    tc, limit = analytic.collision_time(Kn, mr, v), peak_limit_dt(Kn, mr, v)
    case = f"{pair} en{en:g} xi{xi:g} v{v:g}"
    runs = [(f"fixed:{F:g}", phase_runs(pair, v, en, xi, dt=F * limit, nphases=nphases, seed=seed, material=material)[0], True)
            for F in fractions]
    for name in policy_names:
        pol = policies.parse(name)
        runs.append((pol.name, phase_runs(pair, v, en, xi, install=pol.install, nphases=nphases, seed=seed,
                                          material=material)[0], False))
    rows, detail = [], []
    for name, rs, fixed in runs:
        es = [r["e"] for r in rs]
        steps, dur, cpu, sim = (sum(r[k] for r in rs) for k in ("steps", "duration", "cpu", "sim"))
        st = restitution_stats(es, en)
        stable = all(math.isfinite(e) for e in es) and max(es) ** 2 - 1 <= ENERGY_CREATED_UNSTABLE
        dt = dur / steps
        # steps, sim_time, cpu_s: those after the onset step (its cost is per contact, not per step: cpu_onset)
        rows.append(cost.row("collision", case, name, dt, limit, steps - len(rs), sim, cpu, st["e_err_worst"],
                             "|e-en|/en worst phase", stable))
        mean_tc = float(np.mean([r["duration"] for r in rs]))
        detail.append({"pair": pair, "en": en, "xi": xi, "v": v, "policy": name,
                       "steps_per_contact": tc / dt if fixed else float(np.mean([r["steps"] for r in rs])),
                       "dt": dt, "dt_over_peak_limit": dt / limit, "e_target": en, **st,
                       "tc_error": mean_tc / tc - 1 if en == 1.0 else math.nan, "phases": nphases})
    return rows, detail


def collision_cost_rows(grid="quick", progress=None, detail=None):
    """The collision problem of the study (cost.COST_COLUMNS rows): every case of collision_cases(grid) at
    the grid's fixed fractions of the peak-stiffness limit and under grid_policies(grid). detail: a list
    that receives the collisions.csv rows (COLLISION_COLUMNS) of the same runs."""
    g = GRIDS[grid]
    rows = []
    for p, en, xi, v in collision_cases(grid):
        if progress:
            progress.start(f"collision {p} en={en:g} xi={xi:g} v={v:g}")
        r, d = collision_case_rows(p, v, en, xi, g["fractions"], grid_policies(grid), nphases=g["phases"])
        rows += r
        if detail is not None:
            detail += d
        if progress:
            progress.done()
    return rows


collision_cost_rows.cases = lambda grid: len(collision_cases(grid))


def steps_rows(grid="quick", progress=None):
    """Steps per contact needed for each tolerance (worst onset phase), and what that costs against the
    collision's own stability limit (the peak-stiffness limit 2/omega_max, i.e. about 2 steps per contact)."""
    g = GRIDS[grid]
    rows = []
    for en in g["ens"]:
        for xi in g["xis"]:
            if progress:
                progress.start(f"steps needed en={en:g} xi={xi:g}")
            for tol in g["tolerances"]:
                n, err = steps_needed(tol, en=en, xi=xi, nphases=g["phases"])
                rows.append({"en": en, "xi": xi, "tolerance": tol, "steps_needed": n, "error_at_steps": err,
                             "cost_vs_stability": n / STEPS_AT_PEAK_LIMIT})
            if progress:
                progress.done()
    return rows


def order_rows(rows, n_from=10.0):
    """Observed order of convergence of the fixed-step sweep (fit of log error against log n, n >= n_from)
    per (pair, en, xi, v): the worst-phase error and the mean absolute error over the phases."""
    out = []
    keys = sorted({(r["pair"], r["en"], r["xi"], r["v"]) for r in rows if r["policy"].startswith("fixed")})
    for k in keys:
        s = [r for r in rows if r["policy"].startswith("fixed") and (r["pair"], r["en"], r["xi"], r["v"]) == k
             and r["steps_per_contact"] >= n_from]
        ns = [r["steps_per_contact"] for r in s]
        out.append({"pair": k[0], "en": k[1], "xi": k[2], "v": k[3], "n_from": n_from,
                    "order_worst": convergence_order(ns, [r["e_err_worst"] for r in s])[0],
                    "order_mean": convergence_order(ns, [r["e_err_mean"] for r in s])[0]})
    return out


# --- the error model of DepthTimeStepper.collisionTolerance (pkg/nsd/kernels/CollisionErrorModel.hpp) ------------

# The fit's nodes: worst-phase error against n, sphere-wall at 0.5 m/s (finding 1: the errors depend on n,
# en, xi and the phase only). en = 0.3, 0.7 and xi = 3/8 are left out on purpose: the model is checked there
# against fresh measurements (tests/test_collision_tolerance.py).
FIT_ENS = (0.05, 0.1, 0.2, 0.4, 0.5, 0.6, 0.8, 0.9, 0.95, 1.0)
FIT_XIS = (0.25, 0.5)
# n every quarter step up to 20, then 5 % apart: the error is a sawtooth in n at small n (a contact's end
# moves across a step boundary as n grows), whose teeth a coarser grid interpolates across (model_check_rows)
FIT_NS = tuple([3 + 0.25 * k for k in range(69)] + [round(20 * 1.05 ** k, 2) for k in range(1, 79)])
FIT_PHASES = 24
FIT_SMALLEST_ERROR = 1e-4  # a node's sweep stops below this error (smaller tolerances: its tail law)
FIT_BELOW_RUN = 8  # ... once that many consecutive n are below it (the sawtooth dips below it early)
TAIL_POINTS = 21  # the order beyond the largest measured n: fitted over the last points of the node (a span of 2.65x in n where they are 5 % apart)
FIT_COLUMNS = ("en", "xi", "steps_per_contact", "e_err_worst", "e_err_mean")
MODEL_COLUMNS = ("en", "xi", "steps_per_contact", "e_err_worst", "envelope")
TAIL_COLUMNS = ("en", "xi", "tail_order", "tail_points", "rms_log10_residual", "max_log10_residual")


def fit_sweep_rows(ens=FIT_ENS, xis=FIT_XIS, ns=FIT_NS, nphases=FIT_PHASES, progress=None):
    """The error model's data: worst and mean relative restitution error over nphases onset phases for each
    (en, xi) node and steps per contact n (sphere-wall, 0.5 m/s), until FIT_BELOW_RUN consecutive n have
    errors below FIT_SMALLEST_ERROR (a single dip of the sawtooth does not end it)."""
    rows = []
    for en in ens:
        for xi in xis:
            if progress:
                progress.start(f"fit sweep en={en:g} xi={xi:g}")
            below = 0
            for n in ns:
                r = errors("sphere-wall", 0.5, n, en=en, xi=xi, nphases=nphases)
                rows.append({"en": en, "xi": xi, "steps_per_contact": n, "e_err_worst": r["e_err_worst"],
                             "e_err_mean": r["e_err_mean"]})
                below = below + 1 if r["e_err_worst"] < FIT_SMALLEST_ERROR else 0
                if below >= FIT_BELOW_RUN:
                    break
            if progress:
                progress.done()
    return rows


def fit_error_model(rows, tail_points=TAIL_POINTS, keys=("en", "xi")):
    """The error model from fit_sweep_rows: per node (its values of `keys`), the worst-phase error against n made
    monotone (envelope: at each n the largest error measured at that n or more steps, so that interpolating
    it in log-log between the measured n, which are close, never promises fewer steps than a measured point
    needs), and beyond the largest n a power law err ~ n^-p with the order p fitted over the last
    tail_points points. Returns (table rows, tail rows); tail residuals are log10(measured / fitted)."""
    table, tails = [], []
    grid = sorted({r["steps_per_contact"] for r in rows})
    for node in sorted({tuple(r[k] for k in keys) for r in rows}):
        at = dict(zip(keys, node))
        pts = sorted((r["steps_per_contact"], r["e_err_worst"]) for r in rows if tuple(r[k] for k in keys) == node)
        ns = np.array([p[0] for p in pts], float)
        es = np.array([p[1] for p in pts], float)
        env = np.maximum.accumulate(es[::-1])[::-1]
        p, C = convergence_order(ns[-tail_points:], es[-tail_points:])
        # the tail's line raised through its highest point (an upper envelope of the oscillating error, not
        # a fit through its middle)
        C_up = float(np.max(es[-tail_points:] * ns[-tail_points:] ** p))
        table += [{**at, "steps_per_contact": float(n), "e_err_worst": float(e), "envelope": float(v)}
                  for n, e, v in zip(ns, es, env)]
        # the grid's larger n (the sweep stopped below FIT_SMALLEST_ERROR): the tail law, not measured
        table += [{**at, "steps_per_contact": float(n), "e_err_worst": math.nan,
                   "envelope": float(C_up * n ** -p)} for n in grid if n > ns[-1]]
        res = np.log10(es[-tail_points:] / (C * ns[-tail_points:] ** -p))
        tails.append({**at, "tail_order": p, "tail_points": tail_points,
                      "rms_log10_residual": float(np.sqrt(np.mean(res ** 2))),
                      "max_log10_residual": float(np.abs(res).max())})
    return table, tails


def error_model_header(table, tails):
    """The C++ table pkg/nsd/kernels/CollisionErrorModelTable.hpp from fit_error_model (generated: the header is
    the model's one home, Python reads it through the kernel bindings, yade_nsd._nsd_kernels)."""
    ens = sorted({m["en"] for m in table})
    xis = sorted({m["xi"] for m in table})
    ns = sorted({m["steps_per_contact"] for m in table})
    env = {(m["en"], m["xi"], m["steps_per_contact"]): m["envelope"] for m in table}
    tail = {(t["en"], t["xi"]): t["tail_order"] for t in tails}
    lines = ["// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later",
             "// Generated by scripts/study/accuracy.py --fit (yade_nsd.study.accuracy.error_model_header): do not edit.",
             "// Worst-phase relative restitution error of a binary Hertz collision resolved with N[k] steps per",
             "// collision time, made monotone in N (envelope), per node (EN, XI); beyond the last N it falls as",
             "// N^-TAIL. Data docs/data/error_model_sweep.csv, table and residuals docs/data/error_model*.csv.",
             "#pragma once", "", "namespace nsd { namespace errormodel {",
             f"constexpr int    NEN = {len(ens)}, NXI = {len(xis)}, NN = {len(ns)};",
             "constexpr double EN[NEN] = { " + ", ".join(f"{e:g}" for e in ens) + " };",
             "constexpr double XI[NXI] = { " + ", ".join(f"{x:g}" for x in xis) + " };",
             "constexpr double N[NN]   = { " + ", ".join(f"{n:g}" for n in ns) + " };",
             "// ERR[xi][en][n]",
             "constexpr double ERR[NXI][NEN][NN] = {"]
    for x in xis:
        lines.append("\t{")
        for e in ens:
            lines.append("\t\t{ " + ", ".join(f"{env[(e, x, n)]:.4g}" for n in ns) + " },")
        lines.append("\t},")
    lines.append("};")
    lines.append("constexpr double TAIL[NXI][NEN] = { " + ", ".join(
        "{ " + ", ".join(f"{tail[(e, x)]:.4g}" for e in ens) + " }" for x in xis) + " };")
    lines += ["}} // namespace nsd::errormodel", ""]
    return "\n".join(lines)


# The model's check under the stepper: the worst-phase error DepthTimeStepper(collisionTolerance=tol) realises
# in binary collisions, at the fit's nodes and between them (en, xi and n), against tol. The table is an
# envelope measured at its nodes only; between them the realised error may exceed it, by what this measures:
# its largest ratio sets the model's margin (MODEL_MARGIN in pkg/nsd/kernels/CollisionErrorModel.hpp, which asks the
# table for tol / MODEL_MARGIN). docs/data/error_model_check.csv, docs/accuracy.md.
CHECK_ENS = (0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 1.0)
CHECK_XIS = (0.25, 0.375, 0.5)
CHECK_TOLS = (0.1, 0.03, 0.01, 0.003, 0.001)
CHECK_PHASES = 20
CHECK_COLUMNS = ("en", "xi", "tolerance", "steps_model", "steps_per_contact", "e_err_worst", "ratio")


CHECK_SAMPLES = 300  # and as many random points: en in [0.1, 1), xi in [1/4, 1/2], tol log-uniform in [1e-3, 0.1]


def check_points(ens=CHECK_ENS, xis=CHECK_XIS, tols=CHECK_TOLS, samples=CHECK_SAMPLES, seed=11):
    """The model check's (en, xi, tol): the grid, then `samples` random points (the sawtooth of the error in
    n puts its worst cases between any grid's points)."""
    pts = [(en, xi, tol) for en in ens for xi in xis for tol in tols]
    # and 1e-4 where it costs few steps (nearly elastic: the model's tail, beyond the measured n, is used there)
    pts += [(en, xi, 1e-4) for en in ens if en >= 0.9 for xi in xis]
    rnd = random.Random(seed)
    pts += [(round(rnd.uniform(0.1, 1.0), 4), round(rnd.uniform(0.25, 0.5), 4), round(10 ** rnd.uniform(-3, -1), 6))
            for _ in range(samples)]
    return pts


def model_check_rows(points=None, nphases=CHECK_PHASES, seed=3, progress=None):
    """Per (en, xi, tol) of points (default check_points()): the model's n (with its margin), the steps the
    stepper's contacts lasted and the worst-phase error it realised (sphere-sphere of radii 1 and 0.5 mm at
    0.5 m/s, nphases onset phases of another seed than the fit's), and ratio = error / tol (<= 1: the
    promise kept). nCollision = 0: the model's own n, not the default floor of 7 steps."""
    import _nsd_kernels
    rows = []
    points = check_points() if points is None else points
    for k, (en, xi, tol) in enumerate(points):
        if progress and k % 25 == 0:
            progress.start(f"model check points {k + 1}-{min(k + 25, len(points))} of {len(points)}")
        d = depth_stepper_collision("sphere-sphere", 0.5, en, xi, nphases=nphases, seed=seed, collisionTolerance=tol, nCollision=0)
        rows.append({"en": en, "xi": xi, "tolerance": tol,
                     "steps_model": _nsd_kernels.collisionStepsForTolerance(tol, en, xi),
                     "steps_per_contact": d["steps_per_contact"], "e_err_worst": d["e_err_worst"],
                     "ratio": d["e_err_worst"] / tol})
        if progress and (k % 25 == 24 or k == len(points) - 1):
            progress.done()
    return rows


# --- the cost of collisionTolerance: a small granular gas (scripts/measure/bench_collision_tolerance.py) -----------

def granular_gas(n=32, en=0.5, xi=0.25, speed=0.5, fraction=0.2, R=1e-3, seed=1):
    """A gas of n spheres of radius R on a line along x between two walls, at linear fraction `fraction`
    (2Rn over the length), no gravity, random velocities along the line of magnitude up to `speed`
    (E = 5e7 Pa as the binary collisions). On a line every collision is head on, so that its realised
    restitution is the law's en: in 3-D the normal of an oblique collision turns while it lasts, which
    changes the normal rebound speed by far more than 1 % for grazing ones whatever the step."""
    import random
    from yade import O, utils
    from .. import scenes
    material = scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    length = 2 * R * n / fraction
    rnd = random.Random(seed)
    gaps = [rnd.random() for _ in range(n + 1)]
    scale = (length - 2 * R * n) / sum(gaps)
    O.bodies.append([utils.wall(0, axis=0, sense=1, material=mat), utils.wall(length, axis=0, sense=-1, material=mat)])
    x = 0.0
    for k in range(n):
        x += gaps[k] * scale + R
        b = utils.sphere((x, 0, 0), R, material=mat)
        b.state.vel = (speed * (2 * rnd.random() - 1), 0, 0)
        b.state.blockedDOFs = "yzXYZ"  # stays on the line
        O.bodies.append(b)
        x += R
    ip2, law2 = scenes.nsd_functors(en, xi, vRef=speed)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    O.dt = material.default_dt(R)
    return {"length": length, "R": R, "material": material}


class CollisionRecorder:
    """Realised restitution of the binary collisions of a scene, read after every step (call()): a contact's
    normal approach speed before it started (the previous step's velocities, free flight) and after it
    ended, -u_out/u_in; collisions during which either body touched a third one are left out. With
    stepper (a DepthTimeStepper), each collision also keeps the steps it took and, for every step change
    during it, what the stepper said set the new step (`collisions`: one dict per binary collision)."""

    def __init__(self, stepper=None):
        from yade import O
        self.prev = self._velocities(O)
        self.open = {}  # (id1, id2) -> [u_in, disturbed, normal, steps, changes]
        self.es = []
        self.collisions = []
        self.stepper = stepper

    @staticmethod
    def _velocities(O):
        # copied: State.vel is a live view, it would follow the body into the contact
        return {b.id: tuple(b.state.vel) for b in O.bodies}

    @staticmethod
    def _approach(i1, i2, normal, vel):
        return -sum((vel[i2][j] - vel[i1][j]) * normal[j] for j in range(3))

    def _cause(self):
        s = self.stepper
        return (s.governing, s.collisionSource, tuple(s.collisionPair), s.collisionSpeed) if s else None

    def __call__(self):
        from yade import O
        vel = self._velocities(O)
        real, touching = {}, {}
        for I in O.interactions:
            if I.isReal:
                real[(I.id1, I.id2)] = I.geom.normal
                for i in (I.id1, I.id2):
                    touching[i] = touching.get(i, 0) + 1
        for k, nrm in real.items():
            if k not in self.open:
                self.open[k] = [self._approach(k[0], k[1], nrm, self.prev), False, nrm, [], []]
            else:
                self.open[k][2] = nrm
            steps = self.open[k][3]
            # O.dt now is the step the next O.step() takes (the stepper set it in the step just made)
            if steps and O.dt != steps[-1]:
                self.open[k][4].append((len(steps), steps[-1], O.dt, self._cause()))
            steps.append(O.dt)
            if touching[k[0]] > 1 and O.bodies[k[0]].dynamic or touching[k[1]] > 1 and O.bodies[k[1]].dynamic:
                self.open[k][1] = True
        for k in [k for k in self.open if k not in real]:
            u_in, disturbed, nrm, steps, changes = self.open.pop(k)
            if not disturbed and u_in > 0:
                e = -self._approach(k[0], k[1], nrm, vel) / u_in
                self.es.append(e)
                self.collisions.append({"pair": k, "u_in": u_in, "e": e, "t_end": O.time, "steps": steps, "changes": changes})
        self.prev = vel


def overlapping_collisions(offset, v_slow=0.009, v_fast=1.0, en=0.5, xi=0.25, R=1e-3, lead=2e-4):
    """Two head-on sphere-sphere collisions on the x axis, far apart: a slow one (approach speed v_slow)
    starting after `lead` seconds, and a fast one (v_fast) starting `offset` elastic collision times of the
    slow one later, so that a step the fast one asks for changes the step while the slow one lasts (as in a
    granular gas). No gravity, NSD law (vRef = v_fast). Returns the ids ((slow pair), (fast pair))."""
    from yade import O, utils
    from .. import scenes
    material = scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    Kn = analytic.hertz_kn(analytic.effective_modulus(material.young, material.poisson), R / 2)
    mr = analytic.sphere_mass(R, material.density) / 2
    t_fast = lead + offset * analytic.collision_time(Kn, mr, v_slow)
    ids = []
    for x0, v, t in ((0.0, v_slow, lead), (20 * R, v_fast, t_fast)):
        a = utils.sphere((x0, 0, 0), R, material=mat)
        b = utils.sphere((x0 + 2 * R + v * t, 0, 0), R, material=mat)
        a.state.vel, b.state.vel = (v / 2, 0, 0), (-v / 2, 0, 0)
        for s in (a, b):
            s.state.blockedDOFs = "yzXYZ"
        ids.append(tuple(O.bodies.append([a, b])))
    ip2, law2 = scenes.nsd_functors(en, xi, vRef=v_fast)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    O.dt = material.default_dt(R)
    return tuple(ids)


def gas_run(duration, dt=None, record=False, **stepper_attrs):
    """Run the current gas for `duration` simulated seconds at the fixed step dt, or under DepthTimeStepper
    (interval 1, stepper_attrs) when dt is None. Returns the wall and CPU time (time.process_time: this process,
    all its threads), the steps, and with record=True the realised restitutions of its binary collisions and
    the recorder (CollisionRecorder: slower, so not for timing)."""
    import time
    from yade import O
    from yade.wrapper import DepthTimeStepper
    from .. import scenes
    stepper = None
    if dt is None:
        stepper = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, **stepper_attrs))
    else:
        O.dt = dt
    rec = CollisionRecorder(stepper) if record else None
    t_end = O.time + duration
    steps, t0, c0 = 0, time.time(), time.process_time()
    while O.time < t_end:
        if rec is None:
            O.run(100, True)
            steps += 100
        else:
            O.step()
            rec()
            steps += 1
    return {"wall": time.time() - t0, "cpu": time.process_time() - c0, "steps": steps, "es": rec.es if rec else None, "recorder": rec}
