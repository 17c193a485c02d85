"""The scenario layer is the installed `eps` package (pyproject.toml, python/eps): its
commands are in the venv, it imports from anywhere without a path of ours, and neither it
nor the tests change the import path."""

import ast
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from eps.fmu import ROOT

SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
BIN = Path(sys.executable).parent


def test_the_package_is_the_checkouts_and_imports_from_elsewhere(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([sys.executable, "-c", "import eps, eps.parking, eps.montecarlo; print(eps.ROOT)"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, check=True).stdout.strip()
    assert Path(out) == ROOT


@pytest.mark.parametrize("command", sorted(SCRIPTS))
def test_every_command_is_installed_and_answers_help(command):
    exe = BIN / command
    assert exe.exists(), f"{exe} is missing: scripts/setup.sh installs the package"
    p = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=120, cwd="/")
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.startswith(f"usage: {command}"), p.stdout[:200]


def test_a_command_exits_with_the_scenarios_error():
    p = subprocess.run([str(BIN / "eps-parking"), "--variant", "nope"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "invalid choice: 'nope'" in p.stderr, p.stderr


def sys_path_edits(path: Path) -> list[str]:
    """The lines of a Python file that change sys.path: an assignment to it or to an item
    or slice of it, or a call of one of its list methods."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        targets = []
        if isinstance(node, (ast.Assign, ast.AugAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in (
                "insert", "append", "extend", "remove", "pop", "clear"):
            targets = [node.func.value]
        for t in targets:
            t = t.value if isinstance(t, ast.Subscript) else t
            if ast.unparse(t) == "sys.path":
                found.append(node.lineno)
    return [f"{path.relative_to(ROOT)}:{n}" for n in sorted(found)]


def test_no_file_of_the_python_layer_edits_sys_path(tmp_path):
    files = sorted([*(ROOT / "python").rglob("*.py"), *(ROOT / "tests").rglob("*.py")])
    assert len(files) > 40
    assert [e for f in files for e in sys_path_edits(f)] == []
    # the check sees each way of editing it
    probe = ROOT / "target" / "sys_path_probe.py"
    probe.parent.mkdir(exist_ok=True)
    probe.write_text("import sys\nsys.path.insert(0, 'a')\nsys.path[:0] = ['b']\nsys.path += ['c']\n"
                     "sys.path = []\nx = sys.path[0]\n")
    try:
        assert sys_path_edits(probe) == [f"target/sys_path_probe.py:{n}" for n in (2, 3, 4, 5)]
    finally:
        probe.unlink()
