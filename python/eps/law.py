"""An assistance law as files: `assist.toml`, an `[assistController]` table of the
AssistController's parameters (name = value), its `boostTable` a CSV file named relative
to the TOML file (or absolute), in the AssistController's table format (its README): a
line `label, speeds...` (m/s), then rows `inputTorque, assist at each speed` (N·m).

eps-calibrate writes one; `--assist-file FILE` puts it into eps-on-centre,
eps-assisted-parking, eps-assisted-cornering, eps-parking, eps-cornering and
eps-montecarlo."""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
import tomllib
from pathlib import Path

from eps.cli import LAW, did_you_mean, group

SECTION = "assistController"
MODEL = "AssistController"
SHIPPED_TABLE = Path(__file__).resolve().parents[2] / "resources" / "assist" / "boost_curve.csv"


class LawError(ValueError):
    """A law file that cannot be used, with the file and what is wrong."""


def read_table(path: Path) -> tuple[list[float], list[float], list[list[float]]]:
    """(speeds, input torques, rows of assist at each speed) of a boost table; as the
    AssistController reads it, text after a # is a comment and empty lines are skipped."""
    lines = [ln.split("#", 1)[0] for ln in Path(path).read_text().splitlines()]
    lines = [ln for ln in lines if ln.strip()]
    if len(lines) < 2:
        raise LawError(f"boost table {path}: expected a header line and at least one row")
    speeds = [float(x) for x in lines[0].split(",")[1:]]
    torques, rows = [], []
    for ln in lines[1:]:
        cells = [float(x) for x in ln.split(",")]
        torques.append(cells[0])
        rows.append(cells[1:])
    return speeds, torques, rows


def table_text(speeds, torques, rows, comment: str = "") -> str:
    """A boost table's CSV; numbers written exactly (repr)."""
    head = "".join(f"# {c}\n" for c in comment.splitlines())
    out = [head + "torque \\ speed [m/s], " + ", ".join(repr(float(u)) for u in speeds)]
    for t, row in zip(torques, rows):
        out.append(", ".join(repr(float(x)) for x in (t, *row)))
    return "\n".join(out) + "\n"


def stored_table(text: str, folder: Path | None = None) -> Path:
    """A boost table's text as a file named by its content, in `folder` (default a shared
    folder of the temporary directory): absolute, as the FMU needs it, and written once
    (atomically: runs in parallel may write the same table)."""
    folder = Path(folder) if folder else Path(tempfile.gettempdir()) / "eps-boost-tables"
    folder.mkdir(parents=True, exist_ok=True)
    path = (folder / f"boost_{hashlib.sha256(text.encode()).hexdigest()[:16]}.csv").resolve()
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


def declarations(version: int = 2) -> dict:
    """The AssistController's parameters as its FMU declares them (fmpy's variables)."""
    from eps.fmu import fmu_path, unzipped

    return {v.name: v for v in unzipped(fmu_path(MODEL, version))[0].modelVariables
            if v.causality == "parameter"}


def check(params: dict, where: str, version: int = 2) -> None:
    """Refuses a parameter the AssistController does not have, a value of the wrong kind or
    out of its declared range, naming it and what is allowed."""
    decl = declarations(version)
    for name, value in params.items():
        v = decl.get(name)
        if v is None:
            raise LawError(f"{where}: '{name}' is not a parameter of the AssistController{did_you_mean(name, decl)}; "
                           f"allowed {', '.join(sorted(decl))}")
        if v.type == "String":
            if not isinstance(value, str):
                raise LawError(f"{where}: {name} = {value!r}: expected a file name (a string)")
        elif v.type == "Boolean":
            if not isinstance(value, bool):
                raise LawError(f"{where}: {name} = {value!r}: expected true or false")
        else:
            integer = v.type in ("Integer", "Int32", "Enumeration")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or (integer and not isinstance(value, int)):
                raise LawError(f"{where}: {name} = {value!r}: expected {'an integer' if integer else 'a number'}")
            lo = float(v.min) if v.min is not None else -math.inf
            hi = float(v.max) if v.max is not None else math.inf
            if not (math.isfinite(value) and lo <= value <= hi):
                raise LawError(f"{where}: {name} = {value!r} is out of range: allowed [{lo:g}, {hi:g}]")


def load(path, version: int = 2) -> dict:
    """The AssistController's parameters of a law file, its boostTable made absolute;
    refuses a missing file, a file without the table, unknown names and bad values."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise LawError(f"assist file {path}: no such file") from None
    except tomllib.TOMLDecodeError as e:
        raise LawError(f"assist file {path}: not TOML: {e}") from None
    other = sorted(set(data) - {SECTION})
    if other:
        raise LawError(f"assist file {path}: unknown table or key {', '.join(other)} (allowed [{SECTION}])")
    params = data.get(SECTION)
    if not isinstance(params, dict):
        raise LawError(f"assist file {path}: no [{SECTION}] table")
    check(params, f"assist file {path}", version)
    params = dict(params)
    if "boostTable" in params:
        table = Path(params["boostTable"])
        table = table if table.is_absolute() else (path.parent / table)
        if not table.is_file():
            raise LawError(f"assist file {path}: boostTable {params['boostTable']!r}: no such file ({table})")
        params["boostTable"] = str(table.resolve())
    return params


def write(path, params: dict, comment: str = "") -> Path:
    """Writes a law file: `params` as the [assistController] table (a boostTable as given:
    relative to the file, or absolute)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        return repr(v)

    lines = [f"# {c}" for c in comment.splitlines()] + [f"[{SECTION}]"]
    lines += [f"{k} = {value(v)}" for k, v in params.items()]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def portable(params: dict) -> dict:
    """The law with its boost table's text in place of the file name (a study's settings
    travel to workers on other machines): {"parameters": ..., "boostTable": text or None}."""
    p = dict(params)
    table = p.pop("boostTable", None)
    return {"parameters": p, "boostTable": Path(table).read_text() if table else None}


def unpacked(law: dict) -> dict:
    """portable()'s inverse: the parameters, the table written where this machine keeps
    boost tables."""
    p = dict(law["parameters"])
    if law.get("boostTable") is not None:
        p["boostTable"] = str(stored_table(law["boostTable"]))
    return p


def add_option(ap) -> None:
    """The scenario commands' `--assist-file FILE`."""
    group(ap, LAW).add_argument("--assist-file", type=Path, default=None, metavar="FILE",
                    help="an assistance law as eps-calibrate writes it (assist.toml: the AssistController's "
                         "parameters, its boostTable beside it); docs/calibration.md")


def from_args(ap, args, version: int = 2) -> dict | None:
    """The law of --assist-file (its parameters, the table's path absolute), or None; a
    file that cannot be used ends the command with its message."""
    if args.assist_file is None:
        return None
    try:
        return load(args.assist_file, version)
    except LawError as e:
        ap.error(str(e))
