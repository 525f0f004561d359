# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The cost benchmarks run and print what the README quotes (no timing is checked: a test may not time
things on a shared machine)."""
import math
import os
import re
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")


def run(script, *args, threads=2):
    r = subprocess.run([LAUNCHER, f"-j{threads}", "-n", "-x", os.path.join(ROOT, "scripts", "measure", script), *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return r.stdout


def result(out):
    lines = [x for x in out.splitlines() if x.startswith("RESULT ")]
    assert len(lines) == 1 and out.rstrip().endswith(lines[0]), out[-3000:]  # one RESULT line, the last
    return {k: float(v) for k, v in re.findall(r"(\w+)=(\S+)", lines[0])}


@pytest.mark.slow
def test_stepper_overhead_quick_prints_a_result_line():
    out = run("bench_stepper_overhead.py", "--quick")
    res = result(out)
    assert set(res) == {"overhead_interval1", "overhead_auto"}
    assert math.isfinite(res["overhead_interval1"])
    # auto is either measured or announced as not available
    assert math.isfinite(res["overhead_auto"]) != ("auto: not available" in out)
    # every case: rest and motion, frictionless and frictional, 1 and 2 threads
    for state in ("rest", "motion"):
        for friction in ("friction 0 ", "friction 0.5 "):
            for threads in ("1 thread ", "2 threads"):
                assert any(line.strip().startswith(f"{state}, {friction}") and threads in line for line in out.splitlines()), out


def test_openmp_quick_prints_a_result_line():
    res = result(run("bench_openmp.py", "--n", "4", "--layers", "3", "--rounds", "1", "--steps", "2", "--warmup", "5"))
    assert set(res) == {"speedup_nsd", "speedup_nsd_stepper", "speedup_hm"}
    assert all(math.isfinite(v) and v > 0 for v in res.values())


def test_a_settled_bed_is_saved_once_and_loaded_as_it_was(yade, tmp_path, monkeypatch):
    """scenes.settled_compacted_bed (the benchmark's bed at rest): settled, the compacted bed has far less kinetic
    energy than while it relaxes; the second call loads the cached scene (building the bed again is not allowed),
    the same bodies where they were. Bad arguments name themselves."""
    import pytest
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    monkeypatch.setenv("YADE_NSD_CACHE", str(tmp_path))
    scenes.compacted_bed(3, 2)
    scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=10))
    O.run(30, True)
    relaxing = utils.kineticEnergy()
    ids = scenes.settled_compacted_bed(3, 2, steps=3200)
    settled, pos = utils.kineticEnergy(), [O.bodies[i].state.pos for i in ids]
    assert O.iter == 3200 and len(ids) == 18
    # (the 18-sphere bed's rattlers make its kinetic energy fluctuate tenfold from one instant to another)
    assert settled < 0.1 * relaxing
    path = scenes.settled_bed_path(3, 2, 0.0, 3200)
    assert [p.name for p in (tmp_path / "beds").iterdir()] == [os.path.basename(path)]  # no temporary file left
    O.reset()

    def no_building(*args, **kw):
        raise AssertionError("the bed was built again")
    monkeypatch.setattr(scenes, "compacted_bed", no_building)
    assert scenes.settled_compacted_bed(3.0, 2, steps=3200) == ids
    assert O.iter == 3200 and [O.bodies[i].state.pos for i in ids] == pos
    for bad, name in ((dict(steps=0), "steps"), (dict(steps=1.5), "steps"), (dict(steps=True), "steps"),
                      (dict(friction="x"), "friction"), (dict(friction=2.0), "friction")):
        with pytest.raises(ValueError, match=name):
            scenes.settled_compacted_bed(3, 2, **bad)
    with pytest.raises(ValueError, match="layers"):
        scenes.settled_compacted_bed(3, 0)


def test_the_bed_key_follows_the_saved_attributes_only():
    """The settled beds' cache key reads what a class's archive holds: a saved attribute added, removed or made
    noSave changes it; a report attribute (noSave) added, or a docstring changed, does not."""
    from yade_nsd import scenes
    decl = '''YADE_CLASS_BASE_DOC_ATTRS(Foo,Bar,"doc",
        ((Real,a,1,,"saved"))
        ((int,b,0,(Attr::readonly|Attr::noSave),"a report"))
    );'''
    form = scenes.saved_form(decl)
    assert form == ["Foo Bar", "Real a"]
    assert scenes.saved_form(decl.replace('"a report"', '"another text"').replace('"doc"', '"other"')) == form
    report = decl.replace("((int,b", '((bool,c,false,(Attr::readonly|Attr::noSave),"new report"))\n        ((int,b')
    assert scenes.saved_form(report) == form
    assert scenes.saved_form(decl.replace("((Real,a,1,,", "((Real,a,1,Attr::noSave,")) != form
    assert scenes.saved_form(decl.replace("((int,b,0,(Attr::readonly|Attr::noSave)", "((int,b,0,Attr::readonly")) != form
