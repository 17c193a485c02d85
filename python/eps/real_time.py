"""Real-time pacing on this machine, a benchmark (not a test: on a shared machine its stalls
decide the worst case). Case 1 (systems/parking.toml) with the HardwareAdapter's `udp`
backend against rig-emulator on loopback, lockstep, for --seconds each:

* the compiled master pacing every base step (`eps-run --realtime`): sleeping until 250 µs
  before each deadline and then spinning, and, for comparison, only sleeping;
* the adapter pacing its own periods (`realTimePacing = true`, eps-run not pacing), which
  reports its lateness when it terminates;

each under ordinary scheduling and, where this process may (root or CAP_SYS_NICE), under
SCHED_FIFO (`--priority`, for eps-run and the emulator alike). Every run prints its lateness
line (percentiles to the 1 µs bin, the maximum, the overruns: later than half a period) and
the steal time the hypervisor took from this machine meanwhile.

    eps-real-time [--seconds 30] [--priority 50] [--port 20300]
"""

from __future__ import annotations

import os
import re
import subprocess
import time

from eps.fmu import ROOT
from eps.native import binary
from eps.parking_udp import emulator
from eps.cli import RUN, group, parser

TICK = os.sysconf("SC_CLK_TCK")


def steal() -> float:
    """Seconds of steal time so far, all CPUs (/proc/stat)."""
    with open("/proc/stat") as f:
        fields = f.readline().split()
    return float(fields[8]) / TICK


def may_raise_priority() -> bool:
    p = subprocess.run(["chrt", "-f", "1", "true"], capture_output=True)
    return p.returncode == 0


def one(seconds: float, pacing: str, priority: int | None, port: int) -> tuple[str, float]:
    """One run: (the lateness line, steal seconds during it)."""
    pri = ["--priority", str(priority)] if priority else []
    emu = subprocess.Popen([str(emulator()), "--listen", f"127.0.0.1:{port}", "--adapter", f"127.0.0.1:{port + 1}",
                            "--idle-exit", "2", *pri], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = emu.stdout.readline()
        if "listening" not in line:
            raise RuntimeError(f"rig-emulator did not start: {line}{emu.stderr.read()}")
        args = [str(binary()), str(ROOT / "systems" / "parking.toml"), "--stop", str(seconds),
                "--param", "hardwareAdapter.backend=2", "--param", f"hardwareAdapter.udpRemote=127.0.0.1:{port}",
                "--param", f"hardwareAdapter.udpLocal=127.0.0.1:{port + 1}",
                "--param", "hardwareAdapter.watchdogTimeout=1", "--record", "plant.rackPosition", *pri]
        if pacing == "adapter":
            args += ["--param", "hardwareAdapter.realTimePacing=true", "--verbose"]
        else:
            args += ["--realtime", "--pacing", pacing]
        before = steal()
        p = subprocess.run(args, capture_output=True, text=True, timeout=seconds + 60)
        stolen = steal() - before
    finally:
        try:
            emu.wait(timeout=10)
        except subprocess.TimeoutExpired:
            emu.kill()
    if p.returncode != 0:
        raise RuntimeError(f"eps-run failed:\n{p.stdout}{p.stderr}")
    text = p.stdout + p.stderr
    found = re.search(r"(\d+ (base steps|periods): lateness .*)", text)
    if not found:
        raise RuntimeError(f"no lateness line in:\n{text}")
    return found.group(1), stolen


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--seconds", type=float, default=30.0, help="simulated (and wall) time of each run")
    group(ap, RUN).add_argument("--priority", type=int, default=50, help="the SCHED_FIFO priority of the second series")
    group(ap, RUN).add_argument("--port", type=int, default=20300, help="the emulator's port (the adapter's is the next)")
    args = ap.parse_args(argv)
    if not emulator().exists():
        ap.error(f"rig-emulator is missing ({emulator()}): scripts/setup.sh builds it into .venv/bin")
    if not (0 < args.seconds <= 3600):
        ap.error(f"--seconds {args.seconds}: expected (0, 3600]")
    priorities: list[int | None] = [None]
    if may_raise_priority():
        priorities.append(args.priority)
    else:
        print("(this process may not raise its scheduling priority: the SCHED_FIFO series is left out)")
    print(f"Case 1 over UDP against rig-emulator, {args.seconds:g} s each, on {os.cpu_count()} CPUs:")
    results = []
    for priority in priorities:
        for pacing in ("spin", "sleep", "adapter"):
            what = {"spin": "eps-run --realtime (sleep, then spin)", "sleep": "eps-run --realtime --pacing sleep",
                    "adapter": "the adapter's realTimePacing"}[pacing]
            sched = f"SCHED_FIFO {priority}" if priority else "ordinary scheduling"
            line, stolen = one(args.seconds, pacing, priority, args.port)
            print(f"  {what}, {sched}: {line}; steal {1e3 * stolen:.0f} ms", flush=True)
            results.append((pacing, priority, line, stolen))
            time.sleep(0.5)
    return results


if __name__ == "__main__":
    main()
