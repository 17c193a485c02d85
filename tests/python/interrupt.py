"""Ctrl-C in the middle of a command, for the tests of resuming: SIGINT to the command's
process group once its output file has some rows, SIGINT's default action restored in it. A fast command can end between two
looks at the file; such a try proves nothing, and is made again from an empty folder."""

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path


def interrupted(cmd: list[str], out: Path, table: str, rows: int, attempts: int = 5):
    """Runs `cmd` (which writes `out`/`table`) and interrupts it once the table has `rows`
    rows under its header; returns (returncode, stdout, stderr) of a run that was still
    going when interrupted."""
    for _ in range(attempts):
        shutil.rmtree(out, ignore_errors=True)
        # SIGINT as a terminal's user has it: a test run started in the background of a
        # shell without job control inherits it ignored
        p = subprocess.Popen([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        deadline = time.monotonic() + 120
        f = out / table
        while time.monotonic() < deadline and p.poll() is None:
            if f.exists() and len(f.read_text().splitlines()) > rows:
                break
            time.sleep(0.002)
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
            stdout, stderr = p.communicate(timeout=60)
            return p.returncode, stdout, stderr
        p.communicate()
    raise AssertionError(f"{cmd[0]} ended {attempts} times before it had {rows} rows to interrupt")
