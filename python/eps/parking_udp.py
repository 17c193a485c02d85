"""Case 1 over UDP (a part of parking.py, `parking.run(adapter="udp")`): the plant and the
driver in rig-emulator, the master running FrontAssembly, Observer, LoadController and the
HardwareAdapter's udp backend in lockstep; the plant's truth for the error figures from the
emulator's trace."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from eps.fmu import ROOT, Slave
from eps.rig import ADAPTER_OUT, OBS_OUT, PARKING

H = PARKING.base_step
OBSERVER_EVERY = PARKING.every("observer")
SLOW_EVERY = PARKING.every("driver")
EMULATOR_WATCHDOG = 1.0
def emulator() -> Path:
    """The rig-emulator command: $EPS_RIG_EMULATOR; the one beside this Python
    (scripts/setup.sh links it into .venv/bin); cargo's release build (its target folder,
    $CARGO_TARGET_DIR or target/). The last is returned, to be named, when none exists."""
    import os
    import sys

    if os.environ.get("EPS_RIG_EMULATOR"):
        return Path(os.environ["EPS_RIG_EMULATOR"])
    built = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target") / "release" / "rig-emulator"
    for p in (Path(sys.executable).with_name("rig-emulator"), ROOT / ".venv" / "bin" / "rig-emulator", built):
        if p.is_file():
            return p
    return built

# the rig-emulator's plant trace (truth) under the master's names
TRACE = ["driverTorque", "steeringWheelAngleReference", "steeringWheelAngle", "steeringWheelSpeed",
         "rackPosition", "rackSpeed", "torsionBarTorque", "rackForce"]


def start_emulator(args: list[str], ports: tuple[int, int]):
    """Starts rig-emulator on loopback and waits until it listens."""
    import subprocess

    exe = emulator()
    if not exe.exists():
        raise FileNotFoundError(f"rig-emulator is missing ({exe}): scripts/setup.sh builds it into .venv/bin "
                                "(or `cargo build --release --bin rig-emulator`; EPS_RIG_EMULATOR names another)")
    cmd = [str(exe), "--listen", f"127.0.0.1:{ports[0]}", "--adapter", f"127.0.0.1:{ports[1]}",
           "--idle-exit", "2", *args]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    if "listening" not in line:
        p.kill()
        raise RuntimeError(f"rig-emulator did not start: {line}{p.stderr.read()}")
    return p


def read_trace(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {n: np.asarray(data[n], dtype=float) for n in data.dtype.names}


def run_udp(variant: str, version: int, stop: float, driver: dict, adapter_params: dict,
            emulator_args: list[str], ports: tuple[int, int], out: Path | None = None):
    """Case 1 with the plant and the driver in rig-emulator: the master runs FrontAssembly,
    Observer, LoadController and the HardwareAdapter (udp backend, lockstep). The plant's
    truth for the error figures comes from the emulator's trace."""
    import tempfile

    if variant != "nominal":
        raise ValueError("over UDP the emulator holds the nominal plant")
    if out is None:
        with tempfile.TemporaryDirectory(prefix="parking_udp_") as tmp:
            r, wall = run_udp(variant, version, stop, driver, adapter_params, emulator_args, ports, Path(tmp))
        r["emulatorFrames"] = None
        return r, wall
    tmp = out
    trace_file, record_file = tmp / "emulator_trace.csv", tmp / "emulator_frames.csv"
    emu_args = ["--trace", str(trace_file), "--record", str(record_file), *emulator_args]
    for name, value in driver.items():
        emu_args += ["--driver", f"{name}={value}"]
    emu = start_emulator(emu_args, ports)
    fa = Slave("FrontAssembly", version, instance_name="frontAssembly")
    obs = Slave("Observer", version, instance_name="observer")
    ctl = Slave("LoadController", version, instance_name="loadController")
    hw = Slave("HardwareAdapter", version, instance_name="hardwareAdapter")
    slaves = [fa, obs, ctl, hw]
    # the load PI's feed-forward gain from the plant model the emulator runs (its defaults)
    model = Slave("EpsPlant", version, instance_name="gain")
    try:
        model.init()
        gain, = model.get("loadForceGain")
    finally:
        model.close()
    try:
        for s in (fa, obs):
            s.init()
        ctl.init(loadForceGain=gain)
        hw.init(**{"backend": 2, "udpRemote": f"127.0.0.1:{ports[0]}",
                   "udpLocal": f"127.0.0.1:{ports[1]}", "watchdogTimeout": EMULATOR_WATCHDOG,
                   **adapter_params})
        n = round(stop / H)
        rows = []
        fr_ref = 0.0
        est = obs.get(*OBS_OUT)
        wall = time.perf_counter()
        for k in range(n + 1):
            t = k * H
            meas = hw.get(*ADAPTER_OUT)
            m = dict(zip(ADAPTER_OUT, meas))
            if k % SLOW_EVERY == 0:
                fa.set(rackPosition=m["rackPositionMeasured"], rackSpeed=m["rackSpeedMeasured"])
                fr_ref, = fa.get("rackForceReference")
            if k % OBSERVER_EVERY == 0:
                est = obs.get(*OBS_OUT)
            il_ref, = ctl.get("loadCurrentReference")
            rows.append((t, fr_ref, il_ref, *est, *meas))
            if k == n:
                break
            if k % SLOW_EVERY == 0:
                fa.step(SLOW_EVERY * H)
            if k % OBSERVER_EVERY == 0:
                obs.set(steeringWheelAngleMeasured=m["steeringWheelAngleMeasured"],
                        rackPositionMeasured=m["rackPositionMeasured"], assistCurrent=0.0)
                obs.step(OBSERVER_EVERY * H)
            ctl.set(rackForceReference=fr_ref, rackForceEstimated=est[5])
            ctl.step(H)
            hw.set(loadCurrentReference=il_ref, assistCurrentReference=0.0)
            hw.step(H)
        wall = time.perf_counter() - wall
        rejected = hw.get_int("framesRejected")
    finally:
        for s in slaves:
            s.close()
        try:
            emu.wait(timeout=10)
        except Exception:  # noqa: BLE001
            emu.kill()
    names = ["time", "rackForceReference", "loadCurrentReference", *OBS_OUT, *ADAPTER_OUT]
    data = np.array(rows, dtype=float)
    r = {name: data[:, i] for i, name in enumerate(names)}
    # truth at the master's rows: the plant state at t_k is the trace row of period k-1
    # (the state after it); the driver torque of row k is the one applied in period k
    tr = read_trace(trace_file)
    for name in TRACE:
        col = tr[name][: n + 1]
        if name in ("driverTorque", "steeringWheelAngleReference"):
            r[name] = np.concatenate([col, col[-1:]])[: n + 1]
        elif name == "rackForce":
            # with the currents of period k, as the simulated master reads it (the rack
            # force has direct feedthrough from them)
            r[name] = np.concatenate([tr["rackForceAtStart"][: n + 1], [np.nan]])[: n + 1]
        else:
            r[name] = np.concatenate([[0.0], col[:n]])
    # the last row's driver torque is that of a period the emulator never ran: drop the row
    r = {name: v[:n] for name, v in r.items()}
    r["framesRejected"] = rejected
    r["emulatorFrames"] = record_file
    return r, wall
