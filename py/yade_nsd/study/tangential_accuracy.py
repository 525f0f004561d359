# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""How many steps per collision the collision quantities other than the normal restitution need.

DepthTimeStepper.collisionTolerance sets the steps per (elastic Hertz) collision time t_c from an error model of
the realised normal restitution (pkg/nsd/kernels/CollisionErrorModel.hpp). This module measures, for binary collisions
of the NSD law at fixed steps dt = t_c/n over onset phases (accuracy.phases, as accuracy.phase_runs), the worst
phase's relative error of

* normal quantities: largest overlap and largest normal force (sampled at the steps, what a user reads; the
  parabola through the three samples around the peak in *_interp, the integration's own error), contact time
  (from the free flights before and after, as validation.run_impact), normal restitution e;
* tangential quantities (oblique impact): tangential restitution et of the centres' relative velocity, rebound
  spin omega' R / v_t (sphere 1; v_t the incoming tangential speed), and the contact point's rebound angle
  (error in degrees, and relative to the incidence angle in err_rebound); the spin's error also in units of its
  rigid-body rolling-off value (err_omega_roll: Case.rolling_spin), bounded where the spin itself vanishes;

against Hertz's solution (elastic head-on impacts) or a fine step of the same law (REF_STEPS steps per t_c, its
own error estimated from a run at half that: first order, the difference). Set-ups: Chung & Ooi's tests
(validation.py): test 1 (glass spheres, 20 m/s head on), test 2 (aluminium alloy sphere on the plane, 0.2 m/s),
test 3 (aluminium oxide on the plane, 3.9 m/s, damped), test 4 (the same, oblique at 3.9 m/s, mu = 0.092,
en = 0.98) and test 4's impact between two equal spheres.

Why the tangential quantities need more steps: the NSD law's tangential spring is Mindlin's k_s = k_so sqrt(d)
(k_so = 8 G_r sqrt(R_r)), proportional to the normal tangent stiffness k_n = 1.5 K_n sqrt(d) at every overlap:
kappa = k_s/k_n = 4 G_r/Y_r (= 2(1-nu)/(2-nu) for one material on a rigid plane, 0.870 at nu = 0.23). The
contact point's tangential motion moves the bodies' masses and turns them: its mass is m_t with 1/m_t =
sum(1/m_i + R_i^2/I_i) = (1 + m R^2/I)/m_r = 7/2 / m_r for solid spheres (I = 2/5 m R^2, any pair). So
omega_t^2 = (7/2) kappa omega_n^2 at every instant of the contact: the tangential mode turns sqrt(7/2 kappa) =
1.745 times faster than the normal one and, at n steps per t_c, is resolved like a normal contact at
n / sqrt(7/2 kappa) steps (inertia_factor scales I to test that: 1 + m R^2/I replaces 7/2).
"""
import math

import numpy as np

from .. import analytic, validate
from . import accuracy
from . import validation as V

MU = V.SETUPS[4]["mu"]
EN_OBLIQUE = V.TEST4_EN
XI = V.XI
ANGLES = (5, 10, 20, 30, 45, 60)
FREE_STEPS = accuracy.FREE_STEPS  # whole steps of free approach before the onset step
REF_STEPS = 80000  # steps per t_c of the fine-step references
NORMAL_QUANTITIES = ("max_overlap", "max_force", "contact_time", "e")
TANGENTIAL_QUANTITIES = ("et", "omega", "omega_roll", "rebound")
QUANTITIES = NORMAL_QUANTITIES + TANGENTIAL_QUANTITIES
EXTRA_QUANTITIES = ("max_overlap_interp", "max_force_interp")
TOLERANCES = (0.1, 0.01, 0.003, 0.001)
# steps per t_c of the sweeps: log grids (quick: ratio sqrt 2; full: 2^(1/4), 3 digits)
N_GRID = {"quick": (5, 7, 10, 14, 20, 28, 40, 56, 80, 113, 160, 226, 320, 452, 640, 905, 1280),
          "full": tuple(float(f"{5 * 2 ** (k / 4):.3g}") for k in range(45))}  # 5 ... 10240


class Case:
    """One binary collision: test (validation.MATERIALS/SETUPS: radius, speed, material), partner 'wall' or
    'sphere' (two equal spheres), incidence angle [deg] from the normal, restitution en, friction mu (None: the
    test's), inertia_factor (I = inertia_factor x 2/5 m R^2 for the moving sphere(s)), damping exponent xi (en
    realised at the normal approach speed)."""

    def __init__(self, test, partner=None, angle=0.0, en=1.0, mu=None, material=None, inertia_factor=1.0,
                 speed=None, xi=XI):
        self.test = test
        mats = V.MATERIALS[test]
        self.material = material or next(iter(mats))
        self.young, self.poisson, self.density = mats[self.material]
        s = V.SETUPS[test]
        self.radius = s["radius"]
        self.speed = validate.positive("speed", speed if speed is not None else s["speed"])
        self.partner = partner or s["partner"]
        if self.partner not in ("wall", "sphere"):
            raise ValueError(f"partner must be 'wall' or 'sphere', got {self.partner!r}")
        self.mu = s["mu"] if mu is None else mu
        self.angle = validate.in_range("angle", angle, -1e-12, 90.0, lo_open=False, hi_open=True)
        self.en = validate.in_range("en", en, 0.0, 1.0, hi_open=False)
        self.inertia_factor = validate.positive("inertia_factor", inertia_factor)
        self.xi = validate.in_range("xi", xi, 0.0, 1.0, lo_open=False, hi_open=False)
        th = math.radians(self.angle)
        self.vn, self.vt = self.speed * math.cos(th), self.speed * math.sin(th)

    @property
    def name(self):
        p = "plane" if self.partner == "wall" else "sphere"
        s = f"T{self.test} {p} en={self.en:g}"
        if self.angle > 0:
            s += f" {self.angle:g}deg"
        if self.inertia_factor != 1:
            s += f" I*{self.inertia_factor:g}"
        if self.xi != XI:
            s += f" xi={self.xi:g}"
        return s

    def mass(self):
        return analytic.sphere_mass(self.radius, self.density)

    def _wall_young(self):
        return V.WALL_STIFFNESS * self.young

    def kn_mr(self):
        if self.partner == "sphere":
            return analytic.sphere_pair_kn(self.radius, self.young, self.poisson), self.mass() / 2
        return analytic.floor_kn(self.radius, self.young, self.poisson, self._wall_young()), self.mass()

    def collision_time(self):
        """Elastic Hertz collision time at the normal approach speed (what the stepper's n counts)."""
        Kn, mr = self.kn_mr()
        return analytic.collision_time(Kn, mr, self.vn)

    def kappa(self):
        """k_s / k_n = k_so / (1.5 K_n) = 4 G_r / Y_r of the pair (Ip2_FrictMat_FrictMat_NSDPhys)."""
        E2, nu2 = (self.young, self.poisson) if self.partner == "sphere" else (self._wall_young(), self.poisson)
        G1, G2 = self.young / (2 * (1 + self.poisson)), E2 / (2 * (1 + nu2))
        Gr = 1 / ((2 - self.poisson) / G1 + (2 - nu2) / G2)
        Yr = analytic.effective_modulus(self.young, self.poisson, E2, nu2)
        return 4 * Gr / Yr

    def mass_ratio(self):
        """m_r / m_t = 1 + m R^2 / I (7/2 for solid spheres, either partner)."""
        return 1 + 2.5 / self.inertia_factor

    def frequency_ratio(self):
        """omega_t / omega_n = sqrt(kappa m_r/m_t), the same at every overlap."""
        return math.sqrt(self.kappa() * self.mass_ratio())

    def rolling_spin(self):
        """omega' R / v_t of sphere 1 when the contact point stops (the rigid-body rolling-off value): m_t R^2 / I
        (5/7 on the plane, 5/14 for two equal spheres); err_omega_roll is the spin's error in this unit, bounded
        where the spin itself tends to 0 (small angles: the tangential spring's oscillation nearly undoes it)."""
        m_r_over_m = 0.5 if self.partner == "sphere" else 1.0
        return m_r_over_m * 2.5 / (self.inertia_factor * self.mass_ratio())

    def sliding_threshold(self):
        """Incidence angle [deg] above which the rigid-body solution slides throughout: tan theta =
        (m_r/m_t) mu (1+e) (7/2 for solid spheres)."""
        return math.degrees(math.atan(self.mass_ratio() * self.mu * (1 + self.en)))

    def rigid_sliding(self):
        """Gross sliding's rigid-body (et, omega' R / v_t, contact point's rebound angle [deg]), for the angles above
        sliding_threshold(): the tangential impulse mu (1+e) m_r v_n; nan below it."""
        if self.angle <= self.sliding_threshold():
            return math.nan, math.nan, math.nan
        t = math.tan(math.radians(self.angle))
        q = self.mu * (1 + self.en)
        # sphere 1's spin: impulse x R / I over v_t; the pair's m_r = m/2, the plane's m_r = m
        m_over_mr = 2.0 if self.partner == "sphere" else 1.0
        w = q / t * 2.5 / self.inertia_factor / m_over_mr
        return 1 - q / t, w, math.degrees(math.atan((t - self.mass_ratio() * q) / self.en))

    def hertz(self):
        """Hertz's elastic values of a head-on impact (None otherwise)."""
        if self.en != 1.0 or self.angle != 0:
            return None
        Kn, mr = self.kn_mr()
        d = accuracy.peak_overlap(Kn, mr, self.vn)
        return {"max_overlap": d, "max_force": Kn * d ** 1.5, "contact_time": analytic.collision_time(Kn, mr, self.vn),
                "e": 1.0, "max_overlap_interp": d, "max_force_interp": Kn * d ** 1.5}


def build(case, dt, phase):
    """Reset O and set up the collision with the step dt, the contact reached after (FREE_STEPS + phase) dt of free
    flight (no gravity; the NSD law with xi = XI, en = case.en, friction atan(mu)). Sphere 1 (id 0) moves at
    (v_n, v_t, 0) towards the wall at x = 0 or towards sphere 2 at rest at the origin, touching it along x at that
    time. O.dt = dt. Returns the ids."""
    from yade import O, utils
    from .. import scenes
    validate.positive("dt", dt)
    validate.in_range("phase", phase, 0.0, 1.0, lo_open=False)
    O.reset()
    phi = math.atan(case.mu)
    mat = O.materials.append(scenes.Material(case.young, case.poisson, case.density, phi).frictmat("sphere"))
    R = case.radius
    t0 = (FREE_STEPS + phase) * dt
    if case.partner == "sphere":
        a = utils.sphere((-2 * R - case.vn * t0, -case.vt * t0, 0), R, material=mat)
        b = utils.sphere((0, 0, 0), R, material=mat)
        b.state.inertia = b.state.inertia * case.inertia_factor
    else:
        wmat = O.materials.append(scenes.Material(case.young, case.poisson, case.density, phi).frictmat(
            "plane", young=case._wall_young()))
        a = utils.sphere((-R - case.vn * t0, -case.vt * t0, 0), R, material=mat)
        b = utils.wall(0, axis=0, sense=-1, material=wmat)
    a.state.vel = (case.vn, case.vt, 0)
    a.state.inertia = a.state.inertia * case.inertia_factor
    ids = tuple(O.bodies.append([a, b]))
    ip2, law2 = scenes.nsd_functors(case.en, case.xi, vRef=case.vn)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    O.dt = dt
    return ids


def _peak(samples):
    """Largest sample and the vertex of the parabola through it and its neighbours (equal steps)."""
    k = int(np.argmax(samples))
    top = samples[k]
    if 0 < k < len(samples) - 1:
        a, b, c = samples[k - 1], samples[k], samples[k + 1]
        den = a - 2 * b + c
        if den < 0:
            return top, b - (a - c) ** 2 / (8 * den)
    return top, top


def run(case, n=None, phase=0.5, dt=None, max_steps=10**7):
    """One collision at n steps per case.collision_time() (or the step dt) and onset phase. Returns the measured
    quantities (QUANTITIES, EXTRA_QUANTITIES) with steps (contact steps), dt, rebound_deg and slip_fraction (the
    share of the contact's steps at which the shear force was at the Coulomb limit)."""
    from yade import O
    if dt is None:
        dt = case.collision_time() / validate.positive("n", n)
    ids = build(case, dt, phase)
    a, b = (O.bodies[i].state for i in ids)
    t0 = O.time
    ds, fs = [], []
    slips = 0
    started = False
    for _ in range(int(max_steps)):
        O.step()
        I = O.interactions[ids[0], ids[1]] if O.interactions.has(ids[0], ids[1]) else None
        if I is not None and I.isReal:
            started = True
            fn = I.phys.normalForce.norm()
            ds.append(I.geom.penetrationDepth)
            fs.append(fn)
            if fn > 0 and I.phys.shearForce.norm() >= case.mu * fn * (1 - 1e-9):
                slips += 1
        elif started:
            break
    else:
        raise RuntimeError(f"{case.name}: the contact did not end within {max_steps} steps")
    R = case.radius
    # relative motion of sphere 1 against its partner
    dp = a.pos - (b.pos if case.partner == "sphere" else b.pos * 0)
    dv = a.vel - (b.vel if case.partner == "sphere" else b.vel * 0)
    # the gap of the free flight after the contact: |dp| - 2R (pair) or -dp_x - R (plane); the time back to its zero
    if case.partner == "sphere":
        pa, pv = np.array(dp), np.array(dv)
        # |pa - pv s| = 2R for s >= 0 (pv points away): s^2 |pv|^2 - 2 s pa.pv + |pa|^2 - 4R^2 = 0
        A, B, C = pv @ pv, -2 * pa @ pv, pa @ pa - 4 * R * R
        s = (-B - math.sqrt(max(B * B - 4 * A * C, 0.0))) / (2 * A) if A > 0 else math.nan
        s = max(s, (-B + math.sqrt(max(B * B - 4 * A * C, 0.0))) / (2 * A)) if s < 0 else s
    else:
        s = (-dp[0] - R) / -dv[0] if dv[0] < 0 else math.nan
    t_exit = O.time - s
    t_entry = t0 + (FREE_STEPS + phase) * dt
    u1 = -dv[0]
    spin1 = -a.angVel[2]  # positive: rolling along +y with the contact at the +x side
    spin2 = -(b.angVel[2] if case.partner == "sphere" else 0.0)
    vt_cp = dv[1] - R * (spin1 + spin2)  # the contact point's relative tangential velocity after the contact
    rebound = math.degrees(math.atan2(vt_cp, u1))
    dmax, dint = _peak(ds)
    fmax, fint = _peak(fs)
    return {"dt": dt, "steps": len(ds), "e": u1 / case.vn, "contact_time": t_exit - t_entry,
            "max_overlap": dmax, "max_force": fmax, "max_overlap_interp": dint, "max_force_interp": fint,
            "et": dv[1] / case.vt if case.vt > 0 else math.nan,
            "omega": spin1 * R / case.vt if case.vt > 0 else math.nan,
            "rebound_deg": rebound if case.vt > 0 else math.nan,
            "slip_fraction": slips / len(ds) if case.vt > 0 and case.mu > 0 else math.nan}


def errors(case, r, ref):
    """Signed errors of run r against the reference dict ref: relative (r/ref - 1) but the rebound angle's,
    (r - ref) / the incidence angle (err_rebound) and in degrees (err_rebound_deg)."""
    out = {}
    for q in NORMAL_QUANTITIES + EXTRA_QUANTITIES + ("et", "omega"):
        out["err_" + q] = r[q] / ref[q] - 1 if q in ref and math.isfinite(r[q]) and math.isfinite(ref[q]) else math.nan
    out["err_omega_roll"] = (r["omega"] - ref["omega"]) / case.rolling_spin() if case.vt > 0 else math.nan
    d = r["rebound_deg"] - ref["rebound_deg"] if case.vt > 0 else math.nan
    out["err_rebound_deg"] = d
    out["err_rebound"] = d / case.angle if case.vt > 0 else math.nan
    return out


REFERENCE_COLUMNS = ("case", "test", "partner", "material", "angle", "en", "inertia_factor", "ref_steps", "source",
                     "steps", "e", "contact_time", "max_overlap", "max_force", "et", "omega", "rebound_deg",
                     "slip_fraction", "regime", "own_err_e", "own_err_contact_time", "own_err_max_overlap",
                     "own_err_et", "own_err_omega", "own_err_rebound_deg", "tc", "kappa", "frequency_ratio",
                     "sliding_threshold", "rigid_et", "rigid_omega", "rigid_rebound_deg")


def regime(slip_fraction):
    """From the share of the contact's steps at the Coulomb limit: 'sticking' (below 5 %), 'sliding' (at least
    95 %: the shear spring's few steps off the limit are at the contact's ends), 'micro-slip' between."""
    if slip_fraction < 0.05:
        return "sticking"
    return "sliding" if slip_fraction >= 0.95 else "micro-slip"


def reference(case, ref_steps=REF_STEPS):
    """The case's reference: Hertz (elastic head-on: source 'hertz') for the normal quantities it has, else the
    fine step ref_steps per t_c at phase 1/2, its own error (own_err_*) estimated as its difference from the run
    at ref_steps/2 (first-order convergence: the error of the finer one); regime from its slip fraction."""
    fine = run(case, ref_steps)
    half = run(case, ref_steps / 2)
    row = {"case": case.name, "test": case.test, "partner": case.partner, "material": case.material,
           "angle": case.angle, "en": case.en, "inertia_factor": case.inertia_factor, "ref_steps": ref_steps,
           "source": "fine", "tc": case.collision_time(), "kappa": case.kappa(),
           "frequency_ratio": case.frequency_ratio(), "sliding_threshold": case.sliding_threshold()}
    for q in ("steps", "e", "contact_time", "max_overlap", "max_force", "et", "omega", "rebound_deg",
              "slip_fraction"):
        row[q] = fine[q]
    for q in ("e", "contact_time", "max_overlap", "et", "omega"):
        row["own_err_" + q] = fine[q] / half[q] - 1 if math.isfinite(fine[q]) else math.nan
    row["own_err_rebound_deg"] = fine["rebound_deg"] - half["rebound_deg"]
    row["regime"] = regime(fine["slip_fraction"]) if case.vt > 0 else "normal"
    row["rigid_et"], row["rigid_omega"], row["rigid_rebound_deg"] = case.rigid_sliding()
    ref = dict(fine)
    h = case.hertz()
    if h:
        ref.update(h)
        row.update({k: h[k] for k in ("e", "contact_time", "max_overlap", "max_force")})
        row["source"] = "hertz"
    return row, ref


MEASURED = ("max_overlap", "max_force", "contact_time", "e", "et", "omega")
SWEEP_COLUMNS = ("case", "regime", "n", "phase", "steps", "dt", "slip_fraction") + MEASURED + (
    "rebound_deg",) + EXTRA_QUANTITIES + tuple("err_" + q for q in QUANTITIES + EXTRA_QUANTITIES) + (
    "err_rebound_deg",)


def sweep(case, ns, ref, regime_name, nphases=8, seed=1, progress=None):
    """Rows (SWEEP_COLUMNS) of the case at n steps per t_c for n in ns, nphases onset phases each."""
    rows = []
    for n in ns:
        for ph in accuracy.phases(nphases, seed):
            r = run(case, n, ph)
            row = {"case": case.name, "regime": regime_name, "n": float(n), "phase": ph, "steps": r["steps"],
                   "dt": r["dt"], "slip_fraction": r["slip_fraction"], "rebound_deg": r["rebound_deg"]}
            row.update({q: r[q] for q in MEASURED + EXTRA_QUANTITIES})
            row.update(errors(case, r, ref))
            rows.append(row)
    return rows


WORST_COLUMNS = ("case", "regime", "n") + tuple("err_" + q for q in QUANTITIES + EXTRA_QUANTITIES) + (
    "err_rebound_deg",)


def worst_rows(rows):
    """Per (case, n): the worst phase's |error| of each quantity."""
    out = []
    for key in dict.fromkeys((r["case"], r["n"]) for r in rows):
        sub = [r for r in rows if (r["case"], r["n"]) == key]
        w = {"case": key[0], "regime": sub[0]["regime"], "n": key[1]}
        for c in WORST_COLUMNS[3:]:
            vals = [abs(r[c]) for r in sub if math.isfinite(r[c])]
            w[c] = max(vals) if vals else math.nan
        out.append(w)
    return out


def steps_needed(worst, quantity, tol):
    """Smallest n of the sweep from which on (every larger n of it too) the worst phase's |error| is <= tol, from
    worst_rows of one case: inf if the sweep's largest n is not enough, nan if the quantity is not measured."""
    pts = sorted((w["n"], w["err_" + quantity]) for w in worst)
    pts = [p for p in pts if math.isfinite(p[1])]
    if not pts:
        return math.nan
    need = math.inf
    for n, e in reversed(pts):
        if e > tol:
            break
        need = n
    return need


def power_fit(worst, quantity, n_from=20.0):
    """err ~ A n^-p fitted (least squares in log-log) to the worst-phase errors at n >= n_from above 1e-7 (p, A)."""
    pts = [(w["n"], w["err_" + quantity]) for w in worst if w["n"] >= n_from and math.isfinite(w["err_" + quantity])
           and w["err_" + quantity] > 1e-7]
    if len(pts) < 3:
        return math.nan, math.nan
    p, A = accuracy.convergence_order([x[0] for x in pts], [x[1] for x in pts])
    return p, A


def stepper_rows(angles=ANGLES, configs=("nsd-default", "nsd-tol0.01"), refs=None, phases=V.PHASES):
    """Test 4 (aluminium oxide) under DepthTimeStepper as validation.run_config runs it (PHASES onset phases):
    per run the steps its contact lasted, tc / the mean step, and the errors against refs[angle] (reference()'s
    dicts of the plane case at that angle)."""
    rows = []
    for ang in angles:
        imp = V.Impact(4, en=EN_OBLIQUE, angle=ang)
        case = Case(4, "wall", ang, EN_OBLIQUE)
        ref = refs[ang]
        tc = case.collision_time()
        for c in configs:
            for r in V.run_config(imp, c, phases):
                rr = dict(r, rebound_deg=r["rebound"], max_overlap_interp=math.nan, max_force_interp=math.nan)
                err = errors(case, rr, ref)
                rows.append({"config": c, "angle": ang, "phase": r["phase"], "steps": r["steps"],
                             "n_effective": tc / (r["contact_time"] / r["steps"]), "dt_first": r["dt_first"],
                             **{k: err[k] for k in STEPPER_ERRORS}})
    return rows


STEPPER_ERRORS = tuple("err_" + q for q in QUANTITIES) + ("err_rebound_deg",)
STEPPER_COLUMNS = ("config", "angle", "phase", "steps", "n_effective", "dt_first") + STEPPER_ERRORS


# --- plots -----------------------------------------------------------------------------------------------------

LABELS = {"max_overlap": "largest overlap (sampled)", "max_force": "largest normal force (sampled)",
          "contact_time": "contact time", "e": "normal restitution e", "et": "tangential restitution et",
          "omega": "rebound spin omega' R/v_t",
          "omega_roll": "spin error / rolling-off spin", "rebound": "rebound angle (error / incidence angle)",
          "max_overlap_interp": "largest overlap (parabola)"}


def plot_errors(worst, path, tolerances=(0.01, 0.003, 0.001)):
    """Worst-phase |error| against n, one panel per quantity, one line per case."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    qs = QUANTITIES + ("max_overlap_interp",)
    fig, axes = plt.subplots(2, 4, figsize=(17, 8), sharex=True)
    qs = qs[:8]
    cases = list(dict.fromkeys(w["case"] for w in worst))
    cmap = plt.get_cmap("tab20")
    for ax, q in zip(axes.flat, qs):
        for k, c in enumerate(cases):
            sub = sorted((w["n"], w["err_" + q]) for w in worst if w["case"] == c)
            sub = [(n, max(e, 1e-8)) for n, e in sub if math.isfinite(e)]
            if not sub:
                continue
            ls = "-" if "deg" in c else "--"
            ax.loglog([s[0] for s in sub], [s[1] for s in sub], ls, color=cmap(k % 20), lw=1.2, label=c)
        for t in tolerances:
            ax.axhline(t, color="0.6", lw=0.7, ls=":")
        ax.set_title(LABELS[q], fontsize=10)
        ax.set_ylim(1e-7, 3)
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("steps per collision time n = t_c / dt")
    for ax in axes[:, 0]:
        ax.set_ylabel("worst onset phase |error|")
    fig.legend(*axes.flat[0].get_legend_handles_labels(), loc="center right", fontsize=7, frameon=False)
    fig.suptitle("NSD binary collisions at fixed steps: worst-phase error against steps per collision (T4: solid)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 0.87, 1))
    fig.savefig(path, dpi=80)
    plt.close(fig)


# --- the law's tangential update outside YADE: its time centring ------------------------------------------------

# An incremental Mindlin spring that takes the stiffness at the end of the increment,
#     F_s(t_k) = F_s(t_{k-1}) - k_s(d(t_k)) du_k,   du_k = v_cp(t_k - dt/2) dt,
# not at its middle, makes a first-order error ~ dk_s/dt dt/2 per step, of one sign while the contact loads and the
# other while it unloads, which does not cancel (the spring's force history differs): the worst-phase errors of et,
# omega' and the rebound angle then fall as 1/n below gross sliding, the same at every onset phase. The law takes
# the mean of the stiffness at the increment's two ends (the trapezoid). model_run replicates one sphere-plane impact of the law step by step (the normal force from the
# plugin's own kernels, _nsd_kernels.stepForce, with the onset and end shares; the shear increment at the arm R as
# ScGeom's avoidGranularRatcheting velocity, the torque at the contact point R - d as Ig2_Wall_Sphere_ScGeom places
# it; YADE's leapfrog order) with scheme 'trapezoid' (the law: k_s = the mean of the step's two ends,
# (k_s(d_{k-1}) + k_s(d_k))/2, the first from the NSDPhys.ks kept from the last step, 0 at a new contact) or 'end'
# (k_s(d_k), as YADE's Hertz-Mindlin takes it: first order).
SCHEMES = ("end", "trapezoid")  # plot_model draws them solid and dashed


def model_run(case, n, phase=0.5, scheme="trapezoid", max_steps=10**7):
    """One sphere-plane impact of `case` at n steps per t_c and onset phase, integrated outside YADE as the law and
    NewtonIntegrator do (scheme: SCHEMES). Returns e, et, omega, rebound_deg, steps, max_overlap and max_force
    (sampled at the contact's steps) and contact_time (from the free flights before and after), as run()."""
    import _nsd_kernels as K
    if case.partner != "wall":
        raise ValueError("model_run replicates the sphere-plane impact only")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    Kn, mr = case.kn_mr()
    kso = 1.5 * Kn * case.kappa()
    m, R, mu, xi = case.mass(), case.radius, case.mu, case.xi
    inertia = 0.4 * m * R * R * case.inertia_factor
    eta = K.etaForRestitution(case.en, xi, Kn, mr, case.vn) if case.en < 1 else 0.0  # the Ip2's vRef: the speed
    dt = case.collision_time() / validate.positive("n", n)
    x = -R - (FREE_STEPS + phase) * case.vn * dt  # the centre; the plane at x = 0
    vx, vy, wz = case.vn, case.vt, 0.0  # velocities at the half step before the coming force evaluation
    fs = ks_prev = 0.0
    started, steps, moves = False, 0, 0
    ds, fns = [], []
    for _ in range(int(max_steps)):
        d = x + R
        if not started and d > 0:
            started, fresh = True, True
        if started:
            if d <= 0 and not K.stepShare(d, vx, dt, xi, fresh)[0]:
                break
            steps += 1
            fn = K.stepForce(d, vx, dt, Kn, eta, xi, fresh)[0]
            ds.append(d)
            fns.append(fn)
            ks_now = kso * math.sqrt(d) if d > 0 else 0.0
            ks = ks_now if scheme == "end" else 0.5 * (ks_now + ks_prev)
            fs -= ks * (vy + wz * R) * dt  # the contact point's slip over the step (arm R: ScGeom's incident velocity)
            if abs(fs) > mu * fn:
                fs = math.copysign(mu * fn, fs)
            ks_prev = ks_now
            fresh = False
            vx -= fn / m * dt
            vy += fs / m * dt
            wz += (R - max(d, 0.0)) * fs / inertia * dt  # torque at the contact point, R - d from the centre
        x += vx * dt
        moves += 1
    else:
        raise RuntimeError(f"{case.name}: the model's contact did not end within {max_steps} steps")
    spin = -wz
    # the free flights: in at vn from (FREE_STEPS + phase) dt away, out at -vx from the gap now
    t_exit = moves * dt - (-(x + R)) / -vx if vx < 0 else math.nan
    return {"e": -vx / case.vn, "et": vy / case.vt if case.vt > 0 else math.nan,
            "omega": spin * R / case.vt if case.vt > 0 else math.nan,
            "rebound_deg": math.degrees(math.atan2(vy - spin * R, -vx)) if case.vt > 0 else math.nan, "steps": steps,
            "max_overlap": max(ds), "max_force": max(fns), "contact_time": t_exit - (FREE_STEPS + phase) * dt}


MODEL_COLUMNS = ("case", "scheme", "n", "err_e", "err_et", "err_omega", "err_omega_roll", "err_rebound",
                 "err_rebound_deg")


def model_rows(case, ns, nphases=8, seed=1, ref_steps=REF_STEPS, schemes=SCHEMES):
    """Worst-phase |errors| (MODEL_COLUMNS) of model_run per scheme and n against the same scheme at ref_steps."""
    rows = []
    for sch in schemes:
        ref = model_run(case, ref_steps, 0.5, sch)
        for n in ns:
            errs = []
            for ph in accuracy.phases(nphases, seed):
                r = model_run(case, n, ph, sch)
                errs.append({"err_e": r["e"] / ref["e"] - 1, "err_et": r["et"] / ref["et"] - 1,
                             "err_omega": r["omega"] / ref["omega"] - 1,
                             "err_omega_roll": (r["omega"] - ref["omega"]) / case.rolling_spin(),
                             "err_rebound_deg": r["rebound_deg"] - ref["rebound_deg"]})
            row = {"case": case.name, "scheme": sch, "n": float(n)}
            for c in ("err_e", "err_et", "err_omega", "err_omega_roll", "err_rebound_deg"):
                row[c] = max(abs(e[c]) for e in errs)
            row["err_rebound"] = row["err_rebound_deg"] / case.angle
            rows.append(row)
    return rows


def plot_model(rows, path):
    """model_rows: worst-phase |error| of et, omega', the spin in rolling-off units and the rebound angle against
    n, one colour per case, the end-of-step stiffness solid and the law's trapezoid dashed (the legend beside the
    panels)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    fig, axes = plt.subplots(1, 4, figsize=(19, 4.6), sharex=True)
    cases = list(dict.fromkeys(r["case"] for r in rows))
    cmap = plt.get_cmap("tab20")
    for ax, q in zip(axes, ("et", "omega", "omega_roll", "rebound")):
        for k, c in enumerate(cases):
            for sch, ls in zip(SCHEMES, ("-", "--")):
                sub = sorted((r["n"], max(r["err_" + q], 1e-9)) for r in rows if r["case"] == c and r["scheme"] == sch)
                ax.loglog([s[0] for s in sub], [s[1] for s in sub], ls, color=cmap(k % 20), lw=1.1)
        for t in (0.01, 0.001):
            ax.axhline(t, color="0.6", lw=0.7, ls=":")
        ax.set_title(LABELS[q], fontsize=10)
        ax.set_xlabel("steps per collision time n")
        ax.set_ylim(1e-8, 3)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("worst onset phase |error|")
    handles = [Line2D([], [], color=cmap(k % 20), lw=1.5) for k in range(len(cases))]
    handles += [Line2D([], [], color="k", ls=ls) for ls in ("-", "--")]
    labels = [c.replace("T4 plane en=0.98 ", "") for c in cases] + ["k_s at the step's end (Hertz-Mindlin's)", "trapezoid (the law)"]
    fig.legend(handles, labels, loc="center right", fontsize=7, frameon=False)
    fig.suptitle("Tangential update on the plane (T4, en = 0.98, mu = 0.092): k_s at the step's end (solid) and "
                 "the law's time-centred trapezoid (dashed)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 0.88, 1))
    fig.savefig(path, dpi=80)
    plt.close(fig)


def compact_table(needed, quantities, tolerances=TOLERANCES, key="case"):
    """A markdown table from rows of steps needed (n_<tol> columns): one row per case (or `key`), one column per
    quantity, each cell the n for every tolerance, 'a / b / c / d' ('>M': not within the sweep's largest n M)."""
    def cell(v):
        if isinstance(v, float) and math.isinf(v):
            return ">max"
        return "–" if not (isinstance(v, (int, float)) and math.isfinite(v)) else f"{v:.5g}"
    keys = list(dict.fromkeys(r[key] for r in needed))
    lines = ["| " + key + " | " + " | ".join(quantities) + " |", "|---|" + "---|" * len(quantities)]
    for k in keys:
        cells = []
        for q in quantities:
            r = [x for x in needed if x[key] == k and x["quantity"] == q]
            cells.append(" / ".join(cell(r[0][f"n_{t:g}"]) for t in tolerances) if r else "–")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
