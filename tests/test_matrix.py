"""The stability matrix's protocol (yade_nsd.matrix) on small hard cases: the energy balance closes at a
small step for both laws, the verdict sees both sides of the exact limit, the CLI writes its outputs."""
import csv
import math
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def bed(yade):
    from yade_nsd import hard_cases

    def build(law, name="bed_soft"):
        info = hard_cases.case(name).build(law, quick=True)
        yade.O.saveTmp("t.matrix")
        return info
    return build


@pytest.mark.parametrize("law", ["nsd", "hm"])
def test_energy_balance_closes_at_a_small_step(yade, bed, law):
    """A kicked bed at 0.2 of the settling step: the tracker's total (with Hertz-Mindlin's own terms, which
    YADE keeps out of O.energy) stays within a few per cent of the kick's energy, either way, over 2000
    steps; without Hertz-Mindlin's terms its total would be kinetic + gravity work alone."""
    from yade_nsd import verdict
    info = bed(law)
    yade.O.dt = 0.2 * yade.O.dt
    watch = verdict.EnergyWatch()
    yade.O.run(1, True)
    watch.check()
    drifts = []
    for _ in range(20):
        yade.O.run(100, True)
        drifts.append(watch.check())
    assert watch.energy_in >= 0.99 * info["energy_in"]  # the kick, plus the work of gravity as the bed moves
    assert max(abs(d) for d in drifts) < 0.08, drifts
    if law == "hm":
        terms = dict(yade.O.energy.items())
        assert "elastPotential" not in terms  # what energy_total has to add


def test_verdict_sees_both_sides_of_the_exact_limit(yade, bed):
    from yade_nsd import matrix, verdict
    info = bed("nsd")
    dt_exact, why = matrix.exact_limit()
    assert dt_exact > 0, why
    duration = 2000 * dt_exact
    below, _, blown_below = matrix.run_policy(info, "fixed:0.9", duration, dt_exact, "t.matrix", dt_exact)
    above, _, blown_above = matrix.run_policy(info, "fixed:1.3", duration, dt_exact, "t.matrix", dt_exact)
    assert below["dt_over_limit"] == pytest.approx(0.9) and above["dt_over_limit"] == pytest.approx(1.3)
    assert below["energy_drift"] < verdict.ENERGY_DRIFT_UNSTABLE and not blown_below
    assert above["energy_drift"] > verdict.ENERGY_DRIFT_UNSTABLE or blown_above


def test_policy_names_with_intervals(yade):
    from yade_nsd import policies
    assert policies.parse("depth@10").interval == 10
    for bad in ("rayleigh:0.2@10", "depth@x", "depth@0"):
        with pytest.raises(ValueError, match="policy|interval"):
            policies.parse(bad)


def test_cli_writes_csv_png_summary(tmp_path):
    out = tmp_path / "m"
    r = subprocess.run([str(ROOT / "scripts" / "yade-nsd"), "-n", "-x", str(ROOT / "scripts" / "stability_matrix.py"),
                        "--cases", "bed_soft", "--laws", "nsd", "--policies", "depth,rayleigh:0.2", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "case 2/2" in r.stdout  # progress
    rows = list(csv.DictReader(open(out / "stability_matrix.csv")))
    from yade_nsd import matrix
    assert tuple(rows[0].keys()) == matrix.COLUMNS and len(rows) == 2
    assert {r["verdict"] for r in rows} == {"stable"}
    assert all(math.isfinite(float(r["energy_drift"])) and 0.5 < float(r["dt_over_limit"]) or r["policy"] != "depth" for r in rows)
    assert (out / "stability_matrix.png").stat().st_size > 1000 and "Blow-ups" in (out / "summary.md").read_text()
