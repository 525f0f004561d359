# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""A bed of 200 two-sphere clumps (members R and R/2), friction 0.4, NSD en 0.3, settled under NewtonIntegrator
damping 0.4: DepthTimeStepper's step (after InteractionLoop) against the exact limit of the state it starts from
(docs/physics.md §10).

    scripts/yade-nsd -n -x scripts/measure/clump_bed_step.py build                 # settles, saves BED (20 s)
    scripts/yade-nsd -n -x scripts/measure/clump_bed_step.py stepper D [NCOLLISION] # D: NewtonIntegrator's damping
    scripts/yade-nsd -n -x scripts/measure/clump_bed_step.py pair D FRACTION SPEED STEPS   # a perturbation's growth
"""
import math, random, sys
from yade import O, utils
from yade.wrapper import DepthTimeStepper
from yade_nsd import analytic, measure, scenes, stability
R = 0.5e-3
MAT = scenes.Material(1e7, 0.3, 2500.0, friction=0.4)
mode = sys.argv[1]
BED = "/tmp/clump_bed_step.yade.gz"
if mode == "build":
    pmat = O.materials.append(MAT.frictmat("particles"))
    nx = 10
    side = 4 * R * nx
    scenes._box_walls((0, 0, 0), (side, side, 0), [0, 1], pmat)
    O.bodies.append(utils.wall(0, axis=2, sense=1, material=pmat))
    rnd = random.Random(3)
    for layer in range(2):
        for i in range(nx):
            for j in range(nx):
                c = (2 * R + 4 * R * i, 2 * R + 4 * R * j, 2 * R + 4.5 * R * layer)
                a = rnd.uniform(0, math.pi)
                d = (math.cos(a), math.sin(a), 0.3 * rnd.uniform(-1, 1))
                members = [utils.sphere((c[0] - 0.5 * R * d[0], c[1] - 0.5 * R * d[1], c[2] - 0.5 * R * d[2]), R, material=pmat),
                           utils.sphere((c[0] + 0.5 * R * d[0], c[1] + 0.5 * R * d[1], c[2] + 0.5 * R * d[2]), R / 2, material=pmat)]
                O.bodies.appendClumped(members)
    O.engines = scenes.engines(*scenes.law_functors("nsd", en=0.3), gravity=(0, 0, -9.81), damping=0.4)
    O.dt = 0.1 * analytic.rayleigh_time(0.5 * R, MAT.young, MAT.poisson, MAT.density)
    measure.settle_still(1e-8, 200)
    print("BUILT", O.iter, "kin", measure.kinetic_energy(rotational=True), "contacts", O.interactions.countReal())
    O.save(BED)
    sys.exit(0)
O.load(BED)
O.engines[-1].damping = float(sys.argv[2])  # NewtonIntegrator's
for b in O.bodies:
    if b.dynamic:
        b.state.vel = b.state.angVel = (0, 0, 0)
O.step()
exact = stability.scene_critical_dt(O)
if mode == "stepper":
    # after InteractionLoop, as the report had it
    st = DepthTimeStepper(nCollision=float(sys.argv[3]) if len(sys.argv) > 3 else 7)
    O.engines = O.engines[:3] + [st] + O.engines[3:]
    for k in range(300):
        O.step()
        if k % 30 == 0 or k == 299:
            print("T", k, st.governing, "%.3g" % O.dt, st.collisionSource, tuple(st.collisionPair), "v %.3g n %.3g dtc %.3g" % (st.collisionSpeed, st.collisionSteps, st.dtCollision), "kin %.3g" % measure.kinetic_energy(rotational=True))
    print("STEPPER D", sys.argv[2], "dt %.4g exact %.4g dt/exact %.3f" % (O.dt, exact, O.dt / exact), st.governing,
          "spec %.4g gersh %.4g damp %.3f" % (st.dtSpectral, st.dtGershgorin, st.dampingFactor), "rot", st.rotations)
elif mode == "pair":
    frac, speed, steps = float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    O.dt = frac * exact
    ids = [b.id for b in O.bodies if b.isClump]
    O.saveTmp("s")
    def vel():
        return [(tuple(O.bodies[i].state.vel), tuple(O.bodies[i].state.angVel)) for i in ids]
    marks = [steps * k // 6 for k in range(1, 7)]
    def run(kick):
        O.loadTmp("s"); O.dt = frac * exact
        if kick:
            rnd = random.Random(7)
            for i in ids:
                O.bodies[i].state.vel = O.bodies[i].state.vel + utils.Vector3(*[speed * (2 * rnd.random() - 1) for _ in range(3)])
        out = []
        done = 0
        for m in marks:
            O.run(m - done, True); done = m
            out.append(vel())
        return out
    a, b = run(False), run(True)
    def diff(x, y):
        return math.sqrt(sum(sum((p - q) ** 2 for p, q in zip(u[0], v[0])) for u, v in zip(x, y)))
    d0 = speed * math.sqrt(len(ids))
    print("PAIR frac %.3f of exact (%.4g s)" % (frac, exact), "growth of the perturbation at", marks, ["%.3g" % (diff(x, y) / d0) for x, y in zip(a, b)])
