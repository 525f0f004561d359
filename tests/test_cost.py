# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The accuracy-vs-cost study: the generic layer (yade_nsd.study.cost) on hand-made rows whose
answer is known, the policy spelling of DepthTimeStepper with a collision tolerance, and two problems of the
study checked against physics: a settled column is exact to its settling tolerance at any stable step (a
static state of the discrete equations is the continuous one's), and a pulse arrives at the bottom of a
loaded column when the long-wave speed of the Hertz chain says.
"""
import math

import pytest

from yade_nsd import policies
from yade_nsd.study import cost


def _row(policy, cpu, err, stable=True, dt=1.0, case="c"):
    return cost.row("p", case, policy, dt, 1.0, 10, 1.0, cpu, err, "rel", stable)


ROWS = [_row("fixed:1", 1.0, 0.5), _row("fixed:0.5", 2.0, 0.1), _row("depth", 1.5, 0.2), _row("fixed:0.2", 5.0, 0.01),
        _row("rayleigh:0.2", 3.0, 0.2), _row("gsts", 0.5, 0.9, stable=False)]


def test_pareto_keeps_the_non_dominated_stable_rows():
    front = cost.pareto(ROWS)
    # gsts is cheapest but unstable; rayleigh:0.2 costs more than depth for the same error
    assert [r["policy"] for r in front] == ["fixed:1", "depth", "fixed:0.5", "fixed:0.2"]


def test_pareto_is_per_case():
    rows = ROWS + [_row("depth", 0.1, 0.9, case="other")]
    front = cost.pareto(rows)
    assert [r["policy"] for r in front if r["case"] == "other"] == ["depth"]
    assert len([r for r in front if r["case"] == "c"]) == 4


def test_to_reach_takes_the_cheapest_stable_row_and_its_cost_against_the_limit():
    reach = {t["target"]: t for t in cost.to_reach(ROWS, targets=(0.3, 0.05, 1e-3))}
    assert reach[0.3]["policy"] == "depth" and reach[0.3]["cost_vs_limit"] == pytest.approx(1.5)
    assert reach[0.05]["policy"] == "fixed:0.2" and reach[0.05]["cost_vs_limit"] == pytest.approx(5.0)
    assert reach[1e-3]["policy"] == "-" and math.isnan(reach[1e-3]["cost_vs_limit"])
    assert all(t["limit_policy"] == "fixed:1" for t in reach.values())


def test_the_limit_is_the_largest_stable_fixed_step_when_fixed_1_is_unstable():
    rows = [_row("fixed:1", 1.0, 2.0, stable=False)] + ROWS[1:]
    reach = cost.to_reach(rows, targets=(0.3,))[0]
    assert reach["limit_policy"] == "fixed:0.5" and reach["cost_vs_limit"] == pytest.approx(1.5 / 2.0)


def test_scaling_finds_the_order_of_hand_made_errors():
    second = [_row(f"fixed:{F:g}", 1 / F, 3.0 * F ** 2, dt=F) for F in (1.0, 0.5, 0.2, 0.1)]
    first = [_row(f"fixed:{F:g}", 1 / F, 0.5 * F, dt=F, case="d") for F in (1.0, 0.5, 0.2, 0.1)]
    orders = {s["case"]: s["order"] for s in cost.scaling(second + first)}
    assert orders["c"] == pytest.approx(2.0) and orders["d"] == pytest.approx(1.0)


def test_rows_read_back_from_csv_give_the_same_answers(tmp_path):
    from yade_nsd.study import report
    path = tmp_path / "cost.csv"
    report.write_csv(str(path), cost.COST_COLUMNS, ROWS)
    _, back = report.read_csv(str(path))
    assert [r["policy"] for r in cost.pareto(back)] == [r["policy"] for r in cost.pareto(ROWS)]


def test_a_problem_registers_with_one_line(monkeypatch):
    """A problem of another module (e.g. accuracy_beds) is one entry of PROBLEMS: a 'module:function' string or
    the function; without a cases() attribute its progress has no ETA."""
    monkeypatch.setitem(cost.PROBLEMS, "hand", "yade_nsd.study.cost:_hand_made_rows_for_tests")
    monkeypatch.setattr(cost, "_hand_made_rows_for_tests", lambda grid, progress=None: ROWS, raising=False)
    assert cost.problem("hand")("quick") == ROWS
    assert "hand" in cost.parse_problems("all") and cost.case_count("hand", "quick") is None


def test_unknown_problem_and_policy_name_the_attribute():
    with pytest.raises(ValueError, match="problem must be one of"):
        cost.parse_problems("collision,nope")
    with pytest.raises(ValueError, match="collisionTolerance"):
        policies.parse("depthtol:2")
    with pytest.raises(ValueError, match="depthtol.*collisionTolerance"):
        policies.parse("depthtol")


def test_depthtol_spelling_round_trips():
    for name in ("depthtol:0.01", "depthtol:0.001@10"):
        assert policies.parse(name).name == name
    assert [p.name for p in policies.parse_list(",".join(policies.TOLERANCES))] == list(policies.TOLERANCES)
    from yade_nsd.study import benchmarks
    assert "/" not in benchmarks.job_suffix("depthtol:0.01@10")


def test_depthtol_installs_the_tolerance(yade):
    from yade_nsd.study import accuracy
    accuracy.build("sphere-wall", 0.5, 1e-6, 0.3)
    pol = policies.parse("depthtol:0.01")
    pol.install()
    assert pol.stepper().collisionTolerance == pytest.approx(0.01)


@pytest.mark.parametrize("fraction", [0.9, 0.3])
def test_settled_column_is_exact_to_its_settling_tolerance(yade, fraction):
    """Equilibrium to SETTLE_TOL (every sphere's static imbalance below SETTLE_TOL x its weight) puts each
    contact force within SETTLE_TOL of i m g, hence each overlap within (2/3) SETTLE_TOL of the analytic
    one, whatever the (stable) step."""
    from yade_nsd.study import accuracy_column as ac
    N = 10
    limit = ac.column_limit(N, ac.EN_SETTLED)
    r = ac.settled(N, f"fixed:{fraction}", limit)
    assert r["stable"] and r["settled"], r
    assert r["error"] <= (2 / 3) * ac.SETTLE_TOL * 1.01, r


def test_pulse_arrives_when_the_chain_predicts(yade):
    """Against the linearised chain solved by its modes (independent of the integrator): the step's error
    (second order: about 1e-4 at 0.3 of the limit) and the pulse's nonlinearity (its force is 1 % of the top
    contact's load, which stiffens the top contacts by 1/3 % and only those) leave a difference below 1e-3.
    Against the continuum long-wave prediction sum sqrt(m/k_i): the front of a discrete chain is dispersive,
    its half-rise comes early by about 0.25 (2N)^(-2/3) (1.6 % at N = 30, uniform chain; the stiffness varies
    fast near the top, k_i ~ i^(1/3), so 1.5 x that is allowed), and early, never late."""
    from yade_nsd.study import accuracy_column as ac
    N = 30
    limit = ac.column_limit(N, 1.0)
    r = ac.pulse_run(N, "fixed:0.3", limit)
    assert r["stable"]
    assert r["t_arrival"] == pytest.approx(ac.linear_chain_arrival(N), rel=1e-3)
    t_chain = ac.chain_time(N)
    assert 0 < (t_chain - r["t_arrival"]) / t_chain < 1.5 * 0.25 * (2 * N) ** (-2 / 3)
