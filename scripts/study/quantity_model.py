# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The error model of every quantity of a binary collision (DepthTimeStepper.collisionQuantities = 'all').

    scripts/yade-nsd -n -x scripts/study/quantity_model.py --fit --out DIR [--header pkg/nsd/kernels/CollisionQuantityModelTable.hpp]
                                     [--from-sweep docs/data/quantity_model_sweep.csv.gz]
    scripts/yade-nsd -n -x scripts/study/quantity_model.py --check-model --out DIR [--check-seed S]

--fit: the sweeps (yade_nsd.study.quantity_model: the law replayed outside YADE at the restitution model's n grid,
24 onset phases per n; the normal quantities per node (en, xi), the tangential ones per stick parameter psi)
into quantity_model_sweep.csv.gz, the envelopes and tails into quantity_model.csv and quantity_model_tail.csv, and
with --header the C++ table; --from-sweep: the fit of a stored sweep instead of the sweeps (the same table: the
sweep keeps the table's digits). --check-model: the replay at the model's own n (its margin included), other phases
and points between the nodes: quantity_model_check.csv and the largest error over the tolerance.
"""
import argparse
import ctypes
import os
import sys
import time

from yade_nsd.study import quantity_model as Q
from yade_nsd.study import report


def main(argv):
    p = argparse.ArgumentParser(prog="quantity_model.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--fit", dest="what", action="store_const", const="fit")
    g.add_argument("--check-model", dest="what", action="store_const", const="check")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--header", metavar="FILE", help="with --fit: write the C++ table there")
    p.add_argument("--from-sweep", metavar="CSV", help="with --fit: fit this quantity_model_sweep.csv(.gz), no sweeps")
    p.add_argument("--check-seed", type=int, default=11, help="with --check-model: seed of its random points")
    a = p.parse_args(argv)
    ctypes.CDLL("libgomp.so.1").omp_set_num_threads(1)
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    if a.what == "check":
        pts = Q.check_points(seed=a.check_seed)
        rows = Q.check_rows(pts, progress=report.Progress("check", -(-len(pts) // 20)))
        report.write_csv(os.path.join(a.out, "quantity_model_check.csv"), Q.CHECK_COLUMNS, rows)
        groups = [("normal", lambda r: r["kind"] == "normal")] + [
            (f"tangential, kappa {k:.3f}", lambda r, k=k: r["kind"] == "tangential" and r["kappa"] == k)
            for k in sorted({r["kappa"] for r in rows if r["kind"] == "tangential"}, reverse=True)]
        for name, sel in groups:
            sub = [r for r in rows if sel(r)]
            w = max(sub, key=lambda r: r["ratio"])
            print(f"{name}: largest error / tolerance {w['ratio']:.4f} ({w['quantity']}, en {w['en']:g}, xi {w['xi']:g}, "
                  f"psi {w['psi']:g}, tol {w['tolerance']:g}, n {w['steps_model']:.1f}); "
                  f"{sum(r['ratio'] > 1 for r in sub)} of {len(sub)} above 1", flush=True)
    else:
        if a.from_sweep:
            rows = report.read_csv(a.from_sweep)[1]
        else:
            prog = report.Progress("fit", len(Q.psi_samples()) * len(Q.TANGENTIAL_MATERIALS) + 20)
            rows = Q.normal_rows(progress=prog) + Q.tangential_rows(progress=prog)
            report.write_csv(os.path.join(a.out, "quantity_model_sweep.csv.gz"), Q.SWEEP_COLUMNS, rows)
        nt, ntails, tt, ttails = Q.fit(rows)
        report.write_csv(os.path.join(a.out, "quantity_model.csv"), ("kind", "en", "xi", "psi", "steps_per_contact",
                                                                      "e_err_worst", "envelope"),
                         [{"kind": "normal", "psi": float("nan"), **r} for r in nt]
                         + [{"kind": "tangential", "en": Q.T.EN_OBLIQUE, "xi": Q.T.XI, **r} for r in tt])
        report.write_csv(os.path.join(a.out, "quantity_model_tail.csv"), ("kind", "en", "xi", "psi", "tail_order",
                                                                           "tail_points", "rms_log10_residual",
                                                                           "max_log10_residual"),
                         [{"kind": "normal", "psi": float("nan"), **r} for r in ntails]
                         + [{"kind": "tangential", "en": Q.T.EN_OBLIQUE, "xi": Q.T.XI, **r} for r in ttails])
        if a.header:
            with open(a.header, "w") as f:
                f.write(Q.header(nt, ntails, tt, ttails))
    print(f"done in {report.fmt_seconds(time.time() - t0)}; output in {os.path.abspath(a.out)}", flush=True)


main(sys.argv[1:])
