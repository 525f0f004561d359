# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""pytest setup. scripts/run-tests makes YADE (with the plugin) importable: it sets YADE_PREFIX to the shadow
prefix and PYTHONPATH to YADE's py/, the project's py/ and build/python. Run without it (plain
`python3 -m pytest`), only the tests marked `yade_free` run (the kernels, if the plugin is built); the
others are skipped, and a module that imports yade is skipped at its import."""
import importlib.abc
import importlib.machinery
import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
NEEDS_YADE = "needs YADE: run scripts/run-tests (it sets up YADE and the plugin)"


class _YadeAbsent(importlib.abc.MetaPathFinder):
    """Turns `import yade` (and of the kernels, when the plugin is not built) into a skip of the importing
    module or test, not a collection error."""

    def find_spec(self, name, path=None, target=None):
        if name == "yade" or name.startswith("yade."):
            raise pytest.skip.Exception(NEEDS_YADE, allow_module_level=True)
        if name == "_nsd_kernels" and importlib.machinery.PathFinder.find_spec(name, path) is None:
            raise pytest.skip.Exception("needs the plugin's _nsd_kernels: run scripts/setup", allow_module_level=True)
        return None


if "YADE_PREFIX" not in os.environ:
    for p in (ROOT / "py", ROOT / "build" / "python"):
        if p.is_dir() and str(p) not in sys.path:
            sys.path.insert(0, str(p))
    sys.meta_path.insert(0, _YadeAbsent())


def pytest_collection_modifyitems(config, items):
    if "YADE_PREFIX" in os.environ:
        return
    skip = pytest.mark.skip(reason=NEEDS_YADE)
    for item in items:
        if "yade_free" not in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def yade():
    """The yade module, with a fresh scene."""
    import yade as y
    y.O.reset()
    yield y
    y.O.reset()
