# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Exact leapfrog stability limit (yade_nsd.stability): closed forms, brute force, and YADE columns.

Single dof, YADE's leapfrog with the dashpot seeing v_{n-1/2} (x'' = -w^2 x - 2 z w x'):
    v_{n+1/2} = (1 - 2 z a) v_{n-1/2} - w^2 dt x_n,   x_{n+1} = x_n + dt v_{n+1/2},   a = w dt,
so the amplification matrix has trace T = 2 - a^2 - 2 z a and determinant D = 1 - 2 z a. Jury's
conditions for lam^2 - T lam + D: |D| <= 1 gives a <= 1/z; 1 - T + D >= 0 gives a^2 >= 0; 1 + T + D >= 0
gives a^2 + 4 z a - 4 <= 0, i.e. a <= 2 (sqrt(1+z^2) - z), which is always below 1/z. Hence
    dt_crit = (2/w) (sqrt(1+z^2) - z),
the formula of docs/physics.md §9: it is exact for this scheme (instability through lam = -1).
"""
import math

import numpy as np
import pytest

from yade_nsd import analytic, stability

R, E, NU, RHO, G = 0.5e-3, 1e7, 0.3, 2500.0, 9.81
N_COLUMN, EN = 20, 0.5


# --------------------------------------------------------------------------------------------------
# pure numpy / scipy

def _scalar_leapfrog_grows(w, z, dt, steps=10**5):
    """Iterate YADE's scalar recurrence from x=1, v=0; return (grew, max |x|)."""
    x, v, top = 1.0, 0.0, 1.0
    for _ in range(steps):
        v += dt * (-w * w * x - 2 * z * w * v)  # the dashpot sees v_{n-1/2}
        x += dt * v
        ax = abs(x)
        if ax > top:
            top = ax
            if top > 1e100:
                return True, top
    return top > 1e6, top


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 1.0, 3.0])
def test_single_dof_limit_closed_form_and_brute_force(zeta):
    m, k = 2.0e-3, 50.0
    w = math.sqrt(k / m)
    c = 2 * m * w * zeta
    dt = stability.critical_dt(np.array([m]), np.array([[k]]), np.array([[c]]))
    exact = (2 / w) * (math.sqrt(1 + zeta**2) - zeta)
    assert dt == pytest.approx(exact, rel=1e-9)
    assert stability.single_mode_critical_dt(w, zeta) == pytest.approx(exact, rel=1e-12)
    if zeta == 0:
        assert dt == pytest.approx(2 / w, rel=1e-9)
    # the 2x2 matrix, its closed-form spectral radius, and the spectral-radius root agree
    for f in (0.9, 1.1):
        rho = np.abs(np.linalg.eigvals(stability.single_mode_matrix(w, zeta, f * dt))).max()
        assert stability.leapfrog_amplification(w, zeta, f * dt) == pytest.approx(rho, rel=1e-9)
    assert stability.critical_dt_spectral(np.array([m]), np.array([[k]]), np.array([[c]])) == pytest.approx(dt, rel=1e-6)
    # brute force: bounded just below, growing just above
    grew, top = _scalar_leapfrog_grows(w, zeta, 0.99 * dt)
    assert not grew and top < 100, f"0.99x: max |x| = {top:g}"
    grew, top = _scalar_leapfrog_grows(w, zeta, 1.01 * dt)
    assert grew, f"1.01x: max |x| = {top:g}"


@pytest.mark.parametrize("N", [10, 100, 1000])
def test_uniform_chain_undamped_limit_is_analytic(N):
    m, k = 1.3e-6, 200.0
    omega = stability.uniform_column_omegas(N, k, m)
    # the formula is the chain's spectrum (checked where a dense eigen-solve is cheap)
    if N <= 100:
        M, K, _ = stability.column_matrices(N, m, np.full(N, k))
        np.testing.assert_allclose(np.sqrt(np.linalg.eigvalsh(K / m)), omega, rtol=1e-9)
    dt = stability.critical_dt(stability.column_matrices(N, m, np.full(N, k)), method="dense")
    assert dt == pytest.approx(2 / omega.max(), rel=1e-9)


def test_undamped_sparse_chain_of_10000_takes_the_undamped_bound():
    """C = 0 through ARPACK (the 1-D benchmark's en = 1, N = 1e4 case): the limit is the undamped bound
    2/omega_max itself, not a root search in the empty bracket lo = hi (brentq failed there when
    ARPACK's rounding put f(hi) above 0)."""
    N, m = 10**4, 1.3e-6
    k = 200.0 * np.sqrt(np.arange(1, N + 1) / N)  # depth-like stiffening, as in a settled column
    M = stability.column_matrices(N, m, k, sparse=True)
    assert stability.critical_dt(M, method="sparse") == stability.undamped_critical_dt(M, method="sparse")


def test_sparse_path_agrees_with_dense_at_N1000():
    N, m = 1000, 1.3e-6
    rng = np.random.default_rng(7)
    k = 200.0 * np.sqrt(np.arange(1, N + 1) / N) * rng.uniform(0.9, 1.1, N)  # depth-like stiffening
    c = 0.3 * np.sqrt(k * m)
    dense = stability.critical_dt(stability.column_matrices(N, m, k, c, sparse=False), method="dense")
    sparse = stability.critical_dt(stability.column_matrices(N, m, k, c, sparse=True), method="sparse")
    assert sparse == pytest.approx(dense, rel=1e-6)
    undamped_d = stability.critical_dt(stability.column_matrices(N, m, k, sparse=False), method="dense")
    undamped_s = stability.critical_dt(stability.column_matrices(N, m, k, sparse=True), method="sparse")
    assert undamped_s == pytest.approx(undamped_d, rel=1e-6)
    assert dense < undamped_d


def test_non_modal_damping_matches_spectral_radius():
    """Damping not diagonal in the modes: the Q(dt) root equals the spectral-radius root of the full
    2n x 2n leapfrog matrix, and rho crosses 1 there."""
    N, m = 30, np.linspace(1.0, 2.0, 30)
    rng = np.random.default_rng(3)
    k, c = rng.uniform(50, 200, N), rng.uniform(0, 3, N)
    mats = stability.column_matrices(N, m, k, c)
    dt = stability.critical_dt(mats)
    assert stability.critical_dt_spectral(mats) == pytest.approx(dt, rel=1e-6)
    assert stability.spectral_radius(*mats, 0.999 * dt) <= 1 + 1e-9
    assert stability.spectral_radius(*mats, 1.001 * dt) > 1 + 1e-5
    dt_c, x = stability.critical_mode(mats)
    # the critical mode solves (dt^2 K + 2 dt C - 4 M) x = 0
    Q = dt_c**2 * mats.K + 2 * dt_c * mats.C - 4 * mats.M
    assert np.abs(Q @ x).max() < 1e-9 * np.abs(4 * mats.M @ x).max()


# --------------------------------------------------------------------------------------------------
# YADE

def _column_by_hand(N):
    """M, K, C of the settled column of docs/physics.md §6 and §9: tangent stiffness 1.5 Kn sqrt(d) and the NSD
    dashpot eta d^(1/4), eta = Pi sqrt(m_r Kn) with Pi from the independent scipy calibration."""
    from yade_nsd import restitution
    m = analytic.sphere_mass(R, RHO)
    Kn = analytic.sphere_pair_kn(R, E, NU)
    Kn_floor = analytic.floor_kn(R, E, NU)  # flat floor, same material
    d = analytic.static_column_overlaps(N, m, G, Kn, Kn_floor)
    kn = np.append(np.full(N - 1, Kn), Kn_floor)
    mr = np.append(np.full(N - 1, m / 2), m)
    eta = restitution.damping_for(EN) * np.sqrt(mr * kn)
    return stability.column_matrices(N, m, 1.5 * kn * np.sqrt(d), eta * d**0.25), d


@pytest.fixture(scope="module")
def settled_column():
    """A settled NSD column (N=20, en=0.5), saved in YADE's memory slot 'stability-column'."""
    import yade
    from yade_nsd import scenes
    mats, _ = _column_by_hand(N_COLUMN)
    # settle with a step well inside the limit (Cundall damping 0.5 for settling only)
    dt_settle = 0.3 * stability.undamped_critical_dt(mats)
    ids = scenes.column_1d(N_COLUMN, radius=R, material=scenes.Material(E, NU, RHO), en=EN, damping=0.5, g=G,
                           dt=dt_settle)
    for _ in range(200):
        yade.O.run(500, True)
        if yade.utils.unbalancedForce() < 1e-7:
            break
    else:
        raise AssertionError(f"column did not settle: unbalancedForce={yade.utils.unbalancedForce()}")
    # ScGeom.penetrationDepth is not saved (NaN after loadTmp until the next step): keep it here
    d_min = min(I.geom.penetrationDepth for I in yade.O.interactions)
    yade.O.saveTmp("stability-column")
    return ids, mats, d_min


def test_scene_limit_matches_hand_built_column(yade, settled_column):
    ids, mats, _ = settled_column
    yade.O.loadTmp("stability-column")
    sm = stability.scene_matrices(yade.O)
    assert sm.M.shape == (N_COLUMN, N_COLUMN)
    assert sorted(b for b, _ in sm.dofs) == sorted(ids) and {c for _, c in sm.dofs} == {"z"}
    dt_scene = stability.scene_critical_dt(yade.O)
    dt_hand = stability.critical_dt(mats)
    assert dt_scene == pytest.approx(dt_hand, rel=1e-3)
    # and the full 2n x 2n spectral radius puts the limit at the same place
    assert stability.critical_dt_spectral(sm[:3]) == pytest.approx(dt_scene, rel=1e-6)
    # damping lowers the limit (docs/physics.md §9): e = 0.5 costs about a quarter of the step (0.725 at N = 20)
    ratio = dt_scene / stability.undamped_critical_dt(sm[:3])
    assert 0.65 < ratio < 0.8


def _kinetic(yade, ids):
    return sum(0.5 * yade.O.bodies[i].state.mass * yade.O.bodies[i].state.vel[2] ** 2 for i in ids)


def _run_perturbed(yade, ids, d_min, factor, steps):
    """From the settled column, without numerical damping, at factor x the exact limit: excite the
    critical mode with displacements ~1e-4 of the smallest overlap and follow the kinetic energy.
    Returns (KE0, KE history every 10 steps)."""
    yade.O.loadTmp("stability-column")
    sm = stability.scene_matrices(yade.O)
    dt_c, x = stability.critical_mode(sm[:3])
    yade.O.engines[-1].damping = 0.0          # NewtonIntegrator: the nonlinear NSD column alone
    yade.O.dt = factor * dt_c
    # the mode flips sign every step: |v| = 2 |x| / dt
    v = x / np.abs(x).max() * 2 * 1e-4 * d_min / yade.O.dt
    for (body, _), vi in zip(sm.dofs, v):
        yade.O.bodies[body].state.vel = (0, 0, float(vi))
    ke0 = _kinetic(yade, ids)
    hist = []
    for n in range(steps):
        yade.O.step()
        if n % 10 == 9:
            hist.append(_kinetic(yade, ids))
            if hist[-1] > 1e8 * ke0:  # clearly blown up: no need to go on
                break
    return ke0, np.array(hist)


def test_nonlinear_column_stable_below_and_unstable_above_limit(yade, settled_column):
    ids, _, d_min = settled_column
    ke0, below = _run_perturbed(yade, ids, d_min, 0.95, 3000)
    assert len(below) == 300
    assert below.max() < 10 * ke0, f"0.95x: max KE / KE0 = {below.max() / ke0:.3g}"
    assert below[-1] < ke0, f"0.95x: final KE / KE0 = {below[-1] / ke0:.3g} (the dashpots should damp it)"
    ke0, above = _run_perturbed(yade, ids, d_min, 1.05, 3000)
    assert above.max() > 1e6 * ke0, f"1.05x: max KE / KE0 = {above.max() / ke0:.3g} in {10 * len(above)} steps"


def test_frictional_sphere_on_floor_includes_rotation(yade):
    """Rotational dofs enter with friction: a sphere resting on the floor has the normal mode
    (kn, cn) and the tangential spring ks coupling x with the rotation about y (lever arm rho):
    omega_t^2 = ks (1/m + rho^2/I) per horizontal direction."""
    from yade_nsd import scenes
    ids = scenes.column_1d(1, radius=R, material=scenes.Material(E, NU, RHO, friction=0.5), en=EN, damping=0.5, g=G)
    b = yade.O.bodies[ids[0]]
    b.state.blockedDOFs = ""
    for _ in range(100):
        yade.O.run(500, True)
        if yade.utils.unbalancedForce() < 1e-7:
            break
    I = yade.O.interactions[0, ids[0]]
    kn, ks, cn = I.phys.kn, I.phys.ks, I.phys.cn
    assert ks > 0
    m, inertia = b.state.mass, b.state.inertia[0]
    rho = (b.state.pos - I.geom.contactPoint).norm()
    sm = stability.scene_matrices(yade.O)
    # the spin about the normal meets no stiffness (no rolling or twisting resistance): dropped
    assert sorted(c for _, c in sm.dofs) == ["rx", "ry", "x", "y", "z"]
    wn = math.sqrt(kn / m)
    dt_normal = stability.single_mode_critical_dt(wn, cn / (2 * m * wn))
    dt_tangential = 2 / math.sqrt(ks * (1 / m + rho**2 / inertia))
    assert stability.scene_critical_dt(yade.O) == pytest.approx(min(dt_normal, dt_tangential), rel=1e-9)
    # friction=False: the normal spring alone
    assert stability.scene_matrices(yade.O, friction=False).dofs == [(ids[0], "z")]
    assert stability.scene_critical_dt(yade.O, friction=False) == pytest.approx(dt_normal, rel=1e-9)
