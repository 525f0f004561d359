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
    names = (T.DEFAULT, "rayleigh:0.2", "pwave:0.3", T.ORACLE)
    runs = []
    rows, prep = T.measure_scene(tiny_scene(), 1, names=names, runs_out=runs)
    assert [r["policy"] for r in rows][:3] == list(names[:3]) and rows[3]["policy"].startswith("oracle:")
    assert len(runs) == len(names) and all(r["round"] == 0 for r in runs)
    by = {r["policy"]: r for r in rows}
    assert by[rows[3]["policy"]]["wall_over_oracle"] == 1.0
    peers = [by[p] for p in ("rayleigh:0.2", "pwave:0.3") if by[p]["verdict"] == verdict.STABLE]
    best = min(r["wall_s"] for r in peers)
    assert by[T.DEFAULT]["wall_over_best_safe_peer"] == pytest.approx(by[T.DEFAULT]["wall_s"] / best)
    T.write(str(tmp_path), rows, runs)
    cols, back = report.read_csv(str(tmp_path / "time_to_solution.csv"))
    assert tuple(cols) == T.COLUMNS and len(back) == len(rows)
    assert (tmp_path / "time_to_solution.png").stat().st_size > 0
    res = T.parse_result(T.result_line(back))
    assert set(res) == {"wall_over_oracle_max", "wall_over_best_safe_peer_max", "stepper_share_default_max"}
    assert res["wall_over_oracle_max"] == pytest.approx(by[T.DEFAULT]["wall_over_oracle"], rel=1e-3)


def test_best_safe_peer_is_a_stable_peer_not_the_default_nor_the_oracle():
    from yade_nsd.study import time_to_solution as T
    row = lambda p, w, v="stable": dict(scene="s", law="nsd", threads=1, policy=p, verdict=v, wall_s=w)
    rows = T.ratios([row("depth", 2.0), row("gsts:0.8@1", 0.5, "unstable"), row("pwave:0.3", 4.0),
                     row("rayleigh:0.2", 3.0, "energy_gain"), row("oracle:1.100", 1.0)])
    d = rows[0]
    assert d["wall_over_oracle"] == 2.0 and d["wall_over_best_safe_peer"] == 0.5  # pwave: the only stable peer
    with pytest.raises(ValueError, match="RESULT"):
        T.parse_result("wall_over_oracle_max=1")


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
    assert set(T.parse_result(last)) == {"wall_over_oracle_max", "wall_over_best_safe_peer_max", "stepper_share_default_max"}
    for name in ("time_to_solution.csv", "time_to_solution_runs.csv", "time_to_solution.png", "time_to_solution.md"):
        assert (out / name).is_file(), name
    assert "[time_to_solution j1] scene 1/1" in r.stderr  # progress on stderr
