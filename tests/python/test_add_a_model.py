"""Adding a model takes its own folder and one line of the `models!` list
(docs/architecture.md, "Adding a model"). A throw-away model is added that way to a copy
of this checkout; the copy is packaged, its page's table written, and then the git status
of the copy says which files the route touched. The new FMU is checked there as every
model is (fmpy's validation and simulation, its page's table, its FMU state), its
checked-in descriptions against the FMUs', and its step against the analytic solution of
its equation."""

import math
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from eps.fmu import ROOT

MODULE = "throwaway"
NAME = "Throwaway"
LINE = f"    {MODULE}::{NAME},\n"

# a first-order lag y' = (gain·u − y)/timeConstant, stepped exactly
MODEL = r'''//! `Throwaway`: the model tests/python/test_add_a_model.py adds to a copy of the checkout,
//! a first-order lag `y' = (gain·u − y)/timeConstant`, stepped exactly.

use super::contract::units::*;
use super::contract::{Config, Log, Model, ModelType, StateReader, StepError, Var};

const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    U = Var::input("u", 0.0, "Input u"),
    Y = Var::output("y", "The lag's output y").depends_on(NONE),
    Gain = Var::parameter("gain", 2.0, "Static gain").range(-10.0, 10.0),
    TimeConstant = Var::parameter("timeConstant", 0.1, "Time constant").unit(&S).range(1e-3, 10.0),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "Throwaway",
    description: "A first-order lag (the throw-away model of the architecture test)",
    variables: VARIABLES,
    default_experiment: (0.0, 1.0, 1e-3),
    documentation: "<p>y' = (gain·u − y)/timeConstant.</p>",
    defaults_need_resources: false,
    resources: &[],
};

pub struct Throwaway {
    gain: f64,
    time_constant: f64,
    y: f64,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<Throwaway, String> {
    Ok(Throwaway {
        gain: cfg.values[Vr::Gain as usize],
        time_constant: cfg.values[Vr::TimeConstant as usize],
        y: 0.0,
    })
}

impl Model for Throwaway {
    fn step(&mut self, v: &mut [f64], _t: f64, h: f64, _log: &mut dyn Log) -> Result<(), StepError> {
        let target = self.gain * v[Vr::U as usize];
        self.y = target + (self.y - target) * (-h / self.time_constant).exp();
        v[Vr::Y as usize] = self.y;
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        v[Vr::Y as usize] = self.y;
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.push(self.y);
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        self.y = saved.value()?;
        Ok(())
    }
}
'''

PAGE = """# Throwaway

A first-order lag, y' = (gain·u − y)/timeConstant: the model that
`tests/python/test_add_a_model.py` adds to a copy of the checkout.

| name | causality | type | unit | start | range | description |
|---|---|---|---|---|---|---|
"""


def run(cmd, cwd, env=None, timeout=900):
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"{' '.join(map(str, cmd))}:\n{(p.stdout + p.stderr)[-4000:]}"
    return p.stdout


# the copy and its build, in one place from run to run (so that its build is incremental)
WORK = ROOT / "target" / "add_a_model"


@pytest.fixture(scope="module")
def copy():
    """A copy of the checkout's tracked files (as they are in the working tree), committed
    in a repository of its own, with the model added by the documented route."""
    dst = WORK / "checkout"
    if dst.exists():
        shutil.rmtree(dst)
    tracked = run(["git", "ls-files", "-z"], ROOT).split("\0")
    for rel in filter(None, tracked):
        src = ROOT / rel
        if src.is_file():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)
    git = ["git", "-c", "user.name=test", "-c", "user.email=test@localhost", "-c", "commit.gpgsign=false"]
    run([*git, "init", "-q"], dst)
    run([*git, "add", "-A"], dst)
    run([*git, "commit", "-q", "-m", "the checkout"], dst)

    # the route: the model's folder, with its module and page ...
    folder = dst / "src" / "models" / MODULE
    folder.mkdir()
    (folder / "mod.rs").write_text(MODEL)
    (folder / "README.md").write_text(PAGE)
    # ... one line in the list ...
    registry = dst / "src" / "models" / "mod.rs"
    text = registry.read_text()
    head, list_start, rest = text.partition("models! {\n")
    assert list_start, "no `models! {` list in src/models/mod.rs"
    registry.write_text(head + list_start + LINE + rest)
    # ... the packaging (its fast form: a debug build with the host's toolchain), which
    # writes the FMUs and the model's descriptions into its folder, and the page's table
    env = {**os.environ, "CARGO_TARGET_DIR": str(WORK / "target"), "EPS_TOOLCHAIN": "host",
           "PYTHONPATH": str(dst / "python")}
    run(["cargo", "run", "-q", "--bin", "package", "--", "--debug", "--host-toolchain"], dst, env)
    run([str(Path(sys.executable).with_name("eps-block-page")), NAME], dst, env)
    return dst, env


def test_the_route_touches_the_models_folder_and_one_line_of_the_list(copy):
    dst, _ = copy
    status = run(["git", "status", "--porcelain", "--untracked-files=all"], dst).splitlines()
    touched = sorted(line[3:] for line in status)
    folder = f"src/models/{MODULE}/"
    assert touched == ["src/models/mod.rs", *sorted(folder + f for f in (
        "README.md", "mod.rs", "modelDescription-fmi2.xml", "modelDescription-fmi3.xml"))], touched
    diff = run(["git", "diff", "-U0", "--", "src/models/mod.rs"], dst)
    changed = [line for line in diff.splitlines() if re.match(r"[+-](?![+-])", line)]
    assert changed == ["+" + LINE.rstrip("\n")], diff
    # the packaging filled the page's table from the new FMU
    assert "| `timeConstant` | parameter | Real | s | 0.1 | [0.001, 10] | Time constant |" in (
        dst / folder / "README.md").read_text()


def test_the_checks_of_every_model_pass_for_the_new_one(copy):
    dst, env = copy
    # the tests that loop over the models, which find them by their folders' descriptions
    out = run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-k", NAME,
               "tests/python/test_validate.py", "tests/python/test_readme.py", "tests/python/test_fmu_state.py"],
              dst, env)
    passed = int(re.search(r"(\d+) passed", out).group(1))
    assert passed >= 10 and "failed" not in out, out[-2000:]
    # the checked-in descriptions in the folder are the FMUs'
    for v in (2, 3):
        with zipfile.ZipFile(dst / "fmus" / f"fmi{v}" / f"{NAME}.fmu") as z:
            assert z.read("modelDescription.xml") == (
                dst / "src" / "models" / MODULE / f"modelDescription-fmi{v}.xml").read_bytes()


@pytest.mark.parametrize("version", [2, 3])
def test_the_new_fmu_steps_its_equation(copy, version):
    """y(t) = gain·u·(1 − exp(−t/timeConstant)) for a step of u at 0, here gain 3, u 0.5."""
    from fmpy import simulate_fmu

    dst, _ = copy
    r = simulate_fmu(str(dst / "fmus" / f"fmi{version}" / f"{NAME}.fmu"), stop_time=0.5, step_size=1e-3,
                     start_values={"gain": 3.0, "u": 0.5, "timeConstant": 0.2}, output=["y"])
    t, y = r["time"], r["y"]
    assert len(t) == 501
    worst = max(abs(yi - 1.5 * (1 - math.exp(-ti / 0.2))) for ti, yi in zip(t, y))
    assert worst < 1e-12, worst
