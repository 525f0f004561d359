# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Stability matrix: hard cases x laws x time-step policies, judged by YADE's energy tracker
(or kinetic-energy growth where boundaries do work the tracker does not count); CSV, PNG, summary.md.

    scripts/yade-nsd -n -x scripts/study/stability_matrix.py [--quick|--full] [--cases A,B] [--laws nsd,hm]
                                                        [--policies depth,gsts,...] --out DIR

The cases are in py/yade_nsd/study/hard_cases.py, the protocol in py/yade_nsd/study/matrix.py; this script only
chooses and writes.
"""
import argparse
import os
import sys
import time

from yade_nsd import policies, verdict
from yade_nsd.study import hard_cases, matrix, plots, report


def parse_args(argv):
    p = argparse.ArgumentParser(prog="stability_matrix.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", default=True, help="small scenes (default)")
    g.add_argument("--full", action="store_true", help="the full-size scenes (N = 10^4 column, ~1500-sphere beds)")
    p.add_argument("--cases", default=",".join(hard_cases.CASES), help="comma-separated subset of: " + ", ".join(hard_cases.CASES))
    p.add_argument("--laws", default="nsd,hm", help="nsd, hm or both")
    p.add_argument("--policies", default=",".join(matrix.POLICIES), help="policy names (yade_nsd.policies; '@N': update interval)")
    p.add_argument("--out", required=True, metavar="DIR")
    a = p.parse_args(argv)
    a.cases = [c for c in a.cases.split(",") if c]
    a.laws = [l for l in a.laws.split(",") if l]
    a.policies = [q for q in a.policies.split(",") if q]
    for c in a.cases:
        if c not in hard_cases.CASES:
            p.error(f"--cases: unknown case {c!r}; choose from {', '.join(hard_cases.CASES)}")
    for q in a.policies:
        try:
            policies.parse(q)
        except ValueError as e:
            p.error(f"--policies: {e}")
    return a


def summarize(out, rows, wall, command):
    s = report.Summary("Stability matrix")
    unstable = [r for r in rows if r["verdict"] == verdict.UNSTABLE]
    gain = [r for r in rows if r["verdict"] == verdict.ENERGY_GAIN]
    s.add("Command", f"`{command}` — {len(rows)} runs in {report.fmt_seconds(wall)} on this machine.")
    s.add("Matrix", f"Green: stable. Orange: energy_gain, the energy balance above "
          f"{100 * verdict.ENERGY_DRIFT_UNSTABLE:g} % of the energy put in beyond the model's own drift at a tiny "
          "step, with the step at or below the exact linearised limit (or the limit not computable) and "
          "nothing growing without bound: energy created where coarse-step collisions start or end, not an "
          "instability. Red: unstable, a NaN, an escaped body, kinetic energy "
          f"{verdict.KINETIC_GROWTH:g}x the tiny step's, energy created beyond {verdict.ENERGY_RUNAWAY:g} x the "
          "energy put in, or the balance above its allowance with the step above the limit. The numbers are "
          "the largest step over the exact linearised limit where it was computable.",
          image="stability_matrix.png")
    cols = ("case", "law", "policy", "verdict", "dt_over_limit", "energy_drift", "drift_floor", "kinetic_growth", "note")
    sentences = lambda sub: " ".join(f"{r['case']} / {r['law']} / {r['policy']}: {matrix.describe(r)}." for r in sub)
    s.add("Unstable", (f"{len(unstable)} of {len(rows)} runs. " + sentences(unstable)).strip(),
          table=report.md_table(cols, unstable) if unstable else None)
    s.add("Energy gain", (f"{len(gain)} of {len(rows)} runs. " + sentences(gain)).strip(),
          table=report.md_table(cols, gain) if gain else None)
    s.add("All runs", "", table=report.md_table(cols, rows))
    s.write(os.path.join(out, "summary.md"))


def main(argv):
    a = parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    rows = matrix.run(a.out, quick=not a.full, cases=a.cases, laws=a.laws, names=a.policies)
    plots.stability_matrix(rows, os.path.join(a.out, "stability_matrix.png"), a.policies)
    summarize(a.out, rows, time.time() - t0, " ".join(["scripts/study/stability_matrix.py"] + argv))
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)} "
          "(stability_matrix.csv, stability_matrix.png, summary.md)", flush=True)


main(sys.argv[1:])
