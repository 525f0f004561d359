"""What accuracy costs in time (issue 9), binary collisions: the realised restitution against the steps per
contact at every onset phase, the steps a tolerance needs, and what DepthTimeStepper's default realises.

    scripts/yade-nsd -n -x scripts/accuracy.py [--quick|--full] --out DIR
    scripts/yade-nsd -n -x scripts/accuracy.py --fit --out DIR [--header pkg/nsd/CollisionErrorModelTable.hpp]

Writes collisions.csv, steps_needed.csv, convergence_order.csv, collision_errors.png and summary.md. With --fit:
the error model of DepthTimeStepper.collisionTolerance instead, error_model_sweep.csv (its data),
error_model.csv (the monotone table), error_model_tail.csv (the tail orders and their residuals) and, with
--header, the C++ table. The logic is in py/yade_nsd/accuracy.py; this script only chooses and writes.
"""
import argparse
import os
import sys
import time

from yade_nsd import accuracy, plots, report


def main(argv):
    p = argparse.ArgumentParser(prog="accuracy.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", dest="grid", action="store_const", const="quick")
    g.add_argument("--full", dest="grid", action="store_const", const="full")
    g.add_argument("--fit", dest="grid", action="store_const", const="fit")
    p.set_defaults(grid="quick")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--header", metavar="FILE", help="with --fit: write the C++ table there")
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    if a.grid == "fit":
        return fit(a, t0)
    G = accuracy.GRIDS[a.grid]
    ncases = len(G["pairs"]) * len(G["ens"]) * len(G["xis"]) * len(G["vs"]) + len(G["ens"]) * len(G["xis"])
    prog = report.Progress("accuracy", ncases)
    rows = accuracy.collision_rows(a.grid, prog)
    report.write_csv(os.path.join(a.out, "collisions.csv"), accuracy.COLLISION_COLUMNS, rows)
    steps = accuracy.steps_rows(a.grid, prog)
    report.write_csv(os.path.join(a.out, "steps_needed.csv"), accuracy.STEPS_COLUMNS, steps)
    orders = accuracy.order_rows(rows)
    report.write_csv(os.path.join(a.out, "convergence_order.csv"), accuracy.ORDER_COLUMNS, orders)
    plots.collision_errors(rows, os.path.join(a.out, "collision_errors.png"))
    s = report.Summary("What accuracy costs: binary collisions")
    wall = time.time() - t0
    s.add("Command", f"`scripts/accuracy.py {' '.join(argv)}`: {report.fmt_seconds(wall)} on this machine.")
    s.add("Restitution error against steps per contact",
          "Worst (over the onset phases) and mean relative error of the realised restitution; damped contacts "
          "converge at first order in 1/n (the dashpot sees the half-step velocity, the contact starts and "
          "ends on step boundaries), elastic ones faster; stars: DepthTimeStepper's default step.",
          image="collision_errors.png")
    s.add("Observed order of convergence", "Fit of log error against log n over n >= 10 (worst phase, and the mean "
          "absolute error over the phases).", table=report.md_table(accuracy.ORDER_COLUMNS, orders))
    s.add("Steps per contact a tolerance needs", "Worst onset phase; cost_vs_stability: that many times the steps "
          "of the collision's peak-stiffness stability limit (about 2 steps per contact); inf: more than 2000.",
          table=report.md_table(accuracy.STEPS_COLUMNS, steps))
    depth = [r for r in rows if r["policy"] == "depth"]
    s.add("DepthTimeStepper's default", "steps_per_contact: the steps the contact lasted (mean over the phases).",
          table=report.md_table(
        ("pair", "en", "xi", "v", "steps_per_contact", "e_mean", "e_worst", "e_err_worst"), depth))
    s.write(os.path.join(a.out, "summary.md"))
    print(f"done in {report.fmt_seconds(wall)}; output in {os.path.abspath(a.out)} (collisions.csv, steps_needed.csv, "
          "collision_errors.png, summary.md)", flush=True)


def fit(a, t0):
    prog = report.Progress("fit", len(accuracy.FIT_ENS) * len(accuracy.FIT_XIS))
    rows = accuracy.fit_sweep_rows(progress=prog)
    report.write_csv(os.path.join(a.out, "error_model_sweep.csv"), accuracy.FIT_COLUMNS, rows)
    table, tails = accuracy.fit_error_model(rows)
    report.write_csv(os.path.join(a.out, "error_model.csv"), accuracy.MODEL_COLUMNS, table)
    report.write_csv(os.path.join(a.out, "error_model_tail.csv"), accuracy.TAIL_COLUMNS, tails)
    if a.header:
        with open(a.header, "w") as f:
            f.write(accuracy.error_model_header(table, tails))
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)}", flush=True)


main(sys.argv[1:])
