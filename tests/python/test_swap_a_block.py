"""docs/swap_a_block.md, followed: an AssistController rebuilt with another boost table (the
shipped one with every assist torque doubled) put into Case 1 and Case 2 by the page's
commands (`--fmu assistController=PATH`), and checked against the project's FMU with
boostScale = 2, which it must equal (the table is interpolated linearly: doubling it doubles
the curve exactly); a wrong FMU in the place is refused with what it lacks named."""

import csv
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from eps.fmu import ROOT, fmu_path

from eps import cornering, parking

TABLE = "resources/assist/boost_curve.csv"


def doubled_table(text: str) -> str:
    """The boost table with every assist torque (all columns but the first) doubled."""
    out = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.split(",")]
        if line.startswith("#") or not cells[0].replace(".", "", 1).isdigit():
            out.append(line)
            continue
        out.append(", ".join([cells[0]] + [repr(2.0 * float(c)) for c in cells[1:]]))
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def my_assist(tmp_path_factory) -> Path:
    """A copy of AssistController.fmu (FMI 2) whose resources hold the doubled table."""
    src = fmu_path("AssistController", 2)
    dst = tmp_path_factory.mktemp("swap") / "MyAssist.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == TABLE:
                data = doubled_table(data.decode()).encode()
            zout.writestr(item, data)
    with zipfile.ZipFile(dst) as z:
        table = z.read(TABLE).decode()
    assert "2.0, 48.0, 38.0, 20.0, 9.0, 4.0, 2.8" in table, table  # the shipped 2.0 row, doubled
    return dst


def run_command(command: str, *args: str) -> subprocess.CompletedProcess:
    """A scenario's command, as the package installs it beside the venv's Python."""
    return subprocess.run([str(Path(sys.executable).with_name(command)), *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=600)


def read_csv(path: Path) -> dict[str, list[str]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def formatted(r: dict) -> dict[str, list[str]]:
    """A run's columns as the scenarios' CSV writes them."""
    return {k: [f"{x:.10g}" for x in v] for k, v in r.items() if isinstance(v, np.ndarray)}


def test_the_doubled_table_is_the_shipped_one_times_two():
    text = "# c\ntorque \\ speed [m/s], 0, 3\n0.0, 0.0, 0.0\n0.6, 1.5, 1.0\n"
    assert doubled_table(text).splitlines() == ["# c", "torque \\ speed [m/s], 0, 3", "0.0, 0.0, 0.0",
                                                "0.6, 3.0, 2.0"]


def test_case_1_with_an_own_assist_fmu(my_assist, tmp_path):
    p = run_command("eps-parking", "--stop", "6", "--fmu", f"assistController={my_assist}", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert f"assistController from {my_assist}" in p.stdout, p.stdout
    own = read_csv(tmp_path / "parking_nominal.csv")
    scaled, _ = parking.run(stop=6.0, assist={"boostScale": 2.0})
    shipped, _ = parking.run(stop=6.0, assist={})
    assert own == formatted(scaled)
    assert own["assistCurrentReference"] != formatted(shipped)["assistCurrentReference"]


def test_case_2_with_an_own_assist_fmu(my_assist, tmp_path):
    # 8 s with the driver that holds the road under any law: the boost acts from 5.6 s on
    p = run_command("eps-cornering", "--stop", "8", "--driver", "neuromuscular", "--fmu", f"assistController={my_assist}",
                   "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    own = read_csv(tmp_path / "cornering_nominal_assist_own_neuromuscular.csv")
    driver = {"driverMode": cornering.DRIVERS["neuromuscular"]}
    scaled, _ = cornering.run(stop=8.0, assist={"boostScale": 2.0}, driver=driver)
    shipped, _ = cornering.run(stop=8.0, assist={}, driver=driver)
    assert own == formatted(scaled)
    assert own["assistCurrentReference"] != formatted(shipped)["assistCurrentReference"]


def test_a_wrong_fmu_in_the_place_is_refused_with_what_it_lacks(tmp_path):
    wrong = fmu_path("LoadController", 2)
    p = run_command("eps-parking", "--stop", "1", "--fmu", f"assistController={wrong}", "--out", str(tmp_path))
    assert p.returncode != 0
    assert "needs the input 'torsionBarTorqueMeasured'; the FMU has none" in p.stderr, p.stderr[-2000:]
    assert "needs the output 'assistCurrentReference'; the FMU has none" in p.stderr, p.stderr[-2000:]
    with pytest.raises(ValueError, match="an FMI 3.0 FMU, where the run is FMI 2"):
        parking.run(stop=0.1, fmus={"assistController": fmu_path("AssistController", 3)})
    with pytest.raises(ValueError, match="no component 'assist'"):
        parking.run(stop=0.1, fmus={"assist": fmu_path("AssistController", 2)})
    p = run_command("eps-parking", "--fmu", "assistController", "--out", str(tmp_path))
    assert p.returncode == 2 and "expected COMPONENT=PATH" in p.stderr, p.stderr
    with pytest.raises(ValueError, match="the simulated adapter"):
        parking.run(stop=0.1, adapter="none", fmus={"observer": fmu_path("Observer", 2)})
