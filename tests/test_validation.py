# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Chung & Ooi's impact benchmark (yade_nsd.study.validation), the quick grid of scripts/study/validation.py run through its
functions: the NSD law at the benchmark's fine step (0.01 x the Rayleigh time, several hundred steps per
contact) against Hertz's solution, its restitution target and the rigid-body solution of gross sliding;
DepthTimeStepper's default against over-restitution at every onset phase.

Predictions: Hertz's elastic impact (largest overlap, largest force, contact time; the values checked here once
against the quadrature of the energy integral, not the closed forms the module uses); the realised restitution
equals en (the calibration of Ip2_FrictMat_FrictMat_NSDPhys: the law's own no-attraction convention); above tan
theta = 7/2 mu (1+e) a solid sphere slides throughout, so the tangential impulse is mu times the normal one:
et = 1 - mu (1+e)/tan theta and omega' R/(v sin theta) = 5/2 mu (1+e)/tan theta. Tolerances: 0.1 % (elastic),
0.5 % (restitution), 1 % (sliding: the contact point lies at the plane, R - d from the centre, which the rigid-body
solution's lever arm R leaves out, 0.2 % of the spin here).
"""
import math

import pytest

from yade_nsd.study import validation as V

QUICK = V.GRIDS["quick"]


@pytest.fixture(scope="module")
def quick():
    """The quick grid's rows of the four tests (first material each), by test, in one OpenMP thread as at -j1
    (pytest's YADE has 2, and on a loaded machine the barriers of their loops cost many times the two-body steps;
    omp_set_num_threads acts on the calling thread, which takes every step: validation runs O.step())."""
    import ctypes
    from yade import O
    gomp = ctypes.CDLL("libgomp.so.1")
    before = gomp.omp_get_max_threads()
    gomp.omp_set_num_threads(1)
    try:
        rows = {1: V.test1_rows(QUICK["configs"]), 2: V.test2_rows(QUICK["configs"]),
                3: V.test3_rows(QUICK["configs"], QUICK["ens"]), 4: V.test4_rows(QUICK["configs"], QUICK["angles"])}
    finally:
        gomp.omp_set_num_threads(before)
    yield rows
    O.reset()


def _rows(rows, config, **match):
    out = [r for r in rows if r["config"] == config and all(r[k] == v for k, v in match.items())]
    assert out, (config, match)
    return out


@pytest.mark.parametrize("test", [1, 2])
def test_hertz_values_match_the_energy_integral(test):
    """The analytic side: d_max from m_r u^2/2 = 2/5 Kn d^(5/2), and t_c = 2 int_0^dmax dd / sqrt(u^2 - 4/5 Kn
    d^(5/2) / m_r) (quadrature), against validation.hertz's closed forms."""
    from scipy.integrate import quad
    imp = V.Impact(test)
    Kn, mr = imp.kn_mr()
    u = imp.vn
    d = (2.5 * 0.5 * mr * u * u / Kn) ** 0.4
    # x = d/d_max: t_c = 2 d_max/u int_0^1 dx / sqrt(1 - x^(5/2)) (integrable singularity at 1)
    I, _ = quad(lambda x: 1 / math.sqrt(1 - x ** 2.5), 0, 1, limit=200)
    h = V.hertz(imp)
    assert h["max_overlap"] == pytest.approx(d, rel=1e-12)
    assert h["max_force"] == pytest.approx(Kn * d ** 1.5, rel=1e-12)
    assert h["contact_time"] == pytest.approx(2 * d / u * I, rel=1e-7)


@pytest.mark.slow
@pytest.mark.parametrize("test", [1, 2])
def test_elastic_impact_matches_hertz_at_the_fine_step(quick, test):
    (r,) = _rows(quick[test], "nsd")
    assert r["steps"] > 200  # the benchmark's fine step resolves the contact
    for col in ("err_overlap", "err_force", "err_time"):
        assert abs(r[col]) <= 1e-3, (col, r[col])
    assert r["e"] == pytest.approx(1.0, abs=1e-3)  # elastic


def test_restitution_at_the_fine_step(quick):
    rows = _rows(quick[3], "nsd")
    assert sorted(r["en"] for r in rows) == sorted(QUICK["ens"])
    for r in rows:
        assert r["en"] >= 0.2
        assert abs(r["err_e"]) <= 5e-3, (r["en"], r["e"])


def test_oblique_gross_sliding_matches_the_rigid_body_solution(quick):
    rows = _rows(quick[4], "nsd", regime="sliding")
    threshold = V.sliding_threshold(V.SETUPS[4]["mu"], V.TEST4_EN)
    assert sorted(r["angle"] for r in rows) == [a for a in QUICK["angles"] if a > threshold]
    assert len(rows) >= 4
    for r in rows:
        t = math.tan(math.radians(r["angle"]))
        q = V.SETUPS[4]["mu"] * (1 + V.TEST4_EN)
        assert abs(r["et"] / (1 - q / t) - 1) <= 1e-2, (r["angle"], r["et"])
        assert abs(r["omega"] / (2.5 * q / t) - 1) <= 1e-2, (r["angle"], r["omega"])


def test_sliding_spin_deficit_is_the_wall_contact_points_lever_arm(quick):
    """Sharper than 1 %: YADE's sphere-wall contact point is the centre projected on the plane, R - d from the
    centre, so the friction torque's arm is R - d where the rigid-body solution has R: the spin falls short by the
    force-weighted mean overlap over R, <d>_F / R = (d_max / R) int x^(5/2) w / int x^(3/2) w, w = (1 - x^(5/2))^(-1/2)
    over the elastic Hertz impact (quadrature), while et, which the torque does not enter, is exact."""
    from scipy.integrate import quad
    w = lambda x, p: x ** p / math.sqrt(1 - x ** 2.5)  # noqa: E731
    ratio = quad(w, 0, 1, args=(2.5,), limit=200)[0] / quad(w, 0, 1, args=(1.5,), limit=200)[0]
    for r in _rows(quick[4], "nsd", regime="sliding"):
        imp = V.Impact(4, r["material"], en=V.TEST4_EN, angle=r["angle"])
        deficit = -ratio * V.hertz(imp)["max_overlap"] / imp.radius
        assert deficit < -3e-4  # what the check resolves
        assert r["err_omega_an"] == pytest.approx(deficit, abs=1e-4), r["angle"]
        assert abs(r["err_et_an"]) <= 1e-4, r["angle"]


@pytest.mark.parametrize("phase", V.phase_grid(V.PHASES))  # phase 0: created exactly in touch, as the benchmark
def test_default_stepper_never_over_restitutes(quick, phase):
    rows = _rows(quick[3], "nsd-default", phase=phase)
    assert len(rows) == len(QUICK["ens"])
    for r in rows:
        assert r["e"] <= r["en"] * 1.005, (r["en"], r["e"], r["steps"])
