"""FMU state: get/set, serialize/deserialize into a fresh instance, corrupted buffers."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from eps.fmu import Slave, models

from plant_oracle import step_value

MODELS = models()

OUTPUTS = ["steeringWheelAngle", "steeringWheelSpeed", "rackPosition", "rackSpeed",
           "torsionBarTorque", "rackForce", "loadMotorAngle"]
INPUTS = ["driverTorque", "assistCurrent", "loadCurrent"]
H = 1e-3


def run(s: Slave, t0: float, t1: float):
    """Steps from t0 to t1 with the step-input profile; returns the outputs per step."""
    n = round((t1 - t0) / H)
    out = []
    for k in range(n):
        t = t0 + k * H
        s.set(**{i: step_value(i, t) for i in INPUTS})
        s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        out.append(s.get(*OUTPUTS))
    s.time = t0 + n * H
    return out


def save(s):
    return s.fmu.getFMUState()


def serialize(s, state):
    return s.fmu.serializeFMUState(state)


def deserialize(s, data):
    if s.version == 2:
        return s.fmu.deSerializeFMUstate(data)
    return s.fmu.deserializeFMUState(data)


@pytest.mark.parametrize("version", [2, 3])
def test_restore_replays_bit_for_bit(version):
    s = Slave("EpsPlant", version)
    try:
        s.init()
        run(s, 0.0, 1.0)
        state = save(s)
        first = run(s, 1.0, 2.0)
        s.fmu.setFMUState(state)
        second = run(s, 1.0, 2.0)
        assert first == second  # exact equality of every float
        assert first[0] != first[-1]
        blob = serialize(s, state)
        s.fmu.freeFMUState(state)
    finally:
        s.close()

    fresh = Slave("EpsPlant", version, instance_name="fresh")
    try:
        fresh.init()
        st = deserialize(fresh, blob)
        fresh.fmu.setFMUState(st)
        third = run(fresh, 1.0, 2.0)
        assert third == first
    finally:
        fresh.close()


@pytest.mark.parametrize("version", [2, 3])
def test_corrupted_state_is_rejected(version, capsys):
    s = Slave("EpsPlant", version)
    try:
        s.init()
        run(s, 0.0, 0.1)
        good = save(s)
        blob = serialize(s, good)
        before = s.get(*OUTPUTS)
        bad = [bytearray(blob), blob[: len(blob) // 2], b"", b"garbage" * 20]
        bad[0][len(blob) // 2] ^= 0x01
        for data in bad:
            with pytest.raises(Exception) as e:
                deserialize(s, bytes(data))
            assert isinstance(e.value, FMICallException)
            assert e.value.status == 3  # Error
        log = capsys.readouterr().out
        assert "rejected serialized state" in log
        assert "checksum" in log and ("too short" in log or "truncated" in log)
        # the values are unharmed and readable; the Error state refuses steps until a
        # state saved before is restored (FMI 2.0.4 §2.1.3)
        assert s.get(*OUTPUTS) == before
        with pytest.raises(FMICallException):
            run(s, 0.1, 0.2)
        assert "refused: the instance is in the Error state" in capsys.readouterr().out
        s.fmu.setFMUState(good)
        run(s, 0.1, 0.2)
    finally:
        s.close()


@pytest.mark.parametrize("version", [2, 3])
def test_state_of_other_instance_parameters(version):
    """A state carries the parameters: restoring it restores them too."""
    a = Slave("EpsPlant", version, instance_name="a")
    b = Slave("EpsPlant", version, instance_name="b")
    try:
        a.init(columnInertia=0.08)
        b.init()
        run(a, 0.0, 0.5)
        blob = serialize(a, save(a))
        b.fmu.setFMUState(deserialize(b, blob))
        assert b.get("columnInertia") == [0.08]
        assert np.array_equal(run(a, 0.5, 0.6), run(b, 0.5, 0.6))
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("version", [2, 3])
def test_front_assembly_state_keeps_the_hysteresis(version):
    """The Dahl twist is part of the FMU state: after a restore the loop replays exactly,
    also in a fresh instance."""
    import math

    def sweep(s, k0, k1):
        out = []
        for k in range(k0, k1):
            t = k * 1e-2
            s.set(rackPosition=0.065 * math.sin(0.6 * t), rackSpeed=0.039 * math.cos(0.6 * t))
            out.append(s.get("rackForceReference", "boreTorqueFrontLeft")[0])
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-2)
        return out

    s = Slave("FrontAssembly", version)
    try:
        s.init()
        sweep(s, 0, 500)
        st = s.fmu.getFMUState()
        first = sweep(s, 500, 1000)
        s.fmu.setFMUState(st)
        assert sweep(s, 500, 1000) == first
        blob = s.fmu.serializeFMUState(st)
    finally:
        s.close()
    fresh = Slave("FrontAssembly", version, instance_name="fresh")
    try:
        fresh.init()
        fresh.fmu.setFMUState(deserialize(fresh, blob))
        assert sweep(fresh, 500, 1000) == first
    finally:
        fresh.close()


# every packaged FMU, so that a new model is covered without touching this test
# the adapter also with its sensor noise and transport delay on (its defaults already
# quantise and run 1 kHz current loops)
SETTINGS = [(m, {}) for m in MODELS] + [("HardwareAdapter", {"angleNoise": 4.4e-4, "torqueNoise": 0.01,
                                                             "currentNoise": 0.01, "transportDelay": 3})]


def real_names(s: Slave, causality: str) -> list[str]:
    return [v.name for v in s.md.modelVariables
            if v.causality == causality and v.type in ("Real", "Float64")]


def wander(s: Slave, k0: int, n: int, h: float = 1e-3) -> list[list[float]]:
    """Steps k0 .. k0 + n of h with every real input a few slow sines about its start value
    (inside any declared range); returns every real output after each step."""
    import math

    ins, outs = real_names(s, "input"), real_names(s, "output")
    rows = []
    for k in range(k0, k0 + n):
        values = {}
        for j, name in enumerate(ins):
            start = float(s.vars[name].start or 0.0)
            scale = max(abs(start), 1.0)
            values[name] = start + 0.01 * scale * math.sin((k + 37 * j) * 0.013) + 0.005 * scale * math.sin(k * 0.11 + j)
        s.set(**values)
        s.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        rows.append(s.get(*outs))
    return rows


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model, params", SETTINGS, ids=lambda p: p if isinstance(p, str) else ",".join(p) or "defaults")
def test_every_fmu_replays_its_continuation_bit_for_bit(model, params, version):
    """Any FMU, its own inputs: after getFMUstate at t0 and some steps, setFMUstate and the
    same steps again give every real output bit for bit, from the first step on; so does
    the state serialised and restored into a fresh instance (FMI 2.0.4 §2.1.8, FMI 3.0
    §2.2.7.4: the state is the complete state)."""
    s = Slave(model, version, instance_name="a")
    try:
        s.init(**params)
        wander(s, 0, 300)
        state = s.fmu.getFMUState()
        first = wander(s, 300, 200)
        s.fmu.setFMUState(state)
        assert wander(s, 300, 200) == first
        assert first[0] != first[-1], "the outputs do not move: the test would show nothing"
        blob = serialize(s, state)
    finally:
        s.close()
    fresh = Slave(model, version, instance_name="fresh")
    try:
        fresh.init()
        fresh.fmu.setFMUState(deserialize(fresh, blob))
        assert wander(fresh, 300, 200) == first
    finally:
        fresh.close()
