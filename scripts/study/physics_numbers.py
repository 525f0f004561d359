# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Recompute every number quoted in docs/physics.md from the project's own functions and scipy.

    PYTHONPATH=py /usr/bin/python3 scripts/study/physics_numbers.py        (numpy/scipy only, no YADE; ~10 s)
"""
import math

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq
from scipy.special import gamma

from yade_nsd import analytic, restitution, stability

R, NU, RHO, G = 0.5e-3, 0.3, 2500.0, 9.81  # the tests' reference material
m = analytic.sphere_mass(R, RHO)

print("§4 Hertz collision-time constant t_c / ((m_r/Kn)^(2/5) v^(-1/5))")
beta_form = 2 * (5 / 4) ** 0.4 * 0.4 * math.sqrt(math.pi) * gamma(0.4) / gamma(0.9)
integral = 2 * (5 / 4) ** 0.4 * quad(lambda u: (1 - u**2.5) ** -0.5, 0, 1)[0]


def hertz_tc(Kn, mr, v):
    """Integrate m_r d'' = -Kn d^(3/2) from d = 0, d' = v until d returns to 0."""
    ended = lambda t, s: s[0] if t > 0 else 1.0
    ended.terminal, ended.direction = True, -1
    T = (mr / Kn) ** 0.4 * v**-0.2
    sol = solve_ivp(lambda t, s: [s[1], -Kn / mr * max(s[0], 0.0) ** 1.5], (0, 10 * T), [0.0, v],
                    method="DOP853", events=ended, rtol=1e-13, atol=1e-25, first_step=1e-8 * T)
    return sol.t_events[0][0] / T


Kn = analytic.sphere_pair_kn(R, 1e7, NU)
print(f"  Beta-function form  {beta_form:.13f}\n  quadrature          {integral:.13f}")
for v in (0.05, 5.0):
    print(f"  ODE, Kn={Kn:.4g}, m_r=m/2, v={v:g}: {hertz_tc(Kn, m / 2, v):.13f}")
print(f"  analytic.HERTZ_TC   {analytic.HERTZ_TC:.13f}")
print(f"  eq. 9 as printed, 2.87 (m_r^2/(R_r Y_r^2 v))^(1/5) = {2.87 / (9 / 16) ** 0.2:.4f} (m_r/Kn)^(2/5) v^(-1/5)"
      f" ({100 * (2.87 / (9 / 16) ** 0.2 / beta_form - 1):+.2f} %); 3.2145 is {100 * (3.2145 / beta_form - 1):+.2f} %")

print("§3 restitution of the clipped law")
print("  target e | eq. 8 alpha | realised e (clipped) | calibrated alpha = restitution.damping_for(e)")
for e in (0.05, 0.1, 0.3, 0.5, 0.7, 0.9):
    a8 = restitution.eq8_alpha(e)
    print(f"  {e:8.2f} | {a8:11.4f} | {restitution.restitution(a8):20.4f} | {restitution.damping_for(e):.4f}")


def unclipped_restitution(alpha):
    ended = lambda t, s: s[0] if t > 0.01 else 1.0
    ended.terminal, ended.direction = True, -1
    f = lambda t, s: [s[1], -(max(s[0], 0) ** 1.5 + alpha * max(s[0], 0) ** 0.25 * s[1])]
    sol = solve_ivp(f, (0, 100), [0.0, 1.0], method="DOP853", events=ended, rtol=1e-13, atol=1e-16)
    return -sol.y_events[0][0][1]


worst = max(abs(unclipped_restitution(restitution.eq8_alpha(e)) - e) for e in (0.05, 0.1, 0.5, 0.9))
print(f"  eq. 8 with the unclipped force (attraction allowed): |e_realised - e| <= {worst:.1e}")

print("§5 Rayleigh speed ratio c_R/c_T")


def rayleigh_exact(nu):
    k2 = (1 - 2 * nu) / (2 * (1 - nu))
    return brentq(lambda x: (2 - x * x) ** 2 - 4 * math.sqrt(1 - x * x) * math.sqrt(1 - k2 * x * x), 0.5, 0.99)


for nu in (0.0, 0.3, 0.5):
    print(f"  nu={nu}: 1.14 fit {(0.862 + 1.14 * nu) / (1 + nu):.4f}, printed 0.114 {(0.862 + 0.114 * nu) / (1 + nu):.4f},"
          f" YADE fit {0.1631 * nu + 0.876605:.4f}, exact root {rayleigh_exact(nu):.4f}")
E = 1e7
print(f"  PWave/T_R at nu=0.3: {analytic.pwave_time(R, E, RHO) / analytic.rayleigh_time(R, E, NU, RHO):.3f}")

print("§6 depth criterion against the exact undamped limit of the settled column, 2/omega_max / sqrt(m/k_N)")
for N in (10, 100, 1000):
    Kn, Knf = analytic.sphere_pair_kn(R, E, NU), analytic.floor_kn(R, E, NU)
    d = analytic.static_column_overlaps(N, m, G, Kn, Knf)
    kn = np.append(np.full(N - 1, Kn), Knf)
    exact = stability.undamped_critical_dt(stability.column_matrices(N, m, 1.5 * kn * np.sqrt(d)))
    depth = math.sqrt(m / (1.5 * Kn ** (2 / 3) * (N * m * G) ** (1 / 3)))
    print(f"  N={N:5d}: {exact / depth:.4f}")

print("§7 crossing: dt_depth/T_R = c(nu) (E/(rho g R N))^(1/6)")
for nu in (0.2, 0.3, 0.4):
    Kn = analytic.sphere_pair_kn(R, E, nu)
    N = 1000
    depth = math.sqrt(m / (1.5 * Kn ** (2 / 3) * (N * m * G) ** (1 / 3)))
    c = depth / analytic.rayleigh_time(R, E, nu, RHO) / (E / (RHO * G * R * N)) ** (1 / 6)
    print(f"  nu={nu}: c = {c:.4f}, N* = {E / (RHO * G * R) * c**6:.0f} at E=1e7 Pa, R=0.5 mm, rho=2500")

print("§9 damped leapfrog: critical_dt / undamped_critical_dt of the settled NSD column (E=1e7 Pa)")
for e in (0.5, 0.1):
    for name, alpha in (("calibrated", restitution.damping_for(e)), ("eq. 8", restitution.eq8_alpha(e))):
        z = alpha / math.sqrt(3)
        row = []
        for N in (10, 100, 1000):
            Kn, Knf = analytic.sphere_pair_kn(R, E, NU), analytic.floor_kn(R, E, NU)
            d = analytic.static_column_overlaps(N, m, G, Kn, Knf)
            kn = np.append(np.full(N - 1, Kn), Knf)
            eta = alpha * np.sqrt(np.append(np.full(N - 1, m / 2), m) * kn)
            mats = stability.column_matrices(N, m, 1.5 * kn * np.sqrt(d), eta * d**0.25)
            row.append(stability.critical_dt(mats) / stability.undamped_critical_dt(mats))
        print(f"  e={e} {name:10s} alpha={alpha:.4f}: N=10/100/1000 " + " ".join(f"{r:.4f}" for r in row)
              + f"; uniform chain sqrt(1+z^2)-z, z=alpha/sqrt(3): {math.sqrt(1 + z * z) - z:.4f}")
