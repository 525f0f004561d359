# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Chung & Ooi's particle-impact benchmark (tests 1-4) for the NSD law and DepthTimeStepper, YADE's Hertz-Mindlin beside them.

    scripts/yade-nsd -n -x scripts/study/validation.py --quick|--full --out DIR

--quick: the first material of each test, en in {0.2, 0.6, 1}, 8 incidence angles, the configurations nsd,
nsd-default and nsd-tol0.01 (and test 4's fine-step NSD reference); --full: both materials of each test, en in
{0.2, 0.4, 0.6, 0.8, 1}, 5-85 deg by 5, every configuration of yade_nsd.study.validation.RUN_CONFIGS (and both laws'
references, whose own error it estimates: test4_reference.csv). Writes test1.csv ... test4.csv (one row per run:
yade_nsd.study.validation's columns), cost.csv (steps per contact and wall time per test and configuration), with --full
in_touch.csv (the start in touch against starts just apart),
test1_force_overlap.png, test2_force_overlap.png, test3_restitution.png, test4_oblique.png, quantities.csv (every quantity
under collisionQuantities 'normal' and 'all' at collisionTolerance 0.1, 0.01, 0.001, and the best fixed step) and summary.md. The
set-ups, measurements and analytic values are in py/yade_nsd/study/validation.py; this script only chooses and writes.
"""
import argparse
import math
import os
import sys
import time

from yade_nsd.study import report
from yade_nsd.study import validation as V

CURVE_CONFIGS = ("hm", "nsd", "nsd-default")  # drawn in the force-overlap plots (those the run has)


def pct(v):
    return "–" if not (isinstance(v, float) and math.isfinite(v)) else f"{100 * v:+.3f} %"


def deg(v):
    return "–" if not (isinstance(v, float) and math.isfinite(v)) else f"{v:+.3f}°"


def worst_table(rows, test, columns, where=None):
    """A markdown table of validation.worst_errors: each error with where its worst case was found."""
    ws = V.worst_errors(rows, test, where)
    fmt = {c: (deg if "rebound" in c else pct) for c in columns}
    out = [{"config": w["config"], **{c: f"{fmt[c](w[c])}" + (f" ({w[c + '_at']})" if w[c + "_at"] else "")
                                      for c in columns}} for w in ws]
    return report.md_table(("config",) + tuple(columns), out, {c: str for c in columns})


def main(argv):
    p = argparse.ArgumentParser(prog="validation.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--quick", dest="grid", action="store_const", const="quick")
    g.add_argument("--full", dest="grid", action="store_const", const="full")
    p.add_argument("--out", required=True, metavar="DIR")
    a = p.parse_args(argv)
    grid = V.GRIDS[a.grid]
    configs, mats = grid["configs"], grid["materials"]
    os.makedirs(a.out, exist_ok=True)
    out = lambda name: os.path.join(a.out, name)  # noqa: E731
    t0, c0 = time.time(), time.process_time()

    rows, curves = {}, {}
    for test in (1, 2):
        curves[test] = {}
        rows[test] = V.elastic_rows(test, configs, mats, curves=curves[test], progress=True)
        report.write_csv(out(f"test{test}.csv"), V.COLUMNS[test], rows[test])
        V.plot_force_overlap(test, {k: v for k, v in curves[test].items() if k[1] in CURVE_CONFIGS},
                             out(f"test{test}_force_overlap.png"))
    rows[3] = V.test3_rows(configs, grid["ens"], mats, progress=True)
    report.write_csv(out("test3.csv"), V.COLUMNS[3], rows[3])
    V.plot_restitution(rows[3], out("test3_restitution.png"))
    rows[4] = V.test4_rows(configs, grid["angles"], mats, progress=True)
    report.write_csv(out("test4.csv"), V.COLUMNS[4], rows[4])
    V.plot_oblique(rows[4], out("test4_oblique.png"))
    ref_err = touch = None
    if a.grid == "full":
        print("[in touch] phase 0 against starts 1e-9 and 1e-6 of a step apart", flush=True)
        touch = V.in_touch_rows(configs, grid["ens"], mats)
        report.write_csv(out("in_touch.csv"), V.IN_TOUCH_COLUMNS, touch)
        print("[test 4] the references' own error (each at 3x its step)", flush=True)
        laws = sorted({V.CONFIGS[c][0] for c in configs})
        ref_err = V.reference_error_rows(grid["angles"], mats, laws)
        report.write_csv(out("test4_reference.csv"), V.REFERENCE_ERROR_COLUMNS, ref_err)
    cost = V.cost_rows([r for t in (1, 2, 3, 4) for r in rows[t]])
    report.write_csv(out("cost.csv"), V.COST_COLUMNS, cost)
    print("[quantities] every quantity: collisionQuantities 'normal' and 'all', the best fixed step", flush=True)
    quantities = V.quantity_rows(a.grid, progress=True)
    report.write_csv(out("quantities.csv"), V.QUANTITY_COLUMNS, quantities)
    wall, cpu = time.time() - t0, time.process_time() - c0
    write_summary(a, argv, rows, cost, ref_err, touch, wall, cpu, quantities)
    print(f"done in {report.fmt_seconds(wall)} (CPU {report.fmt_seconds(cpu)}); output in {os.path.abspath(a.out)} "
          "(test1.csv ... test4.csv, cost.csv, PNGs, summary.md)", flush=True)


def quantity_tables(rows):
    """Two markdown tables of validation.quantity_rows: the worst |error| of every quantity per configuration and
    tolerance (over the cases, with the case), and per case the steps per contact of 'normal', 'all' and the best
    fixed step with the ratio all / best fixed."""
    worst = []
    for tol in dict.fromkeys(r["tolerance"] for r in rows):
        for c in ("normal", "all", "best fixed", "best fixed from on"):
            sub = [r for r in rows if r["tolerance"] == tol and r["config"] == c]
            row = {"tolerance": f"{tol:g}", "config": c}
            for q in V.QUANTITIES:
                vals = [r for r in sub if math.isfinite(r[q])]
                w = max(vals, key=lambda r: r[q])
                row[q] = f"{100 * w[q]:.3f} % ({w['case']})"
            worst.append(row)
    steps = []
    for key in dict.fromkeys((r["case"], r["tolerance"]) for r in rows):
        by = {r["config"]: r for r in rows if (r["case"], r["tolerance"]) == key}
        a, b, c = by["all"]["steps_mean"], by["best fixed"]["steps_mean"], by["best fixed from on"]["steps_mean"]
        steps.append({"case": key[0], "tolerance": f"{key[1]:g}", "normal": by["normal"]["steps_mean"], "all": a,
                      "best fixed": b, "from on": c, "all / best fixed": a / b, "all / from on": a / c,
                      "all: worst / tol": max(by["all"][q] for q in V.QUANTITIES if math.isfinite(by["all"][q])) / key[1],
                      "wall all [ms]": 1e3 * by["all"]["wall_mean_s"], "wall best fixed [ms]": 1e3 * by["best fixed"]["wall_mean_s"]})
    f1 = {k: ".1f" for k in ("normal", "all", "best fixed", "from on", "wall all [ms]", "wall best fixed [ms]")}
    f2 = {k: ".2f" for k in ("all / best fixed", "all / from on", "all: worst / tol")}
    return (report.md_table(("tolerance", "config") + V.QUANTITIES, worst, {q: str for q in V.QUANTITIES}),
            report.md_table(tuple(steps[0]), steps, {**f1, **f2}))


def write_summary(a, argv, rows, cost, ref_err, touch, wall, cpu, quantities):
    s = report.Summary("Chung & Ooi's impact benchmark: NSD, DepthTimeStepper, Hertz-Mindlin")
    s.add("Command", f"`scripts/yade-nsd -n -x scripts/study/validation.py {' '.join(argv)}`: wall {report.fmt_seconds(wall)}, "
          f"CPU {report.fmt_seconds(cpu)} ({os.cpu_count()} cores). Configurations: hm, nsd at "
          f"{V.FINE_FRACTION:g} x the Rayleigh time (bodies in touch); nsd-default, nsd-tolT under DepthTimeStepper "
          f"at {V.PHASES} onset phases (gap = phase x u x its first step); nsd-fine, hm-fine at "
          f"{V.REFERENCE_FRACTION:g} x the Rayleigh time (test 4's references). Errors: measured / reference - 1 "
          "(rebound angle: measured - reference, degrees), the worst over materials, cases and phases, with where "
          "it was found. Largest overlap and force: sampled at the steps.")
    cols12 = ("err_overlap", "err_force", "err_time")
    s.add("Test 1: sphere-sphere, 20 m/s head on", "Against Hertz: largest overlap, largest force, contact time "
          "(from the free flights before and after).", table=worst_table(rows[1], 1, cols12),
          image="test1_force_overlap.png")
    s.add("Test 2: sphere-plane, 0.2 m/s", "Against Hertz for the plane 1000 x stiffer than the sphere.",
          table=worst_table(rows[2], 2, cols12), image="test2_force_overlap.png")
    rt = V.restitution_table(rows[3])
    s.add("Test 3: sphere-plane, 3.9 m/s, en = 0.2 ... 1", "Realised e / en - 1: over, the largest (an over-restitution "
          "if positive); per en the worst in magnitude.",
          table=report.md_table(tuple(rt[0]), rt, {k: pct for k in rt[0] if k != "config"}),
          image="test3_restitution.png")
    sliding = lambda r: r["regime"] == "sliding"  # noqa: E731
    sticking = lambda r: r["regime"] == "sticking"  # noqa: E731
    th0 = V.sliding_threshold(V.SETUPS[4]["mu"], V.TEST4_EN)
    s.add("Test 4: oblique sphere-plane, 3.9 m/s, mu = 0.092, en = 0.98",
          f"Gross sliding above {th0:.2f} deg: against the rigid-body solution (et, omega' R/(v sin theta), "
          "the contact point's rebound angle).",
          table=worst_table(rows[4], 4, ("err_et_an", "err_omega_an", "err_rebound_an"), sliding),
          image="test4_oblique.png")
    s.add("Test 4 against the fine-step reference, sliding", "Each law's reference (nsd-fine, hm-fine).",
          table=worst_table([r for r in rows[4] if r["config"] not in V.REFERENCES.values()], 4,
                            ("err_et_ref", "err_omega_ref", "err_rebound_ref"), sliding))
    s.add("Test 4 against the fine-step reference, sticking", f"Below {th0:.2f} deg the rigid-body solution does not "
          "hold (tangential compliance).",
          table=worst_table([r for r in rows[4] if r["config"] not in V.REFERENCES.values()], 4,
                            ("err_et_ref", "err_omega_ref", "err_rebound_ref"), sticking))
    if ref_err:
        worst = {q: max(ref_err, key=lambda r: abs(r[q])) for q in ("err_et", "err_omega", "err_rebound")}
        s.add("Test 4: the references' own error", "Estimated from the reference and a run at 3 x its step (first "
              "order: difference / 2); the worst over the angles: " + ", ".join(
                  f"{q[4:]} {(deg if q == 'err_rebound' else pct)(w[q])} ({w['config']}, {w['material']}, {w['angle']:g} deg)"
                  for q, w in worst.items()) + ". All: test4_reference.csv.")
    if touch:
        piv = []
        for key in dict.fromkeys((r["test"], r["config"], r["en"]) for r in touch):
            sub = [r for r in touch if (r["test"], r["config"], r["en"]) == key]
            row = {"test": key[0], "config": key[1], "en": key[2]}
            for off in dict.fromkeys(r["offset"] for r in sub):
                vals = [r["err_e"] for r in sub if r["offset"] == off]
                row[f"offset {off:g}"] = f"{pct(min(vals))} ... {pct(max(vals))}"
            piv.append(row)
        s.add("Bodies in touch at the start", "Realised e/en - 1 with the bodies in touch (offset 0, phase 0) and "
              "offset x u x the first step apart, the range over the materials (in_touch.csv).",
              table=report.md_table(tuple(piv[0]), piv, {k: str for k in piv[0] if k.startswith("offset")}))
    s.add("Steps per contact and wall time", "steps: the steps during which the contact existed (over the runs: "
          "mean, min, max); wall time of a run: scene built, steps, measurements.",
          table=report.md_table(V.COST_COLUMNS, cost, {"steps_mean": ".1f", "wall_mean_s": lambda v: f"{1e3 * v:.2f} ms",
                                                        "wall_total_s": ".2f"}))
    worst, steps = quantity_tables(quantities)
    s.add("Every quantity: collisionQuantities 'normal' and 'all', the best fixed step",
          "The worst |error| over the phases and cases (tests 1-2 against Hertz, 3-4 against nsd-fine, e against en) of "
          "the largest overlap and force, the contact time, e, et (relative), the rebound spin in rolling-off units "
          "(|d omega' R/(v sin theta)| / (5/7)) and the rebound angle over the incidence angle; 'normal': nsd-tolT, "
          "'all': nsd-allT; best fixed: the largest fixed step at which every quantity is within T at every phase (the "
          "first met scanning n up by 2 %: the error is a sawtooth in n, so it may be one of its dips); from on: the "
          "first n from which every n scanned up to 2x meets it.",
          table=worst)
    s.add("Steps per contact: 'normal', 'all' and the best fixed step", "Mean over the phases of the steps the "
          "contact lasted, and the wall time of a run (quantities.csv).", table=steps)
    s.write(os.path.join(a.out, "summary.md"))


main(sys.argv[1:])
