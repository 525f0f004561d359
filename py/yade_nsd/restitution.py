# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Independent (scipy) reference for the restitution of the clipped NSD law.

Dimensionless collision x'' = -x^(3/2) - Pi x^xi x', x(0)=0, x'(0)=1; the contact ends when the
clipped force x^(3/2) + Pi x^xi x' reaches 0 (or x returns to 0); e = -x' there (the motion is free
after). Pi = alpha (m_r/Kn)^((4xi-1)/10) v^((4xi-1)/5), eta = alpha sqrt(m_r Kn) (docs/physics.md §3).
"""
import math

from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _end_of_contact(Pi, xi):
    def rhs(t, s):
        x, v = s
        if x <= 0:
            return [v, 0.0]
        return [v, -max(0.0, x**1.5 + Pi * x**xi * v)]

    def ended(t, s):
        x, v = s
        if v >= 0:
            return 1.0
        return x**1.5 + Pi * x**xi * v if x > 0 else x

    ended.terminal = True
    ended.direction = -1
    sol = solve_ivp(rhs, (0.0, 1e3), [0.0, 1.0], method="DOP853", events=ended, rtol=1e-11, atol=1e-13)
    if not sol.t_events[0].size:
        raise RuntimeError("collision did not end")
    return sol.t_events[0][0], -sol.y_events[0][0][1]


def restitution(Pi, xi=0.25):
    """Realised restitution of the clipped law for dimensionless damping Pi."""
    return _end_of_contact(Pi, xi)[1]


def damping_for(e, xi=0.25):
    """Dimensionless damping Pi that realises restitution e (brentq on restitution(Pi) - e)."""
    if not 0 < e <= 1:
        raise ValueError(f"en must be in (0, 1], got {e}")
    if e == 1:
        return 0.0
    hi = 1.0
    while restitution(hi, xi) > e:
        hi *= 2
    return brentq(lambda p: restitution(p, xi) - e, 0.0, hi, xtol=1e-12, rtol=1e-12)


def eta_from(Pi, xi, Kn, mr, vRef):
    """Dimensional eta = alpha sqrt(m_r Kn) from Pi, at impact speed vRef (unused for xi = 1/4)."""
    p = 4 * xi - 1
    return Pi / ((mr / Kn) ** (p / 10) * vRef ** (p / 5)) * math.sqrt(mr * Kn)


def eq8_alpha(e):
    """alpha of the paper's eq. 8 (exact only for the unclipped force)."""
    L = -math.log(e)
    return math.sqrt(5.0) * L / math.sqrt(math.pi**2 + L**2)

