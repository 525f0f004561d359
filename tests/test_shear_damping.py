# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The optional tangential dashpot of the NSD law (Ip2_FrictMat_FrictMat_NSDPhys.es).

Predictions: a sphere pressed on a box (constant normal overlap) and kicked sideways sticks and oscillates as a
linear damped oscillator of stiffness k_s = k_so sqrt(d) and the contact point's tangential mass m_t
(1/m_t = 1/m + a^2/I when the sphere turns, 1/m when its rotations are blocked): successive extremes of the shear
spring's force are exp(-pi zeta / sqrt(1 - zeta^2)) apart, which the calibration makes es, and their spacing is
half the damped period pi / (omega sqrt(1 - zeta^2)), omega^2 = k_s/m_t; once it has died out the kick's kinetic
energy is booked as viscDissip. The dashpot acts only while the contact sticks and the applied shear force stays
within Coulomb's cap; without es nothing changes (no dashpot: the same numbers as es = 1); in YADE's Damping_HM
scene (a sphere pressed and then sheared by a ForceEngine) the shear force's oscillation dies out with es and
goes on without it; DepthTimeStepper's damped limit reads the dashpot.
"""
import math

import numpy as np
import pytest

R = 1e-2
YOUNG, POISSON, DENSITY = 600e6, 0.3, 2600.0  # Damping_HM's, but its poisson 0.6 is outside (-1, 0.5)


def pressed_sphere(yade, es=None, turns=True, force=(-20.0, 0, 0), friction=0.5, en=0.2, steps_per_period=2000):
    """Reset O: a sphere (radius R) against a fixed box face at x = 0, pushed by a ForceEngine; no gravity. Rotations
    blocked unless `turns`. O.dt is 1/steps_per_period of the normal period at the static overlap."""
    from yade import utils
    from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceEngine, ForceResetter, FrictMat, Ig2_Box_Sphere_ScGeom,
                              InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD,
                              NewtonIntegrator)
    O = yade.O
    O.reset()
    mat = O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, density=DENSITY, frictionAngle=friction))
    O.bodies.append(utils.box(center=(-R / 2, 0, 0), extents=(R / 2, 3 * R, 3 * R), fixed=True, material=mat))
    s = O.bodies.append(utils.sphere((R, 0, 0), R, material=mat))
    if not turns:
        O.bodies[s].state.blockedDOFs = "XYZ"
    ip2 = Ip2_FrictMat_FrictMat_NSDPhys(en=en) if es is None else Ip2_FrictMat_FrictMat_NSDPhys(en=en, es=es)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Box_Sphere_ScGeom()], [ip2], [Law2_ScGeom_NSDPhys_NSD()]),
                 ForceEngine(force=force, ids=[s], label="push"), NewtonIntegrator(damping=0.0, gravity=(0, 0, 0))]
    # the normal period at the overlap the push holds: k_n = 1.5 Kn^(2/3) F^(1/3), Kn of a box-sphere ScGeom (R_r = R/2)
    Yr = YOUNG / (2 * (1 - POISSON ** 2))
    Kn = 4 / 3 * Yr * math.sqrt(R / 2)
    kn = 1.5 * Kn ** (2 / 3) * abs(force[0]) ** (1 / 3)
    O.dt = 2 * math.pi * math.sqrt(O.bodies[s].state.mass / kn) / steps_per_period
    return O, s


def settle(O, steps=30000):
    O.run(steps, True)
    assert O.interactions.has(0, 1) and O.interactions[0, 1].isReal
    return O.interactions[0, 1]


def kick_and_record(O, s, v0, steps):
    """Give the settled sphere the sideways speed v0 (y) and record the shear spring's y force every step."""
    O.bodies[s].state.vel = (O.bodies[s].state.vel[0], v0, 0)
    i = O.interactions[0, 1]
    fs = []
    for _ in range(steps):
        O.step()
        fs.append(i.phys.shearForce[1])
    return np.array(fs)


def extremes(x):
    """(step, |value|) of the local extremes of a sampled signal, each refined by the parabola through its
    neighbours."""
    out = []
    for k in range(1, len(x) - 1):
        if (x[k] - x[k - 1]) * (x[k + 1] - x[k]) < 0:
            a, b, c = x[k - 1], x[k], x[k + 1]
            den = a - 2 * b + c
            off = 0.5 * (a - c) / den if den != 0 else 0.0
            out.append((k + off, abs(b - 0.25 * (a - c) * off)))
    return out


def zeta_of(es):
    return -math.log(es) / math.sqrt(math.pi ** 2 + math.log(es) ** 2)


@pytest.mark.parametrize("turns", [False, True])
@pytest.mark.parametrize("es", [0.3, 0.7])
def test_realised_shear_restitution_matches_target(yade, es, turns):
    O, s = pressed_sphere(yade, es=es, turns=turns)
    i = settle(O)
    b = O.bodies[s]
    m, inertia = b.state.mass, b.state.inertia[0]
    arm = (i.geom.contactPoint - b.state.pos).norm()
    mt = 1 / (1 / m + (arm ** 2 / inertia if turns else 0.0))
    ks = i.phys.kso * math.sqrt(i.geom.penetrationDepth)
    zeta = zeta_of(es)
    half_period = math.pi / (math.sqrt(ks / mt) * math.sqrt(1 - zeta ** 2)) / O.dt  # in steps
    fs = kick_and_record(O, s, 1e-3, int(4.5 * half_period))
    ext = extremes(fs)
    assert len(ext) >= 4, ext
    ratios = [b_ / a_ for (_, a_), (_, b_) in zip(ext, ext[1:4])]
    assert ratios == pytest.approx([es] * 3, rel=0.01), ratios
    spacing = np.diff([k for k, _ in ext[:4]])
    assert spacing == pytest.approx([half_period] * 3, rel=0.01), (spacing, half_period)
    assert i.phys.cs == pytest.approx(2 * zeta * math.sqrt(mt * ks), rel=0.01)
    assert abs(fs).max() < 0.1 * math.tan(0.5) * 20  # it stuck throughout


def test_kick_energy_is_dissipated_by_the_dashpot(yade):
    O, s = pressed_sphere(yade, es=0.3, turns=False)
    O.trackEnergy = True
    settle(O)
    visc0, v0 = O.energy["viscDissip"], 1e-3
    kick_and_record(O, s, v0, 20000)
    kinetic = 0.5 * O.bodies[s].state.mass * v0 ** 2
    assert O.energy["viscDissip"] - visc0 == pytest.approx(kinetic, rel=0.02)


def test_default_has_no_dashpot_and_es_one_is_the_same(yade):
    runs = []
    for es in (None, 1.0):
        O, s = pressed_sphere(yade, es=es, turns=True, steps_per_period=200)
        settle(O, 3000)
        fs = kick_and_record(O, s, 1e-3, 2000)
        i = O.interactions[0, 1]
        assert i.phys.etas == 0 and i.phys.cs == 0 and i.phys.shearViscous == yade.Vector3(0, 0, 0)
        runs.append((fs, tuple(O.bodies[s].state.pos), tuple(O.bodies[s].state.vel), tuple(O.bodies[s].state.angVel)))
    assert (runs[0][0] == runs[1][0]).all() and runs[0][1:] == runs[1][1:]
    ext = extremes(runs[0][0])
    assert ext[-1][1] > 0.99 * ext[0][1]  # undamped


def test_bad_es_raises_naming_it(yade):
    from yade.wrapper import Ip2_FrictMat_FrictMat_NSDPhys, MatchMaker
    for bad in (0.0, -0.5, 1.5, float("nan")):
        with pytest.raises(ValueError, match=r"Ip2_FrictMat_FrictMat_NSDPhys\.es"):
            Ip2_FrictMat_FrictMat_NSDPhys(es=bad)
    with pytest.raises(ValueError, match=r"Ip2_FrictMat_FrictMat_NSDPhys\.es"):
        Ip2_FrictMat_FrictMat_NSDPhys(es=MatchMaker(matches=((0, 0, 2.0),)))


def test_damping_hm_scene_decays(yade):
    """YADE's examples/test/Damping_HM.py with the NSD law: pressed by 20 N, then sheared by 5 N more (the first
    overshoot slips: tan 26 deg x 20 N < 10 N); the shear force's oscillation about 5 N dies out with es only."""
    amplitude = {}
    for es in (None, 0.5):
        O, s = pressed_sphere(yade, es=es, turns=False, friction=math.radians(26), steps_per_period=400)
        settle(O, 6000)
        O.engines[3].force = (-20, 5, 0)
        i = O.interactions[0, 1]
        fs = []
        for _ in range(6000):  # about 13 shear periods
            O.step()
            fs.append(i.phys.shearForce[1] + i.phys.shearViscous[1])
            assert abs(fs[-1]) <= math.tan(math.radians(26)) * i.phys.normalForce.norm() * (1 + 1e-9)
        late = np.array(fs[-1000:])
        amplitude[es] = late.max() - late.min()
    assert amplitude[None] > 2.0  # N, peak to peak
    assert amplitude[0.5] < 1e-3 * amplitude[None]
    assert abs(late).mean() == pytest.approx(5, rel=1e-3)  # at rest against the push


def test_depth_stepper_reads_the_shear_dashpot(yade):
    """The settled contact's highest mode is the turning sphere's tangential one: the stepper's damped contact
    criterion with es is the exact limit of the linearised scene (stability.scene_critical_dt), below the one
    without, and it takes safety times that."""
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes, stability
    exact = {}
    for es in (None, 0.05):
        O, s = pressed_sphere(yade, es=es, turns=True)
        settle(O)
        st = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
        # the step grows by maxGrowth from the a-priori one until the contacts' limit sets it, which the power
        # iteration then estimates (while the cap sets it below the certified bound, no sweep is made)
        for _ in range(300):
            O.step()
            if st.governing.startswith("spectral"):
                break
        exact[es] = stability.scene_critical_dt()
        assert st.dtSpectral * st.dampingFactor == pytest.approx(exact[es], rel=0.02), (es, st.dtSpectral, st.dampingFactor)
        assert O.dt <= st.safety * exact[es] * (1 + 1e-3)
    assert exact[0.05] < 0.8 * exact[None]
