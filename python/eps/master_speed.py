"""The masters' speed, in the same rounds (a benchmark, not a test: this machine is shared and
absolute speeds drift, so the masters alternate within each round):

- a Case 1 study row (`montecarlo.run_row`, the nominal draw: new instances, the run, its
  limits every 10 ms, its figures) in the fmpy master and in the compiled one, beside the
  compiled master's stepping alone (its loop of doStep, get and set calls: the FMUs' own
  cost), and ecos on the rig built from systems/parking.toml (its init and steps, and the
  whole run with its CSV writer read back);
- a neuromuscular Case 2 run along the whole track (`cornering.run`, the shipped curve);
- an on-centre amplitude search (`on_centre.measure`, the shipped curve);
- with `--study N`, a whole study of N Case 1 runs (`eps-montecarlo --runs N --workers 2
  --no-plots`, a process of its own: the interpreter's start, the cluster's and the
  nominal run included), in both masters.

Prints each figure's median and the ratios.

    eps-master-speed [--rounds R] [--fmi 2|3] [--study N] [--no-ecos]
"""

from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from eps.fmu import fmu_path
from eps import cornering, montecarlo, on_centre, parking
from eps.ecos_run import own_tmpdir
from eps.system import System
from eps.cli import RUN, group, parser

# what a Case 1 row's figures are computed from (parking.errors)
RECORD = ["plant.steeringWheelAngle", "plant.rackPosition", "plant.rackForce", "plant.driverTorque",
          "frontAssembly.rackForceReference", "observer.driverTorqueEstimated",
          "observer.rackForceEstimated", "observer.steeringWheelAngleEstimated",
          "observer.rackPositionEstimated", "driver.steeringWheelAngleReference"]


def ecos_run(system: System, version: int, scratch: str) -> tuple[float, float, dict]:
    """(whole run s, init and steps s, {signal: values})."""
    from ecospy import EcosSimulation, EcosSimulationStructure

    start = time.perf_counter()
    st = EcosSimulationStructure()
    sim = None
    try:
        for c in system.components.values():
            st.add_model(c.name, str(fmu_path(c.model, version)), c.step)
        for c in system.connections:
            st.make_real_connection(f"{c.source}::{c.output}", f"{c.target}::{c.input}")
        st.add_parameter_set("run", {k.replace(".", "::", 1): v
                                     for k, v in system.flat_parameters("nominal", None).items()})
        sim = EcosSimulation(structure=st, step_size=system.base_step)
        csv = os.path.join(scratch, "record.csv")
        sim.add_csv_writer(csv, identifiers=[r.replace(".", "::", 1) for r in RECORD])
        engine = time.perf_counter()
        if not sim.init(parameter_set="run"):
            raise RuntimeError("ecos could not initialise Case 1 with the nominal set")
        sim.step(round(system.stop_time / system.base_step))
        sim.terminate()
        engine = time.perf_counter() - engine
    finally:
        if sim is not None:
            sim.free()
        st.free()
    data = np.genfromtxt(csv, delimiter=",", names=True)
    signals = {name: data[name] for name in data.dtype.names}
    return time.perf_counter() - start, engine, signals


def timed(f, *args, **kw) -> tuple[float, object]:
    t = time.perf_counter()
    r = f(*args, **kw)
    return time.perf_counter() - t, r


def row(task: dict) -> dict:
    r = montecarlo.run_row(task)
    if r["outcome"] != "ok":
        raise SystemExit(f"the {task['master']} row ended {r['outcome']}: {r['reason']}")
    return r


def study(master: str, runs: int, version: int) -> dict[str, float]:
    """A whole study in its own process: its wall time, and the parts it reports."""
    with tempfile.TemporaryDirectory(prefix="eps-master-speed-") as out:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "eps.montecarlo", "--runs", str(runs), "--workers", "2",
                            "--no-plots", "--no-progress", "--fmi", str(version), "--master", master,
                            "--out", os.path.join(out, "study")], capture_output=True, text=True)
        wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"the {master} study failed:\n{p.stdout}{p.stderr}")
    parts = {k: float(v) for k, v in re.findall(r"(\w+) ([0-9.]+) s", p.stdout.split("time: ")[-1])}
    return {"whole": wall, **parts, "start": wall - sum(parts.values())}


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--rounds", type=int, default=5)
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, RUN).add_argument("--study", type=int, default=0, metavar="N",
                    help="also a whole study of N Case 1 runs in each master, once per round")
    group(ap, RUN).add_argument("--no-ecos", action="store_true", help="leave ecos out")
    args = ap.parse_args(argv)
    system = System.load("parking")
    nominal = montecarlo.Study(runs=1, spread=0.0, noise="off", fmi=args.fmi)
    task = {m: montecarlo.plan(nominal, montecarlo.nominal_values(nominal), m)[0] for m in ("fmpy", "native")}
    neuromuscular = dict(driver={"driverMode": cornering.DRIVERS["neuromuscular"]}, assist={},
                         limits={"lateralError": 1.5})
    times: dict[str, list[float]] = {}

    def note(name: str, value: float):
        times.setdefault(name, []).append(value)

    # a first native run of each: the server started, the FMUs unzipped and loaded
    row(task["native"])
    cornering.run("nominal", args.fmi, stop=1.0, master="native", **neuromuscular)
    on_centre.measure(args.fmi, assist={}, master="native")
    with own_tmpdir() as scratch:
        for k in range(args.rounds):
            order = ("fmpy", "native") if k % 2 == 0 else ("native", "fmpy")
            for m in order:
                note(f"Case 1 row, {m}", timed(row, task[m])[0])
                if m == "native":
                    _, wall = parking.run("nominal", args.fmi, master="native", params=task["native"]["params"])
                    note("Case 1, the compiled master's stepping", wall)
                note(f"Case 2 neuromuscular, {m}", timed(cornering.run, "nominal", args.fmi, master=m,
                                                         **neuromuscular)[0])
                note(f"on-centre measure, {m}", timed(on_centre.measure, args.fmi, assist={}, master=m)[0])
            if not args.no_ecos:
                whole, engine, _ = ecos_run(system, args.fmi, scratch)
                note("Case 1, ecos run", whole)
                note("Case 1, ecos init + steps", engine)
            if args.study:
                for m in order:
                    for part, value in study(m, args.study, args.fmi).items():
                        note(f"study of {args.study}, {m}: {part}", value)
            print(f"round {k + 1} of {args.rounds} done", file=sys.stderr, flush=True)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"FMI {args.fmi}, {args.rounds} rounds (the masters alternate), median wall per run [s]:")
    for k, v in times.items():
        print(f"  {k:46s} {med[k]:9.4f}   ({', '.join(f'{x:.4f}' for x in v)})")
    ratios = [("Case 1 row: fmpy / native", med["Case 1 row, fmpy"] / med["Case 1 row, native"]),
              ("Case 1 row: native / the stepping", med["Case 1 row, native"]
               / med["Case 1, the compiled master's stepping"]),
              ("Case 2 neuromuscular: fmpy / native", med["Case 2 neuromuscular, fmpy"]
               / med["Case 2 neuromuscular, native"]),
              ("on-centre measure: fmpy / native", med["on-centre measure, fmpy"] / med["on-centre measure, native"])]
    if not args.no_ecos:
        ratios.append(("Case 1: ecos run / native row", med["Case 1, ecos run"] / med["Case 1 row, native"]))
    if args.study:
        ratios.append((f"study of {args.study}: fmpy / native", med[f"study of {args.study}, fmpy: whole"]
                       / med[f"study of {args.study}, native: whole"]))
    for name, r in ratios:
        print(f"  {name:46s} {r:9.1f}")
    return med


if __name__ == "__main__":
    main()
