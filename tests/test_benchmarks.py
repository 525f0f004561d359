# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The benchmark layer (py/yade_nsd: policies, verdict, report, benchmarks, plots) on reduced
cases: measured limits against the exact linearised limit, verdicts on both sides, CSV columns, the
yade-batch table path. The --quick/--full grids themselves are run by scripts/study/benchmarks.py, not here."""
import math
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# --- policies -------------------------------------------------------------------------------------

def test_policy_names_round_trip(yade):
    from yade_nsd import policies
    for name in policies.STANDARD + policies.ORACLE:
        assert policies.parse(name).name == name
    assert policies.parse("depth:0.8").value == 0.8
    assert policies.parse("depth:0.95@100").interval == 100 and policies.parse("depth@100").name == "depth@100"


def test_stepper_policy_installs_with_its_interval(yade):
    from yade_nsd import policies
    from yade_nsd.study import benchmarks
    benchmarks.static_column("nsd", 5, 1e7, 0.5)
    pol = policies.parse("depth:0.95@10")
    pol.install()
    assert pol.engine.timeStepUpdateInterval == 10 and pol.engine.safety == 0.95 and yade.O.dynDt


@pytest.mark.parametrize("name,word", [("warp", "policy"), ("rayleigh", "factor"), ("pwave:x", "value"),
                                       ("fixed:-1", "factor"), ("depth:1.5", "safety"), ("gsts:0", "safety"),
                                       ("depth@0", "interval"), ("rayleigh:0.2@10", "interval")])
def test_bad_policy_names_raise_naming_the_attribute(yade, name, word):
    from yade_nsd import policies
    with pytest.raises(ValueError, match=word):
        policies.parse(name)


def test_fixed_policy_needs_its_reference(yade):
    from yade_nsd import policies
    from yade_nsd.study import benchmarks
    benchmarks.static_column("nsd", 5, 1e7, 0.5)
    with pytest.raises(ValueError, match="reference_dt"):
        policies.parse("fixed:0.5").install()
    assert policies.parse("fixed:0.5").install(reference_dt=2e-5) == pytest.approx(1e-5)
    assert yade.O.dt == pytest.approx(1e-5) and not yade.O.dynDt
    assert policies.parse("pwave:0.5").install() == pytest.approx(0.5 * yade.utils.PWaveTimeStep())


# --- measured limit ---------------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("law,N,E,en", [("nsd", 10, 1e7, 0.5), ("nsd", 30, 1e6, 0.1), ("hm", 30, 1e8, 0.1), ("nsd", 20, 1e7, 1.0)])
def test_measured_limit_agrees_with_exact_in_the_linear_regime(yade, law, N, E, en):
    """A tiny kick (1e-3 of the smallest overlap): the bisection between runs that stay bounded and runs
    that grow brackets the exact linearised limit within 5 %; the upper end was seen to grow (failing
    side), and DepthTimeStepper's step on the same state is below the measured limit."""
    from yade_nsd.study import benchmarks
    row = benchmarks.critical_1d(law, N, E, en, steps=800)
    assert 0.95 <= row["dt_limit"] / row["dt_exact"] <= 1.05
    assert row["dt_limit"] < row["dt_unstable"] <= 1.011 * row["dt_limit"]
    assert row["dt_depthstepper"] < row["dt_limit"]
    for c in benchmarks.CRITICAL_COLUMNS:
        assert c in row and (isinstance(row[c], str) or math.isfinite(row[c])), c


def test_growth_verdict_on_both_sides_of_the_limit(yade):
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks
    benchmarks.static_column("nsd", 20, 1e7, 0.5)
    p = verdict.Perturbation()
    assert p.growth(0.97 * p.dt_exact, 800) < 1.0            # bounded (damped): below the kick's energy
    assert p.growth(1.03 * p.dt_exact, 800) > verdict.GROWTH_UNSTABLE


def test_kick_outgrows_the_residual_motion_of_a_settled_scene(yade):
    """A scene not exactly at rest (here a random motion of ~10 x the default kick's energy): the kick is
    enlarged above the residual motion, so that the verdict still separates the two sides of the limit.
    (A residual so large that the enlarged kick clips the contacts defeats the verdict: the clipped column
    saturates at a few hundred times the kick's energy, below GROWTH_UNSTABLE.)"""
    import random
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks
    benchmarks.static_column("nsd", 20, 1e7, 0.5)
    quiet = verdict.Perturbation()
    benchmarks.static_column("nsd", 20, 1e7, 0.5)
    rnd = random.Random(3)
    for b in yade.O.bodies:
        if b.dynamic:
            b.state.vel = (0, 0, rnd.gauss(0, 3 * quiet.speed))
    p = verdict.Perturbation()
    assert p.k0 >= 50 * p.k_residual > 0 and p.speed > quiet.speed
    assert p.growth(0.97 * p.dt_exact, 800) < 10
    assert p.growth(1.03 * p.dt_exact, 800) > verdict.GROWTH_UNSTABLE


def test_a_boiling_column_is_unstable_without_exploding(yade):
    """Above the limit a large kick makes the contacts clip: the column 'boils' (bounded, no NaN), which
    the growth verdict calls unstable while the positions stay finite."""
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks
    benchmarks.static_column("nsd", 20, 1e7, 0.5)
    p = verdict.Perturbation(rel=0.5)
    g = p.growth(1.3 * p.dt_exact, 1500, stop=math.inf)
    assert math.isfinite(g) and g > verdict.GROWTH_UNSTABLE
    assert all(math.isfinite(b.state.pos[2]) for b in yade.O.bodies)


def test_energy_balance_counts_hertz_mindlin_terms(yade):
    """YADE's Hertz-Mindlin law keeps its energies to itself: with them added, the balance of an undamped
    column settling at a small fixed step is closed to 1 %, and the elastic energy is a large part of it."""
    from yade_nsd import policies, verdict
    from yade_nsd.study import benchmarks
    spec = benchmarks.spec_of(dict(scene="column_1d", law="hm", en=1.0, N=30))
    spec.build(damping=0.0)
    policies.parse("rayleigh:0.2").install()
    watch = verdict.EnergyWatch()
    worst = 0.0
    for _ in range(30):
        yade.O.run(100, True)
        worst = max(worst, abs(watch.check()))
    assert watch.energy_in > 0 and worst < 0.01
    law = next(verdict._mindlin_laws())
    assert law.normElastEnergy() > 0.1 * watch.energy_in


# --- policy comparison ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def hm_column_rows():
    """The en = 0.1 Hertz-Mindlin column of 30 spheres settling under four policies."""
    import yade
    from yade_nsd.study import benchmarks
    spec = benchmarks.spec_of(dict(scene="column_1d", law="hm", en=0.1, N=30))
    dt_limit, kind = spec.limit()
    rows = {p: benchmarks.policy_run(spec, p, dt_limit, kind, max_steps=20_000)
            for p in ("depth", "gsts", "rayleigh:0.2", "fixed:0.8", "fixed:1.2")}
    yade.O.reset()
    return rows


@pytest.mark.slow
def test_gsts_is_unstable_on_the_damped_hertz_mindlin_column(yade, hm_column_rows):
    """GSTS ignores the contacts' damping: its step is above the measured limit and the column creates energy,
    as at 1.2 x the limit (the failing side of the measured limit): unstable, not energy_gain."""
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks
    for p in ("gsts", "fixed:1.2"):
        r = hm_column_rows[p]
        assert r["verdict"] == verdict.UNSTABLE, r
        assert r["dt_over_limit"] > 1.0 or not r["energy_drift"] <= verdict.ENERGY_RUNAWAY, r
        assert benchmarks.describe(r).startswith("unstable ("), r


def test_depth_stepper_settles_the_damped_column(yade, hm_column_rows):
    r = hm_column_rows["depth"]
    assert r["verdict"] == "stable" and r["dt_over_limit"] <= 1.0
    # at rest, with the analytic static overlaps (the Hertz column of physics.md sec. 2)
    assert math.isfinite(r["steps_to_rest"]) and r["overlap_error"] < 0.05
    # fewer steps than the usual safe fraction of Rayleigh, in proportion to the steps
    slow = hm_column_rows["rayleigh:0.2"]
    assert slow["verdict"] == "stable" and slow["steps_to_rest"] > r["steps_to_rest"]


def test_policy_rows_have_their_columns(yade, hm_column_rows):
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks
    for r in hm_column_rows.values():
        assert tuple(r) == benchmarks.POLICY_COLUMNS
        assert r["verdict"] in verdict.VERDICTS
        assert math.isfinite(r["dt_over_limit"]) and math.isfinite(r["energy_drift"])


def test_depth_stepper_stays_below_the_exact_limit_while_a_column_settles(yade):
    """NSD column of 100 spheres, en = 0.5, no numerical damping, settling from rest under DepthTimeStepper:
    at every step of the first 60 the step must not exceed the exact limit of the linearised scene."""
    from yade_nsd import policies, stability
    from yade_nsd.study import benchmarks
    spec = benchmarks.spec_of(dict(scene="column_1d", law="nsd", en=0.5, N=100))
    spec.build(damping=0.0)
    policies.parse("depth").install()
    worst = 0.0
    for _ in range(60):
        yade.O.step()
        worst = max(worst, yade.O.dt / stability.scene_critical_dt(yade.O))
    assert worst <= 1.0, worst


# --- report, CSV and the yade-batch path ------------------------------------------------------------

def test_csv_round_trip_and_fixed_columns(tmp_path):
    from yade_nsd.study import report
    p = str(tmp_path / "a.csv")
    report.write_csv(p, ("a", "b"), [dict(a=1, b=0.1), dict(a=2, b=math.nan)])
    cols, rows = report.read_csv(p)
    assert cols == ["a", "b"] and rows[0] == dict(a=1, b=0.1) and math.isnan(rows[1]["b"])
    with pytest.raises(ValueError, match="missing"):
        report.write_csv(p, ("a", "b"), [dict(a=1)])


def test_table_is_read_back_by_yade(yade, tmp_path):
    from yade_nsd.study import report
    t = str(tmp_path / "jobs.table")
    report.write_table(t, [dict(description="x-0", bench="policies", grid="tiny", index=0, out=str(tmp_path))],
                       ("description", "bench", "grid", "index", "out"))
    yade.utils.readParamsFromTable(tableFileLine=t + ":2", noTableOk=False, bench="", grid="", index=-1, out="")
    from yade.params import table
    assert (table.bench, table.grid, table.index, table.out) == ("policies", "tiny", 0, str(tmp_path))


def finite_csv(path, columns):
    from yade_nsd.study import report
    cols, rows = report.read_csv(path)
    assert tuple(cols) == tuple(columns)
    assert rows
    for r in rows:
        for c in cols:
            v = r[c]
            assert isinstance(v, str) or math.isfinite(v) or c in ("steps_to_rest", "sim_time_to_rest", "wall_s", "overlap_error"), (c, r)
    return rows


@pytest.mark.slow
def test_batch_table_path_and_merge(tmp_path):
    """scripts/study/benchmarks.py --table writes a 2-job table; yade-batch runs it with 2 jobs; --merge gathers
    the jobs' CSVs into one directory with plots and summary.md."""
    from yade_nsd.study import benchmarks
    script = os.path.join(ROOT, "scripts", "study", "benchmarks.py")
    out = tmp_path / "out"
    table = tmp_path / "bench.table"
    run = lambda *cmd: subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    # a trimmed run: --cases and --policies reach the jobs through the table
    r = run(os.path.join(ROOT, "scripts", "yade-nsd"), "-n", "-x", script, "--grid", "tiny",
            "--only", "critical_1d,policies", "--cases", "0", "--policies", "depth,fixed:0.9",
            "--table", str(table), "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    assert len(table.read_text().splitlines()) == 3  # header + 2 jobs
    r = run(os.path.join(ROOT, "scripts", "yade-nsd-batch"), "-j", "2", "--log", str(tmp_path / "@.log"), str(table), script)
    assert r.returncode == 0, r.stdout + r.stderr
    assert len(list((out / "jobs").iterdir())) == 2, r.stdout
    r = run(os.path.join(ROOT, "scripts", "yade-nsd"), "-n", "-x", script, "--merge", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    finite_csv(out / "critical_dt_1d.csv", benchmarks.CRITICAL_COLUMNS)
    rows = finite_csv(out / "policies.csv", benchmarks.POLICY_COLUMNS)
    assert [r["policy"] for r in rows] == ["depth", "fixed:0.9"]
    assert {r["policy"]: r["verdict"] for r in rows}["depth"] == "stable"
    assert (out / "summary.md").exists() and (out / "policies.png").exists() and (out / "critical_dt_1d.png").exists()


def test_trimmed_run_selects_cases_and_policies(yade):
    """--cases/--policies (benchmarks.select, batch_jobs): the chosen cases in their grid order, the
    policies column only on policies jobs; a bad index or policy is a ValueError naming it."""
    from yade_nsd.study import benchmarks
    full = benchmarks.cases("policies", "full")
    got = benchmarks.select("policies", "full", [len(full) - 1, 0], ["depth", "fixed:0.8"])
    assert got == [(len(full) - 1, full[-1]), (0, full[0])]
    jobs = benchmarks.batch_jobs(["critical_2d", "policies"], "full", "/o", [1], ["depth", "gsts"])
    assert [(j["bench"], j["index"], j["policies"]) for j in jobs] == [("critical_2d", 1, ""), ("policies", 1, "depth,gsts")]
    assert {j["policies"] for j in benchmarks.batch_jobs(["policies"], "tiny", "/o")} == {""}
    # one case split over two jobs: distinct names (yade-batch's logs, the jobs' directories)
    split = benchmarks.batch_jobs(["policies"], "full", "/o", [1], ["depth@10"]) + benchmarks.batch_jobs(["policies"], "full", "/o", [1])
    assert len({j["description"] for j in split}) == 2 and "@" not in split[0]["description"]
    with pytest.raises(ValueError, match="cases.*got \\[99\\]"):
        benchmarks.select("policies", "full", [99])
    with pytest.raises(ValueError, match="policy_names"):
        benchmarks.select("critical_1d", "full", None, ["depth"])
    with pytest.raises(ValueError, match="nonsense"):
        benchmarks.select("policies", "full", None, ["nonsense"])


@pytest.mark.slow
def test_refresh_steppers_recomputes_only_the_steppers_columns(yade):
    """A critical row whose steppers' columns are wiped gets back what the full measurement gave (same scene
    at rest), its limits untouched."""
    from yade_nsd.study import benchmarks
    row = benchmarks.critical_1d("nsd", 10, 1e7, 0.5, steps=800)
    wiped = dict(row, dt_gsts=math.nan, dt_depthstepper=math.nan, depthstepper_over_limit=math.nan)
    got = benchmarks.refresh_steppers("critical_1d", [wiped])[0]
    for c in ("dt_gsts", "dt_depthstepper", "depthstepper_over_limit"):
        assert got[c] == pytest.approx(row[c], rel=1e-12), c
    assert {c: got[c] for c in ("dt_limit", "dt_unstable", "dt_exact", "trials")} == \
        {c: row[c] for c in ("dt_limit", "dt_unstable", "dt_exact", "trials")}
    with pytest.raises(ValueError, match="critical_1d or critical_2d"):
        benchmarks.refresh_steppers("policies", [wiped])


def test_criteria_map_crossing_is_where_the_ratio_is_one(yade):
    from yade_nsd.study import benchmarks
    rows = benchmarks.criteria_map([1e7], [10, 100, 1000, 10000])
    n_star = rows[0]["N_star"]
    row = benchmarks.criteria_map([1e7], [n_star])[0]
    assert row["depth_over_rayleigh"] == pytest.approx(1.0, rel=1e-9)
    # physics.md sec. 3: dt_depth/T_R = 0.30 (E/(rho g R N))^(1/6)
    for r in rows:
        assert r["depth_over_rayleigh"] == pytest.approx(0.30 * (1e7 / (2500 * 9.81 * 0.5e-3 * r["N"])) ** (1 / 6), rel=0.02)


def _policy_row(scene, policy, verdict, steps, dt_over_limit=0.9, drift=0.01):
    return dict(scene=scene, law="nsd", N=100, en=0.5, policy=policy, verdict=verdict, steps_to_rest=steps,
                dt_over_limit=dt_over_limit, energy_drift=drift)


def test_goal_rows_compare_depth_with_the_oracle_gsts_and_rayleigh():
    """goal_rows on hand-made rows: the oracle is the fewest steps of a stable fixed fraction that came to
    rest (an unstable, energy-gaining or unfinished one is no oracle), ratios as the steps' quotients, a
    stable run not at rest within the budget a lower bound; a DepthTimeStepper that is not stable gets no
    ratios, and the findings name its verdict with its numbers."""
    from yade_nsd.study import benchmarks
    nan, row = math.nan, _policy_row
    rows = [row("a", "depth", "stable", 1000), row("a", "fixed:0.99", "unstable", nan, 0.99, 3.0),
            row("a", "fixed:0.9", "stable", 1100), row("a", "fixed:0.95", "energy_gain", 1050, 0.95, 0.07),
            row("a", "fixed:0.8", "stable", 1250), row("a", "gsts", "stable", 1500), row("a", "rayleigh:0.2", "stable", nan),
            row("b", "depth", "unstable", nan, 1.3, 0.2), row("b", "fixed:0.8", "stable", 900), row("b", "gsts", "stable", 800),
            row("c", "depth", "energy_gain", 2000, 0.255, 0.0555), row("c", "gsts", "unstable", nan, 1.1, 0.4),
            row("c", "rayleigh:0.2", "stable", 5000)]
    a, b, c = benchmarks.goal_rows(benchmarks.sort_policy_rows(rows), max_steps=150_000)
    assert (a["oracle"], a["oracle_steps"], a["depth_over_oracle"]) == ("fixed:0.9", 1100, f"{1000 / 1100:.2f}")
    assert a["gsts_over_depth"] == "1.50" and a["rayleigh02_over_depth"] == ">150.00"
    assert b["depth_verdict"] == "unstable" and b["depth_over_oracle"] == "–" and b["gsts_over_depth"] == "–"
    assert c["depth_verdict"] == "energy_gain" and c["depth_steps"] != c["depth_steps"] and c["gsts_over_depth"] == "–"
    text = " ".join(benchmarks.findings_goals([a, b, c]))
    assert ("stable on 1 of 3 scenes (otherwise: b nsd N=100 en=0.5 unstable (+20.0 % drift at 1.30 x the limit); "
            "c nsd N=100 en=0.5 energy_gain (+5.5 % drift at 0.26 of the limit; not an instability))") in text, text
    assert "within 1.2 on 1 of 1" in text and "blow" not in text


def test_policy_findings_say_which_verdict_each_run_had():
    """findings_policies: per scene, every run that is not stable with its verdict and numbers (an energy
    gain below the limit is not called an instability), then the stable runs not at rest."""
    from yade_nsd.study import benchmarks
    nan, row = math.nan, _policy_row
    rows = [row("pour_3d", "depth", "energy_gain", 4000, 0.255, 0.0555), row("pour_3d", "gsts", "unstable", nan, 1.08, 0.12),
            row("pour_3d", "fixed:0.9", "unstable", nan, 0.9, 3.66), row("pour_3d", "rayleigh:0.2", "stable", nan),
            row("column_1d", "depth", "stable", 900)]
    a, b = benchmarks.findings_policies(rows)
    assert a == ("pour_3d nsd N=100 en=0.5: depth energy_gain (+5.5 % drift at 0.26 of the limit; not an instability); "
                 "gsts unstable (+12.0 % drift at 1.08 x the limit); fixed:0.9 unstable (energy created 3.66 x the "
                 "energy put in, at 0.90 of the limit); the others stable; stable but not at rest within the budget: "
                 "rayleigh:0.2."), a
    assert b == "column_1d nsd N=100 en=0.5: stable under every policy.", b


# --- verdicts ---------------------------------------------------------------------------------------

def test_judge_separates_an_energy_gain_below_the_limit_from_an_instability():
    """verdict.judge on synthetic outcomes: a drift above the allowance with the step below the limit (or the
    limit unknown) and nothing growing is energy_gain; the same drift above the limit, or anything that grew
    without bound (runaway), is unstable; no drift is stable whatever the step."""
    from yade_nsd import verdict
    nan = math.nan
    assert verdict.judge(True, 0.255) == verdict.ENERGY_GAIN
    assert verdict.judge(True, 1.0) == verdict.ENERGY_GAIN
    assert verdict.judge(True, nan) == verdict.ENERGY_GAIN
    assert verdict.judge(True, 1.01) == verdict.UNSTABLE
    assert verdict.judge(True, 0.255, runaway=True) == verdict.UNSTABLE
    assert verdict.judge(False, 0.5, runaway=True) == verdict.UNSTABLE
    assert verdict.judge(False, 1.3) == verdict.STABLE
    assert verdict.judge(False, 0.9) == verdict.STABLE
    assert set(verdict.VERDICTS) == {"stable", "energy_gain", "unstable"}


def test_describe_names_the_verdict_and_what_gave_it():
    from yade_nsd import verdict
    nan = math.nan
    assert verdict.describe("energy_gain", 0.0555, 0.255) == \
        "energy_gain (+5.5 % drift at 0.26 of the limit; not an instability)"
    assert verdict.describe("energy_gain", 0.052, nan) == \
        "energy_gain (+5.2 % drift, limit not known; nothing grew without bound)"
    assert verdict.describe("unstable", 0.32, 1.26, floor=0.013) == \
        "unstable (+32.0 % drift over a floor of +1.3 % at 1.26 x the limit)"
    assert verdict.describe("unstable", 46.7, 0.54, 1.0, 0) == \
        "unstable (energy created 46.7 x the energy put in, at 0.54 of the limit)"
    assert verdict.describe("unstable", 0.0, 1.18, 1.1e4, 0) == \
        "unstable (kinetic energy 1.1e+04 x the reference run's, at 1.18 x the limit)"
    assert verdict.describe("unstable", 5e5, 2.36, 3e9, 10, "10 bodies escaped") == \
        "unstable (10 bodies escaped, at 2.36 x the limit)"
    assert verdict.describe("unstable", math.inf, 0.9) == "unstable (a NaN, at 0.90 of the limit)"
    assert verdict.describe("stable", 0.01, 0.9) == "stable (at 0.90 of the limit)"


@pytest.mark.parametrize("drifts,kinetic,dt_limit,want,rested", [
    # drifting above the allowance, bounded, at rest: energy_gain below the limit, unstable above it
    (lambda n: 0.08, 0.0, 2.0, "energy_gain", True),
    (lambda n: 0.08, 0.0, 0.5, "unstable", False),
    (lambda n: 0.08, 0.0, None, "energy_gain", True),
    # the drift doubling every check: grows past ENERGY_RUNAWAY, unstable though below the limit
    (lambda n: 0.08 * 2 ** n, 1.0, 2.0, "unstable", False),
    # a NaN
    (lambda n: 0.0 if n < 3 else math.nan, 1.0, 2.0, "unstable", False),
    # within the allowance, or above it at a single check only
    (lambda n: 0.04, 0.0, 2.0, "stable", True),
    (lambda n: 0.08 if n == 2 else 0.0, 0.0, 2.0, "stable", True),
])
def test_settle_judges_drift_growth_and_the_limit(yade, monkeypatch, drifts, kinetic, dt_limit, want, rested):
    """verdict.settle on a column at rest with a synthetic energy balance (its EnergyWatch replaced): the
    verdict from the drift at each check, the kinetic energy and the step over dt_limit (given in units of
    the step); an energy_gain run goes on to rest, an unstable one reports no rest."""
    from yade_nsd import verdict
    from yade_nsd.study import benchmarks

    class Watch:
        def __init__(self):
            self.k_start, self.energy_in, self.max_drift, self.n = 0.0, 1.0, 0.0, 0

        def kinetic(self):
            return kinetic

        def check(self):
            self.n += 1
            d = drifts(self.n)
            self.max_drift = max(self.max_drift, d) if d == d else math.inf
            return d
    benchmarks.static_column("nsd", 5, 1e7, 0.5)
    monkeypatch.setattr(verdict, "EnergyWatch", Watch)
    dt = yade.O.dt
    res = verdict.settle(max_steps=200, chunk=10, min_hold=6 * 10 * dt, dt_limit=None if dt_limit is None else dt_limit * dt)
    assert res.verdict == want, res
    assert math.isfinite(res.steps_to_rest) == rested, res
    if want == "unstable" and kinetic:
        assert res.steps < 200, res  # the growth stopped the run
