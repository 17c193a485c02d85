"""The law file (python/eps/law.py): assist.toml read and checked against the
AssistController's declarations, its table beside it, and run by every scenario command
that takes --assist-file (eps-on-centre, eps-parking, eps-cornering, eps-assisted-parking,
eps-assisted-cornering, eps-montecarlo)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from eps import law, montecarlo, on_centre, parking

BIN = Path(sys.executable).parent


def test_a_law_file_is_checked_and_its_table_read_beside_it(tmp_path):
    (tmp_path / "curve.csv").write_text(law.SHIPPED_TABLE.read_text())
    good = law.write(tmp_path / "assist.toml", {"boostTable": "curve.csv", "dampingGain": 0.2})
    p = law.load(good)
    assert p == {"boostTable": str((tmp_path / "curve.csv").resolve()), "dampingGain": 0.2}
    for text, message in [
        ("[assistController]\ndampingGian = 0.2\n", "did you mean 'dampingGain'"),
        ("[assistController]\ndampingGain = 500.0\n", "dampingGain = 500.0 is out of range: allowed [0, 100]"),
        ("[assistController]\ncompensationFilter = 1\n", "expected true or false"),
        ("[assistController]\nboostTable = \"missing.csv\"\n", "no such file"),
        ("[assist]\n", "unknown table or key assist"),
        ("x = 1\n[assistController]\n", "unknown table or key x"),
    ]:
        f = tmp_path / "bad.toml"
        f.write_text(text)
        with pytest.raises(law.LawError, match=None) as e:
            law.load(f)
        assert message in str(e.value), str(e.value)
    p = subprocess.run([str(BIN / "eps-on-centre"), "--assist-file", str(tmp_path / "bad.toml"), "--out",
                        str(tmp_path / "oc")], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "unknown table or key x" in p.stderr and "Traceback" not in p.stderr


def test_a_study_with_a_law_file_runs_the_law(tmp_path):
    """A Monte Carlo row of Case 1 with --assist-file is the parking run with that law."""
    (tmp_path / "curve.csv").write_text(law.SHIPPED_TABLE.read_text())
    f = law.write(tmp_path / "assist.toml", {"boostTable": "curve.csv", "boostScale": 0.5})
    s = montecarlo.Study(runs=1, spread=0.0, noise="off", assist=law.portable(law.load(f)))
    montecarlo.validate(s)
    row = montecarlo.run_row(montecarlo.plan(s, montecarlo.nominal_values(s))[0])
    r, _ = parking.run("nominal", 2, assist=law.load(f), limits=montecarlo.LIMITS[1],
                       limits_from=montecarlo.LIMITS_FROM[1], master="native")
    e = parking.errors(r, after=montecarlo.LIMITS_FROM[1])
    assert row["outcome"] == "ok", row
    assert row["driverTorqueEstimateRms"] == e["Td estimate rms [N.m]"]
    unassisted = montecarlo.run_row(montecarlo.plan(montecarlo.Study(runs=1, spread=0.0, noise="off"),
                                                    montecarlo.nominal_values(s))[0])
    assert unassisted["driverTorqueEstimateRms"] != row["driverTorqueEstimateRms"]


@pytest.fixture(scope="module")
def half_law(tmp_path_factory):
    """A law file of the shipped curve at half its boost, the table beside it."""
    d = tmp_path_factory.mktemp("law")
    (d / "curve.csv").write_text(law.SHIPPED_TABLE.read_text())
    return law.write(d / "assist.toml", {"boostTable": "curve.csv", "boostScale": 0.5})


@pytest.mark.parametrize("command, args, marker", [
    ("eps-on-centre", ["--master", "native"], "the law of"),
    ("eps-parking", ["--master", "native", "--stop", "4"], "assisted by the law of"),
    ("eps-cornering", ["--master", "native", "--driver", "neuromuscular", "--stop", "10"], "assist: the law of"),
    ("eps-assisted-parking", ["--master", "native"], "'file': the law of"),
    ("eps-assisted-cornering", ["--drivers", "neuromuscular", "--friction", "0.02"], "the law of --assist-file"),
    ("eps-montecarlo", ["--runs", "2", "--workers", "1", "--no-progress", "--no-plots"], "runs on"),
])
def test_every_scenario_command_runs_a_law_file(tmp_path, half_law, command, args, marker):
    p = subprocess.run([str(BIN / command), "--assist-file", str(half_law), *args, "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert marker in p.stdout, p.stdout
    if command == "eps-on-centre":
        # the command's figures are the law's: the shipped curve at half its boost
        m = json.loads((tmp_path / "o" / "metrics.json").read_text())
        (fig,) = [v for k, v in m["laws"].items() if k.startswith("file:")]
        _, f, _, _ = on_centre.measure(2, assist={"boostScale": 0.5}, master="native")
        assert fig["torqueGradientAtOne"] == f["torqueGradientAtOne"]
    if command == "eps-montecarlo":
        study = json.loads((tmp_path / "o" / "study.json").read_text())
        assert study["assist"]["parameters"] == {"boostScale": 0.5}
        assert study["assist"]["boostTable"] == law.SHIPPED_TABLE.read_text()
