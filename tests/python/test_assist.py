"""The AssistController FMU in the loop (python/eps/assisted_parking.py): its boost
table's errors through the FMU, assisted parking on the torque sensor and on the
driver-torque estimate, and the compensation filter's effect on the hands-free loop, in
the FMUs and in an independent linear model."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from eps import assisted_parking as ap
import eps


@pytest.mark.parametrize("version", [2, 3])
def test_a_malformed_boost_table_is_refused_with_its_file_line_and_what_was_expected(version, tmp_path):
    bad = tmp_path / "boost.csv"
    bad.write_text("# speeds\nlabel, 0, 10\n0, 0, 0\n1, 4\n")
    got = []
    s = eps.Slave("AssistController", version, log=lambda status, text: got.append((status, text)))
    try:
        with pytest.raises(FMICallException):
            s.init(boostTable=str(bad))
    finally:
        s.close()
    assert got and got[0][0] == 3
    msg = got[0][1]
    assert f"boost table {bad}, line 4: expected 3 finite numbers 'inputTorque, assist at each of the 2 speeds', found '1, 4'" in msg, msg


@pytest.fixture(scope="module")
def parking_runs():
    return ap.compare(2)


def test_assisted_parking_on_the_torque_sensor(parking_runs):
    off = parking_runs["unassisted"][1]
    on = parking_runs["torque sensor"][1]
    late = f"Td peak after {ap.AFTER} s [N.m]"
    print(off, on)
    # at most a third of the unassisted peak once the assist has faded in (the first
    # instants are the driver model's damping on the reference's initial speed, 19.7 N·m)
    assert on[late] <= off[late] / 3.0
    assert on["Td rms [N.m]"] <= off["Td rms [N.m]"] / 3.0
    # no sustained oscillation: the column speed's variance above 5 Hz stays below 1e-4
    assert on["column speed above 5 Hz [share]"] < 1e-4
    # the observer keeps working with the assist current as its known input, within the
    # Case 1 limits with the simulated rig (test_parking.py)
    assert on["Td estimate rms [N.m]"] < 0.5
    assert on["Fr estimate rms [N]"] < 60.0
    assert on["Fr tracking rms / peak [-]"] < 0.25
    assert on["assist current peak [A]"] <= 30.0


def test_on_the_estimate_the_default_boost_loses_the_loop_and_a_tenth_of_it_holds(parking_runs):
    full = parking_runs["driver-torque estimate"][1]
    tenth = parking_runs["driver-torque estimate, boost × 0.1"][1]
    off = parking_runs["unassisted"][1]
    assert full["column speed above 5 Hz [share]"] > 1e-3
    assert full["Td estimate rms [N.m]"] > 10.0
    assert tenth["column speed above 5 Hz [share]"] < 1e-4
    assert tenth["Td estimate rms [N.m]"] < 0.5
    assert tenth[f"Td peak after {ap.AFTER} s [N.m]"] < off[f"Td peak after {ap.AFTER} s [N.m]"]


def test_the_virtual_torque_sensor_needs_the_observer_at_the_assist_rate():
    """The linearised hands-free loop with the torsion-bar torque of the state estimate as
    the input (taken as exact at the Observer's samples, seen one Observer step late): at the
    Observer's 5 ms it holds a boost slope of about 3, below the shipped curve's 24; at
    1 ms, above it (the lead filter on)."""
    k = ap.default_max_slope()
    at5, at1 = ap.largest_stable_gain(True, hold=5), ap.largest_stable_gain(True, hold=1)
    print(f"largest stable slope on the virtual sensor: {at5:.3g} at 5 ms, {at1:.3g} at 1 ms")
    assert at5 < k < at1
    # the direct sensor is the upper bound of both
    assert at1 < ap.largest_stable_gain(True)


def test_assisted_parking_on_the_virtual_torque_sensor(parking_runs):
    """The shipped curve on the virtual torque sensor, the Observer at 1 ms
    (parking.VIRTUAL_SENSOR_OBSERVER): the driver's peak falls below a third of the
    unassisted one after the fade-in, with no oscillation, and the driver-torque estimate
    stays within the Case 1 limit. The rack-force estimate does not: about 100 N rms
    against Case 1's 60 N, from a rattle of the assist and load loops after each reversal
    (README, Assisted parking); it is bounded here so that it cannot grow unnoticed."""
    off = parking_runs["unassisted"][1]
    on = parking_runs["virtual torque sensor"][1]
    print(on)
    late = f"Td peak after {ap.AFTER} s [N.m]"
    assert on[late] <= off[late] / 3.0
    assert on["column speed above 5 Hz [share]"] < 1e-4
    assert on["Td estimate rms [N.m]"] < 0.5
    assert on["Fr tracking rms / peak [-]"] < 0.25
    assert on["Fr estimate rms [N]"] < 150.0


def test_without_the_filter_the_default_boost_oscillates_hands_free_and_with_it_settles():
    free = {f: ap.hands_free(f) for f in (False, True)}
    late = {f: np.max(np.abs(r["torsionBarTorque"][r["time"] >= 1.0])) for f, r in free.items()}
    print(late)
    assert late[False] > 1.0      # a limit cycle at the current limit (about ±4.4 N·m)
    assert np.max(np.abs(free[False]["assistCurrent"][free[False]["time"] >= 1.0])) >= 29.9
    assert late[True] < 0.1       # settled
    # the linearised loop at the shipped curve's steepest slope
    k = ap.default_max_slope()
    assert k == 24.0
    assert ap.spectral_radius(k, False)[0] > 1.0
    assert ap.spectral_radius(k, True)[0] < 1.0
    assert ap.largest_stable_gain(False) < k < ap.largest_stable_gain(True)


def test_the_linear_model_predicts_the_fmus_growing_oscillation(tmp_path):
    """Cross-check of the linear model against the FMUs on a linear boost (slope 12, no
    dead band, no fade), released with a small twist so that the current stays inside the
    30 A of the rig: the same frequency and the same growth per 0.1 s, within 5 %."""
    k = 12.0
    table = tmp_path / "linear.csv"
    table.write_text(f"x, 0\n0, 0\n10, {10 * k}\n")
    r = ap.hands_free(False, twist=0.001, stop=0.45,
                      assist={"boostTable": str(table), "assistFadeTime": 0.0})
    t, ts = r["time"], r["torsionBarTorque"]
    assert np.max(np.abs(r["assistCurrent"])) < 29.0
    m = t > 0.1
    x = ts[m]
    crossings = t[m][1:][np.sign(x[1:]) != np.sign(x[:-1])]
    f_fmu = (len(crossings) - 1) / 2.0 / (crossings[-1] - crossings[0])
    env = [np.max(np.abs(ts[(t >= a) & (t < a + 0.1)])) for a in (0.1, 0.2, 0.3)]
    growth_fmu = math.sqrt(env[2] / env[0])
    rho, f_lin = ap.spectral_radius(k, False)
    growth_lin = rho ** round(0.1 / ap.H)
    print(f_fmu, f_lin, growth_fmu, growth_lin)
    assert abs(f_fmu / f_lin - 1.0) < 0.05
    assert abs(growth_fmu / growth_lin - 1.0) < 0.05


@pytest.mark.parametrize("version", [2, 3])
def test_the_switch_fades_the_assist_out_and_in_through_the_fmi_boolean_input(version):
    s = eps.Slave("AssistController", version)
    try:
        s.init(assistFadeTime=0.1, compensationFilter=False)
        s.set(torsionBarTorqueMeasured=1.0)
        # 8 N·m at 1 N·m in parking (the shipped curve) over Na·kt,a = 0.797 N·m/A
        full = 8.0 / (15.93369 * 0.05)

        def run(n):
            out = []
            for _ in range(n):
                s.step(1e-3)
                out.append(s.get("assistCurrentReference", "assistWeight"))
            return np.array(out)

        on = run(150)
        assert on[0, 1] < 0.01 and on[-1, 1] == 1.0
        assert abs(on[-1, 0] - full) < 1e-9
        s.set(assistEnabled=False)
        off = run(150)
        assert np.all(np.diff(off[:, 0]) <= 1e-12) and off[-1, 0] == 0.0 and off[-1, 1] == 0.0
        assert 0.3 < off[49, 1] < 0.7   # halfway through the fade
        assert s.get_int("assistCurrentLimited") == 0
    finally:
        s.close()
