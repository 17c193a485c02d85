"""The scenario commands as a user drives them: the project's linear law in Case 1 with its
extras switched off (the assist torque checked against G times the sensor's torque of the
step before, the controller's sample-and-hold), the driver's and the assist's torque
figures checked against the CSV, `--param` on the project's FMUs (checked against the
Python API's run), and the one-line errors of bad options, places and files."""

import csv
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eps import parking

BIN = Path(sys.executable).parent


def command(name, *args, timeout=300):
    return subprocess.run([str(BIN / name), *map(str, args)], capture_output=True, text=True, timeout=timeout)


def columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def printed(stdout: str, label: str) -> float:
    line = next(ln for ln in stdout.splitlines() if ln.startswith(label))
    return float(line.split()[-1])


@pytest.fixture(scope="module")
def linear_case_1(tmp_path_factory):
    out = tmp_path_factory.mktemp("linear")
    p = command("eps-parking", "--assist", "linear", "--assist-gain", 0.5, "--no-lead", "--damping", 0,
                "--fade", 0, "--master", "native", "--out", out)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout, columns(out / "parking_nominal.csv")


def test_the_linear_law_without_its_extras_is_g_times_the_sensor(linear_case_1):
    """No lead filter, no damping, no fade: the controller's assist torque at each step is
    G = 0.5 times the torque sensor's reading it sampled a step before (it holds its output
    between samples, with no direct feedthrough), below its 30 A current limit."""
    _, c = linear_case_1
    ta, tm = c["assistTorque"], c["torsionBarTorqueMeasured"]
    assert np.max(np.abs(ta)) > 5.0
    # the CSV's ten digits
    np.testing.assert_allclose(ta[1:], 0.5 * tm[:-1], rtol=2e-9, atol=1e-9)
    assert np.max(np.abs(c["assistCurrentReference"])) < 30.0


def test_case_1_prints_the_torques_an_assist_is_judged_by(linear_case_1):
    stdout, c = linear_case_1
    late = c["time"] >= 0.5
    for label, series in (("driver torque", c["driverTorque"]), ("assist torque", c["assistTorque"])):
        x = series[late]
        assert printed(stdout, f"{label} peak [N.m]") == pytest.approx(np.max(np.abs(x)), rel=1e-3)
        assert printed(stdout, f"{label} rms [N.m]") == pytest.approx(np.sqrt(np.mean(x ** 2)), rel=1e-3)
    # the assist takes a third of the rack's torque at G = 0.5: the driver's peak is well under
    # the unassisted 30 N·m
    assert printed(stdout, "driver torque peak [N.m]") < 25.0


def test_param_sets_a_parameter_as_the_python_api_does(tmp_path):
    p = command("eps-parking", "--assist", "sensor", "--param", "assistController.boostScale=0.5",
                "--param", "plant.rackMass=40", "--stop", 4, "--master", "native", "--out", tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    c = columns(tmp_path / "parking_nominal.csv")
    r, _ = parking.run("nominal", 2, stop=4.0, assist={"boostScale": 0.5}, params={"plant": {"rackMass": 40.0}},
                       master="native")
    # the CSV's ten significant digits
    np.testing.assert_allclose(c["driverTorque"], r["driverTorque"], rtol=1e-9, atol=1e-12)
    plain, _ = parking.run("nominal", 2, stop=4.0, assist={}, master="native")
    assert not np.allclose(c["driverTorque"], plain["driverTorque"][: len(c["driverTorque"])])


@pytest.mark.parametrize("name, args, message", [
    ("eps-parking", ["--param", "assistcontroller.gain=1"],
     "no component 'assistcontroller' in this run: the AssistController's place joins Case 1 with --assist"),
    ("eps-parking", ["--assist", "sensor", "--param", "assistController.boostScal=1"],
     "has no parameter 'boostScal' (did you mean 'boostScale'?)"),
    ("eps-parking", ["--assist", "sensor", "--param", "assistController.boostScale=20"],
     "out of range for boostScale: allowed [0, 10]"),
    ("eps-parking", ["--param", "plant.rackMass=heavy"], "rackMass takes a number"),
    ("eps-parking", ["--param", "plant.rackMass"], "expected COMPONENT.NAME=VALUE"),
    ("eps-parking", ["--param", "plant.rackForce=1"], "'rackForce' is an output, not a parameter"),
    ("eps-parking", ["--no-lead"], "give --assist (or --fmu assistController=...) too"),
    ("eps-parking", ["--assist", "linear", "--assist-gain", "20"], "--assist-gain: assist gain 20.0"),
    ("eps-parking", ["--assist", "sensor", "--damping", "-1"], "--damping -1.0: allowed [0, 100]"),
    ("eps-parking", ["--fmu", "assistcontroller=MyAssist.fmu"], "does not exist"),
    ("eps-parking", ["--fmu", "assistController={empty}"], "is not a zip file (an FMU is one), it is empty"),
    ("eps-parking", ["--fmu", "assistcontroller={fmu}"],
     "no place 'assistcontroller' in Case 1 (did you mean 'assistController'?)"),
    ("eps-cornering", ["--param", "vehicle.mass=1e9"], "out of range for mass: allowed [100, 100000] kg"),
    ("eps-cornering", ["--fmu", "assistcontroller={fmu}"],
     "no place 'assistcontroller' in Case 2 (did you mean 'assistController'?)"),
    ("eps-cornering", ["--param", "assistController.dampingGain=0"], "joins Case 2 with --assist"),
    ("eps-on-centre", ["--param", "frontAssembly.rackFrictio=250"], "(did you mean 'rackFriction'?)"),
    ("eps-step-response", ["--param", "plant.rackMas=40"], "(did you mean 'rackMass'?)"),
    ("eps-front-assembly-sweep", ["--param", "plant.rackMass=40"], "allowed frontAssembly"),
    ("eps-assisted-parking", ["--param", "assistControler.boostScale=0.5"], "(did you mean 'assistController'?)"),
    ("eps-assisted-cornering", ["--param", "driver.farGain=-5"], "out of range for farGain"),
])
def test_a_bad_option_is_one_line_and_exit_2(tmp_path, name, args, message):
    empty = tmp_path / "empty.fmu"
    empty.write_bytes(b"")
    from eps.fmu import fmu_path

    args = [a.format(empty=empty, fmu=fmu_path("AssistController", 2)) for a in args]
    p = command(name, *args, "--out", tmp_path / "out", timeout=120)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith(f"{name}: error: ") and message in last, p.stderr


def test_a_failed_rig_or_run_is_one_line_and_traceback_shows_the_trace(tmp_path):
    """An FMU in a place whose interface it lacks, and a value the FMU refuses at its
    initialisation: exit 2 with one line; an FMU that crashes the compiled master during
    the run: exit 1 with one line naming it; --traceback gives the whole trace instead."""
    import foreign_fmu
    from eps.fmu import fmu_path

    wrong = command("eps-parking", "--fmu", f"assistController={fmu_path('LoadController', 2)}", "--stop", 1,
                    "--out", tmp_path / "a")
    assert wrong.returncode == 2 and "Traceback" not in wrong.stderr, wrong.stderr
    (line,) = wrong.stderr.strip().splitlines()
    assert line.startswith("eps-parking: error: AssistedParking: assistController (") and "needs the output" in line
    refused = command("eps-parking", "--assist", "sensor", "--param", "assistController.leadZeroFrequency=100",
                      "--stop", 1, "--out", tmp_path / "b")
    assert refused.returncode == 2 and "Traceback" not in refused.stderr
    assert refused.stderr.strip().splitlines()[-1].startswith("eps-parking: error: fmi2ExitInitializationMode failed")
    assert "leadZeroFrequency = 100 Hz" in refused.stdout  # the FMU's own message, as it logged it
    crash = foreign_fmu.linear_assist(tmp_path / "crash")
    crashed = command("eps-parking", "--fmu", f"assistController={crash}", "--param", "assistController.crashTime=1",
                      "--master", "native", "--stop", 2, "--out", tmp_path / "c")
    assert crashed.returncode == 1 and "Traceback" not in crashed.stderr, crashed.stderr
    last = crashed.stderr.strip().splitlines()[-1]
    assert last.startswith("eps-parking: error: ") and "crashed the compiled master" in last, last
    traced = command("eps-parking", "--assist", "sensor", "--param", "assistController.leadZeroFrequency=100",
                     "--stop", 1, "--out", tmp_path / "d", "--traceback")
    assert traced.returncode != 0 and "Traceback (most recent call last)" in traced.stderr


def test_the_csv_has_the_columns_the_docs_list(linear_case_1):
    """docs/swap_a_block.md lists Case 1's columns: these, in this order, assistTorque last
    with the assist."""
    from eps.rig import ADAPTER_OUT, OBS_OUT, PLANT_OUT

    _, c = linear_case_1
    assert list(c) == ["time", "steeringWheelAngleReference", "driverTorque", "rackForceReference",
                       "loadCurrentReference", "assistCurrentReference", *PLANT_OUT, *OBS_OUT, *ADAPTER_OUT,
                       "assistTorque"]
    assert (len(PLANT_OUT), len(OBS_OUT), len(ADAPTER_OUT)) == (6, 6, 9)


def test_the_rig_over_udp_runs_from_the_command_line(tmp_path):
    """scripts/setup.sh builds rig-emulator and links it beside the venv's Python, where the
    scenarios look for it; eps-parking --adapter udp then runs and prints its table."""
    import socket

    from eps.parking_udp import emulator

    assert (BIN / "rig-emulator").exists(), "scripts/setup.sh links rig-emulator into .venv/bin"
    assert emulator() == BIN / "rig-emulator"
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    p = command("eps-parking", "--adapter", "udp", "--stop", 2, "--udp-ports", f"{ports[0]},{ports[1]}",
                "--out", tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "rig-emulator over UDP" in p.stdout and "Td estimate rms [N.m]" in p.stdout
    assert (tmp_path / "parking_nominal.csv").stat().st_size > 1000
    bad = command("eps-parking", "--adapter", "udp", "--udp-ports", "5", "--out", tmp_path)
    assert bad.returncode == 2 and "--udp-ports 5: expected two different ports" in bad.stderr


def _scripts() -> dict[str, str]:
    import tomllib

    from eps.fmu import ROOT

    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


@pytest.mark.parametrize("name", sorted(_scripts()))
def test_every_help_opens_with_a_whole_paragraph(name):
    """The description `--help` prints is the module's first paragraph, whole: a sentence
    that ends, not its first line cut mid-sentence."""
    import importlib

    from eps import commands
    from eps.cli import GROUPS, description

    p = command(name, "--help", timeout=120)
    assert p.returncode == 0, p.stderr
    text = p.stdout.split("\n\n")
    described = " ".join(text[1].split())
    target = getattr(commands, _scripts()[name].split(":")[1]).__doc__  # "module.function()"
    module, function = target.removesuffix("()").rsplit(".", 1)
    m = importlib.import_module(module)
    # the module's docstring, or the entry function's (eps-block-page's); argparse re-wraps it
    # (a line may break after a hyphen), so the words are compared without their spaces
    docs = [description(d) for d in (m.__doc__, getattr(m, function).__doc__) if d]
    assert "".join(described.split()) in ["".join(d.split()) for d in docs], (described, docs)
    assert described.endswith((".", ")")) and len(described) > 40, described
    # the defaults are shown: every help has some, and an option without a help of its own
    # gets its default as its help (eps-parking's --fmi, --stop)
    assert "default" in p.stdout or name == "eps-block-page"  # its one argument has none
    if name == "eps-parking":
        flat = " ".join(p.stdout.split())
        assert "--fmi {2,3} default: 2" in flat and "--stop STOP default: 24.0" in flat, flat
    # the options grouped: "options:" holds only --help, every other option is under a
    # title of eps.cli.GROUPS, each title at most once
    body = p.stdout[min(p.stdout.find(f"\n\n{t}:\n") % len(p.stdout) for t in ("options", "positional arguments")):]
    sections = re.findall(r"^(\S[^\n]*):\n((?:(?: [^\n]*)?\n)*)", body + "\n", flags=re.M)
    titles = [t for t, _ in sections]
    assert re.findall(r"^  (-[^\s,]+)", dict(sections)["options"], flags=re.M) == ["-h"], p.stdout
    assert set(titles) - {"options", "positional arguments"} <= set(GROUPS) and len(set(titles)) == len(titles), titles
    assert len(titles) > 1, p.stdout


def test_an_fmu_error_during_the_run_is_exit_1(tmp_path):
    """Case 2 with the sharp friction and the paper's driver diverges (docs/cornering.md):
    the adapter refuses a torque out of its range at 42 s, during the run: exit 1, one line
    naming the call, the component and the time."""
    p = command("eps-cornering", "--load", "direct", "--friction-speed", 0.002, "--master", "native",
                "--out", tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("eps-cornering: error: fmi2SetReal failed") and "hardwareAdapter" in last, last
    assert "at t = 42." in last
