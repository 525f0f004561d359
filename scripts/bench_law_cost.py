"""Cost per contact of the NSD contact law, compared with YADE's Hertz-Mindlin law.

Run:  scripts/yade-nsd -n -x scripts/bench_law_cost.py [--spheres 3000] [--reps 7] [--steps 150] [--threads 1]

What it measures: the wall-clock time of the InteractionLoop (O.timingEnabled, engine.execTime in ns)
per real contact per step, on one dense static bed of spheres, for
  (a) NSD frictionless      Ip2_FrictMat_FrictMat_NSDPhys(en, xi=0.25) + Law2_ScGeom_NSDPhys_NSD, phi = 0
  (b) NSD with friction     the same, phi = --friction
  (c) Mindlin with friction Ip2_FrictMat_FrictMat_MindlinPhys(en) + Law2_ScGeom_MindlinPhys_Mindlin, phi = --friction
  (d) Mindlin frictionless  the same, phi = 0
  baseline                  Ip2_FrictMat_FrictMat_FrictPhys + Law2_ScGeom_FrictPhys_CundallStrack, phi = --friction
The loop time also contains the dispatch, the geometry functor (Ig2_*_ScGeom), the Ip2 call (an early
return for existing contacts) and the rejection of AABB-only (virtual) interactions. Those are the same
for every law on identical geometry, so "net" = loop time minus the baseline's loop time (same
repetition) is the law's cost *in excess of* CundallStrack's (YADE has no per-functor timing here).

How: an FCC lattice of slightly shrunk spheres (random radii, fixed seed) in a box of walls is settled
under gravity once, with NSD frictionless; its positions are then rebuilt from scratch for every law
(O.reset, same bodies, zero velocities, same dt = --dt-factor * PWaveTimeStep). Both Hertz laws share the
settled normal forces, so their scene stays at rest; the linear baseline gets a Young's modulus chosen
so its secant stiffness matches the Hertz one at the median overlap, so it stays near rest too. Each
measurement is: rebuild, warm-up steps (contacts and physics created, caches hot), reset the loop's
counters, timed steps. Laws are measured interleaved (a, b, c, d, baseline, a, ...) --reps times and the
median is reported, since the machine is shared and noisy. The number of real contacts at the start and
end of each timed block is printed; it should be the same for every law.
"""
import argparse
import math
import random
import statistics
import sys
import time

from yade import O, utils
from yade.wrapper import (Ip2_FrictMat_FrictMat_FrictPhys, Ip2_FrictMat_FrictMat_MindlinPhys, InteractionLoop,
                          Law2_ScGeom_FrictPhys_CundallStrack, Law2_ScGeom_MindlinPhys_Mindlin, Sphere)

from yade_nsd import analytic, scenes

SETTLE_DAMPING = 0.5  # NewtonIntegrator damping while settling: only to reach rest quickly
RUN_DAMPING = 0.2  # while measuring: keeps the bed at rest; NewtonIntegrator is not timed
BASELINE = "CundallStrack (baseline)"


def parse_args():
    p = argparse.ArgumentParser(prog="bench_law_cost.py", description=__doc__.split("\n")[0])
    p.add_argument("--spheres", type=int, default=3000, help="number of spheres (default 3000)")
    p.add_argument("--reps", type=int, default=7, help="interleaved repetitions per law (default 7)")
    p.add_argument("--steps", type=int, default=150, help="timed steps per measurement (default 150)")
    p.add_argument("--warmup", type=int, default=20, help="untimed steps after each rebuild (default 20)")
    p.add_argument("--threads", type=int, default=1, help="InteractionLoop.ompThreads (default 1; needs yade -jN)")
    p.add_argument("--friction", type=float, default=0.5, help="friction angle [rad] of the frictional cases (default 0.5)")
    p.add_argument("--en", type=float, default=0.5, help="restitution coefficient for NSD and Mindlin (default 0.5)")
    p.add_argument("--dt-factor", type=float, default=0.1, help="dt = factor * PWaveTimeStep (default 0.1)")
    p.add_argument("--seed", type=int, default=1, help="seed of the radii (default 1)")
    a = p.parse_args(sys.argv[1:])
    if a.spheres < 10 or a.reps < 1 or a.steps < 1 or a.warmup < 1 or a.threads < 1:
        p.error("need --spheres >= 10, --reps, --steps, --warmup, --threads >= 1")
    return a


# --- geometry -------------------------------------------------------------------------------------------

RADIUS, YOUNG, POISSON, DENSITY, GRAVITY = 1e-3, 1e8, 0.3, 2500.0, 9.81


def fcc_bed(n, seed, shrink=0.04):
    """Centres and radii of n spheres on an FCC lattice (square {100} layers, bottom-up), and the box.

    Radii are RADIUS*(1 - shrink*U(0,1)): the lattice is loose and settles into a slightly disordered,
    dense bed in which a sphere has several contacts. Returns (spheres [(pos, r)], (xmax, ymax))."""
    h = math.sqrt(2) * RADIUS  # half the cubic lattice constant: nearest neighbours are 2*RADIUS apart
    nx = max(3, round((4 * n / 3) ** (1 / 3)))  # footprint nx*nx, height about 1.5 nx layers
    rng = random.Random(seed)
    spheres, k = [], 0
    while len(spheres) < n:
        for j in range(nx):
            for i in range(nx):
                if (i + j + k) % 2 == 0 and len(spheres) < n:
                    spheres.append(((i * h, j * h, k * h), RADIUS * (1 - shrink * rng.random())))
        k += 1
    return spheres, ((nx - 1) * h, (nx - 1) * h)


def build(spheres, box, ip2, law2, young, friction, damping, threads):
    """O.reset() and the bed: floor and four side walls, all with the particles' material."""
    O.reset()
    mat = O.materials.append(scenes.Material(young, POISSON, DENSITY, friction).frictmat("particles"))
    xmax, ymax = box
    O.bodies.append([
        utils.wall(-RADIUS, axis=2, sense=1, material=mat),
        utils.wall(-RADIUS, axis=0, sense=1, material=mat),
        utils.wall(xmax + RADIUS, axis=0, sense=-1, material=mat),
        utils.wall(-RADIUS, axis=1, sense=1, material=mat),
        utils.wall(ymax + RADIUS, axis=1, sense=-1, material=mat),
    ])
    O.bodies.append([utils.sphere(pos, r, material=mat) for pos, r in spheres])
    O.engines = scenes.engines(ip2, law2, gravity=(0, 0, -GRAVITY), damping=damping)
    loop = next(e for e in O.engines if isinstance(e, InteractionLoop))
    loop.ompThreads = threads
    return loop


def settle(spheres, box, en, threads, tol=1e-2, chunk=500, max_steps=20000):
    """Settle the bed with NSD frictionless; return the settled spheres, the dt to use and the overlaps."""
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
        print(f"  WARNING: not settled to unbalanced force < {tol} after {O.iter} steps; measuring anyway", flush=True)
    settled = [(tuple(b.state.pos), b.shape.radius) for b in O.bodies if isinstance(b.shape, Sphere)]
    overlaps = [i.geom.penetrationDepth for i in O.interactions if i.isReal]
    return settled, overlaps


# --- measurement ----------------------------------------------------------------------------------------

def laws(args, young_baseline):
    """name -> (functor factory, friction angle, Young's modulus). Fresh functors for every rebuild."""
    return {
        "NSD frictionless": (lambda: scenes.nsd_functors(en=args.en, xi=0.25), 0.0, YOUNG),
        "NSD friction": (lambda: scenes.nsd_functors(en=args.en, xi=0.25), args.friction, YOUNG),
        "Mindlin friction": (lambda: (Ip2_FrictMat_FrictMat_MindlinPhys(en=args.en), Law2_ScGeom_MindlinPhys_Mindlin()),
                             args.friction, YOUNG),
        "Mindlin frictionless": (lambda: (Ip2_FrictMat_FrictMat_MindlinPhys(en=args.en), Law2_ScGeom_MindlinPhys_Mindlin()),
                                 0.0, YOUNG),
        BASELINE: (lambda: (Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()), args.friction,
                   young_baseline),
    }


def measure(spheres, box, law, dt, args):
    """One rebuild + warm-up + timed block.

    Returns (loop ns per real contact per step, contacts at start, at end, fraction of clean steps).
    O.step() runs the step in this (Python) thread, so with one thread a step whose thread CPU time
    falls short of its wall time was preempted by another process: only the loop's execTime of clean
    steps is used (all steps if there are too few, or with several threads, where this test does not apply)."""
    functors, friction, young = law
    loop = build(spheres, box, *functors(), young, friction, RUN_DAMPING, args.threads)
    O.dt = dt
    O.timingEnabled = True
    O.run(args.warmup, True)
    n0 = O.interactions.countReal()
    clean_ns = clean = all_ns = 0
    for _ in range(args.steps):
        e0, c0, w0 = loop.execTime, time.thread_time_ns(), time.perf_counter_ns()
        O.step()
        c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
        ns = loop.execTime - e0
        all_ns += ns
        if (w1 - w0) - (c1 - c0) < 0.02 * (w1 - w0):
            clean_ns, clean = clean_ns + ns, clean + 1
    n1 = O.interactions.countReal()
    O.timingEnabled = False
    use_clean = args.threads == 1 and clean >= max(5, 0.1 * args.steps)
    per_step = clean_ns / clean if use_clean else all_ns / args.steps
    return per_step / (0.5 * (n0 + n1)), n0, n1, (clean / args.steps if args.threads == 1 else float("nan"))


def physics_check(name):
    """One line saying what the contacts of the current scene really are (the friction switch works)."""
    I = next(i for i in O.interactions if i.isReal)
    p = I.phys
    extra = f" kso={p.kso:.3g}" if hasattr(p, "kso") else ""
    return f"  {name:26s} phys {type(p).__name__:10s} tan(phi)={p.tangensOfFrictionAngle:.3g} ks={p.ks:.3g}{extra}"


def ratio(a, b):
    return a / b if b > 0 else float("nan")


def main():
    args = parse_args()
    t_start = time.perf_counter()
    if args.threads > O.numThreads:
        print(f"WARNING: --threads {args.threads} but YADE runs {O.numThreads} OpenMP thread(s); use yade-nsd -j{args.threads}")
    lattice, box = fcc_bed(args.spheres, args.seed)
    print(f"bed: {len(lattice)} spheres, radius {RADIUS:g} m (-4% random), box {box[0] + 2 * RADIUS:.4g} m wide;"
          f" E={YOUNG:g} Pa, nu={POISSON}, rho={DENSITY:g}; en={args.en}, xi=0.25, friction {args.friction} rad", flush=True)
    spheres, overlaps = settle(lattice, box, args.en, args.threads)
    dt = args.dt_factor * utils.PWaveTimeStep()
    d_med = statistics.median(overlaps)
    # linear baseline: E*R (equal spheres) = secant Hertz stiffness Kn*sqrt(d) at the median overlap
    kn = analytic.hertz_kn(analytic.effective_modulus(YOUNG, POISSON), RADIUS / 2)
    young_baseline = kn * math.sqrt(d_med) / RADIUS
    n_sph = sum(1 for i in O.interactions if i.isReal and isinstance(O.bodies[i.id1].shape, Sphere)
                and isinstance(O.bodies[i.id2].shape, Sphere))
    print(f"settled: {len(overlaps)} real contacts ({2 * n_sph / len(spheres):.2f} sphere-sphere contacts per sphere),"
          f" median overlap {d_med / RADIUS:.2e} R; dt = {args.dt_factor} PWaveTimeStep = {dt:.3e} s;"
          f" baseline young {young_baseline:.3g} Pa", flush=True)
    print(f"measuring: {args.reps} reps x {len(laws(args, young_baseline))} laws x ({args.warmup} warm-up + {args.steps}"
          f" timed steps), InteractionLoop.ompThreads={args.threads}", flush=True)

    table = laws(args, young_baseline)
    ns = {name: [] for name in table}
    counts = {name: set() for name in table}
    clean = {name: [] for name in table}
    net = {name: [] for name in table if name != BASELINE}
    for rep in range(args.reps):
        for name, law in table.items():
            t, n0, n1, c = measure(spheres, box, law, dt, args)
            ns[name].append(t)
            counts[name].update((n0, n1))
            clean[name].append(c)
            if rep == 0:
                print(physics_check(name), flush=True)
        for name in net:
            net[name].append(ns[name][-1] - ns[BASELINE][-1])  # same repetition: noise partly cancels
        print(f"  rep {rep + 1}/{args.reps}: " + ", ".join(f"{name.split(' (')[0]} {ns[name][-1]:.1f}" for name in table)
              + f" ns  ({time.perf_counter() - t_start:.0f} s)", flush=True)

    med = {name: statistics.median(v) for name, v in ns.items()}
    med_net = {name: statistics.median(v) for name, v in net.items()}
    print()
    print(f"InteractionLoop time per real contact per step ({len(spheres)} spheres, {args.threads} thread(s),"
          f" median of {args.reps}; net = minus {BASELINE.split(' (')[0]} of the same rep)")
    print(f"{'law':26s} {'real contacts':>15s} {'loop ns':>9s} {'[min, max]':>16s} {'net ns':>8s} {'clean steps':>12s}")
    for name, v in ns.items():
        c = sorted(counts[name])
        c_txt = str(c[0]) if len(c) == 1 else f"{c[0]}-{c[-1]}"
        net_txt = f"{med_net[name]:+8.1f}" if name in med_net else f"{'-':>8s}"
        print(f"{name:26s} {c_txt:>15s} {med[name]:9.1f} {f'[{min(v):.1f}, {max(v):.1f}]':>16s} {net_txt}"
              f" {100 * statistics.median(clean[name]):11.0f}%")
    print()
    print(f"{'ratio':42s} {'loop':>7s} {'net':>7s}")
    for a, b in (("NSD frictionless", "NSD friction"), ("NSD friction", "Mindlin friction"),
                 ("NSD frictionless", "Mindlin frictionless")):
        print(f"{a + ' / ' + b:42s} {ratio(med[a], med[b]):7.3f} {ratio(med_net[a], med_net[b]):7.3f}")
    all_counts = set().union(*counts.values())
    if len(all_counts) > 1:
        print(f"NOTE: real contacts differ across laws/steps ({min(all_counts)}-{max(all_counts)}); ns are per mean count")
    print(f"total runtime {time.perf_counter() - t_start:.0f} s")


main()
sys.stdout.flush()  # O.exitNoBacktrace() calls exit() from C: Python's buffered output would be lost
O.exitNoBacktrace()
