"""The rig's pieces the scenarios share (a layer above the masters, below the scenarios):
the four rigs of systems/*.toml (Cases 1 and 2, each unassisted and with the
AssistController) and their variants (the rack load straight from FrontAssembly), the
assistance laws' torque sources as the assisted rigs' sets give them, the recorded outputs,
the limits, and the figures and the CSV every scenario writes."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from eps.cli import LAW, group
from eps.fmu import start_values
from eps.system import Limit, System

PARKING = System.load("parking")
CORNERING = System.load("cornering")
# the same rigs with the AssistController in its place (systems/assisted_*.toml)
ASSISTED_PARKING = System.load("assisted_parking")
ASSISTED_CORNERING = System.load("assisted_cornering")
# the observer's samples, in base steps (5 ms / 1 ms)
OBSERVER_EVERY = PARKING.every("observer")

# ---- recorded outputs --------------------------------------------------------------------

PLANT_OUT = ["steeringWheelAngle", "steeringWheelSpeed", "rackPosition", "rackSpeed",
             "torsionBarTorque", "rackForce"]
OBS_OUT = ["steeringWheelSpeedEstimated", "steeringWheelAngleEstimated", "rackSpeedEstimated",
           "rackPositionEstimated", "driverTorqueEstimated", "rackForceEstimated"]
ADAPTER_OUT = ["loadCurrent", "assistCurrent", "steeringWheelAngleMeasured", "steeringWheelSpeedMeasured",
               "rackPositionMeasured", "rackSpeedMeasured", "torsionBarTorqueMeasured",
               "loadCurrentMeasured", "assistCurrentMeasured"]

# ---- the rigs' variants ------------------------------------------------------------------

# the rack load without the load loop: FrontAssembly's reference itself on the rack
DIRECT = {"add": ["frontAssembly.rackForceReference -> plant.rackForceExternal"],
          "values": {"plant.rackLoad": 2}}


def cornering_system(load: str = "motor", assisted: bool = False) -> System:
    """The rig of systems/cornering.toml (`motor`, the paper's), or with the rack load
    straight from FrontAssembly (`direct`); `assisted`: systems/assisted_cornering.toml's
    (the AssistController in, the driver stepped at 1 ms for its neuromuscular arm)."""
    s = ASSISTED_CORNERING if assisted else CORNERING
    if load == "direct":
        return s.variant(**DIRECT)
    if load != "motor":
        raise ValueError(f"load '{load}': expected motor or direct")
    return s


def linear_assist(gain: float, folder: Path, adapted: bool = True) -> tuple[dict, dict]:
    """A boost of `gain` times the input torque at every speed, as a boost table written
    into `folder`, and the driver's gains for it: ({AssistController parameters},
    {Driver parameters}). With `adapted`, Ka, Kc and KD are the defaults divided by
    1 + gain, so that the driver's torque times the steering's gain is as unassisted."""
    if not (np.isfinite(gain) and 0.0 <= gain <= 10.0):
        raise ValueError(f"assist gain {gain}: expected a number in [0, 10]")
    # absolute: the FMU resolves a relative file name in its own resources folder
    table = (Path(folder) / f"linear_boost_{gain:g}.csv").resolve()
    table.write_text("# a linear boost: assist = gain x input torque at every speed\n"
                     "torque \\ speed [m/s], 0, 100\n0, 0, 0\n"
                     f"100, {100 * gain!r}, {100 * gain!r}\n")
    defaults = start_values("Driver")
    driver = {g: defaults[g] / (1.0 + gain) for g in DRIVER_GAINS} if adapted else {}
    return {"boostTable": str(table)}, driver

# ---- assistance laws and torque sources --------------------------------------------------

def _set_values(name: str) -> dict[str, dict]:
    """An assisted-parking set's values, by component (its base's under its own)."""
    return ASSISTED_PARKING.parameters(name, lambda c, n: start_values(ASSISTED_PARKING.components[c].model)[n])


# The torque sources as the assisted rigs' sets give them (sensor: nominal, the default).
# The virtual torque sensor needs the Observer at the assist's rate (its set's `steps`,
# with its reasons): at its 5 ms the estimate lags the twist by 5-10 ms, and the linearised
# hands-free loop then holds a boost slope of 3 at most (assisted_parking.py), against the
# shipped curve's 24; at 1 ms, 33.
ASSIST_SOURCES = {"off": None, "sensor": {}, "estimate": _set_values("estimate")["assistController"],
                  "virtual": _set_values("virtual")["assistController"]}
VIRTUAL_SENSOR_OBSERVER = _set_values("virtual")["observer"]
if ASSISTED_PARKING.set_steps("virtual") != {"observer": VIRTUAL_SENSOR_OBSERVER["observerStep"]}:
    raise ValueError("systems/assisted_parking.toml: the virtual set steps the observer at its observerStep")
SOURCE_NAMES = {"sensor": "torque sensor", "estimate": "driver-torque estimate",
                "virtual": "virtual torque sensor"}
# AssistController's torqueSource items, as the scenarios name them (1, the sensor, is the default)
TORQUE_SOURCES = {name: p.get("torqueSource", 1) for name, p in ASSIST_SOURCES.items() if p is not None}
# the driver's torque gains, which a driver used to a boost of G divides by 1 + G
DRIVER_GAINS = ("farGain", "nearGain", "kinestheticGain")


# ---- limits ------------------------------------------------------------------------------

def force_error_limit(bound: float) -> Limit:
    """A bound on rackForceError: rackForce − rackForceReference, the load loop's tracking."""
    return Limit("rackForceError", ("plant", "rackForce"), bound, minus=("frontAssembly", "rackForceReference"))


def recorded_limits(limits: dict[str, float], record: dict[str, list[str]]) -> list[Limit]:
    """Bounds ({name: bound}) on recorded signals, and rackForceError (rackForce −
    rackForceReference), as the masters check them."""
    where = {name: (comp, name) for comp, names in record.items() for name in names}
    out = []
    for name, bound in limits.items():
        if name == "rackForceError":
            out.append(force_error_limit(bound))
        elif name in where:
            out.append(Limit(name, where[name], bound))
        else:
            raise ValueError(f"limit on '{name}': not a recorded signal (allowed rackForceError, "
                             f"{', '.join(sorted(where))})")
    return out

# ---- figures and output ------------------------------------------------------------------

def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def observer_instants(r, after):
    """The rows at the observer's sample instants from `after` on: estimates are defined
    there (between samples they are held)."""
    k = np.arange(len(r["time"]))
    return (r["time"] >= after) & (k % OBSERVER_EVERY == 0)


def estimation_errors(r, m) -> dict:
    """rms and max of T̂d − Td and F̂r − Fr over the rows `m`; the truth is the plant's
    (Td as applied, Fr)."""
    td_err = r["driverTorqueEstimated"][m] - r["driverTorque"][m]
    fr_err = r["rackForceEstimated"][m] - r["rackForce"][m]
    return {
        "Td estimate rms [N.m]": rms(td_err),
        "Td estimate max [N.m]": float(np.max(np.abs(td_err))),
        "Fr estimate rms [N]": rms(fr_err),
        "Fr estimate max [N]": float(np.max(np.abs(fr_err))),
    }


def write_csv(r, path: Path):
    """The columns of `r` as CSV, 10 significant digits, lines ended as csv.writer ends them
    (CRLF). One format string per row: a 100 000-row run writes in a second or two."""
    names = list(r)
    rows = np.column_stack([np.asarray(r[n], dtype=float) for n in names]).tolist()
    line = ",".join(["{:.10g}"] * len(names)) + "\r\n"
    with open(path, "w", newline="") as f:
        csv.writer(f).writerow(names)
        f.writelines(line.format(*row) for row in rows)


# ---- the law's options on the command line -------------------------------------------------

def add_law_options(ap) -> None:
    """The switches of the AssistController's extras, which every law has on by default."""
    ap = group(ap, LAW)
    ap.add_argument("--no-lead", action="store_true",
                    help="the AssistController's phase-lead filter off (on by default: 15 Hz zero, 60 Hz pole)")
    ap.add_argument("--damping", type=float, default=None, metavar="KD",
                    help="its damping gain Kd [N·m·s/rad] (default 0.1; 0: off)")
    ap.add_argument("--fade", type=float, default=None, metavar="T",
                    help="its fade-in time [s] (default 0.5; 0: the assist from the first step)")


def law_extras(ap, args) -> dict:
    """The AssistController's parameters of --no-lead, --damping and --fade."""
    out = {}
    if args.no_lead:
        out["compensationFilter"] = False
    for option, name, high in (("damping", "dampingGain", 100.0), ("fade", "assistFadeTime", 100.0)):
        v = getattr(args, option)
        if v is not None:
            if not (np.isfinite(v) and 0.0 <= v <= high):
                ap.error(f"--{option} {v}: allowed [0, {high:g}]")
            out[name] = v
    return out

