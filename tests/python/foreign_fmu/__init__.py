"""FMUs from elsewhere for the tests: a user's assistance law written in C as another tool
would export it (linear_assist.c), built here with gcc against fmpy's FMI 2 headers."""

import subprocess
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
# the assist's place (docs/swap_a_block.md): its inputs, then its output and parameters, in
# the value references of linear_assist.c
INPUTS = ["torsionBarTorqueMeasured", "steeringWheelSpeedMeasured", "steeringWheelAngleMeasured",
          "driverTorqueEstimated", "torsionBarTorqueEstimated", "longitudinalSpeed"]


def description(dependencies: bool = True) -> str:
    """The FMU's modelDescription.xml; without `dependencies` its output declares none (the
    standard then says: it depends on every input)."""
    rows = [f'<ScalarVariable name="{n}" valueReference="{i}" causality="input" variability="continuous">'
            f'<Real start="0"/></ScalarVariable>' for i, n in enumerate(INPUTS)]
    out = len(INPUTS)
    rows += [f'<ScalarVariable name="assistCurrentReference" valueReference="{out}" causality="output" '
             'variability="continuous" initial="calculated"><Real/></ScalarVariable>',
             f'<ScalarVariable name="gain" valueReference="{out + 1}" causality="parameter" variability="fixed">'
             '<Real start="1"/></ScalarVariable>',
             f'<ScalarVariable name="crashTime" valueReference="{out + 2}" causality="parameter" '
             'variability="fixed"><Real start="-1"/></ScalarVariable>']
    deps = ' dependencies="1"' if dependencies else ""
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<fmiModelDescription fmiVersion="2.0" modelName="LinearAssist" guid="{6d2e1f50-linear-assist}" '
        'generationTool="hand-written C (tests/python/foreign_fmu)" numberOfEventIndicators="0">\n'
        '  <CoSimulation modelIdentifier="LinearAssist" canHandleVariableCommunicationStepSize="true"/>\n'
        '  <ModelVariables>\n    ' + "\n    ".join(rows) + '\n  </ModelVariables>\n'
        f'  <ModelStructure><Outputs><Unknown index="{out + 1}"{deps}/></Outputs></ModelStructure>\n'
        '</fmiModelDescription>\n')


def linear_assist(folder: Path, dependencies: bool = True) -> Path:
    """Builds folder/LinearAssist.fmu (FMI 2, Linux x86-64) and returns its path."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    stage = folder / "LinearAssist"
    (stage / "binaries" / "linux64").mkdir(parents=True, exist_ok=True)
    so = stage / "binaries" / "linux64" / "LinearAssist.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror",
                    "-I", str(headers), "-o", str(so), str(HERE / "linear_assist.c")],
                   check=True, capture_output=True, text=True)
    fmu = folder / "LinearAssist.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", description(dependencies))
        z.write(so, "binaries/linux64/LinearAssist.so")
    return fmu
