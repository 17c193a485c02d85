"""Eigenvalues of eq (20) (Remark 4.2) and eq (24) (DOMAIN.md §1.5) computed from the
parameter values the FMU exposes."""

import numpy as np
import pytest

from eps.fmu import Slave

from eps.linear_plant import matrices, read_parameters


def check(M, expected):
    """Each expected eigenvalue matches one computed eigenvalue to 4 significant digits
    (relative 1e-4); the structural zero eigenvalue to 1e-9."""
    got = list(np.linalg.eigvals(M))
    for want in expected:
        i = int(np.argmin([abs(g - want) for g in got]))
        g = got.pop(i)
        if want == 0:
            assert abs(g) < 1e-9, (g, want)
        else:
            assert abs(g - want) <= 1e-4 * abs(want), (g, want)
    assert not got


@pytest.mark.parametrize("version", [2, 3])
def test_eigenvalues_default_parameters(version):
    s = Slave("EpsPlant", version)
    try:
        s.init()
        p = read_parameters(s)
        calculated = dict(zip(["loadForceGain", "rackEquivalentMass", "rackEquivalentDamping"],
                              s.get("loadForceGain", "rackEquivalentMass", "rackEquivalentDamping")))
    finally:
        s.close()
    m = matrices(p)
    check(m["A"], [-4.3008 - 75.9311j, -4.3008 + 75.9311j, -7.8013, 0])
    check(m["As"], [-4.361 - 71.068j, -4.361 + 71.068j, -7.3385, 0])
    assert calculated["rackEquivalentMass"] == pytest.approx(m["meq"], rel=1e-12)
    assert calculated["rackEquivalentDamping"] == pytest.approx(m["beq"], rel=1e-12)
    # DOMAIN.md §1.5: quasi-static gain K_F = 2 pi eta Nl kt,l / p = 2714 N/A, with the
    # sign of §1.1 (a positive current pushes the rack towards +ur: negative rack force)
    assert calculated["loadForceGain"] == pytest.approx(-2714.3, rel=1e-4)
    # meq, beq of set A (DOMAIN.md §1.4); m'eq, b'eq of §1.5 (corrected Appendix formulas)
    assert m["meq"] == pytest.approx(2298.36, rel=1e-5)
    assert m["beq"] == pytest.approx(16957.0, rel=1e-5)
    assert m["m2"] == pytest.approx(3.9172, rel=1e-4)
    assert m["b2"] == pytest.approx(27.560, rel=1e-4)
