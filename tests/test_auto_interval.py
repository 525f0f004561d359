"""DepthTimeStepper's check against its last full estimate (NSD laws' StiffnessWatch) and the automatic update
interval (timeStepUpdateInterval = 0): the step never exceeds the exact limit of the linearised leapfrog
(yade_nsd.stability) of the current contacts, and a bed at rest needs far fewer updates than a pour."""
import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)

R = 0.5e-3


def test_interval_0_is_accepted_and_refresh_interval_checked(yade):
    ts = yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0)
    assert ts.timeStepUpdateInterval == 0
    with pytest.raises(ValueError, match="refreshInterval"):
        yade.wrapper.DepthTimeStepper(refreshInterval=0)


def pour_then_rest(yade, steps_pour, steps_rest, samples, friction=0.0):
    """216 spheres poured into a box (lattice spread by 1.3), then at rest; the stepper in automatic mode.
    Returns (updates in the pour, updates in the last steps_rest steps, worst O.dt / exact limit, its CPU share)."""
    from yade_nsd import scenes, stability
    O = yade.O
    scenes.bed_3d(6, 6, radius=R, material=scenes.Material(friction=friction), en=0.5, damping=0.5, spacing=1.3)
    ts = scenes.add_stepper(yade.wrapper.DepthTimeStepper(timeStepUpdateInterval=0))
    worst = 0.0
    every = (steps_pour + 2 * steps_rest) // samples
    counts = []
    for phase, n in (("pour", steps_pour), ("settle", steps_rest), ("rest", steps_rest)):
        u0 = ts.updates
        for k in range(n // every):
            O.run(every, True)
            worst = max(worst, O.dt / stability.scene_critical_dt(O))
        counts.append(ts.updates - u0)
    return counts, worst, ts


def test_auto_interval_pour_then_rest_stays_below_exact_limit_and_rests_with_few_updates(yade):
    (pour, settle, rest), worst, ts = pour_then_rest(yade, 3000, 3000, 30)
    print(f"updates: pour {pour}, settle {settle}, rest {rest}; full {ts.fullUpdates}; worst dt/exact {worst:.3f}")
    assert worst <= 1.0
    assert rest * 10 <= pour
