# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Closed-form formulas of docs/physics.md (§1 Kn, §4 collision time, §5 Rayleigh, §6 column). SI units throughout."""
import math

import numpy as np

# eq. 9 in the (m_r/Kn)^(2/5) v^(-1/5) form, exact: 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) (docs/physics.md §4;
# eq. 9 prints 2.87 (m_r^2/(R_r Y_r^2 v))^(1/5), +0.06 %; the rounded 3.2145 is -0.11 %)
HERTZ_TC = 3.2180654597190


def effective_modulus(E1, nu1, E2=None, nu2=None):
    """Y_r = 1/((1-nu1^2)/E1 + (1-nu2^2)/E2); E2=inf gives a rigid partner."""
    E2 = E1 if E2 is None else E2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1 - nu1**2) / E1 + (0.0 if math.isinf(E2) else (1 - nu2**2) / E2))


def effective_radius(R1, R2=None):
    """R_r = R1*R2/(R1+R2); R2=inf (flat wall) gives R1."""
    R2 = R1 if R2 is None else R2
    return R1 if math.isinf(R2) else R1 * R2 / (R1 + R2)


def effective_mass(m1, m2=None):
    """m_r; m2=inf (immovable partner) gives m1."""
    m2 = m1 if m2 is None else m2
    return m1 if math.isinf(m2) else m1 * m2 / (m1 + m2)


def hertz_kn(Yr, Rr):
    """Kn = 4/3 Y_r sqrt(R_r) (eq. 7)."""
    return 4.0 / 3.0 * Yr * math.sqrt(Rr)


def sphere_pair_kn(R, E, nu):
    """Kn of two equal spheres of one material: R_r = R/2, Y_r = E/(2(1-nu^2))."""
    return hertz_kn(effective_modulus(E, nu), R / 2)


def floor_kn(R, E, nu, E_floor=None, nu_floor=None):
    """Kn of a sphere on a flat floor (R_r = R) of its own material unless E_floor/nu_floor are given."""
    return hertz_kn(effective_modulus(E, nu, E_floor, nu_floor), R)


def sphere_mass(R, rho):
    return 4.0 / 3.0 * math.pi * R**3 * rho


def collision_time(Kn, mr, v):
    """Elastic Hertz collision time, eq. 9 (docs/physics.md §4): 3.2181 (m_r/Kn)^(2/5) v^(-1/5)."""
    return HERTZ_TC * (mr / Kn) ** 0.4 * v ** -0.2


def tangent_stiffness(Kn, d):
    """dF/dd = 1.5 Kn sqrt(d)."""
    return 1.5 * Kn * np.sqrt(d)


def rayleigh_time(R, E, nu, rho):
    """T_R = pi R / c_R (eq. 11, docs/physics.md §5) with Achenbach's c_R = (0.862+1.14 nu)/(1+nu) sqrt(G/rho).

    The paper's eq. 12 prints 0.114 nu: a typo (that form decreases with nu, against the paper's own
    0.955 c_T at nu = 0.5); 1.14 agrees with YADE's RayleighWaveTimeStep fit within 0.1 %."""
    G = E / (2 * (1 + nu))
    return math.pi * R / ((0.862 + 1.14 * nu) / (1 + nu) * math.sqrt(G / rho))


def pwave_time(R, E, rho):
    """YADE's utils.PWaveTimeStep for one sphere: R sqrt(rho/E)."""
    return R * math.sqrt(rho / E)


def static_column_overlaps(N, m, g, Kn, Kn_floor):
    """Static overlaps of a 1-D column of N equal spheres on a floor, particle 1 on top.

    Returns an array d of length N: d[i-1] is the overlap of the contact below particle i,
    (i m g / Kn)^(2/3), the last one (the floor contact) with the floor's Kn."""
    i = np.arange(1, N + 1, dtype=float)
    k = np.full(N, float(Kn))
    k[-1] = Kn_floor
    return (i * m * g / k) ** (2.0 / 3.0)


def depth_time(N, R, E, nu, rho, g):
    """Gravity-depth criterion (Huang, Nydal & Yao 2014; physics.md sec. 6) of a 1-D column of N equal
    spheres: sqrt(m / k_N) with k_N = 1.5 Kn^(2/3) (N m g)^(1/3), the tangent stiffness of the contact
    that carries the weight of N spheres (sphere-sphere Kn)."""
    m = sphere_mass(R, rho)
    Kn = sphere_pair_kn(R, E, nu)
    return math.sqrt(m / (1.5 * Kn ** (2.0 / 3.0) * (N * m * g) ** (1.0 / 3.0)))


def depth_rayleigh_crossing(R, E, nu, rho, g):
    """N*(E): the column depth at which depth_time equals rayleigh_time (depth_time / T_R ~ N^(-1/6),
    so N* = N_ref (depth_time(N_ref) / T_R)^6 for any N_ref); beyond it the depth criterion governs."""
    return (depth_time(1.0, R, E, nu, rho, g) / rayleigh_time(R, E, nu, rho)) ** 6
