"""eps-calibrate (python/eps/calibrate.py): the targets file's checks, two feel targets
calibrated from the shipped law and checked by re-running the scenarios with the written
assist.toml (the figures computed here, from the runs' series), an unreachable target, a
resumed calibration against an uninterrupted one, the robust bands and the worst-draw
objective. The law file it writes: test_law_file.py."""

import csv
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eps import calibrate, cornering, law, on_centre, parking

BIN = Path(sys.executable).parent
LIGHT = """\
[onCentre]                       # the ISO 13674-1 weave: 0.2 Hz, 2 m/s² peak
speed = 100                      # km/h
torqueGradientAtOne = { target = 0.8, tolerance = 0.05 }
[parking]
driverTorquePeak = { max = 7.5 }
[cornering]
holdsTheRoad = true
"""
HEAVY = """\
[onCentre]
torqueGradientAtOne = { target = 1.5, tolerance = 0.05 }
torqueGradientAtZero = { max = 1.8 }
[parking]
driverTorquePeak = { max = 12.0 }
[cornering]
holdsTheRoad = true
"""


def calibrate_cli(*args, check=True, timeout=900):
    p = subprocess.run([str(BIN / "eps-calibrate"), *map(str, args), "--no-progress"], capture_output=True,
                       text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"eps-calibrate {' '.join(map(str, args))}: {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p


def rows_of(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("text, message", [
    ("[onCenter]\ntorqueGradientAtOne = { max = 1 }\n", ":1: unknown section [onCenter]"),
    ("[onCentre]\nspeed = 100\ntorqueGradient = { max = 1 }\n", ":3: [onCentre] torqueGradient: unknown figure"),
    ("[parking]\n\ndriverTorquePeak = { maximum = 9 }\n", ":3: [parking] driverTorquePeak: unknown bound 'maximum'"),
    ("[parking]\ndriverTorquePeak = { min = 9, max = 3 }\n", ":2: [parking] driverTorquePeak: min = 9 is above max = 3"),
    ("[onCentre]\ntorqueGradientAtOne = { target = 1.2 }\n", ":2: [onCentre] torqueGradientAtOne: target and tolerance go together"),
    ("[onCentre]\ntorqueGradientAtOne = { target = 1.2, tolerance = 5 }\n", "relative tolerance in (0, 1)"),
    ("[onCentre]\ntorqueGradientAtOne = { target = 1.2, tolerance = 0.1, max = 2 }\n", "not both"),
    ("[onCentre]\ntorqueGradientAtOne = 1.2\n", ":2: [onCentre] torqueGradientAtOne = 1.2: expected { target"),
    ("[onCentre]\nspeed = 500\ntorqueGradientAtOne = { max = 2 }\n", ":2: [onCentre] speed = 500: expected a speed"),
    ("[cornering]\nholdsTheRoad = \"yes\"\n", ":2: [cornering] holdsTheRoad = 'yes': expected true"),
    ("[cornering]\ndriverTorqueRms = { max = \"low\" }\n", ":2: [cornering] driverTorqueRms: max = 'low': expected a number"),
    ("[parking]\n", ":1: [parking] asks for no figure"),
    ("", "no targets"),
    ("[parking\n", "not TOML"),
])
def test_a_malformed_targets_file_is_refused_with_its_line(tmp_path, text, message):
    f = tmp_path / "targets.toml"
    f.write_text(text)
    with pytest.raises(calibrate.TargetsError) as e:
        calibrate.read_targets(f)
    assert message in str(e.value), str(e.value)
    assert str(f) in str(e.value)
    # the command says the same, in one line, and exits 2 before any run
    p = calibrate_cli("--targets", f, "--out", tmp_path / "out", check=False, timeout=60)
    assert p.returncode == 2 and message in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()


def test_the_targets_files_figures_and_bounds():
    f = Path(os.environ.get("TMPDIR", "/tmp")) / f"targets_{os.getpid()}.toml"
    f.write_text(LIGHT)
    try:
        t = calibrate.read_targets(f)
    finally:
        f.unlink()
    assert t == {"onCentre": {"settings": {"speed": 100.0},
                              "targets": {"torqueGradientAtOne": {"target": 0.8, "tolerance": 0.05}}},
                 "parking": {"settings": {}, "targets": {"driverTorquePeak": {"max": 7.5}}},
                 "cornering": {"settings": {}, "targets": {"holdsTheRoad": {"holds": True}}}}
    # every on-centre figure may be bounded
    assert set(calibrate.onCentre_figures()) == set(on_centre.FIGURES)
    # the loss is 0 within half the tolerance, and the bounds are met up to the tolerance
    b = {"target": 0.8, "tolerance": 0.05}
    assert calibrate.loss_of(b, 0.8 * 1.02) == 0 and calibrate.loss_of(b, 0.8 * 1.04) > 0
    assert calibrate.meets(b, 0.8 * 1.049) and not calibrate.meets(b, 0.8 * 1.051)
    assert calibrate.loss_of({"max": 7.5}, 7.4) == 0 and calibrate.loss_of({"max": 7.5}, 9.0) == pytest.approx(0.2)
    assert calibrate.loss_of({"max": 7.5}, math.nan) == calibrate.FAILED


def test_the_boost_table_of_a_point_scales_the_shipped_columns():
    speeds, torques, rows = law.read_table(law.SHIPPED_TABLE)
    x = [1.0, -1.0, 2.0, 0.1, 15.0, 4.0]
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"boost_{os.getpid()}.csv"
    out.write_text(calibrate.boost_table(x))
    try:
        s2, t2, r2 = law.read_table(out)
    finally:
        out.unlink()
    assert s2 == speeds and t2 == torques
    # factor 2 at 0 m/s, 1/2 at 15 m/s, 4 at 35 m/s; at 25 m/s, 2^((−1 + 2)/2) = √2 (linear in the exponent)
    expected = {0.0: 2.0, 15.0: 0.5, 35.0: 4.0, 25.0: 2 ** 0.5, 3.0: 2 ** (1 - 2 * 3 / 15)}
    for j, u in enumerate(speeds):
        if u in expected:
            for i in range(len(torques)):
                assert r2[i][j] == pytest.approx(rows[i][j] * expected[u], rel=1e-12)
    # the AssistController's own checks on the table hold: rows from 0, columns non-decreasing
    assert t2[0] == 0 and all(r == 0 for r in r2[0])
    assert all(r2[i + 1][j] >= r2[i][j] for i in range(len(t2) - 1) for j in range(len(s2)))


def scenario_figures(assist_file: Path) -> dict:
    """The figures of the targets, computed here from the scenarios' series with the law
    read from the written file."""
    p = law.load(assist_file)
    out = {}
    _, f, _, _ = on_centre.measure(2, assist=p, master="native")
    out.update(f)
    r, _ = parking.run("nominal", 2, assist=p, master="native")
    out["driverTorquePeak"] = float(np.max(np.abs(r["driverTorque"][r["time"] >= 0.5])))
    r, _ = cornering.run("nominal", 2, driver={"driverMode": 3}, assist=p, limits={"lateralError": 1.5},
                         master="native")
    late = r["time"] >= 3.0
    e = r["lateralError"][late]
    out["holdsTheRoad"] = bool(r["trackDistance"][-1] >= cornering.TRACK_LENGTH - 1.0
                               and np.max(np.abs(e)) <= 0.5 and np.sqrt(np.mean(e ** 2)) <= 0.2)
    return out


@pytest.mark.parametrize("name, text", [("light", LIGHT), ("heavy", HEAVY)])
def test_a_feel_target_is_met_and_the_written_law_meets_it_in_the_scenarios(tmp_path, name, text):
    targets = tmp_path / f"{name}.toml"
    targets.write_text(text)
    out = tmp_path / name
    p = calibrate_cli("--targets", targets, "--out", out, "--budget", 120)
    print(p.stdout)
    rep = json.loads((out / "report.json").read_text())
    assert rep["met"] and "calibration time:" in p.stdout
    f = scenario_figures(out / "assist.toml")
    print(name, {k: f[k] for k in ("torqueGradientAtOne", "torqueGradientAtZero", "driverTorquePeak", "holdsTheRoad")})
    if name == "light":
        assert abs(f["torqueGradientAtOne"] / 0.8 - 1) <= 0.05
        assert f["driverTorquePeak"] <= 7.5
    else:
        assert abs(f["torqueGradientAtOne"] / 1.5 - 1) <= 0.05
        assert f["torqueGradientAtZero"] <= 1.8
        assert f["driverTorquePeak"] <= 12.0
    assert f["holdsTheRoad"]
    # the shipped law meets neither gradient: the calibration changed it
    shipped = rep["figures"]["shipped"]["torqueGradientAtOne"]
    assert abs(shipped / (0.8 if name == "light" else 1.5) - 1) > 0.05
    # the report's figures are the scenarios' (the same runs, bit for bit)
    assert rep["figures"]["calibrated"]["torqueGradientAtOne"] == f["torqueGradientAtOne"]
    assert (out / "boost_curve.csv").is_file() and (out / "on_centre_loops.png").stat().st_size > 10_000
    md = (out / "report.md").read_text()
    assert "Every target is met." in md and "| onCentre | torqueGradientAtOne |" in md


def test_an_unreachable_target_ends_with_the_best_law_and_what_holds_it_back(tmp_path):
    targets = tmp_path / "t.toml"
    targets.write_text("[parking]\ndriverTorquePeak = { max = 3.0 }\n")
    p = calibrate_cli("--targets", targets, "--out", tmp_path / "out", "--budget", 36, check=False)
    assert p.returncode == 1, p.stdout + p.stderr
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    assert not rep["met"]
    (row,) = rep["targets"]
    assert row["value"] > 3.0 and row["gap"] == pytest.approx(row["value"] - 3.0)
    held = " ".join(rep["heldBackBy"])
    assert "the assist current is at its limit (30 A" in held, held
    assert "not met (off by" in p.stdout and "held back:" in p.stdout
    assert (tmp_path / "out" / "assist.toml").is_file()


def test_a_resumed_calibration_ends_where_an_uninterrupted_one_ends(tmp_path):
    """SIGINT once some evaluations are written; the same command then continues from the
    rows and ends with the law and the rows of a run never interrupted."""
    targets = tmp_path / "t.toml"
    # unreachable: the search spends its whole budget
    targets.write_text("[parking]\ndriverTorquePeak = { max = 3.0 }\n")
    args = ["--targets", targets, "--budget", 48, "--seed", 7]
    whole = tmp_path / "whole"
    calibrate_cli(*args, "--out", whole, check=False)
    from interrupt import interrupted

    cut = tmp_path / "cut"
    code, stdout, stderr = interrupted([BIN / "eps-calibrate", *args, "--out", cut, "--no-progress"], cut,
                                       "evaluations.csv", 14)
    assert code == 1 and "interrupted:" in stderr and "Traceback" not in stderr, stderr
    first = len(rows_of(cut / "evaluations.csv"))
    assert 14 <= first < 48
    p = calibrate_cli(*args, "--out", cut, check=False)
    assert p.returncode == 1
    made, replayed = map(int, re.search(r"\((\d+) runs made, (\d+) replayed", p.stdout).groups())
    total = len(rows_of(cut / "evaluations.csv"))
    assert made + replayed >= total and replayed >= first and made == total - first, p.stdout
    assert (cut / "assist.toml").read_text() == (whole / "assist.toml").read_text()

    def key(r):
        return {k: v for k, v in r.items() if k != "wallTime"}

    a = sorted((key(r) for r in rows_of(whole / "evaluations.csv")), key=lambda r: int(r["evaluation"]))
    b = sorted((key(r) for r in rows_of(cut / "evaluations.csv")), key=lambda r: int(r["evaluation"]))
    # the budget's 48, and the resets of the knobs that do not help, after the search
    assert a == b and len(a) >= 48
    # other settings in the same folder are refused
    p = calibrate_cli("--targets", targets, "--budget", 48, "--seed", 8, "--out", cut, check=False)
    assert p.returncode == 2 and "other settings" in p.stderr


def test_the_robust_bands_over_plant_draws(tmp_path):
    targets = tmp_path / "t.toml"
    targets.write_text("[onCentre]\ntorqueGradientAtOne = { target = 1.0, tolerance = 0.05 }\n"
                       "[parking]\ndriverTorquePeak = { max = 9.0 }\n")
    p = calibrate_cli("--targets", targets, "--out", tmp_path / "out", "--budget", 24, "--robust", 4,
                      "--spread", 0.1)
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    bands = {b["figure"]: b for b in rep["robust"]["bands"]}
    assert set(bands) == {"torqueGradientAtOne", "driverTorquePeak"}
    rows = [r for r in rows_of(tmp_path / "out" / "evaluations.csv") if r["evaluation"] == "0"]
    assert sorted(int(r["draw"]) for r in rows) == [0, 1, 2, 3]
    v = np.array([float(r["torqueGradientAtOne"]) for r in rows])
    lo, hi = np.percentile(v, [5, 95])
    assert bands["torqueGradientAtOne"]["low"] == pytest.approx(lo) and bands["torqueGradientAtOne"]["high"] == pytest.approx(hi)
    # the draws move the figure: the plant is not the nominal one
    assert np.ptp(v) > 0
    holds = all(abs(x - 1.0) <= 0.05 for x in (lo, hi))
    assert bands["torqueGradientAtOne"]["holds"] == holds
    assert "5-95 %" in p.stdout and "holds across" in p.stdout


def test_the_worst_draw_objective_runs_every_law_on_every_draw(tmp_path):
    targets = tmp_path / "t.toml"
    targets.write_text("[parking]\ndriverTorquePeak = { max = 3.0 }\n")
    p = calibrate_cli("--targets", targets, "--out", tmp_path / "out", "--budget", 12, "--robust", 2,
                      "--spread", 0.1, "--robust-objective", "worst", check=False)
    assert p.returncode == 1, p.stdout + p.stderr
    rows = rows_of(tmp_path / "out" / "evaluations.csv")
    by_law: dict[str, list[dict]] = {}
    for r in rows:
        by_law.setdefault(r["evaluation"], []).append(r)
    searched = {k: v for k, v in by_law.items() if k != "0"}
    assert len(searched) >= 12 and all(sorted(int(r["draw"]) for r in v) == [0, 1] for v in searched.values())
    # the draws differ, so a law's two rows do
    assert all(v[0]["driverTorquePeak"] != v[1]["driverTorquePeak"] for v in searched.values())
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    # the law reported is judged by its worst draw, and is no worse than the shipped law (the first)
    mine = [r for r in rows if all(float(r[k]) == v for k, v in rep["knobs"].items())]
    assert len(mine) >= 2 and rep["loss"] == max(float(r["loss"]) for r in mine)
    assert rep["loss"] <= max(float(r["loss"]) for r in searched["1"])
    assert all(float(r[k.name]) == v for r in searched["1"] for k, v in
               zip(calibrate.KNOBS, calibrate.shipped_point()))
