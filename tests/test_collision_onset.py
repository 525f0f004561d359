# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The collision criterion's skips (pkg/nsd/stepper/collision/CollisionOnset.cpp): per-body bounds decide which
bodies and pairs can set the step at all, and only those are evaluated. The criterion is a minimum over pairs: a
skip must never drop the pair that binds. Checked against the full scan of every sphere and potential pair
(DepthTimeStepper.collisionReference) on random scenes built so that collisions often bind, from pairs and from
spheres whose collider bound lapses: the same steps, bit for bit, and the same binding pair and attributes.
"""
import math
import random
import re

import pytest


def random_scene(seed, gravity, tolerance, interval, n=60, pairs=8, flats=False):
    """Spheres of two materials and radii 0.4-1.2 mm in a box of walls, most at a few mm/s (near the speed of a
    load fluctuation, CollisionSteps), some at 0.05-3 m/s, and `pairs` pairs (and as many spheres over the floor)
    a few micrometres apart closing at 0.01-3 m/s. Odd seeds give the collider a sweep length large enough that
    fast spheres stay covered (their potential pairs bind), even ones its default (their lapsing bounds bind).
    flats: the floor two facets tilted along x (one of them rising and turning), and a box in the middle with
    `pairs` spheres closing on its faces."""
    from yade import O, utils
    from yade.wrapper import Bo1_Box_Aabb, Bo1_Facet_Aabb, DepthTimeStepper, Ig2_Box_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom
    from yade.wrapper import InsertionSortCollider, InteractionLoop
    from yade_nsd import scenes
    rnd = random.Random(seed)
    O.reset()
    soft = O.materials.append(scenes.Material(young=5e7, poisson=0.3, density=2500.0).frictmat("soft"))
    hard = O.materials.append(scenes.Material(young=4e8, poisson=0.25, density=7800.0).frictmat("hard"))
    L = 0.012
    tilt = 0.1 if flats else 0.0  # the floor z = tilt x
    box = ((L / 2, L / 2, L / 2), (1.5e-3, 1e-3, 2e-3))  # centre, half-extents
    if flats:
        corners = [(x, y, tilt * x) for x, y in ((0, 0), (L, 0), (L, L), (0, L))]
        floor = [utils.facet((corners[0], corners[1], corners[2]), material=soft),
                 utils.facet((corners[0], corners[2], corners[3]), material=hard)]
        floor[1].state.vel, floor[1].state.angVel = (0, 0, 0.02), (0.5, -0.3, 2.0)
        O.bodies.append(floor + [utils.box(box[0], box[1], material=hard, fixed=True)])
    else:
        O.bodies.append(utils.wall(0, axis=2, sense=1, material=soft))
    O.bodies.append([utils.wall(0, axis=0, sense=1, material=hard), utils.wall(L, axis=0, sense=-1, material=soft)])
    placed = []

    def free(p, r):
        # a little overlap allowed: some real contacts (loading ones too)
        clear = not flats or any(abs(p[k] - box[0][k]) > box[1][k] + r for k in range(3))
        return (clear and all(r <= c < L - r for c in p[:2]) and tilt * p[0] + r <= p[2] < L - r
                and all(math.dist(p, q) > 0.98 * (r + s) for q, s in placed))

    def add(p, r, v):
        placed.append((p, r))
        b = utils.sphere(p, r, material=hard if rnd.random() < 0.3 else soft)
        b.state.vel = v
        O.bodies.append(b)

    def direction():
        d = [rnd.gauss(0, 1) for _ in range(3)]
        norm = math.sqrt(sum(x * x for x in d))
        return [x / norm for x in d]

    while len(placed) < 2 * pairs:  # pairs about to collide
        r1, r2, d, u = rnd.uniform(0.4e-3, 1.2e-3), rnd.uniform(0.4e-3, 1.2e-3), direction(), rnd.choice((0.01, 0.2, 1.0, 3.0))
        p1 = [rnd.uniform(2e-3, L - 2e-3) for _ in range(3)]
        p2 = [a + (r1 + r2 + rnd.uniform(0, 20e-6)) * b for a, b in zip(p1, d)]
        if free(p1, r1) and free(p2, r2) and math.dist(p1, p2) > r1 + r2:
            add(p1, r1, tuple(0.5 * u * x for x in d))
            add(p2, r2, tuple(-0.5 * u * x for x in d))
    for _ in range(pairs):  # spheres about to hit the floor
        r = rnd.uniform(0.4e-3, 1.2e-3)
        x = rnd.uniform(r, L - r)
        p = (x, rnd.uniform(r, L - r), tilt * x + r * math.hypot(1, tilt) + rnd.uniform(0, 20e-6))
        if free(p, r):
            add(p, r, (0, 0, -rnd.choice((0.01, 0.2, 1.0, 3.0))))
    if flats:
        for _ in range(pairs):  # spheres about to hit a face of the box
            r, k, side = rnd.uniform(0.4e-3, 1.2e-3), rnd.randrange(3), rnd.choice((-1, 1))
            p = [c + rnd.uniform(-e, e) for c, e in zip(*box)]
            p[k] = box[0][k] + side * (box[1][k] + r + rnd.uniform(0, 20e-6))
            if free(p, r):
                add(tuple(p), r, tuple(-side * rnd.choice((1.0, 3.0, 10.0)) * (j == k) for j in range(3)))
    while len(placed) < n + 3 * pairs:
        r = rnd.uniform(0.4e-3, 1.2e-3)
        p = (rnd.uniform(r, L - r), rnd.uniform(r, L - r), rnd.uniform(r, L - r))
        if free(p, r):
            s = rnd.choice((0.05, 0.3, 1.0, 3.0)) if rnd.random() < 0.15 else rnd.expovariate(1 / 0.003)
            add(p, r, tuple(s * x for x in direction()))
    ip2, law2 = scenes.nsd_functors(en=0.5, xi=0.25 if seed % 4 < 2 else 0.5, vRef=0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -gravity), facets=flats)
    if flats:
        [e for e in O.engines if isinstance(e, InsertionSortCollider)][0].boundDispatcher.functors += [Bo1_Box_Aabb()]
        [e for e in O.engines if isinstance(e, InteractionLoop)][0].geomDispatcher.functors += [Ig2_Box_Sphere_ScGeom()]
    if seed % 2:
        [e for e in O.engines if isinstance(e, InsertionSortCollider)][0].verletDist = 2e-3
    O.dt = 1e-7
    scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=interval, collisionTolerance=tolerance))
    O.saveTmp("onset")


ATTRS = ("dtCollision", "collisionSpeed", "collisionSteps", "collisionRestitution", "collisionPair", "collisionSource")


def run(reference, steps):
    from yade import O
    from yade.wrapper import DepthTimeStepper
    O.loadTmp("onset")
    s = [e for e in O.engines if isinstance(e, DepthTimeStepper)][0]
    s.collisionReference = reference
    out = []
    for _ in range(steps):
        O.step()
        binding = s.governing.startswith("collision")
        out.append((O.dt, s.governing, tuple(str(getattr(s, a)) for a in ATTRS) if binding else None))
    return out


def test_skips_never_drop_the_binding_collision(yade):
    sources = set()
    for gravity, tolerance, interval in [(0.0, 0.0, 1), (9.81, 0.0, 1), (9.81, 0.01, 1), (0.0, 0.01, 3), (9.81, 0.01, 4)]:
        found = set()
        for seed in range(4):
            random_scene(seed, gravity, tolerance, interval)
            ref = run(True, 60)
            fast = run(False, 60)
            assert fast == ref, (gravity, tolerance, interval, seed)
            found.update(r[2][-1] for r in ref if r[2])
        assert found & {"pair", "unseen"}, (gravity, tolerance, interval, found)
        sources |= found
    # the scenes exercise what the skips may drop: collisions binding from pairs and from lapsing bounds
    assert {"pair", "unseen"} <= sources, sources


def test_skips_never_drop_the_binding_collision_of_facets_and_boxes(yade):
    """The same on a floor of tilted facets, one of them rising and turning, and a box with spheres closing on its
    faces: the pair scan's screens by a body's reach and a facet's plane drop no binding pair."""
    from yade import O
    bound = set()
    for gravity, tolerance, interval in [(9.81, 0.0, 1), (0.0, 0.01, 3)]:
        for seed in range(4):
            random_scene(seed, gravity, tolerance, interval, flats=True)
            flat = {b.id for b in O.bodies if b.shape.__class__.__name__ in ("Facet", "Box")}
            ref = run(True, 60)
            assert run(False, 60) == ref, (gravity, tolerance, interval, seed)
            bound.update(r[2][-2] for r in ref if r[2])
    # collisions of the facets and the box set the step
    assert any({int(i) for i in re.findall(r"-?\d+", pair.split("(")[1])} & flat for pair in bound), bound


@pytest.mark.parametrize("turning", [False, True])
def test_a_pair_with_a_facet_or_a_box_binds_through_the_screens(yade, turning):
    """One sphere closing on a tilted facet, one on a box's face, among spheres at rest: each pair sets the step from
    the pair scan (its bounds cover it) before it touches, as in the full scan; turning: the facet and the box spin."""
    from yade import O, utils
    from yade.wrapper import Bo1_Box_Aabb, DepthTimeStepper, Ig2_Box_Sphere_ScGeom, InsertionSortCollider, InteractionLoop
    from yade_nsd import scenes
    O.reset()
    mat = O.materials.append(scenes.Material(young=5e7, poisson=0.3, density=2500.0).frictmat("soft"))
    hard = O.materials.append(scenes.Material(young=4e8, poisson=0.25, density=7800.0).frictmat("hard"))
    L, r, t = 0.01, 0.5e-3, 0.2  # the facet z = t x
    facet = O.bodies.append(utils.facet(((0, 0, 0), (L, 0, t * L), (0, L, 0)), material=hard))
    box = O.bodies.append(utils.box((0.7 * L, 0.7 * L, 0.5 * L), (1e-3, 2e-3, 1.5e-3), material=hard, fixed=True))
    if turning:
        O.bodies[facet].state.angVel, O.bodies[box].state.angVel = (0, 0, 3.0), (1.0, 0, 0)
    x = 0.2 * L
    a = utils.sphere((x, 0.2 * L, t * x + r * math.hypot(1, t) + 150e-6), r, material=mat)
    a.state.vel = (0, 0, -3.0)
    b = utils.sphere((0.7 * L - 1e-3 - r - 250e-6, 0.7 * L, 0.5 * L), r, material=mat)
    b.state.vel = (3.0, 0, 0)
    ids = O.bodies.append([a, b])
    for i in range(12):  # at rest, away from both
        O.bodies.append(utils.sphere((3 * r * i, 0.9 * L, 0.9 * L), r, material=mat))
    ip2, law2 = scenes.nsd_functors(en=0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0), facets=True)
    [e for e in O.engines if isinstance(e, InsertionSortCollider)][0].boundDispatcher.functors += [Bo1_Box_Aabb()]
    [e for e in O.engines if isinstance(e, InteractionLoop)][0].geomDispatcher.functors += [Ig2_Box_Sphere_ScGeom()]
    [e for e in O.engines if isinstance(e, InsertionSortCollider)][0].verletDist = 2e-3
    O.dt = 1e-7
    scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
    O.saveTmp("onset")
    ref = run(True, 80)
    assert run(False, 80) == ref
    pairs = {r[2][-2] for r in ref if r[2] and r[2][-1] == "pair"}
    assert {f"Vector2i({facet},{ids[0]})", f"Vector2i({box},{ids[1]})"} <= pairs, pairs


def test_a_sheared_periodic_cell_moves_images_of_bodies_at_rest(yade):
    """Two spheres at rest, one's periodic image closing on the other at the shear speed of the cell
    (Cell.velGrad, homoDeform 0: the bodies do not follow the mean flow). The bodies' own speeds are 0, so no
    bound from them holds (before: 'no collision can bind', nothing scanned, the pair hit at the Rayleigh step):
    the pair must set the step at t_c(u)/nCollision, u its approach speed through the cell's motion."""
    from yade import O, utils, Matrix3, Vector3
    from yade.wrapper import DepthTimeStepper
    from yade_nsd import scenes
    L, r, shear = 0.01, 1e-3, 1.0  # shear: the speed of an image one cell up [m/s]
    material = scenes.Material(young=5e7, poisson=0.3, density=2500.0)
    mat = O.materials.append(material.frictmat("m"))
    O.periodic = True
    O.cell.hSize = Matrix3(L, 0, 0, 0, L, 0, 0, 0, L)
    O.cell.homoDeform = 0
    O.cell.velGrad = Matrix3(0, 0, shear / L, 0, 0, 0, 0, 0, 0)
    dz, dx = 1.2 * r, 1.6 * r + 3e-6  # the image of b one cell up, 2.4 um from a
    a = O.bodies.append(utils.sphere((0.5 * L, 0.5 * L, L - r), r, material=mat))
    b = O.bodies.append(utils.sphere((0.5 * L - dx, 0.5 * L, L - r + dz - L), r, material=mat))
    ip2, law2 = scenes.nsd_functors(en=0.5)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, 0))
    O.dt = 1e-7
    s = scenes.add_stepper(DepthTimeStepper(timeStepUpdateInterval=1))
    O.step()  # the collider creates the potential pair; the cell starts moving
    assert O.interactions.has(a, b) and not O.interactions[a, b].isReal
    # what the stepper reads at the next step: the image's approach speed through the cell's shear
    pa, pb = O.bodies[a].state.pos, O.bodies[b].state.pos
    I = O.interactions[a, b]
    sign = 1 if I.id1 == a else -1
    cd = I.cellDist
    shift = O.cell.hSize * Vector3(cd[0], cd[1], cd[2])
    shiftVel = O.cell.velGrad * shift
    d = (pb - pa) + sign * shift
    dv = sign * shiftVel
    u = -dv.dot(d) / d.norm()
    assert u > 0.5 * shear
    O.step()
    m = O.bodies[a].state.mass
    Y = material.young / (1 - material.poisson ** 2) / 2
    Kn = 4 / 3 * Y * math.sqrt(r / 2)
    assert s.governing == "collision" and s.collisionSource == "pair", (s.governing, s.collisionSource)
    # the cell moves once more at the start of the step (Scene: cell before engines): u read before it, roughly
    assert s.collisionSpeed == pytest.approx(u, rel=0.05)
    tc = 3.2180654597190 * (0.5 * m / Kn) ** 0.4 * s.collisionSpeed ** -0.2  # docs/physics.md §4
    assert s.dtCollision == pytest.approx(tc / s.nCollision, rel=1e-9) and O.dt == s.dtCollision
