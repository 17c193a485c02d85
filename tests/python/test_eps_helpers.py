"""The test helpers' own promises (python/eps/__init__.py): each FMU file is unzipped once for its
content into a folder every process shares, a Slave hands the FMU's messages to a given
handler in both FMI versions, and its direct calls (eps.Reals, Slave.step) agree with
fmpy's."""

import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

import eps
import eps.fmu



def test_an_fmu_file_is_unzipped_once_for_its_content_and_shared(tmp_path):
    """Two processes, one ended by os._exit (as pool and Dask workers end, without exit
    handlers): both use the one copy of each FMU file, and leave nothing else behind. The
    copy of a file with other content is another; one unused for a week is removed when the
    next file is unzipped."""
    env = {**os.environ, "EPS_UNZIP_DIR": str(tmp_path / "fmus")}
    code = ("import os, sys\n"
            "from eps import Slave\n"
            "a = Slave('Observer', 2); b = Slave('Observer', 2); c = Slave('Observer', 3)\n"
            "print(a.unzipdir); print(b.unzipdir); print(c.unzipdir)\n"
            "for s in (a, b, c): s.close()\n"
            "sys.stdout.flush(); os._exit(0) if sys.argv[1] == 'exit' else None\n")
    runs = [subprocess.run([sys.executable, "-c", code, how], capture_output=True, text=True, check=True, env=env)
            .stdout.split() for how in ("exit", "return")]
    assert runs[0] == runs[1]
    a, b, c = runs[0]
    assert a == b != c
    assert sorted(p.name for p in (tmp_path / "fmus").iterdir()) == sorted({Path(a).name, Path(c).name})
    assert Path(a, "modelDescription.xml").read_bytes() == zipfile.ZipFile(eps.fmu_path("Observer", 2)).read(
        "modelDescription.xml")

    old = Path(a)
    week = time.time() - eps.fmu.UNUSED_FOR - 60
    os.utime(old, (week, week))
    other = tmp_path / "Observer.fmu"
    with zipfile.ZipFile(eps.fmu_path("Observer", 2)) as z, zipfile.ZipFile(other, "w") as w:
        for item in z.infolist():
            w.writestr(item, z.read(item))
        w.writestr("documentation/extra.txt", "another content")
    d = subprocess.run([sys.executable, "-c", "import eps, pathlib\n"
                        "print(eps.unzipped(pathlib.Path(%r))[1])" % str(other)],
                       capture_output=True, text=True, check=True, env=env).stdout.strip()
    assert d not in (a, c) and Path(d, "documentation", "extra.txt").exists()
    assert not old.exists() and Path(c).exists()


@pytest.mark.parametrize("version", [2, 3])
def test_a_slave_hands_the_fmu_messages_to_its_handler(version):
    got = []
    s = eps.Slave("LoadController", version, log=lambda status, text: got.append((status, text)))
    try:
        s.enter_init()
        with pytest.raises(FMICallException):
            s.set(proportionalGain=-1.0)
    finally:
        s.close()
    assert got[0][0] == 3
    # a unitless parameter: no stray spaces where the unit would be
    setter = "fmi2SetReal" if version == 2 else "fmi3SetFloat64"
    assert got[0][1] == f"{setter}: -1 is out of range for 'proportionalGain': allowed [0, 1000]", got[0][1]


def test_a_handler_does_not_outlive_its_slave_nor_take_the_other_instances_messages(capsys):
    """fmpy's FMI 2 logger proxy is process-wide: after a Slave with a handler is gone, an
    instance with fmpy's default callbacks still prints its messages (it used to call the
    freed handler and crash the process)."""
    got = []
    a = eps.Slave("LoadController", 2, log=lambda status, text: got.append(text))
    b = eps.Slave("LoadController", 2, instance_name="plain")
    try:
        for s in (a, b):
            s.enter_init()
            with pytest.raises(FMICallException):
                s.set(integralGain=-2.0)
    finally:
        a.close()
    del a
    import gc

    gc.collect()
    try:
        with pytest.raises(FMICallException):
            b.set(proportionalGain=-3.0)
    finally:
        b.close()
    assert len(got) == 1 and "-2" in got[0]
    out = capsys.readouterr().out
    # b's first error, then (after a is gone) its refusal of the second call
    assert "[ERROR] fmi2SetReal: -2 1/s is out of range for 'integralGain'" in out
    assert "[ERROR] fmi2SetReal refused: the instance is in the Error state" in out


@pytest.mark.parametrize("version", [2, 3])
def test_the_direct_calls_agree_with_fmpys_own(version):
    """Reals and Slave.step (the FMU's functions called straight, arguments as C values)
    against fmpy's getReal/setReal/doStep on a second instance driven the same way: the same
    values bit for bit over 200 steps, whatever order the names come in."""
    fast, ref = eps.Slave("EpsPlant", version), eps.Slave("EpsPlant", version)
    try:
        for s in (fast, ref):
            s.init()
        inputs = ("driverTorque", "assistCurrent", "loadCurrent")
        outputs = ("rackForce", "steeringWheelAngle", "rackPosition", "torsionBarTorque")
        vr_in = [ref.vr(n) for n in inputs]
        vr_out = [ref.vr(n) for n in outputs]
        get = ref.fmu.getReal if version == 2 else ref.fmu.getFloat64
        put = ref.fmu.setReal if version == 2 else ref.fmu.setFloat64
        w, r = fast.reals(inputs), fast.reals(outputs[::-1])
        for k in range(200):
            u = [2.0 * (k % 7 - 3), 1.5, -0.5 * (k % 3)]
            w.set(u)
            put(vr_in, u)
            assert r.get()[::-1] == get(vr_out)
            fast.step(1e-3)
            ref.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        assert fast.time == pytest.approx(0.2)
        assert fast.get(*outputs) == get(vr_out)
    finally:
        fast.close()
        ref.close()


@pytest.mark.parametrize("version", [2, 3])
def test_a_refused_direct_call_raises_as_fmpy_does(version):
    """A value the FMU refuses: the FMU's message names it, and the call raises fmpy's
    FMICallException with the function and the status; a non-real is refused by name."""
    got = []
    s = eps.Slave("EpsPlant", version, log=lambda status, text: got.append((status, text)))
    try:
        s.init()
        w = s.reals(["driverTorque", "assistCurrent"])
        with pytest.raises(FMICallException) as e:
            w.set([float("nan"), 0.0])
        assert e.value.status == 3
        assert e.value.function == ("fmi2SetReal" if version == 2 else "fmi3SetFloat64")
        assert any("driverTorque" in text and "NaN" in text for _, text in got), got
        with pytest.raises(ValueError, match="no variable 'driverTorq'"):
            s.reals(["driverTorq"])
        with pytest.raises(TypeError, match="rackEndStopReached is Boolean, not a real"):
            s.reals(["rackPosition", "rackEndStopReached"])
    finally:
        s.close()
