"""The scenario scripts run and reproduce their analytic checks."""

import importlib

import pytest


def load(name):
    return importlib.import_module(f"eps.{name}")


@pytest.mark.parametrize("version", [2, 3])
def test_eps_step_response_reaches_the_static_balance(tmp_path, version, capsys):
    mod = load("eps_step_response")
    worst = mod.main(["--out", str(tmp_path), "--fmi", str(version)])
    # at rest: Tcc = Td, Fr = Td/rp = Kr ur, thetac = ur/rp + Td/Kc (independent of the FMU)
    assert worst < 1e-4
    assert (tmp_path / "eps_step_response.csv").stat().st_size > 100_000
    assert (tmp_path / "eps_step_response.png").stat().st_size > 10_000
    assert "rackForce" in capsys.readouterr().out


def test_front_assembly_sweep_writes_its_plots(tmp_path, capsys):
    mod = load("front_assembly_sweep")
    kin, park = mod.main(["--out", str(tmp_path)])
    for name in ["front_assembly_kinematics.png", "front_assembly_parking_loop.png",
                 "front_assembly_kinematics.csv", "front_assembly_parking.csv"]:
        assert (tmp_path / name).stat().st_size > 5_000, name
    assert len(kin) == 321 and len(park) == 20_001
    assert "half width" in capsys.readouterr().out
