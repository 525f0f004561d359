"""What DepthTimeStepper.collisionTolerance costs (issue 9 item 2's goal): a small granular gas at tol = 0.01
against the best fixed step that reaches a 1 % restitution error (found by a sweep), and a settled bed with
and without the tolerance.

    scripts/yade-nsd -n -x scripts/bench_collision_tolerance.py [--duration T] [--out DIR]

The gas: yade_nsd.accuracy.granular_gas (32 spheres on a line, en = 0.5, speeds up to 0.5 m/s, walls). Each policy is
run twice on the same gas: once with the collision recorder (the realised e of every binary collision), once
for the wall time alone. Prints and writes DIR/tolerance_cost.csv.
"""
import argparse
import math
import os
import sys
import time

from yade_nsd import accuracy, analytic, report


def gas_case(label, duration, dt=None, **attrs):
    from yade import O
    accuracy.granular_gas()
    rec = accuracy.gas_run(duration, dt=dt, record=True, **attrs)
    errs = [abs(e - 0.5) / 0.5 for e in rec["es"]]
    walls = []
    for _ in range(2):  # the faster of two: the machine is shared
        accuracy.granular_gas()
        walls.append(accuracy.gas_run(duration, dt=dt, **attrs))
    w = min(walls, key=lambda r: r["wall"])
    return {"case": label, "dt": dt if dt else math.nan, "collisions": len(errs),
            "e_err_worst": max(errs) if errs else math.nan, "steps": w["steps"],
            "wall_per_sim_second": w["wall"] / duration}


def main(argv):
    p = argparse.ArgumentParser(prog="bench_collision_tolerance.py", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.1, help="simulated seconds per run")
    p.add_argument("--out", default="out/tolerance")
    a = p.parse_args(argv)
    t0 = time.time()
    g = accuracy.granular_gas()
    m = g["material"]
    Kn = analytic.hertz_kn(analytic.effective_modulus(m.young, m.poisson), g["R"] / 2)
    mr = analytic.sphere_mass(g["R"], m.density) / 2
    tc = analytic.collision_time(Kn, mr, 1.0)  # t_c of a sphere-sphere collision at 1 m/s (2 x the top speed)
    rows = []
    for label, dt, attrs in ([("tolerance 0.01", None, {"collisionTolerance": 0.01}),
                              ("tolerance 0.005", None, {"collisionTolerance": 0.005}), ("default (nCollision 7)", None, {})]
                             + [(f"fixed t_c(1 m/s)/{n}", tc / n, {}) for n in (20, 25, 30, 35, 40)]):
        rows.append(gas_case(label, a.duration, dt=dt, **attrs))
        print(rows[-1], flush=True)
    ok = [r for r in rows if r["case"].startswith("fixed") and r["e_err_worst"] <= 0.01]
    best = max(ok, key=lambda r: r["dt"]) if ok else None
    for r in rows:
        r["cost_vs_best_fixed"] = r["wall_per_sim_second"] / best["wall_per_sim_second"] if best else math.nan
    cols = ("case", "dt", "collisions", "e_err_worst", "steps", "wall_per_sim_second", "cost_vs_best_fixed")
    os.makedirs(a.out, exist_ok=True)
    report.write_csv(os.path.join(a.out, "tolerance_cost.csv"), cols, rows)
    print(report.md_table(cols, rows))
    print(f"done in {report.fmt_seconds(time.time() - t0)}", flush=True)


main(sys.argv[1:])
