"""HardwareAdapter: Case 1 through the simulated rig and over UDP against rig-emulator,
the watchdog, bad input and fuzzing, SocketCAN (where a vcan interface can be made).

The frames the emulator records are decoded here with an independent reading of the DBC
(a few lines of regular expressions and integer arithmetic, not the project's codec)."""

from __future__ import annotations

import csv
import random
import re
import signal
import socket
import subprocess
import threading
import time

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from eps import parking, parking_udp
from eps.fmu import ROOT, Slave

DBC = ROOT / "resources" / "rig" / "eps_rig.dbc"
STOP = parking.STOP


# ---- an independent reading of the DBC --------------------------------------------------

def read_dbc(text: str):
    messages, current = {}, None
    for line in text.splitlines():
        m = re.match(r"BO_ (\d+) (\w+): (\d+) (\w+)", line)
        if m:
            current = {"id": int(m[1]), "size": int(m[3]), "signals": {}}
            messages[m[2]] = current
            continue
        s = re.match(r"\s+SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\)", line)
        if s and current is not None:
            assert s[4] == "1", "this reader knows Intel order only"
            current["signals"][s[1]] = (int(s[2]), int(s[3]), s[5] == "-", float(s[6]), float(s[7]))
    return messages


def crc8_sae_j1850(data: bytes) -> int:
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def decode(message, data: bytes) -> dict[str, float]:
    raw = int.from_bytes(data, "little")
    out = {}
    for name, (start, size, signed, factor, offset) in message["signals"].items():
        v = (raw >> start) & ((1 << size) - 1)
        if signed and v >> (size - 1):
            v -= 1 << size
        out[name] = v * factor + offset
    return out


MESSAGES = read_dbc(DBC.read_text())


def test_independent_reader_agrees_with_the_readme_examples():
    assert crc8_sae_j1850(b"123456789") == 0x4B
    cmd = bytes.fromhex("2efbf401010008b4")
    d = decode(MESSAGES["RigCommand"], cmd)
    assert d["LoadCurrentCommand"] == pytest.approx(-1.234) and d["Counter"] == 8
    assert crc8_sae_j1850(cmd[:7]) == cmd[7]


# ---- helpers ---------------------------------------------------------------------------

def free_ports() -> tuple[int, int]:
    """Two UDP ports on loopback that are free now."""
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = tuple(s.getsockname()[1] for s in socks)
    for s in socks:
        s.close()
    return ports


def read_record(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def last_recorded_command(path, timeout=2.0):
    """The last command the emulator recorded, once it has recorded a disabling one (the
    emulator writes as datagrams arrive, a moment after the adapter sent them)."""
    deadline = time.monotonic() + timeout
    while True:
        rows = read_record(path)
        last = decode(MESSAGES["RigCommand"], bytes.fromhex(rows[-1]["data"]))
        if last["Enable"] == 0 or time.monotonic() > deadline:
            return last
        time.sleep(0.01)


def max_rel(a, b):
    scale = max(float(np.max(np.abs(b))), 1e-300)
    return float(np.max(np.abs(a - b))) / scale


# ---- Case 1 through the simulated rig ----------------------------------------------------

@pytest.fixture(scope="module")
def ideal_sensors():
    return parking.run("nominal", 2, adapter="none")


def test_ideal_adapter_reproduces_the_ideal_sensor_run(ideal_sensors):
    ref, _ = ideal_sensors
    r, _ = parking.run("nominal", 2, adapter="simulated", ideal=True)
    worst = 0.0
    for name in ["driverTorque", "rackForceReference", "loadCurrentReference", *parking.PLANT_OUT,
                 *parking.OBS_OUT]:
        err = max_rel(r[name], ref[name])
        worst = max(worst, err)
        assert err <= 1e-9, (name, err)
    # the adapter really was in the loop: its applied current is what the plant got
    assert np.array_equal(r["loadCurrent"], r["loadCurrentReference"])
    print(f"ideal adapter vs ideal sensors: largest relative difference {worst:.1e}")


def test_quantisation_and_delay_explain_the_differences(ideal_sensors):
    ref, _ = ideal_sensors
    e_ideal = parking.errors(ref)
    cases = {
        "quantised": {"currentLoopBandwidth": 1e7},
        "quantised + 1 kHz current loop (default)": {},
        "default + 2 periods delay": {"transportDelay": 2},
    }
    rows = {}
    for label, extra in cases.items():
        r, _ = parking.run("nominal", 2, adapter="simulated", adapter_params=extra)
        rows[label] = (r, parking.errors(r))
    r, e = rows["quantised + 1 kHz current loop (default)"]
    # the measurement error is the encoders' half count (12 bit: 2π/4096) and the torque
    # sensor's 0.005 N·m, nothing else
    half_count = np.pi / 4096
    assert np.max(np.abs(r["steeringWheelAngleMeasured"] - r["steeringWheelAngle"])) <= half_count * (1 + 1e-9)
    rack_count = 0.005 / 3 / 4096
    assert np.max(np.abs(r["rackPositionMeasured"] - r["rackPosition"])) <= 0.5 * rack_count * (1 + 1e-9)
    assert np.max(np.abs(r["torsionBarTorqueMeasured"] - r["torsionBarTorque"])) <= 0.005 + 1e-12
    # a uniform quantisation error of one count has σ = count/√12: the paper's 12-bit
    # encoder noise (σ = 4.4e-4 rad, DOMAIN.md §6.4)
    sigma = np.std(r["steeringWheelAngleMeasured"] - r["steeringWheelAngle"])
    assert sigma == pytest.approx(2 * np.pi / 4096 / np.sqrt(12), rel=0.1)
    print(f"\n{'run':42s} {'Td rms':>8s} {'Fr rms':>8s} {'tracking':>9s}")
    print(f"{'ideal sensors':42s} {e_ideal['Td estimate rms [N.m]']:8.3f} {e_ideal['Fr estimate rms [N]']:8.1f} "
          f"{100 * e_ideal['Fr tracking rms / peak [-]']:8.2f}%")
    for label, (_, x) in rows.items():
        print(f"{label:42s} {x['Td estimate rms [N.m]']:8.3f} {x['Fr estimate rms [N]']:8.1f} "
              f"{100 * x['Fr tracking rms / peak [-]']:8.2f}%")
    for label, (_, x) in rows.items():
        # quantisation adds estimation noise; the loop stays as good as the paper's
        assert e_ideal["Td estimate rms [N.m]"] < x["Td estimate rms [N.m]"] < 0.5, label
        assert x["Fr estimate rms [N]"] < 60.0, label
        assert x["Fr tracking rms / peak [-]"] < 0.05, label
    # the delay makes it worse still
    assert (rows["default + 2 periods delay"][1]["Td estimate rms [N.m]"]
            > rows["quantised + 1 kHz current loop (default)"][1]["Td estimate rms [N.m]"])


# ---- Case 1 over UDP against rig-emulator ------------------------------------------------

@pytest.fixture(scope="module")
def udp_run(tmp_path_factory):
    ports = free_ports()
    r, wall = parking.run("nominal", 2, adapter="udp", ports=ports, out=tmp_path_factory.mktemp("udp"))
    return r, wall


def test_udp_run_equals_the_simulated_backend(udp_run):
    r, wall = udp_run
    n = len(r["time"])
    assert r["time"][-1] == pytest.approx(STOP - parking.H)
    s, _ = parking.run("nominal", 2, adapter="simulated", front="measured")
    worst = {}
    for name, v in r.items():
        if not isinstance(v, np.ndarray) or name == "loadCurrent":
            continue
        worst[name] = float(np.max(np.abs(v - s[name][:n])))
    # loadCurrent is, over UDP, the current the rig measured in the last period, and in
    # the simulated backend the current applied in the coming one: compare it so
    assert np.array_equal(r["loadCurrent"][1:], s["loadCurrentMeasured"][1:n])
    largest = max(worst.values())
    print(f"\nUDP vs simulated backend over {STOP:g} s: largest difference {largest:.3g} "
          f"({max(worst, key=worst.get)}); wall {wall:.2f} s")
    assert largest == 0.0, {k: v for k, v in worst.items() if v}
    # and it is the manoeuvre: the wheel turned 1.5 turns, the load force followed
    assert 9.0 < np.max(np.abs(r["steeringWheelAngle"])) < 9.6
    e = parking.errors(r)
    assert e["Fr tracking rms / peak [-]"] < 0.05
    assert r["framesRejected"] == 0


def test_every_recorded_frame_decodes_with_the_dbc(udp_run):
    r, _ = udp_run
    rows = read_record(r["emulatorFrames"])
    cmd = MESSAGES["RigCommand"]
    commands = [row for row in rows if int(row["id"]) == cmd["id"]]
    assert len(commands) == len(rows)
    enabled = []
    for row in commands:
        data = bytes.fromhex(row["data"])
        assert int(row["len"]) == cmd["size"] == len(data)
        assert crc8_sae_j1850(data[:7]) == data[7], row
        d = decode(cmd, data)
        # the emulator's own decoding (the project's codec) agrees with this one
        assert d["Counter"] == float(row["counter"])
        assert d["LoadCurrentCommand"] == pytest.approx(float(row["loadCurrentCommand"]), abs=1e-12)
        if d["Enable"]:
            enabled.append(d)
    # one command per period, counters consecutive modulo 16, the references of the run
    n = round(STOP / parking.H)
    assert len(enabled) == n
    assert [int(d["Counter"]) for d in enabled] == [k % 16 for k in range(n)]
    sent_ma = np.round(np.array([d["LoadCurrentCommand"] for d in enabled]) * 1000)
    ref = r["loadCurrentReference"] * 1000  # to the nearest mA, halves away from zero
    assert np.array_equal(sent_ma[: len(ref)], np.sign(ref) * np.floor(np.abs(ref) + 0.5))
    # terminate ended the run with Enable = 0 and zero currents
    last = decode(cmd, bytes.fromhex(commands[-1]["data"]))
    assert last["Enable"] == 0 and last["LoadCurrentCommand"] == 0 and last["AssistCurrentCommand"] == 0


# ---- watchdog -------------------------------------------------------------------------------

WATCHDOG = 0.1


@pytest.mark.parametrize("version", [2, 3])
def test_watchdog_stops_the_rig(tmp_path, version, capfd):
    ports = free_ports()
    record = tmp_path / "frames.csv"
    emu = parking_udp.start_emulator(["--record", str(record), "--stop-after", "2.0"], ports)
    hw = Slave("HardwareAdapter", version, instance_name="adapter")
    try:
        # 100 ms rather than the 20 ms default: on a loaded machine the emulator process
        # can miss 20 ms before it stops answering on purpose, and the test would trip early
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}",
                watchdogTimeout=WATCHDOG)
        t, h, failed_at, duration = 0.0, parking.H, None, None
        for k in range(3000):
            hw.set(loadCurrentReference=0.5 * np.sin(k * 1e-3))
            t0 = time.perf_counter()
            try:
                hw.fmu.doStep(currentCommunicationPoint=hw.time, communicationStepSize=h)
            except Exception as e:  # noqa: BLE001 - fmpy raises on Error
                duration = time.perf_counter() - t0
                failed_at = hw.time + h
                assert "3" in str(e) or "error" in str(e).lower()
                break
            hw.time += h
        assert failed_at is not None, "the watchdog never fired"
        # the last answer came for the period ending at 2.0 s; Error no later than
        # watchdogTimeout plus one period after it
        assert 2.0 < failed_at <= 2.0 + WATCHDOG + 1e-3 + 1e-9, failed_at
        # the doStep that fails waits the watchdog after its send, and not more than a
        # period beyond (plus some ms for a loaded machine's scheduler)
        assert WATCHDOG <= duration < WATCHDOG + 1e-3 + 0.020, duration
        # later steps are refused, naming the watchdog
        with pytest.raises(Exception):
            hw.fmu.doStep(currentCommunicationPoint=hw.time, communicationStepSize=h)
        out = capfd.readouterr().out
        assert "refused: the instance is in the Error state since an earlier error: watchdog: no valid" in out, out
        last = last_recorded_command(record)
        assert last["Enable"] == 0 and last["LoadCurrentCommand"] == 0 and last["AssistCurrentCommand"] == 0
        print(f"\nFMI {version}: Error at t = {failed_at:.3f} s after {1e3 * duration:.1f} ms of waiting")
    finally:
        hw.close()
        emu.kill()


def test_rig_fault_stops_the_rig_or_is_reported(tmp_path):
    """The rig's Fault bit: with stopOnRigFault (default) handled like the watchdog; without,
    mirrored in rigFault while the run goes on."""
    for stop_on_fault in (True, False):
        ports = free_ports()
        record = tmp_path / f"frames_{stop_on_fault}.csv"
        emu = parking_udp.start_emulator(["--record", str(record), "--fault-at", "0.5"], ports)
        hw = Slave("HardwareAdapter", 2, instance_name="adapter")
        failed_at = None
        try:
            hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}",
                    stopOnRigFault=stop_on_fault)
            for _ in range(800):
                try:
                    hw.step(parking.H)
                except Exception:  # noqa: BLE001 - fmpy raises on Error
                    failed_at = hw.time + parking.H
                    break
            fault = hw.get_int("rigFault")
        finally:
            hw.close()
            # the disabling frame of close() reaches the emulator a moment later
            last = last_recorded_command(record)
            emu.kill()
        assert fault == 1
        rows = read_record(record)
        if stop_on_fault:
            # the answer to the command of the period starting at 0.5 s carries the bit
            assert failed_at == pytest.approx(0.501), failed_at
            assert last["Enable"] == 0 and last["LoadCurrentCommand"] == 0
        else:
            assert failed_at is None
            # the run went on to the end with the rig enabled; close() disabled it
            enabled = [r for r in rows if decode(MESSAGES["RigCommand"], bytes.fromhex(r["data"]))["Enable"]]
            assert len(enabled) == 800 and last["Enable"] == 0


def test_reset_and_free_disable_the_rig(tmp_path):
    ports = free_ports()
    record = tmp_path / "frames.csv"
    emu = parking_udp.start_emulator(["--record", str(record)], ports)
    hw = Slave("HardwareAdapter", 2, instance_name="adapter")
    try:
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}")
        for _ in range(5):
            hw.set(loadCurrentReference=1.0)
            hw.step(parking.H)
        hw.fmu.reset()
        hw.initialized = False
        last = last_recorded_command(record)
        assert last["Enable"] == 0 and len(read_record(record)) == 6
        hw.time = 0.0
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}")
        hw.set(loadCurrentReference=1.0)
        hw.step(parking.H)
    finally:
        hw.fmu.freeInstance()
        last = last_recorded_command(record)
        emu.kill()
    rows = read_record(record)
    assert decode(MESSAGES["RigCommand"], bytes.fromhex(rows[-2]["data"]))["Enable"] == 1
    assert last["Enable"] == 0


@pytest.mark.parametrize("version", [2, 3])
def test_a_state_cannot_be_set_on_the_rig(tmp_path, version, capfd):
    """On the udp backend getFMUstate works, but setFMUstate returns Error with its reason:
    a physical rig cannot be rewound. Nothing reaches the rig for it (no frame, no second
    socket), and the reset that follows disables the rig as usual."""
    ports = free_ports()
    record = tmp_path / "frames.csv"
    emu = parking_udp.start_emulator(["--record", str(record)], ports)
    hw = Slave("HardwareAdapter", version, instance_name="rigstate")
    try:
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}",
                watchdogTimeout=parking_udp.EMULATOR_WATCHDOG)
        for _ in range(5):
            hw.set(loadCurrentReference=1.0)
            hw.step(parking.H)
        state = hw.fmu.getFMUState()
        time.sleep(0.05)
        sent = read_record(record)
        with pytest.raises(FMICallException) as e:
            hw.fmu.setFMUState(state)
        assert e.value.status == 3
        out = capfd.readouterr().out
        assert "cannot be restored: the physical rig cannot be rewound" in out, out
        time.sleep(0.05)
        # nothing sent for it: the last command is still the enabled one of the last step
        assert read_record(record) == sent and len(sent) == 5
        assert decode(MESSAGES["RigCommand"], bytes.fromhex(sent[-1]["data"]))["Enable"] == 1
        hw.fmu.reset()
        hw.initialized = False
        assert last_recorded_command(record)["Enable"] == 0
    finally:
        hw.fmu.freeInstance()
        emu.kill()


# ---- bad input ------------------------------------------------------------------------------

# kind: frames or datagrams the adapter counts for one injection
KINDS = {"checksum": 1, "length": 1, "stale": 2, "unknown-id": 2, "truncated": 1,
         "oversized": 1, "version": 1, "count": 1, "source": 1}
LOGGED = {"checksum": "wrong checksum", "length": "wrong frame length", "stale": "stale counter",
          "unknown-id": "unknown CAN id", "truncated": "truncated datagram",
          "oversized": "oversized datagram or frame", "version": "wrong cannelloni version",
          "count": "frame count does not match", "source": "datagram from another source"}


def test_each_kind_of_bad_input_is_rejected_counted_and_logged(tmp_path):
    stop = 1.5
    clean, _ = parking.run("nominal", 2, adapter="udp", stop=stop, ports=free_ports())
    args = []
    for i, kind in enumerate(KINDS):
        args += ["--inject", f"{kind}@{0.1 * (i + 1):.1f}"]
        args += ["--inject", f"{kind}@{0.1 * (i + 1) + 0.05:.2f}"]  # twice: counted, logged once
    ports = free_ports()
    emu = parking_udp.start_emulator(args, ports)
    hw = Slave("HardwareAdapter", 2, instance_name="adapter")
    try:
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}")
        out = []
        for k in range(round(stop / parking.H)):
            hw.set(loadCurrentReference=clean["loadCurrentReference"][k])
            hw.step(parking.H)
            out.append(hw.get("steeringWheelAngleMeasured", "torsionBarTorqueMeasured"))
        rejected = hw.get_int("framesRejected")
    finally:
        hw.close()
        emu.kill()
    assert rejected == 2 * sum(KINDS.values()), rejected
    # the measurements are those of the clean run: nothing bad was used (the same
    # references, so the same plant in the emulator)
    out = np.array(out)[:-1]  # after step k: the answer to command k, the clean run's row k + 1
    assert np.array_equal(out[:, 0], clean["steeringWheelAngleMeasured"][1:])
    assert np.array_equal(out[:, 1], clean["torsionBarTorqueMeasured"][1:])


def test_bad_input_is_logged_once_per_kind(tmp_path):
    """The log, through the FMI logger callback (a child process collects it)."""
    ports = free_ports()
    args = []
    for i, kind in enumerate(KINDS):
        args += ["--inject", f"{kind}@{0.05 * (i + 1):.2f}", "--inject", f"{kind}@{0.05 * (i + 1) + 0.02:.2f}"]
    # fmpy's default logger prints every message: run the adapter in a child and read its output
    code = f"""
from eps import parking, parking_udp
from eps.fmu import Slave
emu = parking_udp.start_emulator({args!r}, {ports!r})
hw = Slave("HardwareAdapter", 2, logging_on=True)
hw.init(backend=2, udpRemote="127.0.0.1:{ports[0]}", udpLocal="127.0.0.1:{ports[1]}")
for k in range(600):
    hw.step(parking.H)
print("REJECTED", hw.get_int("framesRejected"))
hw.close()
emu.kill()
"""
    proc = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-c", code], capture_output=True,
                          text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    assert f"REJECTED {2 * sum(KINDS.values())}" in out, out[-3000:]
    for kind, text in LOGGED.items():
        assert out.count(text) == 1, (kind, out[-3000:])


# what a disturbed UDP run must leave exactly as the clean run has it
UNCHANGED = ["steeringWheelAngleMeasured", "rackPositionMeasured", "torsionBarTorqueMeasured",
             "rackForceEstimated", "loadCurrentReference", "rackForce"]


def test_a_late_emulator_changes_nothing(udp_run, monkeypatch):
    """The emulator stopped (SIGSTOP) for 60 ms, three times in a 3 s run, longer than the
    20 ms a real rig gets: against the emulator's 1 s watchdog the adapter waits, and the
    run is the uninterrupted one, row for row."""
    clean, _ = udp_run
    started = []
    start = parking_udp.start_emulator

    def keep(args, ports):
        started.append(start(args, ports))
        return started[-1]

    monkeypatch.setattr(parking_udp, "start_emulator", keep)
    paused = []
    done = threading.Event()

    def pause():
        while not started and not done.is_set():
            time.sleep(0.001)
        for _ in range(3):
            if done.wait(0.15):
                return
            emu = started[0]
            emu.send_signal(signal.SIGSTOP)
            time.sleep(0.06)
            emu.send_signal(signal.SIGCONT)
            paused.append(time.perf_counter())

    th = threading.Thread(target=pause)
    th.start()
    try:
        r, _ = parking.run("nominal", 2, adapter="udp", ports=free_ports(), stop=3.0)
    finally:
        done.set()
        th.join()
    assert len(paused) == 3, "the run ended before the emulator was paused three times"
    n = len(r["time"])
    for name in UNCHANGED:
        assert np.array_equal(r[name], clean[name][:n]), name


def test_fuzz_does_not_change_the_run(udp_run):
    clean, _ = udp_run
    ports = free_ports()
    stop_sending = threading.Event()
    sent = [0]

    def wrong_source():
        # random datagrams from a third socket, which the adapter must drop
        rng = random.Random(5)
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        while not stop_sending.is_set() and sent[0] < 2000:
            s.sendto(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80))), ("127.0.0.1", ports[1]))
            sent[0] += 1
            time.sleep(0.001)
        s.close()

    th = threading.Thread(target=wrong_source)
    th.start()
    try:
        r, wall = parking.run("nominal", 2, adapter="udp", ports=ports,
                              emulator_args=["--fuzz", "10000", "--fuzz-seed", "3"])
    finally:
        stop_sending.set()
        th.join()
    for name in UNCHANGED:
        assert np.array_equal(r[name], clean[name]), name
    # the emulator sends 10 000 bad datagrams but drops the few that would be valid
    # answers; some of the rest carry exact copies of a true frame beside a bad one
    print(f"\nfuzz: {r['framesRejected']} rejected (10 000 from the rig's address, {sent[0]} from "
          f"another), wall {wall:.2f} s")
    assert r["framesRejected"] >= 0.9 * (10000 + sent[0])


def test_real_time_pacing_holds_the_wall_clock():
    ports = free_ports()
    emu = parking_udp.start_emulator([], ports)
    hw = Slave("HardwareAdapter", 2, instance_name="adapter")
    n = 300
    try:
        hw.init(backend=2, udpRemote=f"127.0.0.1:{ports[0]}", udpLocal=f"127.0.0.1:{ports[1]}",
                realTimePacing=True, watchdogTimeout=parking_udp.EMULATOR_WATCHDOG)
        t0 = time.perf_counter()
        for _ in range(n):
            hw.step(parking.H)
        wall = time.perf_counter() - t0
        jitter, = hw.get("pacingJitter")
    finally:
        hw.close()
        emu.kill()
    assert wall >= n * parking.H * 0.999
    print(f"\nreal-time pacing: {n} periods in {wall:.3f} s, largest lateness {1e3 * jitter:.3f} ms")
    assert 0.0 <= jitter < 0.05


# ---- SocketCAN --------------------------------------------------------------------------------

def make_vcan(name: str) -> str | None:
    """Creates a vcan interface; returns why not where the kernel or the rights say no."""
    for cmd in (["ip", "link", "add", "dev", name, "type", "vcan"], ["ip", "link", "set", "up", name]):
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=10)
        except FileNotFoundError:
            return "no `ip` command"
        if p.returncode != 0:
            return f"`{' '.join(cmd)}` failed: {p.stderr.strip()}"
    return None


def test_socketcan_end_to_end():
    name = "vcaneps0"
    why = make_vcan(name)
    if why:
        pytest.skip(f"SocketCAN end-to-end test skipped: no vcan interface here ({why})")
    try:
        rig = socket.socket(socket.PF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        rig.bind((name,))
        rig.settimeout(1.0)
        cmd, enc, ana = MESSAGES["RigCommand"], MESSAGES["RigEncoders"], MESSAGES["RigAnalog"]
        stop = threading.Event()

        def frame(msg, values):
            raw = 0
            for sig, (start, size, _s, factor, offset) in msg["signals"].items():
                v = round((values.get(sig, 0.0) - offset) / factor) & ((1 << size) - 1)
                raw |= v << start
            data = bytearray(raw.to_bytes(8, "little"))
            data[7] = crc8_sae_j1850(bytes(data[:7]))
            import struct
            return struct.pack("=IB3x8s", msg["id"], 8, bytes(data))

        def serve():
            import struct
            while not stop.is_set():
                try:
                    f = rig.recv(16)
                except OSError:
                    continue
                can_id, dlc, data = struct.unpack("=IB3x8s", f)
                if can_id != cmd["id"]:
                    continue
                d = decode(cmd, data)
                c = d["Counter"]
                rig.send(frame(enc, {"ColumnEncoderCount": 1024, "LoadMotorEncoderCount": -2048, "Counter": c}))
                rig.send(frame(ana, {"TorqueSensor": 1.5, "LoadCurrentMeasured": d["LoadCurrentCommand"],
                                     "Counter": c}))

        th = threading.Thread(target=serve)
        th.start()
        hw = Slave("HardwareAdapter", 2, instance_name="adapter")
        try:
            hw.init(backend=3, canInterface=name)
            for _ in range(50):
                hw.set(loadCurrentReference=0.25)
                hw.step(parking.H)
            angle, torque, current = hw.get("steeringWheelAngleMeasured", "torsionBarTorqueMeasured",
                                            "loadCurrentMeasured")
        finally:
            hw.close()
            stop.set()
            th.join()
            rig.close()
        assert angle == pytest.approx(np.pi / 2) and torque == pytest.approx(1.5) and current == pytest.approx(0.25)
    finally:
        subprocess.run(["ip", "link", "del", name], capture_output=True)
