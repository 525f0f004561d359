# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Time to solution: wall time of each time-step policy to the same simulated time from the same state, against the
oracle (the largest stable fixed fraction of the default's mean step, found afterwards by bisection) and the
accurate oracle (the largest one that is also no less accurate than the default).

    scripts/yade-nsd -n -x scripts/study/bench_time_to_solution.py --quick --out DIR [--threads 1,2] [--scenes column_1d,bed]
    scripts/yade-nsd -n -x scripts/study/bench_time_to_solution.py --full --out DIR --threads 1,2

--threads: the OpenMP thread counts; each is run as its own YADE process (scripts/yade-nsd -jN), one after the
other, the first measuring every scene's duration, reference and oracle (DIR/oracle_cache.json, removed at the
start unless --reuse-oracle) and the others reusing them. Default: this process's thread count (its -jN).
--scenes: only the scenes whose label contains one of these words.
Output: DIR/time_to_solution.csv (one row per scene, law, threads, policy: median over the rounds),
DIR/time_to_solution_runs.csv (every run), DIR/time_to_solution.png, DIR/time_to_solution.md; progress on stderr;
the last line of stdout: RESULT wall_over_oracle_max=... wall_over_best_safe_peer_max=... stepper_share_default_max=...
wall_over_accurate_oracle_max=... wall_over_best_accurate_peer_max=... (over the default's rows). The protocol: py/yade_nsd/study/time_to_solution.py.
"""
import argparse
import os
import subprocess
import sys
import time

from yade_nsd.study import report
from yade_nsd.study import time_to_solution as T

import yade_nsd  # noqa: E402  (the checkout's: scripts/ is beside py/)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(yade_nsd.__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "study", "bench_time_to_solution.py")  # (YADE's __file__ is its launcher)
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")


def parse_args(argv):
    p = argparse.ArgumentParser(prog="bench_time_to_solution.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_const", dest="grid", const="quick", help="small scenes, 2 rounds (default)")
    g.add_argument("--full", action="store_const", dest="grid", const="full", help="the full scenes, 3 rounds")
    g.add_argument("--grid", choices=sorted(T.GRIDS), help="a grid by name ('tiny': one small scene, for tests)")
    p.set_defaults(grid="quick")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--threads", metavar="N,M", help="OpenMP thread counts (default: this process's)")
    p.add_argument("--scenes", metavar="A,B", help="only scenes whose label contains one of these")
    p.add_argument("--reuse-oracle", action="store_true", help="keep DIR/oracle_cache.json from an earlier run")
    p.add_argument("--part", action="store_true", help=argparse.SUPPRESS)  # a child: one thread count, part files only
    a = p.parse_args(argv)
    try:
        a.threads = [int(t) for t in a.threads.split(",")] if a.threads else [T.threads()]
    except ValueError:
        p.error(f"--threads: integers separated by commas, got {a.threads!r}")
    if any(t < 1 for t in a.threads):
        p.error(f"--threads: each at least 1, got {a.threads}")
    a.scenes = [s.strip() for s in a.scenes.split(",") if s.strip()] if a.scenes else None
    return a


def child_argv(a, n):
    argv = [LAUNCHER, f"-j{n}", "-n", "-x", SCRIPT, "--grid", a.grid, "--out", a.out, "--threads", str(n), "--part"]
    return argv + (["--scenes", ",".join(a.scenes)] if a.scenes else [])


def summary_md(rows, prep_note, path, command, wall):
    cols = ("scene", "law", "threads", "policy", "verdict", "steps", "wall_s", "wall_over_oracle", "wall_over_best_safe_peer",
            "wall_over_accurate_oracle", "wall_over_best_accurate_peer", "stepper_share", "outcome_err")
    text = [f"# Time to solution\n\nCommand: `{command}`; {report.fmt_seconds(wall)} on this machine ({os.cpu_count()} cores).\n",
            "Protocol: py/yade_nsd/study/time_to_solution.py (its docstring). wall_s: median over rounds of the engines' time; "
            "stepper_share: the stepper engine's execTime only (the ContactCollector callback inside InteractionLoop is "
            "not separated: not included).\n", prep_note, "\n", report.md_table(cols, rows), "\n"]
    with open(path, "w") as f:
        f.write("\n".join(text))


def main(argv):
    a = parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    cache = os.path.join(a.out, "oracle_cache.json")
    t0 = time.time()
    if a.part:
        if a.threads != [T.threads()]:
            sys.exit(f"bench_time_to_solution.py: --part at {a.threads} threads, but this process has {T.threads()}")
        T.run_grid(a.grid, a.out, a.scenes, cache)
        return
    if not a.reuse_oracle and os.path.exists(cache):
        os.remove(cache)
    for n in a.threads:
        if a.threads == [T.threads()]:
            T.run_grid(a.grid, a.out, a.scenes, cache)
        else:
            print(f"[time_to_solution] {n} thread(s): {' '.join(child_argv(a, n))}", file=sys.stderr, flush=True)
            r = subprocess.run(child_argv(a, n), stdout=sys.stderr)
            if r.returncode:
                sys.exit(f"bench_time_to_solution.py: the run at {n} thread(s) failed (exit {r.returncode})")
    rows, runs = [], []
    for n in a.threads:
        rows += report.read_csv(os.path.join(a.out, f"time_to_solution.j{n}.csv"))[1]
        runs += report.read_csv(os.path.join(a.out, f"time_to_solution_runs.j{n}.csv"))[1]
    for n in a.threads:  # the merged files replace the parts
        for name in (f"time_to_solution.j{n}.csv", f"time_to_solution_runs.j{n}.csv"):
            os.remove(os.path.join(a.out, name))
    T.write(a.out, rows, runs)
    note = T.prep_note(T.load_cache(cache))
    summary_md(rows, note, os.path.join(a.out, "time_to_solution.md"),
               "scripts/yade-nsd -n -x scripts/study/bench_time_to_solution.py " + " ".join(argv), time.time() - t0)
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)} (time_to_solution.csv, .png, .md)")
    print(T.result_line(rows))


main(sys.argv[1:])
sys.stdout.flush()
