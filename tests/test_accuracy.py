# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Accuracy of binary collisions against the number of steps per contact (yade_nsd.study.accuracy).

Predictions tested: dimensional analysis (a Hertz collision resolved with n steps is the same
dimensionless problem for any pair, speed and stiffness, so its errors depend on n, en, xi and the onset
phase only); the order of convergence (first order in 1/n for a damped contact, whose dashpot sees the
half-step velocity and whose start and end fall on step boundaries; faster for an elastic one); and the
steps needed for a tolerance, checked on onset phases not used to find them.
"""
import pytest

from yade_nsd.study import accuracy


def test_errors_depend_on_steps_per_contact_only(yade):
    ref = accuracy.errors("sphere-wall", 0.5, 10, en=0.5, nphases=8)
    pair = accuracy.errors("sphere-sphere", 0.5, 10, en=0.5, nphases=8)
    fast = accuracy.errors("sphere-wall", 5.0, 10, en=0.5, nphases=8)
    for r in (pair, fast):
        assert r["e_worst"] == pytest.approx(ref["e_worst"], rel=1e-6)
        assert r["e_mean"] == pytest.approx(ref["e_mean"], rel=1e-6)
    assert fast["dt"] < ref["dt"]  # the same n is a smaller step at a higher speed (t_c ~ v^-1/5)


@pytest.mark.slow
def test_damped_collisions_converge_at_first_order(yade):
    ns = [20, 40, 80, 160]
    errs = [accuracy.errors("sphere-sphere", 0.5, n, en=0.3, xi=0.25, nphases=12)["e_err_worst"] for n in ns]
    p, _ = accuracy.convergence_order(ns, errs)
    assert 0.85 < p < 1.3, (p, errs)


def test_elastic_collisions_converge_faster(yade):
    ns = [20, 40, 80, 160]
    errs = [accuracy.errors("sphere-sphere", 0.5, n, en=1.0, nphases=12)["e_err_worst"] for n in ns]
    p, _ = accuracy.convergence_order(ns, errs)
    assert p > 1.8, (p, errs)


def test_a_coarse_step_creates_energy(yade):
    """At the linear stability limit of the collision's peak stiffness (about 2 steps per contact) the
    realised restitution of an elastic collision is far above 1: stable is not accurate."""
    r = accuracy.errors("sphere-wall", 0.5, 2.2, en=1.0, nphases=20)
    assert r["dt_over_peak_limit"] < 1
    assert r["e_worst"] > 1.5


@pytest.mark.slow
@pytest.mark.parametrize("en", [0.3, 0.9])
def test_steps_needed_hold_on_fresh_phases(yade, en):
    tol = 0.01
    n, err = accuracy.steps_needed(tol, en=en, nphases=20, seed=1)
    assert err <= tol
    fresh = accuracy.errors("sphere-sphere", 2.0, n, en=en, nphases=20, seed=7)["e_err_worst"]
    assert fresh <= 1.2 * tol
    coarser = accuracy.errors("sphere-sphere", 2.0, n / 1.5, en=en, nphases=20, seed=7)["e_err_worst"]
    assert coarser > tol  # n is not needlessly fine


def test_bad_input_names_the_attribute(yade):
    with pytest.raises(ValueError, match="pair"):
        accuracy.errors("sphere-cube", 0.5, 10)
    with pytest.raises(ValueError, match="n must be"):
        accuracy.errors("sphere-wall", 0.5, 0)
    with pytest.raises(ValueError, match="phase"):
        accuracy.build("sphere-wall", 0.5, 1e-6, 1.5)


@pytest.mark.slow
def test_cli_quick_writes_its_outputs(tmp_path):
    import csv
    import math
    import subprocess
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([str(root / "scripts" / "yade-nsd"), "-n", "-x", str(root / "scripts" / "study" / "accuracy.py"), "--quick",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = list(csv.DictReader(open(tmp_path / "collisions.csv")))
    assert tuple(rows[0]) == accuracy.COLLISION_COLUMNS
    assert all(math.isfinite(float(x[c])) for x in rows for c in ("steps_per_contact", "e_mean", "e_worst"))
    steps = list(csv.DictReader(open(tmp_path / "steps_needed.csv")))
    # each extra digit costs more steps: the steps needed grow as the tolerance falls
    for en in {s["en"] for s in steps}:
        n = [float(s["steps_needed"]) for s in sorted((s for s in steps if s["en"] == en), key=lambda s: -float(s["tolerance"]))]
        assert n == sorted(n) and n[-1] > n[0]
    assert (tmp_path / "collision_errors.png").exists() and "DepthTimeStepper" in (tmp_path / "summary.md").read_text()
    # the study's generic output (cost.py): every registered problem, with the schema's columns
    from yade_nsd.study import cost
    rows = list(csv.DictReader(open(tmp_path / "cost.csv")))
    assert tuple(rows[0]) == cost.COST_COLUMNS
    assert {r["problem"] for r in rows} == set(cost.PROBLEMS)
    assert all(float(r["cpu_per_sim_s"]) > 0 for r in rows if r["stable"] == "True")
    reach = list(csv.DictReader(open(tmp_path / "to_reach.csv")))
    assert tuple(reach[0]) == cost.TO_REACH_COLUMNS
    for name in cost.PROBLEMS:
        assert (tmp_path / f"cost_{name}.png").exists()
    assert (tmp_path / "pareto.png").exists() and (tmp_path / "pulse.csv").exists()


def test_cli_names_a_bad_problem(tmp_path):
    import subprocess
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([str(root / "scripts" / "yade-nsd"), "-n", "-x", str(root / "scripts" / "study" / "accuracy.py"), "--quick",
                        "--problems", "collision,nope", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode != 0 and "nope" in r.stdout + r.stderr


def test_depth_stepper_collisions_do_not_create_energy(yade):
    """No energy from a collision (e up to 1.04 if loading contacts were linearised at their current small
    overlap and a collision started at the step chosen before it existed)."""
    r = accuracy.depth_stepper_collision("sphere-sphere", 0.5, 1.0, 0.25, nphases=20)
    assert r["e_worst"] <= 1.01
