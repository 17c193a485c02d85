"""The native C-ABI master of `benches/rig.rs` runs Case 1 with the same numbers as the
fmpy master (`parking.run`), value for value, in FMI 2 and FMI 3, with the simulated
adapter and with ideal sensors."""

import subprocess

import numpy as np
import pytest

from eps import parking
from eps import ROOT


@pytest.mark.parametrize("adapter", ["simulated", "none"])
@pytest.mark.parametrize("version", [2, 3])
def test_native_master_gives_the_fmpy_numbers(tmp_path, version, adapter):
    csv = tmp_path / "native.csv"
    stop = 24.0
    # built as `cargo test --release` builds the tests (the library as they have it already),
    # not in the benchmark's LTO profile: the numbers do not depend on it, the timing does
    p = subprocess.run(["cargo", "test", "--release", "--quiet", "--bench", "rig", "--", "--fmi", str(version),
                        "--adapter", adapter, "--stop", str(stop), "--repeats", "1", "--csv", str(csv)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    print(p.stdout.strip().splitlines()[0])
    native = np.genfromtxt(csv, delimiter=",", names=True)
    r, _ = parking.run("nominal", version, stop=stop, adapter=adapter)
    assert len(native) == len(r["time"])
    for name in native.dtype.names:
        assert np.array_equal(native[name], r[name]), name
