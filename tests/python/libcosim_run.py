"""Runs EpsPlant (FMI 2) in OSP libcosim with the step-input profile and prints the
plant states after every step as JSON to a file. Run as a child process: libcosim ends its own
process on some failures."""

import json
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from plant_oracle import step_value

STATES = ["steeringWheelSpeed", "steeringWheelAngle", "rackSpeed", "rackPosition",
          "torsionBarTorque"]
INPUTS = ["driverTorque", "assistCurrent", "loadCurrent"]


def main(fmu: str, step_ns: int, n_steps: int, out_path: str):
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=step_ns)
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="plant"))
    vrs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manip)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    for name, value in [("steeringWheelSpeedInitial", 0.2), ("steeringWheelAngleInitial", 0.1),
                        ("rackPositionInitial", 0.002)]:
        ex.real_initial_value(idx, vrs[name], value)
    out = []
    for k in range(n_steps):
        t = k * step_ns * 1e-9
        manip.slave_real_values(idx, [vrs[n] for n in INPUTS], [step_value(n, t) for n in INPUTS])
        if not ex.step():
            raise SystemExit(f"libcosim step {k} failed")
        out.append(obs.last_real_values(idx, [vrs[n] for n in STATES]))
    with open(out_path, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4])
