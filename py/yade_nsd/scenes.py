"""YADE scene builders for the NSD law (run inside scripts/yade-nsd, or python with the plugin loaded).

Convention: a floor is a YADE Wall seen through Ig2_Wall_Sphere_ScGeom(hertzian=True), i.e. a flat
surface (R_r = R), with its own material (by default the particles' one: Y_r = E/(2(1-nu^2))).
"""
import math

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, FrictMat, ForceResetter, Ig2_Sphere_Sphere_ScGeom,
                          Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD, NewtonIntegrator)

from . import analytic, validate


class Material:
    """Particle material: young [Pa], poisson, density [kg/m^3], friction angle [rad]."""

    def __init__(self, young=1e7, poisson=0.3, density=2500.0, friction=0.0):
        validate.material(young, poisson, density)
        self.young, self.poisson, self.density, self.friction = float(young), float(poisson), float(density), float(friction)

    def frictmat(self, label=None, young=None):
        return FrictMat(young=self.young if young is None else young, poisson=self.poisson, density=self.density,
                        frictionAngle=self.friction, label=label or "")


def nsd_functors(en=1.0, xi=0.25, vRef=1.0):
    """Ip2 + Law2 pair of the NSD law (validated arguments)."""
    validate.nsd_parameters(en, xi)
    validate.positive("vRef", vRef)
    return Ip2_FrictMat_FrictMat_NSDPhys(en=en, xi=xi, vRef=vRef), Law2_ScGeom_NSDPhys_NSD()


def engines(ip2, law2, gravity=(0, 0, -9.81), damping=0.0):
    """The standard DEM loop for spheres and walls with the given physics/law functors."""
    return [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(hertzian=True)], [ip2], [law2]),
        NewtonIntegrator(gravity=gravity, damping=damping, label="newton"),
    ]


def column_1d(N, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, floor_young=None, g=9.81,
              damping=0.0, dt=None, law=None):
    """Reset O and build a vertical column of N equal spheres on a floor (1-D: x, y and rotations blocked).

    Spheres start just touching (no overlap) and settle under gravity g (along -z). floor_young=None gives
    the floor the particles' material. damping is NewtonIntegrator's (numerical) damping, for settling only.
    law: (ip2, law2) pair to use instead of NSD (e.g. YADE's Hertz-Mindlin). dt defaults to 0.1 of the
    Rayleigh time. Returns the list of sphere ids, bottom first."""
    N = int(N)
    if N < 1:
        raise ValueError(f"N must be >= 1, got {N}")
    validate.positive("radius", radius)
    material = material or Material()
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    fmat = O.materials.append(material.frictmat("floor", young=floor_young)) if floor_young is not None else mat
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=fmat))
    ids = []
    for k in range(N):
        b = utils.sphere((0, 0, radius * (2 * k + 1)), radius, material=mat)
        b.state.blockedDOFs = "xyXYZ"
        ids.append(O.bodies.append(b))
    ip2, law2 = law if law is not None else nsd_functors(en, xi, vRef)
    O.engines = engines(ip2, law2, gravity=(0, 0, -g), damping=damping)
    O.dt = dt if dt is not None else 0.1 * analytic.rayleigh_time(radius, material.young, material.poisson, material.density)
    return ids


def binary_collision(v, radius=0.5e-3, material=None, en=0.5, xi=0.25, vRef=1.0, dt_fraction=1 / 2000.0, law=None):
    """Reset O and set two equal free spheres approaching head-on at relative speed v (no gravity).

    O.dt = dt_fraction times the elastic collision time of eq. 9. Returns the two ids."""
    validate.positive("v", v)
    validate.positive("radius", radius)
    material = material or Material()
    O.reset()
    mat = O.materials.append(material.frictmat("particles"))
    a = utils.sphere((0, 0, 0), radius, material=mat)
    b = utils.sphere((2 * radius * (1 + 1e-6), 0, 0), radius, material=mat)
    a.state.vel, b.state.vel = (0.5 * v, 0, 0), (-0.5 * v, 0, 0)
    ids = O.bodies.append([a, b])
    ip2, law2 = law if law is not None else nsd_functors(en, xi, vRef)
    O.engines = engines(ip2, law2, gravity=(0, 0, 0))
    m = a.state.mass
    Kn = analytic.hertz_kn(analytic.effective_modulus(material.young, material.poisson), radius / 2)
    O.dt = dt_fraction * analytic.collision_time(Kn, m / 2, v)
    return ids
