"""EpsPlant against an independent exact solution of the linear system (scipy expm of
the matrices written from the paper, the eps package), for fmpy's own simulation loop
and for scripted master loops with 1 ms, 10 ms and variable communication steps.

Error measure: max |FMU - reference| over the run divided by max |reference| of that
signal (relative to its peak), which must be <= 1e-6."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from plant_oracle import STEPS, propagate, reference_outputs, step_segments, step_value

from eps.fmu import Slave, fmu_path

from eps.linear_plant import matrices, read_parameters

STATES = ["steeringWheelSpeed", "steeringWheelAngle", "rackSpeed", "rackPosition"]
INPUTS = ["driverTorque", "assistCurrent", "loadCurrent"]
X0 = {"steeringWheelSpeedInitial": 0.2, "steeringWheelAngleInitial": 0.1,
      "rackSpeedInitial": 0.0, "rackPositionInitial": 0.002}
STOP = 2.0


def rel_err(got, ref):
    got, ref = np.asarray(got), np.asarray(ref)
    return float(np.max(np.abs(got - ref)) / max(np.max(np.abs(ref)), 1e-300))


def default_parameters(version):
    s = Slave("EpsPlant", version)
    try:
        s.init()
        return read_parameters(s)
    finally:
        s.close()


def x0_vector():
    return [X0["steeringWheelSpeedInitial"], X0["steeringWheelAngleInitial"],
            X0["rackSpeedInitial"], X0["rackPositionInitial"]]


def input_table():
    """Rows for fmpy: each step appears twice (value before, value after)."""
    times = sorted({t for n in INPUTS for t, _ in STEPS[n]} | {STOP})
    rows = []
    for t in times:
        before = [step_value(n, t - 1e-12) for n in INPUTS]
        after = [step_value(n, t) for n in INPUTS]
        if t > 0:
            rows.append((t, *before))
        if t < STOP:
            rows.append((t, *after))
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in INPUTS])


@pytest.mark.parametrize("step", [1e-3, 1e-2])
@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_simulate_matches_expm(version, step):
    p = default_parameters(version)
    m = matrices(p)
    r = simulate_fmu(str(fmu_path("EpsPlant", version)), validate=True, stop_time=STOP,
                     step_size=step, output_interval=step, input=input_table(),
                     start_values=X0, output=STATES + ["torsionBarTorque"])
    # fmpy steps to the input events itself (variable step), so the reference is the
    # exact solution for the right-continuous piecewise-constant input.
    ref = propagate(m["As"], m["Bs"], x0_vector(), step_segments(), list(r["time"]))
    for i, name in enumerate(STATES):
        assert rel_err(r[name], ref[:, i]) <= 1e-6, name
    tcc = p["torsionBarStiffness"] * (ref[:, 1] - ref[:, 3] / p["pinionRadius"])
    assert rel_err(r["torsionBarTorque"], tcc) <= 1e-6


def grids():
    rng = np.random.default_rng(20130101)
    h = rng.uniform(0.3e-3, 15e-3, size=400)
    var = np.concatenate([[0.0], np.cumsum(h)])
    var = var[var < STOP]
    return {
        "1ms": np.arange(0, 2001) * 1e-3,
        "10ms": np.arange(0, 201) * 1e-2,
        "variable": np.append(var, STOP),
    }


def scripted_run(version, grid, **params):
    """A master loop: set inputs sampled at t_k, read outputs, step to t_{k+1}."""
    s = Slave("EpsPlant", version)
    try:
        s.init(**X0, **params)
        out = []
        for k, t in enumerate(grid):
            s.set(**{n: step_value(n, t) for n in INPUTS})
            out.append(s.get(*STATES, "torsionBarTorque", "rackForce"))
            if k + 1 < len(grid):
                s.fmu.doStep(currentCommunicationPoint=float(t),
                             communicationStepSize=float(grid[k + 1] - t))
        return np.array(out)
    finally:
        s.close()


@pytest.mark.parametrize("grid_name", ["1ms", "10ms", "variable"])
@pytest.mark.parametrize("version", [2, 3])
def test_scripted_master_matches_expm(version, grid_name):
    grid = grids()[grid_name]
    p = default_parameters(version)
    m = matrices(p)
    got = scripted_run(version, grid)
    segments = [(float(t), [step_value(n, t) for n in INPUTS]) for t in grid]
    ref = propagate(m["As"], m["Bs"], x0_vector(), segments, list(grid))
    for i, name in enumerate(STATES):
        assert rel_err(got[:, i], ref[:, i]) <= 1e-6, name
    # Outputs read right after the inputs were set: torsion-bar torque (eq 16) and the
    # rack force, which has direct feedthrough from the currents; the reference takes the
    # rack-side balance of eq (19), the FMU the screw side of eq (22).
    tcc_ref, fr_ref = zip(*[
        reference_outputs(p, m["As"], m["Bs"], ref[k], np.array(segments[k][1]), segments[k][1][2])
        for k in range(len(grid))])
    assert rel_err(got[:, 4], tcc_ref) <= 1e-6
    assert rel_err(got[:, 5], fr_ref) <= 1e-6


@pytest.mark.parametrize("version", [2, 3])
def test_rk4_option_is_close(version):
    """The paper's RK4 at the default 1 ms internal step stays close to the exact solution
    (it is not exact: 1e-4 of the peak)."""
    grid = grids()["10ms"]
    p = default_parameters(version)
    m = matrices(p)
    got = scripted_run(version, grid, integrationMethod=2)
    segments = [(float(t), [step_value(n, t) for n in INPUTS]) for t in grid]
    ref = propagate(m["As"], m["Bs"], x0_vector(), segments, list(grid))
    for i, name in enumerate(STATES):
        err = rel_err(got[:, i], ref[:, i])
        assert 0 < err <= 1e-4, (name, err)


@pytest.mark.parametrize("version", [2, 3])
def test_external_rack_load_uses_eq20(version):
    """rackLoad = external: x' = A x + B ia + D [Td, Fr] with Fr from rackForceExternal."""
    grid = grids()["1ms"][:501]
    p = default_parameters(version)
    m = matrices(p)
    s = Slave("EpsPlant", version)
    try:
        s.init(rackLoad=2)
        got = []
        for k, t in enumerate(grid):
            fr = 800.0 if t >= 0.1005 else 0.0
            s.set(driverTorque=step_value("driverTorque", t), rackForceExternal=fr,
                  assistCurrent=step_value("assistCurrent", t))
            got.append(s.get(*STATES, "rackForce"))
            if k + 1 < len(grid):
                s.fmu.doStep(currentCommunicationPoint=float(t), communicationStepSize=1e-3)
    finally:
        s.close()
    got = np.array(got)
    Bm = np.column_stack([m["D"][:, 0], m["D"][:, 1], m["B"]])
    segs = [(float(t), [step_value("driverTorque", t), 800.0 if t >= 0.1005 else 0.0,
                        step_value("assistCurrent", t)]) for t in grid]
    ref = propagate(m["A"], Bm, [0, 0, 0, 0], segs, list(grid))
    for i, name in enumerate(STATES):
        assert rel_err(got[:, i], ref[:, i]) <= 1e-6, name
    assert np.array_equal(got[:, 4], [s_[1][1] for s_ in segs])
