"""The parking manoeuvre in a second master: OSP libcosim (libcosimpy, FMI 2 FMUs), with
the connections and the per-simulator step sizes (plant and controller 1 ms, observer
5 ms, driver and front assembly 10 ms) in an OspSystemStructure.xml.

libcosim ends its own process on some failures: run this script as a child process. It
writes `OspSystemStructure.xml` and `parking_osp.json` (one row per 1 ms base step, the
values after that step) into the output folder.

    python tests/scenarios/parking_osp.py OUT_DIR [STOP] [DRIVER_PARAMETERS_JSON]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

import osp_run  # noqa: E402
from parking import INSTANCES  # noqa: E402
from eps import fmu_path  # noqa: E402
from system import Component, Connection, System  # noqa: E402

STEPS = {"plant": 1e-3, "loadController": 1e-3, "observer": 5e-3, "driver": 1e-2, "frontAssembly": 1e-2}
MODELS = {name: model for name, model in INSTANCES.items() if name in STEPS}
CONNECTIONS = [
    ("driver", "driverTorque", "plant", "driverTorque"),
    ("plant", "steeringWheelAngle", "driver", "steeringWheelAngle"),
    ("plant", "steeringWheelSpeed", "driver", "steeringWheelSpeed"),
    ("plant", "rackPosition", "frontAssembly", "rackPosition"),
    ("plant", "rackSpeed", "frontAssembly", "rackSpeed"),
    ("plant", "steeringWheelAngle", "observer", "steeringWheelAngleMeasured"),
    ("plant", "rackPosition", "observer", "rackPositionMeasured"),
    ("frontAssembly", "rackForceReference", "loadController", "rackForceReference"),
    ("observer", "rackForceEstimated", "loadController", "rackForceEstimated"),
    ("loadController", "loadCurrentReference", "plant", "loadCurrent"),
]
# EpsPlant's loadForceGain with the default parameters, −2πη·Nl·kt,l/p
LOAD_FORCE_GAIN = -2 * math.pi * 0.9 * 3 * 0.8 / 0.005
RECORD = {
    "plant": ["steeringWheelAngle", "steeringWheelSpeed", "rackPosition", "rackSpeed",
              "torsionBarTorque", "rackForce"],
    "driver": ["driverTorque"],
    "frontAssembly": ["rackForceReference"],
    "observer": ["driverTorqueEstimated", "rackForceEstimated"],
    "loadController": ["loadCurrentReference"],
}
# the same for the fmpy masters of system.py (parking.run(scheme="jacobi"))
SYSTEM = System("Parking", "Case 1 without the hardware adapter, as run in libcosim", 1e-3, 24.0,
                {n: Component(n, MODELS[n], step) for n, step in STEPS.items()},
                tuple(Connection(*c) for c in CONNECTIONS),
                {"nominal": {"values": {"loadController.loadForceGain": LOAD_FORCE_GAIN}}})
SYSTEM.check()


def system_structure(driver: dict | None = None) -> str:
    initial = {"loadController": {"loadForceGain": LOAD_FORCE_GAIN}, "driver": dict(driver or {})}
    sims = []
    for name, step in STEPS.items():
        init = ""
        if initial.get(name):
            values = "".join(f'\n        <InitialValue variable="{k}"><Real value="{float(v)!r}"/></InitialValue>'
                             for k, v in initial[name].items())
            init = f"\n      <InitialValues>{values}\n      </InitialValues>\n    "
        sims.append(f'    <Simulator name="{name}" source="{fmu_path(MODELS[name], 2).as_uri()}" '
                    f'stepSize="{step!r}">{init}</Simulator>')
    conns = "\n".join(
        f'    <VariableConnection>\n      <Variable simulator="{a}" name="{x}"/>\n'
        f'      <Variable simulator="{b}" name="{y}"/>\n    </VariableConnection>'
        for a, x, b, y in CONNECTIONS)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.001</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
{chr(10).join(sims)}
  </Simulators>
  <Connections>
{conns}
  </Connections>
</OspSystemStructure>
"""


def main(out: Path, stop: float, driver: dict | None = None):
    out.mkdir(parents=True, exist_ok=True)
    xml = out / "OspSystemStructure.xml"
    xml.write_text(system_structure(driver))
    osp_run.main(xml, out / "parking_osp.json", stop, 1, RECORD)


if __name__ == "__main__":
    main(Path(sys.argv[1]), float(sys.argv[2]) if len(sys.argv) > 2 else 24.0,
         json.loads(sys.argv[3]) if len(sys.argv) > 3 else None)
