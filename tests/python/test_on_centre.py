"""The on-centre weave test (python/eps/on_centre.py): its figure code on synthetic
loops whose figures are known in closed form, and the test on the rig: the 2 m/s² search,
what the assistance laws do to the figures, FMI 2 against FMI 3, metrics.json against the
written time series, and the table of docs/on_centre.md against a fresh run."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from eps import on_centre as oc

ROOT = Path(__file__).resolve().parents[2]
DT = 0.01
OMEGA = 2 * math.pi / oc.PERIOD
STEP = OMEGA * DT           # the phase of one sample
LAWS = ["off", "curve", "linear:1"]
# the comparison of docs/on_centre.md (FMI 2)
README_LAWS = ["off", "curve", "curve:2", "linear:1", "linear:3"]


def loop(amplitude=10.0, peak=2.0, lag=0, gain=1.5, width=0.0, yaw_lag=0, phase=0, cycles=4,
         yaw_sign=1.0):
    """A synthetic weave: θ = A sin φ [deg], a_y = P sin(φ − α), T = G·a_y + w·cos(φ − α),
    r = ±sin(φ − β); α, β and the start phase in whole samples, so that the sampling is
    symmetric about each crossing."""
    t = np.arange(round(cycles * oc.PERIOD / DT)) * DT
    phi = OMEGA * t + phase * STEP
    psi = phi - lag * STEP
    angle = np.radians(amplitude * np.sin(phi))
    ay = peak * np.sin(psi)
    torque = gain * ay + width * np.cos(psi)
    yaw = yaw_sign * 0.1 * np.sin(phi - yaw_lag * STEP)
    return t, angle, torque, ay, yaw


@pytest.mark.parametrize("amplitude", [10.0, -10.0])
@pytest.mark.parametrize("gain", [1.5, -1.5])
@pytest.mark.parametrize("phase", [0, 125, 250])
def test_a_linear_map_gives_its_slopes_and_no_loop(amplitude, gain, phase):
    f = oc.figures(*loop(amplitude, 2.0, lag=0, gain=gain, phase=phase))
    assert f["lateralAccelerationPeak"] == pytest.approx(2.0, rel=1e-12)
    assert f["steeringSensitivity"] == pytest.approx(2.0 / abs(amplitude), rel=1e-9)
    assert f["torqueGradientAtZero"] == pytest.approx(abs(gain), rel=1e-9)
    assert f["torqueGradientAtOne"] == pytest.approx(abs(gain), rel=1e-9)
    for k in ("torqueAtZero", "angleHysteresis", "torqueDeadband", "yawRateLag"):
        assert f[k] == pytest.approx(0.0, abs=1e-9), k
    assert f["steeringWheelAngleAmplitude"] == pytest.approx(abs(amplitude), rel=1e-12)


@pytest.mark.parametrize("amplitude", [10.0, -10.0])
@pytest.mark.parametrize("lag", [16, -16])            # a_y lagging or leading: both loop directions
@pytest.mark.parametrize("gain, width", [(1.5, 0.6), (-1.5, 0.6), (1.5, -0.6), (0.8, 0.0)])
@pytest.mark.parametrize("yaw_sign", [1.0, -1.0])
def test_an_ellipse_of_known_width_gives_its_hysteresis(amplitude, lag, gain, width, yaw_sign):
    alpha = lag * STEP
    f = oc.figures(*loop(amplitude, 2.0, lag=lag, gain=gain, width=width, yaw_lag=9, yaw_sign=yaw_sign))
    # a_y = 0 at φ = α (+ kπ): θ = ±A sin α on the two branches
    assert f["angleHysteresis"] == pytest.approx(2 * abs(amplitude * math.sin(alpha)), rel=1e-4)
    # there T = ±w
    assert f["torqueAtZero"] == pytest.approx(abs(width), rel=1e-12, abs=1e-12)
    # T = 0 at φ − α = −atan(w / (G P)): θ = ±A sin(α − atan(w / (G P)))
    assert f["torqueDeadband"] == pytest.approx(
        2 * abs(amplitude * math.sin(alpha - math.atan(width / (gain * 2.0)))), rel=1e-4)
    # about a_y = 0 the width is even in a_y and the samples symmetric: the slope is G's
    assert f["torqueGradientAtZero"] == pytest.approx(abs(gain), rel=1e-9)
    if width == 0.0:
        assert f["torqueGradientAtOne"] == pytest.approx(abs(gain), rel=1e-9)
    assert f["lateralAccelerationPeak"] == pytest.approx(2.0, rel=1e-12)
    # a yaw rate 9 samples behind the angle, whatever its sign convention
    assert f["yawRateLag"] == pytest.approx(9 * DT, rel=1e-9)


def test_only_the_last_two_cycles_count():
    t, angle, torque, ay, yaw = loop(10.0, 2.0, lag=16, width=0.6)
    f = oc.figures(t, angle, torque, ay, yaw)
    start = t < 2 * oc.PERIOD
    spoilt = [np.where(start, 3.0 * x + 1.0, x) for x in (angle, torque, ay, yaw)]
    assert oc.figures(t, *spoilt) == f


def test_a_series_the_figures_cannot_be_taken_from_is_refused_with_the_reason():
    t, angle, torque, ay, yaw = loop(cycles=1)
    with pytest.raises(ValueError, match="2 cycles of 5 s need 1000 samples"):
        oc.figures(t, angle, torque, ay, yaw)
    # a weave that never reaches 1 m/s²: no window for the sensitivity
    t, angle, torque, ay, yaw = loop(peak=0.5)
    with pytest.raises(ValueError, match=r"steeringSensitivity \(rising, \+1 m/s2\): 0 samples"):
        oc.figures(t, angle, torque, ay, yaw)


def test_laws_are_parsed_and_bad_ones_refused():
    assert oc.parse_law("off") == ("off", None)
    assert oc.parse_law("curve") == ("curve", 1.0)
    assert oc.parse_law("curve:2") == ("curve", 2.0)
    assert oc.parse_law("linear:0.5") == ("linear", 0.5)
    for bad in ("linear:x", "linear:-1", "curve:nan", "off:1", "boost"):
        with pytest.raises(ValueError, match="law"):
            oc.parse_law(bad)
    with pytest.raises(ValueError, match="amplitude"):
        oc.run(float("nan"))


# ---- on the rig ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def weave(tmp_path_factory):
    """The comparison of docs/on_centre.md (FMI 2), and its laws of the issue in FMI 3, through the
    script's main, in the compiled master (the fmpy master's numbers: test_native_master.py)."""
    out = {}
    for version, laws in ((2, README_LAWS), (3, LAWS)):
        d = tmp_path_factory.mktemp(f"on_centre_fmi{version}")
        rows = oc.main(["--compare", *laws, "--fmi", str(version), "--out", str(d), "--master", "native"])
        out[version] = (d, {r["law"]: r for r in rows})
    return out


def test_the_search_finds_2_m_s2_for_every_law(weave):
    for version, (_, rows) in weave.items():
        for law, r in rows.items():
            print(version, law, r["search"])
            assert r["figures"]["lateralAccelerationPeak"] == pytest.approx(2.0, abs=0.04)


def test_the_assist_lightens_the_steering_and_leaves_the_car_alone(weave):
    f = {law: r["figures"] for law, r in weave[2][1].items()}
    print(json.dumps(f, indent=1))
    # the steering sensitivity is the car's: the assist changes it only through the
    # torsion bar's twist
    assert abs(f["curve"]["steeringSensitivity"] / f["off"]["steeringSensitivity"] - 1) < 0.10
    # the shipped curve lightens the torque about 1 m/s²; about 0 too: there the torque the
    # friction and the car's lag leave (about 1.2 N·m) is past the curve's 0.3 N·m dead band
    assert f["curve"]["torqueGradientAtOne"] < f["off"]["torqueGradientAtOne"]
    assert f["curve"]["torqueGradientAtZero"] < f["off"]["torqueGradientAtZero"]
    # a linear boost of G makes both gradients 1 + G times smaller
    for law, g in (("linear:1", 1.0), ("linear:3", 3.0)):
        for k in ("torqueGradientAtZero", "torqueGradientAtOne"):
            assert f["off"][k] / f[law][k] == pytest.approx(1.0 + g, rel=0.15), (law, k)


def test_fmi_2_and_fmi_3_give_the_same_figures(weave):
    for law in LAWS:
        a, b = weave[2][1][law]["figures"], weave[3][1][law]["figures"]
        assert a.keys() == b.keys()
        for k in a:
            assert a[k] == pytest.approx(b[k], rel=1e-12, abs=1e-12), (law, k)


def read_csv(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def test_metrics_json_is_what_the_definitions_give_on_the_written_series(weave):
    d, rows = weave[2]
    metrics = json.loads((d / "metrics.json").read_text())
    assert metrics["units"] == oc.FIGURES
    for law in README_LAWS:
        m = metrics["laws"][law]
        s = read_csv(d / m["csv"])
        for col in ("time", "steeringWheelAngle", "driverTorque", "lateralAcceleration", "yawRate"):
            assert col in s, col
        assert np.allclose(np.diff(s["time"]), oc.SAMPLE, atol=1e-9)
        again = oc.figures(s["time"], s["steeringWheelAngle"], s["driverTorque"], s["lateralAcceleration"],
                           s["yawRate"])
        for k, v in again.items():
            # the CSV keeps 10 significant digits
            assert m[k] == pytest.approx(v, rel=1e-6, abs=1e-9), (law, k)
        # two figures recomputed here without the script's code: the peak over the last
        # two cycles, and the sine's amplitude from the Driver's own reference
        last = s["time"] > s["time"][-1] - 2 * oc.PERIOD
        assert m["lateralAccelerationPeak"] == pytest.approx(np.max(np.abs(s["lateralAcceleration"][last])),
                                                             rel=1e-9)
        assert m["amplitude"] == pytest.approx(np.degrees(np.max(np.abs(s["steeringWheelAngleReference"]))),
                                               rel=1e-4)


def test_the_page_shows_this_comparison(weave):
    text = (ROOT / "docs" / "on_centre.md").read_text()
    fresh = oc.table(list(weave[2][1].values()))
    assert fresh in text, f"docs/on_centre.md's table is not this run's:\n{fresh}"
    assert "](on_centre_comparison.png)" in text
