# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A contact that starts or ends within a leapfrog step acts with its force's mean over the step's window
(nsd::stepShare, docs/physics.md §2.1): checked against quadrature, and in a 1-D leapfrog of the dimensionless
NSD collision, which with point forces rebounds faster than en at some onset phases and with the window's mean
never does."""
import math

import numpy as np
import pytest

import _nsd_kernels as K


def window_mean(d, ddot, dt, p, onset):
    """Mean over dt of max(overlap, 0)^p, the overlap d + ddot s moving over the step's window, by quadrature:
    [-dt/2, dt/2], or from the contact's onset to dt/2 for a contact that started within the last step."""
    from scipy.integrate import quad
    lo = -d / ddot if onset else -dt / 2
    f = lambda s: max(d + ddot * s, 0.0) ** p
    edge = -d / ddot  # the overlap's zero: quadrature on either side of it (a singular derivative there)
    a, b = sorted((lo, dt / 2))
    parts = [(a, min(max(edge, a), b)), (min(max(edge, a), b), b)]
    return sum(quad(f, u, w, epsabs=0, epsrel=1e-13, limit=400)[0] for u, w in parts if w > u) / dt


@pytest.mark.parametrize("xi", [0.25, 0.5, 1.0])
@pytest.mark.parametrize("d,ddot", [(0.3e-6, 1e-2), (0.9e-6, 1e-2), (0.2e-6, -1e-2), (-0.3e-6, -1e-2), (0.49e-6, -1e-2)])
def test_step_share_is_the_window_mean(d, ddot, xi):
    dt = 1e-4  # travel per step 1e-6
    onset = ddot > 0
    partial, elastic, damping = K.stepShare(d, ddot, dt, xi, onset)  # an onset is a fresh contact, an end not
    assert partial
    assert elastic == pytest.approx(window_mean(d, ddot, dt, 1.5, onset), rel=1e-9)
    assert damping == pytest.approx(window_mean(d, ddot, dt, xi, onset), rel=1e-9)


@pytest.mark.parametrize("d,ddot", [(1.5e-6, 1e-2), (0.6e-6, -1e-2), (-0.6e-6, -1e-2), (2e-6, 0.0), (-0.1e-6, 1e-2)])
def test_no_share_where_the_contact_covers_the_window_or_none_of_it(d, ddot):
    """Deep in contact (the point force is the midpoint rule), out of reach, or at rest: the point values stand."""
    assert not K.stepShare(d, ddot, 1e-4, 0.25, ddot > 0)[0]


@pytest.mark.parametrize("d,ddot,fresh", [(0.3e-6, 1e-2, False), (0.2e-6, -1e-2, True), (-0.3e-6, -1e-2, True)])
def test_an_onset_only_for_a_fresh_contact_and_an_end_only_for_another(d, ddot, fresh):
    """A contact that acted at the previous step has no onset (counted twice otherwise); one made real at this step
    has no end (a pair that never touched would be pushed apart)."""
    assert not K.stepShare(d, ddot, 1e-4, 0.25, fresh)[0]


def leapfrog_restitution(Pi, n, phase, xi=0.25, window=True):
    """Realised e of x'' = -(x^(3/2) + Pi x^xi x')_+ (the law in units of the impact speed and Kn/m_r) under
    YADE's leapfrog with n steps per elastic collision time, the first overlap at `phase` of a step's travel;
    forces from K.stepForce (window) or from the point formula K.normalForce."""
    dt = 3.21806546 / n
    x, v, touched = -phase * dt, 1.0, False
    for _ in range(100 * n):
        if window:
            F, _, _, _ = K.stepForce(x, v, dt, 1.0, Pi, xi, not touched)
            acts = x > 0 or K.stepShare(x, v, dt, xi, not touched)[0]
        else:
            acts = x > 0
            F = K.normalForce(x, v, 1.0, Pi, xi)[0] if acts else 0.0
        if acts:
            touched = True
            v -= F * dt
        elif touched:
            break
        x += v * dt
    return -v


@pytest.mark.parametrize("e", [0.2, 0.5, 0.8, 1.0])
@pytest.mark.parametrize("n", [7, 10, 14])
def test_no_onset_phase_rebounds_faster_than_en(e, n):
    Pi = K.dampingForRestitution(e, 0.25) if e < 1 else 0.0
    phases = (np.arange(24) + 0.5) / 24
    with_window = [leapfrog_restitution(Pi, n, ph) for ph in phases]
    assert max(with_window) <= e * (1 + 1e-3), max(with_window) / e
    # and with the point forces some phase over-restitutes: the failing side
    point = [leapfrog_restitution(Pi, n, ph, window=False) for ph in phases]
    assert max(point) > e * (1 + 1e-3), max(point) / e


@pytest.mark.parametrize("e", [0.2, 0.5, 1.0])
@pytest.mark.parametrize("gap", [0.0, 1e-12, -1e-12])
def test_a_start_in_touch_does_not_rebound_faster_than_en(e, gap):
    """Bodies starting exactly in touch (a benchmark's set-up): the first overlap is the step's travel, up to
    rounding on either side; it is the contact's onset all the same."""
    Pi = K.dampingForRestitution(e, 0.25) if e < 1 else 0.0
    got = leapfrog_restitution(Pi, 7, gap)
    assert got <= e * (1 + 1e-3)
    # and not an onset counted twice, which loses energy (the lower side: at 7 steps the phases lose at most 0.7 %
    # elastic, 5 % at en = 0.5)
    assert got >= e * (1 - (0.01 if e == 1 else 0.06 if e == 0.5 else 0.2))
    dt = 1e-4  # the first overlap of a start in touch, a rounding above the step's travel: still the onset
    assert K.stepShare(1e-6 * (1 + 1e-9), 1e-2, dt, 0.25, True)[0]


def test_fine_steps_converge_to_the_calibrated_en():
    Pi = K.dampingForRestitution(0.5, 0.25)
    es = [leapfrog_restitution(Pi, 2000, ph) for ph in (0.1, 0.5, 0.9)]
    assert max(abs(e / 0.5 - 1) for e in es) < 2e-3
