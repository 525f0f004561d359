#!/usr/bin/env python3
# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The steps per collision time Hertz-Mindlin's point forces need so that no collision over-restitutes
(py/yade_nsd/study/point_force.py); --header writes pkg/nsd/kernels/PointForceTable.hpp."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "py"))

from yade_nsd.study import point_force  # noqa: E402

if __name__ == "__main__":
    point_force.main(sys.argv[1:])
