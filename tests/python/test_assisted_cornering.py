"""Case 2 under the assistance laws with the neuromuscular driver and one set of its
parameters (python/eps/assisted_cornering.py): the track is taken within the path
bounds under every law, with FrontAssembly's own rack-friction smoothing (2 mm/s) and the
nominal set's (20 mm/s), the driver's torque falls as the assist grows, and the shipped
curve works on the virtual torque sensor too."""

import numpy as np
import pytest

from eps import assisted_cornering as ac
from eps import cornering

# every law at FrontAssembly's default friction (2 mm/s), and at the nominal set's 20 mm/s
# the unassisted run and the virtual torque sensor (docs/assisted_parking.md's table has all of them)
RUNS = [(law, 0.002) for law in ("off", "curve", "curve2", "linear1", "linear3")] + \
       [("off", 0.02), ("virtual", 0.02)]


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("assisted_cornering")
    # in the compiled master, which gives the fmpy master's numbers (test_native_master.py)
    got = [ac.one({"driver": "neuromuscular", "law": law, "friction": f, "fmi": 2, "out": str(out),
                   "master": "native"}) for law, f in RUNS]
    return {(r["law"], r["friction"]): r for r in got}


@pytest.mark.parametrize("law, friction", RUNS)
def test_the_neuromuscular_driver_takes_the_track_within_the_bounds(rows, law, friction):
    r = rows[(law, friction)]
    print({k: v for k, v in r.items() if k != "trace"})
    assert r["completed"], r["lost"]
    # the bounds: |e_y| ≤ 0.5 m max, ≤ 0.2 m rms, the 0.3-1.5 Hz weave ≤ 1.5° rms
    assert r["lateralErrorMax"] <= 0.5
    assert r["lateralErrorRms"] <= 0.2
    assert r["weaveRms"] <= 1.5
    # the observer's estimates hold at speed under the assist (Case 2's unassisted limits)
    assert r["driverTorqueEstimateRms"] <= 0.25
    assert r["rackForceEstimateRms"] <= 50.0


def test_the_driver_torque_falls_as_the_assist_grows(rows):
    torque = {law: rows[(law, 0.002)]["driverTorqueRms"] for law in ("off", "curve", "curve2", "linear1", "linear3")}
    print(torque)
    assert torque["off"] > torque["curve"] > torque["curve2"]
    assert torque["off"] > torque["linear1"] > torque["linear3"]
    # a linear boost G lightens the torque about as 1 / (1 + G): the demand is the same,
    # only the arm's angle error shrinks
    assert torque["linear1"] * 2 == pytest.approx(torque["off"], rel=0.1)
    assert torque["linear3"] * 4 == pytest.approx(torque["off"], rel=0.1)


def test_the_paper_driver_loses_the_car_under_the_shipped_curve(tmp_path):
    """The contrast: the two-point driver's torque gains fit the unassisted steering, and
    the shipped curve loses the car (1.5 m off) within a few seconds of its first bend."""
    r = ac.one({"driver": "paper", "law": "curve", "friction": 0.02, "fmi": 2, "out": str(tmp_path)})
    assert not r["completed"] and "lateralError" in r["lost"]
    assert r["lostAt"] < 20.0


def test_the_figures_are_what_the_definitions_give():
    """driving_figures on a synthetic record: a 0.8 Hz sine of 2° in the wheel angle comes
    through the band-pass with an rms of 2/√2 (its gain there is about 1), a 0.05 Hz one is
    cut; the lateral error's max and rms after 3 s."""
    t = np.arange(0.0, 60.0, 1e-3)
    inside = np.radians(2.0) * np.sin(2 * np.pi * 0.8 * t)
    outside = np.radians(20.0) * np.sin(2 * np.pi * 0.05 * t)
    ey = np.where(t >= 3.0, 0.1 * np.sin(t), 5.0)
    r = {"time": t, "steeringWheelAngle": inside + outside, "lateralError": ey,
         "driverTorque": np.full_like(t, 2.0), "trackDistance": np.linspace(0.0, cornering.TRACK_LENGTH, len(t))}
    f = cornering.driving_figures(r)
    assert f["completed"]
    assert f["weaveRms"] == pytest.approx(2.0 / np.sqrt(2.0), rel=0.03)
    assert f["lateralErrorMax"] == pytest.approx(0.1, rel=1e-3)
    assert f["lateralErrorRms"] == pytest.approx(0.1 / np.sqrt(2.0), rel=0.02)
    assert f["driverTorqueRms"] == pytest.approx(2.0)
