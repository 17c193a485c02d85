"""The Driver FMU: the sine reference and the arm impedance, and a CSV table reference
(including a malformed one)."""

import math

import pytest

from eps import Slave


@pytest.mark.parametrize("version", [2, 3])
def test_sine_reference_and_impedance(version):
    d = Slave("Driver", version)
    try:
        d.init()
        for k in range(301):
            t = k * 1e-2
            d.set(steeringWheelAngle=0.1, steeringWheelSpeed=-0.2)
            td, ref, rate = d.get("driverTorque", "steeringWheelAngleReference", "steeringWheelSpeedReference")
            want = 3 * math.pi * math.sin(2 * math.pi * t / 12)
            assert ref == pytest.approx(want, abs=1e-12)
            assert rate == pytest.approx(3 * math.pi * 2 * math.pi / 12 * math.cos(2 * math.pi * t / 12), abs=1e-12)
            assert td == pytest.approx(300 * (ref - 0.1) + 4 * (rate + 0.2), abs=1e-9)
            d.step(1e-2)
    finally:
        d.close()


@pytest.mark.parametrize("version", [2, 3])
def test_table_reference(tmp_path, version):
    path = tmp_path / "reference.csv"
    path.write_text("time, angle\n0, 0\n2, 4\n4, 4\n")
    d = Slave("Driver", version)
    try:
        init = dict(referenceProfile=2)
        d.enter_init()
        d.set(**init)
        d.fmu.setString([d.vr("referenceTable")], [str(path)])
        d.fmu.exitInitializationMode()
        d.initialized = True
        seen = []
        for k in range(6):
            seen.append(tuple(d.get("steeringWheelAngleReference", "steeringWheelSpeedReference")))
            d.step(1.0)
        assert seen == [(0, 2), (2, 2), (4, 0), (4, 0), (4, 0), (4, 0)]
    finally:
        d.close()


@pytest.mark.parametrize("version", [2, 3])
def test_malformed_table_fails_initialisation(tmp_path, capsys, version):
    path = tmp_path / "bad.csv"
    path.write_text("0, 0\n1, one\n")
    d = Slave("Driver", version, instance_name="badtable")
    try:
        d.enter_init()
        d.set(referenceProfile=2)
        d.fmu.setString([d.vr("referenceTable")], [str(path)])
        with pytest.raises(Exception):
            d.fmu.exitInitializationMode()
        log = capsys.readouterr().out
        assert "bad.csv, line 2" in log and "'1, one'" in log, log
    finally:
        d.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_path_following_on_the_shipped_track(version):
    """pathFollowing with the shipped synthetic track: a car 1 m left of the start straight,
    heading along it, is 1 m off with no heading error, the driver steers right (a
    positive torque, this rig's right) once its reaction delay has passed, and the speed
    reference is the track's 25 m/s."""
    d = Slave("Driver", version)
    try:
        d.init(driverMode=2)
        torques = []
        for k in range(30):
            d.set(positionX=10.0 + 0.25 * k, positionY=1.0, yawAngle=0.0, longitudinalSpeed=25.0,
                  steeringWheelAngle=0.0, steeringWheelSpeed=0.0)
            d.step(1e-2)
            ey, epsi, s, vref, td = d.get("lateralError", "headingError", "trackDistance",
                                          "longitudinalSpeedReference", "driverTorque")
            torques.append(td)
            assert ey == pytest.approx(1.0, abs=1e-9)
            assert epsi == pytest.approx(0.0, abs=1e-12)
            assert s == pytest.approx(10.0 + 0.25 * k, abs=1e-9)
            assert vref == pytest.approx(25.0)
        # reaction delay 0.12 s = 12 samples of 10 ms: nothing before, then steering right
        assert all(t == 0.0 for t in torques[:12]), torques[:13]
        assert all(t > 0.0 for t in torques[12:]), torques[12:]
    finally:
        d.close()


@pytest.mark.parametrize("version", [2, 3])
def test_path_following_without_a_track_fails_with_a_reason(tmp_path, capsys, version):
    d = Slave("Driver", version, instance_name="notrack")
    try:
        d.enter_init()
        d.set(driverMode=2)
        d.fmu.setString([d.vr("trackFile")], [str(tmp_path / "missing.csv")])
        with pytest.raises(Exception):
            d.fmu.exitInitializationMode()
        log = capsys.readouterr().out
        assert "trackFile" in log and "missing.csv" in log, log
    finally:
        d.fmu.freeInstance()
