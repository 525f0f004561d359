# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper under YADE's MPI module: one frictional NSD bed, serial or split into subdomains.

    scripts/yade-nsd -n -x scripts/study/mpi_bed.py --out DIR [--n 2000] [--steps 200] [--impact V]
    YADE_NSD_MPI=1 mpiexec --allow-run-as-root --oversubscribe -np 3 scripts/yade-nsd -n -x scripts/study/mpi_bed.py --out DIR ...

(-np: 1 master + the number of subdomains; on a cluster drop --oversubscribe and give mpiexec its host file.)
Writes DIR/dt_rank<r>.json (the step of every iteration on each process), DIR/positions.json and
DIR/timing.json (rank 0). py/yade_nsd/study/mpibed.py has the scene."""
import argparse
import sys

import yade_nsd.study.mpibed as mpibed

p = argparse.ArgumentParser(prog="mpi_bed.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
p.add_argument("--out", required=True, help="output directory")
p.add_argument("--n", type=int, default=2000, help="number of spheres (default 2000)")
p.add_argument("--steps", type=int, default=200, help="iterations (default 200)")
p.add_argument("--impact", type=float, default=0.0, help="speed of a heavy impactor in the first subdomain [m/s] (0: none)")
p.add_argument("--exact-every", type=int, default=0, help="serial runs: the exact limit every that many iterations (0: never)")
p.add_argument("--en", type=float, default=0.5, help="restitution coefficient (default 0.5)")
p.add_argument("--no-parallel-mode", action="store_true", help="each process its own step (DepthTimeStepper.parallelMode=False), for comparison only")
p.add_argument("--fixed-dt", type=float, default=0.0, help="no stepper: this fixed step [s] (to measure what the stepper costs)")
args = p.parse_args(sys.argv[1:])
workers = mpibed.build(n=args.n, en=args.en, impact=args.impact, exact_every=args.exact_every)
if args.no_parallel_mode:
    from yade import O
    O.engines[[e.label for e in O.engines].index("timeStepper")].parallelMode = False
if args.fixed_dt > 0:
    from yade import O
    O.engines[[e.label for e in O.engines].index("timeStepper")].dead = True
    O.dt = args.fixed_dt
wall = mpibed.run(args.steps, args.out, workers)
rank, size = mpibed.mpi_world()
if rank == 0:
    print(f"mpi_bed: {args.steps} steps with {size} process(es) in {wall:.2f} s; output in {args.out}")
