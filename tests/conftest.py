# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""pytest setup: YADE (with the plugin) is importable only through scripts/run-tests, which sets
YADE_PREFIX to the shadow prefix and PYTHONPATH to YADE's py/, the project's py/ and build/python."""
import os

import pytest


def pytest_configure(config):
    if "YADE_PREFIX" not in os.environ:
        raise pytest.UsageError("run the tests with scripts/run-tests (it sets up YADE and the plugin)")


@pytest.fixture
def yade():
    """The yade module, with a fresh scene."""
    import yade as y
    y.O.reset()
    yield y
    y.O.reset()
