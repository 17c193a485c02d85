"""The rigs' SSP packages in the SSP importers users have, each run as shipped, with no
option but the stop time:

* OMSimulator (the OpenModelica co-simulation tool; the build at ../shared/peers, skipped
  where it is absent) on fmus/<Name>.ssp: no error or warning line, the nominal set
  applied (the car follows the track), one step for every FMU (it has no rates);
* ecos (ecospy, pinned in requirements.txt) on fmus/osp/<Name>.ssp: the set chosen by
  name, every FMU at its own rate;
* fmpy's simulate_ssp on fmus/Parking.ssp with either parameter set (test_systems.py does
  Cornering.ssp);
* the assisted rigs (fmus/AssistedParking.ssp, AssistedCornering.ssp and the OSP family's
  twins) in OMSimulator, ecos, libcosim (its OSP files, in a child process) and fmpy, each
  judged by the scenario's figures for the same law: in Case 1 the wheel sweeps its turns,
  the driver's torque after the fade is the assisted scenario's, a fraction of the
  unassisted one's, and the assist current flows; in Case 2 the car completes the track
  with the lateral error the scenario reports for the shipped curve and the neuromuscular
  driver (fmpy: its first 20 s at the scenario's positions).
"""

import functools

import csv
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from eps import cornering
from eps import parking
from eps.fmu import ROOT
from eps.system import System

OMSIMULATOR = ROOT.parent / "shared" / "peers" / "OMSimulator"
needs_omsimulator = pytest.mark.skipif(not OMSIMULATOR.exists(),
                                       reason=f"OMSimulator is not at {OMSIMULATOR} (a clone without ../shared)")


def package(rig: str, family: str = "standard") -> Path:
    name = System.load(rig).name
    return ROOT / "fmus" / (f"{name}.ssp" if family == "standard" else f"osp/{name}.ssp")


def omsimulator(ssp: Path, stop: float, tmp_path: Path, keep: tuple[str, ...] = ()) -> dict:
    """Runs OMSimulator on the package; returns its result file's columns by
    component.variable (each time once: OMSimulator writes some instants twice). With
    `keep`, only time and those, from a MAT result file: a whole track's CSV file is 400 MB
    and takes longer to read than to write."""
    result = tmp_path / ("result.mat" if keep else "result.csv")
    p = subprocess.run([str(OMSIMULATOR), f"--stopTime={stop:g}", f"--resultFile={result}", str(ssp)],
                       capture_output=True, text=True, timeout=900, cwd=tmp_path)
    out = p.stdout + p.stderr
    complaints = [line for line in out.splitlines() if line.startswith(("error", "warning"))]
    assert p.returncode == 0 and not complaints, out[-3000:]
    prefix = f"{ssp.stem}.{ssp.stem}."
    if keep:
        from scipy.io import loadmat

        # OpenModelica's result format: names by column, dataInfo (matrix, signed 1-based
        # row) per name, the series in data_2 (a row per variable)
        m = loadmat(str(result), chars_as_strings=False)
        full = ["".join(m["name"][:, i]).rstrip() for i in range(m["name"].shape[1])]
        names = ["time", *keep]
        rows = []
        for n in names:
            which, row = m["dataInfo"][:2, full.index(n if n == "time" else prefix + n)]
            assert which in (0, 2), n  # a series, not a parameter
            rows.append(np.sign(row) * m["data_2"][abs(row) - 1])
        data = np.array(rows).T
    else:
        with open(result, newline="") as f:
            rows = list(csv.reader(f))
        names = [n[len(prefix):] if n.startswith(prefix) else n for n in rows[0]]
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    _, last = np.unique(data[::-1, 0], return_index=True)
    data = data[len(data) - 1 - last]
    return {n: data[:, i] for i, n in enumerate(names)}


def ecos(ssp: Path, stop: float, tmp_path: Path, parameter_set="nominal", record=(), every=1) -> dict:
    out = tmp_path / f"ecos_{parameter_set}.json"
    tmp = tmp_path / f"tmp_{parameter_set}"
    tmp.mkdir(exist_ok=True)
    p = subprocess.run([sys.executable, "-m", "eps.ecos_run", str(ssp), str(out), str(stop),
                        "--parameter-set", parameter_set, "--every", str(every), "--record", *record],
                       capture_output=True, text=True, timeout=900, env={**os.environ, "TMPDIR": str(tmp)})
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    # what ecos unpacks into the temporary folder is removed with the run
    assert not list(tmp.iterdir()), list(tmp.iterdir())
    print(p.stdout.strip())
    d = json.loads(out.read_text())
    return {k: np.array(v) if isinstance(v, list) else v for k, v in d.items()}


@needs_omsimulator
def test_omsimulator_runs_cornering_as_shipped(tmp_path):
    r = omsimulator(package("cornering"), 20.0, tmp_path)
    assert r["time"][-1] == pytest.approx(20.0)
    # the nominal set is applied: the driver follows the track (pathFollowing), the car
    # started at the track's 25 m/s; unapplied, the car stays at the origin
    ours, _ = cornering.run("nominal", 2, stop=20.0)
    print(f"OMSimulator X, Y at 20 s: {r['vehicle.positionX'][-1]:.3f}, {r['vehicle.positionY'][-1]:.3f} m; "
          f"fmpy Gauss-Seidel at the FMUs' rates: {ours['positionX'][-1]:.3f}, {ours['positionY'][-1]:.3f} m")
    assert r["vehicle.positionX"][-1] == pytest.approx(313.0, abs=1.0)
    assert r["vehicle.positionX"][-1] == pytest.approx(ours["positionX"][-1], abs=0.05)
    assert r["vehicle.positionY"][-1] == pytest.approx(ours["positionY"][-1], abs=0.05)
    assert r["vehicle.longitudinalSpeed"][0] == pytest.approx(25.0)


@needs_omsimulator
def test_omsimulator_sweeps_the_wheel_as_case_1_does(tmp_path):
    r = omsimulator(package("parking"), parking.STOP, tmp_path)
    ours, _ = parking.run("nominal", 2)
    theta = r["plant.steeringWheelAngle"]
    # ±1.5 turns less the arm's give, as in Case 1
    assert 9.0 < np.max(theta) < 9.6 and -9.6 < np.min(theta) < -9.0
    assert np.max(theta) == pytest.approx(np.max(ours["steeringWheelAngle"]), rel=2e-3)
    # the load motor follows the reference force through the observer and the PI
    late = r["time"] >= 0.5
    fr, ref = r["plant.rackForce"][late], r["loadController.rackForceReference"][late]
    tracking = np.sqrt(np.mean((fr - ref) ** 2)) / np.max(np.abs(ref))
    print(f"OMSimulator Case 1: wheel {np.min(theta):.3f} to {np.max(theta):.3f} rad, Fr tracking {100 * tracking:.2f} % "
          f"(fmpy: {100 * parking.errors(ours)['Fr tracking rms / peak [-]']:.2f} %)")
    assert tracking < 0.05


def changes(x: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.diff(x) != 0) + 1


@pytest.mark.parametrize("rig", ["parking", "cornering"])
def test_ecos_steps_each_fmu_at_its_rate(rig, tmp_path):
    """Outputs without direct feedthrough change only when their FMU steps: the Driver's
    every 10 ms and the Observer's estimate every 5 ms (1 ms base step);
    the plant's rack every 1 ms."""
    # the driver's own signal: its angle reference when it tracks one, else its distance along the track
    driver = "steeringWheelAngleReference" if rig == "parking" else "trackDistance"
    watched = [("driver", driver), ("observer", "rackForceEstimated"), ("plant", "rackPosition")]
    r = ecos(package(rig, "osp"), 0.5, tmp_path, record=[f"{c}::{n}" for c, n in watched])
    system = System.load(rig)
    for comp, name in watched:
        k = changes(r[f"{comp}::{name}"])
        every = system.every(comp)
        assert len(k) >= 0.9 * 500 / every, (comp, len(k))
        assert len(set(k % every)) == 1, (comp, sorted(set(k % every)))


def test_ecos_runs_the_whole_track_with_the_nominal_set(tmp_path):
    r = ecos(package("cornering", "osp"), cornering.JACOBI_STOP, tmp_path,
             record=["driver::trackDistance", "driver::lateralError", "vehicle::positionX"], every=100)
    print(f"ecos: track distance {r['driver::trackDistance'][-1]:.1f} m in {r['wall']:.2f} s of wall time")
    assert r["driver::trackDistance"][-1] >= cornering.TRACK_LENGTH - 1.0
    assert np.max(np.abs(r["driver::lateralError"][r["time"] >= 2.0])) < 0.6
    k = np.searchsorted(r["time"], 20.0)
    assert r["vehicle::positionX"][k] == pytest.approx(313.0, abs=1.0)


def test_ecos_runs_case_1_with_each_set(tmp_path):
    record = ["plant::steeringWheelAngle", "plant::rackPosition", "plant::rackForce",
              "frontAssembly::rackForceReference", "hardwareAdapter::steeringWheelAngleMeasured"]
    runs = {s: ecos(package("parking", "osp"), parking.STOP, tmp_path, s, record, every=1)
            for s in ("nominal", "uncertain", "noise")}
    nominal, _ = parking.run("nominal", 2)
    for s, r in runs.items():
        theta = r["plant::steeringWheelAngle"]
        assert 9.0 < np.max(theta) < 9.6, s
        late = r["time"] >= 0.5
        fr, ref = r["plant::rackForce"][late], r["frontAssembly::rackForceReference"][late]
        tracking = np.sqrt(np.mean((fr - ref) ** 2)) / np.max(np.abs(ref))
        # the load loop as the fmpy master runs the same variant (3.7 % nominal, 14 % with
        # the +20 % plant); ecos's schedule is not the Gauss-Seidel one
        fmpy = parking.errors(parking.run(s, 2)[0])["Fr tracking rms / peak [-]"]
        print(f"ecos Case 1, {s}: Fr tracking {100 * tracking:.2f} % (fmpy {100 * fmpy:.2f} %)")
        assert tracking == pytest.approx(fmpy, rel=0.5), s
        assert tracking < 0.2, s
    # the sets are other plants and other sensors
    assert np.max(np.abs(runs["uncertain"]["plant::rackPosition"] - runs["nominal"]["plant::rackPosition"])) > 1e-5
    err = {s: r["hardwareAdapter::steeringWheelAngleMeasured"] - r["plant::steeringWheelAngle"] for s, r in runs.items()}
    # the encoder's half count without noise; with the noise set, more
    assert np.max(np.abs(err["nominal"])) <= np.pi / 4096 * (1 + 1e-9)
    assert np.max(np.abs(err["noise"])) > 2 * np.pi / 4096
    assert np.max(theta) == pytest.approx(np.max(nominal["steeringWheelAngle"]), rel=2e-3)


def test_fmpy_runs_parking_with_either_set(tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    ssp = package("parking")
    runs = {}
    for set_name in ("nominal", "uncertain"):
        path = tmp_path / f"{set_name}.ssv"
        path.write_bytes(zipfile.ZipFile(ssp).read(f"resources/{set_name}.ssv"))
        runs[set_name] = r = simulate_ssp(str(ssp), stop_time=6.0, step_size=1e-3,
                                          parameter_set=read_ssv(str(path)))
        theta = r["plant.steeringWheelAngle"]
        # the wheel reaches its +1.5 turns at 3 s and comes back
        assert 9.0 < np.max(theta) < 9.6, set_name
        assert abs(theta[-1]) < 1.0, set_name
    # the uncertain set is another plant
    assert np.max(np.abs(runs["uncertain"]["plant.rackPosition"] - runs["nominal"]["plant.rackPosition"])) > 1e-5


# ---- the assisted rigs ------------------------------------------------------------------------

AFTER = 0.5  # the assist's fade-in, as assisted_parking skips it


@functools.lru_cache(maxsize=None)
def case_1_effort() -> tuple[dict, dict]:
    """The driver's effort after the fade as assisted_parking reports it: the shipped curve
    on the torque sensor, and unassisted."""
    on, _ = parking.run("nominal", 2, assist={}, master="native")
    off, _ = parking.run("nominal", 2, master="native")
    return parking.effort(on, after=AFTER), parking.effort(off, after=AFTER)


def check_case_1(who: str, t, theta, td, ia):
    on, off = case_1_effort()
    late = t >= AFTER
    peak, rms = float(np.max(np.abs(td[late]))), float(np.sqrt(np.mean(td[late] ** 2)))
    print(f"{who}, assisted Case 1: wheel {np.min(theta):.3f} to {np.max(theta):.3f} rad; driver torque after "
          f"{AFTER} s peak {peak:.2f}, rms {rms:.2f} N.m (the scenario's {on['driver torque peak [N.m]']:.2f}, "
          f"{on['driver torque rms [N.m]']:.2f}; unassisted {off['driver torque peak [N.m]']:.2f}, "
          f"{off['driver torque rms [N.m]']:.2f}); assist current peak {np.max(np.abs(ia)):.1f} A")
    assert 9.0 < np.max(theta) < 9.6 and -9.6 < np.min(theta) < -9.0
    assert rms == pytest.approx(on["driver torque rms [N.m]"], rel=0.1)
    assert rms < 0.3 * off["driver torque rms [N.m]"] and peak < 0.5 * off["driver torque peak [N.m]"]
    assert np.max(np.abs(ia)) > 10.0


@functools.lru_cache(maxsize=None)
def case_2_scenario() -> dict:
    """eps-assisted-cornering's run of the rig's nominal set: the shipped curve on the torque
    sensor, the neuromuscular driver."""
    r, _ = cornering.run("nominal", 2, driver={"driverMode": cornering.DRIVERS["neuromuscular"]}, assist={},
                         limits={"lateralError": 1.5}, master="native")
    return r


def check_case_2(who: str, t, distance, lateral_error):
    f = cornering.driving_figures(case_2_scenario())
    late = t >= cornering.FIGURES_FROM
    ey_max, ey_rms = float(np.max(np.abs(lateral_error[late]))), float(np.sqrt(np.mean(lateral_error[late] ** 2)))
    print(f"{who}, assisted Case 2: {distance[-1]:.1f} m of the track; lateral error after {cornering.FIGURES_FROM:g} s "
          f"max {ey_max:.3f}, rms {ey_rms:.4f} m (the scenario's {f['lateralErrorMax']:.3f}, {f['lateralErrorRms']:.4f})")
    assert distance[-1] >= cornering.TRACK_LENGTH - 1.0
    assert ey_max == pytest.approx(f["lateralErrorMax"], rel=0.05)
    assert ey_rms == pytest.approx(f["lateralErrorRms"], rel=0.05)


@needs_omsimulator
def test_omsimulator_runs_the_assisted_rigs_as_shipped(tmp_path):
    """Every FMU at OMSimulator's one step, 1 ms: the Observer and the driver faster than
    described, which the figures hardly see."""
    (tmp_path / "p").mkdir()
    (tmp_path / "c").mkdir()
    r = omsimulator(package("assisted_parking"), parking.STOP, tmp_path / "p",
                    keep=("plant.steeringWheelAngle", "driver.driverTorque", "hardwareAdapter.assistCurrent"))
    check_case_1("OMSimulator", r["time"], r["plant.steeringWheelAngle"], r["driver.driverTorque"],
                 r["hardwareAdapter.assistCurrent"])
    r = omsimulator(package("assisted_cornering"), cornering.JACOBI_STOP, tmp_path / "c",
                    keep=("driver.trackDistance", "driver.lateralError"))
    check_case_2("OMSimulator", r["time"], r["driver.trackDistance"], r["driver.lateralError"])


def test_ecos_runs_the_assisted_rigs_with_the_nominal_set(tmp_path):
    r = ecos(package("assisted_parking", "osp"), parking.STOP, tmp_path,
             record=["plant::steeringWheelAngle", "driver::driverTorque", "hardwareAdapter::assistCurrent"])
    check_case_1("ecos", r["time"], r["plant::steeringWheelAngle"], r["driver::driverTorque"],
                 r["hardwareAdapter::assistCurrent"])
    r = ecos(package("assisted_cornering", "osp"), cornering.JACOBI_STOP, tmp_path,
             record=["driver::trackDistance", "driver::lateralError"], every=10)
    check_case_2("ecos", r["time"], r["driver::trackDistance"], r["driver::lateralError"])


def test_libcosim_runs_the_assisted_rigs_osp_files(tmp_path):
    """The OSP files of the nominal set (Case 2) and of the softened arm (Case 1, as
    unassisted: the stiff arm's loop is unstable in libcosim's Jacobi schedule)."""
    from test_systems import run_osp

    osp = ROOT / "fmus" / "osp"
    r, _ = run_osp(tmp_path, osp / "assisted_parking" / "OspSystemStructure.softArm.xml", parking.STOP, 1,
                   {"plant": ["steeringWheelAngle"], "driver": ["driverTorque"], "hardwareAdapter": ["assistCurrent"]})
    check_case_1("libcosim", r["time"], r["steeringWheelAngle"], r["driverTorque"], r["assistCurrent"])
    r, _ = run_osp(tmp_path, osp / "assisted_cornering" / "OspSystemStructure.xml", cornering.JACOBI_STOP, 10,
                   {"driver": ["trackDistance", "lateralError"]})
    check_case_2("libcosim", r["time"], r["trackDistance"], r["lateralError"])


def test_fmpy_runs_the_assisted_rigs(tmp_path):
    """fmpy's simulate_ssp: one step for every FMU (1 ms), Jacobi, the set given as a file.
    It records only connected outputs, so Case 2 is judged by the car's positions, which
    stay on the scenario's for the first 20 s."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    def run(rig, stop):
        ssp = package(rig)
        path = tmp_path / f"{rig}.ssv"
        path.write_bytes(zipfile.ZipFile(ssp).read("resources/nominal.ssv"))
        return simulate_ssp(str(ssp), stop_time=stop, step_size=1e-3, parameter_set=read_ssv(str(path)))

    r = run("assisted_parking", parking.STOP)
    check_case_1("fmpy", r["time"], r["plant.steeringWheelAngle"], r["driver.driverTorque"],
                 r["hardwareAdapter.assistCurrent"])
    r = run("assisted_cornering", 20.0)
    ours = case_2_scenario()
    k = np.searchsorted(ours["time"], r["time"] - 1e-9)
    gap = np.hypot(r["vehicle.positionX"] - ours["positionX"][k], r["vehicle.positionY"] - ours["positionY"][k])
    print(f"fmpy, assisted Case 2: at 20 s X, Y = {r['vehicle.positionX'][-1]:.2f}, {r['vehicle.positionY'][-1]:.2f} m; "
          f"the scenario's {ours['positionX'][k[-1]]:.2f}, {ours['positionY'][k[-1]]:.2f} m; largest gap {np.max(gap):.3f} m")
    assert r["time"][-1] == pytest.approx(20.0, abs=2e-3) and r["vehicle.positionX"][-1] > 300.0
    assert np.max(gap) < 0.5


def own_law_package(tmp_path: Path, ssp: Path, fmu: Path) -> Path:
    """The package with `fmu` as its resources/AssistController.fmu: one's own law in the
    assist's place, the rest as shipped (docs/masters.md)."""
    out = tmp_path / ssp.name
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = fmu.read_bytes() if item.filename == "resources/AssistController.fmu" else src.read(item)
            dst.writestr(item, data)
    return out


@needs_omsimulator
def test_ones_own_law_in_the_packages_place_runs_in_omsimulator_and_ecos(tmp_path):
    """A law from another exporter (hand-written C: assistCurrentReference = gain ×
    torsionBarTorqueMeasured, gain 1) as the package's AssistController.fmu: each engine
    runs it, its current is that law's (OMSimulator: of the same instant's torque; ecos:
    of the torque one base step before), and not the shipped curve's."""
    import foreign_fmu

    fmu = foreign_fmu.linear_assist(tmp_path)
    (tmp_path / "oms").mkdir()
    r = omsimulator(own_law_package(tmp_path / "oms", package("assisted_parking"), fmu), 6.0, tmp_path / "oms")
    own = r["assistController.assistCurrentReference"]
    assert np.array_equal(own, r["hardwareAdapter.torsionBarTorqueMeasured"])
    shipped = omsimulator(package("assisted_parking"), 6.0, tmp_path / "oms")["assistController.assistCurrentReference"]
    assert np.max(np.abs(own)) > 1.0 and np.max(np.abs(own - shipped)) > 1.0
    (tmp_path / "ecos").mkdir()
    ssp = own_law_package(tmp_path / "ecos", package("assisted_parking", "osp"), fmu)
    r = ecos(ssp, 6.0, tmp_path, record=["assistController::assistCurrentReference",
                                        "hardwareAdapter::torsionBarTorqueMeasured"])
    own = r["assistController::assistCurrentReference"]
    # ecos passes the adapter's output on at the next base step: the law's current of the
    # torque one step before
    assert np.array_equal(own[1:], r["hardwareAdapter::torsionBarTorqueMeasured"][:-1])
    assert np.max(np.abs(own)) > 1.0


def test_ones_own_law_in_the_osp_files_place_runs_in_libcosim(tmp_path):
    """The OSP file with the assistController's `source` pointing at one's own FMU: libcosim
    runs what the compiled master runs with `--fmu assistController=...`, bit for bit."""
    import foreign_fmu
    from eps.system import simulate
    from test_systems import run_osp

    fmu = foreign_fmu.linear_assist(tmp_path)
    shipped = ROOT / "fmus" / "osp" / "assisted_parking" / "OspSystemStructure.softArm.xml"
    text = shipped.read_text()
    fmi2 = (ROOT / "fmus" / "fmi2").resolve()
    old = 'source="../../fmi2/AssistController.fmu"'
    assert text.count(old) == 1
    xml = tmp_path / "OspSystemStructure.xml"
    xml.write_text(text.replace(old, f'source="{fmu.resolve()}"').replace('source="../../fmi2/', f'source="{fmi2}/'))
    record = {"plant": ["steeringWheelAngle"], "driver": ["driverTorque"], "assistController": ["assistCurrentReference"]}
    cosim, _ = run_osp(tmp_path, xml, 6.0, 1, record)
    rig = System.load("assisted_parking").variant(fmus={"assistController": fmu})
    ours, _ = simulate(rig, 2, "softArm", stop=6.0, record=record, scheme="jacobi", master="native")
    for name in ("steeringWheelAngle", "driverTorque", "assistCurrentReference"):
        assert np.array_equal(cosim[name], ours[name]), name
    assert np.max(np.abs(cosim["assistCurrentReference"])) > 1.0
