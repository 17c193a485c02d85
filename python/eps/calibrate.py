"""Calibrates the AssistController to a steering-feel target: the boost curve, the lead
filter and the damping that give the on-centre, parking and cornering figures a targets
file asks for, with the driver in the loop, and optionally robust over the plant.

The targets file (TOML) has up to three sections, each a scenario:

* `[onCentre]`: the ISO 13674-1 weave of on_centre.py (0.2 Hz, 2 m/s² peak, direct rack
  load), at `speed` km/h (default 100); any figure it writes (torqueGradientAtOne,
  torqueGradientAtZero, torqueAtZero, angleHysteresis, steeringSensitivity, ...);
* `[parking]`: Case 1 with the law on the torque sensor: `driverTorquePeak` [N·m], the
  driver's peak torque after the 0.5 s start-up (the assist's fade-in), and `columnSpeedAbove5Hz`, the share of the column
  speed's variance above 5 Hz (assisted_parking.py's stability figure);
* `[cornering]`: Case 2 with the neuromuscular driver and the law: `holdsTheRoad = true`
  (the track completed, |e_y| ≤ 0.5 m max and ≤ 0.2 m rms after 3 s) and `driverTorqueRms`.

A figure's bound is `{ target = T, tolerance = R }` (relative), `{ min = A }`, `{ max = B }`
or `{ min = A, max = B }`.

What is tuned (KNOBS): the shipped boost table's columns scaled by a factor that varies
with the speed, 2^(a0, a1, a2) at 0, 15 and 35 m/s, linear in the exponent between them
(so the table keeps its rows from 0 and its columns non-decreasing); the damping gain;
the lead filter's zero and its pole as a ratio to the zero. Their ranges lie within the
ones the AssistController declares.

The search is scipy's differential evolution: bounded, derivative-free, indifferent to
the steps of a pass/fail figure and to failed runs (they cost a penalty), and it asks for
a whole population at a time, which runs in parallel on the Monte Carlo's Dask cluster
(threads of this process, each with its compiled master). It is seeded (`--seed`) and
every evaluation is a row of DIR/evaluations.csv, so a second call with the same --out
replays the rows it has and continues: it ends where an uninterrupted call ends. The
search stops after the generation in which a law first meets every target (every target
within half its tolerance), or when the budget of law evaluations is spent. Of the laws
meeting every target, the one least changed from the shipped law (each knob measured in
its range) is then brought back toward the shipped law, beyond the budget: the knobs the
targets do not need are reset to the shipped values (each alone, then together, in rounds), and the
rest moved along the line to the shipped law as far as the targets allow (two passes of
seven laws). The result changes the shipped law no more than the targets ask.

Written into --out: boost_curve.csv, assist.toml (the law; `--assist-file` of the scenario
commands reads it), report.json, report.md (before and after, the on-centre loops
overlaid in on_centre_loops.png), evaluations.csv, settings.json. With `--robust N
--spread S` the final law also runs over N plant draws (the Monte Carlo's seven plant
parameters within ±S), and the report gives each target figure's 5-95 % band and whether
the target holds across it; `--robust-objective worst` calibrates for the worst draw.
Targets that cannot all be met end with the best law found, how far each target is from
it and what holds it back, and exit status 1.

    eps-calibrate --targets FILE.toml --out DIR [--workers N] [--budget EVALUATIONS]
        [--seed K] [--robust DRAWS --spread S] [--robust-objective nominal|worst] [--fmi 2|3]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
import time
import tomllib
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from eps import law as lawfile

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


@dataclass(frozen=True)
class Knob:
    name: str
    low: float
    high: float
    what: str


KNOBS = [
    Knob("boostExponentParking", -3.0, 3.0, "log2 of the boost table's factor at 0 m/s"),
    Knob("boostExponentMid", -3.0, 3.0, "log2 of the boost table's factor at 15 m/s"),
    Knob("boostExponentHigh", -3.0, 3.0, "log2 of the boost table's factor at 35 m/s"),
    Knob("dampingGain", 0.0, 0.5, "the damping gain Kd [N·m·s/rad]"),
    Knob("leadZeroFrequency", 2.0, 40.0, "the lead filter's zero [Hz]"),
    Knob("leadPoleRatio", 1.5, 8.0, "the lead filter's pole over its zero (pole < 320 Hz < Nyquist)"),
]
KNOT_SPEEDS = (0.0, 15.0, 35.0)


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
                import difflib

                near = difflib.get_close_matches(key, figures, n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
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


# ---- the law a point stands for ----------------------------------------------------------

def shipped_point(version: int = 2) -> list[float]:
    from eps.fmu import start_values

    s = start_values(lawfile.MODEL, version)
    return [0.0, 0.0, 0.0, s["dampingGain"], s["leadZeroFrequency"],
            s["leadPoleFrequency"] / s["leadZeroFrequency"]]


def boost_table(x) -> str:
    """The shipped table, each speed's column scaled by 2^a(u), a linear in u between the
    knots (held beyond them)."""
    speeds, torques, rows = lawfile.read_table(lawfile.SHIPPED_TABLE)
    factors = 2.0 ** np.interp(speeds, KNOT_SPEEDS, [float(v) for v in x[:3]])
    scaled = [[float(a * f) for a, f in zip(row, factors)] for row in rows]
    return lawfile.table_text(speeds, torques, scaled, comment=(
        "A boost curve of eps-calibrate: the shipped table's columns scaled by "
        + ", ".join(f"{f:.4g} at {u:g} m/s" for u, f in zip(speeds, factors))))


def law_of(x) -> dict:
    """{"parameters", "boostTable" text} of a point (law.portable's form)."""
    return {"parameters": {"compensationFilter": True, "dampingGain": float(x[3]),
                           "leadZeroFrequency": float(x[4]), "leadPoleFrequency": float(x[4] * x[5])},
            "boostTable": boost_table(x)}


# ---- one evaluation ----------------------------------------------------------------------

def quiet(status, message):
    pass


def run_scenarios(task: dict, series: bool = False) -> dict:
    """The figures of the law in each scenario of the task ({name: value}, NaN when the
    scenario failed, with `<scenario>Failure` its reason); with `series`, the on-centre run's
    series too (under "onCentreSeries")."""
    from eps import cornering, on_centre, parking
    from eps.assisted_parking import AFTER, high_frequency_share
    from eps.system import Diverged

    params = lawfile.unpacked(task["law"])
    plant = {"plant": dict(task["plant"])} if task.get("plant") else None
    version, master = task["fmi"], task.get("master", "native")
    out: dict = {}
    for scenario in task["scenarios"]:
        try:
            if scenario == "onCentre":
                speed = task.get("speed", 100.0) / 3.6
                r, f, _, _ = on_centre.measure(version, assist=params, params=plant, log=quiet, master=master,
                                               speed=speed)
                out.update(f)
                if series:
                    out["onCentreSeries"] = r
            elif scenario == "parking":
                r, _ = parking.run("nominal", version, assist=params, params=plant, log=quiet, master=master)
                td, ia = r["driverTorque"], r["assistCurrent"]
                limit = params.get("currentLimit", 30.0)
                # after the start-up the parking summaries skip (the assist's fade-in)
                late = r["time"] >= AFTER
                out.update(driverTorquePeak=float(np.max(np.abs(td[late]))),
                           columnSpeedAbove5Hz=high_frequency_share(r["steeringWheelSpeed"][late]),
                           assistCurrentPeak=float(np.max(np.abs(ia))),
                           assistCurrentLimitedShare=float(np.mean(np.abs(ia) >= 0.99 * limit)))
            else:
                try:
                    r, _ = cornering.run("nominal", version, driver={"driverMode": CORNERING_DRIVER},
                                         assist=params, params=plant, limits={"lateralError": 1.5}, log=quiet,
                                         master=master)
                except Diverged as d:
                    out.update(holdsTheRoad=False, cornering_lost=str(d),
                               **{k: math.nan for k in CORNERING_FIGURES if k != "holdsTheRoad"})
                    continue
                f = cornering.driving_figures(r)
                out.update({k: f[k] for k in ("driverTorqueRms", "lateralErrorMax", "lateralErrorRms", "weaveRms")})
                out["holdsTheRoad"] = bool(f["completed"] and all(f[k] <= v for k, v in ROAD.items()))
        except Exception as x:  # noqa: BLE001 - a failed scenario is a figure of the law too
            out[f"{scenario}Failure"] = f"{type(x).__name__}: {x}"
    return out


def figure_names(scenario: str) -> list[str]:
    if scenario == "onCentre":
        return list(onCentre_figures())
    return list(PARKING_FIGURES if scenario == "parking" else CORNERING_FIGURES)


def evaluate(task: dict) -> dict:
    """One law (and plant draw) to its row; never raises."""
    wall = time.perf_counter()
    try:
        f = run_scenarios(task)
    except Exception as x:  # noqa: BLE001
        f = {f"{s}Failure": f"{type(x).__name__}: {x}" for s in task["scenarios"]}
    row = {"evaluation": task["evaluation"], "draw": task["draw"],
           **{k.name: float(v) for k, v in zip(KNOBS, task["x"])}}
    reasons = []
    for s in task["scenarios"]:
        for name in figure_names(s):
            row[name] = f.get(name, math.nan)
        if f"{s}Failure" in f:
            reasons.append(f"{s}: {f[s + 'Failure']}")
        if s == "cornering" and "cornering_lost" in f:
            reasons.append(f"cornering: {f['cornering_lost']}")
    row["loss"] = total_loss(task["targets"], row)
    row["outcome"] = "error" if any(f"{s}Failure" in f for s in task["scenarios"]) else "ok"
    row["reason"] = "; ".join(reasons)
    row["wallTime"] = time.perf_counter() - wall
    return row


def total_loss(targets: dict, figures: dict) -> float:
    return float(sum(loss_of(b, figures.get(name)) for sec in targets.values()
                     for name, b in sec["targets"].items()))


# ---- the evaluations table and the search ------------------------------------------------

def columns(targets: dict) -> list[str]:
    return (["evaluation", "draw", *(k.name for k in KNOBS),
             *(n for s in SCENARIOS if s in targets for n in figure_names(s)),
             "loss", "outcome", "reason", "wallTime"])


def encode(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return v


def decode(k: str, v: str):
    if k in ("outcome", "reason"):
        return v
    if v in ("true", "false"):
        return v == "true"
    if k in ("evaluation", "draw"):
        return int(v)
    return float(v)


def key_of(x, draw: int) -> tuple:
    return (*(repr(float(v)) for v in x), draw)


@dataclass
class Settings:
    """What determines every evaluation (DIR/settings.json: a second call continues only
    with the same)."""
    targets: dict
    fmi: int = 2
    seed: int = 1
    robust: int = 0
    spread: float = 0.1
    objective: str = "nominal"   # or "worst"


class Interrupted(Exception):
    pass


class Evaluator:
    """Evaluates populations of points on the cluster, each (point, draw) once: the rows of
    DIR/evaluations.csv answer again without a run."""

    def __init__(self, settings: Settings, out: Path, client, draws: list[dict], budget: int, progress: bool):
        self.s, self.client, self.draws = settings, client, draws
        self.path = out / "evaluations.csv"
        self.cols = columns(settings.targets)
        self.cache: dict[tuple, dict] = {}
        if self.path.exists() and self.path.stat().st_size:
            text = self.path.read_text()
            if not text.endswith("\n"):
                # a process killed in the middle of a row leaves a part of it: drop that part
                self.path.write_text(text[:text.rfind("\n") + 1])
            with open(self.path, newline="") as f:
                for r in csv.DictReader(f):
                    row = {k: decode(k, v) for k, v in r.items()}
                    self.cache[key_of([row[k.name] for k in KNOBS], row["draw"])] = row
        self.ran = 0             # rows run here
        self.replayed = 0        # rows the table answered
        self.count = 0           # the laws asked for, in the search's order
        self.best: tuple[float, list[float]] | None = None
        self.feasible: list[list[float]] = []   # the points meeting every target
        self.bar = None
        if progress:
            from tqdm import tqdm

            self.bar = tqdm(total=budget * max(1, len(draws)), unit="run", file=sys.stderr, dynamic_ncols=True)

    def drawn(self) -> list[int]:
        return list(range(len(self.draws))) if self.draws else [-1]

    def task(self, x, index: int, draw: int, scenarios=None) -> dict:
        return {"x": [float(v) for v in x], "evaluation": index, "draw": draw, "fmi": self.s.fmi,
                "law": law_of(x), "plant": self.draws[draw] if draw >= 0 else {},
                "scenarios": list(scenarios or self.s.targets),
                "speed": self.s.targets.get("onCentre", {}).get("settings", {}).get("speed", 100.0),
                "targets": self.s.targets}

    def rows(self, tasks: list[dict]) -> list[dict]:
        """The rows of the tasks, from the table or run on the cluster (each new row
        appended as it completes)."""
        from distributed import as_completed

        out = {}
        todo = []
        for t in tasks:
            k = key_of(t["x"], t["draw"])
            if k in self.cache:
                out[k] = self.cache[k]
                self.replayed += 1
                if self.bar:
                    self.bar.update()
            else:
                todo.append(t)
        if todo:
            fresh = not self.path.exists() or self.path.stat().st_size == 0
            with open(self.path, "a", newline="") as f:
                w = csv.DictWriter(f, fieldnames=self.cols, extrasaction="ignore")
                if fresh:
                    w.writeheader()
                futures = [self.client.submit(evaluate, t, pure=False) for t in todo]
                try:
                    # results gathered on the client's loop: a Ctrl-C lands in a queue wait
                    for fut, row in as_completed(futures, with_results=True, raise_errors=False):
                        if fut.status != "finished":
                            raise RuntimeError(f"an evaluation was lost: {row}")
                        w.writerow({k: encode(v) for k, v in row.items()})
                        f.flush()
                        k = key_of([row[kn.name] for kn in KNOBS], row["draw"])
                        self.cache[k] = out[k] = row
                        self.ran += 1
                        if self.bar:
                            self.bar.update()
                finally:
                    self.client.cancel(futures)
        return [out[key_of(t["x"], t["draw"])] for t in tasks]

    def __call__(self, func, points) -> list[float]:
        """differential_evolution's `workers`: the losses of a population."""
        points = [np.asarray(p, dtype=float) for p in points]
        tasks = []
        for p in points:
            self.count += 1
            for d in self.drawn() if self.s.objective == "worst" else [-1]:
                tasks.append(self.task(p, self.count, d))
        rows = self.rows(tasks)
        losses, i = [], 0
        for p in points:
            n = len(self.drawn()) if self.s.objective == "worst" else 1
            loss = max(r["loss"] for r in rows[i:i + n])
            i += n
            losses.append(loss)
            if self.best is None or loss < self.best[0]:
                self.best = (loss, [float(v) for v in p])
            if loss <= 0.0:
                self.feasible.append([float(v) for v in p])
        if self.bar:
            self.bar.set_postfix(best=f"{self.best[0]:.3g}", refresh=False)
        return losses


def search(settings: Settings, evaluator: Evaluator, budget: int, population: int) -> tuple[list[float], float, int]:
    """(best point, its loss, generations) of the seeded differential evolution."""
    from scipy.optimize import differential_evolution

    dims = len(KNOBS)
    per = max(1, math.ceil(population / dims))
    size = per * dims
    generations = max(0, budget // size - 1)

    def stop(intermediate_result):
        return intermediate_result.fun <= 0.0

    res = differential_evolution(
        lambda x: 0.0, [(k.low, k.high) for k in KNOBS], maxiter=generations, popsize=per, tol=0.0, atol=0.0,
        rng=np.random.default_rng(settings.seed), init="latinhypercube", x0=shipped_point(settings.fmi),
        polish=False, updating="deferred", workers=evaluator, callback=stop)
    shipped = shipped_point(settings.fmi)
    if evaluator.feasible:
        # of the laws meeting every target, the one least changed from the shipped law, and
        # then the point nearest the shipped law on the way to it that still meets them
        found, _ = reset(shipped, nearest(evaluator.feasible, shipped), evaluator, 0.0)
        return toward(shipped, found, evaluator), 0.0, int(res.nit)
    # the best law: what it changes that does not help it, back as shipped
    found, loss = reset(shipped, [float(v) for v in res.x], evaluator, float(res.fun))
    return found, loss, int(res.nit)


def reset(shipped: list[float], found: list[float], evaluator, allowed: float) -> tuple[list[float], float]:
    """`found` with the knobs the targets do not need back at the shipped law's values, and
    its loss: a reset is kept if the loss stays at most `allowed` (0: every target still
    met). In rounds: each knob still changed reset alone (in parallel), then all the resets
    kept, together; if that combination loses, the single reset of the lowest loss is taken
    and the next round tries the others."""
    found, loss = list(found), allowed
    while True:
        single = [i for i, (a, b) in enumerate(zip(shipped, found)) if a != b]
        if not single:
            return found, loss
        points = [[shipped[j] if j == i else v for j, v in enumerate(found)] for i in single]
        losses = evaluator(None, points)
        # the lowest loss first (the first of equals)
        kept = sorted(((i, x) for i, x in zip(single, losses) if x <= allowed), key=lambda k: k[1])
        if not kept:
            return found, loss
        if len(kept) == 1:
            return points[single.index(kept[0][0])], kept[0][1]
        both = [shipped[j] if j in {i for i, _ in kept} else v for j, v in enumerate(found)]
        x = evaluator(None, [both])[0]
        if x <= allowed:
            return both, x
        found, loss = points[single.index(kept[0][0])], kept[0][1]
        allowed = loss


REFINE = 7          # points per pass of the refinement toward the shipped law
REFINE_PASSES = 2


def toward(shipped: list[float], found: list[float], evaluator) -> list[float]:
    """The point of the segment from the shipped law (t = 0) to `found` (t = 1, meeting
    every target) with the smallest t found to meet them too: REFINE_PASSES passes of
    REFINE points, each in parallel, each narrowing the interval."""
    a, b = np.array(shipped, dtype=float), np.array(found, dtype=float)
    if np.array_equal(a, b):
        return list(found)
    lo, hi = 0.0, 1.0
    for _ in range(REFINE_PASSES):
        ts = [lo + (hi - lo) * (i + 1) / (REFINE + 1) for i in range(REFINE)]
        losses = evaluator(None, [a + t * (b - a) for t in ts])
        met = [t for t, loss in zip(ts, losses) if loss <= 0.0]
        if met:
            lo = max([lo] + [t for t in ts if t < met[0]])
            hi = met[0]
        else:
            lo = ts[-1]
    return [float(v) for v in a + hi * (b - a)] if hi < 1.0 else list(found)


def nearest(points: list[list[float]], to: list[float]) -> list[float]:
    """The point nearest `to`, each knob measured in its range (the first of equals)."""
    span = np.array([k.high - k.low for k in KNOBS])
    d = [float(np.sum(((np.array(p) - np.array(to)) / span) ** 2)) for p in points]
    return points[int(np.argmin(d))]


# ---- the report --------------------------------------------------------------------------

def point_params(x) -> dict:
    law = law_of(x)
    return law["parameters"], law["boostTable"]


def diagnose(settings: Settings, x, figures: dict) -> list[str]:
    """What holds the unmet targets back: knobs at their bounds, the assist current at its
    limit, a scenario that failed."""
    notes = []
    for k, v in zip(KNOBS, x):
        span = k.high - k.low
        if v >= k.high - 0.02 * span or v <= k.low + 0.02 * span:
            side = "upper" if v >= k.high - 0.02 * span else "lower"
            notes.append(f"{k.name} = {v:.4g} is at its {side} bound ({k.what}, searched in [{k.low:g}, {k.high:g}])")
    share = figures.get("assistCurrentLimitedShare")
    if share is not None and not math.isnan(share) and share > 0:
        from eps.fmu import start_values

        s = start_values(lawfile.MODEL, settings.fmi)
        torque = s["currentLimit"] * s["assistGearRatio"] * s["assistMotorTorqueConstant"]
        notes.append(f"the assist current is at its limit ({s['currentLimit']:g} A, {torque:.1f} N·m at the pinion: "
                     f"the assist motor's) for {100 * share:.1f} % of the parking run (peak "
                     f"{figures.get('assistCurrentPeak', math.nan):.1f} A): more boost gives no more assist")
    for s in SCENARIOS:
        if figures.get(f"{s}Failure"):
            notes.append(f"the {s} scenario failed: {figures[s + 'Failure']}")
    return notes


def target_rows(settings: Settings, figures: dict) -> list[dict]:
    rows = []
    for s, sec in settings.targets.items():
        for name, b in sec["targets"].items():
            v = figures.get(name, math.nan)
            if isinstance(v, (bool, np.bool_)):
                v = bool(v)
            gap = None
            if not meets(b, v) and "holds" not in b and not (isinstance(v, float) and math.isnan(v)):
                if "target" in b:
                    lo, hi = b["target"] * (1 - b["tolerance"]), b["target"] * (1 + b["tolerance"])
                    lo, hi = min(lo, hi), max(lo, hi)
                else:
                    lo, hi = b.get("min", -math.inf), b.get("max", math.inf)
                gap = v - hi if v > hi else v - lo
            rows.append({"scenario": s, "figure": name, "bound": describe(b), "value": v,
                         "met": meets(b, v), "gap": gap})
    return rows


def fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.4g}"


def plot_loops(before, after, out: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from eps import on_centre

    n = int(round(on_centre.FIGURE_CYCLES * on_centre.PERIOD / on_centre.SAMPLE))
    fig, ax = plt.subplots(figsize=(7, 5))
    for label, s in (("shipped law", before), ("calibrated law", after)):
        if s is not None:
            ax.plot(s["lateralAcceleration"][-n:], s["driverTorque"][-n:], lw=1.2, label=label)
    ax.set(xlabel="lateral acceleration [m/s²]", ylabel="driver torque [N·m]",
           title="On-centre weave: torque against lateral acceleration (last two cycles)")
    ax.grid(True, lw=0.4)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.legend()
    fig.tight_layout()
    path = out / "on_centre_loops.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def robust_bands(settings: Settings, rows: list[dict]) -> list[dict]:
    """Each target figure's 5-95 % band over the draws and whether the target holds
    across it."""
    bands = []
    for s, sec in settings.targets.items():
        for name, b in sec["targets"].items():
            values = [r.get(name, math.nan) for r in rows]
            if "holds" in b:
                held = sum(bool(v) for v in values)
                bands.append({"scenario": s, "figure": name, "bound": describe(b), "low": None, "high": None,
                              "share": held / len(values), "holds": held == len(values)})
                continue
            v = np.array([float(x) for x in values])
            ok = np.isfinite(v)
            lo, hi = (np.percentile(v[ok], [5, 95]) if ok.any() else (math.nan, math.nan))
            holds = bool(ok.all()) and meets(b, float(lo)) and meets(b, float(hi))
            bands.append({"scenario": s, "figure": name, "bound": describe(b), "low": float(lo), "high": float(hi),
                          "share": float(np.mean([meets(b, float(x)) for x in v])), "holds": holds})
    return bands


def report(settings: Settings, out: Path, x, loss: float, evaluator: Evaluator, wall: float,
           robust_rows: list[dict] | None) -> dict:
    shipped = shipped_point(settings.fmi)
    every = {"fmi": settings.fmi, "plant": {}, "scenarios": list(SCENARIOS), "draw": -1,
             "speed": settings.targets.get("onCentre", {}).get("settings", {}).get("speed", 100.0)}
    before = run_scenarios({**every, "law": law_of(shipped)}, series=True)
    after = run_scenarios({**every, "law": law_of(x)}, series=True)
    rows = target_rows(settings, after)
    met = all(r["met"] for r in rows)
    params, table = point_params(x)
    knobs = {k.name: float(v) for k, v in zip(KNOBS, x)}

    def clean(f):
        return {k: (bool(v) if isinstance(v, (bool, np.bool_)) else v) for k, v in f.items()
                if not k.endswith("Series") and k != "cornering_lost"}

    rep = {"met": met, "loss": loss, "targets": rows, "law": {**params, "boostTable": "boost_curve.csv"},
           "knobs": knobs, "figures": {"shipped": clean(before), "calibrated": clean(after)},
           "evaluations": evaluator.count, "runs": evaluator.ran, "runsReplayed": evaluator.replayed,
           "seconds": wall}
    if not met:
        rep["heldBackBy"] = diagnose(settings, x, after)
    if robust_rows is not None:
        rep["robust"] = {"draws": settings.robust, "spread": settings.spread, "objective": settings.objective,
                         "bands": robust_bands(settings, robust_rows)}
    (out / "report.json").write_text(json.dumps(rep, indent=1, default=float) + "\n")
    plot = plot_loops(before.get("onCentreSeries"), after.get("onCentreSeries"), out)

    md = ["# Calibration report", "",
          f"{'Every target is met.' if met else 'Not every target is met: the best law found is below.'} "
          f"{evaluator.count} laws evaluated: {evaluator.ran} runs made, {evaluator.replayed} answered by "
          f"evaluations.csv, in {wall:.1f} s.", "",
          "| scenario | figure | target | calibrated | met | off by |", "|---|---|---|---:|---|---:|"]
    for r in rows:
        md.append(f"| {r['scenario']} | {r['figure']} | {r['bound']} | {fmt(r['value'])} | "
                  f"{'yes' if r['met'] else 'no'} | {fmt(r['gap']) if r['gap'] is not None else ''} |")
    if not met:
        md += ["", "What holds it back:", ""] + [f"- {n}" for n in rep["heldBackBy"] or ["no bound or limit of the search: a larger --budget may find it"]]
    md += ["", "## The law", "", "| knob | shipped | calibrated |", "|---|---:|---:|"]
    for k, a, b in zip(KNOBS, shipped, x):
        md.append(f"| {k.name} ({k.what}) | {a:.4g} | {b:.4g} |")
    md += ["", "## Before and after, every scenario", "", "| scenario | figure | shipped law | calibrated law |",
           "|---|---|---:|---:|"]
    for s in SCENARIOS:
        for name in figure_names(s):
            md.append(f"| {s} | {name} | {fmt(before.get(name))} | {fmt(after.get(name))} |")
    if robust_rows is not None:
        md += ["", f"## Over {settings.robust} plant draws (±{100 * settings.spread:g} %, objective "
               f"{settings.objective})", "", "| figure | target | 5 % | 95 % | draws meeting it | holds across |",
               "|---|---|---:|---:|---:|---|"]
        for b in rep["robust"]["bands"]:
            md.append(f"| {b['figure']} | {b['bound']} | {fmt(b['low'])} | {fmt(b['high'])} | "
                      f"{100 * b['share']:.0f} % | {'yes' if b['holds'] else 'no'} |")
    md += ["", f"![on-centre loops]({plot.name})", ""]
    (out / "report.md").write_text("\n".join(md))
    return rep


# ---- the command -------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 epilog="docs/calibration.md: the targets, what is tuned, how to read the report")
    ap.add_argument("--targets", type=Path, required=True, help="the targets file (TOML)")
    ap.add_argument("--out", type=Path, required=True, help="where the law and the report go; a second call continues")
    ap.add_argument("--workers", type=int, default=2, help="evaluations in parallel (threads, default 2)")
    ap.add_argument("--budget", type=int, default=300, help="laws to evaluate at most (default 300)")
    ap.add_argument("--population", type=int, default=12, help="laws per generation of the search (default 12)")
    ap.add_argument("--seed", type=int, default=1, help="the search's seed (default 1)")
    ap.add_argument("--robust", type=int, default=0, metavar="DRAWS", help="run the final law over this many plant draws")
    ap.add_argument("--spread", type=float, default=0.1, help="the draws' spread, a fraction of each default (0.1)")
    ap.add_argument("--robust-objective", choices=["nominal", "worst"], default="nominal",
                    help="calibrate on the nominal plant (default), or for the worst of the draws")
    ap.add_argument("--fmi", type=int, choices=[2, 3], default=2)
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers {args.workers}: at least 1")
    if args.budget < 2 * len(KNOBS):
        ap.error(f"--budget {args.budget}: at least {2 * len(KNOBS)} (two generations of {len(KNOBS)})")
    if args.population < len(KNOBS):
        ap.error(f"--population {args.population}: at least {len(KNOBS)} (one per knob)")
    if args.robust < 0 or (args.robust_objective == "worst" and args.robust < 1):
        ap.error("--robust DRAWS: at least 1 with --robust-objective worst")
    if not 0.0 < args.spread < 1.0:
        ap.error(f"--spread {args.spread}: allowed (0, 1), a fraction of each default")
    try:
        targets = read_targets(args.targets)
    except TargetsError as e:
        ap.exit(2, f"eps-calibrate: {e}\n")
    settings = Settings(targets=targets, fmi=args.fmi, seed=args.seed, robust=args.robust, spread=args.spread,
                        objective=args.robust_objective)
    began = time.perf_counter()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    saved = out / "settings.json"
    mine = asdict(settings)
    if args.robust_objective == "nominal":
        # the draws change no evaluation of a nominal search
        mine = {**mine, "robust": 0, "spread": 0.0}
    if saved.exists() and json.loads(saved.read_text()) != mine and (out / "evaluations.csv").exists():
        ap.exit(2, f"eps-calibrate: {out} holds a calibration of other settings ({saved}): "
                   f"give another --out, or the same targets, seed and objective\n")
    saved.write_text(json.dumps(mine, indent=1) + "\n")

    draws = []
    if args.robust:
        from eps import montecarlo

        study = montecarlo.Study(case=1, fmi=args.fmi, runs=args.robust, seed=args.seed, spread=args.spread,
                                 noise="off")
        draws = [t["params"]["plant"] for t in montecarlo.plan(study, montecarlo.nominal_values(study))]

    from eps import montecarlo

    client, cluster = montecarlo.connect(None, args.workers, "native")
    ev = Evaluator(settings, out, client, draws if args.robust_objective == "worst" else [], args.budget,
                   progress=not args.no_progress)
    try:
        try:
            x, loss, generations = search(settings, ev, args.budget, args.population)
            robust_rows = None
            if args.robust:
                # the final law over the draws: rows too (numbered 0), replayed by a second call
                robust = Evaluator(settings, out, client, draws, args.robust, progress=False)
                robust_rows = robust.rows([robust.task(x, 0, d) for d in range(len(draws))])
        except KeyboardInterrupt:
            raise SystemExit(f"interrupted: {len(ev.cache)} evaluations in {ev.path}; the same command continues") from None
    finally:
        if ev.bar:
            ev.bar.close()
        import logging

        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        client.close()
        if cluster is not None:
            cluster.close()
    lawfile.write(out / "assist.toml", {**point_params(x)[0], "boostTable": "boost_curve.csv"},
                  comment=f"eps-calibrate --targets {args.targets}: the law found (report.md)")
    (out / "boost_curve.csv").write_text(point_params(x)[1])
    wall = time.perf_counter() - began
    rep = report(settings, out, x, loss, ev, wall, robust_rows)
    print(f"{'met' if rep['met'] else 'NOT met'}: {ev.count} laws evaluated in {generations + 1} generations "
          f"({ev.ran} runs made, {ev.replayed} replayed from {ev.path.name})")
    for r in rep["targets"]:
        state = "met" if r["met"] else "not met" + (f" (off by {fmt(r['gap'])})" if r["gap"] is not None else "")
        print(f"  {r['scenario']:10s} {r['figure']:22s} {r['bound']:>14s}  {fmt(r['value']):>8s}  {state}")
    for n in rep.get("heldBackBy", []):
        print(f"  held back: {n}")
    if robust_rows is not None:
        print(f"over {settings.robust} plant draws (±{100 * settings.spread:g} %):")
        for b in rep["robust"]["bands"]:
            band = (f"{fmt(b['low'])} to {fmt(b['high'])}" if b["low"] is not None
                    else f"{100 * b['share']:.0f} % of the draws")
            print(f"  {b['figure']:22s} {b['bound']:>14s}  5-95 %: {band}  holds across: {'yes' if b['holds'] else 'no'}")
    print(f"calibration time: {wall:.1f} s on {args.workers} workers")
    print(f"wrote {out / 'assist.toml'}, {out / 'report.md'}")
    if not rep["met"]:
        raise SystemExit(1)
    return rep


if __name__ == "__main__":
    main()
