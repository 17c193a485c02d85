"""The closed-loop parking manoeuvre (paper Case 1) with five FMUs: estimation and
tracking errors, the torque-angle hysteresis, the variants, and a second master."""

import json
import subprocess
import sys

import numpy as np
import pytest

from eps import parking



@pytest.fixture(scope="module")
def nominal():
    """Ideal sensors: the measured signals straight from the plant (the adapter's own
    runs are in test_hardware_adapter.py)."""
    return parking.run("nominal", 2, adapter="none")


def test_nominal_estimates_and_tracking(nominal):
    r, wall = nominal
    e = parking.errors(r)
    assert e["Td estimate rms [N.m]"] <= 0.2
    assert e["Fr estimate rms [N]"] <= 50.0
    assert e["Fr tracking rms / peak [-]"] <= 0.05
    # the states converge in finite time: exact at the observer samples after 1 s
    k = np.arange(len(r["time"]))
    m = (r["time"] >= 1.0) & (k % parking.OBSERVER_EVERY == 0)
    assert np.max(np.abs(r["steeringWheelAngleEstimated"][m] - r["steeringWheelAngle"][m])) < 1e-3
    assert np.max(np.abs(r["rackPositionEstimated"][m] - r["rackPosition"][m])) < 1e-6
    # but not at the start (initial estimate x0 = [0, 0.5, 0, 0.005] of the paper)
    assert abs(r["steeringWheelAngleEstimated"][0] - r["steeringWheelAngle"][0]) == pytest.approx(0.5)
    print(f"wall {wall:.2f} s for {r['time'][-1]:.0f} s simulated")


def test_torque_angle_hysteresis(nominal):
    """Fig. 7(c): at the same wheel angle the driver pushes on the way out and holds
    back on the way in; DOMAIN.md §4.2 has about +29.5 / −28.5 N.m at 300°."""
    r, _ = nominal
    th = np.degrees(r["steeringWheelAngle"])
    speed = r["steeringWheelSpeed"]
    td = r["driverTorque"]
    near = (np.abs(th - 300) < 5) & (r["time"] > 12)
    loading, unloading = td[near & (speed > 0)].mean(), td[near & (speed < 0)].mean()
    assert 25 < loading < 35 and -35 < unloading < -25, (loading, unloading)
    # the manoeuvre: ±1.5 turns reference, the wheel follows within 0.15 rad
    assert np.max(np.abs(r["steeringWheelAngleReference"] - r["steeringWheelAngle"])) < 0.15
    assert 520 < th.max() < 545


def test_fmi3_run_is_identical(nominal):
    r2, _ = nominal
    r3, _ = parking.run("nominal", 3, stop=3.0, adapter="none")
    n = len(r3["time"])
    for name in ["rackForce", "driverTorque", "rackForceEstimated", "loadCurrentReference"]:
        assert np.array_equal(r2[name][:n], r3[name]), name


@pytest.mark.parametrize("variant", ["uncertain", "noise"])
def test_variants_stay_bounded(variant):
    r, _ = parking.run(variant, 2)
    e = parking.errors(r)
    assert all(np.isfinite(v) for v in e.values())
    # DOMAIN.md §6.4: with 20 % model error the unknown inputs absorb it (biased, bounded)
    assert e["Td estimate rms [N.m]"] < (8.0 if variant == "uncertain" else 0.5)
    assert e["Fr estimate rms [N]"] < (1000.0 if variant == "uncertain" else 60.0)
    assert e["Fr tracking rms / peak [-]"] < 0.25
    assert np.max(np.abs(r["rackPosition"])) < 0.08


def test_noise_is_seeded():
    a, _ = parking.run("noise", 2, seed=7, stop=1.0)
    b, _ = parking.run("noise", 2, seed=7, stop=1.0)
    c, _ = parking.run("noise", 2, seed=8, stop=1.0)
    assert np.array_equal(a["rackForceEstimated"], b["rackForceEstimated"])
    assert not np.array_equal(a["rackForceEstimated"], c["rackForceEstimated"])


def test_libcosim_agrees_with_the_same_schedule_in_fmpy(tmp_path):
    """The packaged OSP file of systems/parking.toml (its softArm set: libcosim's Jacobi
    schedule puts 10 ms more into the driver's arm loop, and the stiff default arm is
    unstable with it) in libcosim, against the fmpy Jacobi master on the same description
    and set."""
    from eps import parking_osp

    stop = 24.0
    proc = subprocess.run([sys.executable, "-m", "eps.parking_osp", str(tmp_path), str(stop)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    d = json.loads((tmp_path / "parking_osp.json").read_text())
    cosim = np.array(d["rows"])
    ours, _ = parking.run("nominal", 2, stop=stop, scheme="jacobi")
    for i, name in enumerate(d["names"]):
        ref = cosim[:, i]
        err = np.max(np.abs(ours[name] - ref)) / max(np.max(np.abs(ref)), 1e-300)
        assert err <= 1e-12, (name, err)
        print(f"{name}: libcosim vs fmpy (same schedule) max rel. difference {err:.1e}")
    # the system really ran, and stayed bounded: the wheel turned, the load force
    # followed the reference, the adapter was in the loop
    col = {n: cosim[:, i] for i, n in enumerate(d["names"])}
    assert 7.0 < np.max(np.abs(col["steeringWheelAngle"])) < 10.0
    peak = np.max(np.abs(col["rackForceReference"]))
    assert peak > 3000.0
    track = col["rackForce"] - col["rackForceReference"]
    assert np.sqrt(np.mean(track**2)) / peak < 0.05
    # the observer saw the rig's 12-bit encoder: whole counts of 2π/4096
    counts = col["steeringWheelAngleMeasured"] / (2 * np.pi / 4096)
    assert np.max(np.abs(counts - np.round(counts))) < 1e-6 and np.ptp(counts) > 1000
    assert parking_osp.osp_file().name == "OspSystemStructure.softArm.xml"


@pytest.mark.parametrize("variant", ["nominal", "uncertain", "noise"])
def test_parking_runs_the_description_in_the_generic_master(variant):
    """parking.run (the simulated adapter) is systems/parking.toml in system.py's
    Gauss-Seidel master with the description's set of the variant's name, bit for bit. The
    recorded rack force is the plant's at that instant with that instant's load current
    (EpsPlant's rackForce has direct feedthrough from the currents): the screw side of
    eq (22), Fr = ml·ür + bl·u̇r + G·il, holds at every row with the adapter's current."""
    from eps import system

    ours, _ = parking.run(variant, 2)
    s = parking.SYSTEM
    record = {c: n for c, n in parking.RECORD.items() if c in s.components}
    record["plant"] = record["plant"] + ["rackAcceleration"]
    slaves = system.open_slaves(s, 2)
    try:
        system.initialise(s, slaves, variant)
        new, _ = system.gauss_seidel(s, slaves, s.stop_time, record)
        gain, load_mass, load_damping = slaves["plant"].get("loadForceGain", "loadSideMass", "loadSideDamping")
    finally:
        system.close(slaves)
    for name in ours:
        if name != "assistCurrentReference":
            assert np.array_equal(new[name], ours[name]), name
    assert not np.any(ours["assistCurrentReference"])
    screw = load_mass * new["rackAcceleration"] + load_damping * new["rackSpeed"] + gain * new["loadCurrent"]
    assert np.max(np.abs(new["rackForce"] - screw)) <= 1e-9 * np.max(np.abs(new["rackForce"]))
