# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The stability matrix: every hard case (yade_nsd.study.hard_cases) x law x time-step policy, each run
judged by growth, never by an explosion threshold alone.

Protocol for one (case, law): the case is built once and saved (O.saveTmp); every policy starts from that
state and runs for the same simulated time T = case steps x the step the settling left (a safe step);
runs are capped at MAX_STEPS steps (a policy whose step is that small is stable in the time it covers).

Verdicts (verdict.judge; verdict.describe gives the sentence):
* Energy-tracked cases: YADE's energy tracker's total (kinetic + elastic + gravity work + dissipation)
  may grow by verdict.ENERGY_DRIFT_UNSTABLE (5 %) of the energy put in (the kick's or the impactor's
  kinetic energy plus the work of gravity) above the model's own drift: the incremental Mindlin-type
  shear spring (k_s ~ sqrt(delta)) is not conservative, so the same case run at a tiny fixed step
  (FLOOR_FRACTION of the settling step) gives the floor, reported as drift_floor. A larger drift is
  'unstable' with the step above the exact limit (dt_over_limit > 1), 'energy_gain' at or below it (or
  where the limit is not computable): energy created where coarse-step collisions start or end, an
  accuracy effect.
* Cases whose boundaries do work the tracker does not count (a periodic cell compressed by its velocity
  gradient, a moving facet plate): 'unstable' when the largest kinetic energy reaches KINETIC_GROWTH x the
  tiny step's (an unstable step boils: its kinetic energy grows by orders of magnitude); no energy_gain.
* 'unstable' in any case: a NaN, a body leaving the case's box, kinetic energy KINETIC_GROWTH x the tiny
  step's, or energy created beyond verdict.ENERGY_RUNAWAY x the energy put in.

dt_over_limit: the largest ratio of the step to the exact leapfrog limit of the linearised scene
(yade_nsd.stability) over samples taken where a stepper takes its own reference: right after the stepper
(before InteractionLoop), when the contacts' stiffnesses are those of the last InteractionLoop, the ones the
stepper has just read, and O.dt is the step it has just set (sampled after NewtonIntegrator, the limit would
be one step newer than the step: an impact stiffening the scene would show up as a step over the limit
that the stepper never saw). Samples: the first step (the saved state's limit, dt_exact) and EXACT_SAMPLES
more spread over the run's simulated time (a fixed step can exceed a limit that an impact lowered; the
quick grid samples only the steppers). NaN where the limit is not computable (clumps, too many bodies).
"""
import builtins
import math
import time

from .. import policies, verdict
from . import hard_cases, report

COLUMNS = ("case", "law", "policy", "verdict", "dt_over_limit", "energy_drift", "drift_floor", "kinetic_growth",
           "dt_first", "dt_min", "dt_max", "dt_exact", "steps", "sim_time", "wall_s", "escaped", "note")
POLICIES = ("depth", "depth@10", "depth@100", "gsts", "pwave:0.3", "rayleigh:0.2")
FLOOR_FRACTION = 0.2
KINETIC_GROWTH = verdict.KINETIC_GROWTH
# steps per run at most, by quick: --quick keeps the matrix a README command, --full the grid
MAX_STEPS = {True: 6000, False: 40000}
CHUNK = 50
EXACT_MAX_BODIES = 1500
# exact-limit samples per run (each costs seconds on a 125-sphere bed); the quick grid samples the
# steppers only (a fixed step is compared with the start's limit)
EXACT_SAMPLES = {True: 1, False: 12}


def exact_limit():
    """The exact leapfrog limit of the current (saved) state, or (NaN, why not)."""
    from yade import O
    from .. import stability
    if sum(1 for b in O.bodies if b.dynamic) > EXACT_MAX_BODIES:
        return math.nan, "too many bodies for the exact limit"
    try:
        return float(stability.scene_critical_dt()), ""
    except NotImplementedError as e:
        return math.nan, f"exact limit not computable: {e}"
    except ValueError as e:
        return math.nan, f"exact limit not computable: {e}"


def _sample_limit():
    """PyRunner command (right after the stepper): the step over the exact limit of the state it read."""
    from yade import O
    now, _ = exact_limit()
    if now > 0:
        builtins._yade_nsd_matrix_over.append(O.dt / now)


def run_policy(info, name, duration, dt_exact, slot, reference_dt, sample=True, max_steps=MAX_STEPS[True],
               samples=EXACT_SAMPLES[False]):
    """Run one policy from the saved state for `duration` of simulated time (at most max_steps steps);
    returns a row (without the case, law and floor columns), the largest kinetic energy seen and whether it
    broke (a NaN, an escaped body). sample: compute dt_over_limit (module docstring; needs dt_exact > 0),
    from the first step and `samples` more."""
    from yade import O
    from yade.wrapper import PyRunner
    from ..measure import kinetic_energy
    O.loadTmp(slot)
    bounds = info.get("bounds")
    out_at_start = verdict.count_escaped(bounds) if bounds is not None else 0
    policy = policies.parse(name)
    policy.install(reference_dt=reference_dt)
    engines = list(O.engines)
    at = engines.index(policy.stepper()) + 1 if policy.is_stepper else 1  # else right after ForceResetter
    builtins._yade_nsd_matrix_over = []
    builtins._yade_nsd_matrix_sample = _sample_limit
    sample = sample and dt_exact > 0
    if sample and samples > 0:
        engines.insert(at, PyRunner(virtPeriod=duration / (samples + 1), command="_yade_nsd_matrix_sample()"))
    # the smallest and largest step of every step, not only at the checks (a stepper may raise it for a few)
    builtins._yade_nsd_matrix_dt = [math.inf, 0.0]
    engines.append(PyRunner(iterPeriod=1, command="_yade_nsd_matrix_dt[:] = "
                            "[min(_yade_nsd_matrix_dt[0], O.dt), max(_yade_nsd_matrix_dt[1], O.dt)]"))
    O.engines = engines
    watch = verdict.EnergyWatch()
    t0 = time.time()
    kmax, escaped, blown, note = kinetic_energy(), 0, False, ""
    # the tracker's terms exist after one step: that step's total is the baseline of the drift
    O.run(1, True)
    dt_first = O.dt  # a stepper's first step is set from the saved state's contacts, whose limit is dt_exact
    watch.check()
    while O.time < duration and O.iter < max_steps:
        O.run(CHUNK, True)
        drift = watch.check()
        k = kinetic_energy()
        kmax = max(kmax, k) if math.isfinite(k) else math.inf
        if not (math.isfinite(k) and math.isfinite(drift)):
            blown, note = True, "NaN"
            break
        if bounds is not None:
            escaped = verdict.count_escaped(bounds) - out_at_start
            if escaped > 0:
                blown, note = True, f"{escaped} bodies escaped"
                break
    dt_min, dt_max = builtins._yade_nsd_matrix_dt
    over = [dt_first / dt_exact] + builtins._yade_nsd_matrix_over if sample else [math.nan]
    row = {"policy": name, "dt_first": dt_first, "dt_min": dt_min, "dt_max": dt_max, "dt_exact": dt_exact,
           "dt_over_limit": max(over), "energy_drift": watch.max_drift, "steps": O.iter, "sim_time": O.time,
           "wall_s": time.time() - t0, "escaped": escaped, "note": note}
    if O.iter >= max_steps and O.time < duration:
        row["note"] = (note + "; " if note else "") + f"capped at {max_steps} steps ({O.time / duration:.2f} of the time)"
    return row, kmax, blown


def run_case(case_name, law, names=POLICIES, quick=True, progress=None, slot="matrix.case", samples=None):
    """All rows of one (case, law): the floor run and every policy; samples: the exact-limit samples per
    run (None: EXACT_SAMPLES of the grid, in the quick grid for the steppers only)."""
    from yade import O
    case = hard_cases.case(case_name)
    info = case.build(law, quick)
    settle_dt = O.dt
    duration = info["steps"] * settle_dt
    O.saveTmp(slot)
    dt_exact, why = exact_limit()
    cap = MAX_STEPS[bool(quick)]
    floor_row, floor_kmax, floor_blown = run_policy(info, f"fixed:{FLOOR_FRACTION:g}", duration, dt_exact, slot,
                                                    settle_dt, sample=False, max_steps=cap)
    floor = floor_row["energy_drift"]
    # the reference run must itself be sound: its drift widens the threshold only up to the threshold
    floor_note = ""
    if floor_blown or not floor <= verdict.ENERGY_DRIFT_UNSTABLE:
        floor_note = f"reference run at {FLOOR_FRACTION:g} x the settling step unsound (drift {floor:.3g}" + \
                     (f", {floor_row['note']}" if floor_row["note"] else "") + "): no allowance for the model's drift"
        floor = 0.0
    if not floor_kmax > 0:
        raise RuntimeError(f"case {case_name!r}: the reference run has no kinetic energy to compare growth with")
    judge = info.get("judge", "energy")
    rows = []
    for name in names:
        if progress:
            progress.start(f"{case_name} / {law} / {name}")
        n = samples
        if n is None:
            n = EXACT_SAMPLES[bool(quick)] if policies.parse(name).is_stepper or not quick else 0
        row, kmax, blown = run_policy(info, name, duration, dt_exact, slot, settle_dt, max_steps=cap, samples=n)
        row.update(case=case_name, law=law, drift_floor=floor, kinetic_growth=kmax / floor_kmax)
        row["verdict"] = judge_row(row, blown, judge)
        row["note"] = "; ".join(n for n in (row["note"], floor_note, why) if n)
        rows.append(row)
        if progress:
            progress.done()
    return rows


def judge_row(row, broke=False, judge="energy"):
    """The verdict of a matrix row (module docstring) from its energy_drift, drift_floor, kinetic_growth and
    dt_over_limit; broke: the run broke (a NaN, an escaped body); judge: 'energy' (the balance) or
    'kinetic' (growth only, for boundaries doing work the tracker does not count)."""
    drift, growth = row["energy_drift"], row["kinetic_growth"]
    runaway = broke or not growth < KINETIC_GROWTH
    gain = False
    if judge == "energy":
        runaway = runaway or not drift <= verdict.ENERGY_RUNAWAY
        gain = drift > verdict.ENERGY_DRIFT_UNSTABLE + max(0.0, row["drift_floor"])
    return verdict.judge(gain, row["dt_over_limit"], runaway)


def describe(row):
    """The verdict of a matrix row as a phrase with its numbers (verdict.describe)."""
    return verdict.describe(row["verdict"], row["energy_drift"], row["dt_over_limit"], row["kinetic_growth"],
                            row["escaped"], row["note"], row["drift_floor"])


def grid(cases=None, laws=("nsd", "hm")):
    """The (case, law) pairs of the matrix."""
    cases = cases or list(hard_cases.CASES)
    return [(c, l) for c in cases for l in laws if l in hard_cases.case(c).laws]


def run(out, quick=True, cases=None, laws=("nsd", "hm"), names=POLICIES):
    """The whole matrix into out/stability_matrix.csv (+ PNG and summary.md by the script)."""
    import os
    pairs = grid(cases, laws)
    prog = report.Progress("stability matrix", len(pairs) * len(names))
    rows = []
    for c, l in pairs:
        rows += run_case(c, l, names, quick, prog)
        report.write_csv(os.path.join(out, "stability_matrix.csv"), COLUMNS, rows)  # kept up to date
    return rows
