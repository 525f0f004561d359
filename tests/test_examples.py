# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The scripts of examples/ run as a user runs them and give what physics predicts."""
import os
import re
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")


def run_example(name, *args, tmp_path):
    r = subprocess.run([LAUNCHER, "-j1", "-n", "-x", os.path.join(ROOT, "examples", name), *args], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    rows = [dict(re.findall(r"(\w+)=(\S+)", x)) for x in r.stdout.splitlines() if x.startswith("RESULT ")]
    assert rows, r.stdout[-3000:]
    return rows


def test_column_settles_at_the_analytic_overlaps(tmp_path):
    (row,) = run_example("column_settling.py", "--n", "30", "--out", str(tmp_path / "c.png"), tmp_path=tmp_path)
    assert float(row["max_rel_diff"]) < 1e-4  # settled to unbalanced force 1e-6
    assert (tmp_path / "c.png").stat().st_size > 0


@pytest.mark.slow
def test_pour_stays_in_its_box_and_creates_no_energy(tmp_path):
    (row,) = run_example("pour_facet_box.py", "--n", "150", "--time", "0.15", tmp_path=tmp_path)
    assert int(row["spheres"]) == 150 and int(row["outside"]) == 0
    assert float(row["energy_drift"]) <= 0.01  # of the work gravity did


def test_collision_tolerance_holds_and_the_default_does_not_over_restitute(tmp_path):
    default, tol = run_example("collision_tolerance.py", "--en", "0.3", "--tol", "0.01", tmp_path=tmp_path)
    assert abs(float(tol["e"]) / 0.3 - 1) <= 0.01
    assert float(default["e"]) <= 0.3 * 1.005
    assert int(tol["steps_in_contact"]) > int(default["steps_in_contact"])


@pytest.mark.slow
def test_triaxial_compaction_reaches_the_goal_as_with_gsts(tmp_path):
    rows = {s: run_example("triaxial_compaction.py", "--n", "200", "--stepper", s, tmp_path=tmp_path)[0]
            for s in ("depth", "gsts")}
    for r in rows.values():
        assert float(r["mean_stress"]) == pytest.approx(-1e4, rel=0.01)
    # the same packing: its porosity within the scatter of such compactions
    assert float(rows["depth"]["porosity"]) == pytest.approx(float(rows["gsts"]["porosity"]), abs=0.01)
