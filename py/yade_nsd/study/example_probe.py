# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The probe a rewritten YADE example runs at its end (yade_nsd.study.example_rewrite puts the call there): a PyRunner
appended to O.engines that, at every step, stops the run at its cap (steps, simulated time, wall time) and samples
the largest body speed at each of the first DENSE steps (where a start-up transient is), then every `every`
steps; at its first call it prints MARKER with the engines O.engines holds while the scene runs (the proof that
the stepper the rewrite put in is really there). At the end: one JSON file with what the run showed (run()'s
docstring)."""
import json
import math
import sys
import time

MARKER = "YADE_EXAMPLES_PROBE"
DENSE = 300  # the speed is sampled at every one of the first DENSE steps (the start-up transient), then every `every`


def _O():
    from yade import O
    return O


def max_speed():
    """Largest speed of a dynamic body (clumps counted as one body, their members not) [m/s]; inf on a NaN."""
    O = _O()
    worst = 0.0
    for b in O.bodies:
        if b is None or not b.dynamic or b.isClumpMember:
            continue
        v = b.state.vel.norm()
        if not math.isfinite(v):
            return math.inf
        worst = max(worst, v)
    return worst


class Probe:
    """State of the probe between its calls (tick() is the PyRunner's command)."""

    def __init__(self, steps, sim_time, wall, every, outcome=None, namespace=None):
        O = _O()
        self.start_iter, self.start_wall = O.iter, time.time()
        self.steps, self.sim_time, self.wall, self.every = steps, sim_time, wall, max(1, int(every))
        self.dense = DENSE
        self.max_speed, self.samples, self.stopped, self.marked = 0.0, 0, None, False
        self.outcome, self.namespace = outcome, namespace
        self.before = None  # (state time, outcome) of the last step before sim_time, once near it
        self.at_time = None  # the outcome at sim_time exactly (at_sim_time)

    def at_sim_time(self, t):
        """Whether the state (at time t) has reached sim_time; the outcome there, interpolated linearly between the
        two steps around it: a run's last step overshoots sim_time by up to its own dt, and an outcome that moves with
        time (a cell's porosity under a strain rate) would differ by that much between runs of different steps."""
        O = _O()
        if not self.outcome or t < self.sim_time - 2 * O.dt:
            return t >= self.sim_time
        try:
            v = float(eval(self.outcome, self.namespace))
        except Exception:  # not evaluable during the run: at the end, as before
            self.outcome = None
            return t >= self.sim_time
        if t < self.sim_time:
            self.before = (t, v)
            return False
        count = self.before is not None and self.before[1].is_integer() and v.is_integer()
        if self.before is not None and t > self.before[0] and not count:
            t0, v0 = self.before
            self.at_time = v0 + (v - v0) * (self.sim_time - t0) / (t - t0)
        else:  # a count (bodies alive...) stays a count; no step before sim_time seen: the value past it
            self.at_time = v
        return True

    def tick(self):
        O = _O()
        if not self.marked:
            self.marked = True
            print(f"{MARKER} engines={','.join(type(e).__name__ for e in O.engines)}", flush=True)
        done = O.iter - self.start_iter
        if done < self.dense or done % self.every == 0:
            self.max_speed = max(self.max_speed, max_speed())
            self.samples += 1
        if self.steps is not None and done >= self.steps:
            self.stopped = "cap_steps"
        elif self.sim_time is not None and self.at_sim_time(O.time + O.dt):  # (the probe runs last: the state is at O.time + O.dt)
            self.stopped = "cap_time"
        elif time.time() - self.start_wall > self.wall:
            self.stopped = "cap_wall"
        elif not math.isfinite(self.max_speed):
            self.stopped = "nan"
        if self.stopped:
            O.pause()


def run(namespace, out, steps=None, sim_time=None, wall=60.0, every=None, perturb=1.0, outcome=None, extras=None,
        progress=5.0, fixed=None):
    """Run the example's scene (set up by the script, not yet run) to its cap and write `out` (JSON).

    steps: at most this many steps; sim_time: until the state reaches it (the outcome then at sim_time exactly,
    Probe.at_sim_time); wall: seconds of wall time at most; every:
    steps between speed samples (default: steps / 300, or 20); perturb: a factor on O.dt and on every
    GlobalStiffnessTimeStepper's timestepSafetyCoefficient (0.999, 1.001: the tiny change that shows the
    run-to-run scatter); outcome: a Python expression evaluated in the script's namespace at the end (the
    example's natural outcome quantity); extras: {name: expression} of other quantities worth recording. An
    example that stops itself (O.pause in its own engines, O.stopAtIter) ends there ('ended': 'example'); fixed: a
    fixed step, this fraction of RayleighWaveTimeStep() (before perturb), every GlobalStiffnessTimeStepper made
    dead. Prints progress every `progress` seconds of wall time."""
    from yade import utils
    from yade.wrapper import PyRunner
    O = _O()
    if fixed is not None:
        for e in O.engines:
            if type(e).__name__ == "GlobalStiffnessTimeStepper":
                e.dead = True
        O.dt = fixed * utils.RayleighWaveTimeStep()
    if perturb != 1.0:
        O.dt *= perturb
        for e in O.engines:
            if type(e).__name__ == "GlobalStiffnessTimeStepper":
                e.timestepSafetyCoefficient *= perturb
    if every is None:
        every = max(1, steps // 300) if steps else 20
    probe = Probe(steps, sim_time, wall, every, outcome, namespace)
    namespace["_yade_examples_probe_state"] = probe
    O.engines = O.engines + [PyRunner(iterPeriod=1, command="_yade_examples_probe_state.tick()",
                                      label="yadeExamplesProbe")]
    own_stop = O.stopAtIter if O.stopAtIter > O.iter else None
    error, last = "", time.time()
    chunk = 50
    try:
        while probe.stopped is None:
            target = O.iter + chunk
            if own_stop is not None and target > own_stop:
                target = own_stop
            before = O.iter
            O.run(target - before, True)
            if probe.stopped is None and (O.iter < target or O.iter == own_stop):
                probe.stopped = "example"
            if O.iter == before:
                break
            chunk = min(chunk * 2, 2000)
            if time.time() - last > progress:
                last = time.time()
                print(f"[probe] step {O.iter - probe.start_iter}, t = {O.time:.4g} s, dt = {O.dt:.3g} s, "
                      f"max speed {probe.max_speed:.4g} m/s", flush=True)
    except Exception as e:  # an engine's exception: the run broke
        error = f"{type(e).__name__}: {e}"
        probe.stopped = "error"
    probe.max_speed = max(probe.max_speed, max_speed())
    value, others = math.nan, {}
    for name, expr in [("outcome", outcome)] + sorted((extras or {}).items()):
        if not expr:
            continue
        try:
            others[name] = float(eval(expr, namespace))
        except Exception as e:
            others[name] = math.nan
            error = error or f"{name} {expr!r}: {type(e).__name__}: {e}"
    value = others.pop("outcome", math.nan)
    if probe.stopped == "cap_time" and probe.at_time is not None:
        value = probe.at_time
    try:
        kinetic = float(utils.kineticEnergy())
    except Exception:
        kinetic = math.nan
    row = {"steps": O.iter - probe.start_iter, "sim_time": O.time, "wall_s": time.time() - probe.start_wall,
           "max_speed": probe.max_speed, "kinetic": kinetic, "outcome": value, "extras": others, "dt_end": O.dt,
           "ended": probe.stopped or "example", "samples": probe.samples, "error": error,
           "engines": [type(e).__name__ for e in O.engines]}
    with open(out, "w") as f:
        json.dump(row, f)
    print(f"{MARKER} done ended={row['ended']} steps={row['steps']} t={O.time:.4g}", flush=True)
    if error:
        print(f"{MARKER} error {error}", file=sys.stderr, flush=True)
        sys.exit(3)
