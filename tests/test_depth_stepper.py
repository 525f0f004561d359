# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper: criteria before contacts (Rayleigh, gravity depth), attributes, bad input, and the
column on which YADE's GlobalStiffnessTimeStepper blows up."""
import math

import pytest

from yade_nsd import analytic
from yade_nsd import measure  # imports yade: run through scripts/run-tests

R, NU, RHO, G = 0.5e-3, 0.3, 2500.0, 9.81


def separated_column(yade, N, E, g=G):
    """A 1-D column with gaps between the spheres: no contacts yet."""
    from yade_nsd import scenes
    ids = scenes.column_1d(N, radius=R, material=scenes.Material(E, NU, RHO), en=0.5, g=g)
    for k, i in enumerate(ids):
        yade.O.bodies[i].state.pos += yade.Vector3(0, 0, (k + 1) * 1e-3 * R)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper())
    yade.O.step()
    return ts


def depth_formula(N, E):
    return analytic.depth_time(N, R, E, NU, RHO, G)


@pytest.mark.parametrize("N", [10, 300])
@pytest.mark.parametrize("E", [1e6, 1e8])
def test_depth_criterion_alone_is_sqrt_m_over_kN(yade, N, E):
    ts = separated_column(yade, N, E)
    assert ts.contacts == 0
    assert ts.dtDepth == pytest.approx(depth_formula(N, E), rel=0.01)
    assert ts.depthLoad == pytest.approx(N * analytic.sphere_mass(R, RHO) * G, rel=1e-9)
    assert ts.dtRayleigh == pytest.approx(analytic.rayleigh_time(R, E, NU, RHO), rel=1e-9)
    assert yade.O.dt == pytest.approx(ts.safety * min(ts.dtDepth, ts.dtRayleigh), rel=1e-12)


@pytest.mark.parametrize("E", [1e6, 1e7])
def test_depth_crosses_rayleigh_where_docs_predict(yade, E):
    """docs/physics.md §7: dt_depth/T_R = 0.30 (E/(rho g R N))^(1/6), so depth governs beyond
    N* = E/(rho g R (1/0.30)^6) (about 600 at E = 1e7 Pa)."""
    n_star = E / (RHO * G * R * (1 / 0.30) ** 6)
    below = separated_column(yade, max(2, int(n_star / 2)), E)
    assert below.governing == "rayleigh"
    above = separated_column(yade, int(2 * n_star), E)
    assert above.governing == "depth"
    ratio = above.dtDepth / above.dtRayleigh
    assert ratio == pytest.approx(0.30 * (E / (RHO * G * R * int(2 * n_star))) ** (1 / 6), rel=0.02)


def test_zero_gravity_computes_no_depth(yade):
    ts = separated_column(yade, 50, 1e7, g=0.0)
    assert math.isnan(ts.dtDepth) and ts.governing == "rayleigh"


def test_gravity_engine_is_read_too(yade):
    ts = separated_column(yade, 50, 1e7, g=0.0)
    yade.O.engines = yade.O.engines[:-1] + [yade.wrapper.GravityEngine(gravity=(0, 0, -G), warnOnce=False)] + yade.O.engines[-1:]
    yade.O.step()
    assert ts.dtDepth == pytest.approx(depth_formula(50, 1e7), rel=0.01)


@pytest.mark.parametrize("kw,name", [(dict(safety=0.0), "safety"), (dict(safety=1.2), "safety"),
                                     (dict(refreshInterval=0), "refreshInterval"),
                                     (dict(maxGrowth=0.9), "maxGrowth"), (dict(maxSweeps=0), "maxSweeps")])
def test_bad_attributes_raise_naming_them(yade, kw, name):
    with pytest.raises(ValueError, match=name):
        yade.wrapper.DepthTimeStepper(**kw)
    ts = yade.wrapper.DepthTimeStepper()
    attr, value = next(iter(kw.items()))
    with pytest.raises(ValueError, match=name):
        setattr(ts, attr, value)


def test_is_a_timestepper_for_dyndt(yade):
    separated_column(yade, 5, 1e7)
    assert yade.O.dynDtAvailable and yade.O.dynDt
    yade.O.dynDt = False
    dt = yade.O.dt
    yade.O.step()
    assert yade.O.dt == dt



def damped_column(yade, N, stepper, law):
    """A settled column, strongly damped (en = 0.1), perturbed, then run under `stepper`."""
    from yade_nsd import scenes
    ids = scenes.column_1d(N, radius=R, material=scenes.Material(1e7, NU, RHO), en=0.1, damping=0.5, law=law())
    O = yade.O
    for _ in range(200):
        O.run(1000, True)
        if yade.utils.unbalancedForce() < 1e-5:
            break
    O.engines[-1].damping = 0.0
    O.bodies[ids[-1]].state.vel = (0, 0, 1e-4)  # a small kick at the top
    scenes.add_stepper(stepper)
    k0 = measure.kinetic_energy()
    worst = 0.0
    for _ in range(20):
        O.run(100, True)
        worst = max(worst, measure.kinetic_energy())
    return worst / k0


def hertz_mindlin(en=0.1):
    from yade.wrapper import Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin
    return lambda: (Ip2_FrictMat_FrictMat_MindlinPhys(en=en), Law2_ScGeom_MindlinPhys_Mindlin())


def nsd(en=0.1):
    from yade_nsd import scenes
    return lambda: scenes.nsd_functors(en=en)


@pytest.mark.slow
@pytest.mark.parametrize("law", [hertz_mindlin(), nsd()], ids=["hertz-mindlin", "nsd"])
def test_gsts_blows_up_where_depth_stepper_is_stable(yade, law):
    from yade.wrapper import DepthTimeStepper, GlobalStiffnessTimeStepper
    growth_gsts = damped_column(yade, 30, GlobalStiffnessTimeStepper(timeStepUpdateInterval=1), law)
    growth_depth = damped_column(yade, 30, DepthTimeStepper(timeStepUpdateInterval=1), law)
    assert growth_gsts > 1e3     # GSTS ignores damping: the kick grows by orders of magnitude
    assert growth_depth < 2.0    # bounded under DepthTimeStepper


def test_stepper_and_its_collector_survive_save_load(yade, tmp_path):
    from yade_nsd import scenes
    scenes.column_1d(20, radius=R, en=0.5, preloaded=True)
    O = yade.O
    O.dt = 1e-9
    O.step()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=2))
    O.step()
    assert ts.updates == 1 and ts.contactSource == "scan"  # (the first update installs the collector)
    O.run(9, True)
    assert ts.contactSource == "loop"
    # the step grows from the a-priori one to the spectral estimate (while it grows, no sweep is made)
    for _ in range(100):
        O.step()
        if ts.governing.startswith("spectral"):
            break
    assert ts.governing.startswith("spectral")
    dt = O.dt
    f = str(tmp_path / "s.yade")
    O.save(f)
    O.load(f)
    ts = O.engines[1]
    assert type(ts).__name__ == "DepthTimeStepper" and ts.timeStepUpdateInterval == 2
    assert [type(c).__name__ for c in O.engines[3].callbacks] == ["ContactCollector"]  # reused, not doubled
    O.step()
    assert ts.updates == 1  # the first update since loaded
    O.run(9, True)
    assert ts.contactSource == "loop"
    assert [type(c).__name__ for c in O.engines[3].callbacks] == ["ContactCollector"]
    assert O.dt == pytest.approx(dt, rel=0.01)


def test_growth_cap_limits_upward_jumps(yade):
    """After an update that set a small step, the next may grow by maxGrowth per step since it at most (an update
    at every step here)."""
    ts = separated_column(yade, 20, 1e7, g=0.0)  # no gravity: nothing moves, the criterion stays put
    ts.timeStepUpdateInterval = 1
    free = yade.O.dt
    ts.previousDt = free / 10  # as if the last update had needed a ten times smaller step
    yade.O.step()
    assert yade.O.dt == pytest.approx(ts.maxGrowth * free / 10, rel=1e-12)
    assert ts.governing.endswith("+growth")
    for _ in range(60):
        yade.O.step()
    assert yade.O.dt == pytest.approx(free, rel=1e-6)  # 1.05^60 > 10: back to the criterion


def test_growth_cap_over_a_window_is_per_update(yade):
    """Automatic interval: an update n steps after the last grows the step by maxGrowth at most, as at interval 1."""
    ts = separated_column(yade, 20, 1e7, g=0.0)
    O = yade.O

    def next_update():  # steps to the next update; returns its iteration
        updates = ts.updates
        while ts.updates == updates:
            O.step()
        return O.iter - 1

    for _ in range(40):  # calm: the window grows
        O.step()
    first = next_update()
    free = O.dt
    ts.previousDt = free / 1000
    n = next_update() - first
    assert n > 1
    assert O.dt == pytest.approx(ts.maxGrowth * free / 1000, rel=1e-9)  # per update, whatever its window


def test_the_first_iteration_sweeps_longer_and_starts_a_loaded_column_at_its_limit(yade):
    """The first power iteration since the stepper was made has no vector to start from: it may make up to
    5 x maxSweeps sweeps, so a loaded scene (a preloaded column, here) starts at its converged spectral limit instead of
    the Gershgorin bound's step; every later iteration makes at most maxSweeps. The step stays within the exact limit
    of the state (stability.scene_critical_dt)."""
    from yade_nsd import scenes, stability
    O = yade.O
    scenes.column_1d(100, preloaded=True)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper())
    first, later = None, []
    for _ in range(300):
        u = ts.updates
        O.step()
        if ts.updates == u or ts.sweeps == 0:
            continue
        if first is None:
            first = (ts.sweeps, ts.converged, ts.governing, O.dt / stability.scene_critical_dt(O))
        else:
            later.append(ts.sweeps)
    sweeps, converged, governing, ratio = first
    print(f"first iteration: {sweeps} sweeps, {governing}, dt/exact {ratio:.3f}; later at most {max(later)}")
    assert ts.maxSweeps < sweeps <= 5 * ts.maxSweeps and converged and governing.startswith("spectral"), first
    assert 0.85 <= ratio <= 1, ratio
    assert later and max(later) <= ts.maxSweeps, later
