# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What DepthTimeStepper.collisionTolerance costs in a granular gas (goal: <= 1.3x the best fixed step): for each tolerance T
and gas seed, the worst realised restitution error under collisionTolerance=T against the best fixed step that
reaches T (the largest of a geometric grid, ratio 1.1, found by a bracketing search), in CPU time.

    scripts/yade-nsd -n -x scripts/measure/bench_collision_tolerance.py [--duration T] [--tolerances 0.01,0.003]
                     [--seeds 1,2] [--out DIR]

The gas: yade_nsd.study.accuracy.granular_gas (32 spheres on a line, en = 0.5, speeds up to 0.5 m/s, walls). Each policy
is run once with the collision recorder (the realised e of every binary collision) and once more for its cost
alone: time.process_time() of O.run (CPU time of this process, all its threads; run it with -j1). Prints one
`RESULT tol=... seed=... worst_error=... cost_ratio=...` line per tolerance and seed (cost_ratio: CPU time of
the tolerance run over that of the best fixed step) and writes DIR/tolerance_cost.csv.
"""
import argparse
import math
import os
import sys
import time

from yade_nsd import analytic
from yade_nsd.study import accuracy, report

EN = 0.5
GRID = 1.1  # ratio of successive fixed steps per collision time


def worst_error(seed, duration, dt=None, **attrs):
    accuracy.granular_gas(en=EN, seed=seed)
    r = accuracy.gas_run(duration, dt=dt, record=True, **attrs)
    errs = [abs(e - EN) / EN for e in r["es"]]
    return (max(errs) if errs else math.nan), len(errs), r["steps"]


def cpu_time(seed, duration, dt=None, **attrs):
    accuracy.granular_gas(en=EN, seed=seed)
    return accuracy.gas_run(duration, dt=dt, **attrs)["cpu"]


def best_fixed(seed, duration, tc, tol, guess, errors):
    """The fewest steps per t_c(1 m/s), n on the grid 20 x GRID^k, whose worst error is <= tol, and the
    errors measured (errors: a cache k -> (error, collisions, steps) shared between tolerances)."""
    def err(k):
        if k not in errors:
            n = 20 * GRID ** k
            errors[k] = worst_error(seed, duration, dt=tc / n)
            print(f"  seed {seed} fixed t_c/{n:.1f}: worst error {errors[k][0]:.4%}", flush=True)
        return errors[k][0]
    k = max(0, round(math.log(guess / 20) / math.log(GRID)))
    while err(k) > tol:  # up until it passes
        k += 1
    while k > 0 and err(k - 1) <= tol:  # down while the coarser one passes too
        k -= 1
    return k


def main(argv):
    p = argparse.ArgumentParser(prog="bench_collision_tolerance.py", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.1, help="simulated seconds per run")
    p.add_argument("--tolerances", default="0.01,0.003")
    p.add_argument("--seeds", default="1,2")
    p.add_argument("--out", default="out/tolerance")
    a = p.parse_args(argv)
    tols = [float(t) for t in a.tolerances.split(",")]
    seeds = [int(s) for s in a.seeds.split(",")]
    t0 = time.time()
    g = accuracy.granular_gas()
    m = g["material"]
    Kn = analytic.hertz_kn(analytic.effective_modulus(m.young, m.poisson), g["R"] / 2)
    mr = analytic.sphere_mass(g["R"], m.density) / 2
    tc = analytic.collision_time(Kn, mr, 1.0)  # t_c of a sphere-sphere collision at 1 m/s (2 x the top speed)
    rows, results = [], []
    for seed in seeds:
        errors, guess = {}, 40.0
        for i, tol in enumerate(tols):
            e, nc, steps = worst_error(seed, a.duration, collisionTolerance=tol)
            cpu = cpu_time(seed, a.duration, collisionTolerance=tol)
            k = best_fixed(seed, a.duration, tc, tol, guess, errors)
            n = 20 * GRID ** k
            cpu_fixed = cpu_time(seed, a.duration, dt=tc / n)
            rows.append({"seed": seed, "tolerance": tol, "policy": f"collisionTolerance={tol}", "steps_per_tc": math.nan,
                         "collisions": nc, "e_err_worst": e, "steps": steps, "cpu_per_sim_second": cpu / a.duration,
                         "cost_vs_best_fixed": cpu / cpu_fixed})
            rows.append({"seed": seed, "tolerance": tol, "policy": "best fixed", "steps_per_tc": n,
                         "collisions": errors[k][1], "e_err_worst": errors[k][0], "steps": errors[k][2],
                         "cpu_per_sim_second": cpu_fixed / a.duration, "cost_vs_best_fixed": 1.0})
            results.append(f"RESULT tol={tol} seed={seed} worst_error={e:.5f} cost_ratio={cpu / cpu_fixed:.3f}"
                           f" best_fixed_steps_per_tc={n:.1f} fixed_worst_error={errors[k][0]:.5f}")
            print(rows[-2], rows[-1], results[-1], sep="\n", flush=True)
            guess = n * tol / tols[i + 1] if i + 1 < len(tols) else n  # first order: n ~ 1/tol
    cols = ("seed", "tolerance", "policy", "steps_per_tc", "collisions", "e_err_worst", "steps", "cpu_per_sim_second",
            "cost_vs_best_fixed")
    os.makedirs(a.out, exist_ok=True)
    report.write_csv(os.path.join(a.out, "tolerance_cost.csv"), cols, rows)
    print(report.md_table(cols, rows))
    print("\n".join(results))
    print(f"done in {report.fmt_seconds(time.time() - t0)}", flush=True)


main(sys.argv[1:])
