# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Steps per collision of the tangential quantities (yade_nsd.study.tangential_accuracy), a few runs of the study.

Predictions: in gross sliding (test 4 at 60 deg, tan theta > 7/2 mu (1+e)) the tangential impulse is mu times
the normal one, so at a fine step et = 1 - mu (1+e)/tan theta and omega' R/v_t = 5/2 mu (1+e)/tan theta (the
spin short by the lever arm R - d of YADE's sphere-wall contact point: within 0.5 %); the tangential mode's
frequency is sqrt(7/2 kappa) times the normal one (kappa = 4 G_r/Y_r = 2(1-nu)/(2-nu)); at 5 deg, where the
shear spring sticks at the onset (kappa tan theta < mu), the rebound spin's worst-phase error falls with the steps
per collision and at a given n is far larger than the normal restitution's; the module's replica of the law's
tangential update (model_run, the stiffness time-centred: the trapezoid of the step's two ends) is the law to
rounding, and converges faster than the first-order update with the stiffness at the step's end.
"""
import ctypes
import math

import pytest

from yade_nsd.study import tangential_accuracy as T


@pytest.fixture(autouse=True)
def one_thread():
    gomp = ctypes.CDLL("libgomp.so.1")
    before = gomp.omp_get_max_threads()
    gomp.omp_set_num_threads(1)
    yield
    gomp.omp_set_num_threads(before)


def test_frequency_ratio():
    case = T.Case(4, "wall", 20, T.EN_OBLIQUE)
    nu = case.poisson
    assert case.kappa() == pytest.approx(2 * (1 - nu) / (2 - nu), rel=1e-12)
    assert case.frequency_ratio() == pytest.approx(math.sqrt(3.5 * 2 * (1 - nu) / (2 - nu)), rel=1e-12)
    assert T.Case(4, "sphere", 20, T.EN_OBLIQUE).frequency_ratio() == pytest.approx(case.frequency_ratio(), rel=1e-12)
    assert case.sliding_threshold() == pytest.approx(32.52, abs=0.01)


def test_sliding_matches_rigid_solution(yade):
    case = T.Case(4, "wall", 60, T.EN_OBLIQUE)
    r = T.run(case, 2000, 0.5)
    et, w, th = case.rigid_sliding()
    assert T.regime(r["slip_fraction"]) == "sliding"
    assert r["e"] == pytest.approx(T.EN_OBLIQUE, rel=2e-3)
    assert r["et"] == pytest.approx(et, rel=2e-4)
    assert r["omega"] == pytest.approx(w, rel=5e-3)
    assert r["omega"] < w  # the lever arm R - d
    assert r["rebound_deg"] == pytest.approx(th, abs=0.1)


def test_stick_at_onset_spin_error_falls_with_steps(yade):
    case = T.Case(4, "wall", 5, T.EN_OBLIQUE)
    ref = T.run(case, 8000, 0.5)
    phases = (0.1, 0.4, 0.7)
    worst = {}
    for n in (10, 40, 160):
        worst[n] = {q: max(abs(T.errors(case, T.run(case, n, ph), ref)["err_" + q]) for ph in phases)
                    for q in ("omega", "e")}
    assert worst[10]["omega"] > 2 * worst[40]["omega"] > 4 * worst[160]["omega"]
    for n in worst:  # the spin needs far more steps than the restitution
        assert worst[n]["omega"] > 5 * worst[n]["e"]


def test_model_replicates_the_law(yade):
    """model_run, the law's tangential update outside YADE, is the law's: the same rebound to rounding."""
    for ang in (5, 20):
        case = T.Case(4, "wall", ang, T.EN_OBLIQUE)
        y, m = T.run(case, 40, 0.3), T.model_run(case, 40, 0.3, "trapezoid")
        for q in ("e", "et", "omega", "rebound_deg"):
            assert m[q] == pytest.approx(y[q], rel=1e-9, abs=1e-12), (ang, q)
        assert m["steps"] == y["steps"]


def test_time_centred_update_converges_faster():
    """k_s at the step's end is first order (the error falls 4x for 4x the steps); the law's trapezoid of the
    step's two ends falls faster, and is far smaller at 80 steps per collision (20 deg, micro-slip)."""
    case = T.Case(4, "wall", 20, T.EN_OBLIQUE)
    phases = (0.1, 0.4, 0.7)
    err = {}
    for sch in T.SCHEMES:
        ref = T.model_run(case, 8000, 0.5, sch)
        for n in (20, 80):
            err[sch, n] = max(abs(T.model_run(case, n, ph, sch)["omega"] / ref["omega"] - 1) for ph in phases)
    assert 2.5 < err["end", 20] / err["end", 80] < 6
    assert err["trapezoid", 20] / err["trapezoid", 80] > 8
    assert err["trapezoid", 80] < err["end", 80] / 5


def test_new_contact_starts_its_spring_from_zero_stiffness(yade):
    """A contact's first shear increment is taken with the mean of k_s = 0 (zero overlap, where it starts) and
    k_s at its first overlap."""
    from yade import utils
    from yade.wrapper import FrictMat, Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD
    from yade_nsd import scenes
    O = yade.O
    O.reset()
    mat = O.materials.append(FrictMat(young=1e7, poisson=0.3, density=2500, frictionAngle=1.2))
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=mat))
    s = O.bodies.append(utils.sphere((0, 0, 1.0005e-3), 1e-3, material=mat))
    O.bodies[s].state.vel = (0.01, 0, -0.1)
    O.engines = scenes.engines(Ip2_FrictMat_FrictMat_NSDPhys(), Law2_ScGeom_NSDPhys_NSD(), gravity=(0, 0, 0))
    O.dt = 1e-7
    for _ in range(100000):
        O.step()
        if O.interactions.has(0, s) and O.interactions[0, s].isReal:
            break
    i = O.interactions[0, s]
    ks = i.phys.kso * math.sqrt(i.geom.penetrationDepth)
    assert i.phys.ks == pytest.approx(ks, rel=1e-12)
    assert i.geom.shearInc.norm() > 0
    for k in range(3):
        assert i.phys.shearForce[k] == pytest.approx(-0.5 * ks * i.geom.shearInc[k], rel=1e-12, abs=1e-30)
