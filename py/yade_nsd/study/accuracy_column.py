# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time, the loaded 1-D column: a settled column's overlaps, and the arrival
of a small velocity pulse at the bottom. Rows of cost.COST_COLUMNS (cost.py); the scene is that of the
benchmark suite (benchmarks.py: R = 0.5 mm, nu = 0.3, rho = 2500 kg/m^3, g = 9.81 m/s^2, NSD law, floor of
the particles' material seen as a flat wall), Young's modulus E = 1e7 Pa.

settled_column: the column starts with its spheres just touching and settles under the policy's step, with
NewtonIntegrator damping SETTLE_DAMPING, until it is in equilibrium to the tolerance `tol` (settled()).
Error: max over the contacts of |overlap - (i m g / Kn)^(2/3)| / (i m g / Kn)^(2/3) (physics.md sec. 6; i
counted from the top, the floor contact i = N with the floor's Kn). A static state of the discrete
equations is the static state of the continuous ones whatever the step, so the error is the settling
tolerance's, (2/3) tol at most, at any stable step: the cheapest stable step wins.

pulse: the column at its analytic static overlaps (at rest, exact), the top sphere given a downward speed
v0 small enough for the contacts to stay linear (PULSE_AMPLITUDE), the floor force recorded. Arrival: the
first time the floor force rises by ARRIVAL_FRACTION of its largest rise within the window (interpolated
between steps). Predicted by the long-wave speed of the Hertz chain and compared with a converged reference
(the same run at REFERENCE_FRACTION of the limit): the cost rows' error is the latter, the step's own error;
the continuum model's error is in pulse_detail rows.
"""
import math
import time

import numpy as np

from .. import analytic, policies, verdict
from . import benchmarks, cost

E = 1e7
EN_SETTLED = 0.5
SETTLE_DAMPING = 0.1   # NewtonIntegrator damping while settling: lowers the limit by at most 1/sqrt(1.1) = 0.953
SETTLE_TOL = 1e-4      # equilibrium: every sphere's static force imbalance below SETTLE_TOL x its weight
PULSE_AMPLITUDE = 1e-2  # v0 = PULSE_AMPLITUDE g sqrt(m/k_1): the pulse's force ~ 1 % of the top contact's load
ARRIVAL_FRACTION = 0.5
PULSE_WINDOW = 1.6     # run for PULSE_WINDOW x the predicted travel time (the reflection is back at ~3x)
REFERENCE_FRACTION = 0.005
CHUNK = 200

GRIDS = {
    "quick": dict(settled_N=(20,), pulse_N=(30,), fractions=(1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.03, 0.01),
                  policies=("depth", "gsts", "rayleigh:0.2", "depthtol:0.01")),
    "full": dict(settled_N=(20, 100), pulse_N=(30, 100, 300), fractions=(1.0, 0.95, 0.9, 0.7, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01),
                 policies=None),  # None: policies.STANDARD + policies.TOLERANCES
}
PULSE_DETAIL_COLUMNS = ("case", "policy", "dt_over_limit", "t_arrival", "t_chain", "t_linear", "t_reference",
                        "error_chain", "error_linear", "error_reference")


def _say(r):
    print(f"    {r['policy']:14s} dt/limit {r['dt_over_limit']:.3f}  steps {r['steps']}  error {r['error']:.3g}  "
          f"CPU s/sim s {r['cpu_per_sim_s']:.3g}  {'stable' if r['stable'] else 'unstable'}", flush=True)


def grid_policies(grid):
    p = GRIDS[grid]["policies"]
    return list(p) if p is not None else list(policies.STANDARD) + list(policies.TOLERANCES)


def column_constants(N, E=E):
    """(m, Kn, Kn_floor) of the column (benchmarks' material)."""
    R = benchmarks.R
    return (analytic.sphere_mass(R, benchmarks.RHO), analytic.sphere_pair_kn(R, E, benchmarks.NU),
            analytic.floor_kn(R, E, benchmarks.NU))


def static_stiffnesses(N, E=E):
    """Tangent stiffnesses k_i = 1.5 Kn^(2/3) (i m g)^(1/3) of the static column's contacts, top (i = 1) first,
    the floor contact (i = N) with the floor's Kn (physics.md sec. 6)."""
    m, Kn, Kf = column_constants(N, E)
    kn = np.full(N, Kn)
    kn[-1] = Kf
    i = np.arange(1, N + 1, dtype=float)
    return 1.5 * kn ** (2 / 3) * (i * m * benchmarks.G) ** (1 / 3)


# --- settled column --------------------------------------------------------------------------------------

def static_residual(ids):
    """Largest static force imbalance of the column's spheres over their weight: per sphere, |contact force
    + weight| plus the contacts' viscous forces cn |relative normal speed| (NSDPhys.cn), a bound of the
    imbalance of the elastic forces, which depend on the overlaps only."""
    from yade import O
    worst = 0.0
    for i in ids:
        b = O.bodies[i]
        w = b.state.mass * benchmarks.G
        r = abs(O.forces.f(i)[2] - w)
        for I in O.interactions.withBody(i):
            if I.isReal:
                other = O.bodies[I.id2 if I.id1 == i else I.id1]
                r += float(getattr(I.phys, "cn", 0.0)) * abs((b.state.vel - other.state.vel).dot(I.geom.normal))
        worst = max(worst, r / w)
    return worst


def settled(N, policy, limit, tol=SETTLE_TOL, en=EN_SETTLED, max_sim_time=None, chunk=CHUNK):
    """Settle a column of N spheres from just touching under `policy` (a name; fixed:F = F x limit) with
    NewtonIntegrator damping SETTLE_DAMPING until static_residual() < tol. Stability by the energy balance
    (verdict.EnergyWatch, drift above ENERGY_DRIFT_UNSTABLE at 3 checks in a row: energy created) and NaN.
    Returns a dict of settled (bool), stable, steps, sim_time, cpu (process_time of O.run only), dt (mean),
    error (the overlaps' against the analytic ones, NaN if a contact is open)."""
    from yade import O
    spec = benchmarks.SceneSpec("column_1d", "nsd", en, N=N, E=E)
    ids = spec.build(damping=SETTLE_DAMPING)
    policies.parse(policy).install(reference_dt=limit)
    watch = verdict.EnergyWatch()
    max_sim_time = max_sim_time or 2000 * limit * N
    cpu, over, stable, ok = 0.0, 0, True, False
    t0, n0 = O.time, O.iter
    while O.time - t0 < max_sim_time:
        c0 = time.process_time()
        # checks at the same simulated interval whatever the step (O.run(n, True) waits by polling: few calls)
        O.run(max(chunk, int(chunk * limit / O.dt)), True)
        cpu += time.process_time() - c0
        drift = watch.check()
        over = over + 1 if drift > verdict.ENERGY_DRIFT_UNSTABLE else 0
        if over >= 3 or not math.isfinite(drift) or not math.isfinite(verdict.kinetic_energy()):
            stable = False
            break
        if static_residual(ids) < tol:
            ok = True
            break
    steps, sim = O.iter - n0, O.time - t0
    err = spec.overlap_error() if ok else math.nan
    return {"settled": ok, "stable": stable, "steps": steps, "sim_time": sim, "cpu": cpu, "dt": sim / steps,
            "error": err}


def column_limit(N, en):
    """The exact leapfrog limit (stability.scene_critical_dt, contact damping included) of the static column
    of N spheres at its analytic overlaps, at rest, without NewtonIntegrator damping."""
    from yade import O
    from .. import stability
    benchmarks.static_column("nsd", N, E, en, slot="accuracy.column")
    return stability.scene_critical_dt(O)


def settled_column_cost_rows(grid="quick", progress=None):
    """The settled-column problem: per N of the grid, the column settled at the fixed fractions of its exact
    limit and under each policy; error at the settling tolerance's level wherever the run is stable."""
    g = GRIDS[grid]
    rows = []
    for N in g["settled_N"]:
        if progress:
            progress.start(f"settled_column N={N}")
        limit = column_limit(N, EN_SETTLED)
        for pol in [f"fixed:{F:g}" for F in g["fractions"]] + grid_policies(grid):
            r = settled(N, pol, limit)
            rows.append(cost.row("settled_column", f"N{N}", policies.parse(pol).name, r["dt"], limit, r["steps"],
                                 r["sim_time"], r["cpu"], r["error"] if r["settled"] else math.nan,
                                 "max |overlap-analytic|/analytic", r["stable"] and r["settled"]))
            if progress:
                _say(rows[-1])
        if progress:
            progress.done()
    return rows


# --- pulse -----------------------------------------------------------------------------------------------

def chain_time(N, E=E):
    """Travel time of a long wave from the top to the floor predicted by the Hertz chain: sum over the N
    contacts of d/c_i with c_i = d sqrt(k_i/m), i.e. sum sqrt(m/k_i). Why: a chain of masses m and springs k
    at spacing d is, for wavelengths >> d, the continuum m/d x_tt = k d x_zz, whose wave speed is
    d sqrt(k/m); with k varying slowly along the chain each contact is crossed in d/c_i. The front of a
    discrete chain kicked at one end is dispersive (Bessel functions J_2n(2 omega t), an Airy front of width
    ~ n^(1/3)): its half-rise comes early by a relative amount ~ (2N)^(-2/3), at most about 0.25 (2N)^(-2/3)
    for a uniform chain (1.6 % at N = 30); measured in the loaded column (whose stiffness varies fast near
    the top, k_i ~ i^(1/3)): 0.72 %, 0.31 %, 0.17 % at N = 30, 100, 300, i.e. 0.11 (2N)^(-2/3)
    (docs/accuracy.md)."""
    m, _, _ = column_constants(N, E)
    return float(np.sum(np.sqrt(m / static_stiffnesses(N, E))))


def first_crossing(ts, fs, fraction=ARRIVAL_FRACTION):
    """First time at which fs rises to `fraction` of its largest value, linearly interpolated."""
    ts, fs = np.asarray(ts, float), np.asarray(fs, float)
    level = fraction * fs.max()
    k = int(np.argmax(fs >= level))
    if k == 0:
        return float(ts[0])
    return float(ts[k - 1] + (level - fs[k - 1]) * (ts[k] - ts[k - 1]) / (fs[k] - fs[k - 1]))


def linear_chain_arrival(N, E=E, samples=20000):
    """The arrival in the linearised chain about the static state (stability.column_matrices with the static
    stiffnesses, undamped), solved by its modes: independent of the integrator and of the step, it
    separates the continuum model's error (dispersion) from the nonlinearity of the pulse."""
    from .. import stability
    m, _, _ = column_constants(N, E)
    k = static_stiffnesses(N, E)
    M, K, _ = stability.column_matrices(N, m, k, sparse=False)
    w2, V = np.linalg.eigh(K / m)
    w = np.sqrt(w2)
    v0 = np.zeros(N)
    v0[0] = -1.0  # a unit downward speed of the top sphere: linear, so the scale does not matter
    a = V.T @ v0 / w  # x(t) = V (a sin(w t))
    ts = np.linspace(0.0, PULSE_WINDOW * chain_time(N, E), samples)
    xN = (V[-1, :] * a) @ np.sin(np.outer(w, ts))  # displacement of the bottom sphere
    return first_crossing(ts, -k[-1] * xN)  # the floor force rises as the bottom sphere moves down


def pulse_run(N, policy, limit, en=1.0, window=None):
    """The pulse in the static column of N spheres under `policy` (fixed:F = F x limit): (arrival time, steps,
    simulated time, cpu of the steps, stable). Stable: the kinetic energy at the end at most GROWTH_UNSTABLE x
    the kick's (verdict.py: a stable run keeps it near the kick's, an unstable mode grows without bound)."""
    from yade import O
    ids = benchmarks.static_column("nsd", N, E, en, slot="accuracy.pulse")
    m, _, _ = column_constants(N, E)
    k1 = static_stiffnesses(N, E)[0]
    v0 = PULSE_AMPLITUDE * benchmarks.G * math.sqrt(m / k1)
    f0 = -O.forces.f(0)[2]  # the static floor force (forces of the preparation step)
    top = O.bodies[ids[-1]]
    top.state.vel = (0, 0, -v0)
    policies.parse(policy).install(reference_dt=limit)
    window = window or PULSE_WINDOW * chain_time(N, E)
    t0, n0 = O.time, O.iter
    ts, fs, cpu = [], [], 0.0
    while O.time - t0 < window:
        c0 = time.process_time()
        O.step()
        cpu += time.process_time() - c0
        ts.append(O.time - O.dt - t0)  # the forces of a step are those of the positions at its start
        fs.append(-O.forces.f(0)[2] - f0)
        if not math.isfinite(fs[-1]):
            break
    k0 = 0.5 * m * v0 ** 2
    # growth as verdict.Perturbation judges it: the kinetic energy against the kick's
    stable = all(map(math.isfinite, fs)) and verdict.kinetic_energy() <= verdict.GROWTH_UNSTABLE * k0
    t_arr = first_crossing(ts, fs) if stable else math.nan
    return {"t_arrival": t_arr, "steps": O.iter - n0, "sim_time": O.time - t0, "cpu": cpu, "stable": stable}


def pulse_cost_rows(grid="quick", progress=None, detail=None):
    """The pulse problem: per N of the grid, the arrival at the fixed fractions of the exact (undamped: the
    chain is elastic, en = 1) limit and under each policy; error against the run at REFERENCE_FRACTION of
    the limit. detail: a list receiving PULSE_DETAIL_COLUMNS rows (errors against the chain's continuum
    prediction chain_time and the linearised chain's exact arrival too)."""
    g = GRIDS[grid]
    rows = []
    for N in g["pulse_N"]:
        if progress:
            progress.start(f"pulse N={N}")
        limit = column_limit(N, 1.0)
        ref = pulse_run(N, f"fixed:{REFERENCE_FRACTION:g}", limit)["t_arrival"]
        t_chain, t_lin = chain_time(N), linear_chain_arrival(N)
        for pol in [f"fixed:{F:g}" for F in g["fractions"]] + grid_policies(grid):
            r = pulse_run(N, pol, limit)
            name = policies.parse(pol).name
            err = abs(r["t_arrival"] - ref) / ref
            rows.append(cost.row("pulse", f"N{N}", name, r["sim_time"] / r["steps"], limit, r["steps"], r["sim_time"],
                                 r["cpu"], err, "|t_arrival-t_ref|/t_ref", r["stable"]))
            if progress:
                _say(rows[-1])
            if detail is not None:
                detail.append({"case": f"N{N}", "policy": name, "dt_over_limit": rows[-1]["dt_over_limit"],
                               "t_arrival": r["t_arrival"], "t_chain": t_chain, "t_linear": t_lin, "t_reference": ref,
                               "error_chain": abs(r["t_arrival"] - t_chain) / t_chain,
                               "error_linear": abs(r["t_arrival"] - t_lin) / t_lin, "error_reference": err})
        if progress:
            progress.done()
    return rows


settled_column_cost_rows.cases = lambda grid: len(GRIDS[grid]["settled_N"])
pulse_cost_rows.cases = lambda grid: len(GRIDS[grid]["pulse_N"])
