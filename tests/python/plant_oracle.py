"""The tests' reference solution of the EpsPlant equations: outputs from states and
inputs, the exact propagation of x' = A x + Bm u under piecewise-constant inputs (scipy's
expm), and the step profile of the linear-response tests. The matrices are
eps.linear_plant's."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from eps.linear_plant import matrices

def reference_outputs(p, A, Bm, x, u, il):
    """Outputs from states and inputs, independently of the FMU: Tcc (eq 16) and the rack
    force from the rack-side balance of eq (19) (the FMU computes it from the screw side)."""
    m = matrices(p)
    xdot = A @ x + Bm @ u
    rp = p["pinionRadius"]
    tcc = p["torsionBarStiffness"] * (x[1] - x[3] / rp)
    ia = u[1]
    fr = tcc / rp + p["assistGearRatio"] * p["assistMotorTorqueConstant"] * ia / rp \
        - m["meq"] * xdot[2] - m["beq"] * x[2]
    return tcc, fr


def propagate(A, Bm, x0, segments, times):
    """Exact solution of x' = A x + Bm u for piecewise-constant u, at `times`.

    segments: list of (t_start, u), sorted, the first at t = 0; u is held until the next
    t_start (right-continuous)."""
    n, m = Bm.shape
    cache = {}

    def advance(x, u, h):
        if h <= 0:
            return x
        key = round(h, 15)
        if key not in cache:
            M = np.zeros((n + m, n + m))
            M[:n, :n] = A
            M[:n, n:] = Bm
            E = expm(M * h)
            cache[key] = (E[:n, :n], E[:n, n:])
        P, G = cache[key]
        return P @ x + G @ np.asarray(u, dtype=float)

    x = np.array(x0, dtype=float)
    t, k = 0.0, 0
    xs = []
    for T in times:
        while k + 1 < len(segments) and segments[k + 1][0] <= T:
            x = advance(x, segments[k][1], segments[k + 1][0] - t)
            t, k = segments[k + 1][0], k + 1
        x = advance(x, segments[k][1], T - t)
        t = T
        xs.append(x.copy())
    return np.array(xs)


# Input profile used by the linear-response tests: steps of Td, ia, il at times that are
# not communication points of the 1 ms or 10 ms grids.
STEPS = {
    "driverTorque": [(0.0, 0.0), (0.1234, 2.0), (0.8765, -1.5)],
    "assistCurrent": [(0.0, 0.0), (0.3456, 5.0), (1.2345, -3.0)],
    "loadCurrent": [(0.0, 0.0), (0.5678, -0.5), (1.4321, 0.25)],
}


def step_value(name: str, t: float) -> float:
    """Right-continuous piecewise-constant input value at time t."""
    v = 0.0
    for ts, val in STEPS[name]:
        if t >= ts:
            v = val
    return v


def step_segments(names=("driverTorque", "assistCurrent", "loadCurrent")):
    times = sorted({ts for n in names for ts, _ in STEPS[n]})
    return [(t, [step_value(n, t) for n in names]) for t in times]

