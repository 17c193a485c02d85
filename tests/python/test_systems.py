"""The rigs for other masters, written by the packaging command from systems/*.toml: the
SSP 1.0 packages (fmus/<Name>.ssp, fmus/osp/<Name>.ssp) and the OSP system structures
(fmus/osp/<rig>/). The SSP files validate against the SSP 1.0 schema and hold the
description (components, connections, steps, every set's values of their types); fmpy
reads and runs the Case 2 package, and libcosim runs the OSP files (Case 2 along the whole
track, the assisted rigs) with the same result as the fmpy or compiled master under the
same (Jacobi) schedule. The assisted descriptions are the unassisted ones plus the
assist; a set's own steps are honoured by both readers and both masters."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from eps import cornering
from eps.fmu import ROOT, Slave
from eps.system import System

SSP = ROOT / "fmus" / "Cornering.ssp"
OSP = ROOT / "fmus" / "osp" / "cornering"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}


def schema(name):
    from lxml import etree
    import fmpy.ssp.ssd

    return etree.XMLSchema(etree.parse(str(Path(fmpy.ssp.ssd.__file__).parent / "schema" / name)))


def packages(name: str) -> dict[str, Path]:
    """A rig's SSP packages by importer family: the standard one (OMSimulator, fmpy) and
    the OSP family's (ecos, libcosim)."""
    stem = System.load(name).name
    return {"standard": ROOT / "fmus" / f"{stem}.ssp", "osp": ROOT / "fmus" / "osp" / f"{stem}.ssp"}


RIGS = ["cornering", "parking", "assisted_cornering", "assisted_parking"]


@pytest.mark.parametrize("rig", RIGS)
@pytest.mark.parametrize("family", ["standard", "osp"])
def test_the_ssp_files_validate_against_the_ssp_1_0_schema(rig, family):
    from lxml import etree

    z = zipfile.ZipFile(packages(rig)[family])
    files = {"SystemStructure.ssd": "SystemStructureDescription.xsd"}
    files.update({n: "SystemStructureParameterValues.xsd" for n in z.namelist() if n.endswith(".ssv")})
    assert len(files) > 2
    for name, xsd in files.items():
        s = schema(xsd)
        doc = etree.fromstring(z.read(name))
        assert s.validate(doc), (name, str(s.error_log))
    # a broken document is refused: the check can fail
    bad = z.read("SystemStructure.ssd").replace(b'kind="input"', b'kind="sideways"', 1)
    assert not schema("SystemStructureDescription.xsd").validate(etree.fromstring(bad))


@pytest.mark.parametrize("rig", RIGS)
def test_the_ssd_is_the_description(rig):
    """Every component, FMU, connection, step and parameter set of systems/<rig>.toml, and
    nothing else, in both packages: the standard one with nothing inside a component but
    its connectors (OMSimulator refuses more) and the base step for OMSimulator; the OSP
    family's with each component's step and its share of every set."""
    from lxml import etree

    system = System.load(rig)
    for family, path in packages(rig).items():
        z = zipfile.ZipFile(path)
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
        comps = ssd.findall("ssd:System/ssd:Elements/ssd:Component", NS)
        assert {c.get("name"): c.get("source") for c in comps} == \
            {c.name: f"resources/{c.model}.fmu" for c in system.components.values()}
        for c in comps:
            assert c.get("source") in z.namelist()
            children = [etree.QName(x).localname for x in c]
            if family == "standard":
                assert children == ["Connectors"], (path.name, c.get("name"), children)
            else:
                hint = c.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", NS)
                assert float(hint.get("value")) == system.components[c.get("name")].step
                for b in c.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                    part = etree.fromstring(z.read(b.get("source")))
                    assert part.get("name") in system.parameter_sets
        conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                 for c in ssd.findall("ssd:System/ssd:Connections/ssd:Connection", NS)}
        assert conns == {(c.source, c.output, c.target, c.input) for c in system.connections}
        binding = ssd.find("ssd:System/ssd:ParameterBindings/ssd:ParameterBinding", NS)
        assert binding.get("source") == "resources/nominal.ssv"
        if family == "standard":
            master = ssd.find("ssd:System/ssd:Annotations/ssc:Annotation/oms:Annotations/"
                              "oms:SimulationInformation/oms:FixedStepMaster", NS)
            assert float(master.get("stepSize")) == system.base_step


@pytest.mark.parametrize("rig, set_name", [("cornering", "nominal"), ("cornering", "uncertain"),
                                           ("parking", "nominal"), ("parking", "uncertain"), ("parking", "noise"),
                                           ("parking", "softArm"), ("assisted_parking", "uncertain"),
                                           ("assisted_parking", "virtual"), ("assisted_parking", "linear"),
                                           ("assisted_cornering", "nominal"), ("assisted_cornering", "virtual")])
def test_the_parameter_files_hold_the_sets(rig, set_name):
    """The .ssv files (the system's, and in the OSP family's package each component's share)
    and the OSP initial values hold each set of the description, with the scaled parameters
    computed from the FMUs' own defaults, each value of its type (Real, Integer, String);
    the load PI's gains are the plant's own loadForceGain (and, in cornering, load-side
    mass and damping) under that set; the OSP file steps each component as the set does
    (the virtual set's Observer at 1 ms)."""
    from lxml import etree

    system = System.load(rig)
    plant = Slave("EpsPlant", 2)
    try:
        starts = {"plant": {n: float(v.start) for n, v in plant.vars.items() if v.start is not None}}
        expected = system.flat_parameters(set_name, lambda c, n: starts[c][n])
        p = system.parameters(set_name, lambda c, n: starts[c][n])["plant"]
        plant.init(**p)
        gain, mass, damping = plant.get("loadForceGain", "loadSideMass", "loadSideDamping")
    finally:
        plant.close()
    assert expected["loadController.loadForceGain"] == gain
    if rig.endswith("cornering"):
        assert expected["loadController.inertiaCompensation"] == mass
        assert expected["loadController.dampingCompensation"] == damping

    def value(e):
        kind, text = etree.QName(e).localname, e.get("value")
        return {"Real": float, "Integer": int, "String": str}[kind](text)

    def values(ssv, prefix=""):
        return {prefix + e.get("name"): value(e[0]) for e in ssv.findall("ssv:Parameters/ssv:Parameter", NS)}

    for family, path in packages(rig).items():
        z = zipfile.ZipFile(path)
        got = values(etree.fromstring(z.read(f"resources/{set_name}.ssv")))
        assert got == expected, family
        assert all(type(got[k]) is type(v) for k, v in expected.items()), family
    z = zipfile.ZipFile(packages(rig)["osp"])
    parts = {}
    for c in system.components:
        name = f"resources/{c}.{set_name}.ssv"
        if name in z.namelist():
            ssv = etree.fromstring(z.read(name))
            assert ssv.get("name") == set_name
            parts.update(values(ssv, f"{c}."))
    assert parts == expected
    osp_dir = ROOT / "fmus" / "osp" / rig
    osp_file = osp_dir / ("OspSystemStructure.xml" if set_name == "nominal" else f"OspSystemStructure.{set_name}.xml")
    osp = etree.parse(str(osp_file)).getroot()
    ns = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    init = {f"{s.get('name')}.{i.get('variable')}": value(i[0])
            for s in osp.findall("o:Simulators/o:Simulator", ns) for i in s.findall("o:InitialValues/o:InitialValue", ns)}
    assert init == expected
    assert all(type(init[k]) is type(v) for k, v in expected.items())
    steps = {s.get("name"): float(s.get("stepSize")) for s in osp.findall("o:Simulators/o:Simulator", ns)}
    assert steps == {c.name: c.step for c in system.stepped_as(set_name).components.values()}
    if set_name == "virtual":
        assert steps["observer"] == 0.001 != system.components["observer"].step


def test_fmpy_reads_and_runs_the_ssp_package():
    """fmpy's SSP support: it reads the package (FMI 2 components, connections, the
    parameter binding) and simulates it with one step size for every FMU, Jacobi, applying
    a parameter set only when given one (it does not apply the SSD's binding itself). With
    the .ssv files the same SSD runs nominal or uncertain."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd, read_ssv

    ssd = read_ssd(str(SSP))
    assert len(ssd.system.elements) == 7
    assert len(ssd.system.connections) == len(System.load("cornering").connections)
    z = zipfile.ZipFile(SSP)
    runs = {}
    for name in ("nominal", "uncertain"):
        path = Path(os.environ.get("TMPDIR", "/tmp")) / f"cornering_{os.getpid()}_{name}.ssv"
        path.write_bytes(z.read(f"resources/{name}.ssv"))
        try:
            runs[name] = simulate_ssp(str(SSP), stop_time=10.0, step_size=1e-3, parameter_set=read_ssv(str(path)))
        finally:
            path.unlink()
    for name, r in runs.items():
        # the car follows the track's speed profile and the driver steers it into the
        # first bend (pathFollowing, from the set)
        ref = r["driver.longitudinalSpeedReference"]
        assert np.min(ref) < 24.0 and ref[-1] > 15.0, name
        assert np.max(np.abs(r["vehicle.longitudinalSpeed"][1000:] - ref[1000:])) < 1.5, name  # the speed PI lags by ~1 m/s braking
        assert 0.05 < np.max(np.abs(r["plant.steeringWheelAngle"])) < 1.0, name
        assert r["vehicle.positionX"][-1] > 200.0, name
    a, b = runs["nominal"]["plant.rackPosition"], runs["uncertain"]["plant.rackPosition"]
    assert np.max(np.abs(a - b)) > 1e-5  # the uncertain plant is another plant


def run_osp(tmp_path, xml: Path, stop: float, sample: int, record: dict | None = None):
    out = tmp_path / "osp.json"
    proc = subprocess.run([sys.executable, "-m", "eps.osp_run", str(xml), str(out), str(stop),
                           str(sample), json.dumps(record or cornering.RECORD)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    d = json.loads(out.read_text())
    rows = np.array(d["rows"])
    return {n: rows[:, i] for i, n in enumerate(d["names"])}, d["wall"]


def largest_difference(a, b):
    worst = (0.0, "")
    for name, ref in b.items():
        if name == "time":
            continue
        err = np.max(np.abs(a[name] - ref)) / max(np.max(np.abs(ref)), 1e-300)
        worst = max(worst, (err, name))
    return worst


def test_libcosim_runs_the_whole_track_as_the_fmpy_jacobi_master_does(tmp_path):
    """The OSP file through libcosim, whose fixed-step algorithm is a Jacobi schedule: the
    driver's 10 ms loop with its neuromuscular lag stays stable, the car completes the
    track, and every recorded output equals the fmpy master's under the same schedule."""
    stop, sample = cornering.JACOBI_STOP, 10
    cosim, wall = run_osp(tmp_path, OSP / "OspSystemStructure.xml", stop, sample)
    ours, _ = cornering.run("nominal", 2, stop, scheme="jacobi", sample=sample)
    assert np.allclose(cosim["time"], ours["time"], rtol=0, atol=1e-9)
    err, name = largest_difference(ours, cosim)
    print(f"libcosim vs fmpy Jacobi, whole track: largest relative difference {err:.1e} ({name}); "
          f"libcosim wall {wall:.1f} s for {stop} s")
    assert err <= 1e-12, name
    e = cornering.errors(cosim)
    print(e)
    assert e["track distance [m]"] >= cornering.TRACK_LENGTH - 1.0
    assert e["lateral error max [m]"] <= 0.6
    assert e["lateral error rms [m]"] <= 0.3


def test_libcosim_runs_the_uncertain_set(tmp_path):
    stop, sample = 10.0, 10
    cosim, _ = run_osp(tmp_path, OSP / "OspSystemStructure.uncertain.xml", stop, sample)
    ours, _ = cornering.run("uncertain", 2, stop, scheme="jacobi", sample=sample)
    nominal, _ = cornering.run("nominal", 2, stop, scheme="jacobi", sample=sample)
    err, name = largest_difference(ours, cosim)
    assert err <= 1e-12, name
    assert not np.array_equal(nominal["rackPosition"], cosim["rackPosition"])


def test_libcosim_runs_the_osp_familys_ssp_package_as_its_osp_file(tmp_path):
    """libcosim's SSP importer on fmus/osp/Cornering.ssp: told no set's name, it takes each
    component's first bound set, which is nominal for every component (each is bound to
    every set, in the description's order); its step sizes come from the components'
    osp:StepSizeHint. Over 10 s it gives the OSP file's run exactly."""
    stop, sample = 10.0, 10
    ssp, _ = run_osp(tmp_path, ROOT / "fmus" / "osp" / "Cornering.ssp", stop, sample)
    xml, _ = run_osp(tmp_path, OSP / "OspSystemStructure.xml", stop, sample)
    for name, ref in xml.items():
        assert np.array_equal(ssp[name], ref), name
    assert ssp["positionX"][-1] > 200.0  # the nominal set: the driver follows the track


@pytest.mark.parametrize("rig", ["parking", "cornering"])
def test_an_assisted_rig_is_its_unassisted_rig_with_the_assist(rig):
    """systems/assisted_<rig>.toml repeats systems/<rig>.toml: the same components at the
    same steps (Case 2's driver at 1 ms, for its neuromuscular arm), the same connections
    first and in order, then only the assist's (the adapter's sensors, the observer's two
    estimates and Case 2's speed in, the current reference out); each set of the
    unassisted rig with the same values (Case 2's driver neuromuscular), and the sets of
    the laws on the nominal one."""
    plain, assisted = System.load(rig), System.load(f"assisted_{rig}")
    assert assisted.base_step == plain.base_step and assisted.stop_time == plain.stop_time
    assert list(assisted.components) == [*plain.components, "assistController"]
    assert assisted.components["assistController"].model == "AssistController"
    assert assisted.components["assistController"].step == plain.base_step
    steps = {n: c.step for n, c in plain.components.items()}
    if rig == "cornering":
        steps["driver"] = cornering.ARM_STEP
    assert {n: c.step for n, c in assisted.components.items() if n in plain.components} == steps
    for n, c in plain.components.items():
        assert assisted.components[n].model == c.model, n
    n = len(plain.connections)
    assert assisted.connections[:n] == plain.connections
    extra = assisted.connections[n:]
    assert extra and all("assistController" in (c.source, c.target) for c in extra)
    ins = {c.input for c in extra if c.target == "assistController"}
    wanted = {"torsionBarTorqueMeasured", "steeringWheelSpeedMeasured", "steeringWheelAngleMeasured",
              "driverTorqueEstimated", "torsionBarTorqueEstimated"} | ({"longitudinalSpeed"} if rig == "cornering" else set())
    assert ins == wanted
    assert [str(c) for c in extra if c.source == "assistController"] == \
        ["assistController.assistCurrentReference -> hardwareAdapter.assistCurrentReference"]
    for name, s in plain.parameter_sets.items():
        a = assisted.parameter_sets[name]
        values = dict(s.get("values", {}))
        if rig == "cornering" and name == "nominal":
            values["driver.driverMode"] = cornering.DRIVERS["neuromuscular"]
        assert a.get("values", {}) == values, name
        assert {k: v for k, v in a.items() if k not in ("values", "description")} == \
            {k: v for k, v in s.items() if k not in ("values", "description")}, name
    laws = set(assisted.parameter_sets) - set(plain.parameter_sets)
    assert laws == {"estimate", "virtual", "linear"}
    assert all(assisted.parameter_sets[k]["base"] == "nominal" for k in laws)


def test_a_set_steps_components_at_rates_of_its_own(tmp_path):
    """The virtual set's `steps`: the Observer at 1 ms under that set (and a set based on
    it), at the description's 5 ms under the others, unless a variant steps it itself;
    both masters step it so (its estimate changes every 1 ms, not every 5). A step for no
    component, or not a whole number of base steps, is refused by both readers."""
    from dataclasses import replace

    from eps.system import simulate

    rig = System.load("assisted_parking")
    assert rig.set_steps("virtual") == {"observer": 0.001} and rig.set_steps("nominal") == {}
    based = replace(rig, parameter_sets={**rig.parameter_sets, "mine": {"base": "virtual"}})
    assert based.set_steps("mine") == {"observer": 0.001}
    assert rig.stepped_as("virtual").every("observer") == 1 and rig.stepped_as("nominal").every("observer") == 5
    assert rig.variant(steps={"observer": 0.01}).stepped_as("virtual").every("observer") == 10
    record = {"observer": ["torsionBarTorqueEstimated"]}
    runs = {(s, m): simulate(rig, 2, s, stop=0.2, record=record, master=m)[0]
            for s in ("nominal", "virtual") for m in ("fmpy", "native")}
    for s in ("nominal", "virtual"):
        a, b = runs[s, "fmpy"], runs[s, "native"]
        assert all(np.array_equal(a[k], b[k]) for k in a), s
    for s, every in (("nominal", 5), ("virtual", 1)):
        k = np.flatnonzero(np.diff(runs[s, "fmpy"]["torsionBarTorqueEstimated"]) != 0) + 1
        assert len(k) >= 0.9 * 200 / every and len(set(k % every)) == 1, (s, len(k))
    text = (ROOT / "systems" / "assisted_parking.toml").read_text()
    for bad, message in (("steps = { observr = 0.001 }", "steps the unknown component 'observr'"),
                         ("steps = { observer = 0.0015 }", "not a whole multiple of the base step")):
        path = tmp_path / "systems" / "bad.toml"
        path.parent.mkdir(exist_ok=True)
        path.write_text(text.replace("steps = { observer = 0.001 }", bad, 1))
        with pytest.raises(ValueError, match=message):
            System.load(path)
        p = subprocess.run([str(Path(sys.executable).with_name("eps-run")), str(path), "--fmus", str(ROOT / "fmus"),
                            "--stop", "0.01"], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2 and "parameter set 'virtual': steps." in p.stderr, p.stderr


# what the assisted rigs' runs in libcosim are compared on
ASSISTED_RECORD = {"driver": ["driverTorque", "lateralError", "trackDistance"], "plant": ["steeringWheelAngle", "rackForce"],
                   "observer": ["torsionBarTorqueEstimated", "rackForceEstimated"],
                   "hardwareAdapter": ["assistCurrent"], "assistController": ["assistCurrentReference"]}


@pytest.mark.parametrize("rig, set_name, stop", [("assisted_cornering", "nominal", cornering.JACOBI_STOP),
                                                 ("assisted_cornering", "virtual", 20.0),
                                                 ("assisted_parking", "softArm", 24.0)])
def test_libcosim_runs_the_assisted_rigs_as_the_jacobi_master_does(tmp_path, rig, set_name, stop):
    """The assisted rigs' OSP files through libcosim: every recorded output equals the
    compiled master's under the same (Jacobi) schedule, the set's own steps included (the
    virtual set's Observer at 1 ms). Case 1 takes the softened arm there, as unassisted
    (the Jacobi schedule's extra 10 ms in the stiff arm's loop is unstable); its figures
    against the scenario's are test_ssp_importers.py's."""
    from eps.system import simulate

    system = System.load(rig)
    record = {c: [n for n in names if not (rig == "assisted_parking" and n in ("lateralError", "trackDistance"))]
              for c, names in ASSISTED_RECORD.items()}
    name = "OspSystemStructure.xml" if set_name == "nominal" else f"OspSystemStructure.{set_name}.xml"
    cosim, wall = run_osp(tmp_path, ROOT / "fmus" / "osp" / rig / name, stop, 10, record)
    ours, _ = simulate(system, 2, set_name, stop=stop, record=record, scheme="jacobi", sample=10, master="native")
    assert np.allclose(cosim["time"], ours["time"], rtol=0, atol=1e-9)
    err, worst = largest_difference(ours, cosim)
    print(f"libcosim vs the compiled master's Jacobi, {rig} {set_name}, {stop:g} s: largest relative "
          f"difference {err:.1e} ({worst}); libcosim wall {wall:.1f} s")
    assert err <= 1e-12, worst
    assert np.max(np.abs(cosim["assistCurrentReference"])) > 1.0
