# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""yade-nsd: nonlinear spring-dashpot (NSD) contact and depth-aware time steps for YADE.

The library (each module one concept):
  analytic     closed-form formulas of docs/physics.md (Hertz Kn, collision time, Rayleigh/P-wave times,
               static column overlaps), numpy only
  restitution  independent (scipy) calibration of the clipped NSD law: e <-> damping
  stability    independent (scipy) exact stability limit of YADE's leapfrog for a linearised scene
  validate     input checks that raise ValueError naming the attribute
  scenes       YADE scene builders (collision, 1-D/2-D columns, 3-D bed, stepper placement)
  measure      measurements on running YADE scenes (binary collisions, settled columns, kinetic energy)
  verdict      what a run did: stable, energy_gain or unstable (perturbation growth, energy balance, rest)
  policies     time-step policies by name ("depth", "gsts:0.8@100", "pwave:0.3", "fixed:F") installed on a scene
  launcher     scripts/yade-nsd: YADE's launcher without its network servers
The benchmark and study harness behind scripts/study and scripts/measure: yade_nsd.study.
scenes, measure, verdict and policies need yade imported with the plugin (scripts/yade-nsd).
"""
