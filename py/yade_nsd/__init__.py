"""yade-nsd: nonlinear spring-dashpot (NSD) contact and depth-aware time steps for YADE.

Modules (each one concept):
  analytic   closed-form formulas of shared/physics.md (Hertz Kn, collision time, Rayleigh/P-wave
             times, static column overlaps), numpy only
  restitution independent (scipy) calibration of the clipped NSD law: e <-> damping
  validate   input checks that raise ValueError naming the attribute
  scenes     YADE scene builders (needs yade imported with the plugin: scripts/yade-nsd)
  measure    measurements on running YADE scenes (binary collisions, settled columns)
"""
