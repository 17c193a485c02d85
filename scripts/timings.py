"""The wall times the pages quote for the commands, measured: each command of COMMANDS run
--rounds times, interleaved (round 1 runs each once, then round 2 ...), since a shared
machine's speed drifts. Prints the table with the date, the machine and the steal time the
hypervisor took meanwhile; with --write it is also docs/timings.md, which the pages cite.

    .venv/bin/python scripts/timings.py [--rounds 3] [--write]

A benchmark, not a test: not part of the test command."""

import argparse
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
# (what, the command's arguments after .venv/bin/, the scenario's page)
COMMANDS = [
    ("Case 1, nominal (fmpy)", ["eps-parking"], "parking.md"),
    ("Case 2, nominal (fmpy)", ["eps-cornering"], "cornering.md"),
    ("Case 2, nominal (compiled master)", ["eps-cornering", "--master", "native"], "cornering.md"),
    ("assisted Case 1, every law", ["eps-assisted-parking"], "assisted_parking.md"),
    ("assisted Case 2, every driver and law", ["eps-assisted-cornering"], "assisted_parking.md"),
    ("on-centre weave, assist off", ["eps-on-centre"], "on_centre.md"),
    ("Monte Carlo, 200 Case 1 runs on 2 workers", ["eps-montecarlo", "--workers", "2", "--no-plots", "--no-progress"],
     "montecarlo.md"),
    ("calibration to the light target", ["eps-calibrate", "--targets", "{light}", "--no-progress"], "calibration.md"),
]
PAGE = ROOT / "docs" / "timings.md"


def steal() -> float:
    """Seconds of steal time so far, all CPUs (/proc/stat; USER_HZ is 100)."""
    fields = Path("/proc/stat").read_text().split("\n")[0].split()
    return int(fields[8]) / 100.0 if len(fields) > 8 else 0.0


def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor() or "unknown CPU")
    mem = int(next(line.split()[1] for line in Path("/proc/meminfo").read_text().splitlines()
                   if line.startswith("MemTotal"))) / 2**20
    return f"{os.cpu_count()} cores of {cpu}, {mem:.0f} GiB, Linux {platform.release()}"


def light_targets(folder: Path) -> Path:
    """The light target of docs/calibration.md, the page's first TOML block, as a user copies it."""
    block = re.search(r"```toml\n(.*?)```", (ROOT / "docs" / "calibration.md").read_text(), flags=re.S).group(1)
    path = folder / "light.toml"
    path.write_text(block)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--write", action="store_true", help=f"also write {PAGE.relative_to(ROOT)}")
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error(f"--rounds {args.rounds}: at least 1")
    times: dict[str, list[float]] = {what: [] for what, _, _ in COMMANDS}
    started = datetime.datetime.now(datetime.timezone.utc)
    stolen = steal()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        light = light_targets(tmp)
        for r in range(args.rounds):
            for i, (what, argv_, _) in enumerate(COMMANDS):
                out = tmp / f"r{r}c{i}"
                cmd = [str(BIN / argv_[0]), *[a.format(light=light) for a in argv_[1:]], "--out", str(out)]
                t0 = time.perf_counter()
                p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
                dt = time.perf_counter() - t0
                if p.returncode != 0:
                    print(f"{' '.join(argv_)} failed (exit {p.returncode}):\n{p.stderr}", file=sys.stderr)
                    return 1
                times[what].append(dt)
                print(f"round {r + 1}/{args.rounds}: {what}: {dt:.1f} s", file=sys.stderr, flush=True)
    hours = (datetime.datetime.now(datetime.timezone.utc) - started).total_seconds() / 3600
    lines = [
        "# How long the commands take",
        "",
        f"Written by `scripts/timings.py` (`.venv/bin/python scripts/timings.py --rounds {args.rounds} --write`),",
        f"which runs each command {args.rounds} times, interleaved, and gives the range; re-run it to",
        "have your machine's figures. Each is the whole command, the interpreter's start, the",
        "imports and the plots included; the pages of the scenarios say what each computes.",
        "",
        f"- measured: {started:%Y-%m-%d %H:%M} UTC, {hours * 60:.0f} min in all",
        f"- machine: {machine()}",
        f"- steal time meanwhile: {steal() - stolen:.1f} s of CPU time taken by the hypervisor",
        "",
        "| what | command | wall time, min – max [s] | median [s] | page |",
        "|---|---|---|---|---|",
    ]
    for what, argv_, pages in COMMANDS:
        t = times[what]
        shown = " ".join(a.replace("{light}", "light.toml") for a in argv_)
        lines.append(f"| {what} | `{shown}` | {min(t):.1f} – {max(t):.1f} | {statistics.median(t):.1f} | "
                     f"[{pages.removesuffix('.md')}]({pages}) |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        PAGE.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
