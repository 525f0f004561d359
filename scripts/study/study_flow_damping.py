# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Measurement study: the damped contact criterion of DepthTimeStepper in a flowing scene (a hopper discharge).

Why is the stepper's step about half of GlobalStiffnessTimeStepper's there, and where is the real limit?

    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py prepare hm     # fill, open, discharge; saves states
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py analyse hm     # stepper/GSTS + linearised variants
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py limits hm      # fixed-step perturbation growth
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py onset hm       # finer scan of dt / (variant-a limit)
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py noslip hm      # the same with friction 100 (NOSLIP="..." multiples)
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py outcome hm     # discharge at coarse steps vs fine
    scripts/yade-nsd -n -x scripts/study/study_flow_damping.py report         # docs/results/flow_damping/tables.md
    (the same with nsd; results and conclusions: docs/results/flow_damping/README.md)

States go to <cache>/flow_damping/<law>/ (not committed), results (JSON) to docs/results/flow_damping/.
The linearisation (assemble) follows pkg/nsd/stepper/ContactCollector.cpp linearisedContact: kn, ks from the phys,
stiffened to the overlap a closing Hertz contact will reach (sqrt(dMax/d)), HM dashpots 2 beta sqrt(mbar k)
with mbar from the pair's masses, NSD's cn = eta dMax^xi (or the stored cn); rotations of the spheres with
their lever arms to the contact point; facets immovable. Its limit is stability.critical_dt (exact for
the linear system: lambda_max(M^-1/2 (dt^2 K + 2 dt C) M^-1/2) = 4)."""
import json
import math
import os
import sys
import time

import numpy as np
import scipy.sparse

from yade import O, utils, geom
from yade.wrapper import (Bo1_Facet_Aabb, Bo1_Sphere_Aabb, Bo1_Wall_Aabb, DepthTimeStepper, ForceResetter, FrictMat,
                          GlobalStiffnessTimeStepper, Ig2_Facet_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
                          Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop, NewtonIntegrator, Sphere,
                          Facet)

from yade_nsd import scenes, stability

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(scenes.__file__))))  # py/yade_nsd/../..

RESULTS = os.path.join(ROOT, "docs", "results", "flow_damping")
STATES = os.path.join(scenes.cache_dir(), "flow_damping")

# scene (SI)
R_MEAN, FUZZ = 1.0e-3, 0.2               # radii uniform in R_MEAN (1 +- FUZZ)
E_P, NU, RHO_P = 1e8, 0.3, 2500.0       # particles (a softened glass-like solid)
E_W, RHO_W = 2e11, 7800.0               # steel facets
MU = 0.45                               # friction coefficient, particles and walls
EN = 0.5
SILO_R, SILO_H = 10e-3, 60e-3           # cylinder z in [0, SILO_H]
CONE_H, ORIFICE_R = 6e-3, 6.5e-3        # cone z in [-CONE_H, 0], radius SILO_R -> ORIFICE_R
N_TARGET = 800
FILL_TIME = 0.12                        # pour + settling before the plug is removed [s]
STATE_TIMES = (0.02, 0.06, 0.12)        # after the opening [s]


def law_pair(law):
    return scenes.law_functors(law, en=EN)


def build(law):
    """Reset O: silo (facet cylinder + hopper cone, steel), plug (a wall at the orifice), lattice of polydisperse
    spheres above the cone; DepthTimeStepper (interval 1). Returns the plug's id."""
    import random
    O.reset()
    pmat = O.materials.append(FrictMat(young=E_P, poisson=NU, density=RHO_P, frictionAngle=math.atan(MU), label="particles"))
    wmat = O.materials.append(FrictMat(young=E_W, poisson=NU, density=RHO_W, frictionAngle=math.atan(MU), label="steel"))
    kw = dict(material=wmat, segmentsNumber=20)
    O.bodies.append(geom.facetCylinder((0, 0, SILO_H / 2), SILO_R, SILO_H, orientation=_axis_z(), wallMask=4, **kw))
    O.bodies.append(geom.facetCone((0, 0, -CONE_H / 2), SILO_R, ORIFICE_R, CONE_H, orientation=_axis_z(), wallMask=4, **kw))
    plug = O.bodies.append(utils.wall(-CONE_H, axis=2, sense=1, material=wmat))
    rnd = random.Random(7)
    pitch = 2 * R_MEAN * (1 + FUZZ) * 1.02
    rmax = SILO_R - R_MEAN * (1 + FUZZ) * 1.05
    n, k = 0, 0
    while n < N_TARGET:
        z = 1.5e-3 + k * pitch
        off = 0.5 * pitch * (k % 2)
        m = int(rmax / pitch) + 1
        for i in range(-m, m + 1):
            for j in range(-m, m + 1):
                x, y = off + i * pitch, off + j * pitch
                if x * x + y * y > rmax * rmax or n >= N_TARGET:
                    continue
                r = R_MEAN * (1 + FUZZ * (2 * rnd.random() - 1))
                O.bodies.append(utils.sphere((x, y, z), r, material=pmat))
                n += 1
        k += 1
    ip2, law2 = law_pair(law)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb(), Bo1_Facet_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(hertzian=True), Ig2_Facet_Sphere_ScGeom()],
                        [ip2], [law2], label="loop"),
        NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.3, label="newton"),
    ]
    O.dt = 0.1 * utils.RayleighWaveTimeStep()
    scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1, label="stepper"))
    return plug


def _axis_z():
    """facetCylinder/facetCone: the orientation that puts their axis along z (checked by _check_silo)."""
    from yade import Quaternion
    return Quaternion((1, 0, 0), 0.0)


def spheres():
    return [b for b in O.bodies if b is not None and isinstance(b.shape, Sphere)]


def discharged_mass():
    """Mass of the spheres below the orifice."""
    return sum(b.state.mass for b in spheres() if b.state.pos[2] < -CONE_H - b.shape.radius)


def kinetic_energy():
    e = 0.0
    for b in spheres():
        v, w, I = b.state.vel, b.state.angVel, b.state.inertia
        e += 0.5 * b.state.mass * v.squaredNorm() + 0.5 * (I[0] * w[0] ** 2 + I[1] * w[1] ** 2 + I[2] * w[2] ** 2)
    return e


def state_path(law, name):
    return os.path.join(STATES, law, name + ".yade.gz")


def save_json(name, data):
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, name), "w") as f:
        json.dump(data, f, indent=1, default=float)


def load_json(name):
    with open(os.path.join(RESULTS, name)) as f:
        return json.load(f)


def load_rows(name):
    """The rows of a result file, or none if that step of the study was not run."""
    try:
        return load_json(name)
    except FileNotFoundError:
        return []


# ----------------------------------------------------------------------------------------------------------
def cmd_prepare(law):
    t0 = time.time()
    plug = build(law)
    zs = [v[2] for b in O.bodies if isinstance(b.shape, Facet) for v in (b.state.pos + b.shape.vertices[0],)]
    print(f"{len(spheres())} spheres; facet z range {min(zs):.4f} .. {max(zs):.4f}", flush=True)
    while O.time < FILL_TIME:
        O.run(1000, True)
        print(f"fill t={O.time:.4f} dt={O.dt:.3e} Ek={kinetic_energy():.3e} {O.engines[1].governing}", flush=True)
    O.bodies.erase(plug)
    O.engines[-1].damping = 0.0
    os.makedirs(os.path.join(STATES, law), exist_ok=True)
    t_open = O.time
    O.save(state_path(law, "open"))
    # continued from the saved state: DepthTimeStepper run on after O.bodies.erase in the same process aborts
    # YADE (seen with this build; a loaded scene runs)
    O.load(state_path(law, "open"))
    history, saved = [], []
    stepper = O.engines[1]
    times = list(STATE_TIMES)
    while times:
        O.run(200, True)
        history.append(dict(t=O.time - t_open, dt=O.dt, dtSpectral=stepper.dtSpectral, dampingFactor=stepper.dampingFactor,
                            governing=stepper.governing, discharged=discharged_mass(), Ek=kinetic_energy()))
        if O.time - t_open >= times[0]:
            name = f"t{times.pop(0):.3f}"
            O.save(state_path(law, name))
            saved.append(dict(name=name, t=O.time - t_open, iter=O.iter))
            print(f"saved {name} at t={O.time - t_open:.4f} discharged={discharged_mass():.3e} kg", flush=True)
    total = sum(b.state.mass for b in spheres())
    save_json(f"prepare_{law}.json", dict(law=law, spheres=len(spheres()), mass=total, t_open=t_open, saved=saved,
                                          history=history, wall_s=time.time() - t0))
    print(f"done in {time.time() - t0:.0f} s", flush=True)


# ----------------------------------------------------------------------------------------------------------
def load_state(law, name, stepper=True):
    """Load a saved state; without stepper, remove it (fixed steps from then on). Returns the stepper or None."""
    O.load(state_path(law, name))
    st = [e for e in O.engines if isinstance(e, DepthTimeStepper)]
    if not stepper:
        O.engines = [e for e in O.engines if not isinstance(e, DepthTimeStepper)]
        O.dynDt = False
        return None
    return st[0]


def _tangents(n):
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def read_contacts():
    """The linearised contacts of the current state, as linearisedContact reads them (HM or NSD), with the
    facts the variants need: list of dicts."""
    out = []
    for I in O.interactions:
        if not I.isReal:
            continue
        ph, g = I.phys, I.geom
        kn = float(ph.kn)
        if not kn > 0:
            continue
        b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
        n = np.array(g.normal)
        cp = np.array(g.contactPoint)
        a1, a2 = cp - np.array(b1.state.pos), cp - np.array(b2.state.pos)
        frict = ph.ks > 0 and ph.tangensOfFrictionAngle > 0
        ks = float(ph.ks) if frict else 0.0
        m1 = b1.state.mass if b1.dynamic else 0.0
        m2 = b2.state.mass if b2.dynamic else 0.0
        mr = m1 * m2 / (m1 + m2) if (m1 > 0 and m2 > 0) else max(m1, m2)
        Kn = float(ph.kno)
        f, dMax = 1.0, None
        if Kn > 0 and mr > 0:
            v1 = np.array(b1.state.vel) + np.cross(np.array(b1.state.angVel), a1)
            v2 = np.array(b2.state.vel) + np.cross(np.array(b2.state.angVel), a2)
            u = -(v2 - v1) @ n
            d = (kn / (1.5 * Kn)) ** 2
            kin = 1.25 * mr * u * u / Kn
            if u > 0:
                dm = (d ** 2.5 + kin) ** 0.4
                if dm > d:
                    f, dMax = math.sqrt(dm / d), dm
        law = type(ph).__name__
        if law == "NSDPhys":
            cn0 = float(ph.cn)
            cnf = cn0 if (dMax is None or ph.etan == 0) else float(ph.etan) * dMax ** float(ph.xi)
            cs0 = csf = 0.0
        else:  # MindlinPhys, betan/betas
            cn0 = 2 * ph.betan * math.sqrt(mr * kn)
            cnf = 2 * ph.betan * math.sqrt(mr * kn * f)
            cs0 = 2 * ph.betas * math.sqrt(mr * ks) if frict else 0.0
            csf = 2 * ph.betas * math.sqrt(mr * ks * f) if frict else 0.0
        out.append(dict(i1=b1.id if b1.dynamic else -1, i2=b2.id if b2.dynamic else -1, n=n, a1=a1, a2=a2,
                        kn0=kn, ks0=ks, kn=kn * f, ks=ks * f, cn0=cn0, cs0=cs0, cn=cnf, cs=csf, f=f,
                        facet=not (b1.dynamic and b2.dynamic),
                        sliding=bool(getattr(ph, "isSliding", False)) or _nsd_sliding(ph)))
    return out


def _nsd_sliding(ph):
    """A frictional contact whose shear force is at the Coulomb cap (within 1e-6)."""
    if type(ph).__name__ == "MindlinPhys":
        return False
    fs, fn = ph.shearForce.norm(), ph.normalForce.norm()
    return ph.tangensOfFrictionAngle > 0 and fn > 0 and fs >= (1 - 1e-6) * ph.tangensOfFrictionAngle * fn


VARIANTS = {
    "a": "as the stepper (kn, ks at the predicted overlap, cn, cs)",
    "b": "no shear dashpot on sliding contacts",
    "b2": "sliding contacts without shear spring nor dashpot",
    "c": "no shear dashpot at all",
    "d": "no rotations (translations only, normal + shear)",
    "e": "no sphere-facet contacts",
    "f": "current stiffness (no loading stiffening)",
    "g": "no normal dashpot on sphere-facet contacts",
    "u": "undamped (a without any dashpot)",
}


def assemble(contacts, variant="a"):
    """(M vector, K, C sparse, dof labels) of the dynamic bodies for a variant of the linearisation."""
    rot = variant != "d"
    D = 6 if rot else 3
    bodies = sorted({c["i1"] for c in contacts if c["i1"] >= 0} | {c["i2"] for c in contacts if c["i2"] >= 0})
    index = {b: k for k, b in enumerate(bodies)}
    m = np.empty(len(bodies) * D)
    for b, k in index.items():
        st = O.bodies[b].state
        m[k * D:k * D + 3] = st.mass
        if rot:
            m[k * D + 3:k * D + 6] = list(st.inertia)
    rows, cols, kv, cv = [], [], [], []
    for c in contacts:
        if variant == "e" and c["facet"]:
            continue
        kn, ks, cn, cs = c["kn"], c["ks"], c["cn"], c["cs"]
        if variant == "f":
            kn, ks, cn, cs = c["kn0"], c["ks0"], c["cn0"], c["cs0"]
        if variant == "b" and c["sliding"]:
            cs = 0.0
        if variant == "b2" and c["sliding"]:
            ks = cs = 0.0
        if variant == "c":
            cs = 0.0
        if variant == "g" and c["facet"]:
            cn = 0.0
        if variant == "u":
            cn = cs = 0.0
        dirs = [(c["n"], kn, cn)]
        if ks > 0 or cs > 0:
            t1, t2 = _tangents(c["n"])
            dirs += [(t1, ks, cs), (t2, ks, cs)]
        for e, kk, cc in dirs:
            idx, w = [], []
            for b, a, sgn in ((c["i1"], c["a1"], 1.0), (c["i2"], c["a2"], -1.0)):
                if b < 0:
                    continue
                o = index[b] * D
                idx += list(range(o, o + 3))
                w += list(sgn * e)
                if rot:
                    idx += list(range(o + 3, o + 6))
                    w += list(sgn * np.cross(a, e))
            w = np.array(w)
            ii, jj = np.meshgrid(idx, idx, indexing="ij")
            ww = np.outer(w, w).ravel()
            rows.append(ii.ravel())
            cols.append(jj.ravel())
            kv.append(kk * ww)
            cv.append(cc * ww)
    N = len(m)
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    K = scipy.sparse.csr_matrix((np.concatenate(kv), (rows, cols)), shape=(N, N))
    C = scipy.sparse.csr_matrix((np.concatenate(cv), (rows, cols)), shape=(N, N))
    labels = [(b, comp) for b in bodies for comp in ("x", "y", "z", "rx", "ry", "rz")[:D]]
    return m, K, C, labels


def variant_limit(contacts, variant):
    m, K, C, labels = assemble(contacts, variant)
    dt = stability.critical_dt(m, K, C, method="sparse")
    du = stability.critical_dt(m, K, None, method="sparse")
    return dt, du, (m, K, C, labels)


def mode_anatomy(contacts, mats, dt):
    """Where the critical mode of a variant lives: kinetic share of rotations, strain (K) and dashpot (C)
    energy shares of normal/shear terms, sphere-sphere/sphere-facet, sliding/sticking contacts."""
    m, K, C, labels = mats
    _, x = stability.critical_mode(m, K, C, method="sparse")
    D = 6 if labels and labels[-1][1] == "rz" else 3
    kin = m * x * x
    rot_share = float(kin.reshape(-1, D)[:, 3:].sum() / kin.sum()) if D == 6 else 0.0
    bodies = sorted({lab[0] for lab in labels})
    index = {b: k for k, b in enumerate(bodies)}
    shares = {}
    tot_k = tot_c = 0.0
    for c in contacts:
        dirs = [("normal", c["n"], c["kn"], c["cn"])]
        if c["ks"] > 0:
            t1, t2 = _tangents(c["n"])
            dirs += [("shear", t1, c["ks"], c["cs"]), ("shear", t2, c["ks"], c["cs"])]
        for kind, e, kk, cc in dirs:
            p = 0.0
            for b, a, sgn in ((c["i1"], c["a1"], 1.0), (c["i2"], c["a2"], -1.0)):
                if b < 0:
                    continue
                o = index[b] * D
                p += sgn * (e @ x[o:o + 3])
                if D == 6:
                    p += sgn * (np.cross(a, e) @ x[o + 3:o + 6])
            key = (kind, "facet" if c["facet"] else "pair", "sliding" if c["sliding"] else "sticking")
            s = shares.setdefault("/".join(key), [0.0, 0.0])
            s[0] += kk * p * p
            s[1] += cc * p * p
            tot_k += kk * p * p
            tot_c += cc * p * p
    top = np.argsort(-kin.reshape(-1, D).sum(axis=1))[:3]
    return dict(rotational_kinetic_share=rot_share,
                strain_share={k: v[0] / tot_k for k, v in sorted(shares.items()) if v[0] > 1e-3 * tot_k},
                dashpot_share={k: v[1] / tot_c for k, v in sorted(shares.items()) if tot_c > 0 and v[1] > 1e-3 * tot_c},
                # modal damping ratio x^T C x / (2 omega x^T M x) with omega^2 = x^T K x / x^T M x
                modal_zeta=float((x @ (C @ x)) / (2 * math.sqrt((x @ (K @ x)) * (x @ (m * x))))),
                top_bodies=[int(bodies[i]) for i in top],
                top_body_contacts=[sum(1 for c in contacts if bodies[i] in (c["i1"], c["i2"])) for i in top])


def gsts_step():
    """GlobalStiffnessTimeStepper's step at safety 1 for the current state (one step run with it alone)."""
    O.engines = [e for e in O.engines if not isinstance(e, DepthTimeStepper)]
    g = GlobalStiffnessTimeStepper(timestepSafetyCoefficient=1.0, timeStepUpdateInterval=1, previousDt=1.0,
                                   defaultDt=O.dt, label="gsts")
    O.engines = O.engines[:1] + [g] + O.engines[1:]
    O.dynDt = True
    O.step()
    return O.dt


def zeta_estimate(contacts):
    """The sticking rotation mode's damping ratio beta_s sqrt(z mbar / (0.4 m)) for the median and for the
    best-coordinated sphere (z: its sticking frictional contacts), with mbar/m = 1/2 (a pair of equal spheres; a
    facet contact has mbar = m), and beta_s."""
    betas = [float(I.phys.betas) for I in O.interactions if I.isReal and hasattr(I.phys, "betas")]
    if not betas:
        return None
    bs = betas[0]
    z = {}
    for c in contacts:
        if c["ks"] <= 0 or c["sliding"]:
            continue
        for b in (c["i1"], c["i2"]):
            if b >= 0:
                z[b] = z.get(b, 0) + 1
    zs = np.array(list(z.values()))
    zmax = int(zs.max()) if len(zs) else 0
    return dict(betas=bs, z_median=float(np.median(zs)) if len(zs) else 0, z_max=zmax,
                zeta_median_pair=bs * math.sqrt(float(np.median(zs)) * 0.5 / 0.4) if len(zs) else 0,
                zeta_zmax_pair=bs * math.sqrt(zmax * 0.5 / 0.4))


def cmd_analyse(law):
    prep = load_json(f"prepare_{law}.json")
    rows = []
    for s in [dict(name="open")] + prep["saved"]:
        st = load_state(law, s["name"])
        st.collect = False
        st.maxGrowth = 10.0
        st.maxSweeps = 500  # a converged estimate in the first update after loading (the vector is not saved)
        O.step()
        contacts = read_contacts()
        O.step()  # the stepper's update reads the state the contacts were read from
        row = dict(state=s["name"], contacts=len(contacts), sliding=sum(c["sliding"] for c in contacts),
                   facet=sum(c["facet"] for c in contacts), stepper_dt=O.dt, dtSpectral=st.dtSpectral,
                   dtGershgorin=st.dtGershgorin, dampingFactor=st.dampingFactor, zeta=st.zeta, governing=st.governing,
                   converged=st.converged, stepper_limit=st.dtSpectral * st.dampingFactor)
        row["frictional_sliding_share"] = row["sliding"] / max(1, sum(c["ks"] > 0 for c in contacts))
        row["zeta_estimate"] = zeta_estimate(contacts)
        row["variants"] = {}
        for v in VARIANTS:
            t = time.time()
            dt, du, mats = variant_limit(contacts, v)
            rec = dict(limit=dt, undamped=du, dampingFactor=dt / du)
            if v in ("a", "b", "c", "f"):
                rec["mode"] = mode_anatomy(contacts, mats, dt)
            row["variants"][v] = rec
            print(f"{law} {s['name']} {v}: limit {dt:.4e} undamped {du:.4e} factor {dt / du:.3f} ({time.time() - t:.1f} s)",
                  flush=True)
        row["gsts_dt"] = gsts_step()
        print(json.dumps({k: v for k, v in row.items() if k != "variants"}, default=float), flush=True)
        rows.append(row)
    save_json(f"analyse_{law}.json", rows)


# ----------------------------------------------------------------------------------------------------------
def snapshot():
    ids = [b.id for b in spheres()]
    v = np.array([list(O.bodies[i].state.vel) for i in ids])
    w = np.array([list(O.bodies[i].state.angVel) for i in ids])
    x = np.array([list(O.bodies[i].state.pos) for i in ids])
    return ids, x, v, w


def kick(amplitude, seed):
    """Random velocities and angular velocities (times R) of amplitude `amplitude` on every sphere."""
    rng = np.random.default_rng(seed)
    for b in spheres():
        from yade import Vector3
        b.state.vel = b.state.vel + amplitude * Vector3(*rng.standard_normal(3))
        b.state.angVel = b.state.angVel + amplitude / b.shape.radius * Vector3(*rng.standard_normal(3))


def run_window(law, name, dt, steps, every, kick_amp=0.0, seed=1):
    """From a saved state at fixed dt: the velocity trace (snapshots every `every` steps) and diagnostics."""
    load_state(law, name, stepper=False)
    O.dt = dt
    if kick_amp:
        kick(kick_amp, seed)
    trace = []
    diag = []
    done = 0
    while done < steps:
        n = min(every, steps - done)
        O.run(n, True)
        done += n
        trace.append(snapshot())
        ov = [I.geom.penetrationDepth / R_MEAN for I in O.interactions if I.isReal]
        sl = [I.phys.isSliding for I in O.interactions if I.isReal and hasattr(I.phys, "isSliding")]
        diag.append(dict(step=done, Ek=kinetic_energy(), max_overlap=max(ov) if ov else 0.0,
                         sliding_share=(sum(sl) / len(sl)) if sl else None))
    diag[-1].update(alternation())
    return trace, diag


def alternation():
    """The step-to-step alternating part of the motion (the signature of a leapfrog mode at eigenvalue <= -1),
    over two more steps: RMS and max over the spheres of |x_{n+1} - 2 x_n + x_{n-1}|/4 for R w and v [m/s], and
    the RMS of R w and v themselves."""
    snaps = [snapshot()]
    for _ in range(2):
        O.step()
        snaps.append(snapshot())
    radii = np.array([O.bodies[i].shape.radius for i in snaps[0][0]])
    (_, _, v0, w0), (_, _, v1, w1), (_, _, v2, w2) = snaps
    aw = np.linalg.norm((w2 - 2 * w1 + w0) * radii[:, None], axis=1) / 4
    av = np.linalg.norm(v2 - 2 * v1 + v0, axis=1) / 4
    return dict(alt_rot_rms=float(np.sqrt(np.mean(aw ** 2))), alt_rot_max=float(aw.max()),
                alt_vel_rms=float(np.sqrt(np.mean(av ** 2))), alt_vel_max=float(av.max()),
                rot_rms=float(np.sqrt(np.mean(np.sum((w1 * radii[:, None]) ** 2, axis=1)))),
                vel_rms=float(np.sqrt(np.mean(np.sum(v1 ** 2, axis=1)))))


def difference(ta, tb):
    """Velocity-difference norms per snapshot: translational sqrt(mean |dv|^2), rotational sqrt(mean |R dw|^2)."""
    out = []
    radii = np.array([O.bodies[i].shape.radius for i in ta[0][0]])
    for (ia, xa, va, wa), (ib, xb, vb, wb) in zip(ta, tb):
        assert ia == ib
        out.append((float(np.sqrt(np.mean(np.sum((va - vb) ** 2, axis=1)))),
                    float(np.sqrt(np.mean(np.sum(((wa - wb) * radii[:, None]) ** 2, axis=1))))))
    return out


MULTIPLES = (0.1, 1.0, 1.2, 1.5, 1.8, 2.0, 2.3, 2.6, 3.0)
KICK_AMP = 1e-7   # m/s, and rad/s times R
WINDOW = 400      # steps at the stepper's step; a multiple f runs WINDOW/f steps (the same simulated time)


def cmd_limits(law, which=None):
    ana = {r["state"]: r for r in load_json(f"analyse_{law}.json")}
    names = [which] if which else [n for n in ana if n != "open"]
    path = os.path.join(RESULTS, f"limits_{law}.json")
    rows = load_json(f"limits_{law}.json") if os.path.exists(path) else []
    for name in names:
        a = ana[name]
        dt0 = a["stepper_dt"]
        for f in MULTIPLES:
            t = time.time()
            steps = int(round(WINDOW / f))
            every = max(1, steps // 40)
            base, dbase = run_window(law, name, f * dt0, steps, every)
            kicked, _ = run_window(law, name, f * dt0, steps, every, kick_amp=KICK_AMP)
            d = difference(base, kicked)
            trans = [x[0] for x in d]
            rot = [x[1] for x in d]
            g_tot = [math.hypot(*x) / (KICK_AMP * math.sqrt(2)) for x in d]
            # per-step growth over the second half of the window
            h = len(g_tot) // 2
            rate = (g_tot[-1] / g_tot[h]) ** (1.0 / ((len(g_tot) - 1 - h) * every)) if g_tot[h] > 0 else float("nan")
            row = dict(state=name, multiple=f, dt=f * dt0, steps=steps, growth=g_tot[-1], max_growth=max(g_tot),
                       growth_trans=trans[-1] / KICK_AMP, growth_rot=rot[-1] / KICK_AMP, per_step_rate=rate,
                       Ek_end=dbase[-1]["Ek"], Ek_max=max(x["Ek"] for x in dbase),
                       max_overlap=max(x["max_overlap"] for x in dbase), sliding_end=dbase[-1]["sliding_share"],
                       alternation={k: v for k, v in dbase[-1].items() if k.startswith(("alt", "rot", "vel"))},
                       trace=g_tot, over_limit_a=f * dt0 / a["variants"]["a"]["limit"],
                       over_limit_c=f * dt0 / a["variants"]["c"]["limit"], over_gsts=f * dt0 / a["gsts_dt"])
            rows = [r for r in rows if not (r["state"] == name and r["multiple"] == f)] + [row]
            save_json(f"limits_{law}.json", rows)
            print(f"{law} {name} x{f}: growth {g_tot[-1]:.3g} (trans {row['growth_trans']:.3g} rot {row['growth_rot']:.3g}) "
                  f"rate/step {rate:.4f} Ek {row['Ek_end']:.3e} max ov {row['max_overlap']:.3e} "
                  f"dt/limit_a {row['over_limit_a']:.2f} dt/limit_c {row['over_limit_c']:.2f} alt R w rms/max "
                  f"{dbase[-1]['alt_rot_rms']:.2e}/{dbase[-1]['alt_rot_max']:.2e} v {dbase[-1]['alt_vel_rms']:.2e}/"
                  f"{dbase[-1]['alt_vel_max']:.2e} (R w rms {dbase[-1]['rot_rms']:.2e}) ({time.time() - t:.0f} s)", flush=True)


ONSET = (0.8, 0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.6)  # x the variant-a limit


def alternation_run(dt, T):
    """The loaded state run at the fixed step dt for the simulated time T: the alternation (alternation()) and the
    kinetic energy at four points of the second half, a mean over those points by key, and the share of sliding
    contacts at the end."""
    O.dt = dt
    steps = int(round(T / dt))
    O.run(steps // 2, True)
    alts, eks = [], []
    for _ in range(4):
        O.run(max(1, steps // 8), True)
        alts.append(alternation())
        eks.append(kinetic_energy())
    sl = [I.phys.isSliding for I in O.interactions if I.isReal and hasattr(I.phys, "isSliding")]
    return alts, eks, (lambda k: float(np.mean([x[k] for x in alts]))), ((sum(sl) / len(sl)) if sl else None)


def fixed_step_runs(law, factors, prepare=None):
    """For every analysed state but the opening and every multiple f of its variant-a limit: the state loaded
    (then prepare()), run at that fixed step over WINDOW of the stepper's steps (alternation_run). Yields (state,
    its analysis, f, dt, the run's result)."""
    ana = {r["state"]: r for r in load_json(f"analyse_{law}.json")}
    for name in [n for n in ana if n != "open"]:
        a = ana[name]
        for f in factors:
            dt = f * a["variants"]["a"]["limit"]
            load_state(law, name, stepper=False)
            if prepare:
                prepare()
            yield name, a, f, dt, alternation_run(dt, WINDOW * a["stepper_dt"])


def cmd_onset(law):
    """Where the alternating (eigenvalue <= -1) motion starts: single runs at fixed steps that are multiples of the
    variant-a limit of each state, over the same simulated time; the alternation (see alternation()) averaged over
    four points of the second half of the window."""
    rows = []
    for name, a, f, dt, (alts, _, mean, share) in fixed_step_runs(law, ONSET):
        row = dict(state=name, over_limit_a=f, dt=dt, over_limit_b=dt / a["variants"]["b"]["limit"],
                   over_limit_c=dt / a["variants"]["c"]["limit"], Ek=kinetic_energy(), sliding_share=share,
                   **{k: mean(k) for k in ("alt_rot_rms", "alt_rot_max", "alt_vel_rms", "alt_vel_max", "rot_rms")})
        rows.append(row)
        print(f"{law} {name} dt/limit_a {f}: (b {row['over_limit_b']:.2f}, c {row['over_limit_c']:.2f}) alt R w rms "
              f"{row['alt_rot_rms']:.2e} max {row['alt_rot_max']:.2e}; v rms {row['alt_vel_rms']:.2e}; Ek {row['Ek']:.4e}; "
              f"sliding {row['sliding_share'] if row['sliding_share'] is not None else float('nan'):.3f}", flush=True)
        save_json(f"onset_{law}.json", rows)


NOSLIP = tuple(float(x) for x in os.environ.get("NOSLIP", "0.9 1.0 1.05 1.1 1.2 1.4").split())  # x the variant-a limit
NOSLIP_MU = 100.0


def cmd_noslip(law):
    """Whether Coulomb sliding is what bounds the alternating motion above the variant-a limit: the same runs as
    onset, with friction NOSLIP_MU on every contact (existing and new), so that no contact slides and HM keeps every
    shear dashpot. Variant a is then the linearisation of every contact as it acts."""
    def no_slip():
        for m in O.materials:
            m.frictionAngle = math.atan(NOSLIP_MU)
        for I in O.interactions:
            if I.isReal:
                I.phys.tangensOfFrictionAngle = NOSLIP_MU

    rows = []
    for name, a, f, dt, (alts, eks, mean, share) in fixed_step_runs(law, NOSLIP, no_slip):
        row = dict(state=name, over_limit_a=f, dt=dt, Ek=eks[-1], Ek_max=max(eks), sliding_share=share,
                   max_overlap=max([I.geom.penetrationDepth / R_MEAN for I in O.interactions if I.isReal] or [0.0]),
                   **{k: mean(k) for k in ("alt_rot_rms", "alt_rot_max", "alt_vel_rms", "rot_rms")})
        rows.append(row)
        print(f"{law} no-slip {name} dt/limit_a {f}: alt R w rms {row['alt_rot_rms']:.2e} max {row['alt_rot_max']:.2e}; "
              f"Ek {row['Ek']:.4e} (max {row['Ek_max']:.3e}); max overlap/R {row['max_overlap']:.3g}; sliding "
              f"{row['sliding_share'] if row['sliding_share'] is not None else float('nan'):.3f}", flush=True)
        save_json(f"noslip_{law}.json", rows)


# ----------------------------------------------------------------------------------------------------------
OUTCOME_TIME = 0.12


def cmd_outcome(law, coarse=None):
    """From the opening, OUTCOME_TIME of discharge at fixed steps: GSTS's step (safety 1, the smallest of the analysed
    states), 1.15 and 0.7 times it, the smallest stepper step of those states, and 10x finer than GSTS's; each with
    tiny kicks (KICK_AMP, seeds 1, 2, ...) besides the unkicked run, so that the flow's chaotic scatter shows."""
    ana = {r["state"]: r for r in load_json(f"analyse_{law}.json")}
    g = min(r["gsts_dt"] for r in ana.values())
    s = min(r["stepper_dt"] for r in ana.values())
    runs = [(f"{lab} kick {k}" if k else lab, f * dt, k) for lab, f, dt, ks in
            (("1.15 gsts", 1.15, g, (0,)), ("gsts", 1.0, g, (0, 1, 2)), ("0.7 gsts", 0.7, g, (0, 1, 2)),
             ("stepper", 1.0, s, (0, 1, 2)), ("ref", 0.1, g, (0, 1, 2, 3, 4))) for k in ks]
    out = []
    for label, dt, seed in runs:
        t = time.time()
        load_state(law, "open", stepper=False)
        O.dt = dt
        if seed:
            kick(KICK_AMP, seed)
        series = []
        nsamp = 20
        ok = True
        for k in range(nsamp):
            O.run(max(1, int(round(OUTCOME_TIME / nsamp / dt))), True)
            ek = kinetic_energy()
            series.append(dict(t=O.time, Ek=ek, discharged=discharged_mass()))
            if not math.isfinite(ek):
                ok = False
                break
        sl = [I.phys.isSliding for I in O.interactions if I.isReal and hasattr(I.phys, "isSliding")]
        alt = alternation() if ok else {}
        out.append(dict(run=label, dt=dt, finite=ok, series=series, discharged=series[-1]["discharged"], alternation=alt,
                        sliding_share=(sum(sl) / len(sl)) if sl else None,
                        Ek_mean=float(np.mean([x["Ek"] for x in series[nsamp // 2:]])), wall_s=time.time() - t))
        print(f"{law} {label} dt {dt:.3e}: discharged {series[-1]['discharged']:.4e} kg, mean Ek(2nd half) "
              f"{out[-1]['Ek_mean']:.4e} J, alternation R w rms {alt.get('alt_rot_rms', float('nan')):.2e} ({time.time() - t:.0f} s)", flush=True)
        save_json(f"outcome_{law}.json", out)


# ----------------------------------------------------------------------------------------------------------
def md_section(title, header, rows, cells):
    """A Markdown table as lines: '### title', the header, one row of cells(r) per r of rows, a blank line."""
    return ([f"### {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(cells(r)) + " |" for r in rows] + [""])


def cmd_report():
    """Markdown tables of the JSON results (docs/results/flow_damping/tables.md)."""
    L = []
    e5 = lambda x: f"{x * 1e5:.3f}"
    nan = float("nan")
    share = lambda x: f"{nan if x is None else x:.2f}"  # the sliding share (None: no frictional contact)
    for law in ("hm", "nsd"):
        try:
            ana = load_json(f"analyse_{law}.json")
        except FileNotFoundError:
            continue
        L += md_section(f"{law}: the stepper and GSTS (steps in 1e-5 s)",
                        ["state", "contacts", "sliding", "dtSpectral", "dtGershgorin", "dampingFactor", "zeta", "governing", "stepper limit",
                         "stepper O.dt", "GSTS (safety 1)", "O.dt / GSTS"], ana,
                        lambda r: [r["state"], str(r["contacts"]), f"{r['frictional_sliding_share']:.2f}", e5(r["dtSpectral"]),
                                   e5(r["dtGershgorin"]), f"{r['dampingFactor']:.3f}", f"{r['zeta']:.3f}", r["governing"],
                                   e5(r["stepper_limit"]), e5(r["stepper_dt"]), e5(r["gsts_dt"]), f"{r['stepper_dt'] / r['gsts_dt']:.2f}"])
        L += md_section(f"{law}: exact limit of the linearised variants (limit in 1e-5 s / damping factor = limit / its undamped limit)",
                        ["state", *VARIANTS], ana,
                        lambda r: [r["state"], *(f"{e5(r['variants'][v]['limit'])} / {r['variants'][v]['dampingFactor']:.2f}" for v in VARIANTS)])
        L += ["Variants: " + "; ".join(f"**{k}** {v}" for k, v in VARIANTS.items()) + ".", ""]

        def mode(rv):
            r, v = rv
            m, z = r["variants"][v]["mode"], r["zeta_estimate"]
            return [r["state"], v, f"{m['rotational_kinetic_share']:.2f}", f"{m['modal_zeta']:.2f}",
                    ", ".join(f"{k} {x:.2f}" for k, x in m["strain_share"].items() if x > 0.05),
                    f"{z['zeta_median_pair']:.2f} (z={z['z_median']:.0f})" if z else "-"]
        L += md_section(f"{law}: the critical mode of variants a and c",
                        ["state", "variant", "rotational kinetic share", "modal zeta", "strain energy shares (> 5 %)",
                         "zeta estimate (median z, pair)"], [(r, v) for r in ana for v in ("a", "b", "c")], mode)
        lim = load_rows(f"limits_{law}.json")
        if lim:
            L += md_section(f"{law}: fixed steps from the saved state (window {WINDOW} stepper steps of simulated time, kick {KICK_AMP} m/s)",
                            ["state", "x stepper O.dt", "dt / limit a", "dt / limit c", "dt / GSTS", "kick growth",
                             "alternating R w rms / max [m/s]", "sliding share", "Ek end [J]", "max overlap / R"],
                            sorted(lim, key=lambda r: (r["state"], r["multiple"])),
                            lambda r: [r["state"], str(r["multiple"]), f"{r['over_limit_a']:.2f}", f"{r['over_limit_c']:.2f}",
                                       f"{r['over_gsts']:.2f}", f"{r['growth']:.2g}",
                                       f"{r.get('alternation', {}).get('alt_rot_rms', nan):.1e} / {r.get('alternation', {}).get('alt_rot_max', nan):.1e}",
                                       share(r["sliding_end"]), f"{r['Ek_end']:.3g}", f"{r['max_overlap']:.3g}"])
        ons = load_rows(f"onset_{law}.json")
        if ons:
            L += md_section(f"{law}: onset of the alternating motion (single runs, same simulated time, alternation averaged over 4 points of the 2nd half)",
                            ["state", "dt / limit a", "dt / limit b", "dt / limit c", "alternating R w rms / max [m/s]", "alternating v rms [m/s]",
                             "R w rms [m/s]", "Ek [J]", "sliding share"], ons,
                            lambda r: [r["state"], f"{r['over_limit_a']:.2f}", f"{r['over_limit_b']:.2f}", f"{r['over_limit_c']:.2f}",
                                       f"{r['alt_rot_rms']:.1e} / {r['alt_rot_max']:.1e}", f"{r['alt_vel_rms']:.1e}", f"{r['rot_rms']:.2g}",
                                       f"{r['Ek']:.3g}", share(r["sliding_share"])])
        ns = load_rows(f"noslip_{law}.json")
        if ns:
            L += md_section(f"{law}: the same without sliding (friction {NOSLIP_MU} on every contact)",
                            ["state", "dt / limit a", "alternating R w rms / max [m/s]", "R w rms [m/s]", "Ek end (max) [J]", "max overlap / R",
                             "sliding share"], ns,
                            lambda r: [r["state"], f"{r['over_limit_a']:.2f}", f"{r['alt_rot_rms']:.1e} / {r['alt_rot_max']:.1e}",
                                       f"{r['rot_rms']:.2g}", f"{r['Ek']:.3g} ({r['Ek_max']:.3g})", f"{r['max_overlap']:.3g}",
                                       share(r["sliding_share"])])
        out = load_rows(f"outcome_{law}.json")
        if out:
            L += md_section(f"{law}: discharge from the opening over {OUTCOME_TIME} s at fixed steps",
                            ["run", "dt [1e-5 s]", "discharged [g]", "mean Ek, 2nd half [J]", "alternating R w rms [m/s]", "sliding share"], out,
                            lambda r: [r["run"], e5(r["dt"]), f"{r['discharged'] * 1e3:.3f}", f"{r['Ek_mean']:.4g}",
                                       f"{r.get('alternation', {}).get('alt_rot_rms', nan):.1e}", share(r.get("sliding_share"))])
    with open(os.path.join(RESULTS, "tables.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print("\n".join(L))


if __name__ == "__main__":
    args = sys.argv[1:]
    {"prepare": cmd_prepare, "analyse": cmd_analyse, "limits": cmd_limits, "outcome": cmd_outcome, "onset": cmd_onset, "noslip": cmd_noslip,
     "report": cmd_report}[args[0]](*args[1:])
