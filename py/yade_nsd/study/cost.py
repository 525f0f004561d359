# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time: the generic layer of the study, for rows of any problem.

A problem is a function ``<problem>_cost_rows(grid, progress=None) -> list[dict]`` (grid "quick" or "full",
progress a report.Progress or None) returning one row per run (a case of the problem under a policy or a
fixed step) with exactly COST_COLUMNS:

    problem, case     the problem's name (a key of PROBLEMS) and the physical case within it
    policy            as policies.parse reads it; "fixed:F" is F x the problem's stability limit
    dt                mean step over the run [s];  dt_over_limit: dt / the problem's stability limit
    steps, sim_time   steps taken, simulated time [s]
    cpu_s             CPU time of the run (time.process_time() deltas around the stepping, -j1) [s]
    cpu_per_sim_s     cpu_s / sim_time: the cost, seconds of CPU per simulated second on this machine
    error, error_kind the problem's relative error (>= 0) against its reference, and what it is
    stable            judged by growth (energy created), as verdict.py does, not by NaN

Problems register in PROBLEMS (name -> function, imported when run: this module imports no yade); a
problem of another module is one line, e.g. ``PROBLEMS["energy_balance"] =
"yade_nsd.study.accuracy_beds:energy_balance_cost_rows"``. pareto, to_reach and the plots read rows only (also
rows read back from cost.csv by report.read_csv).
"""
import importlib
import math

COST_COLUMNS = ("problem", "case", "policy", "dt", "dt_over_limit", "steps", "sim_time", "cpu_s", "cpu_per_sim_s",
                "error", "error_kind", "stable")
TO_REACH_COLUMNS = ("problem", "case", "target", "policy", "dt", "dt_over_limit", "cpu_per_sim_s", "error",
                    "limit_policy", "cost_vs_limit")
TARGETS = (0.1, 0.03, 0.01, 0.003, 0.001, 1e-4)

# name -> "module:function" (resolved by problem()); the order is the run's and the plots'
PROBLEMS = {
    "collision": "yade_nsd.study.accuracy:collision_cost_rows",
    "settled_column": "yade_nsd.study.accuracy_column:settled_column_cost_rows",
    "pulse": "yade_nsd.study.accuracy_column:pulse_cost_rows",
    "energy_balance": "yade_nsd.study.accuracy_beds:energy_balance_cost_rows",
    "pour_trajectory": "yade_nsd.study.accuracy_beds:pour_trajectory_cost_rows",
}


def problem(name):
    """The cost-rows function of a registered problem; ValueError naming the known ones."""
    if name not in PROBLEMS:
        raise ValueError(f"problem must be one of {list(PROBLEMS)}, got {name!r}")
    f = PROBLEMS[name]
    if isinstance(f, str):
        mod, _, fn = f.partition(":")
        f = getattr(importlib.import_module(mod), fn)
    return f


def case_count(name, grid):
    """Cases of a problem in a grid, for the progress lines: its function's `cases(grid)` if it has one, else
    None (progress without ETA)."""
    f = problem(name)
    return f.cases(grid) if hasattr(f, "cases") else None


def parse_problems(spec):
    """Problem names from a comma-separated string (None or '' or 'all': all of PROBLEMS), validated."""
    if not spec or spec == "all":
        return list(PROBLEMS)
    names = [s.strip() for s in spec.split(",") if s.strip()]
    for n in names:
        problem(n)
    return names


def row(problem, case, policy, dt, limit, steps, sim_time, cpu_s, error, error_kind, stable):
    """A row of COST_COLUMNS (dt_over_limit and cpu_per_sim_s derived here: one home for them)."""
    return {"problem": problem, "case": case, "policy": policy, "dt": float(dt), "dt_over_limit": float(dt) / limit,
            "steps": int(steps), "sim_time": float(sim_time), "cpu_s": float(cpu_s),
            "cpu_per_sim_s": float(cpu_s) / sim_time if sim_time > 0 else math.nan, "error": float(error),
            "error_kind": error_kind, "stable": bool(stable)}


def fixed_fraction(policy):
    """F of a 'fixed:F' policy name, else None."""
    kind, _, v = str(policy).partition(":")
    return float(v) if kind == "fixed" and v else None


def _stable(r):
    s = r["stable"]
    return s if isinstance(s, bool) else str(s) == "True"


def _usable(r):
    """A stable row with a finite cost and error: the only ones a user may pick."""
    return _stable(r) and all(isinstance(r[c], (int, float)) and math.isfinite(r[c]) for c in ("cpu_per_sim_s", "error"))


def groups(rows):
    """{(problem, case): rows} in the rows' first order."""
    out = {}
    for r in rows:
        out.setdefault((r["problem"], r["case"]), []).append(r)
    return out


def pareto(rows):
    """Per problem and case, the non-dominated stable rows in (cpu_per_sim_s, error), cheapest first: no
    other stable row is at most as costly and at most as wrong, and strictly better in one of them."""
    out = []
    for sub in groups(rows).values():
        ok = sorted((r for r in sub if _usable(r)), key=lambda r: (r["cpu_per_sim_s"], r["error"]))
        best = math.inf
        for r in ok:  # sorted by cost: a row is on the front iff it is less wrong than every cheaper one
            if r["error"] < best:
                out.append(r)
                best = r["error"]
    return out


def limit_row(sub):
    """The row 'at the stability limit' of one case: fixed:1 if stable, else the stable fixed step with the
    largest fraction; None if no fixed step is stable."""
    fixed = [(fixed_fraction(r["policy"]), r) for r in sub if fixed_fraction(r["policy"]) is not None and _usable(r)]
    if not fixed:
        return None
    ones = [r for f, r in fixed if f == 1.0]
    return ones[0] if ones else max(fixed, key=lambda fr: fr[0])[1]


def to_reach(rows, targets=TARGETS):
    """Per problem, case and target error X: the cheapest stable row whose error is <= X (its policy, dt,
    dt_over_limit, cpu_per_sim_s and error), and its cost over that of the row at the stability limit
    (limit_row: fixed:1, or the largest stable fixed step). Not reached: policy '-' and NaN."""
    out = []
    for (p, c), sub in groups(rows).items():
        lim = limit_row(sub)
        ok = [r for r in sub if _usable(r)]
        for X in targets:
            hits = [r for r in ok if r["error"] <= X]
            t = {"problem": p, "case": c, "target": float(X), "policy": "-", "dt": math.nan, "dt_over_limit": math.nan,
                 "cpu_per_sim_s": math.nan, "error": math.nan, "limit_policy": lim["policy"] if lim else "-",
                 "cost_vs_limit": math.nan}
            if hits:
                b = min(hits, key=lambda r: (r["cpu_per_sim_s"], r["error"]))
                t.update(policy=b["policy"], dt=b["dt"], dt_over_limit=b["dt_over_limit"], cpu_per_sim_s=b["cpu_per_sim_s"],
                         error=b["error"])
                if lim:
                    t["cost_vs_limit"] = b["cpu_per_sim_s"] / lim["cpu_per_sim_s"]
            out.append(t)
    return out


def scaling(rows, min_points=3):
    """Observed order p of each case's error against the steps per unit time, err ~ (dt)^p, fitted over its
    stable fixed steps with a positive error (p = 1: first order, 2: second). Rows: problem, case, order,
    points, fractions (the range of F fitted)."""
    import numpy as np
    out = []
    for (p, c), sub in groups(rows).items():
        pts = sorted((fixed_fraction(r["policy"]), r["dt"], r["error"]) for r in sub
                     if fixed_fraction(r["policy"]) is not None and _usable(r) and r["error"] > 0)
        order = math.nan
        if len(pts) >= min_points:
            order = float(np.polyfit(np.log([q[1] for q in pts]), np.log([q[2] for q in pts]), 1)[0])
        out.append({"problem": p, "case": c, "order": order, "points": len(pts),
                    "fractions": f"{pts[0][0]:g}-{pts[-1][0]:g}" if pts else "-"})
    return out


SCALING_COLUMNS = ("problem", "case", "order", "points", "fractions")


# --- plots -----------------------------------------------------------------------------------------------

def _panels(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    probs = list(dict.fromkeys(r["problem"] for r in rows))
    fig, axes = plt.subplots(1, len(probs), figsize=(5.2 * len(probs), 4.2), squeeze=False)
    return plt, fig, dict(zip(probs, axes[0]))


FLOOR = 1e-12  # an error of 0 (exact to rounding) drawn at this level on a log axis


def plot_error_vs_cost(rows, path, problem=None, cases=None):
    """Error against cpu_per_sim_s (log-log), one panel per problem (or only `problem`): per case the fixed
    steps as a line (labelled by F at its ends), every other policy as a marker; open markers: unstable;
    x: unstable fixed steps. cases: a predicate on the case names to draw (a grid of many cases)."""
    rows = [r for r in rows if (problem is None or r["problem"] == problem) and (cases is None or cases(r["case"]))]
    if not rows:
        return
    plt, fig, ax_by = _panels(rows)
    markers = "sDv^<>ph*XPd8H"
    for p, ax in ax_by.items():
        pr = [r for r in rows if r["problem"] == p]
        cases = list(dict.fromkeys(r["case"] for r in pr))
        pols = list(dict.fromkeys(r["policy"] for r in pr if fixed_fraction(r["policy"]) is None))
        for i, c in enumerate(cases):
            col = f"C{i % 10}"
            fx = sorted((r for r in pr if r["case"] == c and fixed_fraction(r["policy"]) is not None),
                        key=lambda r: r["cpu_per_sim_s"])
            ok = [r for r in fx if _usable(r)]
            ax.plot([r["cpu_per_sim_s"] for r in ok], [max(r["error"], FLOOR) for r in ok], "-o", ms=2.5, lw=1, color=col,
                    label=f"{c}: fixed F x limit")
            bad = [r for r in fx if not _stable(r) and math.isfinite(r["cpu_per_sim_s"])]
            ax.plot([r["cpu_per_sim_s"] for r in bad], [max(r["error"], FLOOR) if math.isfinite(r["error"]) else 1.0
                                                         for r in bad], "x", ms=5, color=col)
            for r in ok[:1] + ok[-1:]:
                ax.annotate(f"F={fixed_fraction(r['policy']):g}", (r["cpu_per_sim_s"], max(r["error"], FLOOR)), fontsize=5)
            for j, pol in enumerate(pols):
                for r in pr:
                    if r["case"] == c and r["policy"] == pol and math.isfinite(r["cpu_per_sim_s"]):
                        e = max(r["error"], FLOOR) if math.isfinite(r["error"]) else 1.0
                        ax.plot([r["cpu_per_sim_s"]], [e], markers[j % len(markers)], ms=5, color=col,
                                mfc=col if _stable(r) else "none", label=pol if i == 0 else None)
        ax.set_ylabel(pr[0]["error_kind"], fontsize=7)
    _finish_panels(plt, fig, ax_by, path, "error vs cost")


def plot_pareto(rows, path):
    """The Pareto fronts (pareto()) of every case, one panel per problem, each point labelled by its policy."""
    front = pareto(rows)
    if not front:
        return
    plt, fig, ax_by = _panels(front)
    for p, ax in ax_by.items():
        pr = [r for r in front if r["problem"] == p]
        for i, c in enumerate(dict.fromkeys(r["case"] for r in pr)):
            s = [r for r in pr if r["case"] == c]
            ax.step([r["cpu_per_sim_s"] for r in s], [max(r["error"], FLOOR) for r in s], "-o", where="post", ms=3,
                    color=f"C{i % 10}", label=c)
            for r in s:
                ax.annotate(r["policy"], (r["cpu_per_sim_s"], max(r["error"], FLOOR)), fontsize=4.5)
        ax.set_ylabel(pr[0]["error_kind"], fontsize=7)
    _finish_panels(plt, fig, ax_by, path, "Pareto front")


def _finish_panels(plt, fig, ax_by, path, title):
    for p, ax in ax_by.items():
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU s per simulated s (this machine)")
        ax.set_title(f"{title}: {p}", fontsize=9)
        ax.grid(True, which="both", alpha=0.2)
        ax.legend(fontsize=4.5, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
