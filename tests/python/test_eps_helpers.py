"""The test helpers' own promises (tests/python/eps.py): each FMU file is unzipped once per
process and removed when the process ends, and a Slave hands the FMU's messages to a
given handler in both FMI versions."""

import subprocess
import sys
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

import eps

HERE = Path(__file__).resolve().parent


def test_an_fmu_is_unzipped_once_per_process_and_removed_at_exit():
    code = ("import sys; sys.path.insert(0, %r)\n"
            "from eps import Slave\n"
            "a = Slave('Observer', 2); b = Slave('Observer', 2); c = Slave('Observer', 3)\n"
            "print(a.unzipdir); print(b.unzipdir); print(c.unzipdir)\n"
            "for s in (a, b, c): s.close()\n") % str(HERE)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    a, b, c = p.stdout.split()
    assert a == b != c
    assert not Path(a).exists() and not Path(c).exists()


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
    assert "'proportionalGain'" in got[0][1] and "allowed [0, 1000]" in got[0][1]
