# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""YADE's own check suite (yade --check: scripts/checks-and-tests/checks) passes with the plugin loaded."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")


def run(*args, timeout=900):
    return subprocess.run([LAUNCHER, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def test_plugin_is_loaded_by_the_launcher(tmp_path):
    script = tmp_path / "probe.py"
    script.write_text("import yade.wrapper\nprint('NSD-CLASSES', all(hasattr(yade.wrapper, c) for c in "
                      "('DepthTimeStepper', 'Law2_ScGeom_NSDPhys_NSD', 'Ip2_FrictMat_FrictMat_NSDPhys')))\n")
    r = run("-n", "-x", str(script))
    assert "NSD-CLASSES True" in r.stdout, r.stdout[-2000:] + r.stderr[-2000:]


@pytest.mark.slow
def test_yade_check_suite_passes_with_the_plugin():
    """checkList.py exits 1 and prints 'N tests are failed' if any check fails, 0 and 'ALL CHECKS PASSED'
    otherwise."""
    r = run("--check")
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-4000:]
    assert "ALL CHECKS PASSED" in out and "tests are failed" not in out
    assert out.count("running: ") >= 40  # the suite did run (43 checks here, slow ones skipped)
