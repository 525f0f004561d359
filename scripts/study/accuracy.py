# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time: the registered problems of yade_nsd.study.cost (binary collisions, a
settled column, a pulse in a loaded column, the energy balance of an elastic bed, a frictional pour's
trajectory), each at fixed steps from its stability limit down to 1/100
of it and under every policy of the benchmark suite; error against cost (CPU s per simulated s).

    scripts/yade-nsd -n -x scripts/study/accuracy.py [--quick|--full] --out DIR [--problems collision,pulse]
    scripts/yade-nsd -n -x scripts/study/accuracy.py --fit --out DIR [--header pkg/nsd/kernels/CollisionErrorModelTable.hpp]
    scripts/yade-nsd -n -x scripts/study/accuracy.py --check-model --out DIR

Writes cost.csv (cost.COST_COLUMNS), to_reach.csv, scaling.csv, cost_<problem>.png, pareto.png and summary.md;
with the collision problem also collisions.csv, steps_needed.csv, convergence_order.csv and
collision_errors.png; with the pulse problem pulse.csv (errors against the chain's prediction too); with the
energy-balance and pour problems order_energy.csv and order_pour.csv (their observed orders). With
--fit: the error model of DepthTimeStepper.collisionTolerance instead, error_model_sweep.csv (its data),
error_model.csv (the monotone table), error_model_tail.csv (the tail orders and their residuals) and, with
--header, the C++ table. With --check-model: error_model_check.csv, the worst error DepthTimeStepper's
collisionTolerance realises in binary collisions at and between the fit's nodes, against the tolerance
(accuracy.model_check_rows; its largest ratio sets the model's margin). The logic is in py/yade_nsd/ (cost.py, accuracy.py, accuracy_column.py,
accuracy_beds.py); this
script only chooses and writes. Run it at -j1: the costs are CPU times of one thread.
"""
import argparse
import inspect
import os
import sys
import time

from yade_nsd.study import accuracy, accuracy_beds, accuracy_column, cost, plots, report

# the problems' own tables: (file, columns)
DETAILS = {"collision": ("collisions.csv", accuracy.COLLISION_COLUMNS),
           "pulse": ("pulse.csv", accuracy_column.PULSE_DETAIL_COLUMNS)}
# the problems' convergence orders from the runs they made (cached: nothing is run again): (file, columns, function)
ORDERS = {"energy_balance": ("order_energy.csv", accuracy_beds.ORDER_COLUMNS, accuracy_beds.energy_order_rows),
          "pour_trajectory": ("order_pour.csv", accuracy_beds.ORDER_COLUMNS, accuracy_beds.pour_order_rows)}
# the cases drawn in cost_<problem>.png (all are in cost.csv): the full collision grid has 42
PLOT_CASES = {"collision": lambda c: c.startswith("sphere-wall") and c.endswith("v0.5") or c.startswith("sphere-sphere en0.5 xi0.25 v0.5")
              or c.startswith("sphere-sphere en1 xi0.25 v0.5")}


def main(argv):
    p = argparse.ArgumentParser(prog="accuracy.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", dest="grid", action="store_const", const="quick")
    g.add_argument("--full", dest="grid", action="store_const", const="full")
    g.add_argument("--fit", dest="grid", action="store_const", const="fit")
    g.add_argument("--check-model", dest="grid", action="store_const", const="check")
    p.set_defaults(grid="quick")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--problems", default="all", help=f"comma-separated, of {', '.join(cost.PROBLEMS)} (default all)")
    p.add_argument("--header", metavar="FILE", help="with --fit: write the C++ table there")
    p.add_argument("--check-seed", type=int, default=11, help="with --check-model: seed of its random points")
    a = p.parse_args(argv)
    try:
        names = cost.parse_problems(a.problems)
    except ValueError as e:
        p.error(str(e))
    os.makedirs(a.out, exist_ok=True)
    t0, c0 = time.time(), time.process_time()
    if a.grid == "fit":
        return fit(a, t0)
    if a.grid == "check":
        return check_model(a, t0)
    rows, details = [], {}
    for name in names:
        fn = cost.problem(name)
        prog = report.Progress(name, cost.case_count(name, a.grid))
        kw = {}
        if "detail" in inspect.signature(fn).parameters:
            kw["detail"] = details.setdefault(name, [])
        rows += fn(a.grid, progress=prog, **kw)
        report.write_csv(os.path.join(a.out, "cost.csv"), cost.COST_COLUMNS, rows)  # after each problem: a partial run keeps its rows
        if name in details and name in DETAILS:
            report.write_csv(os.path.join(a.out, DETAILS[name][0]), DETAILS[name][1], details[name])
        if name in ORDERS:
            fname, cols, orders_of = ORDERS[name]
            report.write_csv(os.path.join(a.out, fname), cols, orders_of(a.grid))
    reach = cost.to_reach(rows)
    report.write_csv(os.path.join(a.out, "to_reach.csv"), cost.TO_REACH_COLUMNS, reach)
    scal = cost.scaling(rows)
    report.write_csv(os.path.join(a.out, "scaling.csv"), cost.SCALING_COLUMNS, scal)
    for name in names:
        cost.plot_error_vs_cost(rows, os.path.join(a.out, f"cost_{name}.png"), problem=name, cases=PLOT_CASES.get(name))
    cost.plot_pareto([r for r in rows if PLOT_CASES.get(r["problem"], lambda c: True)(r["case"])],
                     os.path.join(a.out, "pareto.png"))
    s = report.Summary("What accuracy costs in time")
    steps = orders = None
    if "collision" in details:
        crow = details["collision"]
        steps = accuracy.steps_rows(a.grid, report.Progress("steps needed", len(accuracy.GRIDS[a.grid]["ens"]) * len(accuracy.GRIDS[a.grid]["xis"])))
        report.write_csv(os.path.join(a.out, "steps_needed.csv"), accuracy.STEPS_COLUMNS, steps)
        orders = accuracy.order_rows(crow)
        report.write_csv(os.path.join(a.out, "convergence_order.csv"), accuracy.ORDER_COLUMNS, orders)
        plots.collision_errors(crow, os.path.join(a.out, "collision_errors.png"))
    wall, cpu = time.time() - t0, time.process_time() - c0
    s.add("Command", f"`scripts/yade-nsd -n -x scripts/study/accuracy.py {' '.join(argv)}`: wall {report.fmt_seconds(wall)}, "
          f"CPU {report.fmt_seconds(cpu)} on this machine ({os.cpu_count()} cores). Costs: time.process_time() of the "
          "stepping, per simulated second (cost.py).")
    for name in names:
        s.add(f"Error against cost: {name}", "Fixed steps F x the problem's stability limit as a line (x: unstable), "
              "every other policy as a marker (open: unstable, by growth)" + (", some of the cases (all in cost.csv)"
                                                                              if name in PLOT_CASES else "") + ".",
              image=f"cost_{name}.png")
    s.add("Pareto fronts", "Per case, the stable runs no other is both cheaper and more accurate than.", image="pareto.png")
    s.add("To reach an error", "The cheapest stable run with error <= target; cost_vs_limit: its cost over that of the "
          "step at the stability limit (fixed:1, or the largest stable fixed step: limit_policy).",
          table=report.md_table(cost.TO_REACH_COLUMNS, reach))
    s.add("Scaling with the step", "Order p of error ~ dt^p fitted over the stable fixed steps with a positive error.",
          table=report.md_table(cost.SCALING_COLUMNS, scal))
    if "pulse" in details:
        s.add("Pulse against the chain's prediction", "error_chain: against the long-wave travel time sum sqrt(m/k_i); "
              "error_linear: against the linearised chain's exact arrival (modes); error_reference: against the run "
              f"at {accuracy_column.REFERENCE_FRACTION:g} x the limit (the cost rows' error).",
              table=report.md_table(accuracy_column.PULSE_DETAIL_COLUMNS, details["pulse"]))
    if steps is not None:
        s.add("Collisions: restitution error against steps per contact",
              "Worst (over the onset phases) and mean relative error of the realised restitution; stars: "
              "DepthTimeStepper's default step.", image="collision_errors.png")
        s.add("Collisions: observed order of convergence", "Fit of log error against log n over n >= 10 (worst phase, "
              "and the mean absolute error over the phases).", table=report.md_table(accuracy.ORDER_COLUMNS, orders))
        s.add("Collisions: steps per contact a tolerance needs", "Worst onset phase; cost_vs_stability: that many times "
              "the steps of the collision's peak-stiffness stability limit (about 2 steps per contact); inf: more than 2000.",
              table=report.md_table(accuracy.STEPS_COLUMNS, steps))
        depth = [r for r in details["collision"] if r["policy"] == "depth"]
        s.add("Collisions: DepthTimeStepper's default", "steps_per_contact: the steps the contact lasted (mean over the "
              "phases).", table=report.md_table(("pair", "en", "xi", "v", "steps_per_contact", "e_mean", "e_worst",
                                                  "e_err_worst"), depth))
    s.write(os.path.join(a.out, "summary.md"))
    print(f"done in {report.fmt_seconds(wall)} (CPU {report.fmt_seconds(cpu)}); output in {os.path.abspath(a.out)} "
          "(cost.csv, to_reach.csv, scaling.csv, cost_*.png, pareto.png, summary.md)", flush=True)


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


def check_model(a, t0):
    points = accuracy.check_points(seed=a.check_seed)
    prog = report.Progress("check", -(-len(points) // 25))
    rows = accuracy.model_check_rows(points, progress=prog)
    report.write_csv(os.path.join(a.out, "error_model_check.csv"), accuracy.CHECK_COLUMNS, rows)
    worst = max(rows, key=lambda r: r["ratio"])
    print(f"largest error / tolerance {worst['ratio']:.4f} (en {worst['en']:g}, xi {worst['xi']:g}, tol {worst['tolerance']:g});"
          f" {sum(r['ratio'] > 1 for r in rows)} of {len(rows)} above 1", flush=True)
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)}", flush=True)


main(sys.argv[1:])
