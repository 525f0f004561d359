# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper's distrust of its spectral estimate after a jump of the Gershgorin/estimate ratio (a new stiff
mode, docs/stepper.md): while distrusted the certified bound governs, each distrusted update sweeps until its
iteration converges (not all maxSweeps), and trust comes back only at an update whose ratio is within 10 % of the
last trusted one or after recoverySweeps sweeps made since the jump. The rule is recomputed here from what every
update reports: its sweeps, and the ratio (dtSpectral/dtGershgorin)^2 of the bound to the estimate."""
import math

import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)


def distrust_trace(yade, steps, **stepper):
    """The quick benchmark's 100-sphere Hertz-Mindlin pour, DepthTimeStepper(**stepper); per update that ran the power iteration: (distrusting, sweeps, ratio, governing,
    converged)."""
    from yade_nsd import scenes
    from yade_nsd.study import time_to_solution as T
    scene = T.grid_scene("pour-5-4", "hm")
    scene.build()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(**stepper))
    trace, updates = [], 0
    for _ in range(steps):
        yade.O.step()
        if ts.updates == updates:
            continue
        updates = ts.updates
        if ts.sweeps == 0:  # the bound set the step: no iteration, the distrust unchanged
            continue
        ratio = (ts.dtSpectral / ts.dtGershgorin) ** 2 if math.isfinite(ts.dtSpectral) else math.inf
        trace.append((ts.distrusting, ts.sweeps, ratio, ts.governing, ts.converged))
    return trace, ts


def returns_of_trust(trace, recovery):
    """Each update where the distrust ended: (sweeps since its jump, its ratio over the last trusted ratio, whether
    the rule allowed it)."""
    out, trusted, since, was = [], None, 0, False
    for distrusting, sweeps, ratio, _, converged in trace:
        if distrusting and not was:
            since = 0  # the jump: counted from its own sweeps on
        if distrusting or was:
            since += sweeps
        if was and not distrusting:
            back = trusted is not None and ratio <= 1.1 * trusted * (1 + 1e-9)
            out.append((since, ratio / trusted if trusted else math.inf, back or since >= recovery))
        if converged and not distrusting:
            trusted = ratio
        was = distrusting
    return out


def test_distrusted_updates_are_governed_by_the_bound_and_stop_at_convergence(yade):
    trace, ts = distrust_trace(yade, 1500)
    distrusted = [t for t in trace if t[0]]
    assert len(distrusted) >= 20, "the pour's new contacts make the ratio jump"
    assert all(t[3].startswith("gershgorin") or t[3].startswith("collision") for t in distrusted)
    assert not any(t[4] for t in distrusted)  # reported unconverged while distrusted
    # some stop before maxSweeps (their iteration converged), and some run all of them
    assert any(2 <= t[1] < ts.maxSweeps for t in distrusted)
    assert any(t[1] == ts.maxSweeps for t in distrusted)


@pytest.mark.parametrize("recovery", [200, 10**6])
def test_trust_comes_back_only_by_the_ratio_or_after_recovery_sweeps(yade, recovery):
    trace, ts = distrust_trace(yade, 1500, recoverySweeps=recovery)
    returns = returns_of_trust(trace, recovery)
    assert returns, "the estimate is trusted again at least once"
    assert all(ok for _, _, ok in returns), returns
    if recovery == 200:
        # the sweeps made while distrusted count: some returns come after 200 of them, with the ratio not back
        assert any(since >= recovery and r > 1.1 for since, r, _ in returns), returns
    else:
        # no sweep count reaches 10^6: every return is one of the ratio (the failing side of the count)
        assert all(r <= 1.1 * (1 + 1e-9) for _, r, _ in returns), returns


def test_a_weighted_bound_sets_longer_steps_within_the_exact_limit(yade):
    """The same pour: where the plain Gershgorin rows would set the step, the bound is weighted by sweeps of |B|
    (docs/physics.md §8). At the updates whose step that weighted bound set, the step stays within the exact limit of
    the state (stability.scene_critical_dt, sampled), while the plain rows' own limit lies below the weighted one by
    more than 5 % at some of them: the weighting is what sets those longer steps."""
    from yade_nsd import scenes, stability
    from yade_nsd.study import time_to_solution as T
    O = yade.O
    T.grid_scene("pour-5-4", "hm").build()
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper())
    updates, weighted, gains, worst = 0, 0, [], 0.0
    for _ in range(1200):
        O.step()
        if ts.updates == updates:
            continue
        updates = ts.updates
        if ts.boundSweeps == 0 or not ts.governing.startswith("gershgorin") or "+growth" in ts.governing:
            continue
        weighted += 1
        gains.append(ts.dtWeighted / ts.dtGershgorin)
        if weighted % 8 == 1:
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
    print(f"{weighted} steps set by the weighted bound; its undamped limit over the plain rows' up to {max(gains):.3f}; "
          f"worst dt/exact {worst:.3f}")
    assert weighted > 20 and all(g >= 1 - 1e-12 for g in gains)
    assert max(gains) > 1.05
    assert 0 < worst <= 1, worst
