"""The same FMU in a second master, OSP libcosim (FMI 2 only), gives the same results as
the fmpy-driven loop. libcosim runs in a child process (it ends its process on errors)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from eps.fmu import fmu_path
from test_linear_response import grids, rel_err, scripted_run

HERE = Path(__file__).parent


def test_libcosim_matches_fmpy(tmp_path):
    n = 2000
    env = dict(os.environ, PYTHONPATH=str(HERE))
    proc = subprocess.run([sys.executable, str(HERE / "libcosim_run.py"),
                           str(fmu_path("EpsPlant", 2)), str(1_000_000), str(n),
                           str(tmp_path / "cosim.json")],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    cosim = np.array(json.loads((tmp_path / "cosim.json").read_text()))
    assert cosim.shape == (n, 5)
    ours = scripted_run(2, grids()["1ms"])  # rows at t = 0, 1 ms, ..., 2 s
    for i in range(5):
        err = rel_err(cosim[:, i], ours[1:, i])
        assert err <= 1e-12, (i, err)
