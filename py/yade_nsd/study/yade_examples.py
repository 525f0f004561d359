# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE's own example scripts with their time step swapped for DepthTimeStepper(), against the shipped step.

Each example (EXAMPLES) is copied with its directory into a temporary one, rewritten (yade_nsd.study.example_rewrite:
no GUI, cut at its first run, DepthTimeStepper() where GlobalStiffnessTimeStepper sat or before InteractionLoop
where O.dt was fixed, the NSD law for the FrictMat laws) and run in its own YADE process (scripts/yade-nsd),
ending in the probe (yade_nsd.study.example_probe). Variants, in this order:

* shipped: as shipped, capped at the example's steps (quick or full); its simulated time T caps the others;
* shipped_perturbed, shipped_perturbed2: the same with O.dt (and GSTS's safety coefficient) x 0.999 and x 1.001,
  and where the example draws its packing from a fixed seed, with other seeds (Example.perturb_edits): the
  run-to-run scatter (the other examples' random packings are drawn anew in every run);
* depth: DepthTimeStepper() for the shipped step;
* shipped_nsd, depth_nsd: the same two with the NSD law (only where the scene's contacts are FrictMat ones):
  depth_nsd is judged against shipped_nsd, the same physics at the shipped step, where that is a reference
  (sound()); else
* fine_nsd, fine_nsd_perturbed, fine_nsd_perturbed2, fine_nsd_half: the NSD script at the fixed step FINE x
  RayleighWaveTimeStep() (GSTS made dead), perturbed as the shipped runs, and at half that step: depth_nsd is
  judged against fine_nsd with the scatter of the three fine runs; fine_nsd_half shows whether the step is fine
  enough (a note where halving it moves the outcome by more than that scatter).

A variant other than shipped runs until the simulated time T (or, where the shipped run ended by itself, until
it ends by itself, at most 2 T), at most STEP_FACTOR x the shipped steps and the wall cap.

Verdicts (verdict_of):
* 'crash': the process failed, an engine raised, or a speed was NaN;
* 'not_at_end': it stopped at its step or wall cap before the simulated time of its reference (it did not run
  to its end);
* 'faster_bodies': max body speed > SPEED_FACTOR x the largest of the reference's runs' (the reference and its two
  perturbed twins, which draw their packings anew: one run's max speed is one draw; shipped_nsd, a single run: its
  own) + 3 x the max-speed scatter of those runs (of the shipped ones for shipped_nsd): reference_for();
* 'outcome_off': |outcome - the reference's| > SCATTER_FACTOR x scatter, scatter = the largest difference of the
  outcome between the three shipped runs (a relative 1e-9 floor, for outcomes equal to rounding);
* 'ok'; 'skipped:<reason>' for an example this YADE cannot run (needs gts, qt, VTK...).
A row whose reference crashed or stopped at a cap before the shipped run's simulated time (short_of) is judged by
nothing: 'ok' or 'crash', with a note.
The reference rows (shipped, shipped_perturbed*, shipped_nsd) are 'ok' or 'crash'."""
import csv
import json
import math
import os
import shutil
import subprocess
import tempfile
import time

from . import example_rewrite

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")
SPEED_FACTOR = 1.1
SCATTER_FACTOR = 3.0
STEP_FACTOR = 20
SOUND_STEPS = 0.05
FINE = 0.1  # fixed step of the NSD reference where the shipped step is none, of RayleighWaveTimeStep()
TIMEOUT_MARGIN = 30.0  # s beyond the wall cap before a run is killed (the probe checks the cap between steps)
VARIANTS = ("shipped", "shipped_perturbed", "shipped_perturbed2", "depth", "shipped_nsd", "depth_nsd")
FINE_VARIANTS = ("fine_nsd", "fine_nsd_perturbed", "fine_nsd_perturbed2", "fine_nsd_half")  # where shipped_nsd is none
PERTURB = {"shipped_perturbed": 0.999, "shipped_perturbed2": 1.001, "fine_nsd_perturbed": 0.999,
           "fine_nsd_perturbed2": 1.001}
SHIPPED_TRIO = ("shipped", "shipped_perturbed", "shipped_perturbed2")  # the shipped runs' scatter
FINE_TRIO = ("fine_nsd", "fine_nsd_perturbed", "fine_nsd_perturbed2")  # the fine NSD reference's
FIXED = {"fine_nsd": FINE, "fine_nsd_perturbed": FINE, "fine_nsd_perturbed2": FINE, "fine_nsd_half": FINE / 2}
REFERENCE = {"depth": "shipped", "depth_nsd": "shipped_nsd"}
FIELDS = ("example", "variant", "rc", "steps", "sim_time", "wall_s", "max_speed", "outcome_name", "outcome", "scatter",
          "verdict", "kinetic", "dt_end", "ended", "note")


class Example:
    """One example: path under YADE's examples/, its natural outcome (name, Python expression evaluated in the
    script's namespace at the end; extras: {name: expression} of other quantities, put in the row's note), steps
    of the shipped run (quick, full; quick None: not in --quick), text edits before the rewrite, nsd: the NSD law
    can be swapped in, skip: why this YADE cannot run it, args:
    the script's arguments, what: one line on what it shows; perturb_edits: two lists of text edits, those of the
    first and the second perturbed run (another seed where the script fixes its packing's)."""

    def __init__(self, path, outcome, steps, edits=(), nsd=True, skip=None, args=(), what="", extras=None,
                 perturb_edits=((), ())):
        self.path, self.outcome, self.steps, self.edits = path, outcome, steps, tuple(edits)
        self.perturb_edits = tuple(tuple(e) for e in perturb_edits)
        self.extras = dict(extras or {})
        self.nsd, self.skip, self.args, self.what = nsd, skip, tuple(args), what

    @property
    def name(self):
        return self.path[:-3] if self.path.endswith(".py") else self.path


# mill.py's surface without gts: the triangles pack.sweptPolylines2gtsSurface makes of two polylines (those with
# an edge shorter than the threshold left out), as facets
MILL_GTS = ("mill = pack.sweptPolylines2gtsSurface(ppts, threshold=.01 * min(dTheta * millRad, bumpHt))  "
            "#,capStart=True,capEnd=True)\nmillIds = O.bodies.append(pack.gtsSurface2Facets(mill, color=(1, 0, 1), "
            "wire=False))  # add triangles, save their ids",
            """def _sweptFacets(ppts, threshold, **kw):
    a, b = ppts
    out = []
    for j in range(len(a) - 1):
        for tri in ((a[j], b[j + 1], b[j]), (a[j], a[j + 1], b[j + 1])):
            if min((tri[k] - tri[k - 1]).norm() for k in range(3)) >= threshold:
                out.append(facet(tri, **kw))
    return out
millIds = O.bodies.append(_sweptFacets(ppts, .01 * min(dTheta * millRad, bumpHt), color=(1, 0, 1), wire=False))""")

SPHERES = "[b for b in O.bodies if b is not None and isinstance(b.shape, Sphere) and b.dynamic]"

EXAMPLES = (
    Example("Benchmarks_Chung_and_Ooi/Test1.py", ("rebound_speed", "abs(b1.state.vel[0])"), (20000, 20000),
            what="two glass spheres' elastic impact at 10 m/s, Hertz-Mindlin, O.dt = 0.01 Rayleigh; ends itself"),
    Example("test/triax-basic-without-plots.py", ("porosity", "triax.porosity"), (150, 3000),
            extras={"unbalanced": "unbalancedForce()"},
            what="2000 spheres compacted by TriaxialCompressionEngine, linear law, GSTS (interval 100)"),
    Example("spheresFactory.py", ("spheres_alive", f"len({SPHERES})"), (None, 12000),
            extras={"produced": "factory.numParticles", "produced_mass": "factory.totalMass"},
            what="BoxFactory shooting spheres at 100 m/s onto a facet floor, DomainLimiter erasing those that "
                 "leave, Hertz-Mindlin with en MatchMaker, O.dt = SpherePWaveTimeStep"),
    Example("baraban/baraban.py", ("mean_height", f"sum(b.state.pos[1] for b in {SPHERES}) / len({SPHERES})"),
            (None, 10000), nsd=False,
            what="1000 spheres in an STL drum moved by BicyclePedalEngine, ViscElPhys en = 0.3, O.dt = 0.2 tc"),
    Example("timeStepperUsage.py", ("porosity", "porosity()"), (None, 6000),
            extras={"unbalanced": "unbalancedForce()", "stress_xx": "triax.stress[0]"},
            edits=[("ts.active = False", "ts.active = True")],
            perturb_edits=([("seed=1", "seed=2")], [("seed=1", "seed=3")]),
            what="1000 periodic spheres (makeCloud seed 1), PeriTriaxController to 10 kPa, linear law, GSTS (its "
                 "second phase: the stepper active from the start); ends itself when the stress is reached"),
    Example("clumps/triax-basic-with-clumps.py", ("porosity", "triax.porosity"), (None, 3000),
            extras={"unbalanced": "unbalancedForce()"},
            what="512 clumps compacted by TriaxialCompressionEngine, linear law, GSTS (safety 0.6)"),
    Example("mill.py", ("spheres_escaped", f"sum(1 for b in {SPHERES} if b.state.pos[0] ** 2 > 0.25 or "
                                               "b.state.pos[1] ** 2 + b.state.pos[2] ** 2 > 1)"), (None, 10000),
            edits=[MILL_GTS], extras={"spheres": f"len({SPHERES})",
                                      "mean_z": f"sum(b.state.pos[2] for b in {SPHERES}) / len({SPHERES})"},
            what="about 450 spheres (a random cloud) in a rotating bumped mill (20 rad/s, gravity 50), linear law, "
                 "O.dt = 0.5 PWave; "
                 "its gts surface (this YADE has no gts) built as the same swept facets directly"),
)


def examples_dir():
    """YADE's examples/ in the sources of the YADE the launchers run (YADE_NSD_YADE_SRC, which scripts/yade-nsd,
    scripts/run-tests and scripts/callgrind-yade set: the cache's for its options, or a user's own build's); without it, the minimal cache's."""
    src = os.environ.get("YADE_NSD_YADE_SRC")
    if src:
        return os.path.join(src, "examples")
    cache = os.environ.get("YADE_NSD_CACHE", os.path.expanduser("~/.cache/yade-nsd"))
    return os.path.join(cache, "yade-2025.2.0", "src", "examples")


def epilogue(out, steps, sim_time, wall, perturb, outcome, extras, fixed=None):
    return ("import yade_nsd.study.example_probe as _yade_examples_probe\n"
            f"_yade_examples_probe.run(globals(), {out!r}, steps={steps!r}, sim_time={sim_time!r}, wall={wall!r}, "
            f"perturb={perturb!r}, outcome={outcome!r}, extras={extras!r}, fixed={fixed!r})\n")


def run_variant(ex, variant, src_dir, work, steps, sim_time, wall, threads=1):
    """Rewrite the example for `variant` into `work` (a copy of its directory) and run it; returns the row dict
    (rc, the probe's JSON, the marker's engines, stdout/stderr tails)."""
    stepper = "depth" if variant.startswith("depth") else "shipped"
    law = "nsd" if "_nsd" in variant else "shipped"
    edits = ex.edits + (ex.perturb_edits[0] if variant.endswith("_perturbed") else
                        ex.perturb_edits[1] if variant.endswith("_perturbed2") else ())
    script_dir = os.path.join(work, variant)
    shutil.copytree(src_dir, script_dir)
    out = os.path.join(script_dir, "probe.json")
    with open(os.path.join(src_dir, os.path.basename(ex.path))) as f:
        source = f.read()
    text, changes = example_rewrite.rewrite(source, epilogue(out, steps, sim_time, wall, PERTURB.get(variant, 1.0),
                                                             ex.outcome[1], ex.extras, FIXED.get(variant)),
                                            stepper, law, edits)
    script = os.path.join(script_dir, "rewritten_" + os.path.basename(ex.path))
    with open(script, "w") as f:
        f.write(text)
    t0 = time.time()
    try:
        p = subprocess.run([LAUNCHER, f"-j{threads}", "-n", "-x", script, *ex.args], cwd=script_dir,
                           capture_output=True, text=True, timeout=wall + TIMEOUT_MARGIN)
        rc, stdout, stderr, error = p.returncode, p.stdout, p.stderr, ""
    except subprocess.TimeoutExpired as e:
        stdout = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        rc, stderr = -9, "timeout"
        error = f"killed after {wall + TIMEOUT_MARGIN:.0f} s: a step that did not end within the wall cap"
    row = {"rc": rc, "wall_total": time.time() - t0, "changes": repr(changes), "script": script, "error": error}
    if os.path.exists(out):
        with open(out) as f:
            row.update(json.load(f))
    marks = [x.split("engines=", 1)[1] for x in stdout.splitlines()
             if x.startswith(example_rewrite_marker()) and "engines=" in x]
    row["marker_engines"] = marks[0].split(",") if marks else []
    row["tail"] = (stdout[-1500:] + "\n" + stderr[-1500:]).strip()
    return row


def example_rewrite_marker():
    from .example_probe import MARKER
    return MARKER


def spread(values):
    """The largest difference between the values."""
    return max(values) - min(values)


def crashed(r):
    return r.get("rc") != 0 or "steps" not in r or bool(r.get("error")) or r.get("ended") in ("nan", "error") \
        or not math.isfinite(r.get("max_speed", math.nan))


def sound(ref, shipped):
    """A reference row is a solution to compare with: it did not crash, and did not reach the simulated time in
    fewer than SOUND_STEPS x the shipped run's steps (GlobalStiffnessTimeStepper with Hertzian contacts that
    barely touch takes steps of seconds: two steps to the end are no reference)."""
    return not crashed(ref) and not (ref["ended"] == "cap_time" and ref["steps"] < SOUND_STEPS * shipped["steps"])


def verdict_of(r, ref, speed_scatter, scatter, target_time, ref_speed=None):
    """The verdict of a row r against its reference row (module docstring); ref None: r is a reference. ref_speed:
    the largest max speed of the reference's runs (default: the reference row's own)."""
    if crashed(r):
        return "crash"
    if ref is None:
        return "ok"
    if r["ended"] in ("cap_steps", "cap_wall") and r["sim_time"] < target_time * (1 - 1e-9):
        return "not_at_end"
    if ref_speed is None:
        ref_speed = ref["max_speed"]
    if r["max_speed"] > SPEED_FACTOR * ref_speed + SCATTER_FACTOR * speed_scatter:
        return "faster_bodies"
    a, b = r["outcome"], ref["outcome"]
    if not (math.isfinite(a) and math.isfinite(b)):
        return "outcome_off"
    if abs(a - b) > SCATTER_FACTOR * scatter + 1e-9 * max(abs(a), abs(b)):
        return "outcome_off"
    return "ok"


def short_of(ref, shipped):
    """A reference row that a step or wall cap stopped before the shipped run's simulated time (a fine step on a loaded
    machine): its outcome is of another time, it judges nothing."""
    return (not crashed(shipped) and ref.get("ended") in ("cap_steps", "cap_wall")
            and ref["sim_time"] < shipped["sim_time"] * (1 - 1e-9))


def runs_scatter(res, names):
    """(outcome scatter, max-speed scatter, largest max speed) of the runs `names` of res (variant: its result);
    NaN, NaN, None where one of them is missing or crashed."""
    runs = [res[v] for v in names if v in res]
    if len(runs) < len(names) or any(crashed(x) for x in runs):
        return math.nan, math.nan, None
    speeds = [x["max_speed"] for x in runs]
    return spread([x["outcome"] for x in runs]), spread(speeds), max(speeds)


def reference_for(v, res):
    """What variant v is judged against: (reference result, outcome scatter, max-speed scatter, reference max speed,
    note). depth: shipped, with the shipped runs' scatters and their largest max speed; depth_nsd: shipped_nsd (one
    run: its own max speed, the shipped runs' scatters) where that is a reference (sound()), else fine_nsd with the
    fine runs' scatters and largest max speed, else shipped as for depth; any other variant: no reference (None, the
    shipped runs' scatters)."""
    scatter, speed_scatter, shipped_speed = runs_scatter(res, SHIPPED_TRIO)
    if v not in REFERENCE:
        return None, scatter, speed_scatter, None, ""
    ref = res.get(REFERENCE[v])
    if v == "depth":
        return ref, scatter, speed_scatter, shipped_speed, ""
    if ref is None or sound(ref, res["shipped"]):
        return ref, scatter, speed_scatter, None, ""
    if "fine_nsd" in res:
        fine_scatter, fine_speed_scatter, fine_speed = runs_scatter(res, FINE_TRIO)
        return (res["fine_nsd"], fine_scatter, fine_speed_scatter, fine_speed,
                f"judged against fine_nsd (NSD at a fixed {FINE:g} x RayleighWaveTimeStep()): shipped_nsd is not a "
                "reference; ")
    return res["shipped"], scatter, speed_scatter, shipped_speed, \
        "judged against shipped (the shipped law): shipped_nsd is not a reference; "


def run_example(ex, mode, wall, log=print, threads=1):
    """All variants of one example; returns its rows (dicts with FIELDS and 'marker_engines', 'changes')."""
    steps = ex.steps[0 if mode == "quick" else 1]
    if ex.skip:
        return [dict(example=ex.name, variant="-", rc="", steps="", sim_time="", wall_s="", max_speed="",
                     outcome_name=ex.outcome[0], outcome="", scatter="", verdict=f"skipped:{ex.skip}", kinetic="",
                     dt_end="", ended="", note=ex.what, marker_engines=[], changes="")]
    src_dir = os.path.join(examples_dir(), os.path.dirname(ex.path))
    todo = [v for v in VARIANTS if ex.nsd or not v.endswith("_nsd")]
    variants, res = [], {}
    with tempfile.TemporaryDirectory(prefix="yade_examples_") as work:
        while todo:
            v = todo.pop(0)
            variants.append(v)
            if v == "shipped":
                cap_steps, cap_time = steps, None
            else:
                s = res["shipped"]
                if crashed(s):
                    cap_steps, cap_time = steps, None
                else:
                    cap_time = s["sim_time"] * (2.0 if s["ended"] == "example" else 1.0)
                    cap_steps = STEP_FACTOR * max(steps, s["steps"])
                if v in FIXED:  # a fixed fine step: as many steps as its simulated time needs
                    cap_steps = None
            t0 = time.time()
            r = run_variant(ex, v, src_dir, work, cap_steps, cap_time, wall, threads)
            res[v] = r
            log(f"  {ex.name} {v:19s} rc {r['rc']} steps {r.get('steps', '-')} t {r.get('sim_time', math.nan):.4g} s "
                f"max speed {r.get('max_speed', math.nan):.4g} {ex.outcome[0]} {r.get('outcome', math.nan):.6g} "
                f"ended {r.get('ended', '-')} ({time.time() - t0:.1f} s wall)")
            if crashed(r):
                log("    " + r["tail"].replace("\n", "\n    ")[-1200:])
            if v == "shipped_nsd" and not crashed(res["shipped"]) and not sound(r, res["shipped"]):
                todo = list(FINE_VARIANTS) + todo  # the NSD reference at a fixed fine step, before depth_nsd
    s = res["shipped"]
    fine_scatter, fine_speed_scatter, _ = runs_scatter(res, FINE_TRIO)
    rows = []
    for v in variants:
        r = res[v]
        ref, sc, ssc, ref_speed, note = reference_for(v, res)
        if v == "shipped_nsd" and not crashed(r) and not sound(r, s):
            note = (f"not a reference: the shipped step with NSD reached the simulated time in {r.get('steps')} steps "
                    f"against {s['steps']} with the shipped law (last dt {fmt(r.get('dt_end'))} s); ")
        if v in FIXED:
            sc, ssc = fine_scatter, fine_speed_scatter
            note = f"NSD at a fixed {FIXED[v]:g} x RayleighWaveTimeStep(); "
            if v == "fine_nsd_half" and "fine_nsd" in res and not crashed(r) and not crashed(res["fine_nsd"]):
                moved = abs(r["outcome"] - res["fine_nsd"]["outcome"])
                note += (f"halving the step moved the outcome by {fmt(moved)}: "
                         + ("within" if moved <= fine_scatter else "MORE than") + " the fine runs' scatter; ")
        if ref is not None and crashed(ref):
            verdict = "crash" if crashed(r) else "ok"
            note += "reference crashed; "
        elif ref is not None and short_of(ref, s):
            verdict = "crash" if crashed(r) else "ok"
            note += f"reference stopped by its {ref['ended'][4:]} cap at {fmt(ref['sim_time'])} s, before {fmt(s['sim_time'])} s; "
        elif v in REFERENCE and not math.isfinite(sc):
            verdict = "crash" if crashed(r) else "ok"
            note += "no scatter (a reference run crashed); "
        else:
            verdict = verdict_of(r, ref, ssc, sc, ref["sim_time"] if ref else 0.0, ref_speed)
        if r.get("extras"):
            note += ", ".join(f"{k} {fmt(x)}" for k, x in r["extras"].items()) + "; "
        if r.get("error"):
            note += r["error"][:200] + "; "
        rows.append(dict(example=ex.name, variant=v, rc=r["rc"], steps=r.get("steps", ""),
                         sim_time=r.get("sim_time", ""), wall_s=r.get("wall_s", ""), max_speed=r.get("max_speed", ""),
                         outcome_name=ex.outcome[0],
                         outcome=r.get("outcome", ""), scatter=sc, verdict=verdict, kinetic=r.get("kinetic", ""),
                         dt_end=r.get("dt_end", ""), ended=r.get("ended", ""), note=note.strip("; "),
                         marker_engines=r["marker_engines"], changes=r["changes"]))
    return rows


def chosen(mode, names=None):
    exs = [e for e in EXAMPLES if mode == "full" or e.steps[0] is not None]
    if names:
        exs = [e for e in EXAMPLES if e.name in names or e.path in names]
        missing = set(names) - {e.name for e in exs} - {e.path for e in exs}
        if missing:
            raise ValueError(f"examples: {sorted(missing)} not among {[e.name for e in EXAMPLES]}")
    return exs


def fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else str(v)
    return str(v)


def write(rows, out, command, mode, wall_s):
    """yade_examples.csv and README.md (the table, the command that produced it) in out; also rows.json (with the
    engines the probe saw and the rewrite's changes)."""
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "yade_examples.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: fmt(r[k]) for k in FIELDS})
    with open(os.path.join(out, "rows.json"), "w") as f:
        json.dump([{k: r[k] for k in FIELDS + ("marker_engines", "changes")} for r in rows], f, indent=1, default=str)
    judged = [r for r in rows if r["variant"] in REFERENCE]
    failing = [r for r in judged if r["verdict"] != "ok"]
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write(f"# YADE's examples with DepthTimeStepper() ({mode})\n\n")
        f.write(f"Produced by `{command}` ({wall_s:.0f} s wall). Goal: each example that uses "
                "GlobalStiffnessTimeStepper or a fixed O.dt runs to its end with DepthTimeStepper() in its place, no "
                "crash, no body faster than under the shipped step, the outcome within the example's own run-to-run "
                "scatter.\n\n")
        f.write(f"{len(judged)} DepthTimeStepper rows judged, {len(judged) - len(failing)} ok; not ok: "
                + (", ".join(f"{r['example']} {r['variant']} ({r['verdict']})" for r in failing) or "none") + ".")
        refs = [r for r in rows if r["variant"] in VARIANTS + FINE_VARIANTS and r["variant"] not in REFERENCE
                and r["verdict"] != "ok"]
        if refs:
            f.write(" Reference rows not ok: " + ", ".join(f"{r['example']} {r['variant']} ({r['verdict']})"
                                                          for r in refs) + ".")
        skipped = [r["example"] for r in rows if r["verdict"].startswith("skipped")]
        if skipped:
            f.write(" Skipped: " + ", ".join(skipped) + ".")
        f.write("\n\n")
        f.write("How the rows are made and judged (`py/yade_nsd/study/yade_examples.py`): the shipped run is capped at a "
                "number of steps and ends at simulated time T; every other variant runs to T (or to its own end, "
                "at most 2 T, where the example ends itself). scatter = the largest difference of the outcome "
                "between shipped and shipped_perturbed, shipped_perturbed2 (O.dt and GSTS safety x 0.999, x 1.001, "
                "and other seeds where the example fixes its packing's: timeStepperUsage's makeCloud seed 2 and 3). "
                "depth is judged against shipped, "
                "depth_nsd against shipped_nsd, or where that is no reference (GSTS with NSD from a loose packing: "
                f"a few steps of seconds) against fine_nsd, the NSD script at a fixed {FINE:g} x "
                "RayleighWaveTimeStep() with GSTS dead, with the scatter of fine_nsd and its two perturbed twins "
                "(the same perturbations), fine_nsd_half (half the step) showing whether the step is fine enough: "
                f"`faster_bodies` when max speed > {SPEED_FACTOR} x the largest of the reference's runs' (with its "
                f"twins: each run draws its packing anew; shipped_nsd, one run: its own) + {SCATTER_FACTOR:g} x their "
                "max-speed scatter (shipped_nsd: the shipped runs'), `outcome_off` when the outcome is more "
                f"than {SCATTER_FACTOR:g} x scatter from the reference's, `not_at_end` when a step or wall cap stopped "
                "it before T. Max speed: over dynamic bodies (a clump as one), sampled at each of the first 300 "
                "steps, then about 300 times per run. wall: the run itself, without YADE's start. The examples' "
                "random packings are drawn anew in every run (their scatter is part of the outcome's), so a rerun "
                "moves the numbers "
                "by about the scatter, and a row near a threshold may change its verdict.\n\n")
        f.write("| example | variant | rc | steps | sim time [s] | wall [s] | max speed [m/s] | outcome | value | "
                "scatter | verdict | ended | dt end [s] |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write("| " + " | ".join(fmt(r[k]) for k in ("example", "variant", "rc", "steps", "sim_time", "wall_s",
                                                             "max_speed", "outcome_name", "outcome", "scatter",
                                                             "verdict", "ended", "dt_end")) + " |\n")
        f.write("\nThe examples:\n\n")
        for name in dict.fromkeys(r["example"] for r in rows):
            ex = next(e for e in EXAMPLES if e.name == name)
            f.write(f"* `examples/{ex.path}`: {ex.what}" + (f" (skipped: {ex.skip})" if ex.skip else "") + "\n")
        notes = [r for r in rows if r["note"] and r["variant"] != "-"]
        if notes:
            f.write("\nNotes:\n\n")
            for r in notes:
                f.write(f"* {r['example']} {r['variant']}: {r['note']}\n")


def main(argv, command):
    import argparse
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--quick", action="store_true", help="a few examples, short caps (about a minute)")
    g.add_argument("--full", action="store_true", help="every chosen example (EXAMPLES)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--examples", default="", help="comma-separated subset (names as in the table)")
    p.add_argument("--wall", type=float, default=None, help="wall-time cap of one run [s] (quick 20, full 60)")
    a = p.parse_args(argv)
    mode = "quick" if a.quick else "full"
    wall = a.wall or (20.0 if a.quick else 60.0)
    exs = chosen(mode, [x for x in a.examples.split(",") if x])
    t0, rows = time.time(), []
    for k, ex in enumerate(exs):
        print(f"[{k + 1}/{len(exs)}] {ex.name}" + (f": skipped ({ex.skip})" if ex.skip else ""), flush=True)
        rows += run_example(ex, mode, wall, log=lambda s: print(s, flush=True))
        write(rows, a.out, command, mode, time.time() - t0)
    print(f"done in {time.time() - t0:.0f} s; output in {a.out} (README.md, yade_examples.csv)", flush=True)
    return rows
