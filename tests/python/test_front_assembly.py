"""FrontAssembly through fmpy: kinematics against DOMAIN.md §2.3, eq (14) against finite
differences, the tyre against DOMAIN.md §3.3, malformed tyre files, and the standstill
hysteresis loop (sign, width from the Dahl parameters, independence of the step)."""

import math
from pathlib import Path

import numpy as np
import pytest

from eps.fmu import ROOT, Slave
from eps.front_assembly_sweep import AMPLITUDE, FREQUENCY, loop_half_width, parking_sweep

# DOMAIN.md §2.3: ur [mm], δ_L, δe_L, γ_L, δ_R, δe_R, γ_R [deg]
TABLE = [
    (-80, 42.79, 41.29, 5.98, 35.83, 34.89, 0.09),
    (-70, 35.36, 34.16, 4.56, 31.10, 30.29, -0.21),
    (-50, 23.60, 22.85, 2.61, 21.97, 21.40, -0.55),
    (-30, 13.62, 13.22, 1.27, 13.13, 12.78, -0.56),
    (-10, 4.44, 4.31, 0.34, 4.39, 4.27, -0.26),
    (0, 0, 0, 0, 0, 0, 0),
    (30, -13.13, -12.78, -0.56, -13.62, -13.22, 1.27),
    (50, -21.97, -21.40, -0.55, -23.60, -22.85, 2.61),
    (70, -31.10, -30.29, -0.21, -35.36, -34.16, 4.56),
    (80, -35.83, -34.89, 0.09, -42.79, -41.29, 5.98),
]
ANGLES = ["kingpinAngleFrontLeft", "steerAngleFrontLeft", "camberFrontLeft",
          "kingpinAngleFrontRight", "steerAngleFrontRight", "camberFrontRight"]


@pytest.fixture(params=[2, 3])
def fa(request):
    s = Slave("FrontAssembly", request.param, instance_name="fa")
    yield s
    s.close()


def test_kinematics_match_domain_table(fa):
    fa.init()
    for row in TABLE:
        fa.set(rackPosition=row[0] * 1e-3)
        got = np.degrees(fa.get(*ANGLES))
        assert np.max(np.abs(got - np.array(row[1:]))) <= 0.05, (row, got)


def test_gear_ratio_matches_finite_differences(fa):
    fa.init()
    h = 1e-6
    for ur in np.linspace(-0.08, 0.08, 33):
        for side in ("Left", "Right"):
            fa.set(rackPosition=ur + h)
            d2, = fa.get(f"kingpinAngleFront{side}")
            fa.set(rackPosition=ur - h)
            d1, = fa.get(f"kingpinAngleFront{side}")
            fa.set(rackPosition=ur)
            g, = fa.get(f"steeringGearRatioFront{side}")
            fd = (d2 - d1) / (2 * h)
            assert abs(g - fd) <= 1e-6 * abs(fd), (ur, side, g, fd)


def test_rolling_tyre_matches_domain_table(fa):
    """Straight ahead at 20 m/s with a lateral speed that makes α = 2°: the left tyre
    (the file's side) gives Fy0 and Mz0 of DOMAIN.md §3.3 at Fz = 4000 N, γ = 0."""
    fa.init(frontAxleDistance=0.0)
    u = 20.0
    fa.set(longitudinalSpeed=u, lateralSpeed=u * math.tan(math.radians(2.0)),
           wheelLoadFrontLeft=4000.0, rackPosition=0.0)
    alpha, fx, fy, mz = fa.get("slipAngleFrontLeft", "tyreForceXFrontLeft",
                               "tyreForceYFrontLeft", "tyreMomentZFrontLeft")
    assert math.degrees(alpha) == pytest.approx(2.0, rel=1e-9)
    assert fy == pytest.approx(-2173.19, rel=1e-3)
    assert mz == pytest.approx(52.312, rel=1e-3)
    # the right tyre mirrors the left file: a left slide gives the mirrored force
    fyr, = fa.get("tyreForceYFrontRight")
    assert fyr < 0 and abs(fyr) == pytest.approx(abs(fy), rel=0.1)


def write(tmp_path: Path, text: str) -> str:
    p = tmp_path / "bad.tir"
    p.write_text(text)
    return str(p)


SEDAN = (ROOT / "resources" / "tires" / "Sedan_Pac02Tire.tir").read_text()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("edit, expected", [
    (lambda t: t.replace("PKY1                     = -21.92", ""), "missing key PKY1"),
    (lambda t: t.replace("PDY1                     = 1.0489", "PDY1 = 1.0x89"), "key PDY1: expected a number, found '1.0x89'"),
    (lambda t: t.replace("[VERTICAL]", "[VERTICALS]"), "unknown section [VERTICALS]"),
])
def test_malformed_tyre_file_fails_initialisation(tmp_path, capsys, version, edit, expected):
    s = Slave("FrontAssembly", version, instance_name="badtyre")
    try:
        path = write(tmp_path, edit(SEDAN))
        s.enter_init()
        s.fmu.setString([s.vr("tyreFile")], [path])
        with pytest.raises(Exception):
            s.fmu.exitInitializationMode()
        log = capsys.readouterr().out
        assert expected in log and "bad.tir" in log, log
        if "line" not in expected and "missing" not in expected:
            assert "line " in log
    finally:
        s.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_missing_tyre_file_fails_initialisation(tmp_path, capsys, version):
    s = Slave("FrontAssembly", version, instance_name="notyre")
    try:
        s.enter_init()
        s.fmu.setString([s.vr("tyreFile")], [str(tmp_path / "nope.tir")])
        with pytest.raises(Exception):
            s.fmu.exitInitializationMode()
        assert "cannot read" in capsys.readouterr().out
    finally:
        s.fmu.freeInstance()


def kingpin_axis_z():
    """e·k of the default hard points (DOMAIN.md §2.3), computed here."""
    q = np.array([0.0105, 0.7131, 0.16])
    c = np.array([-0.0399, 0.5468, 0.88])
    e = (c - q) / np.linalg.norm(c - q)
    return e[2]


@pytest.mark.parametrize("version", [2, 3])
def test_parking_hysteresis_loop(version):
    one = parking_sweep(version, step=1e-3)
    ten = parking_sweep(version, step=1e-2)
    fr = np.array([r["rackForceReference"] for r in one])
    ur = np.array([r["rackPosition"] for r in one])
    vr = np.array([r["rackSpeed"] for r in one])
    # opposes the rack motion away from the reversals at ±65 mm
    far = (np.abs(ur) < 0.04) & (np.abs(vr) > 0.005) & (np.arange(len(fr)) > 2000)
    assert far.sum() > 5000
    assert np.all(fr[far] * vr[far] > 0)
    # width from the Dahl parameters: saturated bore torque Mmax = (2/3) mu Fz Rc per tyre
    # through the steering-gear ratio and the axis inclination, plus the rack friction
    s = Slave("FrontAssembly", version)
    try:
        s.init()
        g = s.get("steeringGearRatioFrontLeft", "steeringGearRatioFrontRight")
        mu, rc, fc, fz = s.get("parkingFriction", "contactPatchRadius", "rackFriction", "wheelLoadFrontLeft")
    finally:
        s.close()
    mmax = 2 / 3 * mu * fz * rc
    expected = (abs(g[0]) + abs(g[1])) * kingpin_axis_z() * mmax + fc * math.tanh(AMPLITUDE * 2 * math.pi * FREQUENCY / 0.002)
    assert loop_half_width(one) == pytest.approx(expected, rel=0.01)
    assert 3500 < np.max(np.abs(fr)) < 4500  # DOMAIN.md §4.2: about 4 kN
    # 1 ms and 10 ms communication steps give the same loop (at the common points)
    fr10 = np.array([r["rackForceReference"] for r in ten])
    assert np.max(np.abs(fr[::10] - fr10)) <= 0.01 * np.max(np.abs(fr))
