"""The Driver FMU: the sine reference and the arm impedance, and a CSV table reference
(including a malformed one)."""

import math

import pytest

from eps.fmu import Slave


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


def pursuit_demand(offset: float, u: float, start: dict) -> float:
    """The neuromuscular driver's angle demand beside a straight road, `offset` to its
    left and heading along it, by the pursuit formula: each preview point d_i = u·t_i ahead
    on the road is seen at the bearing atan(−offset/d_i), on the circle of curvature
    2·sin(bearing)/ρ_i, ρ_i = hypot(d_i, offset)."""
    n = int(start["previewPoints"])
    near, far = start["previewNearTime"], start["previewFarTime"]
    times = [near + (far - near) * i / (n - 1) for i in range(n)] if n > 1 else [near]
    kappa = sum(2.0 * math.sin(math.atan(-offset / (u * t))) / math.hypot(u * t, offset) for t in times) / n
    delta = (start["wheelbase"] + start["understeerGradient"] * u * u) * kappa
    return -start["steeringRatio"] * delta


@pytest.mark.parametrize("version", [2, 3])
def test_neuromuscular_driver_aims_by_pursuit_and_pulls_the_wheel_there(version):
    """pathFollowingNeuromuscular on the shipped track, 1 m left of the start straight at
    25 m/s: the angle demand is the pursuit demand (to the right: positive), and with the
    wheel held at 0 the arm's torque pulls towards it and settles at the series stiffness
    of the muscles (co-contraction and reflex) and the grip."""
    from eps.fmu import start_values

    start = start_values("Driver")
    want = pursuit_demand(1.0, 25.0, start)
    assert want > 0.0
    d = Slave("Driver", version)
    try:
        d.init(driverMode=3)
        torques = []
        for k in range(3000):
            d.set(positionX=10.0, positionY=1.0, yawAngle=0.0, longitudinalSpeed=25.0,
                  steeringWheelAngle=0.0, steeringWheelSpeed=0.0)
            d.step(1e-3)
            demand, td, ey = d.get("steeringWheelAngleReference", "driverTorque", "lateralError")
            torques.append(td)
            assert demand == pytest.approx(want, rel=1e-6)
            assert ey == pytest.approx(1.0, abs=1e-9)
        m = start["muscleStiffness"] + start["reflexStiffness"]
        series = m * start["gripStiffness"] / (m + start["gripStiffness"])
        assert torques[0] > 0.0
        assert torques[-1] == pytest.approx(series * want, rel=1e-6)
    finally:
        d.close()


@pytest.mark.parametrize("version", [2, 3])
def test_neuromuscular_driver_state_replays_bit_for_bit(version):
    d = Slave("Driver", version)
    try:
        d.init(driverMode=3)

        def drive(k0, n):
            out = []
            for k in range(k0, k0 + n):
                d.set(positionX=0.5 * k, positionY=0.3 * math.sin(k / 50), yawAngle=0.01, longitudinalSpeed=25.0,
                      steeringWheelAngle=0.02 * math.sin(k / 30), steeringWheelSpeed=0.02 / 30 * math.cos(k / 30))
                d.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
                out.append(d.get("driverTorque", "steeringWheelAngleReference", "lateralError"))
            return out

        drive(0, 300)
        state = d.fmu.getFMUState()
        first = drive(300, 200)
        d.fmu.setFMUState(state)
        assert drive(300, 200) == first
        assert first[0] != first[-1]
    finally:
        d.close()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("values, words", [
    ({"previewNearTime": 1.0, "previewFarTime": 0.5}, ["previewFarTime = 0.5 s", "previewNearTime = 1 s"]),
    ({"reflexDelay": 0.2, "armStep": 1e-4}, ["reflexDelay = 0.2 s", "2000 samples", "armStep = 0.0001 s",
                                             "at most 511"]),
])
def test_neuromuscular_driver_refuses_bad_settings_with_a_reason(version, values, words, capsys):
    d = Slave("Driver", version, instance_name="badnm")
    try:
        d.enter_init()
        d.set(driverMode=3, **values)
        with pytest.raises(Exception):
            d.fmu.exitInitializationMode()
        log = capsys.readouterr().out
        assert all(w in log for w in words), log
    finally:
        d.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_neuromuscular_driver_warns_once_when_stepped_slower_than_its_arm(version):
    got = []
    d = Slave("Driver", version, log=lambda status, text: got.append((status, text)))
    try:
        d.init(driverMode=3)
        for _ in range(5):
            d.set(positionX=0.0, positionY=0.0, yawAngle=0.0, longitudinalSpeed=25.0)
            d.step(1e-2)
    finally:
        d.close()
    warnings = [t for s, t in got if s == 1]
    assert len(warnings) == 1, got
    assert "communication step 0.01 s is longer than armStep = 0.001 s" in warnings[0]
