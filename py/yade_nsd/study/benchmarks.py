# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The column benchmarks: critical-step curves (1-D, 2-D), the policy comparison and the criteria
map. Each benchmark is a function of small, explicit parameters returning rows (dicts with the fixed
columns declared here), so that tests run reduced versions and scripts/study/benchmarks.py (the CLI) runs the
--quick/--full grids of GRIDS, in one process or as yade-batch jobs.

Common protocol (all SI): spheres of radius R = 0.5 mm, nu = 0.3, rho = 2500 kg/m^3, g = 9.81 m/s^2.
* Measured limit: the scene at rest (a 1-D column at its analytic static overlaps; a 2-D column settled
  under numerical damping, then brought to rest), kicked along its critical mode (verdict.Perturbation,
  displacement amplitude 1e-3 of the smallest overlap), run at fixed steps; verdict.measured_limit
  bisects to 1 % (GROWTH: instability is kinetic energy above 1e4 x the kick's within `steps`).
* Policy comparison: from one initial state (spheres just touching, or a loose lattice for the 3-D pour)
  the scene settles under each policy; rest = kinetic energy below REST_FRACTION of the potential
  energy released, held (verdict.settle); verdict by the energy balance and the final step over the
  limit (verdict.judge: stable, energy_gain, unstable). NewtonIntegrator's damping
  SETTLE_DAMPING is on for everyone, so that the slow modes settle in a bounded number of steps.
"""
import math
import os
import time

from .. import analytic, policies, scenes, verdict
from . import report

R, NU, RHO, G = 0.5e-3, 0.3, 2500.0, 9.81
SETTLE_DAMPING = 0.2    # NewtonIntegrator damping during the policy runs (Cundall's: it scales a force by
#                         (1 +- D), which can lower a mode's limit by up to 1/sqrt(1 + D) = 0.913; the
#                         limits of the policy comparison are measured without it)
REST_FRACTION = 1e-3    # rest: kinetic energy below this fraction of the energy put in
KICK = 1e-3             # perturbation: displacement amplitude / smallest overlap
GROWTH_STEPS = 1000     # steps of a trial run: at 0.25 % above a limit with zeta <= 1, the kick's energy
#                         grows by 1e4 within 650 steps (single-mode leapfrog, stability.leapfrog_amplification)

CRITICAL_COLUMNS = ("law", "N", "E", "en", "dt_limit", "dt_unstable", "dt_exact", "dt_depth", "dt_rayleigh",
                    "dt_gsts", "dt_depthstepper", "limit_over_exact", "depthstepper_over_limit", "trials", "wall_s")
CRITICAL_2D_COLUMNS = CRITICAL_COLUMNS[:1] + ("layers", "width") + CRITICAL_COLUMNS[1:]
POLICY_COLUMNS = ("scene", "law", "N", "en", "policy", "dt", "dt_limit", "limit_kind", "dt_over_limit", "steps_to_rest",
                  "sim_time_to_rest", "wall_s", "verdict", "energy_drift", "overlap_error")
CRITERIA_COLUMNS = ("E", "N", "dt_depth", "dt_rayleigh", "depth_over_rayleigh", "N_star")


def material(E, friction=0.0):
    return scenes.Material(E, NU, RHO, friction)


def _at_rest():
    from yade import O
    for b in O.bodies:
        b.state.vel = (0, 0, 0)
        b.state.angVel = (0, 0, 0)


def stepper_dt(policy, slot, steps=40):
    """The step a stepper policy (a Policy) takes on the saved state `slot` (after `steps` updates, the scene
    at rest)."""
    from yade import O
    O.loadTmp(slot)
    policy.install()
    O.run(steps, True)
    return O.dt


def measure_limits(row, slot, steps=GROWTH_STEPS, rel_tol=0.01, kick=KICK):
    """Fill the dt columns of a critical-step row from the current scene at rest, also saved in `slot`
    (not reloaded here: a loaded scene's overlaps are NaN until a step has run)."""
    from yade import utils
    t0 = time.time()
    row["dt_rayleigh"] = utils.RayleighWaveTimeStep()
    p = verdict.Perturbation(rel=kick)
    lo, hi, trials = verdict.measured_limit(lambda dt: p.is_stable(dt, steps), p.dt_exact, rel_tol=rel_tol)
    row.update(dt_limit=lo, dt_unstable=hi, dt_exact=p.dt_exact, trials=trials, limit_over_exact=lo / p.dt_exact)
    stepper_columns(row, slot)
    row["wall_s"] = time.time() - t0
    return row


def stepper_columns(row, slot):
    """The steppers' columns of a critical-step row (dt_limit filled) from the scene at rest in `slot`."""
    row["dt_gsts"] = stepper_dt(policies.Gsts(cap=False), slot)
    row["dt_depthstepper"] = stepper_dt(policies.Depth(), slot)
    row["depthstepper_over_limit"] = row["dt_depthstepper"] / row["dt_limit"]
    return row


def refresh_steppers(name, rows):
    """Rows of critical_1d or critical_2d (as read from their CSV) with the steppers' columns recomputed on
    the same scene at rest and the measured limits kept: a table brought up to date after a stepper
    change without the bisection (the limits depend on the law and the scene, not on the steppers)."""
    out = []
    for r in rows:
        r = dict(r)
        if name == "critical_1d":
            static_column(r["law"], r["N"], r["E"], r["en"])
            out.append(stepper_columns(r, "bench.column"))
        elif name == "critical_2d":
            settled_2d(r["law"], r["layers"], r["width"], r["E"], r["en"])
            out.append(stepper_columns(r, "bench.column2d"))
        else:
            raise ValueError(f"refresh_steppers: benchmark must be critical_1d or critical_2d, got {name!r}")
    return out


def static_column(law, N, E, en, slot="bench.column", damping=0.0):
    """A 1-D column at its analytic static overlaps, contacts created, at rest, saved in `slot`; its ids.
    damping: NewtonIntegrator's."""
    from yade import O
    ids = scenes.column_1d(N, radius=R, material=material(E), en=en, law=scenes.law_functors(law, en), g=G, preloaded=True,
                           damping=damping)
    O.dt = 1e-9
    O.step()
    _at_rest()
    O.saveTmp(slot)
    return ids


def critical_1d(law, N, E, en, steps=GROWTH_STEPS, rel_tol=0.01, kick=KICK):
    """One row of critical_dt_1d.csv: the 1-D column of N spheres (Young's modulus E, restitution en)."""
    row = dict(law=law, N=int(N), E=float(E), en=float(en), dt_depth=analytic.depth_time(N, R, E, NU, RHO, G))
    static_column(law, N, E, en)
    return measure_limits(row, "bench.column", steps, rel_tol, kick)


def settle_damped(tol=1e-4, ke_tol=None, chunk=1000, max_steps=300_000, damping=0.5, final_damping=0.0):
    """Bring the current scene to rest under a fixed step of 0.2 x utils.RayleighWaveTimeStep() and
    NewtonIntegrator damping `damping` (final_damping after): utils.unbalancedForce() < tol, or with ke_tol
    the kinetic energy below ke_tol x the work of gravity; at most max_steps (then a line says so);
    velocities zeroed. Returns the steps taken."""
    from yade import O, utils
    newton = next(e for e in O.engines if type(e).__name__ == "NewtonIntegrator")
    newton.damping = damping
    policies.parse("rayleigh:0.2").install()
    O.trackEnergy = True
    n0 = O.iter
    while O.iter - n0 < max_steps:
        O.run(chunk, True)
        if utils.unbalancedForce() < tol or (ke_tol is not None and verdict.kinetic_energy() < ke_tol * abs(O.energy["gravWork"])):
            break
    else:
        print(f"settle_damped: not settled in {max_steps} steps (unbalancedForce {utils.unbalancedForce():.2e}); "
              "taken as it is", flush=True)
    O.trackEnergy = False
    newton.damping = final_damping
    _at_rest()
    return O.iter - n0


def settled_2d(law, layers, width, E, en, slot="bench.column2d"):
    scenes.column_2d(width, layers, radius=R, material=material(E), en=en, g=G, law=scenes.law_functors(law, en))
    settle_damped()
    from yade import O
    O.saveTmp(slot)


def critical_2d(law, layers, width, E, en, steps=GROWTH_STEPS, rel_tol=0.01, kick=KICK):
    """One row of critical_dt_2d.csv: the paper's 2-D hexagonal column of `layers` rows, `width` wide,
    settled, then kicked. dt_depth is the 1-D formula with the load of the spheres above one sphere of
    the bottom row (layers spheres: one column of the packing)."""
    row = dict(law=law, layers=int(layers), width=int(width), E=float(E), en=float(en),
               dt_depth=analytic.depth_time(layers, R, E, NU, RHO, G))
    settled_2d(law, layers, width, E, en)
    from yade import O
    row["N"] = sum(1 for b in O.bodies if b.dynamic)
    return measure_limits(row, "bench.column2d", steps, rel_tol, kick)


# ---------------------------------------------------------------------------------------------------
# policy comparison

class SceneSpec:
    """A scene of the policy comparison: name, law, en, builder arguments; build() resets O and builds the
    initial state (NewtonIntegrator damping SETTLE_DAMPING); static_overlaps() the analytic settled
    overlaps or None; bounds the box a body must stay in."""

    def __init__(self, name, law, en, **kw):
        self.name, self.law, self.en, self.kw = name, law, float(en), kw

    @property
    def N(self):
        k = self.kw
        if self.name == "column_1d":
            return k["N"]
        if self.name == "column_2d":
            return k["layers"] * k["width"] - k["layers"] // 2
        return k["n"] ** 2 * k["layers"]

    def label(self):
        k = self.kw
        if self.name == "column_1d":
            return f"1-D N={k['N']} {self.law} en={self.en:g}"
        if self.name == "column_2d":
            return f"2-D {k['layers']}x{k['width']} {self.law} en={self.en:g}"
        return f"3-D pour {self.N} {self.law} en={self.en:g}"

    def build(self, damping=SETTLE_DAMPING):
        law = scenes.law_functors(self.law, self.en)
        E = self.kw.get("E", 1e7)
        k = self.kw
        if self.name == "column_1d":
            self.ids = scenes.column_1d(k["N"], radius=R, material=material(E), en=self.en, g=G, damping=damping, law=law)
        elif self.name == "column_2d":
            self.ids = scenes.column_2d(k["width"], k["layers"], radius=R, material=material(E), en=self.en, g=G,
                                        damping=damping, law=law)
        elif self.name == "pour_3d":
            self.ids = scenes.bed_3d(k["n"], k["layers"], radius=R, material=material(E, k.get("friction", 0.5)), en=self.en,
                                     g=G, damping=damping, law=law, polydispersity=k.get("polydispersity", 0.3),
                                     spacing=k.get("spacing", 1.2), wall_friction=k.get("friction", 0.5))
        else:
            raise ValueError(f"scene must be column_1d, column_2d or pour_3d, got {self.name!r}")
        return self.ids

    def bounds(self):
        from yade import O
        lo = [min(O.bodies[i].state.pos[a] for i in self.ids) for a in range(3)]
        hi = [max(O.bodies[i].state.pos[a] for i in self.ids) for a in range(3)]
        size = max(hi[a] - lo[a] for a in range(3)) + 4 * R
        return [x - size for x in lo], [x + size for x in hi]

    def overlap_error(self):
        """Max |overlap / analytic static overlap - 1| of a settled 1-D column; NaN for other scenes."""
        if self.name != "column_1d":
            return math.nan
        from .. import measure
        E = self.kw.get("E", 1e7)
        m = analytic.sphere_mass(R, RHO)
        want = analytic.static_column_overlaps(len(self.ids), m, G, analytic.sphere_pair_kn(R, E, NU), analytic.floor_kn(R, E, NU))
        try:
            got = measure.column_overlaps(self.ids)
        except (IndexError, RuntimeError, AttributeError):  # a contact is open: not settled
            return math.nan
        return max(abs(g / w - 1) for g, w in zip(got, want))

    def limit(self, steps=GROWTH_STEPS, measured=True, cache=None):
        """(dt_limit, kind) of the settled state, without NewtonIntegrator damping (Cundall's damping is
        nonlinear, sign(f.v): measured on a state at rest it gives erratic limits, 0.84 to 1.0 of this one
        on the same column): 'measured' (bisection on the kicked state at rest) or
        'exact' (stability.scene_critical_dt of the state at rest). 1-D: from the analytic static column;
        others: settled under numerical damping first. cache: dict of earlier critical-step rows."""
        key = (self.name, self.law, self.en, tuple(sorted(self.kw.items())), measured)
        if cache is not None and key in cache:
            return cache[key]
        from yade import O
        from .. import stability
        E = self.kw.get("E", 1e7)
        if self.name == "column_1d":
            static_column(self.law, self.kw["N"], E, self.en, slot="bench.limit")
        else:
            self.build(damping=0.5)
            if self.name == "pour_3d":
                settle_damped(tol=1e-3, ke_tol=1e-7)
            else:
                settle_damped(tol=1e-4)
            O.saveTmp("bench.limit")
        if measured:
            p = verdict.Perturbation()
            lo, hi, _ = verdict.measured_limit(lambda dt: p.is_stable(dt, steps), p.dt_exact)
            out = (lo, "measured")
        else:
            out = (stability.scene_critical_dt(O), "exact")
        if cache is not None:
            cache[key] = out
        return out


def policy_run(spec, policy, dt_limit, limit_kind, max_steps=200_000, max_wall=math.inf, chunk=100):
    """One row of policies.csv: `spec` settles from its initial state under `policy` (a name or Policy)."""
    from yade import O
    pol = policies.parse(policy)
    spec.build()
    bounds = spec.bounds()
    pol.install(reference_dt=dt_limit)
    res = verdict.settle(rest_fraction=REST_FRACTION, max_steps=max_steps, chunk=chunk, max_wall=max_wall, bounds=bounds,
                         dt_limit=dt_limit)
    overlap = spec.overlap_error() if math.isfinite(res.steps_to_rest) else math.nan
    return dict(scene=spec.name, law=spec.law, N=spec.N, en=spec.en, policy=pol.name, dt=res.dt, dt_limit=dt_limit,
                limit_kind=limit_kind, dt_over_limit=res.dt / dt_limit, steps_to_rest=res.steps_to_rest,
                sim_time_to_rest=res.sim_time, wall_s=res.wall_s, verdict=res.verdict, energy_drift=res.max_drift,
                overlap_error=overlap)


# ---------------------------------------------------------------------------------------------------
# criteria map (formulas only)

def criteria_map(Es, Ns):
    """Rows of criteria_map.csv: dt_depth / T_R over the (E, N) grid, with N*(E) where they are equal."""
    rows = []
    for E in Es:
        T_R = analytic.rayleigh_time(R, E, NU, RHO)
        n_star = analytic.depth_rayleigh_crossing(R, E, NU, RHO, G)
        for N in Ns:
            d = analytic.depth_time(N, R, E, NU, RHO, G)
            rows.append(dict(E=float(E), N=float(N), dt_depth=d, dt_rayleigh=T_R, depth_over_rayleigh=d / T_R, N_star=n_star))
    return rows


# ---------------------------------------------------------------------------------------------------
# grids

def _logspace_int(lo, hi, n):
    return sorted({int(round(lo * (hi / lo) ** (i / (n - 1)))) for i in range(n)})


GRIDS = {
    "quick": dict(
        critical_1d=[dict(law="nsd", N=N, E=E, en=0.5) for E in (1e6, 1e8) for N in (10, 100, 1000)],
        critical_2d=[dict(law="nsd", layers=L, width=4, E=1e7, en=0.5) for L in (10, 30)],
        policies=[dict(scene="column_1d", law="nsd", en=0.5, N=50),
                  dict(scene="column_1d", law="hm", en=0.1, N=30),
                  dict(scene="column_2d", law="nsd", en=0.5, layers=10, width=4),
                  dict(scene="pour_3d", law="nsd", en=0.5, n=5, layers=4)],
        policy_names=policies.STANDARD + ("fixed:0.95", "fixed:0.8"),
        policy_max_steps=15_000,
        criteria=dict(Es=(1e6, 1e7, 1e8), Ns=_logspace_int(10, 10**4, 13)),
    ),
    # what docs/results.md reports: the 1-D grid; 1-D policy columns up to N = 1000 (at N = 1e4 a
    # column needs > 1e6 steps to rest under the slow policies: hours per policy on 2 cores)
    "full": dict(
        critical_1d=[dict(law="nsd", N=N, E=E, en=en) for E in (1e6, 1e7, 1e8)
                     for en in (0.1, 0.5, 1.0) for N in _logspace_int(10, 10**4, 8)],
        critical_2d=[dict(law="nsd", layers=L, width=w, E=1e7, en=0.5) for w in (4, 8) for L in (10, 30, 100)],
        policies=[dict(scene="column_1d", law=law, en=en, N=100) for law in ("nsd", "hm") for en in (0.1, 0.5, 0.9)]
        + [dict(scene="column_2d", law="nsd", en=0.5, layers=30, width=6),
           dict(scene="pour_3d", law="nsd", en=0.5, n=8, layers=8),
           dict(scene="pour_3d", law="hm", en=0.5, n=8, layers=8)]
        + [dict(scene="column_1d", law=law, en=en, N=1000) for law in ("nsd", "hm") for en in (0.1, 0.5, 0.9)],
        policy_names=policies.STANDARD + policies.ORACLE,
        policy_max_steps=150_000,
        criteria=dict(Es=(1e6, 1e7, 1e8), Ns=_logspace_int(10, 10**4, 25)),
    ),
    # for the test suite and smoke runs: one small case per benchmark (seconds each)
    "tiny": dict(
        critical_1d=[dict(law="nsd", N=10, E=1e7, en=0.5)],
        critical_2d=[dict(law="nsd", layers=4, width=3, E=1e7, en=0.5)],
        policies=[dict(scene="column_1d", law="hm", en=0.1, N=30)],
        policy_names=("depth", "gsts", "rayleigh:0.2", "fixed:0.9"),
        policy_max_steps=20_000,
        criteria=dict(Es=(1e6, 1e8), Ns=(10, 100, 1000)),
    ),
}


def spec_of(case):
    """SceneSpec of a policies grid entry."""
    kw = {k: v for k, v in case.items() if k not in ("scene", "law", "en")}
    return SceneSpec(case["scene"], case["law"], case["en"], **kw)


# ---------------------------------------------------------------------------------------------------
# running the grids (one process, or one yade-batch job per case)

CSV_NAMES = dict(critical_1d="critical_dt_1d.csv", critical_2d="critical_dt_2d.csv", policies="policies.csv",
                 criteria="criteria_map.csv")
COLUMNS = dict(critical_1d=CRITICAL_COLUMNS, critical_2d=CRITICAL_2D_COLUMNS, policies=POLICY_COLUMNS,
               criteria=CRITERIA_COLUMNS)


def cases(name, grid):
    """The list of cases of benchmark `name` in grid 'quick' or 'full' (criteria: one case, the formulas)."""
    if grid not in GRIDS:
        raise ValueError(f"grid must be one of {sorted(GRIDS)}, got {grid!r}")
    if name not in CSV_NAMES:
        raise ValueError(f"benchmark must be one of {sorted(CSV_NAMES)}, got {name!r}")
    return [GRIDS[grid]["criteria"]] if name == "criteria" else list(GRIDS[grid][name])


def _weight(name, case):
    if name == "critical_1d":
        return 1 + case["N"] / 300
    if name == "critical_2d":
        return 1 + case["layers"] * case["width"] / 30
    if name == "policies":
        return spec_of(case).N / 30 + 5
    return 0.01


def run_case(name, case, grid, cache=None, progress=None, policy_names=None):
    """Rows of one case of benchmark `name`; policy_names (policies only): instead of the grid's."""
    if name == "critical_1d":
        return [critical_1d(**case)]
    if name == "critical_2d":
        return [critical_2d(**case)]
    if name == "criteria":
        return criteria_map(case["Es"], case["Ns"])
    spec = spec_of(case)
    dt_limit, kind = spec.limit(measured=spec.name != "pour_3d", cache=cache)
    rows = []
    g = GRIDS[grid]
    for pol in policy_names or g["policy_names"]:
        rows.append(policy_run(spec, pol, dt_limit, kind, max_steps=g["policy_max_steps"]))
        r = rows[-1]
        if progress:
            print(f"    {pol:13s} dt/limit {r['dt_over_limit']:.3f}  steps to rest {r['steps_to_rest']}  {r['verdict']}"
                  f"  drift {r['energy_drift']:+.3f}", flush=True)
    return rows


def select(name, grid, indices=None, policy_names=None):
    """The (index, case) pairs of benchmark `name` in `grid` to run: all, or those of `indices` (a trimmed
    run); policy_names replaces the grid's policies (only for 'policies'). ValueError naming the bad
    index or policy."""
    todo = list(enumerate(cases(name, grid)))
    if indices is not None:
        bad = [i for i in indices if not 0 <= i < len(todo)]
        if bad:
            raise ValueError(f"cases: {name} of grid {grid!r} has cases 0..{len(todo) - 1}, got {bad}")
        todo = [todo[i] for i in indices]
    if policy_names:
        if name != "policies":
            raise ValueError(f"policy_names: only the 'policies' benchmark has policies, not {name!r}")
        for p in policy_names:
            policies.parse(p)  # raises naming the bad policy
    return todo


def run(name, grid, out, indices=None, policy_names=None):
    """Run benchmark `name` of `grid` (all cases, or those of `indices`; policy_names instead of the grid's)
    and write its CSV into `out`."""
    todo = select(name, grid, indices, policy_names)
    prog = report.Progress(name, len(todo), [_weight(name, c) for _, c in todo])
    rows, cache = [], {}
    for i, case in todo:
        prog.start(", ".join(f"{k}={v}" for k, v in case.items()) if name != "criteria" else "formulas")
        rows += run_case(name, case, grid, cache, progress=prog, policy_names=policy_names)
        prog.done()
    report.write_csv(os.path.join(out, CSV_NAMES[name]), COLUMNS[name], rows)
    print(f"[{name}] {len(rows)} rows -> {os.path.join(out, CSV_NAMES[name])} ({report.fmt_seconds(prog.elapsed())})", flush=True)
    return rows


def job_suffix(pols):
    """Suffix of a job's name and directory for a policy subset (one case may be split over several jobs):
    '' for the grid's policies; yade-batch's --log pattern takes '@', so '@' becomes 'at'."""
    return "-" + pols.replace(",", "+").replace("@", "at") if pols else ""


def batch_jobs(names, grid, out, indices=None, policy_names=None):
    """Job lines of a yade-batch table: one per case of each benchmark in `names` (those of `indices`, as
    select); column `policies`: policy_names comma-joined, '' for the grid's."""
    jobs = []
    for name in names:
        for i, _ in select(name, grid, indices, policy_names if name == "policies" else None):
            pols = ",".join(policy_names or ()) if name == "policies" else ""
            jobs.append(dict(description=f"{name}-{grid}-{i:03d}" + job_suffix(pols), bench=name, grid=grid, index=i,
                             out=out, policies=pols))
    return jobs


# ---------------------------------------------------------------------------------------------------
# summary

def _read(out, name):
    path = os.path.join(out, CSV_NAMES[name])
    return report.read_csv(path)[1] if os.path.isfile(path) else None


def _range(vals):
    vals = [v for v in vals if isinstance(v, (int, float)) and math.isfinite(v)]
    return (min(vals), max(vals)) if vals else (math.nan, math.nan)


def findings_critical(rows):
    """Sentences with numbers from critical-step rows."""
    if not rows:
        return []
    out = []
    inside = sum(1 for r in rows if r["dt_limit"] <= r["dt_exact"] <= r["dt_unstable"])
    lo, hi = _range([r["limit_over_exact"] for r in rows])
    out.append(f"The exact linearised limit lies inside the measured bracket [largest stable, smallest unstable step] "
               f"in {inside} of {len(rows)} cases (measured limit / exact {lo:.4f} to {hi:.4f}; the bisection's trial "
               f"steps are fixed multiples of the exact one, hence the repeated ratio).")
    lo, hi = _range([r["depthstepper_over_limit"] for r in rows])
    out.append(f"DepthTimeStepper's step / measured limit: {lo:.3f} to {hi:.3f}.")
    g = [r["dt_gsts"] / r["dt_limit"] for r in rows]
    lo, hi = _range(g)
    over = [r for r in rows if r["dt_gsts"] > r["dt_unstable"]]
    ens = ", ".join(sorted({format(r["en"], "g") for r in over}))
    out.append(f"GlobalStiffnessTimeStepper's step / measured limit: {lo:.3f} to {hi:.3f}; above the smallest unstable "
               f"step in {len(over)} of {len(rows)} cases" + (f" (en = {ens})" if over else "") + ": it ignores the contacts' damping.")
    for E in sorted({r["E"] for r in rows}):
        for en in sorted({r["en"] for r in rows if r["E"] == E}):
            sub = sorted((r for r in rows if r["E"] == E and r["en"] == en), key=lambda r: r["N"])
            unsafe = [r for r in sub if r["dt_rayleigh"] > r["dt_limit"]]
            tag = f"E={E:g} Pa, en={en:g}"
            if unsafe:
                r = unsafe[0]
                out.append(f"{tag}: T_R exceeds the measured limit from N={r['N']} on (T_R / limit {r['dt_rayleigh'] / r['dt_limit']:.2f}"
                           f" there, {sub[-1]['dt_rayleigh'] / sub[-1]['dt_limit']:.2f} at N={sub[-1]['N']}).")
            else:
                out.append(f"{tag}: T_R stays below the measured limit up to N={sub[-1]['N']} "
                           f"(T_R / limit at most {max(r['dt_rayleigh'] / r['dt_limit'] for r in sub):.2f}).")
    return out


def _key(r):
    return (r["scene"], r["law"], r["N"], r["en"])


def _scene_keys(rows):
    """The scenes of policies.csv rows in their first order."""
    keys = []
    for r in rows:
        if _key(r) not in keys:
            keys.append(_key(r))
    return keys


def sort_policy_rows(rows):
    """policies.csv rows by scene (first order kept) and policy (the full grid's order, others after, by name):
    a case split over several jobs merges in the jobs' order."""
    keys = _scene_keys(rows)
    order = list(GRIDS["full"]["policy_names"])
    return sorted(rows, key=lambda r: (keys.index(_key(r)), order.index(r["policy"]) if r["policy"] in order else len(order),
                                       r["policy"]))


def describe(r):
    """The verdict of a policies.csv row as a phrase with its drift and final step / limit (verdict.describe)."""
    return verdict.describe(r["verdict"], r["energy_drift"], r["dt_over_limit"])


def findings_policies(rows):
    """Sentences with numbers from policies.csv rows: per scene, the policies that were unstable and those
    that gained energy (each with its verdict, drift and final step / limit), and the stable ones not at
    rest within the budget (DepthTimeStepper's ratios: goal_rows)."""
    out = []
    for k in _scene_keys(rows or []):
        sub = {r["policy"]: r for r in rows if _key(r) == k}
        bad = [f"{p} {describe(r)}" for p, r in sub.items() if r["verdict"] != verdict.STABLE]
        slow = [p for p, r in sub.items() if r["verdict"] == verdict.STABLE and not math.isfinite(r["steps_to_rest"])]
        out.append(f"{k[0]} {k[1]} N={k[2]} en={k[3]:g}: " + ("; ".join(bad) + "; the others stable" if bad else "stable under every policy")
                   + (f"; stable but not at rest within the budget: {', '.join(slow)}" if slow else "") + ".")
    return out


GOAL_COLUMNS = ("scene", "law", "N", "en", "depth_verdict", "depth_dt_over_limit", "depth_energy_drift", "depth_steps",
                "oracle", "oracle_steps",
                "depth_over_oracle", "gsts_over_depth", "rayleigh02_over_depth")


def _stable_steps(r):
    """Steps to rest of a stable run that came to rest, else None."""
    return r["steps_to_rest"] if r and r["verdict"] == verdict.STABLE and math.isfinite(r["steps_to_rest"]) else None


def goal_rows(rows, max_steps=None):
    """Per scene of policies.csv, DepthTimeStepper ('depth') against the benchmark's goals: its verdict and final
    dt / limit; its steps to rest over the fewest of a stable fixed fraction of the limit (the oracle),
    GSTS's and 0.2 T_R's steps over its own (where those are stable). A stable run not at rest within
    max_steps gives a bound: '>x' (or '<x' for depth_over_oracle when depth did not come to rest)."""
    out = []
    for k in _scene_keys(rows):
        sub = {r["policy"]: r for r in rows if _key(r) == k}
        d = sub.get("depth")
        if d is None:
            continue
        ds = _stable_steps(d)
        g = dict(scene=k[0], law=k[1], N=k[2], en=k[3], depth_verdict=d["verdict"], depth_dt_over_limit=d["dt_over_limit"],
                 depth_energy_drift=d["energy_drift"], depth_steps=ds if ds is not None else math.nan, oracle="–", oracle_steps=math.nan,
                 depth_over_oracle="–", gsts_over_depth="–", rayleigh02_over_depth="–")
        fixed = [r for p, r in sub.items() if p.startswith("fixed:") and _stable_steps(r) is not None]
        if fixed:
            best = min(fixed, key=lambda r: r["steps_to_rest"])
            g.update(oracle=best["policy"], oracle_steps=best["steps_to_rest"])
            if ds is not None:
                g["depth_over_oracle"] = f"{ds / best['steps_to_rest']:.2f}"
        if ds is not None:
            for col, pol in (("gsts_over_depth", "gsts"), ("rayleigh02_over_depth", "rayleigh:0.2")):
                r = sub.get(pol)
                if r is None or r["verdict"] != verdict.STABLE:
                    g[col] = "–" if r is None else r["verdict"]
                elif _stable_steps(r) is not None:
                    g[col] = f"{r['steps_to_rest'] / ds:.2f}"
                elif max_steps:
                    g[col] = f">{max_steps / ds:.2f}"
        out.append(g)
    return out


def _span(vals, fmt=".2f"):
    lo, hi = _range(vals)
    return f"{lo:{fmt}}–{hi:{fmt}}" if math.isfinite(lo) else "–"


def findings_goals(goals):
    """Sentences with numbers on the benchmark's goals for DepthTimeStepper from goal_rows."""
    if not goals:
        return []
    name = lambda g: f"{g['scene']} {g['law']} N={g['N']} en={g['en']:g}"
    num = lambda v: float(v) if isinstance(v, str) and v[:1].isdigit() else math.nan
    other = [f"{name(g)} " + verdict.describe(g["depth_verdict"], g["depth_energy_drift"], g["depth_dt_over_limit"])
             for g in goals if g["depth_verdict"] != verdict.STABLE]
    out = [f"DepthTimeStepper is stable on {len(goals) - len(other)} of {len(goals)} scenes"
           + (f" (otherwise: {'; '.join(other)})." if other else ".")]
    ratios = [g["depth_dt_over_limit"] for g in goals if g["depth_verdict"] == verdict.STABLE]
    out.append(f"Its final step / the settled scene's limit: {_span(ratios, '.3f')}, at least 0.85 on "
               f"{sum(1 for v in ratios if v >= 0.85)} of {len(ratios)}.")
    o = [num(g["depth_over_oracle"]) for g in goals]
    o = [v for v in o if math.isfinite(v)]
    out.append(f"Steps to rest / the oracle's (fewest of a stable fixed fraction): {_span(o)}, within 1.2 on "
               f"{sum(1 for v in o if v <= 1.2)} of {len(o)} scenes where both came to rest.")
    gs = [num(g["gsts_over_depth"]) for g in goals]
    gs = [v for v in gs if math.isfinite(v)]
    out.append(f"GSTS's steps / DepthTimeStepper's where both came to rest: {_span(gs)} (DepthTimeStepper needs "
               f"no more on {sum(1 for v in gs if v >= 1)} of {len(gs)}).")
    r2 = [(g, g["rayleigh02_over_depth"]) for g in goals if g["rayleigh02_over_depth"][:1] in tuple("0123456789>")]
    if r2:
        out.append("0.2 T_R's steps / DepthTimeStepper's: " + ", ".join(f"{name(g)} {v}" for g, v in r2) + ".")
    return out


def summarize(out, grid=None, wall=None, command=None):
    """Plots and summary.md from the CSVs found in `out`."""
    from . import plots
    s = report.Summary("Column benchmarks")
    head = []
    if command:
        head.append(f"Command: `scripts/yade-nsd -n -x {command}`")
    if wall is not None:
        head.append(f"wall time {report.fmt_seconds(wall)} on this machine ({os.cpu_count()} cores)")
    head.append(f"Protocol: py/yade_nsd/study/benchmarks.py (R = {R} m, nu = {NU}, rho = {RHO} kg/m^3, g = {G} m/s^2; "
                f"measured limits by growth of a kick of {KICK:g} x the smallest overlap over {GROWTH_STEPS} steps, "
                f"bisection to 1 %; rest = kinetic energy < {REST_FRACTION:g} x the energy put in, held; "
                f"NewtonIntegrator damping {SETTLE_DAMPING} in the policy runs).")
    s.parts.append("; ".join(head) + "\n")
    c1 = _read(out, "critical_1d")
    if c1:
        plots.critical_curves(c1, os.path.join(out, "critical_dt_1d.png"))
        cols = ("law", "N", "E", "en", "dt_limit", "dt_exact", "dt_depth", "dt_rayleigh", "dt_gsts", "dt_depthstepper")
        s.add("Critical step of the 1-D column", "Measured stability limit (points) beside the exact linearised limit, "
              "the depth criterion, the Rayleigh time and the steps of GSTS and DepthTimeStepper; one panel per E. "
              + " ".join(findings_critical(c1)), report.md_table(cols, c1), "critical_dt_1d.png")
    c2 = _read(out, "critical_2d")
    if c2:
        plots.critical_curves(c2, os.path.join(out, "critical_dt_2d.png"), x="layers", title="2-D hex column")
        cols = ("law", "layers", "width", "N", "E", "en", "dt_limit", "dt_exact", "dt_depth", "dt_rayleigh", "dt_gsts", "dt_depthstepper")
        s.add("Critical step of the 2-D hexagonal column", "The same measurements over the number of layers. "
              + " ".join(findings_critical(c2)), report.md_table(cols, c2), "critical_dt_2d.png")
    pr = _read(out, "policies")
    if pr:
        plots.policy_steps(pr, os.path.join(out, "policies.png"))
        cols = ("scene", "law", "N", "en", "policy", "dt_over_limit", "limit_kind", "steps_to_rest", "wall_s", "verdict",
                "energy_drift", "overlap_error")
        s.add("Policies compared", "Steps to rest from the same initial state per policy (x: unstable, diamond: "
              f"energy_gain, i.e. the energy balance above {100 * verdict.ENERGY_DRIFT_UNSTABLE:g} % of the energy put in "
              "with the final step at or below the limit and nothing growing without bound; unstable: a NaN, an "
              f"escaped body, energy created beyond {verdict.ENERGY_RUNAWAY:g} x the energy put in, or the balance "
              "above its allowance with the final step above the limit). dt_over_limit is the step at the end of "
              "the run over the limit of the settled scene. "
              + " ".join(findings_policies(pr)), report.md_table(cols, pr), "policies.png")
    if pr:
        goals = goal_rows(pr, max_steps=GRIDS[grid or "full"]["policy_max_steps"])
        s.add("DepthTimeStepper against the goals", "Per scene, DepthTimeStepper's verdict and final step / limit; "
              "its steps to rest over the oracle's (the fewest of a stable fixed fraction of the limit); GSTS's and "
              "0.2 T_R's steps over DepthTimeStepper's ('>x': stable but not at rest within the budget; a verdict: "
              "that policy was not stable). "
              + " ".join(findings_goals(goals)), report.md_table(GOAL_COLUMNS, goals))
    cm = _read(out, "criteria")
    if cm:
        plots.criteria_map(cm, c1 or [], os.path.join(out, "criteria_map.png"))
        stars = sorted({(r["E"], r["N_star"]) for r in cm})
        s.add("Criteria map", "dt_depth / T_R over (N, E) from the formulas; the depth criterion is the smaller beyond "
              "N*(E) = " + ", ".join(f"{n:.0f} at E={E:g} Pa" for E, n in stars) + "; points: the measured limits of the 1-D curves.",
              None, "criteria_map.png")
    s.write(os.path.join(out, "summary.md"))
