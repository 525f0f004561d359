"""The 3-D problems of the accuracy study (issue 9 item 1): energy balance of an elastic bed in motion and
trajectory error of a frictional pour. A thin runner; the logic is in py/yade_nsd/accuracy_beds.py.

    scripts/yade-nsd -n -j1 -x scripts/accuracy_beds.py [--quick|--full] --out DIR [--problems energy_balance,pour_trajectory]

Writes cost_<problem>.csv (the study's COST_COLUMNS), order_energy.csv and order_pour.csv (observed orders of
convergence) and cost_<problem>.png (error against CPU s per simulated s).
"""
import argparse
import sys

from yade_nsd import accuracy_beds


def main(argv):
    p = argparse.ArgumentParser(prog="accuracy_beds.py", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", dest="grid", action="store_const", const="quick")
    g.add_argument("--full", dest="grid", action="store_const", const="full")
    p.set_defaults(grid="quick")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--problems", default="energy_balance,pour_trajectory")
    a = p.parse_args(argv)
    accuracy_beds.write_results(a.out, a.grid, tuple(x for x in a.problems.split(",") if x))


main(sys.argv[1:])  # YADE runs the script in its own namespace (not as __main__)
