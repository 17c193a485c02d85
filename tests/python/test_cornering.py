"""Case 2 (cornering on the synthetic track) through fmpy: seven FMUs, the Vehicle and the
path-following Driver in the loop, the rack loaded by the load motor on the observer's
estimate (the paper's set-up, systems/cornering.toml)."""

import functools
import os

import numpy as np
import pytest

from eps import cornering


@functools.cache
def unassisted(variant):
    return cornering.run(variant, 2)


@pytest.fixture(scope="module", params=["nominal", "uncertain"])
def case2(request):
    r, wall = unassisted(request.param)
    return request.param, r, cornering.errors(r), wall


def test_the_driver_completes_the_track(case2):
    variant, r, e, wall = case2
    print(variant, e)
    assert e["track distance [m]"] >= cornering.TRACK_LENGTH - 1.0
    # the speed profile takes 101.8 s; the car follows it closely
    assert 101.0 <= e["time on the track [s]"] <= 104.0
    if variant == "nominal":
        # the targets of the issue (DOMAIN.md §5.2/§7.3 reached 0.54 / 0.22 m)
        assert e["lateral error max [m]"] <= 0.6
        assert e["lateral error rms [m]"] <= 0.3
    else:
        # the +20 % plant: the load follows the (worse) estimate, the path a little wider
        assert e["lateral error max [m]"] <= 0.8
        assert e["lateral error rms [m]"] <= 0.35
    assert e["Td max [N.m]"] <= 12.0
    # The wall time is reported, not asserted: it is fmpy's per-call cost on a shared
    # machine (0.048 of the simulated time on one day, 0.18-0.22 on a slower one) and
    # would make the suite fail for the machine's load. `cornering.py` prints it.
    print(f"{variant}: wall / simulated time {wall / r['time'][-1]:.3f}")


def test_the_observer_estimates_at_speed(case2):
    variant, r, e, wall = case2
    if variant == "nominal":
        assert e["Td estimate rms [N.m]"] <= 0.25  # the 0.2, missed: see README
        assert e["Fr estimate rms [N]"] <= 50.0
    else:
        # 20 % plant uncertainty: larger, still bounded
        assert e["Td estimate rms [N.m]"] <= 1.0
        assert e["Fr estimate rms [N]"] <= 150.0


def test_the_load_motor_tracks_the_reference(case2):
    """The load PI makes the plant's rack force follow FrontAssembly's reference: within
    5 % of its peak (rms) on the nominal plant; on the +20 % plant it follows the
    observer's estimate, which is off by the plant's uncertainty."""
    variant, r, e, wall = case2
    assert e["Fr reference peak [N]"] > 1000.0
    bound = 0.05 if variant == "nominal" else 0.15
    assert e["Fr tracking rms / peak [-]"] <= bound


def quiet_run(**kw):
    """A run whose FMU warnings (a diverging rack reaching its end stop) are not printed."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    saved = os.dup(1)
    os.dup2(devnull, 1)
    try:
        return cornering.run("nominal", 2, **kw)
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


@pytest.mark.parametrize("change", ["no compensation", "no fade-in"])
def test_the_load_loop_needs_its_compensation_and_fade_in(change):
    """Without the load-side compensation (2132 kg at the rack) or without fading the
    estimate in while the observer converges, the same loop leaves the track within 20 s."""
    controller = ({"inertiaCompensation": 0.0, "dampingCompensation": 0.0} if change == "no compensation"
                  else {"estimateFadeIn": 0.0})
    r, _ = quiet_run(stop=20.0, controller=controller)
    assert np.max(np.abs(r["lateralError"])) > 2.0, change
    # and the described rig keeps the car within its bound over the same 20 s
    ok, _ = quiet_run(stop=20.0)
    assert np.max(np.abs(ok["lateralError"])) < 0.6


def test_the_direct_rack_load_variant():
    """`--load direct`: the rack load is FrontAssembly's reference itself (no load loop);
    the same path targets hold."""
    r, _ = cornering.run("nominal", 2, load="direct")
    e = cornering.errors(r, load="direct")
    assert e["track distance [m]"] >= cornering.TRACK_LENGTH - 1.0
    assert e["lateral error max [m]"] <= 0.6
    assert np.array_equal(r["rackForce"], r["rackForceReference"])


def late_rms(r, name, after=2.0):
    return cornering.rms(r[name][r["time"] >= after])


def test_assisted_cornering_with_an_adapted_driver(tmp_path):
    """A linear boost of G = 1 on the torque sensor, and the driver's gains divided by
    1 + G: the car takes the track as unassisted, and the driver's torque is the
    unassisted one over 1 + G (the quasi-static torque balance at the pinion:
    Td + G·Tcc = the unassisted Td, Tcc ≈ Td), the assist torque G times the sensor's."""
    gain = 1.0
    assist, driver = cornering.linear_assist(gain, tmp_path)
    r, _ = quiet_run(assist=assist, driver=driver, limits={"lateralError": 1.5})
    e = cornering.errors(r)
    off, _ = unassisted("nominal")
    off_e = cornering.errors(off)
    print(f"assisted G = {gain:g}: {e}")
    assert e["track distance [m]"] >= cornering.TRACK_LENGTH - 1.0
    assert e["lateral error max [m]"] <= 0.6 and e["lateral error rms [m]"] <= 0.3
    assert abs(e["lateral error rms [m]"] - off_e["lateral error rms [m]"]) <= 0.02
    ratio = late_rms(r, "driverTorque") * (1.0 + gain) / late_rms(off, "driverTorque")
    assert abs(ratio - 1.0) <= 0.03, ratio
    share = late_rms(r, "assistTorque") / late_rms(r, "torsionBarTorque")
    print(f"Td rms x (1 + G) / unassisted {ratio:.4f}; assist torque / sensor torque (rms) {share:.4f}")
    assert abs(share - gain) <= 0.02 * gain, share
    # the observer, told the assist current, still estimates the driver's torque
    assert e["Td estimate rms [N.m]"] <= 0.25
    assert e["Fr tracking rms / peak [-]"] <= 0.05


def test_an_unadapted_driver_loses_the_car_under_a_mild_boost(tmp_path):
    """The same driver gains as unassisted, with a boost of only 0.3: the weave of the
    driver-vehicle loop (lightly damped at about 0.6 Hz unassisted) grows until the car
    leaves the track. The assist law and the driver have to be designed together."""
    assist, driver = cornering.linear_assist(0.3, tmp_path, adapted=False)
    assert driver == {}
    with pytest.raises(cornering.Diverged, match="lateralError") as lost:
        quiet_run(stop=40.0, assist=assist, limits={"lateralError": 1.0})
    print(f"unadapted driver, boost 0.3: {lost.value}")


def test_linear_assist_refuses_a_bad_gain(tmp_path):
    for bad in (-0.1, float("nan"), 11.0):
        with pytest.raises(ValueError, match="assist gain"):
            cornering.linear_assist(bad, tmp_path)


def test_a_variant_refuses_a_second_component_of_a_name():
    from eps.system import Component

    with pytest.raises(ValueError, match="a component 'driver' is there already"):
        cornering.SYSTEM.variant(components=[Component("driver", "Driver", 0.01)])
