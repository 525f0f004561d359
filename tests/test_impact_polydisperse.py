# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A heavy, fast impactor on a polydisperse frictional bed: localised stiff modes (small spheres caught between
stiff, heavy neighbours) that a warm-started power iteration hardly sees. The step stays below the exact
limit of the linearised leapfrog (yade_nsd.stability) at every update, and YADE's energy total does not grow."""
import math
import random

import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R, RATIO, N = 1e-3, 5.0, 50


def polydisperse_bed(yade):
    """N spheres, radii uniform in [R/RATIO, R] (mass ratio RATIO^3), friction 0.5, rained into a box and
    settled with numerical damping, which is then switched off."""
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    mat = scenes.Material(friction=0.5)
    pm, wm = scenes._setup(mat, 0.5, None, 0.5, 0.25, 1.0, 9.81, 0.5)
    L = 8 * R
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=wm))
    scenes._box_walls((0, 0, 0), (L, L, 0), [0, 1], wm)
    rnd = random.Random(3)
    placed = []
    while len(placed) < N:
        r = R * (1 / RATIO + (1 - 1 / RATIO) * rnd.random())
        for _ in range(200):
            p = yade.Vector3(r + (L - 2 * r) * rnd.random(), r + (L - 2 * r) * rnd.random(), r + 30 * R * rnd.random())
            if all((p - q).norm() > r + s for q, s in placed):
                break
        placed.append((p, r))
    for p, r in placed:
        O.bodies.append(utils.sphere(p, r, material=pm))
    for e in O.engines:  # one thread: the same contact order, hence the same (chaotic) run, every time
        e.ompThreads = 1
    O.dt = mat.default_dt(R / RATIO)
    scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=10))  # settles faster
    for _ in range(20):
        O.run(2000, True)
        if utils.unbalancedForce() < 1e-2:
            break
    O.engines = [e for e in O.engines if type(e).__name__ != "DepthTimeStepper"]
    O.engines[-1].damping = 0.0


def impactor(yade, speed):
    """A steel-dense sphere of radius 2R (25 times the largest bed sphere's mass) just above the top."""
    from yade import utils
    from yade_nsd import scenes
    O = yade.O
    spheres = [b for b in O.bodies if type(b.shape).__name__ == "Sphere"]
    top = max(spheres, key=lambda b: b.state.pos[2] + b.shape.radius)
    steel = O.materials.append(scenes.Material(density=7800.0, friction=0.5).frictmat())
    b = utils.sphere(top.state.pos + yade.Vector3(0, 0, top.shape.radius + 2 * R + 1e-7), 2 * R, material=steel)
    b.state.vel = (0, 0, -speed)
    O.bodies.append(b)
    return b


class Reference:
    """Exact limit of the state the integrator is about to advance: a PyRunner right before NewtonIntegrator
    (after InteractionLoop and the stepper) reads the contacts of this step and the positions they were
    computed from."""

    def __init__(self):
        self.exact = math.nan

    def __call__(self):
        from yade_nsd import stability
        self.exact = stability.scene_critical_dt()


def run_impact(yade, speed, steps, dt_over_exact=None, interval=1):
    """From the settled bed in memory, the stepper at timeStepUpdateInterval=interval: returns (worst O.dt /
    exact limit over the updates, largest growth of the energy total over the impactor's kinetic energy)."""
    import builtins
    from yade.wrapper import DepthTimeStepper, PyRunner
    O = yade.O
    O.loadTmp("bed")
    ref = Reference()
    builtins._nsd_reference = ref  # PyRunner commands are evaluated in builtins' namespace
    ts = DepthTimeStepper(timeStepUpdateInterval=interval)
    loop = next(i for i, e in enumerate(O.engines) if type(e).__name__ == "InteractionLoop")
    O.engines = O.engines[:loop + 1] + [ts, PyRunner(command="_nsd_reference()", iterPeriod=1)] + O.engines[loop + 1:]
    O.dynDt = True
    O.run(50, True)
    O.trackEnergy = True
    b = impactor(yade, speed)
    e_in = 0.5 * b.state.mass * speed ** 2
    worst, e_ref, growth = 0.0, None, 0.0
    for _ in range(steps):
        if dt_over_exact is not None and math.isfinite(ref.exact):
            O.dynDt = False
            O.dt = dt_over_exact * ref.exact  # the failing side: a fixed multiple of the last exact limit
        O.step()
        if any(I.isReal for I in O.interactions.withBody(b.id)):
            worst = max(worst, O.dt / ref.exact)
            if e_ref is None:
                e_ref = O.energy.total()  # the impactor's energy is in from here on
        if e_ref is not None:
            growth = max(growth, (O.energy.total() - e_ref) / e_in)
    assert e_ref is not None  # it did hit
    return worst, growth


_runs = {}


def impact_run(yade, dt_over_exact=None, interval=1):
    """run_impact from the settled bed, built and run once per module (O.saveTmp survives O.reset)."""
    if not _runs:
        polydisperse_bed(yade)
        yade.O.saveTmp("bed")
    if (dt_over_exact, interval) not in _runs:
        _runs[(dt_over_exact, interval)] = run_impact(yade, 10.0, 100, dt_over_exact, interval)
    return _runs[(dt_over_exact, interval)]


@pytest.mark.slow
def test_heavy_fast_impact_step_stays_below_exact_limit(yade):
    worst, _ = impact_run(yade)
    assert worst <= 1.0


@pytest.mark.slow
def test_same_impact_above_the_exact_limit_gains_energy(yade):
    """The failing side: the same impact at 1.5 times the exact limit."""
    _, growth = impact_run(yade, dt_over_exact=1.5)
    assert growth > 1.0


def test_heavy_fast_impact_energy_total_does_not_grow(yade):
    """Without the collision criterion the total grows by 5.3 % of the impact energy with every step below the
    linear limit: the energy comes from contacts created at a coarse step; the criterion (nCollision) resolves them."""
    _, growth = impact_run(yade)
    assert growth <= 0.05


@pytest.mark.slow
def test_automatic_interval_impact_stays_below_exact_limit_and_does_not_gain_energy(yade):
    """timeStepUpdateInterval = 0: the heavy impact on the bed at rest is seen coming (the collision criterion's
    horizon) and its new contacts make the stepper update: as stable as at interval 1."""
    worst, growth = impact_run(yade, interval=0)
    assert worst <= 1.0
    assert growth <= 0.05


@pytest.mark.slow
def test_fixed_interval_10_impact_stays_below_exact_limit_and_does_not_gain_energy(yade):
    """At a fixed interval above 1 the step must hold for the whole interval: the collision criterion looks ahead
    over it (its horizon) and every update linearises closing contacts at the overlap they will reach.
    Measured 0.32 of the exact limit and 0.0028 of the impact energy (intervals 2 to 50: at most 0.57 and 0.021);
    interval 100 exceeds the limit (below)."""
    worst, growth = impact_run(yade, interval=10)
    assert worst <= 1.0
    assert growth <= 0.05


@pytest.mark.slow
def test_fixed_interval_100_misses_the_same_impact(yade):
    """The failing side of the automatic interval: at a fixed interval of 100 the step is not revised when the
    impactor's contacts form, and exceeds their exact limit (1.26 times it when measured). Its energy gain over
    the 100 steps depends on the settled bed (chaotic): 0.20 of the impact energy on one settled bed, 0.038 on
    another, ten times the automatic interval's 0.0038 - not a reliable failing side of the 0.05 bound, which
    test_same_impact_above_the_exact_limit_gains_energy gives."""
    worst, _ = impact_run(yade, interval=100)
    assert worst > 1.0
