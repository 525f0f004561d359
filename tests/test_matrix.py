# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The stability matrix's protocol (yade_nsd.study.matrix) on small hard cases: the energy balance closes at a
small step for both laws, the verdict sees both sides of the exact limit, the CLI writes its outputs."""
import csv
import math
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def bed(yade):
    from yade_nsd.study import hard_cases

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


def test_steel_on_glass_collision_closes_the_energy_balance(yade):
    """A steel sphere (R 3 mm) hitting a glass one (R 0.5 mm) head-on with NSD: a mixed pair (Y_r, R_r from
    two materials, m_r from two masses) must realise the pair's en, and the tracker's total (kinetic +
    elastic + viscous dissipation) must stay the initial kinetic energy through the contact."""
    from yade import O, utils
    from yade_nsd import measure, scenes
    from yade_nsd.study import hard_cases
    O.reset()
    glass = O.materials.append(hard_cases._material(hard_cases.GLASS).frictmat("glass"))
    steel = O.materials.append(hard_cases._material(hard_cases.STEEL).frictmat("steel"))
    a = utils.sphere((0, 0, 0), 3e-3, material=steel)
    b = utils.sphere((3.5e-3 + 1e-7, 0, 0), 0.5e-3, material=glass)
    a.state.vel = (1.0, 0, 0)
    ids = O.bodies.append([a, b])
    ip2, law2 = scenes.nsd_functors(en=0.5, xi=0.25)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    m1, m2 = a.state.mass, b.state.mass
    from yade_nsd import analytic
    Yr = 1 / ((1 - 0.3**2) / 2e11 + (1 - 0.23**2) / 6e10)
    Kn = 4 / 3 * Yr * (3e-3 * 0.5e-3 / 3.5e-3) ** 0.5
    O.dt = analytic.collision_time(Kn, m1 * m2 / (m1 + m2), 1.0) / 2000
    O.trackEnergy = True
    k0 = measure.kinetic_energy()
    worst, touched = 0.0, False
    while not touched or O.interactions.countReal():
        O.run(20, True)
        touched = touched or O.interactions.countReal() > 0
        worst = max(worst, abs(O.energy.total() - k0))
        assert O.iter < 100000
    e = (O.bodies[ids[1]].state.vel[0] - O.bodies[ids[0]].state.vel[0]) / 1.0
    assert e == pytest.approx(0.5, rel=0.005)
    assert worst < 2e-3 * k0


@pytest.mark.slow
def test_heavy_on_light_starts_clear_and_balances(yade):
    """The steel sphere of heavy_on_light starts above the bed and clear of the side walls: after the
    first step the scene holds no more elastic energy than the settled bed (a small fraction of the
    drop's energy), and the energy balance closes at a fifth of the settling step (the matrix's reference
    run). The quick bed is 11 R wide: a 6 R steel sphere started squeezed between its walls, its elastic
    energy thousands of times the drop's, and the reference run drifted by 6 % of the energy put in."""
    from yade import O
    from yade_nsd import verdict
    from yade_nsd.study import hard_cases, matrix
    info = hard_cases.case("heavy_on_light").build("nsd", quick=True)
    O.saveTmp("t.heavy")
    O.trackEnergy = True
    O.step()
    assert dict(O.energy.items()).get("elastPotential", 0.0) < 0.01 * info["energy_in"]
    duration = info["steps"] * O.dt
    row, _, blown = matrix.run_policy(info, "fixed:0.2", duration, math.nan, "t.heavy", O.dt, sample=False,
                                      max_steps=6000)
    assert not blown and row["energy_drift"] < verdict.ENERGY_DRIFT_UNSTABLE, row


@pytest.mark.slow
def test_verdict_sees_both_sides_of_the_exact_limit(yade, bed):
    from yade_nsd import verdict
    from yade_nsd.study import matrix
    info = bed("nsd")
    dt_exact, why = matrix.exact_limit()
    assert dt_exact > 0, why
    duration = 2000 * dt_exact
    below, k_below, blown_below = matrix.run_policy(info, "fixed:0.9", duration, dt_exact, "t.matrix", dt_exact)
    above, k_above, blown_above = matrix.run_policy(info, "fixed:1.3", duration, dt_exact, "t.matrix", dt_exact)
    # the largest over samples of the state: a kicked bed's limit moves little
    assert below["dt_over_limit"] == pytest.approx(0.9, rel=0.02) and above["dt_over_limit"] == pytest.approx(1.3, rel=0.02)
    assert below["energy_drift"] < verdict.ENERGY_DRIFT_UNSTABLE and not blown_below
    assert above["energy_drift"] > verdict.ENERGY_DRIFT_UNSTABLE or blown_above
    # the verdicts, the run below the limit as the reference of kinetic growth
    below.update(drift_floor=0.0, kinetic_growth=1.0)
    above.update(drift_floor=0.0, kinetic_growth=k_above / k_below)
    assert matrix.judge_row(below, blown_below) == verdict.STABLE
    assert matrix.judge_row(above, blown_above) == verdict.UNSTABLE


def _row(drift, dt_over_limit, growth=1.0, floor=0.0, escaped=0, note=""):
    return dict(energy_drift=drift, dt_over_limit=dt_over_limit, kinetic_growth=growth, drift_floor=floor,
                escaped=escaped, note=note)


@pytest.mark.parametrize("row,blown,judge,want", [
    # energy created at coarse-step collisions, the step below the limit, nothing growing: energy_gain
    (_row(0.114, 0.74), False, "energy", "energy_gain"),
    (_row(0.052, math.nan), False, "energy", "energy_gain"),          # the limit not computable (clumps)
    (_row(0.06, 0.9, floor=0.013), False, "energy", "stable"),        # within the allowance over the floor
    (_row(0.07, 0.9, floor=0.013), False, "energy", "energy_gain"),
    # the same drift above the limit; growth without bound below it; a broken run
    (_row(0.32, 1.26, floor=0.013), False, "energy", "unstable"),
    (_row(46.7, 0.54), False, "energy", "unstable"),                   # energy created 46.7 x the energy put in
    (_row(0.01, 0.9, growth=8.7e6), False, "energy", "unstable"),
    (_row(0.0, 0.9, escaped=10, note="10 bodies escaped"), True, "energy", "unstable"),
    # boundaries doing work the tracker does not count: growth only, never energy_gain
    (_row(0.0, 1.18, growth=1.1e4), False, "kinetic", "unstable"),
    (_row(14.6, 0.9, growth=1.12), False, "kinetic", "stable"),
    (_row(0.0, 1.36, growth=0.94), False, "kinetic", "stable"),
])
def test_judge_row_tells_energy_gain_from_instability(row, blown, judge, want):
    """matrix.judge_row on synthetic rows (the numbers of typical hard-case runs): a drift above the allowance
    that stays bounded below the limit is energy_gain, a growing one or one above the limit unstable; the
    row's sentence names its verdict."""
    from yade_nsd.study import matrix
    row = dict(row, verdict=matrix.judge_row(row, blown, judge))
    assert row["verdict"] == want
    assert matrix.describe(row).startswith(want + " (")


def test_policy_names_with_intervals(yade):
    from yade_nsd import policies
    assert policies.parse("depth@10").interval == 10
    for bad in ("rayleigh:0.2@10", "depth@x", "depth@0"):
        with pytest.raises(ValueError, match="policy|interval"):
            policies.parse(bad)


@pytest.mark.slow
def test_cli_writes_csv_png_summary(tmp_path):
    out = tmp_path / "m"
    r = subprocess.run([str(ROOT / "scripts" / "yade-nsd"), "-n", "-x", str(ROOT / "scripts" / "study" / "stability_matrix.py"),
                        "--cases", "bed_soft", "--laws", "nsd", "--policies", "depth,rayleigh:0.2", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "case 2/2" in r.stdout  # progress
    rows = list(csv.DictReader(open(out / "stability_matrix.csv")))
    from yade_nsd.study import matrix
    assert tuple(rows[0].keys()) == matrix.COLUMNS and len(rows) == 2
    assert {r["verdict"] for r in rows} == {"stable"}
    assert all(math.isfinite(float(r["energy_drift"])) and 0.5 < float(r["dt_over_limit"]) or r["policy"] != "depth" for r in rows)
    summary = (out / "summary.md").read_text()
    assert (out / "stability_matrix.png").stat().st_size > 1000
    assert "## Unstable\n\n0 of 2 runs." in summary and "## Energy gain\n\n0 of 2 runs." in summary, summary
    assert "blow" not in summary.lower()
