# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Column benchmarks: critical-step curves of the 1-D and 2-D columns, every time-step policy
compared on the same scenes, the criteria map; CSVs, PNGs and summary.md in --out.

    scripts/yade-nsd -n -x scripts/study/benchmarks.py [--quick|--full] [--only NAME[,NAME]] --out DIR
    scripts/yade-nsd -n -x scripts/study/benchmarks.py [--quick|--full] [--only ...] --table FILE --out DIR
    scripts/yade-nsd-batch -j N FILE scripts/study/benchmarks.py        # one job per case, into DIR/jobs/*
    scripts/yade-nsd -n -x scripts/study/benchmarks.py --merge DIR      # merge DIR/jobs/*, plots, summary

After a stepper change: --refresh-steppers DIR rewrites the steppers' columns of DIR's critical-step CSVs
(no bisection) into --out.
A trimmed run: --cases I,J,K-L (case indices of each benchmark in --only, as listed by its progress
lines), --policies A,B (instead of the grid's policies); several tables' jobs may share one --out.

NAME: critical_1d, critical_2d, policies, criteria. The logic lives in py/yade_nsd/study/benchmarks.py (cases,
protocol), verdict.py (growth, bisection, energy balance), policies.py, report.py (CSV, tables,
progress) and plots.py; this script only chooses and writes.
"""
import argparse
import os
import sys
import time

from yade_nsd.study import benchmarks as B
from yade_nsd.study import report

NAMES = ("critical_1d", "critical_2d", "policies", "criteria")


def parse_cases(p, text):
    out = []
    for part in text.split(","):
        try:
            lo, _, hi = part.partition("-")
            out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
        except ValueError:
            p.error(f"--cases: {part!r} is not an index or a range I-J")
    return out


def parse_args(argv):
    p = argparse.ArgumentParser(prog="benchmarks.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_const", dest="grid", const="quick", help="the quick grids (default; ~3 min)")
    g.add_argument("--full", action="store_const", dest="grid", const="full", help="the full grids of docs/results.md")
    g.add_argument("--grid", choices=sorted(B.GRIDS), help="a grid by name ('tiny': one small case per benchmark, for tests)")
    p.set_defaults(grid="quick")
    p.add_argument("--only", default=",".join(NAMES), help=f"comma-separated subset of {', '.join(NAMES)}")
    p.add_argument("--cases", metavar="I,J,K-L", help="only these case indices (0-based) of each benchmark in --only")
    p.add_argument("--policies", metavar="A,B", help="these policies instead of the grid's (policies benchmark)")
    p.add_argument("--refresh-steppers", metavar="DIR", help="recompute the steppers' columns of DIR's critical-step CSVs "
                   "(critical_1d, critical_2d in --only) on the same scenes, limits kept, into --out")
    p.add_argument("--table", metavar="FILE", help="write a yade-batch job table (one job per case) instead of running")
    p.add_argument("--merge", metavar="DIR", help="merge the job outputs DIR/jobs/* into DIR, then plot and summarise")
    p.add_argument("--out", metavar="DIR", help="output directory")
    a = p.parse_args(argv)
    a.only = [n.strip() for n in a.only.split(",") if n.strip()]
    bad = [n for n in a.only if n not in NAMES]
    if bad:
        p.error(f"--only: unknown {bad}; choose from {', '.join(NAMES)}")
    a.cases = parse_cases(p, a.cases) if a.cases else None
    a.policies = [n.strip() for n in a.policies.split(",") if n.strip()] if a.policies else None
    if not a.merge and not a.out:
        p.error("--out DIR is needed")
    return a


def main(argv):
    job = report.job_parameters(dict(bench="", grid="quick", index=-1, out="", policies=""))
    if job is not None:  # a yade-batch job: one case, into its own directory
        out = os.path.join(job["out"], "jobs", f"{job['bench']}-{job['index']:03d}" + B.job_suffix(job["policies"]))
        print(f"yade-batch job: {job['bench']} case {job['index']} of grid {job['grid']} -> {out}", flush=True)
        B.run(job["bench"], job["grid"], out, indices=[job["index"]], policy_names=job["policies"].split(",") if job["policies"] else None)
        return
    a = parse_args(argv)
    if a.refresh_steppers:
        for name in [n for n in a.only if n in ("critical_1d", "critical_2d")]:
            path = os.path.join(a.refresh_steppers, B.CSV_NAMES[name])
            rows = B.refresh_steppers(name, report.read_csv(path)[1])
            report.write_csv(os.path.join(a.out, B.CSV_NAMES[name]), B.COLUMNS[name], rows)
            print(f"[{name}] {len(rows)} rows with the current steppers -> {os.path.join(a.out, B.CSV_NAMES[name])}", flush=True)
        return
    if a.merge:
        out = a.out or a.merge
        jobs = os.path.join(a.merge, "jobs")
        dirs = sorted(os.path.join(jobs, d) for d in os.listdir(jobs)) if os.path.isdir(jobs) else []
        merged = report.merge_dirs(dirs, out, B.CSV_NAMES.values())
        pol = os.path.join(out, B.CSV_NAMES["policies"])
        if os.path.isfile(pol):  # a case split over several jobs merges in the jobs' order
            report.write_csv(pol, B.POLICY_COLUMNS, B.sort_policy_rows(report.read_csv(pol)[1]))
        print(f"merged {len(dirs)} job directories: " + ", ".join(f"{k} ({v} rows)" for k, v in merged.items()), flush=True)
        B.summarize(out, grid=None)
        print(f"summary: {os.path.join(out, 'summary.md')}")
        return
    if a.table:
        try:
            jobs = B.batch_jobs(a.only, a.grid, os.path.abspath(a.out), a.cases, a.policies)
        except ValueError as e:
            sys.exit(f"benchmarks.py: {e}")
        report.write_table(a.table, jobs, ("description", "bench", "grid", "index", "out", "policies"))
        print(f"{len(jobs)} jobs in {a.table}; run them with scripts/yade-nsd-batch -j N {a.table} {sys.argv[0]}, "
              f"then scripts/yade-nsd -n -x {sys.argv[0]} --merge {a.out}")
        return
    t0 = time.time()
    os.makedirs(a.out, exist_ok=True)
    for name in a.only:
        B.run(name, a.grid, a.out, a.cases, a.policies if name == "policies" else None)
    B.summarize(a.out, grid=a.grid, wall=time.time() - t0, command=" ".join(["scripts/study/benchmarks.py"] + argv))
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)} (summary.md)")


main(sys.argv[1:])
sys.stdout.flush()
