"""EpsPlant linearised, written independently of the FMU from the paper's Appendix (eqs 20
and 24) with the corrections its block page explains: the state matrices that
assisted_parking's hands-free analysis uses, and that the tests check the FMU against."""

from __future__ import annotations

import math

import numpy as np

from eps.fmu import Slave

PARAMETERS = [
    "columnInertia", "columnDamping", "torsionBarStiffness", "pinionRadius", "rackMass",
    "rackDamping", "assistMotorInertia", "assistMotorDamping", "assistGearRatio",
    "assistMotorTorqueConstant", "loadMotorInertia", "loadMotorDamping", "screwInertia",
    "screwDamping", "beltRatio", "screwLead", "screwEfficiency", "loadMotorTorqueConstant",
]


def read_parameters(slave: Slave) -> dict[str, float]:
    return dict(zip(PARAMETERS, slave.get(*PARAMETERS)))


def matrices(p: dict[str, float]):
    """A, B, D of eq (20) and As, Bs of eq (24), written from the paper's Appendix with the
    corrections of docs/sources.md §1.1 (B sign and kt,a; m'eq, b'eq with Jl, bl and 1/eta)."""
    Jc, bc, Kc, rp = p["columnInertia"], p["columnDamping"], p["torsionBarStiffness"], p["pinionRadius"]
    mr, br, Ja, ba = p["rackMass"], p["rackDamping"], p["assistMotorInertia"], p["assistMotorDamping"]
    Na, kta = p["assistGearRatio"], p["assistMotorTorqueConstant"]
    Jl, bl, Js, bs = p["loadMotorInertia"], p["loadMotorDamping"], p["screwInertia"], p["screwDamping"]
    Nl, lead, eta, ktl = p["beltRatio"], p["screwLead"], p["screwEfficiency"], p["loadMotorTorqueConstant"]
    meq = mr + Na**2 * Ja / rp**2
    beq = br + Na**2 * ba / rp**2
    A = np.array([[-bc / Jc, -Kc / Jc, 0, Kc / (rp * Jc)],
                  [1, 0, 0, 0],
                  [0, Kc / (rp * meq), -beq / meq, -Kc / (rp**2 * meq)],
                  [0, 0, 1, 0]])
    B = np.array([0, 0, Na * kta / (rp * meq), 0])
    D = np.array([[1 / Jc, 0], [0, 0], [0, -1 / meq], [0, 0]])
    k = lead / (2 * math.pi * eta)
    m2 = k * meq + (2 * math.pi / lead) * (Js + Nl**2 * Jl)
    b2 = k * beq + (2 * math.pi / lead) * (bs + Nl**2 * bl)
    As = np.array([[-bc / Jc, -Kc / Jc, 0, Kc / (rp * Jc)],
                   [1, 0, 0, 0],
                   [0, k * Kc / (rp * m2), -b2 / m2, -k * Kc / (rp**2 * m2)],
                   [0, 0, 1, 0]])
    Bs = np.array([[1 / Jc, 0, 0],
                   [0, 0, 0],
                   [0, k * Na * kta / (rp * m2), Nl * ktl / m2],
                   [0, 0, 0]])
    return dict(A=A, B=B, D=D, As=As, Bs=Bs, meq=meq, beq=beq, m2=m2, b2=b2)

