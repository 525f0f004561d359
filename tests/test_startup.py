# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper() with no arguments from the start-up states users build (yade_nsd.study.startup): just-touching
lattices, a 2-D hexagonal column, a falling cloud, a saved bed loaded back, an overlapping lattice - placed before
InteractionLoop, after it (where YADE's examples place GlobalStiffnessTimeStepper) and after NewtonIntegrator, in
walls, facets and boxes, with NSD and Hertz-Mindlin. Every sphere stays in its container, the step never exceeds
the exact limit of the state the stepper read, and the energy balance holds."""
import itertools
import math

import pytest

from yade_nsd import verdict
from yade_nsd.study import startup

CASES = [(s, p, startup.CONTAINERS[(i + j) % 3], startup.LAWS[(i + j) % 2])
         for (i, s), (j, p) in itertools.product(enumerate(startup.STATES), enumerate(startup.PLACEMENTS))]


# The tracker's balance of an NSD run: the law counts its dashpot's work at the pair's rate at the step's centre,
# exact for one contact; with many contacts changing at once (a lattice collapsing or bursting) it is a few per
# cent off at coarse steps (docs/physics.md §2.1). Hertz-Mindlin counts its dashpots' work at the previous half
# step's rate: its balance drifts at any coarse step, the outcome (kinetic energy, work of gravity) being that of
# a fine step; its balance is not asserted, the mechanical energy is.
NSD_DRIFT = 0.1


@pytest.mark.slow
@pytest.mark.parametrize("state,placement,container,law", CASES)
def test_start_up_is_safe_from_every_state_and_placement(yade, state, placement, container, law):
    r = startup.run(state, container, placement, law, steps=600)
    assert r.escaped == 0, r.row()
    assert r.worst <= 1, r.row()
    assert r.mech_gain <= startup.MECH_GAIN, r.row()  # no energy beyond what the scene was given
    if law == "nsd":
        assert r.drift <= NSD_DRIFT, r.row()


@pytest.mark.parametrize("container", ["walls", "box"])
def test_a_step_before_contacts_exist_does_not_end_the_start_up(yade, container):
    """Placed before the loop, the stepper's first update sees no contacts and takes the a-priori step (Rayleigh and
    depth), which is no limit of the contacts that form next: the just-touching hexagonal lattice then loads by orders
    of magnitude within a window. That a-priori step does not end the start-up (only a step at the contacts' own limit
    or contacts carrying the overburden do), so the collisions of the loading lattice do not lift the growth cap nor
    lengthen the windows, and every sampled step stays below the exact
    limit of the state read (Hertz-Mindlin, 1000 steps). Where the a-priori step ended the start-up, the steps here
    reached 2.1-2.2 x that limit (docs/physics.md, §12)."""
    r = startup.run("hexa", container, "before", "hm", steps=1000)
    assert r.escaped == 0 and 0 < r.worst <= 1, r.row()


@pytest.mark.parametrize("container", ["walls", "facets"])
def test_the_first_update_after_the_loop_is_capped_and_the_uncapped_step_drops_the_column(yade, container):
    """The failing side: after InteractionLoop, the first update reads the just-touching column's contacts, whose
    Hertz stiffness is almost zero; their criterion alone is a step orders of magnitude above the a-priori one,
    and a run at that step drops the column through its floor. The stepper's first step is the a-priori one
    (Rayleigh/depth) times at most maxGrowth, the same as placed before the loop."""
    O = yade.O
    ts, (lo, hi) = startup.build("column2d", container, "after", "nsd")
    O.step()
    contacts_alone = ts.safety * (ts.dtSpectral if ts.converged else ts.dtGershgorin) * ts.dampingFactor
    assert ts.contacts > 0 and contacts_alone > 100 * O.dt, (contacts_alone, O.dt, ts.governing)
    apriori = min(ts.dtRayleigh, ts.dtDepth)
    assert O.dt <= ts.maxGrowth * ts.safety * apriori * (1 + 1e-12)
    # the uncapped step, fixed
    startup.build("column2d", container, "after", "nsd")
    O.engines = [e for e in O.engines if type(e).__name__ != "DepthTimeStepper"]
    O.dynDt = False
    O.dt = contacts_alone
    O.run(20, True)
    bounds = ((lo[0] - 0.5 * startup.R, -1, lo[2] - 0.5 * startup.R), (hi[0] + 0.5 * startup.R, 1, math.inf))
    assert verdict.count_escaped(bounds) > 0


@pytest.mark.slow
@pytest.mark.parametrize("law", ["nsd", "hm"])
def test_at_a_fixed_interval_the_first_contacts_are_read_at_the_next_step(yade, law):
    """A lattice created overlapping, the stepper before the loop at timeStepUpdateInterval 8: its first update reads
    no contacts (Rayleigh), the loop then makes them, and the next update is at the next step, not 8 steps later.
    The failing side: that first step is above the exact limit of the contacts the loop made."""
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import stability
    O = yade.O
    ts, _ = startup.build("overlap", "box", "before", law, stepper=DepthTimeStepper(timeStepUpdateInterval=8))
    O.step()
    first = O.dt
    assert ts.contacts == 0 and ts.updates == 1
    assert first > stability.scene_critical_dt(O)  # the step the first update took, for the contacts that exist now
    worst = 0.0
    for _ in range(8):
        O.step()
        worst = max(worst, O.dt / stability.scene_critical_dt(O))
    assert ts.updates == 1 + 1 + 1  # the next step, then at iteration 8
    assert worst <= 1, worst


def test_a_collision_in_a_start_up_does_not_lift_its_growth_cap(yade):
    """A just-touching lattice read after InteractionLoop (its contacts' limit no limit yet) hit at once by a sphere
    at 5 m/s: the collision sets the step during the start-up, and while it lasts (`startUp`; it is over at the latest
    once the step has been at its limit, an update neither capped nor a collision's) each update grows it by at most
    maxGrowth, whatever its window; the lattice's spheres stay in their walls."""
    from yade import utils
    O = yade.O
    ts, (lo, hi) = startup.build("hexa", "walls", "after", "nsd")
    top = max(b.state.pos[2] for b in O.bodies if type(b.shape).__name__ == "Sphere")
    mat = next(b.material for b in O.bodies if type(b.shape).__name__ == "Sphere")
    s = utils.sphere(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, top + 2 * startup.R + 1e-6), startup.R, material=mat)
    s.state.vel = (0, 0, -5.0)
    O.bodies.append(s)
    updates, before, collision_in_start_up, start_up, at_limit = ts.updates, O.dt, 0, ts.startUp, False
    for _ in range(400):
        before = O.dt
        O.step()
        if ts.updates == updates:
            continue
        updates = ts.updates
        if start_up and before > 1e-9:
            assert O.dt <= ts.maxGrowth * before * (1 + 1e-12), (O.iter, O.dt / before, ts.governing)
            collision_in_start_up += ts.governing == "collision"
        # read independently: a step of the contacts' criterion neither capped nor a collision's ends it
        at_limit = at_limit or (ts.governing.startswith(("spectral", "gershgorin")) and "+growth" not in ts.governing)
        assert not (at_limit and ts.startUp), (O.iter, ts.governing)
        start_up = ts.startUp
    print(f"updates set by a collision in the start-up: {collision_in_start_up}, start-up over: {not start_up}")
    assert collision_in_start_up > 0
    bounds = ((lo[0] - 0.5 * startup.R, lo[1] - 0.5 * startup.R, lo[2] - 0.5 * startup.R), (hi[0] + 0.5 * startup.R, hi[1] + 0.5 * startup.R, math.inf))
    assert verdict.count_escaped(bounds) == 0


def settling_column():
    """The time-to-solution grid's 1-D column of 100 just-touching NSD spheres with DepthTimeStepper() before the loop:
    the stepper, and the depth criterion of a column of N of its spheres under g = 9.81 (analytic.depth_time)."""
    from yade import O
    from yade_nsd import analytic
    from yade_nsd.study import time_to_solution as T
    T.grid_scene("column_1d-100", "nsd").build()
    ts = T.install("depth", O.dt)
    mat = O.bodies[1].material
    return ts, lambda n: analytic.depth_time(n, T.R, mat.young, mat.poisson, mat.density, 9.81)


def test_a_column_ends_its_start_up_when_its_contacts_carry_its_weight(yade):
    """A 1-D column of 100 spheres created just touching on its floor, NSD, the stepper before the loop: its settling's
    collisions set the step for hundreds of steps, so no step is at the contacts' limit, yet its contacts load. The
    start-up ends at the first update whose undamped limit has fallen to the depth criterion of that column
    (the tangent stiffness of the bottom contact carrying the weight of 100 spheres, computed here from
    analytic.depth_time): from then on a collision's step lifts the growth cap and the windows may double. Before it
    every estimate's limit was above that criterion."""
    O = yade.O
    ts, depth_of = settling_column()
    depth = depth_of(100)
    updates, above, ended, windows = 0, 0, None, {True: [], False: []}  # collision steps' windows, in or after it
    while O.iter < 1500 and (ended is None or O.iter < ended[0] + 100):
        O.step()
        if ts.updates == updates:
            continue
        updates = ts.updates
        if ts.governing == "collision":
            windows[ts.startUp].append(ts.nextUpdate - (O.iter - 1))  # (the update ran at O.iter - 1)
        if ended is not None:
            continue
        undamped = ts.dtSpectral if ts.converged else ts.dtGershgorin
        if ts.startUp:
            assert ts.contacts == 0 or not undamped <= depth, (O.iter, undamped, depth)
            above += ts.contacts > 0
        else:
            ended = (O.iter, undamped, ts.governing)
    assert ended is not None, "the start-up did not end in 1500 steps"
    # in the start-up the cap holds a collision's step to one-step windows; after it they may double
    assert windows[True] and max(windows[True]) == 1 and max(windows[False], default=0) > 1, windows
    it, undamped, governing = ended
    print(f"start-up over at iteration {it}: undamped limit {undamped:.4e} s, depth {depth:.4e} s ({governing}), "
          f"{above} estimates above it before")
    assert undamped <= depth * (1 + 1e-9), ended
    assert above > 20 and ("collision" in governing or "+growth" in governing), ended  # not by a step at the limit


def test_bodies_added_start_it_again_with_the_depth_of_the_bed_they_make(yade):
    """Once the column's start-up is over, a sphere added above it starts a start-up again at the next update (the
    growth cap holds the step again), whose depth criterion is read anew: that of a column of 101 spheres
    (analytic.depth_time), the weight of the one added included. At iteration 800 the column still rebounds (62 of its
    100 contacts, a limit above that depth), so its contacts do not end the new start-up at once."""
    from yade import utils
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    ts, depth_of = settling_column()
    O.run(800, True)
    assert not ts.startUp  # (over at iteration 184)
    top = max(b.state.pos[2] for b in O.bodies if isinstance(b.shape, yade.wrapper.Sphere))
    ref = O.bodies[1]
    s = utils.sphere((0, 0, top + 10 * T.R), T.R, material=ref.material)
    s.state.blockedDOFs = ref.state.blockedDOFs
    O.bodies.append(s)
    u = ts.updates
    O.step()
    assert ts.updates == u + 1
    assert ts.dtDepth == pytest.approx(depth_of(101), rel=1e-9)
    assert ts.startUp and "+growth" in ts.governing, ts.governing
