# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Setup on a machine that lacks things, proved without root and without touching the machine.

scripts/setup-yade runs with a PATH that holds only the tools it needs plus stand-ins for dpkg-query,
apt-get, sudo and id, and with a temporary cache: packages missing, apt failing, no root and no sudo, a
setup killed half way, two setups at once, prebuilt copies whose recorded options differ from the wanted.
"""
import os
import shutil
import signal
import subprocess
import tarfile
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.setup

ROOT = Path(__file__).resolve().parents[1]
SETUP_YADE = ROOT / "scripts" / "setup-yade"
TOOLS = ("bash sh env dirname readlink cat grep awk tr paste sha256sum cut mkdir flock basename tail head sed "
         "sort comm rm mv tar mktemp sleep date true false ls wc touch chmod").split()


def deps():
    """The package list setup-yade installs (read from the script, not copied here)."""
    out = subprocess.run(["bash", "-c", f"source {ROOT}/scripts/common.sh; yade_build_deps"],
                         capture_output=True, text=True, check=True).stdout.split()
    assert len(out) > 10 and "libboost-all-dev" in out
    return out


STUBS = {
    # installed packages are the lines of $STATE/installed; unknown ones are reported as dpkg-query does
    "dpkg-query": r"""#!/bin/sh
rc=0
for p in "$@"; do
  case "$p" in -*) continue ;; esac
  if grep -qx "$p" "$STATE/installed" 2>/dev/null; then echo "ii  $p"; else echo "dpkg-query: no packages found matching $p" >&2; rc=1; fi
done
exit $rc
""",
    "apt-get": r"""#!/bin/sh
echo "apt-get $*" >> "$STATE/calls"
case " $* " in
  *" update "*) [ -e "$STATE/fail-update" ] && { echo "E: Failed to fetch the index (stand-in)"; exit 100; }; exit 0 ;;
  *" install "*) [ -e "$STATE/fail-install" ] && { echo "E: Unable to locate package (stand-in)"; exit 100; }
     for p in "$@"; do case "$p" in -*|install|DPkg*) ;; *) echo "$p" >> "$STATE/installed" ;; esac; done; exit 0 ;;
esac
""",
    "sudo": "#!/bin/sh\necho \"sudo $*\" >> \"$STATE/calls\"\nexec \"$@\"\n",
    "id": "#!/bin/sh\nif [ \"$1\" = -u ]; then echo \"${STUB_UID:-0}\"; else echo uid=${STUB_UID:-0}; fi\n",
}


@pytest.fixture
def sandbox(tmp_path):
    """A bin directory (tools + stand-ins, no sudo unless asked), a state directory and a cache."""
    bindir, state, cache = tmp_path / "bin", tmp_path / "state", tmp_path / "cache"
    for d in (bindir, state):
        d.mkdir()
    for t in TOOLS:
        (bindir / t).symlink_to(shutil.which(t))
    for name, text in STUBS.items():
        if name == "sudo":
            continue
        (bindir / name).write_text(text)
        (bindir / name).chmod(0o755)

    class Box:
        def __init__(self):
            self.bin, self.state, self.cache, self.tmp = bindir, state, cache, tmp_path

        def add_sudo(self):
            (bindir / "sudo").write_text(STUBS["sudo"])
            (bindir / "sudo").chmod(0o755)

        def install(self, pkgs):
            with open(state / "installed", "a") as f:
                f.write("".join(p + "\n" for p in pkgs))

        def calls(self):
            f = state / "calls"
            return f.read_text().splitlines() if f.exists() else []

        def env(self, **extra):
            env = {"PATH": str(bindir), "HOME": str(tmp_path), "STATE": str(state), "YADE_NSD_CACHE": str(cache)}
            env.update({k: str(v) for k, v in extra.items()})
            return env

        def run(self, *args, **extra):
            return subprocess.run([str(SETUP_YADE), *args], env=self.env(**extra), capture_output=True, text=True,
                                  timeout=120)
    return Box()


def own_build(tmp_path):
    """A stand-in YADE build directory: setup-yade stops after the dependency step for it."""
    d = tmp_path / "own-yade-build"
    d.mkdir()
    (d / "CMakeCache.txt").write_text(f"CMAKE_INSTALL_PREFIX:PATH={tmp_path}/own-prefix\n")
    return d


def test_missing_packages_are_named_and_installed(sandbox):
    all_deps = deps()
    sandbox.install(all_deps[2:])  # the first two are missing
    r = sandbox.run(YADE_NSD_YADE_BUILD=own_build(sandbox.tmp))
    assert r.returncode == 0, r.stderr
    assert f"missing Debian packages: {all_deps[0]} {all_deps[1]}" in r.stderr
    installs = [c for c in sandbox.calls() if " install " in c]
    assert len(installs) == 1 and installs[0].endswith(f"{all_deps[0]} {all_deps[1]}")
    assert any(c.endswith(" update -q") for c in sandbox.calls())
    assert "Debian packages installed" in r.stderr


def test_nothing_installed_when_nothing_missing(sandbox):
    sandbox.install(deps())
    r = sandbox.run(YADE_NSD_YADE_BUILD=own_build(sandbox.tmp))
    assert r.returncode == 0, r.stderr
    assert sandbox.calls() == [] and "missing" not in r.stderr


@pytest.mark.parametrize("failing", ["update", "install"])
def test_apt_failure_says_what_failed_and_what_to_do(sandbox, failing):
    (sandbox.state / f"fail-{failing}").touch()
    r = sandbox.run(YADE_NSD_YADE_BUILD=own_build(sandbox.tmp))
    assert r.returncode == 1
    err = r.stderr.strip().splitlines()[-1]
    log = sandbox.cache / "apt.log"
    assert f"'apt-get {failing}' failed (see {log}" in err and "(stand-in)" in err
    assert "apt-get install --no-install-recommends libboost-all-dev" in err  # the command to run by hand
    assert "Failed" in log.read_text() or "Unable" in log.read_text()


def test_non_root_without_sudo_stops_with_the_command_to_run(sandbox):
    r = sandbox.run(STUB_UID=1000, YADE_NSD_YADE_BUILD=own_build(sandbox.tmp))
    assert r.returncode == 1
    assert "not root and no sudo" in r.stderr and "sudo apt-get install --no-install-recommends" in r.stderr
    assert sandbox.calls() == []


def test_non_root_with_sudo_installs_through_sudo(sandbox):
    sandbox.add_sudo()
    r = sandbox.run(STUB_UID=1000, YADE_NSD_YADE_BUILD=own_build(sandbox.tmp))
    assert r.returncode == 0, r.stderr
    assert sandbox.calls() and all(c.startswith("sudo apt-get") or c.startswith("apt-get") for c in sandbox.calls())
    assert sum(c.startswith("sudo apt-get") for c in sandbox.calls()) == 2  # update and install


def test_a_failing_command_is_named_with_its_line(tmp_path):
    """The ERR trap of common.sh: no silent exit under set -e."""
    script = tmp_path / "s.sh"
    script.write_text(f"set -euo pipefail\nsource {ROOT}/scripts/common.sh\nx=$(false)\necho unreachable\n")
    r = subprocess.run(["bash", str(script)], capture_output=True, text=True)
    assert r.returncode == 1 and "unreachable" not in r.stdout
    assert 'error: "false" failed with status 1 (s.sh, line 3)' in r.stderr


# --- the cache: seeding, interruption, concurrency, recorded options -------------------------------------------

def common(var, **env):
    return subprocess.run(["bash", "-c", f"source {ROOT}/scripts/common.sh; printf %s \"${var}\""],
                          env={**os.environ, **{k: str(v) for k, v in env.items()}}, capture_output=True, text=True,
                          check=True).stdout


def wanted_options(**env):
    """The options of the cached YADE: the pinned ones and the optional features."""
    return (common("YADE_CMAKE_OPTIONS", **env) + " " + common("YADE_EXTRA_CMAKE_OPTIONS", **env)).strip()


def fake_prebuilt(sandbox, options=None, name="prebuilt.tar.xz", built_for=None):
    """A prebuilt copy as ../shared/yade ships one: yade-<v>/build-info/BUILD-INFO recording the sources'
    sha256, the prefix (by default the cache's; built_for: another one, written into the launchers and
    yade.config as YADE's install does) and the configure options (by default the wanted ones)."""
    prefix = common("YADE_CACHE_PREFIX", YADE_NSD_CACHE=sandbox.cache)
    version, sha = common("YADE_VERSION"), common("YADE_SHA256")
    options = wanted_options() if options is None else options
    top = sandbox.tmp / "pre" / f"yade-{version}"
    (top / "build-info").mkdir(parents=True)
    (top / "bin").mkdir()
    (top / "bin" / "marker").write_text("x" * 100000)
    recorded = built_for or prefix
    libdir = top / "lib" / "x86_64-linux-gnu" / f"yade-{version}" / "py" / "yade"
    libdir.mkdir(parents=True)
    for f in (top / "bin" / f"yade-{version}", top / "bin" / f"yade-{version}-batch", libdir / "config.py"):
        f.write_text(f"sys.path.insert(1,'{recorded}/lib/x86_64-linux-gnu/yade-{version}/py')\n"
                     f"prefix='{recorded}' if 'YADE_PREFIX' not in os.environ else os.environ['YADE_PREFIX']\n")
    (top / "build-info" / "BUILD-INFO").write_text(
        f"YADE {version} (stand-in)\nsha256 {sha}\nPrefix:   {recorded}   (a note)\nOptions: {options} -DCMAKE_UNITY_BUILD=ON\n"
        "Notes: another variant adds -DENABLE_MPI=ON\n")
    out = sandbox.tmp / name
    with tarfile.open(out, "w:xz") as t:
        t.add(top, arcname=top.name)
    return out, Path(prefix)


def test_a_copy_built_for_another_prefix_is_relocated(sandbox):
    """The MPI variant has its own cache directory, the prebuilt MPI copy was built for the default one: its
    launchers' and yade.config's default prefix must point at where it is cached, and nothing at the old."""
    sandbox.install(deps())
    tarball, prefix = fake_prebuilt(sandbox, built_for="/elsewhere/yade-prefix")
    (sandbox.bin / "xz").symlink_to(shutil.which("xz"))
    r = sandbox.run("--seed-from", tarball)
    assert r.returncode == 0, r.stderr
    assert "relocating the copy from /elsewhere/yade-prefix" in r.stderr
    version = common("YADE_VERSION")
    for f in (prefix / "bin" / f"yade-{version}", prefix / "bin" / f"yade-{version}-batch",
              prefix / "lib" / "x86_64-linux-gnu" / f"yade-{version}" / "py" / "yade" / "config.py"):
        text = f.read_text()
        assert "/elsewhere" not in text and f"prefix='{prefix}'" in text and f"'{prefix}/lib/" in text, text


def slow_xz(sandbox, seconds):
    """An xz that waits before doing its work (a long extraction)."""
    real = shutil.which("xz")
    (sandbox.bin / "xz").write_text(f"#!/bin/sh\nsleep {seconds}\nexec {real} \"$@\"\n")
    (sandbox.bin / "xz").chmod(0o755)


def test_seeding_fills_the_cache_and_a_second_run_reuses_it(sandbox):
    sandbox.install(deps())
    tarball, prefix = fake_prebuilt(sandbox)
    (sandbox.bin / "xz").symlink_to(shutil.which("xz"))
    r = sandbox.run("--seed-from", tarball)
    assert r.returncode == 0, r.stderr
    key = subprocess.run(["bash", "-c", f"source {ROOT}/scripts/common.sh; yade_cache_key"], capture_output=True,
                         text=True, check=True).stdout
    assert (prefix / ".yade-nsd-key").read_text() == key
    assert (prefix / "bin" / "marker").exists()
    r2 = sandbox.run("--seed-from", tarball)
    assert r2.returncode == 0 and f"cached in {prefix}" in r2.stderr and "seeding the YADE cache" not in r2.stderr


def test_a_setup_killed_half_way_leaves_no_cache_that_looks_complete(sandbox):
    """Killed after the cache directory got its contents but before the key file: the next run takes it
    for incomplete, removes it and fills it again; what the killed run unpacked elsewhere goes too."""
    sandbox.install(deps())
    tarball, prefix = fake_prebuilt(sandbox)
    (sandbox.bin / "xz").symlink_to(shutil.which("xz"))
    real_mv = shutil.which("mv")
    # an mv that, once it has moved the unpacked copy into place, hangs: the kill comes right there
    (sandbox.bin / "mv").unlink()
    (sandbox.bin / "mv").write_text(f'#!/bin/sh\n{real_mv} "$@" || exit $?\n'
                                    f'case "$2" in "{prefix}") touch "$STATE/moved"; sleep 60 ;; esac\n')
    (sandbox.bin / "mv").chmod(0o755)
    p = subprocess.Popen([str(SETUP_YADE), "--seed-from", str(tarball)], env=sandbox.env(), start_new_session=True,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (sandbox.state / "moved").exists():
        assert p.poll() is None and time.time() < deadline, p.communicate()
        time.sleep(0.1)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert (prefix / "bin" / "marker").exists() and not (prefix / ".yade-nsd-key").exists()
    leftover = sandbox.cache / ".seed.leftover"
    leftover.mkdir()
    (sandbox.bin / "mv").unlink()
    (sandbox.bin / "mv").symlink_to(real_mv)
    r = sandbox.run("--seed-from", tarball)
    assert r.returncode == 0, r.stderr
    assert f"removing incomplete or stale cache {prefix}" in r.stderr
    assert (prefix / ".yade-nsd-key").exists() and (prefix / "bin" / "marker").exists()
    assert not leftover.exists()


def test_two_setups_at_once_fill_the_cache_once(sandbox):
    sandbox.install(deps())
    tarball, prefix = fake_prebuilt(sandbox)
    slow_xz(sandbox, 2)
    procs = [subprocess.Popen([str(SETUP_YADE), "--seed-from", str(tarball)], env=sandbox.env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    errs = [e for _, e in outs]
    assert sum("seeding the YADE cache" in e for e in errs) == 1
    assert sum("waiting for it to finish" in e and "by the setup we waited for" in e for e in errs) == 1
    assert (prefix / ".yade-nsd-key").exists()


@pytest.mark.parametrize("change", ["-DENABLE_MPI=ON", "-DENABLE_OPENMP=OFF"])
def test_a_prebuilt_copy_with_other_options_is_refused(sandbox, change):
    sandbox.install(deps())
    wanted = common("YADE_CMAKE_OPTIONS")
    opts = wanted + " " + change if change.endswith("=ON") and "MPI" in change else wanted.replace("-DENABLE_OPENMP=ON", change)
    tarball, prefix = fake_prebuilt(sandbox, options=opts)
    (sandbox.bin / "xz").symlink_to(shutil.which("xz"))
    r = sandbox.run("--seed-from", tarball)
    assert r.returncode == 1
    assert "records other build options than wanted" in r.stderr and change in r.stderr
    assert not prefix.exists()


def test_the_shipped_prebuilt_copies_records_are_read_as_they_are():
    """The parser of recorded options on the real BUILD-INFO files beside the checkout (when present):
    the GTS and VTK copy records exactly the default options, the minimal copy the pinned ones alone, the MPI copy
    those plus -DENABLE_MPI=ON."""
    shared = ROOT.parent / "shared" / "yade"
    if not (shared / "BUILD-INFO").exists():
        pytest.skip("no ../shared/yade beside this checkout")
    def recorded(f):
        return subprocess.run(["bash", "-c", f"source {ROOT}/scripts/common.sh; recorded_options {f}"],
                              capture_output=True, text=True, check=True).stdout.split()
    pinned = common("YADE_CMAKE_OPTIONS").split()
    assert sorted(recorded(shared / "BUILD-INFO-gts-vtk")) == sorted(wanted_options().split())
    assert sorted(recorded(shared / "BUILD-INFO")) == sorted(pinned)
    assert sorted(recorded(shared / "BUILD-INFO-mpi")) == sorted(pinned + ["-DENABLE_MPI=ON"])
    assert sorted(wanted_options(YADE_NSD_MPI=1).split()) == sorted(pinned + ["-DENABLE_MPI=ON"])


# --- a user's own YADE build ---------------------------------------------------------------------------------

def test_own_yade_build_is_honoured(tmp_path):
    """YADE_NSD_YADE_BUILD points everything at that build: its prefix, its sources and its compile flags
    (a stand-in whose flags lack -DYADE_REAL_BIT=64 makes the plugin's configure name that very file)."""
    build = tmp_path / "mybuild"
    (build / "CMakeFiles" / "pkg_dem.dir").mkdir(parents=True)
    prefix = common("YADE_PREFIX_REAL")  # the cached installation, so that setup gets as far as the plugin
    src = common("YADE_SRC")
    (build / "CMakeCache.txt").write_text(f"CMAKE_INSTALL_PREFIX:PATH={prefix}\nCMAKE_HOME_DIRECTORY:INTERNAL={src}\n")
    flags = build / "CMakeFiles" / "pkg_dem.dir" / "flags.make"
    flags.write_text("CXX_DEFINES = -DYADE_OPENMP -DEIGEN_DONT_ALIGN -DYADE_REAL_BIT=32\nCXX_FLAGS = -O2\n")
    env = {"YADE_NSD_YADE_BUILD": build}
    assert common("YADE_BUILD_INFO", **env) == str(build)
    assert common("YADE_PREFIX_REAL", **env) == prefix and common("YADE_SRC", **env) == src
    r = subprocess.run([str(ROOT / "scripts" / "setup")], env={**os.environ, "YADE_NSD_YADE_BUILD": str(build),
                                                              "YADE_NSD_BUILD": str(tmp_path / "plugin")},
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 1
    assert f"using your own YADE build {build}" in r.stderr
    assert f"{flags} lacks -DYADE_REAL_BIT=64" in " ".join(r.stderr.split())  # cmake wraps lines
