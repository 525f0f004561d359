# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Run YADE's own launcher (``yade`` or ``yade-batch``) without opening the machine to the network.

YADE 2025.2.0's launcher starts, in every non-MPI run, a Python prompt on 0.0.0.0:9000 (guarded by a
6-letter cookie drawn from 'yadesucks': at most 60 480 values) and an XML-RPC info server on 0.0.0.0:21000
with no authentication (its ``stop()`` stops the run); ``yade-batch`` serves its job page, whose links
stop jobs, on 0.0.0.0:9080. A benchmark on a shared or cloud machine would hand out a Python shell.

This runner executes the unmodified launcher file of the cached YADE with those calls replaced:

* by default nothing listens on any port;
* with ``--remote`` (or ``YADE_NSD_REMOTE=1``, which batch jobs inherit) the same servers run, bound to
  127.0.0.1 only, the prompt behind a 32-byte random secret (``secrets``) asked on every connection, so
  that the batch page can still follow its jobs (batch jobs serve only the info server: no prompt, no
  secret in their logs).

Used by ``scripts/yade-nsd`` and ``scripts/yade-nsd-batch``; run as
``python3 -m yade_nsd.launcher {yade|batch} LAUNCHER [--remote] ARGS...`` (``--remote`` first).. Imports nothing of YADE before
the launcher does (OpenMP settings must precede the first ``import yade``).
"""
import builtins
import os
import sys
import types

LOOPBACK = "127.0.0.1"
REMOTE_ENV = "YADE_NSD_REMOTE"

# The one call in each launcher that opens ports; each must occur exactly once in the pinned YADE's file.
_SERVER_CALLS = {
    "yade": "\tyade.remote.runServers()\n",
    "batch": "\nrunHttpStatsServer()\n",
}
_REPLACEMENTS = {
    "yade": "\t__yade_nsd_servers__()\n",
    "batch": "\n__yade_nsd_batch_page__(globals())\n",
}


def remote_requested():
    return os.environ.get(REMOTE_ENV, "") not in ("", "0")


def _bind_first_free(make, first, last):
    """The server made by make(port) on the first free port in [first, last]."""
    import socket
    for port in range(first, last + 1):
        try:
            return make(port), port
        except socket.error:
            continue
    raise RuntimeError("no free port on %s in %d-%d" % (LOOPBACK, first, last))


def serve_loopback():
    """YADE's Python prompt and XML-RPC info server, on 127.0.0.1 only, the prompt behind a strong secret.

    The info line has the exact form yade-batch parses ('XMLRPC info provider on <url>')."""
    import secrets
    import socketserver
    from xmlrpc.server import SimpleXMLRPCServer
    import yade.remote
    import yade.runtime
    class PromptAskingEveryTime(yade.remote.PythonConsoleSocketEmulator):
        """YADE's prompt handler, but a connection's login ends with it: YADE's keeps every authenticated
        (address, port) for ever, so a later connection from a reused source port would skip the secret."""

        def _forget(self):
            self.server.authenticated = [a for a in self.server.authenticated if a != self.client_address]

        def setup(self):
            self._forget()
            super().setup()

        def finish(self):
            self._forget()
            super().finish()

    if os.environ.get("YADE_BATCH") is None:  # a batch job needs only the info server, not a shell
        prompt, pport = _bind_first_free(lambda p: socketserver.ThreadingTCPServer((LOOPBACK, p), PromptAskingEveryTime),
                                         9000, 9999)
        prompt.cookie = secrets.token_urlsafe(32)
        prompt.authenticated = []
        yade.runtime.cookie = prompt.cookie
        yade.runtime.yade_nsd_prompt = prompt  # for tests
        yade.remote._runInBackground(prompt.serve_forever)
        sys.stderr.write("TCP python prompt on %s:%d, auth cookie `%s'\n" % (LOOPBACK, pport, prompt.cookie))
    info, iport = _bind_first_free(
        lambda p: SimpleXMLRPCServer((LOOPBACK, p), logRequests=False, allow_none=True), 21000, 21999)
    info.register_instance(yade.remote.InfoProvider())
    yade.remote._runInBackground(info.serve_forever)
    print("XMLRPC info provider on http://%s:%d" % (LOOPBACK, iport))
    sys.stdout.flush()


def _servers():
    if remote_requested():
        serve_loopback()


def _batch_page(batch_globals):
    """yade-batch's job page on 127.0.0.1 (with --remote), otherwise none."""
    if not remote_requested():
        print("yade-nsd: the batch status page is off (scripts/yade-nsd-batch --remote serves it on %s)" % LOOPBACK)
        return
    import _thread
    from http.server import HTTPServer
    server, port = _bind_first_free(lambda p: HTTPServer((LOOPBACK, p), batch_globals["HttpStatsServer"]), 9080, 10999)
    _thread.start_new_thread(server.serve_forever, ())
    print("http://%s:%d shows batch summary" % (LOOPBACK, port))


def patched_source(kind, path):
    """The launcher's source with its server call replaced; an error if the file is not the expected one."""
    with open(path) as f:
        src = f.read()
    call = _SERVER_CALLS[kind]
    n = src.count(call)
    if n != 1:
        raise RuntimeError("%s: expected the line %r exactly once, found it %d times: not the YADE launcher this "
                           "project is pinned to; refusing to run it (it might open network ports)" % (path, call.strip(), n))
    return src.replace(call, _REPLACEMENTS[kind])


def run(kind, path, args):
    """Execute the launcher at path as __main__ with sys.argv = [path] + args."""
    if args[:1] == ["--remote"]:  # only as the first argument: later ones may be the script's own
        args = args[1:]
        os.environ[REMOTE_ENV] = "1"  # batch jobs inherit it
    code = compile(patched_source(kind, path), path, "exec")
    main = types.ModuleType("__main__")
    main.__file__ = path
    main.__builtins__ = builtins  # the module, as in a real __main__ (YADE's C++ reads __builtins__.float)
    main.__yade_nsd_servers__ = _servers
    main.__yade_nsd_batch_page__ = _batch_page
    sys.modules["__main__"] = main
    sys.argv = [path] + list(args)
    exec(code, main.__dict__)


def main(argv):
    if len(argv) < 2 or argv[0] not in _SERVER_CALLS:
        sys.exit("usage: python3 -m yade_nsd.launcher {yade|batch} LAUNCHER [--remote] ARGS...")
    run(argv[0], argv[1], argv[2:])


if __name__ == "__main__":
    main(sys.argv[1:])
