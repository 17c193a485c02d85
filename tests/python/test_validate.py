"""The FMUs pass fmpy's validation, through the API and the command line."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from eps.fmu import fmu_path, models

MODELS = models()



@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_validate_api(model, version):
    problems = validate_fmu(str(fmu_path(model, version)))
    assert problems == []


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_validate_cli(model, version):
    fmpy_cli = Path(sys.executable).with_name("fmpy")
    out = subprocess.run([str(fmpy_cli), "validate", str(fmu_path(model, version))],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "No problems found" in out.stdout


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_simulate_with_validation(model, version):
    """`fmpy simulate` loads the binary (validate only reads the XML)."""
    from fmpy import simulate_fmu

    r = simulate_fmu(str(fmu_path(model, version)), validate=True, stop_time=0.1, step_size=1e-3)
    assert len(r) > 10
    assert r["time"][-1] == pytest.approx(0.1)
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name].astype(float))), name
