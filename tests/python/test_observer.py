"""The Observer FMU on the linear plant alone (EpsPlant with rackLoad = external, eq 20)
with known driver torque and rack force: the estimates converge to the truth."""

import math

import numpy as np
import pytest

from eps.fmu import Slave


@pytest.mark.parametrize("version", [2, 3])
def test_observer_converges_on_the_linear_plant(version):
    plant = Slave("EpsPlant", version, instance_name="plant")
    obs = Slave("Observer", version, instance_name="observer")
    try:
        plant.init(rackLoad=2)
        obs.init()
        rows = []
        est = obs.get("driverTorqueEstimated", "rackForceEstimated", "steeringWheelAngleEstimated")
        for k in range(8001):
            t = k * 1e-3
            td = 8.0 * math.sin(2 * math.pi * t / 5.0)
            fr = 2000.0 * math.sin(2 * math.pi * t / 7.0) + 500.0
            theta, ur = plant.get("steeringWheelAngle", "rackPosition")
            if k % 5 == 0:
                est = obs.get("driverTorqueEstimated", "rackForceEstimated", "steeringWheelAngleEstimated")
                rows.append((t, td, fr, theta, *est))
                obs.set(steeringWheelAngleMeasured=theta, rackPositionMeasured=ur, assistCurrent=0.0)
                obs.step(5e-3)
            plant.set(driverTorque=td, rackForceExternal=fr)
            plant.step(1e-3)
    finally:
        plant.close()
        obs.close()
    r = np.array(rows)
    late = r[:, 0] >= 1.0
    assert np.sqrt(np.mean((r[late, 4] - r[late, 1]) ** 2)) < 0.2
    assert np.sqrt(np.mean((r[late, 5] - r[late, 2]) ** 2)) < 50.0
    assert np.max(np.abs(r[late, 6] - r[late, 3])) < 1e-3
    assert abs(r[0, 6] - r[0, 3]) == pytest.approx(0.5)  # started from the paper's x0


@pytest.mark.parametrize("version", [2, 3])
def test_the_virtual_torque_sensor_is_the_twist_of_the_estimate(version):
    """torsionBarTorqueEstimated is eq (16) on the estimated states, Kc·(θ̂c − ûr/rp), at
    every sample; on the linear plant it converges to the plant's torsion-bar torque, and
    unlike T̂d it holds no column inertia torque (the driver torque here has a 2 Hz part,
    whose Jc·θ̈c the plant's Tcc does not contain either)."""
    from eps.fmu import start_values

    p = start_values("Observer")
    kc, rp = p["torsionBarStiffness"], p["pinionRadius"]
    plant = Slave("EpsPlant", version, instance_name="plant")
    obs = Slave("Observer", version, instance_name="observer")
    try:
        plant.init(rackLoad=2)
        obs.init()
        err = []
        for k in range(4001):
            t = k * 1e-3
            theta, ur, tcc = plant.get("steeringWheelAngle", "rackPosition", "torsionBarTorque")
            if k % 5 == 0:
                virtual, th, u = obs.get("torsionBarTorqueEstimated", "steeringWheelAngleEstimated",
                                         "rackPositionEstimated")
                assert virtual == pytest.approx(kc * (th - u / rp), rel=1e-12, abs=1e-12)
                if t >= 1.0:
                    err.append(virtual - tcc_prev)
                tcc_prev = tcc
                obs.set(steeringWheelAngleMeasured=theta, rackPositionMeasured=ur, assistCurrent=0.0)
                obs.step(5e-3)
            plant.set(driverTorque=8.0 * math.sin(2 * math.pi * t / 5.0) + 2.0 * math.sin(2 * math.pi * 2.0 * t),
                      rackForceExternal=2000.0 * math.sin(2 * math.pi * t / 7.0) + 500.0)
            plant.step(1e-3)
    finally:
        plant.close()
        obs.close()
    # the estimate at a sample is that of the previous sample's measurements
    print(np.sqrt(np.mean(np.square(err))), np.max(np.abs(err)))
    assert np.sqrt(np.mean(np.square(err))) < 0.1
