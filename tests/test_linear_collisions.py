# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Collisions of YADE's linear laws between updates (pkg/nsd/stepper/collision/LinearPairs.*, CollisionOnset.cpp; docs/physics.md
§13). A linear contact is stiff from its first touch: a pair about to collide gets, before it touches, the step
of the contact its Ip2 functor will compute from the two materials, safety x the leapfrog limit on the pair's
effective mass. The scene: a sphere made 100x lighter by hand (as in YADE's examples/timeStepperUsage.py, so that
no a-priori criterion of the materials sees it) shot at a heavy one of the same material. The limit is computed
here from YADE's own contact once it exists (FrictPhys kn; ViscElPhys kn and cn) and from the formulas of its Ip2
functors before."""
import math

import pytest

from helpers import cohesive_pair

R, E, RHO, V0 = 0.01, 1e7, 2600.0, 1.0
LIGHT = 0.01


def shot(yade, law, interval, nCollision=7):
    """The light sphere 2 mm from the heavy one at rest, closing at V0, no gravity; returns the stepper."""
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, DepthTimeStepper, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom,
                              InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                              Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                              Law2_ScGeom_ViscElPhys_Basic, NewtonIntegrator, ViscElMat)
    O = yade.O
    if law == "frict":
        mat = O.materials.append(FrictMat(young=E, poisson=0.3, density=RHO, frictionAngle=0.5))
        ip2, law2 = Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()
    else:
        mat = O.materials.append(ViscElMat(young=E, poisson=0.3, density=RHO, frictionAngle=0.5, en=0.5))
        ip2, law2 = Ip2_ViscElMat_ViscElMat_ViscElPhys(), Law2_ScGeom_ViscElPhys_Basic()
    O.bodies.append([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((2 * R + 2e-3, 0, 0), R, material=mat)])
    light = O.bodies[1].state
    light.mass *= LIGHT
    light.inertia *= LIGHT
    light.vel = (-V0, 0, 0)
    ts = DepthTimeStepper(timeStepUpdateInterval=interval, nCollision=nCollision)
    O.engines = [ForceResetter(), ts, InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [ip2], [law2]), NewtonIntegrator(gravity=(0, 0, 0))]
    O.dt, O.dynDt = 1e-9, True
    return ts


def limit(k, c, mr):
    """The leapfrog's limit of one linear spring-dashpot: the root of dt^2 k/mr + dt c/mr = 4 (docs/physics.md §9)."""
    a, b = k / mr, c / mr
    return (-b + math.sqrt(b * b + 16 * a)) / (2 * a)


def run(yade, ts, steps=400):
    """Through the collision: the largest speed, and the largest O.dt over the steps taken in contact and the
    contact's (kn, cn) as YADE computed them."""
    O = yade.O
    vmax, dts, kc, before = 0.0, [], None, math.nan
    for _ in range(steps):
        if not dts and not (O.interactions.has(0, 1) and O.interactions[0, 1].isReal):
            before = ts.dtCollision  # the criterion's last answer before the touch
        O.step()
        vmax = max(vmax, max(b.state.vel.norm() for b in O.bodies))
        if O.interactions.has(0, 1) and O.interactions[0, 1].isReal:
            p = O.interactions[0, 1].phys
            dts.append(O.dt)
            kc = (p.kn, getattr(p, "cn", 0.0))
        if vmax > 1e3 * V0:
            break
    return vmax, dts, kc, before


def masses(yade):
    m1, m2 = (b.state.mass for b in yade.O.bodies)
    return m1 * m2 / (m1 + m2)


@pytest.mark.parametrize("law", ["frict", "viscel"])
@pytest.mark.parametrize("interval", [10, 0])
def test_light_sphere_shot_at_a_heavy_one_takes_its_contact_step(yade, law, interval):
    ts = shot(yade, law, interval)
    vmax, dts, (k, c), before = run(yade, ts)
    mr = masses(yade)
    lim = limit(k, c, mr)
    if law == "frict":
        assert k == pytest.approx(2 * E * R * E * R / (E * R + E * R), rel=1e-12)  # its Ip2 functor's, as the stepper took it
    # before the touch the criterion had the pair at the smaller of safety x the limit of the contact YADE then made
    # and its duration pi sqrt(mr/k) over nCollision (ViscElPhys's dashpot: YADE's Newton iteration stops within 1 %
    # of en, the stepper's bisection does not)
    tol = 1e-9 if law == "frict" else 5e-3
    want = min(ts.safety * lim, math.pi * math.sqrt(mr / k) / ts.nCollision)
    assert before == pytest.approx(want, rel=tol), (before, want, lim)
    # in contact the stability limit holds; the step grows from there by at most maxGrowth per update
    assert dts and max(dts) <= ts.safety * lim * (1 + tol), (max(dts), lim)
    # at omega dt = pi / 7 a collision starting and ending between steps rebounds within a few per cent of its own
    # speed at every onset phase (a leapfrog on a one-sided linear spring; at the stability limit up to 2.24 x)
    assert vmax <= 1.05 * V0, vmax


@pytest.mark.parametrize("law", ["frict", "viscel"])
def test_without_the_criterion_the_contact_step_is_far_above_its_limit(yade, law):
    """nCollision = 0 (the criterion off, as linear pairs had it before): the step the lattice's a-priori criteria
    give is far above the light sphere's contact, which explodes before the next update."""
    ts = shot(yade, law, 10, nCollision=0)
    vmax, dts, kc, _ = run(yade, ts)
    k, c = kc
    assert max(dts) > 5 * limit(k, c, masses(yade))
    assert vmax > 10 * V0, vmax


def flat_shot(yade, target, mover):
    """The light sphere and a fixed (not dynamic) box or facet 2 mm apart, closing at V0 along x: the sphere moving
    (mover "sphere") or the box/facet moved by its velocity (as an engine moves a triaxial box's wall); the linear
    law, no gravity. Returns the stepper."""
    from yade import utils
    from yade.wrapper import (Bo1_Box_Aabb, Bo1_Facet_Aabb, Bo1_Sphere_Aabb, DepthTimeStepper, ForceResetter, FrictMat,
                              Ig2_Box_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                              Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator)
    O = yade.O
    mat = O.materials.append(FrictMat(young=E, poisson=0.3, density=RHO, frictionAngle=0.5))
    gap = 2e-3
    if target == "box":
        flat = utils.box((-0.5 * R, 0, 0), (0.5 * R, 2 * R, 2 * R), fixed=True, material=mat)  # its face at x = 0
    else:  # a facet in the plane x = 0, its nearest point to the sphere inside an edge's region
        flat = utils.facet([(0, -2 * R, -2 * R), (0, 2 * R, -2 * R), (0, 0, 3 * R)], fixed=True, material=mat)
    O.bodies.append([flat, utils.sphere((R + gap, 0.3 * R, 0.2 * R), R, material=mat)])
    light = O.bodies[1].state
    light.mass *= LIGHT
    light.inertia *= LIGHT
    (light if mover == "sphere" else O.bodies[0].state).vel = (-V0, 0, 0) if mover == "sphere" else (V0, 0, 0)
    ts = DepthTimeStepper(timeStepUpdateInterval=10)
    O.engines = [ForceResetter(), ts, InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb(), Bo1_Facet_Aabb()]),
                 InteractionLoop([Ig2_Box_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]), NewtonIntegrator(gravity=(0, 0, 0))]
    O.dt, O.dynDt = 1e-9, True
    return ts


@pytest.mark.parametrize("target", ["box", "facet"])
@pytest.mark.parametrize("mover", ["sphere", "target"])
def test_a_sphere_about_to_touch_a_box_or_facet_takes_its_contact_step(yade, target, mover):
    """The pair's gap is read from the nearest point of the box or facet and closes at the relative speed there:
    before the touch the step is the contact's (the smaller of safety x its stability limit on the sphere's mass and
    its duration over nCollision), with YADE's own contact's kn once it exists (the box's refR the sphere's
    radius, the facet's twice it)."""
    O = yade.O
    ts = flat_shot(yade, target, mover)
    vmax, dts, (k, c), before = run(yade, ts)
    mr = O.bodies[1].state.mass  # (the box or facet is immovable)
    factor = 1.0 if target == "box" else 2.0
    assert k == pytest.approx(2 * E * factor * R * E * R / (E * factor * R + E * R), rel=1e-12)
    want = min(ts.safety * limit(k, c, mr), math.pi * math.sqrt(mr / k) / ts.nCollision)
    assert before == pytest.approx(want, rel=1e-9), (before, want)
    assert dts and max(dts) <= ts.safety * limit(k, c, mr) * (1 + 1e-9)


@pytest.mark.parametrize("driver", ["TranslationEngine", "PyRunner"])
def test_a_box_an_engine_will_move_is_foreseen_at_the_first_update(yade, driver):
    """The box at rest 0.5 mm from the light sphere; an engine after the stepper sets its velocity V0 towards it
    from the first step on. A TranslationEngine's velocity is read at the first update, before it has run: the
    first step is already within the contact's stability limit, and the light sphere leaves at about 2 V0 (an
    elastic rebound off a wall moving at V0). A PyRunner setting the same velocity is not read (the failing side):
    the first step is the materials' a-priori one, the box moves past the gap in it, and the sphere is shot off."""
    import builtins
    from yade.wrapper import PyRunner, TranslationEngine
    O = yade.O
    ts = flat_shot(yade, "box", "sphere")
    O.bodies[1].state.pos = (R + 0.5e-3, 0.3 * R, 0.2 * R)
    O.bodies[1].state.vel = (0, 0, 0)
    if driver == "TranslationEngine":
        engine = TranslationEngine(ids=[0], velocity=V0, translationAxis=(1, 0, 0))
    else:
        builtins._nsd_push_box = lambda: setattr(O.bodies[0].state, "vel", (V0, 0, 0))
        engine = PyRunner(command="_nsd_push_box()", iterPeriod=1)
    O.engines = O.engines[:-1] + [engine] + O.engines[-1:]
    O.bodies[0].state.vel = (0, 0, 0)
    mr = O.bodies[1].state.mass
    k = 2 * E * R * E * R / (E * R + E * R)  # Ip2_FrictMat_FrictMat_FrictPhys's, the box's refR the sphere's radius
    lim = limit(k, 0.0, mr)
    O.step()
    first = O.dt
    vmax = 0.0
    for _ in range(3000):
        O.step()
        vmax = max(vmax, O.bodies[1].state.vel.norm())
    if driver == "TranslationEngine":
        assert first <= ts.safety * lim * (1 + 1e-9), (first, lim)
        assert vmax <= 1.05 * 2 * V0, vmax
    else:
        assert first > 5 * lim, (first, lim)
        assert vmax > 3 * V0, vmax


GROW = 1e-3  # the light sphere's radius grows by this share per step (as TriaxialStressController's internalCompaction)


@pytest.mark.parametrize("law", ["frict", "viscel"])
@pytest.mark.parametrize("interval", [10, 0])
def test_a_contact_made_by_a_growing_radius_takes_its_contact_step(yade, law, interval):
    """The light sphere at rest 2 mm from the heavy one, its radius grown by GROW per step until it has pushed
    into it: the gap closes by the growth alone (no speed), at a rate the criterion reads from the radius's
    change since the last update. Before the touch the step falls to the contact's stability limit, which the
    a-priori step of the materials is far above (the failing side: the step the stepper took at the start)."""
    from yade import O
    ts = shot(yade, law, interval)
    O.bodies[1].state.vel = (0, 0, 0)
    dts, first, kc = [], None, None
    for _ in range(600):
        O.bodies[1].shape.radius *= 1 + GROW
        O.step()
        first = first or O.dt
        if O.interactions.has(0, 1) and O.interactions[0, 1].isReal:
            p = O.interactions[0, 1].phys
            dts.append(O.dt)
            kc = kc or (p.kn, getattr(p, "cn", 0.0))
            if len(dts) >= 50:
                break
    assert kc, "the growth never closed the gap"
    k, c = kc
    lim = limit(k, c, masses(yade))
    tol = 1e-9 if law == "frict" else 5e-3  # (ViscElPhys: YADE's own iteration for its dashpot stops within 1 %)
    assert first > 5 * lim, (first, lim)
    assert max(dts) <= ts.safety * lim * (1 + tol), (max(dts), lim)


def test_a_law_the_criterion_cannot_predict_is_named_at_the_first_step(yade):
    ts = cohesive_pair(yade, R, 3 * R)
    O.step()
    assert ts.unprotectedLaws == "Ip2_CohFrictMat_CohFrictMat_CohFrictPhys"


@pytest.mark.parametrize("law,kw,name", [("frict", dict(young=-1e7), "young"), ("frict", dict(poisson=-0.2), "poisson"),
                                         ("nsd", dict(poisson=0.7), "poisson"), ("viscel", dict(en=1.5), "en"),
                                         ("viscel", dict(tc=-1e-3, en=0.5, et=0.5), "tc")])
def test_bad_material_raises_at_the_first_step_not_at_the_first_contact(yade, law, kw, name):
    """A sphere of a bad material far from everything (its first contact would come much later): the stepper
    refuses it at the first step of O.run, naming the attribute, before anything moves."""
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, DepthTimeStepper, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom,
                              InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                              Ip2_FrictMat_FrictMat_NSDPhys, Ip2_ViscElMat_ViscElMat_ViscElPhys,
                              Law2_ScGeom_FrictPhys_CundallStrack, Law2_ScGeom_NSDPhys_NSD, Law2_ScGeom_ViscElPhys_Basic,
                              NewtonIntegrator, ViscElMat)
    O = yade.O
    if law == "viscel":
        good, bad = ViscElMat(young=E, density=RHO, en=0.5), ViscElMat(young=E, density=RHO, **kw)
        ip2, law2 = Ip2_ViscElMat_ViscElMat_ViscElPhys(), Law2_ScGeom_ViscElPhys_Basic()
    else:
        good, bad = FrictMat(young=E, density=RHO), FrictMat(**dict(dict(young=E, density=RHO), **kw))
        ip2, law2 = ((Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()) if law == "frict"
                     else (Ip2_FrictMat_FrictMat_NSDPhys(), Law2_ScGeom_NSDPhys_NSD()))
    O.materials.append([good, bad])
    O.bodies.append([utils.sphere((0, 0, 0), R, material=good), utils.sphere((100 * R, 0, 0), R, material=bad)])
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]), InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [ip2], [law2]),
                 DepthTimeStepper(), NewtonIntegrator(gravity=(0, 0, -9.81))]
    O.dt = 1e-6
    with pytest.raises(RuntimeError, match=name):
        O.run(100, True)
    assert O.iter <= 1


def gas(yade, seed, law):
    """Spheres of three materials and radii 2-8 mm in a box of walls under gravity, some made 100x lighter by hand:
    six pairs about to collide, the others at up to 3 m/s. Linear pairs bind from lapsing bounds (even seeds) and
    from pairs (odd ones: a long sweep length)."""
    import random
    from yade import utils
    from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, DepthTimeStepper, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                              Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_FrictPhys_CundallStrack, Law2_ScGeom_ViscElPhys_Basic,
                              NewtonIntegrator, ViscElMat)
    rnd = random.Random(seed)
    O = yade.O
    O.reset()
    if law == "frict":
        mats = [FrictMat(young=y, density=RHO) for y in (1e7, 5e7, 2e6)]
        ip2, law2 = Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()
    else:
        mats = [ViscElMat(young=1e7, density=RHO, en=0.5), ViscElMat(young=5e7, density=RHO, en=0.5), ViscElMat(young=2e6, density=RHO, en=0.5)]
        ip2, law2 = Ip2_ViscElMat_ViscElMat_ViscElPhys(), Law2_ScGeom_ViscElPhys_Basic()
    O.materials.append(mats)
    L = 0.1
    O.bodies.append([utils.wall(0, axis=a, sense=1, material=mats[a]) for a in range(3)] + [utils.wall(L, axis=0, sense=-1, material=mats[0])])
    placed = []

    def free(p, r):
        return all(r <= c <= L - r for c in p) and all(sum((a - b) ** 2 for a, b in zip(p, q)) > (1.01 * (r + s)) ** 2 for q, s in placed)

    while len(placed) < 12:  # pairs about to collide, one of each light
        r1, r2 = rnd.uniform(2e-3, 8e-3), rnd.uniform(2e-3, 8e-3)
        d = [rnd.gauss(0, 1) for _ in range(3)]
        d = [x / math.sqrt(sum(y * y for y in d)) for x in d]
        p1 = tuple(rnd.uniform(0.01, L - 0.01) for _ in range(3))
        p2 = tuple(a + (r1 + r2 + rnd.uniform(0.5e-3, 3e-3)) * b for a, b in zip(p1, d))
        if free(p1, r1) and free(p2, r2):
            for p, r, sign, light in ((p1, r1, 1, True), (p2, r2, -1, False)):
                placed.append((p, r))
                b = utils.sphere(p, r, material=rnd.choice(mats))
                if light:
                    b.state.mass *= 0.01
                b.state.vel = tuple(sign * 0.5 * x for x in d)
                O.bodies.append(b)
    while len(placed) < 40:
        r = rnd.uniform(2e-3, 8e-3)
        p = tuple(rnd.uniform(r, L - r) for _ in range(3))
        if all(sum((a - b) ** 2 for a, b in zip(p, q)) > (1.01 * (r + s)) ** 2 for q, s in placed):
            placed.append((p, r))
            b = utils.sphere(p, r, material=rnd.choice(mats))
            if rnd.random() < 0.3:
                b.state.mass *= 0.01
            b.state.vel = tuple(rnd.uniform(-3, 3) for _ in range(3))
            O.bodies.append(b)
    ts = DepthTimeStepper(timeStepUpdateInterval=1)  # (the step grows to the pairs' limits within the run)
    O.engines = [ForceResetter(), ts, InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [ip2], [law2]), NewtonIntegrator(gravity=(0, 0, -9.81))]
    if seed % 2:  # a sweep length that keeps fast spheres covered: their potential pairs bind
        O.engines[2].verletDist = 0.01
    O.dt, O.dynDt = 1e-9, True
    O.saveTmp("gas")
    return ts


@pytest.mark.parametrize("law", ["frict", "viscel"])
def test_linear_skips_never_drop_the_binding_pair(yade, law):
    """The per-body bounds against each material's worst partner against the full scan (collisionReference):
    the same steps, and the same binding pair."""
    O = yade.O
    sources = set()
    for seed in range(2):
        gas(yade, seed, law)
        runs = []
        for reference in (True, False):
            O.loadTmp("gas")
            ts = O.engines[1]
            ts.collisionReference = reference
            out = []
            for _ in range(300):
                O.step()
                binding = ts.governing == "collision"  # (what is found above the step may differ)
                out.append((O.dt, ts.governing, (ts.collisionSource, tuple(ts.collisionPair)) if binding else None))
            runs.append(out)
        diff = [(i, a, b) for i, (a, b) in enumerate(zip(*runs)) if a != b]
        assert not diff, (seed, diff[:3])
        sources |= {r[2][0] for r in runs[0] if r[2]}
    assert {"pair", "unseen"} <= sources, sources


@pytest.mark.parametrize("given", ["young", "tc"])
def test_a_material_pair_its_matchmakers_do_not_know_is_no_collision_to_resolve(yade, given):
    """ViscElPhys MatchMakers that know the shot-shot and shot-steel pairs only (as YADE scripts write them for a
    steel floor that never touches itself), the materials given by young and en or by tc, en and et: the criterion
    reads every pair of the scene's materials for its bound and must not raise for steel-steel (the Ip2 would, for
    a contact that cannot happen); the shot-steel pair keeps its contact step (young and en: the limit of YADE's
    own contact)."""
    from yade import utils
    from yade.wrapper import (Bo1_Facet_Aabb, Bo1_Sphere_Aabb, DepthTimeStepper, ForceResetter, Ig2_Facet_Sphere_ScGeom,
                              Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                              Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic, MatchMaker,
                              NewtonIntegrator, ViscElMat)
    O = yade.O
    kw = dict(young=E, en=0.5) if given == "young" else dict(tc=1e-3, en=0.5, et=0.5)
    shots = O.materials.append(ViscElMat(poisson=0.3, density=RHO, frictionAngle=0.5, **kw))
    steel = O.materials.append(ViscElMat(poisson=0.3, density=RHO, frictionAngle=0.5, **kw))
    floor = [utils.facet([(0, -2 * R, -2 * R), (0, 2 * R, -2 * R), (0, 0, 3 * R)], fixed=True, material=steel),
             utils.facet([(-5 * R, -2 * R, -2 * R), (-5 * R, 2 * R, -2 * R), (-5 * R, 0, 3 * R)], fixed=True, material=steel)]
    O.bodies.append(floor + [utils.sphere((R + 2e-3, 0.3 * R, 0.2 * R), R, material=shots)])
    ball = O.bodies[2].state
    ball.mass *= LIGHT
    ball.inertia *= LIGHT
    ball.vel = (-V0, 0, 0)
    ts = DepthTimeStepper(timeStepUpdateInterval=10)
    pairs = lambda v: MatchMaker(matches=((shots, shots, v), (steel, shots, v)))
    ip2 = (Ip2_ViscElMat_ViscElMat_ViscElPhys(en=pairs(0.4)) if given == "young"
           else Ip2_ViscElMat_ViscElMat_ViscElPhys(tc=pairs(1e-3), en=pairs(0.4), et=pairs(0.4)))
    O.engines = [ForceResetter(), ts, InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [ip2],
                                 [Law2_ScGeom_ViscElPhys_Basic()]), NewtonIntegrator(gravity=(0, 0, 0))]
    O.dt, O.dynDt = 1e-9, True
    before, kc, dts = math.nan, None, []
    for _ in range(400):
        touching = O.interactions.has(0, 2) and O.interactions[0, 2].isReal
        if not touching and kc is None:
            before = ts.dtCollision
        O.step()
        if O.interactions.has(0, 2) and O.interactions[0, 2].isReal:
            kc = (O.interactions[0, 2].phys.kn, O.interactions[0, 2].phys.cn)
            dts.append(O.dt)
    assert kc is not None and ball.vel[0] > 0  # it hit the facet and rebounded
    k, c = kc
    mr = ball.mass
    assert max(dts) <= ts.safety * limit(k, c, mr) * (1 + 5e-3)  # in contact, within its limit
    if given == "young":
        want = min(ts.safety * limit(k, c, mr), math.pi * math.sqrt(mr / k) / ts.nCollision)
        assert before == pytest.approx(want, rel=5e-3), (before, want)  # (YADE's en iteration stops within 1 %)
