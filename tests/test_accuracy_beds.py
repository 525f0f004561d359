# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The 3-D problems of the accuracy study (yade_nsd.study.accuracy_beds), quick sizes.

Predictions tested:
* energy balance of an elastic, frictionless bed in motion: YADE's tracker books the kinetic energy at the
  half-step velocity v_(n-1/2) and the elastic energy and the work of gravity at x_n, so its total differs from
  a conserved one by (dt/2) sum_i F_i.v_i (plus O(dt^2)): first order in dt, bounded over the run. The leapfrog's
  own energy, with the kinetic energy taken at v_n, has the second-order error of a symplectic integrator
  (a Hertz contact's force ~ d^(3/2) starts without a jump, so the onset on a step boundary costs less).
* pour: the trajectories converge as the step falls (dashpot and Coulomb slip see half-step velocities and
  contacts start on step boundaries: first order expected), at a time before chaos decorrelates them.
"""
import ctypes
import math

import pytest

from yade_nsd.study import accuracy_beds as ab


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """The runs in one OpenMP thread, as at -j1: pytest's YADE has 2, NewtonIntegrator's loops ignore
    Engine.ompThreads, and on a loaded machine their barriers cost 10x the steps (measured: the quick grids took
    > 4.7 CPU min instead of 18 s). omp_set_num_threads acts on the calling thread only, so every step is taken
    by O.step() in this one (RUN_MIN: no O.run thread)."""
    gomp = ctypes.CDLL("libgomp.so.1")
    before, run_min = gomp.omp_get_max_threads(), ab.RUN_MIN
    gomp.omp_set_num_threads(1)
    ab.RUN_MIN = 10**12
    yield
    gomp.omp_set_num_threads(before)
    ab.RUN_MIN = run_min


def _fixed(rows):
    return {r["dt_over_limit"]: r for r in rows if r["policy"].startswith("fixed:")}


@pytest.mark.slow
def test_energy_error_of_the_tracker_falls_at_least_at_first_order(yade):
    rows = ab.energy_balance_cost_rows("quick")
    fixed = sorted(_fixed(rows).items())
    assert all(r["stable"] for _, r in fixed), fixed
    (x_fine, fine), (x_coarse, coarse) = fixed[0], fixed[-2]  # 0.1 and 0.4 x the limit: dt/4
    assert x_coarse / x_fine == pytest.approx(4, rel=1e-6)
    ratio = coarse["error"] / fine["error"]
    # at least first order: > 4^0.7 (a zero-order floor, energy created at contact onsets, would fall below); the
    # law's step shares and its dashpot work at the step's centre make it fall faster (10.2 measured: order 1.7)
    assert 4 ** 0.7 < ratio, (ratio, coarse["error"], fine["error"])


def test_synchronised_energy_error_is_second_order(yade):
    orders = [r for r in ab.energy_order_rows("quick") if r["kind"] == "synchronised pair"]
    finest = min(orders, key=lambda r: r["dt_over_limit_lo"])
    assert finest["order"] > 1.6, orders


@pytest.mark.slow
def test_pour_trajectory_converges(yade):
    """First order up to T_error, before chaos decorrelates the runs (there the order between the two finest steps
    is near 1 whatever the bed's seed); at the last sample time it scatters with the seed: the error only has to fall."""
    rows = ab.pour_trajectory_cost_rows("quick")
    fixed = sorted(_fixed(rows).items())
    assert all(r["stable"] for _, r in fixed), fixed
    (x1, r1), (x2, r2) = fixed[0], fixed[1]
    p = math.log(r2["error"] / r1["error"]) / math.log(x2 / x1)
    assert p > 0.8, (p, r1["error"], r2["error"])
    T = ab.GRIDS["quick"]["pour"][0]["T_error"]
    pairs = [r for r in ab.pour_order_rows("quick") if r["kind"] == "trajectory pair"]
    finest = {t: min((r for r in pairs if r["T"] == t), key=lambda r: r["dt_over_limit_lo"]) for t in {r["T"] for r in pairs}}
    assert finest[T]["order"] == pytest.approx(p)
    assert all(r["order"] > 0.8 for t, r in finest.items() if t <= T), finest
    assert all(r["order"] > 0 for r in finest.values()), finest


def test_rows_have_the_schema_columns(yade):
    for rows in (ab.energy_balance_cost_rows("quick"), ab.pour_trajectory_cost_rows("quick")):
        assert rows and all(tuple(r) == ab.COST_COLUMNS for r in rows)
        assert {r["policy"] for r in rows} >= set(ab.GRIDS["quick"]["policies"])
        assert all(r["cpu_per_sim_s"] > 0 and r["error"] >= 0 for r in rows if r["stable"])


def test_bad_input_names_the_attribute(yade):
    with pytest.raises(ValueError, match="grid"):
        ab.energy_balance_cost_rows("huge")
    with pytest.raises(ValueError, match="speed"):
        ab.elastic_bed(2, 2, speed=-1)
    ids = ab.pour(2, 2)
    with pytest.raises(ValueError, match="samples"):
        ab.run(ids, 0.01, samples=(0.02,))
