# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The error model of every quantity of a binary collision: DepthTimeStepper.collisionQuantities = 'all'.

collisionTolerance alone resolves each collision for its normal restitution e (accuracy.fit_error_model). With
collisionQuantities = 'all' the stepper takes the larger of two more needs, both tables of the worst-phase
error against the steps per collision time n = t_c/dt, generated here into
pkg/nsd/kernels/CollisionQuantityModelTable.hpp (read by CollisionQuantityModel.hpp):

* normal: the largest of the errors of e, the largest overlap and the largest normal force (sampled at the steps,
  as a user reads them) and the contact time (from the free flights before and after), relative, per node
  (en, xi) of the restitution model (accuracy.FIT_ENS, FIT_XIS, the same n grid FIT_NS);
* tangential: the largest of the errors of et (relative), of the rebound spin omega' R/v_t in units of its
  rigid-body rolling-off value (tangential_accuracy.Case.rolling_spin) and of the contact point's rebound angle
  relative to the incidence angle, per node of the stick parameter psi = kappa tan(theta)/mu (kappa = k_s/k_n
  = 4 G_r/Y_r). Below psi = 1 the shear spring's force over the normal force, kappa tan(theta) early in the
  contact, stays below mu: it sticks at the onset and micro-slips at the end, the costliest regime (the spin
  nearly undone by the spring's oscillation); above it it slips at the onset, then micro-slips; from about
  psi = kappa (m_r/m_t) (1+e) on (6.0 at kappa = 0.870, 5.6 at 0.802; 32.5 deg) the sphere slides throughout and the shear spring no
  longer matters.

Both are measured with tangential_accuracy.model_run, the law replicated outside YADE step by step (the normal
force from the plugin's kernels, the shear spring time-centred as the law; tests/test_tangential_accuracy.py
checks it against the law to rounding), on Chung & Ooi's test 3 and 4 set-ups (aluminium oxide on the plane,
3.9 m/s; the dimensionless collision is the same for every Hertz pair at a given en and xi, and for the plane and
two equal spheres at a given psi), against Hertz (elastic) or the same replay at REF_STEPS steps per t_c. The
tangential table is measured for test 4: en = 0.98, xi = 1/4, mu = 0.092, solid spheres (m_r/m_t = 2/7), both
its materials (kappa = 0.870 and 0.802: the envelope over them).

The check (check_rows, scripts/study/quantity_model.py --check-model) runs the replay at the model's own n (with
its margin) for other onset phases and points between the nodes: its largest error over the tolerance sets
QUANTITY_MARGIN in CollisionQuantityModel.hpp.
"""
import math
import random

from . import accuracy
from . import tangential_accuracy as T
from . import validation as V

NORMAL = ("max_overlap", "max_force", "contact_time", "e")
TANGENTIAL = ("et", "omega_roll", "rebound")
# the stick parameter's nodes: dense where the need changes fast (below 0.25, where the rebound angle over a small
# incidence angle is the quantity; psi = 1; 2-4.5, where it halves; 4.5-5.5, where the micro-slip at the end gives
# way to sliding), to beyond gross sliding (6.0 at kappa = 0.87)
PSI_NODES = (0.05, 0.1, 0.15, 0.2, 0.25, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0, 1.025, 1.05, 1.075, 1.1, 1.2, 1.35, 1.5,
             1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.25, 4.5, 4.75, 5.0, 5.25, 5.5, 5.75, 6.0, 6.5,
             7.0, 8.0)
PHASES = 24  # as the restitution model's fit
# the tangential table's materials: test 4's, whose stiffness ratios kappa = 0.870 and 0.802 (Poisson's ratios
# 0.23 and 0.33) move the regime boundaries in psi; each node is the envelope over both
TANGENTIAL_MATERIALS = tuple(V.MATERIALS[4])
SWEEP_COLUMNS = ("kind", "en", "xi", "psi", "kappa", "angle", "steps_per_contact") + tuple(
    "err_" + q for q in NORMAL + TANGENTIAL) + ("e_err_worst",)


def normal_case(en, xi):
    """The head-on node (en, xi): test 3's sphere on the plane, frictionless."""
    return T.Case(3, "wall", 0.0, en, xi=xi)


def tangential_case(psi, material=None):
    """The oblique node psi: test 4 on the plane at tan(theta) = psi mu/kappa (material: a name of
    validation.MATERIALS[4], which sets kappa; None: the first, kappa = 0.870)."""
    c = T.Case(4, "wall", 10.0, T.EN_OBLIQUE, material=material)
    return T.Case(4, "wall", math.degrees(math.atan(psi * c.mu / c.kappa())), T.EN_OBLIQUE, material=material)


def reference(case, ref_steps=T.REF_STEPS):
    """The replay at ref_steps steps per t_c (phase 1/2); Hertz's peaks and contact time where it is elastic head on."""
    ref = T.model_run(case, ref_steps, 0.5)
    h = case.hertz()
    if h:
        ref.update({q: h[q] for q in ("max_overlap", "max_force", "contact_time", "e")})
    return ref


def errors(case, r, ref):
    """|errors| of the replay r against ref on the model's scales (the normal ones relative; et relative, the spin in
    rolling-off units, the rebound angle over the incidence angle)."""
    out = {"err_" + q: abs(r[q] / ref[q] - 1) for q in NORMAL}
    if case.vt > 0:
        out["err_et"] = abs(r["et"] / ref["et"] - 1)
        out["err_omega_roll"] = abs(r["omega"] - ref["omega"]) / case.rolling_spin()
        out["err_rebound"] = abs(r["rebound_deg"] - ref["rebound_deg"]) / case.angle
    else:
        out.update({"err_" + q: math.nan for q in TANGENTIAL})
    return out


def worst(case, n, ref, nphases=PHASES, seed=1, quantities=NORMAL):
    """Worst-phase |errors| of the case at n steps per t_c (accuracy.phases(nphases, seed)), and in e_err_worst the
    largest of `quantities`' (the name accuracy.fit_error_model reads)."""
    w = {}
    for ph in accuracy.phases(nphases, seed):
        for k, v in errors(case, T.model_run(case, n, ph), ref).items():
            w[k] = max(w.get(k, 0.0), v) if math.isfinite(v) else math.nan
    w["e_err_worst"] = max(w["err_" + q] for q in quantities)
    return w


SWEEP_DIGITS = 4  # significant digits of the sweep's errors, those of the generated table: the stored sweep refits it


def rounded(v, digits=SWEEP_DIGITS):
    return float(f"{v:.{digits}g}") if math.isfinite(v) else v


def sweep(case, kind, quantities, ns=accuracy.FIT_NS, nphases=PHASES, progress=None):
    """Rows (SWEEP_COLUMNS) of one node over ns until accuracy.FIT_BELOW_RUN consecutive n are below
    accuracy.FIT_SMALLEST_ERROR (its tail law beyond); the errors rounded to SWEEP_DIGITS."""
    ref = reference(case)
    oblique = case.vt > 0
    psi = case.kappa() * math.tan(math.radians(case.angle)) / case.mu if oblique else math.nan
    kappa = round(case.kappa(), 6) if oblique else math.nan
    rows, below = [], 0
    for n in ns:
        w = {k: rounded(v) for k, v in worst(case, n, ref, nphases, quantities=quantities).items()}
        rows.append({"kind": kind, "en": case.en, "xi": case.xi, "psi": round(psi, 6), "kappa": kappa, "angle": case.angle,
                     "steps_per_contact": float(n), **w})
        below = below + 1 if w["e_err_worst"] < accuracy.FIT_SMALLEST_ERROR else 0
        if below >= accuracy.FIT_BELOW_RUN:
            break
    return rows


def normal_rows(ens=accuracy.FIT_ENS, xis=accuracy.FIT_XIS, ns=accuracy.FIT_NS, nphases=PHASES, progress=None):
    rows = []
    for en in ens:
        for xi in xis:
            if progress:
                progress.start(f"normal en={en:g} xi={xi:g}")
            rows += sweep(normal_case(en, xi), "normal", NORMAL, ns, nphases)
            if progress:
                progress.done()
    return rows


def psi_samples(psis=PSI_NODES):
    """The nodes and the midpoints between them: the tangential error is jagged in psi as well as in n (a slip
    transition crosses a step boundary), so each node's table is the envelope over the samples around it (fit)."""
    mids = [round((a + b) / 2, 6) for a, b in zip(psis[:-1], psis[1:])]
    return tuple(sorted(set(psis) | set(mids)))


def tangential_rows(psis=PSI_NODES, ns=accuracy.FIT_NS, nphases=PHASES, progress=None, materials=TANGENTIAL_MATERIALS):
    rows = []
    for m in materials:
        for psi in psi_samples(psis):
            if progress:
                progress.start(f"tangential {m} psi={psi:g}")
            rows += sweep(tangential_case(psi, m), "tangential", TANGENTIAL, ns, nphases)
            if progress:
                progress.done()
    return rows


def psi_envelope(rows, psis=PSI_NODES):
    """Per node psi_i and n: the largest e_err_worst of the samples in [m_(i-1), m_i] (every material's), m the
    midpoints between the nodes (psi_samples), so that the interpolation between two nodes covers every sample between them: at the
    midpoint both nodes' n are at least its own, at the nodes their own."""
    mids = [(a + b) / 2 for a, b in zip(psis[:-1], psis[1:])]
    out = []
    for i, p in enumerate(psis):
        lo, hi = mids[i - 1] if i > 0 else p, mids[i] if i + 1 < len(psis) else p
        near = [r for r in rows if lo - 1e-6 <= r["psi"] <= hi + 1e-6]
        for n in sorted({r["steps_per_contact"] for r in near}):
            out.append({"psi": p, "steps_per_contact": n,
                        "e_err_worst": max(r["e_err_worst"] for r in near if r["steps_per_contact"] == n)})
    return out


def fit(rows):
    """(normal table, normal tails, tangential table, tangential tails): accuracy.fit_error_model of each kind, the
    tangential one over psi_envelope."""
    nt, ntails = accuracy.fit_error_model([r for r in rows if r["kind"] == "normal"])
    tt, ttails = accuracy.fit_error_model(psi_envelope([r for r in rows if r["kind"] == "tangential"]), keys=("psi",))
    return nt, ntails, tt, ttails


def header(normal, normal_tails, tangential, tangential_tails):
    """pkg/nsd/kernels/CollisionQuantityModelTable.hpp from fit(): the normal table on the restitution model's nodes
    and n grid (checked equal: CollisionQuantityModel.hpp interpolates both alike), the tangential one per psi."""
    ens = sorted({m["en"] for m in normal})
    xis = sorted({m["xi"] for m in normal})
    ns = sorted({m["steps_per_contact"] for m in normal + tangential})
    if (tuple(ens), tuple(xis), tuple(ns)) != (accuracy.FIT_ENS, accuracy.FIT_XIS, accuracy.FIT_NS):
        raise ValueError("the quantity model's nodes and n grid must be the restitution model's (accuracy.FIT_*)")
    psis = sorted({m["psi"] for m in tangential})
    env = {(m["en"], m["xi"], m["steps_per_contact"]): m["envelope"] for m in normal}
    tenv = {(m["psi"], m["steps_per_contact"]): m["envelope"] for m in tangential}
    ntail = {(t["en"], t["xi"]): t["tail_order"] for t in normal_tails}
    ttail = {t["psi"]: t["tail_order"] for t in tangential_tails}
    row = lambda vals: "{ " + ", ".join(f"{v:.4g}" for v in vals) + " }"  # noqa: E731
    lines = ["// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later",
             "// Generated by scripts/study/quantity_model.py --fit (yade_nsd.study.quantity_model.header): do not edit.",
             "// Worst-phase error of every quantity of a binary Hertz collision at N[k] steps per collision time",
             "// (CollisionErrorModelTable.hpp's grid and nodes), made monotone in N (envelope); beyond the last N it",
             "// falls as N^-TAIL. NORMAL: the largest of e, largest overlap, largest force, contact time (relative),",
             "// per node (EN, XI); TANGENTIAL: the largest of et, the rebound spin in rolling-off units and the rebound",
             "// angle over the incidence angle, per stick parameter PSI = kappa tan(theta)/mu, the envelope over test 4's",
             "// kappa = 0.870 and 0.802. Data docs/data/quantity_model_sweep.csv.gz (scripts/study/quantity_model.py --fit;",
             "// --fit --from-sweep refits it), tail orders docs/data/quantity_model_tail.csv.",
             "#pragma once", "#include \"CollisionErrorModelTable.hpp\"", "",
             "namespace nsd { namespace quantitymodel {",
             "using errormodel::NEN;", "using errormodel::NN;", "using errormodel::NXI;",
             "// NORMAL_ERR[xi][en][n]", "constexpr double NORMAL_ERR[NXI][NEN][NN] = {"]
    for x in xis:
        lines.append("\t{")
        lines += ["\t\t" + row(env[(e, x, n)] for n in ns) + "," for e in ens]
        lines.append("\t},")
    lines += ["};", "constexpr double NORMAL_TAIL[NXI][NEN] = { " + ", ".join(
        row(ntail[(e, x)] for e in ens) for x in xis) + " };",
              f"constexpr int    NPSI = {len(psis)};",
              "constexpr double PSI[NPSI] = { " + ", ".join(f"{p:g}" for p in psis) + " };",
              "// TANGENTIAL_ERR[psi][n]", "constexpr double TANGENTIAL_ERR[NPSI][NN] = {"]
    lines += ["\t" + row(tenv[(p, n)] for n in ns) + "," for p in psis]
    lines += ["};", "constexpr double TANGENTIAL_TAIL[NPSI] = " + row(ttail[p] for p in psis) + ";",
              "}} // namespace nsd::quantitymodel", ""]
    return "\n".join(lines)


# --- the check: the replay at the model's own n, other phases, points between the nodes --------------------------

CHECK_PHASES = 20
CHECK_TOLS = (0.1, 0.03, 0.01, 0.003, 0.001)
CHECK_ANGLES = (5, 10, 15, 20, 25, 30)  # test 4's angles below gross sliding (validation.GRIDS['full'])
CHECK_COLUMNS = ("kind", "en", "xi", "psi", "kappa", "angle", "tolerance", "steps_model", "error", "quantity", "ratio")


def angle_psi(angle, material=None):
    """psi of test 4 at the incidence angle [deg] (material as tangential_case)."""
    c = T.Case(4, "wall", angle, T.EN_OBLIQUE, material=material)
    return c.kappa() * math.tan(math.radians(angle)) / c.mu


def check_points(samples=60, seed=11):
    """(kind, en, xi, psi, tol, material): head-on at the restitution model's check grid and random (en, xi, tol);
    oblique (test 4) at a psi grid, at random psi in [0.05, 8] and tol log-uniform in [1e-3, 0.1], and for each of
    test 4's materials (kappa 0.870 and 0.802) at its angles below gross sliding, and random psi for the
    second."""
    pts = [("normal", en, xi, math.nan, tol, None) for en in (0.1, 0.3, 0.5, 0.7, 0.9, 1.0) for xi in (0.25, 0.5)
           for tol in CHECK_TOLS]
    rnd = random.Random(seed)
    pts += [("normal", round(rnd.uniform(0.1, 1.0), 4), round(rnd.uniform(0.25, 0.5), 4), math.nan,
             round(10 ** rnd.uniform(-3, -1), 6), None) for _ in range(samples)]
    pts += [("tangential", T.EN_OBLIQUE, T.XI, psi, tol, None) for psi in (0.5, 1.0, 2.0, 4.0) for tol in CHECK_TOLS]
    rand_psi = lambda: round(10 ** rnd.uniform(math.log10(0.05), math.log10(8)), 4)  # noqa: E731
    rand_tol = lambda: round(10 ** rnd.uniform(-3, -1), 6)  # noqa: E731
    pts += [("tangential", T.EN_OBLIQUE, T.XI, rand_psi(), rand_tol(), None) for _ in range(samples)]
    mats = list(V.MATERIALS[4])
    pts += [("tangential", T.EN_OBLIQUE, T.XI, round(angle_psi(a, m), 4), tol, m) for m in mats
            for a in CHECK_ANGLES for tol in (0.1, 0.01, 0.001)]
    pts += [("tangential", T.EN_OBLIQUE, T.XI, rand_psi(), rand_tol(), mats[1]) for _ in range(samples // 2)]
    return pts


def check_rows(points=None, nphases=CHECK_PHASES, seed=3, progress=None):
    """Per point of check_points(): the model's n (normal: collisionStepsNormalQuantities; tangential:
    collisionStepsTangential), the replay's worst error there over nphases phases of another seed than the fit's,
    the quantity that gave it and ratio = error / tol (<= 1: the promise kept)."""
    import _nsd_kernels as K
    points = check_points() if points is None else points
    rows = []
    for k, (kind, en, xi, psi, tol, material) in enumerate(points):
        if progress and k % 20 == 0:
            progress.start(f"check points {k + 1}-{min(k + 20, len(points))} of {len(points)}")
        if kind == "normal":
            case, qs, n = normal_case(en, xi), NORMAL, K.collisionStepsNormalQuantities(tol, en, xi)
        else:
            case, qs, n = tangential_case(psi, material), TANGENTIAL, K.collisionStepsTangential(tol, psi)
        w = worst(case, n, reference(case), nphases, seed, qs)
        q = max(qs, key=lambda q: w["err_" + q])
        rows.append({"kind": kind, "en": en, "xi": xi, "psi": psi, "kappa": case.kappa() if kind != "normal" else math.nan,
                     "angle": case.angle, "tolerance": tol, "steps_model": n, "error": w["e_err_worst"], "quantity": q,
                     "ratio": w["e_err_worst"] / tol})
        if progress and (k % 20 == 19 or k == len(points) - 1):
            progress.done()
    return rows
