# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Cost per contact of the NSD contact law, compared with YADE's Hertz-Mindlin law.

Run:  scripts/yade-nsd -n -x scripts/measure/bench_law_cost.py [--spheres 3000] [--rounds 80] [--steps 15] [--threads 1]
      (with --threads N, start YADE with N OpenMP threads too: scripts/yade-nsd -jN -n -x ...)

What it measures: the time of the InteractionLoop (O.timingEnabled, engine.execTime, ns) per real
contact per step, on one dense bed of spheres at rest, for
  (a) NSD frictionless      Ip2_FrictMat_FrictMat_NSDPhys(en, xi=0.25) + Law2_ScGeom_NSDPhys_NSD, phi = 0
  (b) NSD with friction     the same, phi = --friction
  (c) Mindlin with friction Ip2_FrictMat_FrictMat_MindlinPhys(en) + Law2_ScGeom_MindlinPhys_Mindlin, phi = --friction
  (d) Mindlin frictionless  the same, phi = 0
  baseline                  Ip2_FrictMat_FrictMat_FrictPhys + Law2_ScGeom_FrictPhys_CundallStrack, phi = --friction
YADE has no per-functor timing here, so the loop time also holds the dispatch, the geometry functor, the
Ip2 call (an early return for existing contacts) and the distance check of AABB-only (virtual)
interactions. Those are the same for every law on the same geometry, so "net" = loop time minus the
baseline's loop time in the same round is the law's cost in excess of CundallStrack's, and the difference
of two laws' loop times is the difference of their own costs. (With YADE's
default collider verletDist most interactions are virtual; a small --verlet-dist, e.g. 5e-5, makes the
law a larger share of the loop time.)

How: an FCC lattice of slightly shrunk spheres (random radii, fixed seed) in a box of walls is settled
under gravity once, with NSD frictionless. For every law a new YADE scene (O.addScene) is built from the
settled positions (zero velocities, the same dt = --dt-factor * PWaveTimeStep) and warmed up (contacts and
physics created, caches hot). Both Hertz laws share the settled normal forces, so their beds stay at rest.
The linear baseline is not in equilibrium there (it would slowly rearrange and lose contacts), so its
spheres are frozen (blockedDOFs), which leaves the loop's work unchanged; its Young's modulus matches its
stiffness to the Hertz secant one at the median overlap, for realistic forces. Then rounds of --steps
timed steps run interleaved (a, b, c, d, baseline, a, b, ...), switching scenes: a round is short, so the
drift of a shared, noisy machine affects all laws of a round alike. Steps are run by O.step() in this
thread, so a step whose thread CPU time is short of its wall time was preempted: with one thread only the
other ("clean") steps are used. The table gives medians over rounds, ratios and differences of the laws;
the real contact counts, printed for every law, should agree.
"""
import argparse
import math
import random
import statistics
import sys
import time

from yade import O, utils
from yade.wrapper import (Ip2_FrictMat_FrictMat_FrictPhys, Ip2_FrictMat_FrictMat_MindlinPhys, InsertionSortCollider,
                          InteractionLoop, Law2_ScGeom_FrictPhys_CundallStrack, Law2_ScGeom_MindlinPhys_Mindlin, Sphere)

from yade_nsd import analytic, scenes

RADIUS, YOUNG, POISSON, DENSITY, GRAVITY = 1e-3, 1e8, 0.3, 2500.0, 9.81
SETTLE_DAMPING = 0.7  # NewtonIntegrator damping while settling: only to reach rest quickly
RUN_DAMPING = 0.2  # while measuring: keeps the bed at rest; NewtonIntegrator is not timed
BASELINE = "CundallStrack (baseline)"
RATIOS = (("NSD frictionless", "NSD friction"), ("NSD friction", "Mindlin friction"),
          ("NSD frictionless", "Mindlin frictionless"))


def parse_args():
    p = argparse.ArgumentParser(prog="bench_law_cost.py", description=__doc__.split("\n")[0])
    p.add_argument("--spheres", type=int, default=3000, help="number of spheres (default 3000)")
    p.add_argument("--rounds", type=int, default=80, help="interleaved rounds over all laws (default 80)")
    p.add_argument("--steps", type=int, default=15, help="timed steps per law and round (default 15)")
    p.add_argument("--warmup", type=int, default=20, help="untimed steps after building a law's scene (default 20)")
    p.add_argument("--threads", type=int, default=1, help="InteractionLoop.ompThreads (default 1; needs yade -jN)")
    p.add_argument("--friction", type=float, default=0.5, help="friction angle [rad] of the frictional cases (default 0.5)")
    p.add_argument("--en", type=float, default=0.5, help="restitution coefficient of NSD and Mindlin (default 0.5)")
    p.add_argument("--dt-factor", type=float, default=0.1, help="dt = factor * PWaveTimeStep (default 0.1)")
    p.add_argument("--verlet-dist", type=float, default=-0.5,
                   help="InsertionSortCollider.verletDist of the timed scenes [m], or if negative a fraction of the smallest"
                        " radius (default YADE's -0.5): it sets how many virtual interactions the loop checks per real contact")
    p.add_argument("--seed", type=int, default=1, help="seed of the radii (default 1)")
    a = p.parse_args(sys.argv[1:])
    if a.spheres < 10 or min(a.rounds, a.steps, a.warmup, a.threads) < 1:
        p.error("need --spheres >= 10 and --rounds, --steps, --warmup, --threads >= 1")
    return a


# --- the bed --------------------------------------------------------------------------------------------

def fcc_bed(n, seed, shrink=0.02):
    """Centres and radii of n spheres on an FCC lattice (square {100} layers, filled bottom-up), and the box.

    Radii are RADIUS*(1 - shrink*U(0,1)): the lattice is loose and settles into a slightly disordered
    dense bed where a sphere has several contacts. Returns ([(pos, r)], (xmax, ymax)) of the centres."""
    h = math.sqrt(2) * RADIUS  # half the cubic lattice constant: nearest neighbours are 2*RADIUS apart
    nx = max(3, round((4 * n / 3) ** (1 / 3)))  # footprint nx*nx sites, about 1.5 nx layers high
    rng = random.Random(seed)
    spheres, k = [], 0
    while len(spheres) < n:
        for j in range(nx):
            for i in range(nx):
                if (i + j + k) % 2 == 0 and len(spheres) < n:
                    spheres.append(((i * h, j * h, k * h), RADIUS * (1 - shrink * rng.random())))
        k += 1
    return spheres, ((nx - 1) * h, (nx - 1) * h)


def build(spheres, box, ip2, law2, young, friction, damping, threads, verlet_dist=-0.5, frozen=False):
    """Fill the current (empty) scene: floor, four side walls and the spheres, all of one material.

    frozen: block all degrees of freedom of the spheres (they stay where they are, at rest)."""
    mat = O.materials.append(scenes.Material(young, POISSON, DENSITY, friction).frictmat("particles"))
    xmax, ymax = box
    O.bodies.append([
        utils.wall(-RADIUS, axis=2, sense=1, material=mat),
        utils.wall(-RADIUS, axis=0, sense=1, material=mat),
        utils.wall(xmax + RADIUS, axis=0, sense=-1, material=mat),
        utils.wall(-RADIUS, axis=1, sense=1, material=mat),
        utils.wall(ymax + RADIUS, axis=1, sense=-1, material=mat),
    ])
    balls = [utils.sphere(pos, r, material=mat) for pos, r in spheres]
    if frozen:
        for b in balls:
            b.state.blockedDOFs = "xyzXYZ"
    O.bodies.append(balls)
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -GRAVITY), damping=damping)
    next(e for e in O.engines if isinstance(e, InsertionSortCollider)).verletDist = verlet_dist
    loop = next(e for e in O.engines if isinstance(e, InteractionLoop))
    loop.ompThreads = threads
    return loop


def settle(spheres, box, en, threads, tol=1e-2, chunk=500, max_steps=20000):
    """Settle the bed in the current scene with NSD frictionless; return the settled spheres."""
    build(spheres, box, *scenes.nsd_functors(en=en, xi=0.25), YOUNG, 0.0, SETTLE_DAMPING, threads)
    # PWaveTimeStep is very conservative for Hertz contacts at small overlaps (their critical step is
    # several times larger): a full one settles faster and is still stable
    O.dt = utils.PWaveTimeStep()
    t0 = time.perf_counter()
    while True:
        O.run(chunk, True)
        uf = utils.unbalancedForce()
        print(f"  settling: step {O.iter:6d}  unbalanced force {uf:.2e}  ({time.perf_counter() - t0:.0f} s)", flush=True)
        if uf < tol or O.iter >= max_steps:
            break
    if uf >= tol:
        print(f"  WARNING: unbalanced force still {uf:.2e} after {O.iter} steps; measuring anyway", flush=True)
    return [(tuple(b.state.pos), b.shape.radius) for b in O.bodies if isinstance(b.shape, Sphere)]


def describe_contacts():
    """(real contacts, sphere-sphere ones, median overlap) of the current scene."""
    real = [i for i in O.interactions if i.isReal]
    n_ss = sum(1 for i in real if isinstance(O.bodies[i.id1].shape, Sphere) and isinstance(O.bodies[i.id2].shape, Sphere))
    return len(real), n_ss, statistics.median(i.geom.penetrationDepth for i in real)


# --- measurement ----------------------------------------------------------------------------------------

def laws(args, young_baseline):
    """name -> (functor factory, friction angle, Young's modulus, frozen).

    The baseline's spheres are frozen: its linear law is not in equilibrium with the Hertz bed, which
    would slowly rearrange and lose contacts over the run; the loop's work does not depend on motion."""
    def nsd():
        return scenes.nsd_functors(en=args.en, xi=0.25)

    def mindlin():  # en only: YADE then uses es = en, i.e. shear damping too
        return Ip2_FrictMat_FrictMat_MindlinPhys(en=args.en), Law2_ScGeom_MindlinPhys_Mindlin()

    def linear():
        return Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()

    return {
        "NSD frictionless": (nsd, 0.0, YOUNG, False),
        "NSD friction": (nsd, args.friction, YOUNG, False),
        "Mindlin friction": (mindlin, args.friction, YOUNG, False),
        "Mindlin frictionless": (mindlin, 0.0, YOUNG, False),
        BASELINE: (linear, args.friction, young_baseline, True),
    }


def physics_check(name):
    """One line on the interactions of the current scene (and that the friction switch works)."""
    p = next(i for i in O.interactions if i.isReal).phys
    extra = f" kso={p.kso:.3g}" if hasattr(p, "kso") else ""
    return (f"  {name:26s} {O.interactions.countReal()} real of {len(O.interactions)} interactions;"
            f" {type(p).__name__} tan(phi)={p.tangensOfFrictionAngle:.3g} ks={p.ks:.3g}{extra}")


def timed_block(loop, steps, threads):
    """Run `steps` steps; return (loop ns per real contact per step, real contacts after, clean-step fraction).

    O.step() runs the step in this thread: with one thread, a step whose thread CPU time is short of its
    wall time was preempted, and only the loop time of the other ("clean") steps is kept (all steps if
    fewer than a third are clean, or with several threads, where the test does not apply)."""
    n0 = O.interactions.countReal()
    clean_ns = clean = all_ns = 0
    for _ in range(steps):
        e0, c0, w0 = loop.execTime, time.thread_time_ns(), time.perf_counter_ns()
        O.step()
        c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
        all_ns += loop.execTime - e0
        if (w1 - w0) - (c1 - c0) < 0.02 * (w1 - w0):
            clean_ns, clean = clean_ns + loop.execTime - e0, clean + 1
    n1 = O.interactions.countReal()
    use_clean = threads == 1 and clean >= steps / 3
    per_step = clean_ns / clean if use_clean else all_ns / steps
    return per_step / (0.5 * (n0 + n1)), n1, (clean / steps if threads == 1 else float("nan"))


def clean_txt(fractions):
    f = statistics.median(fractions)
    return "n/a" if math.isnan(f) else f"{100 * f:.0f}%"


def main():
    args = parse_args()
    t_start = time.perf_counter()
    if args.threads > O.numThreads:
        print(f"WARNING: --threads {args.threads} but YADE runs {O.numThreads} OpenMP thread(s): start it with -j{args.threads}")
    lattice, box = fcc_bed(args.spheres, args.seed)
    print(f"bed: {len(lattice)} spheres, radius {RADIUS:g} m (up to 2% smaller), box {box[0] + 2 * RADIUS:.4g} m wide;"
          f" E={YOUNG:g} Pa, nu={POISSON}, rho={DENSITY:g}; en={args.en}, xi=0.25, friction {args.friction} rad", flush=True)
    O.reset()
    spheres = settle(lattice, box, args.en, args.threads)
    dt = args.dt_factor * utils.PWaveTimeStep()
    n_real, n_ss, d_med = describe_contacts()
    # linear baseline: its kn = E*R (equal spheres) equals the Hertz secant stiffness Kn*sqrt(d) at the median overlap
    young_baseline = analytic.sphere_pair_kn(RADIUS, YOUNG, POISSON) * math.sqrt(d_med) / RADIUS
    print(f"settled: {n_real} real contacts ({2 * n_ss / len(spheres):.2f} sphere-sphere contacts per sphere),"
          f" median overlap {d_med / RADIUS:.2e} R", flush=True)
    print(f"dt = {args.dt_factor} PWaveTimeStep = {dt:.3e} s; baseline young {young_baseline:.3g} Pa;"
          f" verletDist {args.verlet_dist:g}; InteractionLoop.ompThreads = {args.threads}", flush=True)

    # one scene per law, built from the same positions; the settling scene (0) is emptied to free memory
    table = laws(args, young_baseline)
    O.resetThisScene()
    scene_of, loop_of = {}, {}
    for name, (functors, friction, young, frozen) in table.items():
        scene_of[name] = O.addScene()
        O.switchToScene(scene_of[name])
        loop_of[name] = build(spheres, box, *functors(), young, friction, RUN_DAMPING, args.threads, args.verlet_dist, frozen)
        O.dt = dt
        O.run(args.warmup, True)
        print(physics_check(name), flush=True)

    print(f"measuring: {args.rounds} rounds x {len(table)} laws x {args.steps} steps", flush=True)
    O.timingEnabled = True
    ns = {name: [] for name in table}
    counts = {name: set() for name in table}
    clean = {name: [] for name in table}
    for r in range(args.rounds):
        for name in table:
            O.switchToScene(scene_of[name])
            t, n, c = timed_block(loop_of[name], args.steps, args.threads)
            ns[name].append(t)
            counts[name].add(n)
            clean[name].append(c)
        if (r + 1) % 10 == 0 or r + 1 == args.rounds:
            print(f"  round {r + 1}/{args.rounds}: " + ", ".join(f"{name.split(' (')[0]} {ns[name][-1]:.0f}" for name in table)
                  + f" ns  ({time.perf_counter() - t_start:.0f} s)", flush=True)
    O.timingEnabled = False

    # A round's laws share the machine's state of the moment, whose slow drift (other jobs) scales all
    # times alike: differences are taken in units of the same round's baseline time, and their median is
    # scaled back to ns by the median baseline time.
    med = {name: statistics.median(v) for name, v in ns.items()}
    base = ns[BASELINE]

    def difference(a, b):
        return med[BASELINE] * statistics.median((x - y) / z for x, y, z in zip(ns[a], ns[b], base))

    med_net = {name: difference(name, BASELINE) for name in table if name != BASELINE}
    print()
    print(f"InteractionLoop time per real contact per step: {len(spheres)} spheres, {args.threads} thread(s),"
          f" median of {args.rounds} rounds x {args.steps} steps;\nnet = minus {BASELINE.split(' (')[0]} of the same round")
    print(f"{'law':26s} {'real contacts':>14s} {'loop ns':>8s} {'[min, max]':>14s} {'net ns':>7s} {'clean steps':>12s}")
    for name, v in ns.items():
        c = sorted(counts[name])
        c_txt = str(c[0]) if len(c) == 1 else f"{c[0]}-{c[-1]}"
        net_txt = f"{med_net[name]:+7.1f}" if name in med_net else f"{'-':>7s}"
        print(f"{name:26s} {c_txt:>14s} {med[name]:8.1f} {f'[{min(v):.0f}, {max(v):.0f}]':>14s} {net_txt}"
              f" {clean_txt(clean[name]):>12s}")
    print()
    print(f"{'ratio a / b':42s} {'loop':>6s} {'net':>6s} {'a - b [ns]':>11s}")
    for a, b in RATIOS:
        loop_ratio = statistics.median(x / y for x, y in zip(ns[a], ns[b]))
        net_ratio = f"{med_net[a] / med_net[b]:6.3f}" if med_net[b] > 0 and med_net[a] > 0 else f"{'n/a':>6s}"
        diff = difference(a, b)
        print(f"{a + ' / ' + b:42s} {loop_ratio:6.3f} {net_ratio} {diff:+11.1f}")
    print("loop: median of per-round ratios of loop times; net: ratio of the nets (n/a if a net is <= 0, i.e. not\n"
          "costlier than the baseline); a - b: difference of loop times = difference of the two laws' own costs [ns]")
    all_counts = set().union(*counts.values())
    if max(all_counts) - min(all_counts) > 0.01 * max(all_counts):
        print(f"WARNING: real contact counts differ by more than 1% ({min(all_counts)}-{max(all_counts)})")
    print(f"total runtime {time.perf_counter() - t_start:.0f} s")


main()
sys.stdout.flush()  # O.exitNoBacktrace() exits from C: Python's own output buffer would be lost
O.exitNoBacktrace()
