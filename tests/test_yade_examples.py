# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE's examples with DepthTimeStepper() (scripts/study/yade_examples.py): the rewrite puts the stepper where
GlobalStiffnessTimeStepper sat or before InteractionLoop, swaps the FrictMat laws for NSD, takes the GUI out and
cuts the script at its first run; the quick table runs, the probe sees the stepper in O.engines while the scene
runs, and no row crashes. Outcomes are not asserted: the table reports them, whatever they are."""
import json
import os
import subprocess
import sys

import pytest

from yade_nsd.study import example_rewrite, yade_examples

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

GSTS_SCRIPT = '''
from yade import pack, qt, timing
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                             [Law2_ScGeom_FrictPhys_CundallStrack(label='law')]),
             GlobalStiffnessTimeStepper(timeStepUpdateInterval=10, label='ts'), NewtonIntegrator(damping=.2)]
qt.View()
v = qt.View()
v.upVector = (0, 0, 1)
O.run(100, True)
O.reload()
O.run(100, True)
'''

FIXED_SCRIPT = '''
import matplotlib
matplotlib.use('Qt5Agg')
from yade import plot
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_MindlinPhys(en=0.4)],
                             [Law2_ScGeom_MindlinPhys_Mindlin()]),
             NewtonIntegrator()]
O.dt = 1e-6
def done():
    plot.plot(noShow=True).savefig('x.png')
    O.pause()
try:
    from yade import qt
    qt.View()
except ImportError:
    pass
O.run()
'''


def engines_of(source):
    """The engines' constructor names in the O.engines list of a rewritten source, in order."""
    import ast
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "O.engines":
            return [ast.unparse(e.func) if isinstance(e, ast.Call) else ast.unparse(e) for e in node.value.elts]
    raise AssertionError("no O.engines")


def test_gsts_becomes_the_default_depth_stepper_with_its_label_and_the_script_is_cut_at_its_first_run():
    text, c = example_rewrite.rewrite(GSTS_SCRIPT, "EPILOGUE()\n", stepper="depth")
    assert c.steppers_replaced == 1 and not c.stepper_inserted and c.cut_at == "O.run(100, True)"
    assert "DepthTimeStepper(label='ts')" in text and "GlobalStiffnessTimeStepper" not in text
    assert engines_of(text)[3] == "DepthTimeStepper"
    assert "O.run" not in text and "O.reload" not in text and text.rstrip().endswith("EPILOGUE()")
    assert "from yade import pack, timing" in text and "qt = _yade_examples_no_gui" in text
    shipped, c = example_rewrite.rewrite(GSTS_SCRIPT, "", stepper="shipped")
    assert "GlobalStiffnessTimeStepper(timeStepUpdateInterval=10, label='ts')" in shipped and c.steppers_replaced == 0


def test_a_fixed_step_gets_the_stepper_before_interaction_loop_and_nsd_keeps_en_and_labels():
    text, c = example_rewrite.rewrite(FIXED_SCRIPT, "", stepper="depth", law="nsd")
    assert c.stepper_inserted and (c.ip2_swapped, c.law2_swapped) == (1, 1)
    assert engines_of(text) == ["ForceResetter", "InsertionSortCollider", "DepthTimeStepper", "InteractionLoop",
                                "NewtonIntegrator"]
    assert "Ip2_FrictMat_FrictMat_NSDPhys(en=0.4)" in text and "Law2_ScGeom_NSDPhys_NSD()" in text
    assert "Mindlin" not in text and "matplotlib.use" not in text and "plot.plot" not in text
    text, _ = example_rewrite.rewrite(GSTS_SCRIPT, "", law="nsd")
    assert "Law2_ScGeom_NSDPhys_NSD(label='law')" in text


def test_the_gui_sink_runs_what_the_script_asked_of_the_gui():
    text, _ = example_rewrite.rewrite("from yade import qt\nv = qt.View()\nv.eye = (1, 2)\nv.center(median=False)\n"
                                      "x = qt.Controller().a.b[3]\n", "")
    exec(compile(text, "rewritten", "exec"), {})


def test_what_cannot_be_done_is_refused_by_name():
    with pytest.raises(ValueError, match="stepper"):
        example_rewrite.rewrite("O.dt = 1\nO.engines = [ForceResetter()]\n", "", stepper="depth")
    with pytest.raises(ValueError, match="law"):
        example_rewrite.rewrite(GSTS_SCRIPT.replace("FrictMat_FrictMat_FrictPhys", "ViscElMat_ViscElMat_ViscElPhys")
                                .replace("Law2_ScGeom_FrictPhys_CundallStrack", "Law2_ScGeom_ViscElPhys_Basic"), "",
                                law="nsd")
    with pytest.raises(ValueError, match="edits"):
        example_rewrite.rewrite(GSTS_SCRIPT, "", edits=[("not there", "x")])


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("yade_examples")
    script = os.path.join(ROOT, "scripts", "study", "yade_examples.py")
    r = subprocess.run([sys.executable, script, "--quick", "--out", str(out)], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "done in" in r.stdout and os.path.exists(out / "README.md") and os.path.exists(out / "yade_examples.csv")
    with open(out / "rows.json") as f:
        return json.load(f)


def test_quick_table_has_every_variant_of_its_examples_and_no_crash(quick):
    names = {e.name for e in yade_examples.chosen("quick")}
    assert {r["example"] for r in quick} == names
    for name in names:
        got = [r["variant"] for r in quick if r["example"] == name]
        shipped_nsd = next(r for r in quick if r["example"] == name and r["variant"] == "shipped_nsd")
        want = list(yade_examples.VARIANTS)
        if shipped_nsd["note"].startswith("not a reference"):  # the fine NSD reference, before depth_nsd
            want[want.index("depth_nsd"):want.index("depth_nsd")] = yade_examples.FINE_VARIANTS
        assert got == want
    crashed = [(r["example"], r["variant"], r["note"]) for r in quick if r["verdict"] == "crash"]
    assert not crashed


def test_the_probe_saw_the_stepper_the_rewrite_put_in_while_the_scene_ran(quick):
    for r in quick:
        engines = r["marker_engines"]
        assert engines and engines[-1] == "PyRunner", r  # the probe printed its marker from inside the run
        if r["variant"].startswith("depth"):
            assert "DepthTimeStepper" in engines and "GlobalStiffnessTimeStepper" not in engines, r
            assert engines.index("DepthTimeStepper") < engines.index("InteractionLoop") or \
                "steppers_replaced=1" in r["changes"], r
        else:
            assert "DepthTimeStepper" not in engines, r
    triax = [r for r in quick if r["example"] == "test/triax-basic-without-plots" and r["variant"] == "shipped"]
    assert "GlobalStiffnessTimeStepper" in triax[0]["marker_engines"]


def test_the_elastic_impact_with_the_depth_stepper_is_not_faster_than_with_the_shipped_step(quick):
    """Where the current code meets it (the two-sphere Hertz impact): max speed <= 1.1 x shipped's + 3 x scatter."""
    rows = {r["variant"]: r for r in quick if r["example"] == "Benchmarks_Chung_and_Ooi/Test1"}
    shipped = [float(rows[v]["max_speed"]) for v in yade_examples.SHIPPED_TRIO]
    tol = 3 * (max(shipped) - min(shipped))
    for v in ("depth", "depth_nsd"):
        assert float(rows[v]["max_speed"]) <= 1.1 * float(rows["shipped"]["max_speed"]) + tol, rows[v]
        assert rows[v]["verdict"] != "faster_bodies" and rows[v]["ended"] == "example"


def test_the_triaxial_box_with_the_depth_stepper_is_not_faster_than_with_the_shipped_step(quick):
    """The walls TriaxialCompressionEngine moves (its max_vel read at the first update, before it has run): no
    sphere faster than under the shipped step (max speed <= 1.1 x shipped's + 3 x scatter), with either law."""
    rows = {r["variant"]: r for r in quick if r["example"] == "test/triax-basic-without-plots"}
    shipped = [float(rows[v]["max_speed"]) for v in yade_examples.SHIPPED_TRIO]
    tol = 3 * (max(shipped) - min(shipped))
    for v in ("depth", "depth_nsd"):
        assert float(rows[v]["max_speed"]) <= 1.1 * max(shipped) + tol, rows[v]
        assert rows[v]["verdict"] != "faster_bodies", rows[v]


def run_result(speed, outcome=0.38, steps=400):
    return dict(rc=0, steps=steps, sim_time=0.77, max_speed=speed, outcome=outcome, ended="cap_time")


def test_max_speed_is_judged_against_the_fastest_of_the_reference_runs_plus_their_scatter():
    """One run's max speed is one draw of a random packing: a row is faster_bodies only above SPEED_FACTOR x the
    largest of its reference's three runs + 3 x their scatter (reference_for picks them: depth against the shipped
    runs, depth_nsd against fine_nsd's where shipped_nsd is no reference, against shipped_nsd's own run where it is)."""
    ex = yade_examples
    res = {"shipped": run_result(9.5), "shipped_perturbed": run_result(9.2), "shipped_perturbed2": run_result(9.4),
           "fine_nsd": run_result(10.0), "fine_nsd_perturbed": run_result(10.8), "fine_nsd_perturbed2": run_result(10.2)}
    res["shipped_nsd"] = run_result(1e-17, steps=2)  # two steps against 400: no reference (sound())
    ref, _, ssc, speed, note = ex.reference_for("depth_nsd", res)
    assert ref is res["fine_nsd"] and speed == 10.8 and ssc == pytest.approx(0.8) and note.startswith("judged against fine")
    limit = ex.SPEED_FACTOR * 10.8 + ex.SCATTER_FACTOR * 0.8
    assert ex.SPEED_FACTOR * 10.0 + ex.SCATTER_FACTOR * 0.8 < limit - 0.1  # above the reference row's own threshold
    for v, want in ((limit - 0.05, "ok"), (limit + 0.05, "faster_bodies")):
        assert ex.verdict_of(run_result(v), ref, ssc, 0.01, 0.77, speed) == want, v
    ref, _, ssc, speed, _ = ex.reference_for("depth", res)
    assert ref is res["shipped"] and speed == 9.5 and ssc == pytest.approx(0.3)
    res["shipped_nsd"] = run_result(9.0)  # a reference: its own single run, the shipped runs' scatter
    ref, _, ssc, speed, note = ex.reference_for("depth_nsd", res)
    assert ref is res["shipped_nsd"] and speed is None and ssc == pytest.approx(0.3) and note == ""
    assert ex.verdict_of(run_result(ex.SPEED_FACTOR * 9.0 + 0.95), ref, ssc, 0.01, 0.77, speed) == "faster_bodies"
    res["shipped_nsd"] = run_result(1e-17, steps=2)
    del res["fine_nsd"]  # no fine runs: the shipped law's
    ref, _, _, speed, note = ex.reference_for("depth_nsd", res)
    assert ref is res["shipped"] and speed == 9.5 and note.startswith("judged against shipped")
    assert ex.reference_for("shipped_perturbed", res)[0] is None


def test_a_reference_a_cap_stopped_before_the_shipped_time_judges_nothing():
    """A fine reference that hit the wall cap at 9.887 s of a run to 10.5 s holds the outcome of another time."""
    shipped = dict(run_result(12.4), sim_time=10.5)
    assert yade_examples.short_of(dict(run_result(11.8), sim_time=9.887, ended="cap_wall"), shipped)
    assert not yade_examples.short_of(dict(run_result(11.8), sim_time=10.5, ended="cap_time"), shipped)
    assert not yade_examples.short_of(dict(run_result(11.8), sim_time=10.5, ended="cap_wall"), shipped)


def test_an_example_that_fixes_its_seed_gets_other_seeds_in_its_scatter_runs():
    """The scatter of an example whose packing is drawn from a fixed seed is that of other draws (its step x 0.999 and
    x 1.001 alone replay the same packing: a scatter of rounding, not of the outcome)."""
    ex = next(e for e in yade_examples.EXAMPLES if e.name == "timeStepperUsage")
    with open(os.path.join(yade_examples.examples_dir(), ex.path)) as f:
        source = f.read()
    for edits in ex.perturb_edits:
        assert edits and all(old in source for old, _ in edits)
        text, _ = example_rewrite.rewrite(source, "", edits=ex.edits + tuple(edits))
        assert "seed=1" not in text and any(new in text for _, new in edits)


def test_the_nsd_rows_without_a_shipped_reference_are_judged_against_the_fine_fixed_step(quick):
    """GSTS with NSD from the triaxial box's loose cloud takes two steps to the end: depth_nsd is judged against the
    NSD script at a fixed fine step instead, whose scatter is measured as the shipped runs' and whose half step
    shows whether it is fine enough."""
    rows = {r["variant"]: r for r in quick if r["example"] == "test/triax-basic-without-plots"}
    assert rows["shipped_nsd"]["note"].startswith("not a reference")
    assert rows["depth_nsd"]["note"].startswith("judged against fine_nsd")
    fine = [float(rows[v]["outcome"]) for v in yade_examples.FINE_TRIO]
    assert float(rows["depth_nsd"]["scatter"]) == pytest.approx(max(fine) - min(fine))
    assert "halving the step moved the outcome by" in rows["fine_nsd_half"]["note"]
    for v in yade_examples.FINE_VARIANTS:
        assert rows[v]["verdict"] == "ok" and rows[v]["ended"] == "cap_time", rows[v]


def test_a_time_capped_outcome_is_read_at_the_simulated_time_not_one_step_past_it(yade, tmp_path):
    """A sphere drifting at a constant 3 m/s, steps of 7e-4 s that do not divide the cap of 0.01 s: its x is read
    at 0.01 s exactly (3e-2 m, linear between the two steps around the cap), while the run's last step ends past it
    by up to one step (the value read there: the failing side)."""
    from yade import O, utils
    from yade.wrapper import ForceResetter, NewtonIntegrator
    from yade_nsd.study import example_probe
    O.bodies.append(utils.sphere((0, 0, 0), 0.01))
    O.bodies[0].state.vel = (3, 0, 0)
    O.engines = [ForceResetter(), NewtonIntegrator(gravity=(0, 0, 0))]
    O.dt = 7e-4
    out = tmp_path / "probe.json"
    main = sys.modules["__main__"].__dict__  # where PyRunner runs its command, as a script's globals() are
    main["O"] = O
    try:
        example_probe.run(main, str(out), sim_time=0.01, outcome="O.bodies[0].state.pos[0]")
    finally:
        for name in ("O", "_yade_examples_probe_state"):
            main.pop(name, None)
    row = json.loads(out.read_text())
    assert row["ended"] == "cap_time" and row["sim_time"] >= 0.01
    assert row["outcome"] == pytest.approx(3 * 0.01, rel=1e-12)
    assert O.bodies[0].state.pos[0] == pytest.approx(3 * row["sim_time"], rel=1e-12)
    assert O.bodies[0].state.pos[0] > 3 * 0.01 * (1 + 1e-3)
