#!/usr/bin/env python3
# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE's examples/timeStepperUsage.py rewritten as the examples' table runs it (GSTS active from the start, or
DepthTimeStepper() in its place), traced at every step to 0.02068 s: porosity, the cell's strain rate, O.dt,
stress_xx; prints them at a few times (where the porosity of two runs parts: the cell's start-up ramp).

    scripts/yade-nsd -n -x scripts/study/timestepper_usage_trace.py shipped
    scripts/yade-nsd -n -x scripts/study/timestepper_usage_trace.py depth
    scripts/yade-nsd -n -x scripts/study/timestepper_usage_trace.py fixed 1e-6     # GSTS dead, O.dt fixed
"""
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "py"))

from yade_nsd.study import example_rewrite, yade_examples  # noqa: E402

END = 0.02068  # s: the shipped run's simulated time in the full table (6000 steps)
TIMES = (1e-4, 3e-4, 1e-3, 5e-3, 1e-2, 2e-2, END)

if __name__ == "__main__":
    kind = sys.argv[1] if len(sys.argv) > 1 else "shipped"
    if kind not in ("shipped", "depth", "fixed"):
        raise SystemExit("usage: timestepper_usage_trace.py shipped|depth|fixed DT")
    fixed = f"ts.dead = True\nO.dt = {float(sys.argv[2])!r}\n" if kind == "fixed" else ""
    src = os.path.join(yade_examples.examples_dir(), "timeStepperUsage.py")
    with open(src) as f:
        text = f.read().replace("ts.active = False", "ts.active = True")
    epilogue = fixed + f"""
_trace = []
O.engines = O.engines + [PyRunner(iterPeriod=1, command="_trace.append((O.iter, O.time, O.dt, porosity(), "
                                                      "O.cell.velGrad[0, 0], triax.stress[0]))")]
while O.time < {END!r}:
    O.run(1, True)
for _t in {TIMES!r}:
    _r = next((r for r in _trace if r[1] >= _t * (1 - 1e-9)), _trace[-1])
    print("TRACE t %.4g s: step %d, dt %.3g s, porosity %.6f, strain rate %.4f /s, stress_xx %.1f Pa" % (_r[1], _r[0], _r[2], _r[3], _r[4], _r[5]))
"""
    source, _ = example_rewrite.rewrite(text, epilogue, "depth" if kind == "depth" else "shipped", "shipped")
    with tempfile.TemporaryDirectory() as d:
        script = os.path.join(d, "traced.py")
        with open(script, "w") as f:
            f.write(source)
        here = os.getcwd()
        os.chdir(d)
        try:
            exec(compile(source, script, "exec"), globals())
        finally:
            os.chdir(here)  # before the directory goes
