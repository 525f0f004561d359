# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""DepthTimeStepper under YADE's MPI module (yade.mpy): one global step, identical on every
process, the serial run's step, never above the exact global limit.

Runs scripts/study/mpi_bed.py serially and with `mpiexec -np 3` (master + 2 subdomains) on the MPI variant of
YADE (YADE_NSD_MPI=1: a second cached YADE built with -DENABLE_MPI=ON and its own plugin build; .ci/run
seeds it from the prebuilt copy when there is one). Skipped, saying why, when that variant is not set up."""
import json
import os
import shutil
import subprocess

import pytest


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "scripts", "yade-nsd")
SCRIPT = os.path.join(ROOT, "scripts", "study", "mpi_bed.py")
N, STEPS = 1200, 120


def _mpi_cache_ready():
    r = subprocess.run(["bash", "-c", "source scripts/common.sh && yade_cache_ready"],
                       cwd=ROOT, env=dict(os.environ, YADE_NSD_MPI="1"))
    return r.returncode == 0


pytestmark = [pytest.mark.mpi, pytest.mark.slow, pytest.mark.skipif(
    not (shutil.which("mpiexec") and _mpi_cache_ready()),
    reason="the MPI variant of YADE is not set up: run `YADE_NSD_MPI=1 scripts/setup` (builds YADE with "
           "-DENABLE_MPI=ON, ~20 min; or seeds it with --seed-from a prebuilt copy)")]


def _run(out, *extra, processes=1):
    env = dict(os.environ, YADE_NSD_MPI="1", OMP_NUM_THREADS="1")
    env.pop("YADE_PREFIX", None)  # the launcher sets the MPI variant's own
    cmd = [LAUNCHER, "-j1", "-n", "-x", SCRIPT, "--out", str(out), "--n", str(N), "--steps", str(STEPS), *extra]
    if processes > 1:
        cmd = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-np", str(processes)] + cmd
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    ranks = sorted(int(f[7:-5]) for f in os.listdir(out) if f.startswith("dt_rank"))
    assert ranks == list(range(processes))
    dts = {k: json.load(open(os.path.join(out, f"dt_rank{k}.json"))) for k in ranks}
    pos = json.load(open(os.path.join(out, "positions.json")))
    return dts, pos


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("mpi")
    return dict(serial=_run(d / "serial", "--exact-every", "40"),
                mpi=_run(d / "mpi", processes=3),
                serial_impact=_run(d / "serial_impact", "--impact", "10"),
                mpi_impact=_run(d / "mpi_impact", "--impact", "10", processes=3),
                mpi_local=_run(d / "mpi_local", "--impact", "10", "--no-parallel-mode", processes=3))


def _rel(a, b):
    return max(abs(x - y) / abs(y) for x, y in zip(a, b))


@pytest.mark.slow
@pytest.mark.parametrize("case", ["mpi", "mpi_impact"])
def test_every_process_takes_the_same_step_at_every_iteration(runs, case):
    dts, _ = runs[case]
    ref = dts[0]["dts"]
    assert len(ref) == STEPS
    for k, d in dts.items():
        assert d["dts"] == ref, f"rank {k} differs from rank 0 by {_rel(d['dts'], ref):.3g} (relative)"


def test_the_comparison_can_fail_each_process_its_own_step_differs(runs):
    # parallelMode=False: each process from its own bodies (the impactor is in subdomain 1 only)
    dts, _ = runs["mpi_local"]
    assert _rel(dts[2]["dts"], dts[1]["dts"]) > 1e-3


def test_the_distributed_step_is_the_serial_one(runs):
    serial, mpi = runs["serial"][0][0]["dts"], runs["mpi"][0][0]["dts"]
    assert _rel(mpi, serial) <= 1e-12


def test_with_the_impact_the_distributed_step_is_the_serial_one_until_its_collider_lags(runs):
    """The impactor's 'unseen' collisions are judged from its collider bound, which each process's own collider
    refreshes on its own schedule: the distributed steps are the serial ones until the first step where the
    distributed run still finds the impactor unseen and the serial one does not; that step is the smaller (never
    the larger), and from there on the two runs' histories differ by it: two runs of the impact whose collisions
    fall at other steps, their steps within 15 % of each other (11 % measured; an update that makes no sweep
    where a collision sets the step follows the collisions' timing, not a spectral estimate that changes slowly)."""
    (serial, s_why), (mpi, m_why) = ((r[0][0]["dts"], r[0][0]["why"]) for r in (runs["serial_impact"], runs["mpi_impact"]))
    ranks = runs["mpi_impact"][0]
    first = next((i for i, (a, b) in enumerate(zip(mpi, serial)) if abs(a - b) > 1e-12 * abs(b)), None)
    if first is None:
        return  # (the colliders agreed over the whole run)
    assert first > len(serial) // 2, first
    why = [d["why"][first] for d in ranks.values()]
    assert ["collision", "unseen"] in why and s_why[first][1] != "unseen", (first, s_why[first], why)
    assert mpi[first] < serial[first]
    assert _rel(mpi[first:], serial[first:]) <= 0.15


def test_the_distributed_run_ends_where_the_serial_one_does(runs):
    (_, serial), (_, mpi) = runs["serial"], runs["mpi"]
    assert set(serial) <= set(mpi)  # mpy's master adds a Subdomain body per worker
    worst = max(max(abs(a - b) for a, b in zip(serial[i], mpi[i])) for i in serial)
    assert worst <= 1e-10 * 0.5e-3  # of a radius: the relative tolerance of YADE's own mpy check


def test_the_impact_in_one_subdomain_sets_the_step_of_all(runs):
    quiet, hit = runs["mpi"][0], runs["mpi_impact"][0]
    assert min(hit[2]["dts"]) < 0.5 * min(quiet[2]["dts"])  # subdomain 2 has no impactor but its step


def test_the_step_stays_below_the_exact_global_limit(runs):
    exact = runs["serial"][0][0]["exact"]
    assert len(exact) >= 2
    for it, dt, limit in exact:
        assert dt < limit, f"iteration {it}: dt {dt:.4g} >= exact limit {limit:.4g}"
