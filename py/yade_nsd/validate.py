# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Input checks shared by the scene builders: a clear ValueError that names the attribute."""
import math


def _finite(name, x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


def positive(name, x):
    x = _finite(name, x)
    if not x > 0:
        raise ValueError(f"{name} must be > 0, got {x}")
    return x


def count(name, x):
    """A whole number >= 1 (not a bool; 3.0 is 3), as an int."""
    if isinstance(x, bool) or not (isinstance(x, int) or (isinstance(x, float) and x.is_integer())):
        raise ValueError(f"{name} must be a whole number >= 1, got {x!r}")
    if not x >= 1:
        raise ValueError(f"{name} must be >= 1, got {x!r}")
    return int(x)


def in_range(name, x, lo, hi, lo_open=True, hi_open=True):
    x = _finite(name, x)
    ok = (x > lo if lo_open else x >= lo) and (x < hi if hi_open else x <= hi)
    if not ok:
        l, r = "(" if lo_open else "[", ")" if hi_open else "]"
        raise ValueError(f"{name} must be in {l}{lo}, {hi}{r}, got {x}")
    return x


def material(young, poisson, density):
    """Check FrictMat parameters as the NSD law needs them."""
    positive("young", young)
    in_range("poisson", poisson, -1.0, 0.5)
    positive("density", density)


def nsd_parameters(en, xi):
    in_range("en", en, 0.0, 1.0, hi_open=False)
    in_range("xi", xi, 0.0, 1.0, lo_open=False, hi_open=False)
