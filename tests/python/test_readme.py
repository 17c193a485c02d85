"""The README's fmpy snippet runs as written, and its variable tables match the FMUs."""

import re

from eps import ROOT, signal_table

README = (ROOT / "README.md").read_text()


def test_fmpy_snippet_runs(monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    snippet = [b for b in blocks if "fmpy" in b]
    assert snippet, "no fmpy snippet in README.md"
    monkeypatch.chdir(ROOT)
    for code in snippet:
        exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "rackForce" in out


def test_signal_tables_match_the_model_descriptions():
    for model in ["EpsPlant", "FrontAssembly", "Observer", "LoadController", "Driver", "HardwareAdapter", "Vehicle",
                  "AssistController"]:
        for row in signal_table(model):
            assert row in README, f"README.md lacks or has a stale row: {row}\n" \
                                  f"(regenerate with: .venv/bin/python tests/python/eps.py {model})"


def test_fmus_readme_lists_every_packaged_fmu():
    """fmus/README.md (tracked) names every FMU and system file a build writes there."""
    from eps import ROOT

    text = (ROOT / "fmus" / "README.md").read_text()
    built = sorted(p.relative_to(ROOT / "fmus").as_posix()
                   for pattern in ("fmi*/*.fmu", "*.ssp", "osp/*.ssp", "osp/*/*.xml") for p in (ROOT / "fmus").glob(pattern))
    assert built, "no FMUs: run the packaging first"
    for name in built:
        assert f"`{name}`" in text, f"fmus/README.md does not list {name}"
