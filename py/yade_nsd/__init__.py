# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""yade-nsd: nonlinear spring-dashpot (NSD) contact and depth-aware time steps for YADE.

Modules (each one concept):
  analytic   closed-form formulas of docs/physics.md (Hertz Kn, collision time, Rayleigh/P-wave
             times, static column overlaps), numpy only
  restitution independent (scipy) calibration of the clipped NSD law: e <-> damping
  stability  independent (scipy) exact stability limit of YADE's leapfrog for a linearised scene
  validate   input checks that raise ValueError naming the attribute
  scenes     YADE scene builders (collision, 1-D/2-D columns, 3-D bed) (needs yade imported with the plugin: scripts/yade-nsd)
  measure    measurements on running YADE scenes (binary collisions, settled columns)
  example_rewrite  a YADE example script rewritten (its syntax tree): no GUI, cut at its first run, another
             stepper/law, ending in the probe; example_probe  the capped run and what it records;
             yade_examples  YADE's examples with DepthTimeStepper() against the shipped step (scripts/yade_examples.py)
"""
