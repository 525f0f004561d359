# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper's automatic update interval (timeStepUpdateInterval = 0) and its fixed ones: the step never
exceeds the exact limit of the linearised leapfrog (yade_nsd.stability) of the current contacts. (How many updates
the automatic interval saves is measured, not asserted: docs/cost.md.)"""
import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R = 0.5e-3


def test_interval_0_is_accepted_and_refresh_interval_checked(yade):
    ts = yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0)
    assert ts.timeStepUpdateInterval == 0
    with pytest.raises(ValueError, match="refreshInterval"):
        yade.wrapper.DepthTimeStepper(refreshInterval=0)
    with pytest.raises(ValueError, match="timeStepUpdateInterval"):
        ts.timeStepUpdateInterval = -1


def pour_then_rest(yade, friction=0.0):
    """216 spheres poured into a box (lattice spread by 1.1, NewtonIntegrator damping 0.9), the stepper in
    automatic mode: 3000 steps of pour, 14000 of settling, 3000 at rest (kinetic energy ~1e-12 J). Returns
    the updates of the pour and of the rest, the worst O.dt / exact limit at 16 sampled steps."""
    from yade_nsd import scenes, stability
    O = yade.O
    scenes.bed_3d(6, 6, radius=R, material=scenes.Material(friction=friction), en=0.5, damping=0.9, spacing=1.1)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0))
    worst, counts = 0.0, []
    for n, every in ((3000, 500), (14000, 2000), (3000, 1000)):  # 16 samples, most in the pour
        u0 = ts.updates
        for _ in range(n // every):
            O.run(every, True)
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        counts.append(ts.updates - u0)
    return counts[0], counts[2], worst


@pytest.mark.slow
def test_auto_interval_pour_then_rest_stays_below_exact_limit(yade):
    pour, rest, worst = pour_then_rest(yade)
    print(f"updates: pour {pour} in 3000 steps, rest {rest} in 3000; worst dt/exact {worst:.3f}")
    assert worst <= 1.0
    # (no assertion on the counts: the rest depends on the chaotic pour, and the threads' sums differ from run to run)


def settled_column(yade, interval, en=0.5):
    from yade_nsd import scenes
    scenes.column_1d(20, radius=R, en=en, preloaded=True)
    yade.O.dt = 1e-9
    yade.O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=interval))
    yade.O.run(60, True)
    return ts


@pytest.mark.parametrize("interval", [1, 0])
def test_stiffened_contacts_lower_the_step_below_the_exact_limit_at_the_next_update(yade, interval):
    """A column at rest; all its contacts made 1.5 times stiffer (the step of before is then above the exact limit):
    the next update reads them and sets a step below the exact limit."""
    from yade_nsd import stability
    O = yade.O
    ts = settled_column(yade, interval)
    dt = O.dt
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= 1.5
            I.phys.kn *= 1.5
    assert dt > stability.scene_critical_dt(O)  # the failing side: the step of before
    # interval 1: the next step's update reads them; automatic: a change made from Python between updates is seen at
    # the next one (its window: at most refreshInterval steps)
    updates = ts.updates
    O.run(2, True)
    while interval == 0 and ts.updates == updates and O.iter < 60 + 2 * ts.refreshInterval + 2:
        O.step()
    assert ts.updates > updates
    assert O.dt <= stability.scene_critical_dt(O)


def creep(yade, ts, steps, rate=1.0095):
    """Every contact `rate` times stiffer at each of `steps` steps; returns the worst O.dt / exact limit."""
    from yade_nsd import stability
    O, worst = yade.O, 0.0
    for _ in range(steps):
        for I in O.interactions:
            if I.isReal:
                I.phys.kno *= rate
        O.step()
        worst = max(worst, O.dt / stability.scene_critical_dt(O))
    return worst


@pytest.mark.slow
def test_automatic_interval_follows_a_stiffening_under_way(yade):
    """Automatic interval, the contacts stiffening by 0.95 % a step from the stepper's first update (a compression
    under way): the window follows the rate of the limit's fall and the step stays below the exact limit. The
    failing side: the same stiffening started by hand after 360 calm steps (a long window) outruns the step within
    that window - what starts between updates is seen at the next one (docs/physics.md §12)."""
    from yade_nsd import scenes
    O = yade.O
    scenes.column_1d(20, radius=R, en=0.9, preloaded=True)
    O.dt = 1e-9
    O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper())
    assert ts.timeStepUpdateInterval == 0  # the default
    worst = creep(yade, ts, 150)
    print(f"under way: {ts.updates} updates in 150 steps, worst dt/exact {worst:.3f}")
    assert ts.updates < 150 and worst <= 1.0
    ts = settled_column(yade, 0, en=0.9)
    yade.O.run(300, True)  # calm: the window grows to refreshInterval
    late = creep(yade, ts, 90)
    print(f"started after 360 calm steps: worst dt/exact {late:.3f}")
    assert late > 1.0


@pytest.mark.parametrize("n_collision", [7, 0])
def test_an_impact_on_a_column_is_resolved_in_collision_steps_below_the_exact_limit(yade, n_collision):
    """A sphere falls at 0.5 m/s onto a settled column: the collision criterion (nCollision 7) sets the step through
    the first part of the impact, its contact stays real over those 10 steps, below the exact limit. The failing side:
    without the collision criterion (nCollision 0) the impact is resolved in a step or two and the sphere bounces
    off (its contact is not real at some of those steps)."""
    from yade import utils, Vector3
    from yade_nsd import scenes, stability
    O = yade.O
    scenes.column_1d(20, radius=R, en=0.5, preloaded=True)
    top = max((b for b in O.bodies if type(b.shape).__name__ == "Sphere"), key=lambda b: b.state.pos[2])
    s = utils.sphere(top.state.pos + Vector3(0, 0, 2 * R + 1.6e-3), R, material=top.material)
    s.state.blockedDOFs, s.state.vel = top.state.blockedDOFs, (0, 0, -0.5)
    falling = O.bodies.append(s)
    O.dt = 1e-9
    O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=1, nCollision=n_collision))
    while O.bodies[falling].state.pos[2] - top.state.pos[2] - 2 * R > 0:
        O.step()
    worst, governing, touching = 0.0, set(), 0
    for _ in range(10):  # the first part of the impact (its contact lasts about 13 steps of 1.65e-5 s)
        O.step()
        touching += any(I.isReal for I in O.interactions.withBody(falling))
        governing.add(ts.governing)
        worst = max(worst, O.dt / stability.scene_critical_dt(O))
    print(f"nCollision {n_collision}: in contact at {touching} of 10 steps, governing {governing}, worst dt/exact {worst:.3f}")
    if n_collision:
        assert touching == 10 and governing == {"collision"}
        assert worst <= 1.0
    else:
        assert touching < 10


def test_a_pour_whose_collisions_hold_the_step_skips_the_iteration_within_its_limit(yade):
    """The NSD pour of the time-to-solution benchmark: its collisions hold the step below safety x the contacts'
    certified bound, so most updates read that bound and make no sweep; at those the step stays below the exact limit
    of the state (sampled), and where the bound would set the step the weighted bound or the iteration sweeps (some
    updates do)."""
    from yade_nsd import stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    scene = T.grid_scene("pour-5-4", "nsd")
    scene.build()
    st = T.install("depth", O.dt)
    updates, lazy, swept, worst = st.updates, 0, 0, 0.0
    for i in range(1500):
        O.step()
        if st.updates == updates:
            continue
        updates = st.updates
        if st.sweeps == 0 and st.boundSweeps == 0:
            lazy += 1
            if lazy % 60 == 1 and st.contacts > 0:
                worst = max(worst, O.dt / stability.scene_critical_dt(O))
        else:
            swept += 1
    assert lazy > 0.8 * (lazy + swept) and swept > 0, (lazy, swept)
    assert 0 < worst <= 1, worst


def test_a_collisions_step_bounds_the_next_look_ahead_and_the_step_grows_back_per_step(yade):
    """The NSD pour of the time-to-solution benchmark. After a step a collision set, the next update looks ahead over
    at most that collision's steps per collision time, so the window after it is as long at most (a longer look-ahead finds more
    pairs about to collide: docs/cost.md), and more than one step at some of them (the collision's headroom below safety x the limit absorbs the limit's
    fall), more than half of its steps at some. Growing back after the collision, the step grows by at most maxGrowth per step since the last update,
    and by more than maxGrowth at some updates (as interval 1 would over those steps); the step stays below the
    exact limit of the state, sampled every 25 steps wherever the windows end."""
    import math
    from yade_nsd import stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    scene = T.grid_scene("pour-5-4", "nsd")
    scene.build()
    st = T.install("depth", O.dt)
    updates, last_iter, set_by, bound = st.updates, None, None, None
    within, longer, beyond_half, regrown, worst, n = 0, 0, 0, 0, 0.0, 0
    for i in range(1500):
        before = O.dt
        if i % 25 == 24 and st.contacts > 0:  # (every 25 steps, wherever the window is: its ends too)
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        O.step()
        if st.updates == updates:
            continue
        updates = st.updates
        it = O.iter - 1  # the update ran in the step just taken
        if last_iter is not None:
            k = it - last_iter
            assert O.dt <= st.maxGrowth ** k * before * (1 + 1e-12), (it, k)
            if bound is not None:  # the window after the update that followed a collision's step
                assert k <= bound, (it, k, bound)
                within += 1
                longer += k > 1
                beyond_half += k > math.ceil(bound / 2)
            if set_by is not None:
                regrown += O.dt > st.maxGrowth * before * (1 + 1e-9)
        bound = math.ceil(set_by) if set_by is not None else None
        set_by = st.collisionSteps if st.governing == "collision" else None
        last_iter = it
        n += 1
    print(f"windows after a collision's step {within}, of them more than one step {longer}, more than half its steps {beyond_half}, "
          f"grown back by more than maxGrowth {regrown}, worst dt/exact {worst:.3f}")
    assert within > 50 and longer > 0.2 * within and beyond_half > 0
    assert regrown > 0
    assert 0 < worst <= 1, worst
