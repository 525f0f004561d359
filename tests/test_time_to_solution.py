# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The time-to-solution benchmark's logic on a tiny column (py/yade_nsd/study/time_to_solution.py,
scripts/study/bench_time_to_solution.py): the oracle's bracket, the table's columns and ratios, the RESULT line. No
timing is checked (a test may not time things on a shared machine)."""
import math
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")
RESULT_KEYS = {"wall_over_oracle_max", "wall_over_best_safe_peer_max", "stepper_share_default_max",
               "wall_over_accurate_oracle_max", "wall_over_best_accurate_peer_max"}


def tiny_scene():
    from yade_nsd.study import time_to_solution as T
    return T.Scene("column_1d", "nsd", steps=600, N=10)


def test_oracle_is_stable_and_the_next_larger_fraction_is_not(yade):
    from yade_nsd import verdict
    from yade_nsd.study import time_to_solution as T
    info, prep = T.prepare(tiny_scene())
    lo, hi = prep["oracle_fraction"], prep["oracle_unstable"]
    assert lo < hi <= lo * (1 + T.ORACLE_REL_TOL) * 1.0001
    ref = prep["ref"]
    # the reference ran 1/REFERENCE_FRACTION times the default's steps, to the same time
    assert ref["steps"] == pytest.approx(prep["default_steps"] / T.REFERENCE_FRACTION, rel=0.01)
    at = {f: T.run(info, "fixed:1", prep["duration"], f * prep["base_dt"], ref=ref) for f in (lo, hi)}
    assert at[lo]["verdict"] != verdict.UNSTABLE and at[hi]["verdict"] == verdict.UNSTABLE
    # to the same simulated time: a fixed step ends within its last step past it
    assert prep["duration"] * (1 - 1e-12) <= at[lo]["sim_time"] < prep["duration"] + lo * prep["base_dt"]
    # the oracle policy is that fixed fraction of the base step
    row = T.run(info, T.ORACLE, prep["duration"], prep["base_dt"], lo, ref)
    assert row["dt_mean"] == pytest.approx(lo * prep["base_dt"], rel=1e-12) and row["stepper_share"] == 0.0
    # the default runs its own steps again, from the same saved state; its stepper's share is a fraction
    d = T.run(info, T.DEFAULT, prep["duration"], prep["base_dt"], lo, ref)
    assert abs(d["steps"] - prep["default_steps"]) <= 1 and 0.0 < d["stepper_share"] < 1.0
    assert d["governing"] and math.isfinite(d["outcome_err"])


def test_rows_columns_ratios_and_result_line(yade, tmp_path):
    from yade_nsd import verdict
    from yade_nsd.study import report, time_to_solution as T
    names = (T.DEFAULT, "rayleigh:0.2", "pwave:0.3", T.ORACLE, T.ACCURATE)
    runs = []
    rows, prep = T.measure_scene(tiny_scene(), 1, names=names, runs_out=runs)
    assert [r["policy"] for r in rows][:3] == list(names[:3]) and rows[3]["policy"].startswith("oracle:")
    assert rows[4]["policy"] == f"accurate_oracle:{prep['accurate_fraction']:.3f}"
    assert len(runs) == len(names) and all(r["round"] == 0 for r in runs)
    by = {r["policy"]: r for r in rows}
    assert by[rows[3]["policy"]]["wall_over_oracle"] == 1.0 and by[rows[4]["policy"]]["wall_over_accurate_oracle"] == 1.0
    # the accurate oracle is no larger than the oracle, and as accurate as the default (its own run: one round)
    assert T.REFERENCE_FRACTION <= prep["accurate_fraction"] <= prep["oracle_fraction"] * 1.0001
    assert prep["default_err"] >= 0 and math.isfinite(prep["default_err"])
    peers = [by[p] for p in ("rayleigh:0.2", "pwave:0.3") if by[p]["verdict"] == verdict.STABLE]
    best = min(r["wall_s"] for r in peers)
    assert by[T.DEFAULT]["wall_over_best_safe_peer"] == pytest.approx(by[T.DEFAULT]["wall_s"] / best)
    T.write(str(tmp_path), rows, runs)
    cols, back = report.read_csv(str(tmp_path / "time_to_solution.csv"))
    assert tuple(cols) == T.COLUMNS and len(back) == len(rows)
    assert (tmp_path / "time_to_solution.png").stat().st_size > 0
    res = T.parse_result(T.result_line(back))
    assert set(res) == RESULT_KEYS
    assert res["wall_over_oracle_max"] == pytest.approx(by[T.DEFAULT]["wall_over_oracle"], rel=1e-3)
    assert res["wall_over_accurate_oracle_max"] == pytest.approx(by[T.DEFAULT]["wall_over_accurate_oracle"], rel=1e-3)


def test_best_safe_peer_is_a_stable_peer_not_the_default_nor_the_oracle():
    from yade_nsd.study import time_to_solution as T
    row = lambda p, w, v="stable": dict(scene="s", law="nsd", threads=1, policy=p, verdict=v, wall_s=w)
    rows = T.ratios([row("depth", 2.0), row("gsts:0.8@1", 0.5, "unstable"), row("pwave:0.3", 4.0),
                     row("rayleigh:0.2", 3.0, "energy_gain"), row("oracle:1.100", 1.0)])
    d = rows[0]
    assert d["wall_over_oracle"] == 2.0 and d["wall_over_best_safe_peer"] == 0.5  # pwave: the only stable peer
    with pytest.raises(ValueError, match="RESULT"):
        T.parse_result("wall_over_oracle_max=1")


def test_accurate_peer_and_oracle_are_selected_by_the_defaults_outcome_error():
    from yade_nsd.study import time_to_solution as T
    row = lambda p, w, err, v="stable": dict(scene="s", law="nsd", threads=1, policy=p, verdict=v, wall_s=w, outcome_err=err)
    rows = T.ratios([row("depth", 2.0, 0.01), row("gsts:0.8@1", 0.5, 0.001, "unstable"), row("gsts:0.8@100", 0.8, 0.03),
                     row("pwave:0.3", 4.0, 0.001), row("rayleigh:0.2", 1.6, 0.01), row("oracle:2.300", 1.0, 0.9, "energy_gain"),
                     row("accurate_oracle:1.200", 1.25, 0.009)])
    d = rows[0]
    # gsts@100 is the fastest stable peer, but less accurate than the default: rayleigh (error equal) is the best accurate one
    assert d["wall_over_best_safe_peer"] == 2.0 / 0.8 and d["wall_over_best_accurate_peer"] == 2.0 / 1.6
    # the oracles are neither peers nor each other
    assert d["wall_over_oracle"] == 2.0 and d["wall_over_accurate_oracle"] == 2.0 / 1.25
    assert rows[-1]["wall_over_accurate_oracle"] == 1.0 and rows[-2]["wall_over_oracle"] == 1.0
    # no accurate peer, no accurate oracle: nan, and the RESULT line says so
    rows = T.ratios([row("depth", 2.0, 0.0), row("pwave:0.3", 4.0, 0.001), row("oracle:1.000", 1.0, 0.5)])
    assert math.isnan(rows[0]["wall_over_best_accurate_peer"]) and math.isnan(rows[0]["wall_over_accurate_oracle"])
    res = T.parse_result(T.result_line(rows))
    assert set(res) == RESULT_KEYS and math.isnan(res["wall_over_accurate_oracle_max"]) and res["wall_over_oracle_max"] == 2.0
    # a row of a CSV written before the accurate fields: nan for them, the old fields kept
    old = [dict(r) for r in rows]
    for r in old:
        del r["wall_over_accurate_oracle"], r["wall_over_best_accurate_peer"]
    assert T.parse_result(T.result_line(old))["wall_over_best_safe_peer_max"] == 0.5


def test_accurate_oracle_bisection_on_synthetic_runs(monkeypatch):
    """accurate(): the largest fraction that is not unstable and no less accurate than the default, from runs whose
    verdict and outcome_err are given functions of the step (no YADE)."""
    from yade_nsd import verdict
    from yade_nsd.study import time_to_solution as T
    base, asked = 1e-5, []

    def fake_run(info, name, duration, base_dt, oracle_fraction=None, ref=None, max_steps=None, slot=None):
        if name == T.DEFAULT:
            return dict(verdict=verdict.STABLE, outcome_err=0.02)
        f = base_dt / base
        asked.append(f)
        # unstable above 2; energy_gain (not unstable) above 1.5; outcome error 0.05 f^2: 0.02 at f = 0.632
        return dict(verdict=verdict.UNSTABLE if f > 2 else verdict.ENERGY_GAIN if f > 1.5 else verdict.STABLE,
                    outcome_err=0.05 * f * f)

    monkeypatch.setattr(T, "run", fake_run)
    prep = dict(ref={}, base_dt=base, duration=1.0, default_steps=10)
    a = T.accurate(None, prep)
    assert a["default_err"] == 0.02
    f0 = math.sqrt(0.02 / 0.05)
    assert a["accurate_fraction"] <= f0 < a["accurate_unstable"] <= a["accurate_fraction"] * (1 + T.ORACLE_REL_TOL)
    assert a["accurate_trials"] == len(asked)
    # a default more accurate than any fraction above the reference's: the search ends at the reference, unrun
    monkeypatch.setattr(T, "run", lambda *x, **k: dict(verdict=verdict.STABLE, outcome_err=0.0 if x[1] == T.DEFAULT else 1.0))
    a = T.accurate(None, prep)
    assert a["accurate_fraction"] == T.REFERENCE_FRACTION < a["accurate_unstable"]
    assert T.accurate_enough(dict(verdict=verdict.ENERGY_GAIN, outcome_err=0.1), 0.1)
    assert not T.accurate_enough(dict(verdict=verdict.UNSTABLE, outcome_err=0.0), 0.1)
    assert not T.accurate_enough(dict(verdict=verdict.STABLE, outcome_err=math.inf), 0.1)


def test_bad_scene_names_the_attribute():
    from yade_nsd.study import time_to_solution as T
    for kw, word in ((dict(name="warp", law="nsd", steps=1), "scene"), (dict(name="bed", law="x", steps=1), "law"),
                     (dict(name="bed", law="nsd"), "steps or duration")):
        with pytest.raises(ValueError, match=word):
            T.Scene(**kw)


@pytest.mark.slow
def test_script_writes_the_csv_and_ends_with_its_result_line(tmp_path):
    out = tmp_path / "tts"
    r = subprocess.run([LAUNCHER, "-j1", "-n", "-x", os.path.join(ROOT, "scripts", "study", "bench_time_to_solution.py"), "--grid", "tiny",
                        "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    last = r.stdout.rstrip().splitlines()[-1]
    from yade_nsd.study import time_to_solution as T
    assert set(T.parse_result(last)) == RESULT_KEYS
    for name in ("time_to_solution.csv", "time_to_solution_runs.csv", "time_to_solution.png", "time_to_solution.md"):
        assert (out / name).is_file(), name
    assert "[time_to_solution j1] scene 1/1" in r.stderr  # progress on stderr


@pytest.mark.parametrize("growth", [1.0, 1.002, 1.01])
def test_a_run_whose_step_changes_within_its_chunks_ends_within_a_step_of_its_duration(growth):
    from yade_nsd.study import time_to_solution as T

    def end(adaptive):
        """(simulated time, last step) of chunks taken by chunk_steps while the step changes by `growth` a step"""
        t, dt, duration = 0.0, 1.0, 1000.0
        while t < duration * (1 - 1e-12):
            for _ in range(T.chunk_steps(duration - t, dt, 50, adaptive)):
                t, dt = t + dt, dt * growth
        return t - duration, dt / growth

    past, last = end(True)
    assert 0 <= past < last
    if growth == 1.01:  # the failing side: all the steps left at the current step overshoot a step growing this fast
        past_fixed, last_fixed = end(False)
        assert past_fixed > last_fixed
