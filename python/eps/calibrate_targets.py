"""eps-calibrate's targets file (calibrate.py): its sections and figures, read and checked
with the line of each mistake, and the bounds: a figure's loss (0 when met, within half a
target's tolerance) and whether it is met."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

from eps.cli import did_you_mean



SCENARIOS = ("onCentre", "parking", "cornering")
# the figures each scenario gives, with their units
PARKING_FIGURES = {"driverTorquePeak": "N.m", "columnSpeedAbove5Hz": "share", "assistCurrentPeak": "A",
                   "assistCurrentLimitedShare": "share"}
CORNERING_FIGURES = {"holdsTheRoad": "", "driverTorqueRms": "N.m", "lateralErrorMax": "m",
                     "lateralErrorRms": "m", "weaveRms": "deg"}
# which figures a targets file may bound (the others are reported)
TARGETABLE = {"onCentre": None, "parking": ("driverTorquePeak", "columnSpeedAbove5Hz"),
              "cornering": ("holdsTheRoad", "driverTorqueRms")}
BOUND_KEYS = ("target", "tolerance", "min", "max")
ROAD = {"lateralErrorMax": 0.5, "lateralErrorRms": 0.2}
FAILED = 10.0        # the loss of a target whose scenario failed
LOST = 5.0           # the loss of holdsTheRoad when the car left the road
CORNERING_DRIVER = 3  # the neuromuscular driver



# ---- the targets file --------------------------------------------------------------------

class TargetsError(ValueError):
    pass


def line_of(text: str, section: str, key: str | None = None) -> int | None:
    """The line of `[section]`, or of `key = ` within it (1-based)."""
    current = None
    for i, raw in enumerate(text.splitlines(), 1):
        s = raw.split("#", 1)[0].strip()
        m = re.fullmatch(r"\[\s*([^\]]+?)\s*\]", s)
        if m:
            current = m.group(1).strip().strip('"')
            if key is None and current == section:
                return i
            continue
        if key is not None and current == section and re.match(rf'"?{re.escape(key)}"?\s*=', s):
            return i
    return None


def onCentre_figures() -> dict:
    from eps import on_centre

    return on_centre.FIGURES


def read_targets(path: Path) -> dict:
    """{scenario: {"settings": {...}, "targets": {figure: bound}}} of a targets file,
    refusing unknown sections, figures and bounds and inconsistent bounds, with the line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise TargetsError(f"targets file {path}: {e.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise TargetsError(f"{path}: not TOML: {e}") from None

    def fail(section, key, what):
        line = line_of(text, section, key) or line_of(text, section)
        raise TargetsError(f"{path}:{line if line else '?'}: {what}")

    out = {}
    for section, body in data.items():
        if section not in SCENARIOS:
            fail(section, None, f"unknown section [{section}]: allowed {', '.join(f'[{s}]' for s in SCENARIOS)}")
        if not isinstance(body, dict):
            fail(section, None, f"'{section}' must be a section ([{section}]) of figures")
        figures = list(onCentre_figures()) if section == "onCentre" else list(TARGETABLE[section])
        settings, targets = {}, {}
        for key, value in body.items():
            where = f"[{section}] {key}"
            if section == "onCentre" and key == "speed":
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not 18 <= value <= 216:
                    fail(section, key, f"{where} = {value!r}: expected a speed in km/h, 18 to 216")
                settings["speed"] = float(value)
                continue
            if key not in figures:
                hint = did_you_mean(key, figures)
                extra = ", speed" if section == "onCentre" else ""
                fail(section, key, f"{where}: unknown figure{hint}; allowed {', '.join(figures)}{extra}")
            if key == "holdsTheRoad":
                if value is not True:
                    fail(section, key, f"{where} = {value!r}: expected true (leave it out to not ask for it)")
                targets[key] = {"holds": True}
                continue
            if not isinstance(value, dict):
                fail(section, key, f"{where} = {value!r}: expected {{ target = T, tolerance = R }}, "
                                   f"{{ min = A }}, {{ max = B }} or {{ min = A, max = B }}")
            unknown = [k for k in value if k not in BOUND_KEYS]
            if unknown:
                fail(section, key, f"{where}: unknown bound '{unknown[0]}': allowed {', '.join(BOUND_KEYS)}")
            for k, v in value.items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    fail(section, key, f"{where}: {k} = {v!r}: expected a number")
            b = {k: float(v) for k, v in value.items()}
            if "target" in b or "tolerance" in b:
                if "min" in b or "max" in b:
                    fail(section, key, f"{where}: a target with tolerance, or min/max, not both")
                if "target" not in b or "tolerance" not in b:
                    fail(section, key, f"{where}: target and tolerance go together")
                if b["target"] == 0 or not 0 < b["tolerance"] < 1:
                    fail(section, key, f"{where}: expected a non-zero target and a relative tolerance in (0, 1)")
            elif not b:
                fail(section, key, f"{where}: no bound")
            elif "min" in b and "max" in b and b["min"] > b["max"]:
                fail(section, key, f"{where}: min = {b['min']:g} is above max = {b['max']:g}")
            targets[key] = b
        if not targets:
            fail(section, None, f"[{section}] asks for no figure")
        out[section] = {"settings": settings, "targets": targets}
    if not out:
        raise TargetsError(f"{path}: no targets: expected sections {', '.join(f'[{s}]' for s in SCENARIOS)}")
    return out


def describe(bound: dict) -> str:
    if "holds" in bound:
        return "holds"
    if "target" in bound:
        return f"{bound['target']:g} ± {100 * bound['tolerance']:g} %"
    if "min" in bound and "max" in bound:
        return f"in [{bound['min']:g}, {bound['max']:g}]"
    return f"≥ {bound['min']:g}" if "min" in bound else f"≤ {bound['max']:g}"


def loss_of(bound: dict, value) -> float:
    """0 when the figure meets its bound (a target: within half its tolerance), growing
    with the distance, relative to the bound."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return FAILED
    if "holds" in bound:
        return 0.0 if value else LOST
    if "target" in bound:
        d = abs(value / bound["target"] - 1.0)
        return max(0.0, d - bound["tolerance"] / 2) / bound["tolerance"]
    loss = 0.0
    if "min" in bound:
        loss += max(0.0, bound["min"] - value) / max(abs(bound["min"]), 1e-9)
    if "max" in bound:
        loss += max(0.0, value - bound["max"]) / max(abs(bound["max"]), 1e-9)
    return loss


def meets(bound: dict, value) -> bool:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return False
    if "holds" in bound:
        return bool(value)
    if "target" in bound:
        return abs(value / bound["target"] - 1.0) <= bound["tolerance"]
    return bound.get("min", -math.inf) <= value <= bound.get("max", math.inf)
