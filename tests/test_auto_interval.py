# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper's check against its last full estimate (NSD laws' StiffnessWatch) and the automatic update
interval (timeStepUpdateInterval = 0): the step never exceeds the exact limit of the linearised leapfrog
(yade_nsd.stability) of the current contacts. (How many updates it saves is measured, not asserted: at rest about
as many as in a pour, docs/cost.md.)"""
import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R = 0.5e-3


def test_interval_0_is_accepted_and_refresh_interval_checked(yade):
    ts = yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0)
    assert ts.timeStepUpdateInterval == 0
    with pytest.raises(ValueError, match="refreshInterval"):
        yade.wrapper.DepthTimeStepper(refreshInterval=0)
    with pytest.raises(ValueError, match="checkTolerance"):
        yade.wrapper.DepthTimeStepper(checkTolerance=1.0)
    with pytest.raises(ValueError, match="timeStepUpdateInterval"):
        ts.timeStepUpdateInterval = -1


def pour_then_rest(yade, friction=0.0):
    """216 spheres poured into a box (lattice spread by 1.1, NewtonIntegrator damping 0.9), the stepper in
    automatic mode: 3000 steps of pour, 14000 of settling, 3000 at rest (kinetic energy ~1e-12 J). Returns
    the (updates, full estimates) of the pour and of the rest, the worst O.dt / exact limit at 16 sampled steps."""
    from yade_nsd import scenes, stability
    O = yade.O
    scenes.bed_3d(6, 6, radius=R, material=scenes.Material(friction=friction), en=0.5, damping=0.9, spacing=1.1)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0))
    worst, counts = 0.0, []
    for n, every in ((3000, 500), (14000, 2000), (3000, 1000)):  # 16 samples, most in the pour
        u0, f0 = ts.updates, ts.fullUpdates
        for _ in range(n // every):
            O.run(every, True)
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        counts.append((ts.updates - u0, ts.fullUpdates - f0))
    return counts[0], counts[2], worst


@pytest.mark.slow
def test_auto_interval_pour_then_rest_stays_below_exact_limit(yade):
    pour, rest, worst = pour_then_rest(yade)
    print(f"updates (all, full): pour {pour}, rest {rest}; worst dt/exact {worst:.3f}")
    assert worst <= 1.0
    # No assertion on the full estimates at rest: the automatic interval does not make fewer of them at rest than
    # in the pour. (pour, rest) = (490, 179), (541, 381), (511, 384), (489, 28) and (480, 577) in five runs (the
    # rest depends on the chaotic pour; the threads' sums differ from run to run). The weakly loaded contacts of a
    # bed at rest stiffen by several per cent a step relative to their references, which moves the check's bound
    # faster than checkTolerance allows (docs/cost.md, scripts/measure/check_bound_at_rest.py). The 5x of an earlier test
    # came from checked updates that took new references, which is not safe.


def settled_column(yade, interval, en=0.5):
    from yade_nsd import scenes
    scenes.column_1d(20, radius=R, en=en, preloaded=True)
    yade.O.dt = 1e-9
    yade.O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=interval))
    yade.O.run(60, True)
    return ts


@pytest.mark.parametrize("interval", [1, 0])
def test_stiffened_contacts_get_a_full_estimate_below_the_exact_limit(yade, interval):
    """A column at rest is updated from the check; all its contacts made 1.5 times stiffer (the step of
    before would then be above the exact limit), the check fails and a full estimate follows."""
    from yade_nsd import stability
    O = yade.O
    ts = settled_column(yade, interval)
    assert ts.checked or interval == 0  # at rest the updates are checked ones (or none at all)
    assert ts.fullUpdates < ts.updates
    dt, full = O.dt, ts.fullUpdates
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= 1.5
            I.phys.kn *= 1.5
    assert dt > stability.scene_critical_dt(O)  # the failing side: the step of before
    # interval 1: the loop's stiffer contacts reach the watch, the next update sees them; automatic: a change made
    # from Python between updates is seen at the next one (its window: at most refreshInterval steps)
    updates = ts.updates
    O.run(2, True)
    while interval == 0 and ts.updates == updates and O.iter < 60 + 2 * ts.refreshInterval + 2:
        O.step()
    assert ts.fullUpdates > full and not ts.checked
    assert O.dt <= stability.scene_critical_dt(O)


def test_small_stiffening_is_followed_by_the_check(yade):
    """Stiffer by 1 + checkTolerance/4 (within the ratio the check counts): the checked update lowers the step,
    without a full estimate."""
    from yade_nsd import stability
    O = yade.O
    ts = settled_column(yade, 1)
    O.step()
    dt, full, f = O.dt, ts.fullUpdates, 1 + 0.25 * ts.checkTolerance
    for I in O.interactions:
        if I.isReal:
            I.phys.kno *= f
    O.run(2, True)
    assert ts.checked and ts.fullUpdates == full
    assert 1 < ts.checkRatio <= 1 + 0.5 * ts.checkTolerance
    assert O.dt < dt  # lowered by 1/r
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


@pytest.mark.parametrize("interval", [1])
def test_creeping_stiffening_is_caught_by_the_check(yade, interval):
    """Every contact 0.95 % stiffer at every step (below the ratio the check counts as the bulk, per step):
    the check compares with the last full estimate's contacts, so the ratio accumulates and a full estimate
    follows before the step exceeds the exact limit. (References taken again by a later checked update
    would see 0.8 % at every step and never fail: the stiffness doubles within refreshInterval.)"""
    from yade_nsd import stability
    O = yade.O
    ts = settled_column(yade, interval, en=0.9)  # little damping: the limit follows the stiffness closely
    ts.refreshInterval = 1000  # no refresh in the window: only the check can make the full estimates
    worst, full = 0.0, ts.fullUpdates
    for _ in range(90):
        for I in O.interactions:
            if I.isReal:
                I.phys.kno *= 1.0095
        O.step()
        worst = max(worst, O.dt / stability.scene_critical_dt(O))
    print(f"full estimates {ts.fullUpdates - full} in 90 steps, worst dt/exact {worst:.3f}")
    assert ts.fullUpdates > full
    assert worst <= 1.0


@pytest.mark.parametrize("n_collision", [7, 0])
def test_impact_under_its_collision_step_is_checked(yade, n_collision):
    """A sphere falls at 0.5 m/s onto a settled column. Its new contact's own terms lower the check's bound by more
    than checkTolerance, but the collision criterion (nCollision 7) sets a step far below the bound through the
    impact: the updates stay checked ones (a full estimate, never below the bound, would give the same step),
    below the exact limit. The failing side: without the collision criterion (nCollision 0) the same impact
    makes full estimates ('stiffer', then 'last estimate not checkable' while the new spectrum converges)."""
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
    ts.refreshInterval = 1000  # no periodic refresh during the impact: only the impact can make full estimates
    while O.bodies[falling].state.pos[2] - top.state.pos[2] - 2 * R > 0:
        O.step()
    full, worst, governing = ts.fullUpdates, 0.0, set()
    for _ in range(10):  # the first part of the impact (its contact lasts about 13 steps of 1.65e-5 s)
        O.step()
        # (without the collision criterion the impact is resolved in a step or two, and the sphere bounces)
        assert any(I.isReal for I in O.interactions.withBody(falling)) or not n_collision
        governing.add(ts.governing)
        worst = max(worst, O.dt / stability.scene_critical_dt(O))
    if n_collision:
        assert ts.fullUpdates == full and governing == {"collision"}
        assert worst <= 1.0
    else:  # (no collision criterion: a contact re-forming after a bounce is not seen coming, docs/physics.md §8)
        assert ts.fullUpdates - full >= 5  # (9 when measured: the first step still within the bound)


def test_a_pour_whose_collisions_hold_the_step_skips_the_iteration_within_its_limit(yade):
    """The NSD pour of the time-to-solution benchmark: its collisions hold the step below safety x the contacts'
    certified bound, so most full estimates read that bound and make no power-iteration sweep; at those the step
    stays below the exact limit of the state (sampled), and where the bound would set the step the iteration runs
    (some full estimates sweep)."""
    from yade_nsd import stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    scene = T.grid_scene("pour-5-4", "nsd")
    scene.build()
    st = T.install("depth", O.dt)
    full, lazy, swept, worst = st.fullUpdates, 0, 0, 0.0
    for i in range(1500):
        O.step()
        if st.fullUpdates == full:
            continue
        full = st.fullUpdates
        if st.sweeps == 0:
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


def _bounds_against_last_estimate(yade, interval, steps=1200):
    """The NSD pour of the time-to-solution benchmark at update interval `interval`: per checked update outside a
    per-update growth (no '+growth' in governing), its checkLimit over the last full estimate's damped limit
    (estimateLimit); the reasons of the full estimates; and the worst O.dt over the exact limit
    of the state, sampled in the step after each 'fallen' estimate and every 10 steps of the window that follows."""
    import math
    from yade_nsd import stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    scene = T.grid_scene("pour-5-4", "nsd")
    scene.build()
    st = T.install("depth", O.dt)
    st.timeStepUpdateInterval = interval
    updates, last, ratios, reasons, worst, since = st.updates, None, [], set(), 0.0, None
    for _ in range(steps):
        if since is not None and since % 10 == 0:
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        O.step()
        since = None if since is None else since + 1
        if st.updates == updates:
            continue
        updates, since = st.updates, None
        if not st.checked:
            reasons.add(st.fullReason)
            last = st.estimateLimit
            undamped = st.dtSpectral if st.converged else st.dtGershgorin
            if math.isfinite(undamped):  # (not the a-priori limit before contacts)
                assert last == pytest.approx(st.dampingFactor * undamped, rel=1e-12), (last, st.dampingFactor, undamped)
            if st.fullReason == "fallen":
                assert math.isfinite(last), last
                since = 0
        elif last is not None and "growth" not in st.governing:
            assert math.isfinite(last), last
            ratios.append(st.checkLimit / last)
    return ratios, reasons, worst


def test_a_check_whose_bound_fell_beyond_a_windows_allowance_is_a_full_estimate(yade):
    """Automatic interval: a checked update's bound is never more than the 5 % a window may extrapolate (docs/physics.md
    §12) below the last full estimate's limit - read as that fall it would shorten the next windows, so a full estimate
    ('fallen': a check that would have passed otherwise) measures the limit instead, and the step after it and in the
    window it plans stays below the exact limit. The failing side: at interval 1, where windows play no part, the same
    pour's checks pass with bounds far below it (a stiffening collision's terms added to the reference they are
    already in)."""
    ratios, reasons, worst = _bounds_against_last_estimate(yade, 0)
    ratios1, _, _ = _bounds_against_last_estimate(yade, 1)
    print(f"automatic: {len(ratios)} checks, bound over the last limit >= {min(ratios):.3f}, worst dt/exact after "
          f"'fallen' {worst:.3f}; interval 1: {len(ratios1)} checks, >= {min(ratios1):.3f}")
    assert "fallen" in reasons and len(ratios) > 10, (reasons, len(ratios))
    assert min(ratios) >= 0.95 * (1 - 1e-12), min(ratios)
    assert 0 < worst <= 1, worst
    assert min(ratios1) < 0.8, min(ratios1)


def test_a_start_ups_collision_step_is_no_exemption_from_fallen(yade):
    """The 'fallen' rule spares a step the growth cap holds per update (a start-up's, where short windows let it grow
    sooner), not a step a collision sets in a start-up: on the time-to-solution benchmark's impact (the settled 10^3
    bed, an impactor at 10 m/s whose 'unseen' collision sets the step from the first update on), a check whose bound
    fell more than 5 % during the start-up is a full estimate ('fallen') all the same, and the step after it stays
    below the exact limit of the state."""
    from yade_nsd import stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    T.grid_scene("impact-10-10", "nsd").build()
    st = T.install("depth", O.dt)
    updates, start_up, fallen, worst = st.updates, True, 0, 0.0
    for _ in range(60):
        O.step()
        if st.updates == updates:
            continue
        updates = st.updates
        if start_up and st.governing == "collision" and st.fullReason == "fallen":
            fallen += 1
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        start_up = start_up and ("+growth" in st.governing or st.governing == "collision")
    assert fallen > 0 and 0 < worst <= 1, (fallen, worst)
