"""`eps-block-page MODEL...`: the variable table of a model's page (the README.md of its
folder) rewritten from its FMU's description."""

from __future__ import annotations

from pathlib import Path

from eps.cli import parser
from eps.fmu import fmu_path, model_folders, models

def signal_table(model: str) -> list[str]:
    """The variable table of one FMU's page (block_page, from its FMI 2 model description), one
    markdown row per variable. An enumeration (Integer with a declared type in FMI 2, an
    Enumeration in FMI 3) lists its items from the FMI 3 description."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path(model, 2)))
    md3 = read_model_description(str(fmu_path(model, 3)))
    items = {t.name: t.items for t in md3.typeDefinitions if t.type == "Enumeration"}
    rows = ["| name | causality | type | unit | start | range | description |",
            "|---|---|---|---|---|---|---|"]
    for v in md.modelVariables:
        if v.causality == "independent":
            continue
        rng = f"[{v.min}, {v.max}]" if v.min is not None else ""
        start = v.start if v.start is not None else ""
        ty, text = v.type, v.description
        if v.declaredType is not None:
            ty = f"{v.type} {v.declaredType.name}"
            if v.declaredType.name in items:
                listed = ", ".join(f"{i.value} = {i.name}" for i in items[v.declaredType.name])
                text = f"{text} ({listed})"
        rows.append(f"| `{v.name}` | {v.causality} | {ty} | {v.unit or ''} | {start} | {rng} | {text} |")
    return rows


def block_page(model: str) -> Path:
    """A model's page: the README.md of its folder."""
    return model_folders()[model] / "README.md"


def update_block_page(model: str) -> None:
    """Rewrites the variable table of `model` on its page (the table whose header is
    signal_table's)."""
    page = block_page(model)
    lines = page.read_text().split("\n")
    start = next(i for i, line in enumerate(lines) if line.startswith("| name | causality |"))
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    lines[start:end] = signal_table(model)
    page.write_text("\n".join(lines))


def main(argv=None):
    """`eps-block-page MODEL...`: rewrites the variable tables of the models' pages from
    their FMUs' descriptions."""

    ap = parser(main.__doc__)
    ap.add_argument("model", nargs="+", choices=models())
    for model in ap.parse_args(argv).model:
        update_block_page(model)

