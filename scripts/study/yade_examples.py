#!/usr/bin/env python3
# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE's own example scripts run with DepthTimeStepper() in place of their shipped step (GlobalStiffnessTimeStepper
or a fixed O.dt), with and without the NSD law: one row per example and variant, with a verdict
(py/yade_nsd/study/yade_examples.py says how rows are made and judged).

    scripts/study/yade_examples.py --quick --out out/yade_examples      # two small examples, short caps (about a minute)
    scripts/study/yade_examples.py --full --out docs/results/yade_examples
    scripts/study/yade_examples.py --full --examples spheresFactory,timeStepperUsage --out out/ex

Each run is its own YADE process (scripts/yade-nsd), one at a time; this script itself needs only Python 3 (it
can also be run as scripts/yade-nsd -n -x scripts/study/yade_examples.py ...). Writes yade_examples.csv, README.md (the
table) and rows.json into --out.
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "py"))

from yade_nsd.study import yade_examples  # noqa: E402

if __name__ == "__main__":
    yade_examples.main(sys.argv[1:], "scripts/study/yade_examples.py " + " ".join(sys.argv[1:]))
