"""The parking manoeuvre in a second master: OSP libcosim (libcosimpy, FMI 2 FMUs) on the
system structure the packaging writes from systems/parking.toml
(fmus/osp/parking/OspSystemStructure.<set>.xml: the six FMUs, their connections, a step
size per simulator, a parameter set as initial values).

libcosim's fixed-step algorithm is a Jacobi schedule: an output reaches its target one
step of its source later, which puts 10 ms more into the driver's arm loop, and the stiff
default arm is unstable with it. So the set run here by default is the description's
`softArm` (K = 50 N·m/rad, B = 1 N·m·s/rad); `parking.run(scheme="jacobi")` runs the same
set in the fmpy Jacobi master of system.py.

libcosim ends its own process on some failures: run this script as a child process. It
writes `parking_osp.json` (one row per 1 ms base step, the values after that step) into
the output folder.

    python -m eps.parking_osp OUT_DIR [STOP] [SET]
"""

from __future__ import annotations

import sys
from pathlib import Path


from eps import osp_run
from eps.fmu import ROOT

JACOBI_SET = "softArm"
RECORD = {
    "plant": ["steeringWheelAngle", "steeringWheelSpeed", "rackPosition", "rackSpeed",
              "torsionBarTorque", "rackForce"],
    "driver": ["driverTorque"],
    "frontAssembly": ["rackForceReference"],
    "observer": ["driverTorqueEstimated", "rackForceEstimated"],
    "loadController": ["loadCurrentReference"],
    "hardwareAdapter": ["loadCurrent", "steeringWheelAngleMeasured"],
}


def osp_file(set_name: str = JACOBI_SET) -> Path:
    """The packaged system structure of a parameter set of systems/parking.toml."""
    from eps.rig import PARKING as SYSTEM

    if set_name not in SYSTEM.parameter_sets:
        raise SystemExit(f"parameter set '{set_name}': systems/parking.toml has {', '.join(SYSTEM.parameter_sets)}")
    first = next(iter(SYSTEM.parameter_sets))
    name = "OspSystemStructure.xml" if set_name == first else f"OspSystemStructure.{set_name}.xml"
    path = ROOT / "fmus" / "osp" / "parking" / name
    if not path.exists():
        raise SystemExit(f"{path} is missing: run `cargo run --release --bin package` first")
    return path


def run_jacobi(variant: str, version: int, stop: float, driver: dict):
    """The schedule of OSP libcosim's fixed-step algorithm (`system.jacobi`) on
    systems/parking.toml with the description's `softArm` set (parking_osp.py runs its
    packaged OSP file in libcosim): at each 1 ms base step every FMU that is due steps from
    the inputs it has; then each FMU that just completed a step has its outputs transferred
    to the inputs it feeds. So an output is seen one step of its source later than in the
    Gauss-Seidel schedule of `run`, and the stiff default arm is unstable with it."""
    from eps import system
    from eps.rig import PARKING as SYSTEM

    if variant != "nominal":
        raise ValueError("the Jacobi schedule is provided for the nominal plant (its softArm set)")
    slaves = system.open_slaves(SYSTEM, version)
    try:
        system.initialise(SYSTEM, slaves, JACOBI_SET, {"driver": driver})
        return system.jacobi(SYSTEM, slaves, stop, RECORD)
    finally:
        system.close(slaves)


def main(out: Path, stop: float, set_name: str = JACOBI_SET):
    out.mkdir(parents=True, exist_ok=True)
    osp_run.main(osp_file(set_name), out / "parking_osp.json", stop, 1, RECORD)


if __name__ == "__main__":
    main(Path(sys.argv[1]), float(sys.argv[2]) if len(sys.argv) > 2 else 24.0,
         sys.argv[3] if len(sys.argv) > 3 else JACOBI_SET)
