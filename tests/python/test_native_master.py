"""The compiled master (`eps-run`, tools/run), against the fmpy master it must equal: the
recorded arrays of Case 1, Case 2 with both drivers under the laws, the on-centre weave,
an assisted Case 1 with a user's FMU in the assist's place, the Jacobi schedule, a Monte
Carlo study's rows; bit for bit. Then its command line: what it writes, and each bad
input refused before any step with the file, component and variable named; an FMU's
failure and a crossed limit during a run; a user's FMU that kills the master's process,
named, with the study going on."""

import csv
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import foreign_fmu
from eps.fmu import ROOT
from eps import cornering, montecarlo, native, on_centre, parking, parking_udp
from eps.system import Diverged, simulate

RUN = Path(sys.executable).with_name("eps-run")
PARKING = ROOT / "systems" / "parking.toml"
ASSISTED_PARKING = ROOT / "systems" / "assisted_parking.toml"


def same(a: dict, b: dict) -> bool:
    """Every column of two runs identical, NaN where NaN."""
    if list(a) != list(b):
        return False
    return all(np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True) for k in a)


def both(run, *args, **kw):
    """A scenario's run in each master: (fmpy's, native's)."""
    return run(*args, **kw, master="fmpy"), run(*args, **kw, master="native")


@pytest.fixture(scope="module")
def linear_assist(tmp_path_factory) -> Path:
    """A user's assistance law from another tool (hand-written C, FMI 2)."""
    return foreign_fmu.linear_assist(tmp_path_factory.mktemp("foreign"))


# ---- equal to the fmpy master ---------------------------------------------------------------

@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("variant", ["nominal", "uncertain", "noise"])
def test_case_1_is_the_fmpy_run_bit_for_bit(variant, version):
    (a, _), (b, wall) = both(parking.run, variant, version)
    assert len(a["time"]) == 24001 and same(a, b)
    assert 0.0 < wall < 10.0


LINEAR = {"gain": 1.0}


@pytest.mark.parametrize("driver", ["paper", "neuromuscular"])
@pytest.mark.parametrize("law", ["off", "curve", "linear"])
def test_case_2_is_the_fmpy_run_bit_for_bit(tmp_path, driver, law):
    """Along the whole track: both drivers, the assist off, the shipped curve and a linear
    law; a run that loses the car loses it at the same step with the same message."""
    kw = {"driver": {"driverMode": cornering.DRIVERS[driver]}, "limits": {"lateralError": 1.5}}
    if law == "curve":
        kw["assist"] = {}
    elif law == "linear":
        assist, gains = cornering.linear_assist(1.0, tmp_path, adapted=driver == "paper")
        kw["assist"] = assist
        kw["driver"] = {**kw["driver"], **gains}
    runs = []
    for master in ("fmpy", "native"):
        try:
            runs.append(cornering.run("nominal", 2, master=master, **kw)[0])
        except Diverged as d:
            runs.append((str(d), d.time))
    if isinstance(runs[0], tuple):
        assert runs[0] == runs[1]
    else:
        assert runs[0]["trackDistance"][-1] >= cornering.TRACK_LENGTH - 1.0 and same(*runs)


@pytest.mark.parametrize("law", ["off", "curve"])
def test_the_on_centre_weave_is_the_fmpy_one(law):
    """The amplitude search, its runs and the figures."""
    assist = None if law == "off" else {}
    (ra, fa, ta, _), (rb, fb, tb, _) = both(on_centre.measure, 2, assist=assist)
    assert ta == tb and len(ta) >= 2
    assert fa == fb
    assert same(ra, rb)


@pytest.mark.parametrize("version", [2, 3])
def test_an_assisted_case_1_with_the_projects_law_is_the_fmpy_run(version):
    (a, _), (b, _) = both(parking.run, "nominal", version, stop=6.0, assist={})
    assert same(a, b) and np.max(np.abs(b["assistCurrentReference"])) > 1.0


def test_an_assisted_case_1_with_a_users_fmu_in_the_assists_place(linear_assist):
    """Nothing in the master knows the project's models: an FMU of another exporter, whose
    value references, variables and dependencies are its own, runs the same way in both."""
    (a, _), (b, _) = both(parking.run, "nominal", 2, stop=6.0, fmus={"assistController": linear_assist})
    assert same(a, b)
    # its law, 1 A per N·m of the torque sensor, with its direct feedthrough: read after the
    # sensor's value of the same step was set
    assert np.array_equal(b["assistCurrentReference"], b["torsionBarTorqueMeasured"])
    assert np.max(np.abs(b["assistCurrentReference"])) > 5.0


@pytest.mark.parametrize("set_name", ["nominal", "estimate", "virtual", "linear"])
def test_the_assisted_descriptions_sets_are_the_scenarios_laws(tmp_path, set_name):
    """`eps-run systems/assisted_*.toml --set S` runs what the scenarios run for that law
    (the torque source, the Observer's settings and its 1 ms for the virtual sensor, a
    linear boost of 1 from the FMU's resource against one written by linear_assist): Case 1
    as eps-parking --assist runs it, Case 2 along the track as eps-assisted-cornering runs
    it with the neuromuscular driver; bit for bit."""
    law = {"nominal": {}, "estimate": parking.ASSIST_SOURCES["estimate"], "virtual": parking.ASSIST_SOURCES["virtual"],
           "linear": parking.linear_assist(1.0, tmp_path, adapted=False)[0]}[set_name]
    observer = dict(parking.VIRTUAL_SENSOR_OBSERVER) if set_name == "virtual" else {}
    names = ["plant.steeringWheelAngle", "driver.driverTorque", "assistController.assistCurrentReference",
             "observer.driverTorqueEstimated"]
    record = [a for n in names for a in ("--record", n)]
    eps_run(ASSISTED_PARKING, "--set", set_name, *record, "--out", tmp_path / "p.npy")
    ours, _ = parking.run("nominal", 2, assist=law, params={"observer": observer} if observer else None,
                          master="native")
    got = np.load(tmp_path / "p.npy")
    for n in names:
        assert np.array_equal(got[n], ours[n.split(".")[1]]), n
    until = f"driver.trackDistance>={cornering.TRACK_LENGTH - 1.0!r}"
    eps_run(ROOT / "systems" / "assisted_cornering.toml", "--set", set_name, *record, "--record", "driver.lateralError",
            "--until", until, "--out", tmp_path / "c.npy")
    ours, _ = cornering.run("nominal", 2, driver={"driverMode": cornering.DRIVERS["neuromuscular"]}, assist=law,
                            observer=observer, master="native")
    got = np.load(tmp_path / "c.npy")
    assert ours["trackDistance"][-1] >= cornering.TRACK_LENGTH - 1.0
    for n in [*names, "driver.lateralError"]:
        assert np.array_equal(got[n], ours[n.split(".")[1]]), n


def test_ones_own_law_runs_the_assisted_rig_with_the_sets_that_fit_it(tmp_path, linear_assist):
    """The assisted rig with a law of one's own in the assist's place: the sets that give
    the place's model nothing it lacks run (nominal, softArm), as the fmpy master runs them."""
    for set_name in ("nominal", "softArm"):
        eps_run(ASSISTED_PARKING, "--fmu", f"assistController={linear_assist}", "--set", set_name, "--stop", 2,
                "--record", "assistController.assistCurrentReference", "--out", tmp_path / "r.npy")
        rig = parking.ASSISTED_PARKING.variant(fmus={"assistController": linear_assist})
        ours, _ = simulate(rig, 2, set_name, stop=2.0, record={"assistController": ["assistCurrentReference"]})
        got = np.load(tmp_path / "r.npy")["assistController.assistCurrentReference"]
        assert np.array_equal(got, ours["assistCurrentReference"]) and np.max(np.abs(got)) > 1.0, set_name


def test_an_output_without_dependencies_depends_on_every_input(tmp_path):
    """The standard's rule (FMI 2.0 §2.2.8), in both masters: the same FMU without its
    `dependencies` attribute is read after its inputs are set, as with the attribute
    naming them; not one step late."""
    declared = foreign_fmu.linear_assist(tmp_path / "declared")
    silent = foreign_fmu.linear_assist(tmp_path / "silent", dependencies=False)
    ref, _ = parking.run("nominal", 2, stop=3.0, fmus={"assistController": declared}, master="native")
    for master in ("fmpy", "native"):
        r, _ = parking.run("nominal", 2, stop=3.0, fmus={"assistController": silent}, master=master)
        assert same(ref, r), master


def test_the_jacobi_schedule_is_the_fmpy_one():
    """libcosim's fixed-step algorithm (the fmpy master's `jacobi`, which libcosim's runs
    equal: test_libcosim.py) on Case 1 with its softArm set, 5 s."""
    from eps.parking_osp import JACOBI_SET, RECORD

    (a, _), (b, _) = both(simulate, parking.SYSTEM, 2, JACOBI_SET, stop=5.0, record=RECORD,
                          scheme="jacobi", sample=10)
    assert len(a["time"]) == 500 and a["time"][-1] == 5.0
    assert same(a, b)


def test_a_monte_carlo_studys_rows_are_the_same_in_both_masters(tmp_path):
    """The same seed and spread, one draw made to diverge: every column but the wall time;
    a native row rerun alone reproduces it."""
    out = {}
    for master in ("fmpy", "native"):
        out[master] = tmp_path / master
        p = subprocess.run([sys.executable, "-m", "eps.montecarlo", "--runs", "4", "--workers", "2", "--no-plots",
                            "--no-progress", "--override", "2:loadController.proportionalGain=5",
                            "--master", master, "--out", str(out[master])],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stdout + p.stderr
    rows = {m: montecarlo.read_rows(o / "runs.csv") for m, o in out.items()}
    strip = [{k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items() if k != "wallTime"}
             for r in rows["native"]]
    assert strip == [{k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()
                      if k != "wallTime"} for r in rows["fmpy"]]
    assert [r["outcome"] for r in rows["native"]] == ["ok", "ok", "diverged", "ok"]
    again, stored = montecarlo.rerun(out["native"], 1, master="native")
    assert stored is not None
    assert all(montecarlo.same(again[k], stored[k]) for k in again if k != "wallTime")


# ---- the command line -----------------------------------------------------------------------

def eps_run(*args, check: int | None = 0) -> subprocess.CompletedProcess:
    p = subprocess.run([str(RUN), *map(str, args)], capture_output=True, text=True, timeout=300)
    if check is not None:
        assert p.returncode == check, f"exit {p.returncode}:\n{p.stdout}\n{p.stderr}"
    return p


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def test_the_command_records_what_the_python_layer_gets(tmp_path):
    """CSV and .npy, every value read back exactly; the summary line."""
    p = eps_run(PARKING, "--set", "noise", "--stop", 2, "--record", "plant.rackPosition",
                "--record", "observer.rackForceEstimated", "--out", tmp_path / "r.csv")
    line = p.stdout.splitlines()[0]
    assert line.startswith("Parking: 2 s simulated in ") and "times faster than real time" in line, line
    assert line.endswith("FMI 2, Gauss-Seidel, set noise: completed"), line
    eps_run(PARKING, "--set", "noise", "--stop", 2, "--record", "plant.rackPosition",
            "--record", "observer.rackForceEstimated", "--out", tmp_path / "r.npy")
    c = read_csv(tmp_path / "r.csv")
    n = np.load(tmp_path / "r.npy")
    py, _ = parking.run("noise", 2, stop=2.0)
    assert list(c) == ["time", "plant.rackPosition", "observer.rackForceEstimated"]
    for name, col in (("rackPosition", "plant.rackPosition"), ("rackForceEstimated", "observer.rackForceEstimated")):
        assert np.array_equal(c[col], py[name]) and np.array_equal(n[col], py[name])
    assert np.array_equal(c["time"], py["time"])


def test_the_default_record_is_every_connected_output_and_sample_thins_it(tmp_path):
    eps_run(PARKING, "--stop", 0.5, "--sample", 10, "--out", tmp_path / "r.csv")
    c = read_csv(tmp_path / "r.csv")
    connected = []
    for k in parking.SYSTEM.connections:
        if f"{k.source}.{k.output}" not in connected:
            connected.append(f"{k.source}.{k.output}")
    assert list(c) == ["time", *connected]
    assert np.allclose(c["time"], np.arange(0, 501, 10) * 1e-3, rtol=0, atol=1e-15)


def test_param_from_and_until(tmp_path):
    """The load PI's gain from the plant, as parking.py takes it; a stop on a signal."""
    p = eps_run(ROOT / "systems" / "cornering.toml", "--stop", 110, "--until", "driver.trackDistance>=300",
                "--param-from", "loadController.loadForceGain=plant.loadForceGain", "--record", "driver.trackDistance",
                "--out", tmp_path / "c.csv")
    assert "stopped at t = " in p.stdout and "driver.trackDistance >= 300" in p.stdout, p.stdout
    c = read_csv(tmp_path / "c.csv")
    d = c["driver.trackDistance"]
    assert d[-1] >= 300 > d[-2]
    # the simulated time as the step's instant, to the nanosecond (not 12.341000000000001)
    assert p.stdout.startswith(f"Cornering: {round(float(c['time'][-1]), 9)!r} s simulated in "), p.stdout


def test_a_limit_crossed_ends_the_run_as_diverged():
    p = eps_run(PARKING, "--limit", "plant.rackPosition=0.01", check=1)
    assert "diverged at t = " in p.stdout and "plant.rackPosition = " in p.stdout and "outside ±0.01" in p.stdout
    p = eps_run(PARKING, "--param", "loadController.proportionalGain=5", "--limits-from", 0.5,
                "--limit", "plant.rackForce-frontAssembly.rackForceReference=4000", check=1)
    assert "plant.rackForce - frontAssembly.rackForceReference = " in p.stdout, p.stdout


def test_an_fmu_failing_during_the_run_names_the_time_component_function_and_message():
    """The adapter over UDP to a port where no rig answers: its watchdog."""
    p = eps_run(PARKING, "--param", "hardwareAdapter.backend=2", "--param", "hardwareAdapter.udpRemote=127.0.0.1:29871",
                "--param", "hardwareAdapter.udpLocal=127.0.0.1:29872", check=3)
    assert "failed at t = 0.000 s: hardwareAdapter (HardwareAdapter.fmu): fmi2DoStep returned Error: watchdog" \
        in p.stdout, p.stdout
    assert "hardwareAdapter: [Error] watchdog" in p.stderr


def test_the_python_layer_gets_the_fmus_failure_and_its_messages():
    from fmpy.fmi1 import FMICallException

    messages = []
    with pytest.raises(FMICallException) as e:
        parking.run("nominal", 2, stop=1.0, log=lambda s, m: messages.append((s, m)), master="native",
                    params={"observer": {"columnPole1": 5.0}})
    assert "refused" not in str(e.value)
    assert any("columnPole1" in m for s, m in messages if s >= 3), messages
    assert "before the first step" in "".join(e.value.__notes__)


def test_a_users_fmu_that_crashes_is_named(linear_assist):
    with pytest.raises(native.Crashed) as e:
        parking.run("nominal", 2, stop=3.0, fmus={"assistController": linear_assist}, assist={"crashTime": 0.9995},
                    master="native")
    assert e.value.component == "assistController" and e.value.call == "doStep" and e.value.time == 1.0
    assert "SIGSEGV" in str(e.value) and "LinearAssist.fmu" in str(e.value)
    # the next run has a new master
    r, _ = parking.run("nominal", 2, stop=0.1, master="native")
    assert len(r["time"]) == 101


def test_a_crashing_row_does_not_take_the_study_down(tmp_path, linear_assist):
    out = tmp_path / "study"
    p = subprocess.run([sys.executable, "-m", "eps.montecarlo", "--runs", "3", "--workers", "2", "--no-plots",
                        "--no-progress", "--fmu", f"assistController={linear_assist}",
                        "--override", "1:assistController.crashTime=1.9995", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    rows = montecarlo.read_rows(out / "runs.csv")
    assert [r["outcome"] for r in rows] == ["ok", "crashed", "ok"]
    assert "assistController" in rows[1]["reason"] and "SIGSEGV" in rows[1]["reason"], rows[1]
    assert "t = 2.000 s" in rows[1]["reason"]
    assert "1 crashed" in p.stdout


def modified(tmp_path: Path, old: str, new: str) -> Path:
    text = PARKING.read_text()
    assert old in text
    path = tmp_path / "systems" / "rig.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, message", [
    ('model = "Driver"', 'model = "Car"', "component 'driver': no FMU for its model 'Car'"),
    ('"plant.rackPosition -> frontAssembly.rackPosition"', '"plant.rackPositon -> frontAssembly.rackPosition"',
     "plant (EpsPlant.fmu) has no variable 'rackPositon'"),
    ('"plant.rackPosition -> frontAssembly.rackPosition"', '"plant.rackPosition -> frontAssembly.rackForceReference"',
     "rackForceReference is not an input"),
    ('"plant.rackPosition -> frontAssembly.rackPosition"', '"hardwareAdapter.framesRejected -> frontAssembly.rackPosition"',
     "connections carry Real variables"),
    ('"loadController.loadForceGain" = -2714.3360527015816', '"loadController.loadForceGian" = -2714.3',
     "loadController (LoadController.fmu) has no variable 'loadForceGian'"),
    ('"loadController.loadCurrentReference -> hardwareAdapter.loadCurrentReference"',
     '"plant.rackForce -> hardwareAdapter.loadCurrentReference"',
     "an algebraic loop: hardwareAdapter.loadCurrent, plant.rackForce each depend on an input fed from the others"),
])
def test_a_description_that_does_not_fit_its_fmus_is_refused(tmp_path, old, new, message):
    path = modified(tmp_path, old, new)
    p = eps_run(path, "--fmus", ROOT / "fmus", check=2)
    assert message in p.stderr, p.stderr
    assert str(path) in p.stderr and p.stdout == ""


def not_a_zip(tmp_path):
    path = tmp_path / "Broken.fmu"
    path.write_bytes(b"not a zip archive")
    return path


def no_binary(tmp_path):
    path = tmp_path / "Empty.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", foreign_fmu.description())
    return path


@pytest.mark.parametrize("args, message", [
    (["--fmu", "assistcontroller={linear}"], "has no component 'assistcontroller' (did you mean 'assistController'?)"),
    (["--set", "nominl"], "has no parameter set 'nominl' (did you mean 'nominal'?)"),
    (["--param", "plant.rackMas=1"], "plant (EpsPlant.fmu) has no variable 'rackMas' (did you mean 'rackMass'?)"),
    (["--param", "plant.rackMass=heavy"], "rackMass is Real: 'heavy' is not a number"),
    (["--param", "plant.rackForce=1"], "rackForce is an output in plant (EpsPlant.fmu), not a parameter"),
    (["--param", "driver.driverMode=sideways"], "driverMode is Integer: 'sideways' is not an integer"),
    (["--fmi", "3", "--param", "driver.driverMode=sideways"],
     "driverMode is an enumeration: 'sideways' is not one of its items (1 (angleTracking), 2 (pathFollowing), "
     "3 (pathFollowingNeuromuscular))"),
    (["--param", "plant.rackMass=-1"],
     "refused before the first step: plant (EpsPlant.fmu): fmi2SetReal (setting rackMass = -1.0) returned Error: "),
    (["--record", "hardwareAdapter.framesRejected"], "framesRejected is Integer, and this master reads Real"),
    (["--record", "plant.nothing"], "plant (EpsPlant.fmu) has no variable 'nothing'"),
    (["--limit", "plant.rackPosition=-1"], "expected a bound ≥ 0"),
    (["--until", "driver.trackDistance=3"], "expected COMPONENT.VARIABLE>=VALUE or <=VALUE"),
    (["--scheme", "gauss"], "scheme 'gauss': allowed gauss-seidel, jacobi"),
    (["--fmi", "4"], "--fmi 4: allowed 2, 3"),
    (["--param-from", "loadController.loadForceGain=loadController.proportionalGain"],
     "a parameter is taken from another component"),
    (["--fmu", "plant={peer}"], "plant (EpsPlant.fmu) has no variable 'loadMotorAngle'"),
    (["--fmu", "observer={broken}"], "is not an FMU: not a zip archive"),
    (["--fmu", "observer={empty}"], "has no binary for this platform: binaries/linux64/LinearAssist.so is missing"),
    (["--fmi", "3", "--fmu", "assistController={linear}"], "is an FMI 2.0 FMU, where the run is FMI 3"),
    (["--fmu", "assistController={linear}", "--set", "virtual"],
     "--set virtual: the set does not fit the FMUs given: parameter set 'virtual': assistController "
     "(LinearAssist.fmu) has no variable 'torqueSource' (choose another set, or --set none)"),
    (["--fmu", "observer=/no/such.fmu"], "/no/such.fmu does not exist"),
    (["--frobnicate"], "unknown option '--frobnicate'"),
])
def test_each_bad_input_is_refused_before_any_step_with_what_is_wrong(tmp_path, linear_assist, args, message):
    """Exit status 2, one line on stderr naming the option, the component, its FMU file
    and the variable, and saying what is allowed (or passing on the FMU's own message)."""
    peer = tmp_path / "peer"
    subst = {"linear": linear_assist, "broken": not_a_zip(tmp_path), "empty": no_binary(tmp_path),
             "peer": build_peer(peer)}
    args = [a.format(**subst) for a in args]
    # the assist's place is in the assisted rig
    system = ASSISTED_PARKING if any("ssistcontroller" in a.lower() for a in args) else PARKING
    p = eps_run(system, "--fmus", ROOT / "fmus", *args, check=None)
    out = p.stdout + p.stderr
    assert p.returncode == 2, out
    assert message in out, out


def build_peer(folder: Path) -> Path:
    """The hand-written C EpsPlant of ../shared/perf: another exporter's plant."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    script = ROOT.parent / "shared" / "perf" / "c-epsplant" / "build.sh"
    if not script.exists():
        pytest.skip("../shared/perf is not beside this checkout")
    p = subprocess.run(["bash", str(script), str(headers), str(folder)], capture_output=True, text=True, check=True)
    return Path(p.stdout.strip().splitlines()[-1])


def test_real_time_paces_and_reports_its_lateness():
    """Not a timed test (this machine is shared): that it runs, takes at least the
    simulated time, and prints the percentiles and the overruns."""
    p = eps_run(PARKING, "--stop", 0.3, "--realtime")
    assert "wall/simulated = " in p.stdout
    ratio = float(p.stdout.split("wall/simulated = ")[1].split(";")[0])
    assert ratio >= 0.99
    lines = [x for x in p.stdout.splitlines() if x.startswith("real time (sleep, then spin; ")]
    assert len(lines) == 1 and "301 base steps: lateness p50 " in lines[0] and "overruns (later than 500 µs)" in lines[0]
    # the pacer that ran says how it waited
    p = eps_run(PARKING, "--stop", 0.1, "--realtime", "--pacing", "sleep", "--record", "plant.rackPosition")
    assert "real time (sleep; " in p.stdout, p.stdout


def test_the_adapters_own_pacing_reports_its_lateness_when_it_terminates():
    """realTimePacing against rig-emulator, eps-run not pacing: the adapter's periods end on
    their deadlines (sleep, then spin) and its log says how late they were."""
    emu = parking_udp.start_emulator([], (20410, 20411))
    try:
        p = eps_run(PARKING, "--stop", 0.5, "--verbose", "--record", "plant.rackPosition",
                    "--param", "hardwareAdapter.backend=2", "--param", "hardwareAdapter.udpRemote=127.0.0.1:20410",
                    "--param", "hardwareAdapter.udpLocal=127.0.0.1:20411", "--param", "hardwareAdapter.watchdogTimeout=1",
                    "--param", "hardwareAdapter.realTimePacing=true")
    finally:
        emu.wait(timeout=10)
    ratio = float(p.stdout.split(" s (")[0].split("simulated in ")[1]) / 0.5
    assert ratio >= 0.99, p.stdout
    assert "hardwareAdapter: [OK] realTimePacing: 500 periods: lateness p50 " in p.stderr, p.stderr
    assert "overruns (later than 500 µs); between periods p50 " in p.stderr
