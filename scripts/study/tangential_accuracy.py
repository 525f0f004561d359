# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Steps per collision that the collision quantities besides the normal restitution need (NSD law, fixed steps).

    scripts/yade-nsd -n -x scripts/study/tangential_accuracy.py --quick|--full --out DIR

For each case (yade_nsd.study.tangential_accuracy.Case: Chung & Ooi's tests 1-3 head on; test 4 oblique on the plane and
between two equal spheres, mu = 0.092, en = 0.98; with --full also test 4 at 5 deg with the spheres' moment of
inertia scaled) it runs n steps per collision time over onset phases and measures the errors of the largest
overlap and force, the contact time, e, et, the rebound spin and the rebound angle against Hertz or a fine-step
reference; then DepthTimeStepper (default and collisionTolerance=0.01) in test 4 on the plane. Writes
references.csv, sweep.csv (one row per run), worst.csv (worst phase per case and n), needed.csv (the smallest n per
quantity, case and tolerance), fits.csv (power laws), stepper.csv, model.csv and model_needed.csv (the law's
tangential update replicated outside YADE, time-centred as the law and with k_s at the step's end; with more angles, 0.5-14 deg), errors_vs_n.png, model_schemes.png and
summary.md.
--quick: fewer cases, phases and n (about 15 s); --full: everything (about 5 min on one core).
"""
import argparse
import ctypes
import math
import os
import sys
import time

from yade_nsd.study import report
from yade_nsd.study import tangential_accuracy as T

GRIDS = {
    "quick": dict(phases=4, ns=T.N_GRID["quick"], angles=(5, 20, 45), pair_angles=(20,), en3=(0.5,),
                  inertia=(), stepper_angles=(5, 20, 45), stepper_phases=4, ref_steps=40000, model_angles=(1, 8)),
    "full": dict(phases=16, ns=T.N_GRID["full"], angles=T.ANGLES, pair_angles=(5, 20, 45), en3=(0.2, 0.5),
                 inertia=(0.5, 4.0), stepper_angles=T.ANGLES, stepper_phases=8, ref_steps=T.REF_STEPS,
                 model_angles=(0.5, 1, 2, 3, 4, 6, 7, 8, 14)),
}


def cases(grid):
    g = GRIDS[grid]
    out = [T.Case(1, "sphere"), T.Case(2, "wall")]
    out += [T.Case(3, "wall", en=en) for en in g["en3"]]
    out += [T.Case(4, "wall", ang, T.EN_OBLIQUE) for ang in g["angles"]]
    out += [T.Case(4, "sphere", ang, T.EN_OBLIQUE) for ang in g["pair_angles"]]
    out += [T.Case(4, "wall", 5, T.EN_OBLIQUE, inertia_factor=f) for f in g["inertia"]]
    return out


NEEDED_COLUMNS = ("case", "regime", "quantity", "frequency_ratio") + tuple(f"n_{t:g}" for t in T.TOLERANCES)
FIT_COLUMNS = ("case", "regime", "quantity", "order", "A", "n_from")


def main(argv):
    p = argparse.ArgumentParser(prog="tangential_accuracy.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--quick", dest="grid", action="store_const", const="quick")
    g.add_argument("--full", dest="grid", action="store_const", const="full")
    p.add_argument("--out", required=True, metavar="DIR")
    a = p.parse_args(argv)
    grid = GRIDS[a.grid]
    os.makedirs(a.out, exist_ok=True)
    out = lambda name: os.path.join(a.out, name)  # noqa: E731
    # one OpenMP thread: two bodies, and the barriers of a loaded machine cost more than the steps
    ctypes.CDLL("libgomp.so.1").omp_set_num_threads(1)
    t0, c0 = time.time(), time.process_time()

    refs, sweep, refdicts = [], [], {}
    cs = cases(a.grid)
    for k, case in enumerate(cs):
        print(f"[{k + 1}/{len(cs)}] {case.name}: reference at {grid['ref_steps']} steps per t_c", flush=True)
        row, ref = T.reference(case, grid["ref_steps"])
        refs.append(row)
        if case.test == 4 and case.partner == "wall" and case.inertia_factor == 1:
            refdicts[case.angle] = ref
        print(f"    regime {row['regime']} (slip fraction {row['slip_fraction']:.3f}); sweep of {len(grid['ns'])} n x "
              f"{grid['phases']} phases", flush=True)
        sweep += T.sweep(case, grid["ns"], ref, row["regime"], grid["phases"])
        report.write_csv(out("references.csv"), T.REFERENCE_COLUMNS, refs)
        report.write_csv(out("sweep.csv"), T.SWEEP_COLUMNS, sweep)
    worst = T.worst_rows(sweep)
    report.write_csv(out("worst.csv"), T.WORST_COLUMNS, worst)

    needed, fits = [], []
    for row, case in zip(refs, cs):
        w = [x for x in worst if x["case"] == case.name]
        for q in T.QUANTITIES + T.EXTRA_QUANTITIES:
            nd = {f"n_{t:g}": T.steps_needed(w, q, t) for t in T.TOLERANCES}
            if all(math.isnan(v) for v in nd.values()):
                continue
            needed.append({"case": case.name, "regime": row["regime"], "quantity": q,
                           "frequency_ratio": case.frequency_ratio(), **nd})
            order, A = T.power_fit(w, q)
            fits.append({"case": case.name, "regime": row["regime"], "quantity": q, "order": order, "A": A,
                         "n_from": 20.0})
    report.write_csv(out("needed.csv"), NEEDED_COLUMNS, needed)
    report.write_csv(out("fits.csv"), FIT_COLUMNS, fits)
    T.plot_errors(worst, out("errors_vs_n.png"))

    print("[model] the law's tangential update outside YADE: time-centred ('trapezoid', the law) and k_s at the step's end ('end')", flush=True)
    model = []
    extra = [T.Case(4, "wall", ang, T.EN_OBLIQUE) for ang in grid["model_angles"]]  # the model alone
    for case in sorted([c for c in cs if c.test == 4 and c.partner == "wall"] + extra,
                       key=lambda c: (c.inertia_factor != 1, c.inertia_factor, c.angle)):
        model += T.model_rows(case, grid["ns"], grid["phases"], ref_steps=grid["ref_steps"])
    report.write_csv(out("model.csv"), T.MODEL_COLUMNS, model)
    model_needed = []
    for key in dict.fromkeys((r["case"], r["scheme"]) for r in model):
        sub = [r for r in model if (r["case"], r["scheme"]) == key]
        for q in ("e", "et", "omega", "omega_roll", "rebound"):
            model_needed.append({"case": key[0], "scheme": key[1], "quantity": q,
                                 **{f"n_{t:g}": T.steps_needed(sub, q, t) for t in T.TOLERANCES}})
    report.write_csv(out("model_needed.csv"), ("case", "scheme", "quantity") + tuple(f"n_{t:g}" for t in T.TOLERANCES),
                     model_needed)
    T.plot_model(model, out("model_schemes.png"))

    print("[stepper] test 4 on the plane under DepthTimeStepper (default, collisionTolerance=0.01)", flush=True)
    st = T.stepper_rows(grid["stepper_angles"], refs=refdicts, phases=grid["stepper_phases"]) if all(
        ang in refdicts for ang in grid["stepper_angles"]) else []
    report.write_csv(out("stepper.csv"), T.STEPPER_COLUMNS, st)
    wall, cpu = time.time() - t0, time.process_time() - c0
    write_summary(a, argv, refs, needed, fits, st, model_needed, wall, cpu)
    print(f"done in {report.fmt_seconds(wall)} (CPU {report.fmt_seconds(cpu)}); output in {os.path.abspath(a.out)}",
          flush=True)


def fmt_n(v):
    if isinstance(v, float) and math.isinf(v):
        return "> max"
    return "–" if not (isinstance(v, float) and math.isfinite(v)) else f"{v:g}"


def pct(v):
    return "–" if not (isinstance(v, float) and math.isfinite(v)) else f"{100 * v:.3g} %"


def write_summary(a, argv, refs, needed, fits, st, model_needed, wall, cpu):
    s = report.Summary("Steps per collision for the normal and tangential collision quantities (NSD law)")
    g = GRIDS[a.grid]
    s.add("Command", f"`scripts/yade-nsd -n -x scripts/study/tangential_accuracy.py {' '.join(argv)}`: wall "
          f"{report.fmt_seconds(wall)}, CPU {report.fmt_seconds(cpu)}. n = t_c/dt (t_c: elastic Hertz collision time at "
          f"the normal approach speed), {g['phases']} onset phases, n from {g['ns'][0]:g} to {g['ns'][-1]:g}; "
          f"references at {g['ref_steps']} steps per t_c (or Hertz, elastic head on).")
    s.add("References", "Each case's reference and its own error (the difference from half its steps), regime from "
          "the share of its contact steps at the Coulomb limit.",
          table=report.md_table(("case", "source", "regime", "slip_fraction", "e", "et", "omega", "rebound_deg",
                                 "own_err_et", "own_err_omega", "own_err_rebound_deg", "frequency_ratio"), refs,
                                {"own_err_et": ".2g", "own_err_omega": ".2g", "own_err_rebound_deg": ".2g",
                                 "e": ".5g", "et": ".5g", "omega": ".5g", "rebound_deg": ".4g"}))
    s.add("Steps per collision needed, by case", "Each cell: the smallest n for a worst-phase |error| <= "
          + " / ".join(f"{100 * t:g} %" for t in T.TOLERANCES) + " (below).",
          table=T.compact_table(needed, T.QUANTITIES))
    cols = ("case", "regime", "quantity") + tuple(f"n_{t:g}" for t in T.TOLERANCES)
    s.add("Steps per collision needed", "The smallest n of the sweep from which on the worst phase's |error| stays "
          "<= the tolerance (n_0.01: 1 %); '> max': not within the sweep. Rebound angle: error / incidence angle.",
          table=report.md_table(cols, needed, {c: fmt_n for c in cols[3:]}))
    s.add("Power laws", "err ~ A n^-order over n >= 20 (least squares, log-log, worst phase).",
          table=report.md_table(FIT_COLUMNS, fits, {"order": ".2f", "A": ".3g"}))
    if st:
        agg = []
        for key in dict.fromkeys((r["config"], r["angle"]) for r in st):
            sub = [r for r in st if (r["config"], r["angle"]) == key]
            row = {"config": key[0], "angle": key[1], "steps": f"{min(r['steps'] for r in sub)}–{max(r['steps'] for r in sub)}",
                   "n_effective": f"{min(r['n_effective'] for r in sub):.1f}–{max(r['n_effective'] for r in sub):.1f}"}
            for c in T.STEPPER_ERRORS:
                vals = [r[c] for r in sub if math.isfinite(r[c])]
                row[c] = max(vals, key=abs) if vals else math.nan
            agg.append(row)
        s.add("DepthTimeStepper in test 4 (plane)", "Worst phase (signed) against the fine-step references; "
              "n_effective = t_c / the contact's mean step.",
              table=report.md_table(("config", "angle", "steps", "n_effective") + T.STEPPER_ERRORS, agg,
                                    {c: (lambda v: f"{v:+.3f}°" if math.isfinite(v) else "–") if c == "err_rebound_deg"
                                     else pct for c in T.STEPPER_ERRORS}))
    for r in model_needed:
        r["case_scheme"] = f"{r['case']} {r['scheme']}"
    s.add("The tangential update's time centring, by case", "As above, the model's steps needed.",
          table=T.compact_table(model_needed, ("e", "et", "omega", "omega_roll", "rebound"), key="case_scheme"))
    cols = ("case", "scheme", "quantity") + tuple(f"n_{t:g}" for t in T.TOLERANCES)
    s.add("The tangential update's time centring (model outside YADE)", "tangential_accuracy.model_run replicates the "
          "sphere-plane impact step by step ('trapezoid': the law, k_s the mean of the step's two ends, which it "
          "reproduces to rounding; 'end': k_s at the step's end, as Hertz-Mindlin). Steps needed, as above, against each scheme's own fine step.",
          table=report.md_table(cols, model_needed, {c: fmt_n for c in cols[3:]}), image="model_schemes.png")
    s.add("Plot", "", image="errors_vs_n.png")
    s.write(os.path.join(a.out, "summary.md"))


main(sys.argv[1:])
