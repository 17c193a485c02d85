"""A user's own assistance law built with PythonFMU (an FMI 2 co-simulation FMU whose
outputs are Python getters and whose description declares no `dependencies`), put into
Case 1 and Case 2 from the command line: the standard's dependency rule (no attribute: the
output depends on every input, read after them; `dependencies=""`: on none, read before
them), and the same law compared with the project's linear law at the same gain, with its
extras off. A PythonFMU FMU needs a Python process: it runs in the fmpy master."""

import csv
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from eps.fmu import fmu_path, start_values
from eps.schedules import declared_dependencies

BIN = Path(sys.executable).parent
# the AssistController's current per N·m at the pinion: Na·kt,a
AMPS = start_values("AssistController")["assistGearRatio"] * start_values("AssistController")["assistMotorTorqueConstant"]
LAW = f'''
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class LinearLaw(Fmi2Slave):
    author = "a user"
    description = "assistTorque = gain * torsionBarTorqueMeasured, the current for it"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.gain = 1.0
        for name in ("torsionBarTorqueMeasured", "steeringWheelSpeedMeasured", "steeringWheelAngleMeasured",
                     "driverTorqueEstimated", "torsionBarTorqueEstimated", "longitudinalSpeed"):
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Real("assistTorque", causality=Fmi2Causality.output,
                                    getter=lambda: self.gain * self.torsionBarTorqueMeasured))
        self.register_variable(Real("assistCurrentReference", causality=Fmi2Causality.output,
                                    getter=lambda: self.gain * self.torsionBarTorqueMeasured / {AMPS!r}))

    def do_step(self, current_time, step_size):
        return True
'''


def declared_none(fmu: Path, out: Path) -> Path:
    """The same FMU with `dependencies=""` on each output: it says they depend on no input."""
    with zipfile.ZipFile(fmu) as z, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as w:
        for item in z.infolist():
            data = z.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert "dependencies" not in text
                data = re.sub(r'<Unknown index="(\d+)"\s*/>', r'<Unknown index="\1" dependencies=""/>', text).encode()
            w.writestr(item, data)
    return out


@pytest.fixture(scope="module")
def laws(tmp_path_factory):
    d = tmp_path_factory.mktemp("pythonfmu")
    (d / "linear_law.py").write_text(LAW)
    p = subprocess.run([str(BIN / "pythonfmu"), "build", "-f", str(d / "linear_law.py"), "-d", str(d)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    silent = d / "LinearLaw.fmu"
    return silent, declared_none(silent, d / "LinearLawNoFeedthrough.fmu")


def command(name, *args):
    p = subprocess.run([str(BIN / name), *map(str, args)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    return p


def columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def texts(path: Path) -> dict[str, list[str]]:
    """The CSV's columns as written (ten significant digits)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def test_pythonfmu_writes_no_dependencies_and_the_rule_reads_it(laws):
    silent, none = laws
    inputs = {"torsionBarTorqueMeasured", "steeringWheelSpeedMeasured", "steeringWheelAngleMeasured",
              "driverTorqueEstimated", "torsionBarTorqueEstimated", "longitudinalSpeed"}
    assert {k: set(v) for k, v in declared_dependencies(read_model_description(str(silent))).items()} == \
        {"assistTorque": inputs, "assistCurrentReference": inputs}
    assert declared_dependencies(read_model_description(str(none))) == {"assistTorque": [], "assistCurrentReference": []}


def test_fmi3_without_the_attribute_depends_on_every_input(tmp_path):
    """FMI 3.0 §2.4.8: the project's AssistController declares its outputs' dependencies
    empty (it holds its output between samples); with the attribute removed from its
    description the same outputs depend on every input."""
    with zipfile.ZipFile(fmu_path("AssistController", 3)) as z:
        text = z.read("modelDescription.xml").decode()
    md = tmp_path / "declared.xml"
    md.write_text(text)
    declared = declared_dependencies(read_model_description(str(md)))
    assert declared["assistCurrentReference"] == []
    stripped = tmp_path / "stripped.xml"
    stripped.write_text(re.sub(r'\s(dependencies|dependenciesKind)="[^"]*"', "", text))
    inputs = [v.name for v in read_model_description(str(stripped)).modelVariables if v.causality == "input"]
    got = declared_dependencies(read_model_description(str(stripped)))
    assert len(inputs) >= 5 and got["assistCurrentReference"] == inputs and got["assistTorque"] == inputs


def test_a_law_without_the_attribute_is_fed_the_same_steps_input(laws, tmp_path):
    silent, none = laws
    for fmu, late in ((silent, 0), (none, 1)):
        out = tmp_path / fmu.stem
        command("eps-parking", "--fmu", f"assistController={fmu}", "--param", "assistController.gain=0.5",
                "--stop", 3, "--out", out)
        c = columns(out / "parking_nominal.csv")
        ia, tm = c["assistCurrentReference"], c["torsionBarTorqueMeasured"]
        assert np.max(np.abs(ia)) > 1.0
        want = 0.5 * tm / AMPS
        if late:
            # read before its inputs are set: the value of the step before
            np.testing.assert_allclose(ia[1:], want[:-1], rtol=2e-9, atol=1e-9)
            assert not np.allclose(ia, want, rtol=1e-6, atol=1e-6)
        else:
            np.testing.assert_allclose(ia, want, rtol=2e-9, atol=1e-9)


@pytest.mark.parametrize("case", ["parking", "cornering"])
def test_the_pythonfmu_law_and_the_projects_linear_law_agree(laws, tmp_path, case):
    """At G = 0.5 set with --param on both (the user's gain, the project's unit linear boost
    scaled by boostScale), the project's law with its lead filter, damping and fade off: it
    samples its input and holds its output, as the user's FMU declaring no feedthrough is
    read. The driver's torque and the wheel's angle are the same, digit for digit in the CSV."""
    _, none = laws
    mine, project = tmp_path / "mine", tmp_path / "project"
    extra = ["--driver", "neuromuscular", "--stop", 12] if case == "cornering" else ["--stop", 8]
    command(f"eps-{case}", "--fmu", f"assistController={none}", "--param", "assistController.gain=0.5",
            *extra, "--out", mine)
    command(f"eps-{case}", "--assist", "linear", "--assist-gain", 1, "--param", "assistController.boostScale=0.5",
            "--no-lead", "--damping", 0, "--fade", 0, *extra, "--out", project)
    a, b = (texts(next(d.glob(f"{case}_*.csv"))) for d in (mine, project))
    assert max(abs(float(x)) for x in a["driverTorque"]) > 0.5
    for name in ("driverTorque", "steeringWheelAngle"):
        assert len(a[name]) == len(b[name]) > 1000
        assert a[name] == b[name], name
    shutil.rmtree(mine)
