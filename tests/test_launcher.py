# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The launchers open no network port by default, and with --remote listen on 127.0.0.1 only.

Each run starts in its own session; while its script waits, every process of that session (launcher,
batch, shell, job) is inspected through /proc: its socket inodes against the LISTEN entries of
/proc/net/tcp and /proc/net/tcp6.
"""
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

WAITING_SCRIPT = """
import os, time
open(os.environ["LT_READY"], "w").close()
t = time.time()
while not os.path.exists(os.environ["LT_RELEASE"]) and time.time() - t < 120:
    time.sleep(0.05)
"""


def session_pids(sid):
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = open(f"/proc/{d}/stat").read()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[3]) == sid:  # field 6: session id
                out.append(int(d))
    return out


def listening(pids):
    """[(hex local address, port)] of the TCP sockets in LISTEN state held by these processes."""
    inodes = set()
    for pid in pids:
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    target = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in open(table).read().splitlines()[1:]:
            col = line.split()
            if col[3] == "0A" and col[9] in inodes:
                addr, port = col[1].split(":")
                found.append((addr, int(port, 16)))
    return found


LOOPBACK = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1, ::1 as /proc/net/tcp* print them


def run_and_inspect(cmd, tmp_path, cwd=None):
    """Start cmd in a new session, wait for its script to be ready, return (listening sockets, output)."""
    ready, release = tmp_path / "ready", tmp_path / "release"
    env = {**os.environ, "LT_READY": str(ready), "LT_RELEASE": str(release)}
    log = open(tmp_path / "out.log", "w+")
    p = subprocess.Popen(cmd, cwd=cwd or tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.time() + 600  # first use may build the plugin
        while not ready.exists():
            assert p.poll() is None, open(tmp_path / "out.log").read()
            assert time.time() < deadline
            time.sleep(0.1)
        time.sleep(0.5)  # servers start before the script; give threads a moment anyway
        found = listening(session_pids(p.pid))
        release.touch()
        assert p.wait(timeout=120) == 0, open(tmp_path / "out.log").read()
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    log.seek(0)
    return found, log.read()


@pytest.fixture
def script(tmp_path):
    f = tmp_path / "wait.py"
    f.write_text(WAITING_SCRIPT)
    return f


def test_yade_nsd_listens_on_nothing(tmp_path, script):
    found, out = run_and_inspect([str(ROOT / "scripts" / "yade-nsd"), "-n", "-x", str(script)], tmp_path)
    assert found == [], out
    assert "auth cookie" not in out and "XMLRPC" not in out


def test_yade_nsd_remote_binds_loopback_with_a_strong_secret(tmp_path, script):
    found, out = run_and_inspect([str(ROOT / "scripts" / "yade-nsd"), "--remote", "-n", "-x", str(script)], tmp_path)
    assert len(found) == 2, (found, out)  # the prompt and the info server
    assert all(addr in LOOPBACK for addr, _ in found), found
    cookie = out.split("auth cookie `")[1].split("'")[0]
    assert len(cookie) >= 40  # 32 random bytes, url-safe base64; YADE's own: 6 letters of 'yadesucks'


def batch_table(tmp_path, script):
    t = tmp_path / "jobs.table"
    t.write_text("description\nfirst\n")
    return t


@pytest.mark.slow
def test_batch_and_its_jobs_listen_on_nothing(tmp_path, script):
    found, out = run_and_inspect([str(ROOT / "scripts" / "yade-nsd-batch"), "-j", "1", str(batch_table(tmp_path, script)),
                                  str(script)], tmp_path)
    assert found == [], out
    assert "batch status page is off" in out and "done" in out


@pytest.mark.slow
def test_batch_remote_binds_loopback(tmp_path, script):
    found, out = run_and_inspect([str(ROOT / "scripts" / "yade-nsd-batch"), "--remote", "-j", "1",
                                  str(batch_table(tmp_path, script)), str(script)], tmp_path)
    assert len(found) == 2, (found, out)  # the batch page and the job's info server (a job has no prompt)
    assert all(addr in LOOPBACK for addr, _ in found), found
    assert "http://127.0.0.1:" in out
    job_logs = [f.read_text() for f in tmp_path.glob("*.log")]
    assert job_logs and not any("auth cookie" in t for t in job_logs)  # no secret in a job's log


def test_launcher_refuses_an_unexpected_launcher_file(tmp_path):
    """If YADE's launcher changed (no server call where expected), refuse rather than risk open ports."""
    fake = tmp_path / "yade-fake"
    fake.write_text("print('would run')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "py")}
    r = subprocess.run(["/usr/bin/python3", "-m", "yade_nsd.launcher", "yade", str(fake)], env=env,
                       capture_output=True, text=True)
    assert r.returncode != 0 and "refusing to run it" in r.stderr and "would run" not in r.stdout


RELOGIN_SCRIPT = """
import socket, time, yade.runtime
srv = yade.runtime.yade_nsd_prompt
port = srv.server_address[1]

def talk(sock, line=None, wait=1.0):
    if line is not None:
        sock.sendall(line.encode() + b"\\n")
    time.sleep(wait)
    sock.settimeout(0.5)
    out = b""
    try:
        while True:
            chunk = sock.recv(65536)
            if not chunk:
                break
            out += chunk
    except socket.timeout:
        pass
    return out.decode(errors="replace")

a = socket.socket(); a.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1); a.bind(("127.0.0.1", 0))
mine = a.getsockname()[1]
a.connect(("127.0.0.1", port))
first = talk(a)
banner = talk(a, srv.cookie)
ran = talk(a, "print(6 * 7)")
a.sendall(b"exit\\n"); time.sleep(1.0); a.close(); time.sleep(0.5)
print("FIRST", "Enter auth cookie" in first, "RAN", "42" in ran, "FORGOTTEN", srv.authenticated == [])
b = socket.socket(); b.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
try:
    b.bind(("127.0.0.1", mine)); reused = True
except OSError:
    b = socket.socket(); reused = False
b.connect(("127.0.0.1", port))
again = talk(b) + talk(b, "print(6 * 7)", wait=1.5)
print("REUSED", reused, "RAN_WITHOUT_SECRET", "42" in again)
b.close()
"""


@pytest.mark.slow
def test_remote_prompt_asks_for_the_secret_on_every_connection(tmp_path):
    """YADE's own handler remembers authenticated (address, port) pairs for ever: a new connection from
    a reused source port would get a shell without the secret. Ours forgets a login when it ends."""
    f = tmp_path / "relogin.py"
    f.write_text(RELOGIN_SCRIPT)
    r = subprocess.run([str(ROOT / "scripts" / "yade-nsd"), "--remote", "-n", "-x", str(f)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    out = r.stdout
    assert "FIRST True RAN True FORGOTTEN True" in out, out + r.stderr
    assert "REUSED True RAN_WITHOUT_SECRET False" in out, out + r.stderr
