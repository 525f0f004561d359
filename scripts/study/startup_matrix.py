# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The start-up matrix: DepthTimeStepper() with no arguments from every start-up state of yade_nsd.study.startup x
placement x container x law; one row each (verdict, first step and what set it, worst step / exact limit of the
state read, energy drift, mechanical gain, escaped spheres) in startup.csv, and a summary.md.

    scripts/yade-nsd -n -x scripts/study/startup_matrix.py --out out/startup            # 108 runs, a few minutes
    scripts/yade-nsd -n -x scripts/study/startup_matrix.py --states column2d,hexa --laws nsd --out out/s
"""
import argparse
import csv
import itertools
import os
import sys
import time

from yade_nsd.study import startup


def names(value, allowed, what):
    got = value.split(",") if value else list(allowed)
    bad = [g for g in got if g not in allowed]
    if bad:
        raise SystemExit(f"--{what}: {bad} not among {allowed}")
    return got


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--steps", type=int, default=1000, help="steps per run (default 1000)")
    p.add_argument("--states", default="", help="comma-separated subset of " + ",".join(startup.STATES))
    p.add_argument("--placements", default="", help="subset of " + ",".join(startup.PLACEMENTS))
    p.add_argument("--containers", default="", help="subset of " + ",".join(startup.CONTAINERS))
    p.add_argument("--laws", default="", help="subset of " + ",".join(startup.LAWS))
    p.add_argument("--from-csv", metavar="FILE", help="no runs: the verdicts and summary again from a startup.csv")
    a = p.parse_args(argv)
    if a.from_csv:
        with open(a.from_csv) as f:
            rows = [{k: (v if k in TEXT else float(v) if k not in ("escaped", "steps") else int(v)) for k, v in r.items()}
                    for r in csv.DictReader(f)]
        for r in rows:
            r["verdict"] = startup.verdict_of(r["escaped"], r["worst"], r["mech_gain"])
        write(rows, a.out, rows[0]["steps"])
        return
    grid = list(itertools.product(names(a.states, startup.STATES, "states"), names(a.placements, startup.PLACEMENTS, "placements"),
                                  names(a.containers, startup.CONTAINERS, "containers"), names(a.laws, startup.LAWS, "laws")))
    os.makedirs(a.out, exist_ok=True)
    t0, rows = time.time(), []
    for k, (s, pl, c, law) in enumerate(grid):
        r = startup.run(s, c, pl, law, steps=a.steps).row()
        rows.append(r)
        print(f"[{k + 1}/{len(grid)}] {s:8s} {pl:6s} {c:6s} {law:3s} {r['verdict']:11s} first dt {r['first_dt']:.3g} "
              f"({r['first_governing']})  worst dt/limit {r['worst']:.3f}  drift {r['drift']:+.3f}  mech {r['mech_gain']:+.3f}  "
              f"escaped {r['escaped']}", flush=True)
    write(rows, a.out, a.steps)
    print(f"done in {time.time() - t0:.0f} s; output in {a.out} (summary.md)", flush=True)


TEXT = ("state", "container", "placement", "law", "verdict", "first_governing")


def write(rows, out, steps):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "startup.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    bad = [r for r in rows if r["escaped"] or r["worst"] > 1 or r["mech_gain"] > startup.MECH_GAIN]
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("# Start-up matrix\n\n")
        f.write(f"{len(rows)} runs of {steps} steps (DepthTimeStepper() with no arguments): {len(bad)} with a sphere out of its "
                f"container, a step above the exact limit of the state read, or mechanical energy above what the scene was "
                f"given. Worst step / exact limit {max(r['worst'] for r in rows):.3f}; largest first step "
                f"{max(r['first_dt'] for r in rows):.3g} s; largest tracker drift {max(r['drift'] for r in rows):+.3f} "
                f"(NSD {max(r['drift'] for r in rows if r['law'] == 'nsd'):+.3f}, Hertz-Mindlin "
                f"{max((r['drift'] for r in rows if r['law'] == 'hm'), default=float('nan')):+.3f}: YADE's Hertz-Mindlin counts "
                f"its dashpots' work at the previous half step's rate).\n\n")
        f.write("| state | placement | container | law | verdict | first dt [s] | first set by | worst dt/limit | drift | mech gain | escaped |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['state']} | {r['placement']} | {r['container']} | {r['law']} | {r['verdict']} | {r['first_dt']:.3g} | "
                    f"{r['first_governing']} | {r['worst']:.3f} | {r['drift']:+.3f} | {r['mech_gain']:+.3f} | {r['escaped']} |\n")


main(sys.argv[1:])
