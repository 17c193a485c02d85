"""A Case 1 run's wall time in the fmpy master and in ecos, in the same rounds (a benchmark,
not a test; this machine is shared and absolute speeds drift, so the masters alternate).

- fmpy: one Monte Carlo row as a study's worker computes it (`montecarlo.run_row`, the
  nominal draw): new instances, the run, its limits every 10 ms, its figures.
- ecos: the rig built from systems/parking.toml (components, steps, connections, the
  nominal set as a parameter set of its own), run to the stop time with its CSV writer
  recording the signals a row's figures need, and the file read back. Also the time of
  ecos's `init` and steps alone: what no ecos row can go below.

Prints the median of each and the ratios.

    eps-master-speed [--rounds R] [--fmi 2|3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import eps
from eps import montecarlo
from eps.ecos_run import own_tmpdir
from eps.system import System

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
            st.add_model(c.name, str(eps.fmu_path(c.model, version)), c.step)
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--fmi", type=int, choices=[2, 3], default=2)
    args = ap.parse_args(argv)
    system = System.load("parking")
    study = montecarlo.Study(runs=1, spread=0.0, noise="off", fmi=args.fmi)
    task = montecarlo.plan(study, montecarlo.nominal_values(study))[0]
    times: dict[str, list[float]] = {"fmpy row": [], "ecos run": [], "ecos init + steps": []}
    with own_tmpdir() as scratch:
        for _ in range(args.rounds):
            t = time.perf_counter()
            row = montecarlo.run_row(task)
            times["fmpy row"].append(time.perf_counter() - t)
            if row["outcome"] != "ok":
                raise SystemExit(f"the fmpy row ended {row['outcome']}: {row['reason']}")
            whole, engine, signals = ecos_run(system, args.fmi, scratch)
            times["ecos run"].append(whole)
            times["ecos init + steps"].append(engine)
    wheel = next(v for k, v in signals.items() if "steeringWheelAngle" in k and "Estimated" not in k
                 and "Reference" not in k)
    print(f"Case 1 ({system.stop_time:g} s simulated), FMI {args.fmi}, {args.rounds} rounds, median wall per run:")
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in times.items():
        print(f"  {k:18s} {med[k]:.3f} s   ({', '.join(f'{x:.3f}' for x in v)})")
    print(f"  fmpy row / ecos run: {med['fmpy row'] / med['ecos run']:.2f}; "
          f"fmpy row / ecos init + steps: {med['fmpy row'] / med['ecos init + steps']:.2f}")
    print(f"  the same manoeuvre: ecos's wheel to {np.max(np.abs(wheel)):.4f} rad")
    return med


if __name__ == "__main__":
    main()
