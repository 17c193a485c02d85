"""The compiled master (`eps-run`, tools/run) from Python: `eps.system.simulate(...,
master="native")` sends its rig here.

One `eps-run --serve` process serves each thread of each Python process (started at its
first native run, and again after a fork or a crash), so that threads run rigs in
parallel: the FMUs step in the servers, not under this process's interpreter lock. It connects to a Unix socket this module listens on;
a request is a JSON frame (the system with its variants applied, the FMI version, the
FMU files, the values, the schedule, what to record and watch), the answer a JSON frame
and the recorded values as one block of float64, read straight into a numpy array. The
FMUs stay loaded in the server between runs, so a run costs its instances, its
initialisation and its steps.

An FMU that kills its process (a segfault in a user's FMU) kills the server, not this
process: the run is repeated once in a new server that notes each FMU call in a trace
file, and `Crashed` names the component, the call and the time of the crash.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np

from eps.fmu import ROOT


class Refused(ValueError):
    """The master refused the request before any FMU was instantiated (a name or value that
    does not fit the rig); the message says what and why."""


class Crashed(RuntimeError):
    """An FMU killed the master's process. `component` is the one being called (None when
    the repeated run did not crash), `call` the FMI call, `time` the base step's time."""

    def __init__(self, message: str, component: str | None, call: str | None, time: float | None, signal_name: str):
        super().__init__(message)
        self.component, self.call, self.time, self.signal_name = component, call, time, signal_name


def binary() -> Path:
    """The eps-run command: $EPS_RUN; a copy shipped beside the package (a study's worker,
    bin/eps-run); the one beside this Python (scripts/setup.sh links it into .venv/bin)."""
    if os.environ.get("EPS_RUN"):
        return Path(os.environ["EPS_RUN"])
    for p in (ROOT / "bin" / "eps-run", Path(sys.executable).with_name("eps-run"), ROOT / ".venv" / "bin" / "eps-run"):
        if p.is_file():
            return p
    raise FileNotFoundError("eps-run, the compiled master, is missing: scripts/setup.sh builds it into .venv/bin "
                            "(or set EPS_RUN to its path)")


def _recv_into(conn: socket.socket, view: memoryview) -> None:
    got = 0
    while got < len(view):
        n = conn.recv_into(view[got:])
        if n == 0:
            raise EOFError("the master's connection closed")
        got += n


def _frame(conn: socket.socket) -> bytearray:
    head = bytearray(8)
    _recv_into(conn, memoryview(head))
    (n,) = struct.unpack("<Q", head)
    body = bytearray(n)
    _recv_into(conn, memoryview(body))
    return body


class Server:
    """One `eps-run --serve` process and its connection."""

    def __init__(self):
        self.pid = os.getpid()
        self.folder = tempfile.mkdtemp(prefix="eps-run-")
        path = os.path.join(self.folder, "socket")
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            listener.bind(path)
            listener.listen(1)
            listener.settimeout(30.0)
            # a session of its own: Ctrl-C at a terminal stops this process, which then ends the
            # server by closing the connection, rather than killing a server mid-run
            self.proc = subprocess.Popen([str(binary()), "--serve", path], stdin=subprocess.DEVNULL,
                                         start_new_session=True)
            try:
                self.conn, _ = listener.accept()
            except socket.timeout:
                self.proc.kill()
                raise RuntimeError(f"{binary()} --serve did not connect within 30 s") from None
        finally:
            listener.close()
        self.conn.settimeout(None)
        self.calls = self.request({"op": "ping"})[0].get("calls", [])

    def request(self, req: dict) -> tuple[dict, bytearray | np.ndarray]:
        body = json.dumps(req, allow_nan=False).encode()
        self.conn.sendall(struct.pack("<Q", len(body)) + body)
        header = json.loads(_frame(self.conn))
        head = bytearray(8)
        _recv_into(self.conn, memoryview(head))
        (n,) = struct.unpack("<Q", head)
        data = np.empty(n // 8, dtype="<f8")
        _recv_into(self.conn, memoryview(data).cast("B"))
        return header, data

    def close(self):
        try:
            self.conn.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        shutil.rmtree(self.folder, ignore_errors=True)


# each thread's server, and all of them with their threads (closed at exit, or when their
# thread has ended: a cluster of threads started again and again leaves no servers behind)
_LOCAL = threading.local()
_ALL: list[tuple[threading.Thread, Server]] = []
_ALL_LOCK = threading.Lock()


def _close():
    with _ALL_LOCK:
        for _, s in _ALL:
            if s.pid == os.getpid():
                s.close()
        _ALL.clear()


atexit.register(_close)


def _server() -> Server:
    s = getattr(_LOCAL, "server", None)
    if s is None or s.pid != os.getpid():
        # a forked child has its parent's connection: it gets its own server
        with _ALL_LOCK:
            ended = [(t, x) for t, x in _ALL if not t.is_alive() and x.pid == os.getpid()]
            for pair in ended:
                _ALL.remove(pair)
        for _, x in ended:
            x.close()
        s = _LOCAL.server = Server()
        with _ALL_LOCK:
            _ALL.append((threading.current_thread(), s))
    return s


def _forget(s: Server):
    _LOCAL.server = None
    with _ALL_LOCK:
        _ALL[:] = [(t, x) for t, x in _ALL if x is not s]


def run(req: dict) -> tuple[dict, np.ndarray]:
    """One run: (the answer's header, its recorded values as (rows, columns)). Raises
    Refused for a request the master refuses, Crashed when an FMU kills the master."""
    s = _server()
    try:
        header, data = s.request({"op": "run", **req})
    except (EOFError, ConnectionError):
        code = s.proc.wait()
        s.close()
        _forget(s)
        raise _crash(req, code) from None
    if header["end"] == "refused":
        raise Refused(header["message"])
    cols = len(header["columns"])
    return header, data.reshape(header["rows"], cols) if cols else data.reshape(0, 0)


def _signal_name(code: int) -> str:
    if code < 0:
        try:
            return f"signal {-code}, {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit status {code}"


def _crash(req: dict, code: int) -> Crashed:
    """The crash, named: the run repeated with a trace of the FMU calls in a new server."""
    how = _signal_name(code)
    names = [c["name"] for c in req["system"]["components"]]
    trace = Path(tempfile.mkdtemp(prefix="eps-run-trace-")) / "calls"
    fresh = Server()
    try:
        fresh.request({"op": "run", **req, "trace": str(trace)})
        crashed_again = False
    except (EOFError, ConnectionError):
        crashed_again = True
    finally:
        fresh.close()
    try:
        # "COMPONENT CALL STEP  words": the last call the master made
        last = trace.read_text().split()[:3] if trace.exists() else []
    finally:
        shutil.rmtree(trace.parent, ignore_errors=True)
    if not crashed_again or len(last) < 3:
        return Crashed(f"the compiled master's process died ({how}); run again with a trace, it did not, so the "
                       "FMU that killed it is not known", None, None, None, how)
    component, call, step = map(int, last)
    name = names[component] if component < len(names) else f"component {component}"
    fmu = req.get("fmus", {}).get(name) or f"{req['system']['components'][component]['model']}.fmu"
    what = fresh.calls[call] if call < len(fresh.calls) else f"call {call}"
    t = step * req["system"]["baseStep"]
    return Crashed(f"{name} ({fmu}) crashed the compiled master ({how}) in {what} at t = {t:.3f} s",
                   name, what, t, how)
