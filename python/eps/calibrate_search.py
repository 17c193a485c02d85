"""eps-calibrate's search (calibrate.py): the knobs and the law a point of them stands for,
one evaluation of a law in the targets' scenarios, the evaluations table that a second
call replays, the seeded differential evolution on the Dask cluster, and the law brought
back toward the shipped one."""

from __future__ import annotations

import csv
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eps import law as lawfile
from eps.montecarlo_study import drop_partial_line
from eps.calibrate_targets import (CORNERING_DRIVER, CORNERING_FIGURES, PARKING_FIGURES, ROAD, SCENARIOS, loss_of,
                                   onCentre_figures)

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
                ia = r["assistCurrent"]
                limit = params.get("currentLimit", 30.0)
                # after the start-up the parking summaries skip (the assist's fade-in)
                late = r["time"] >= AFTER
                out.update(driverTorquePeak=parking.effort(r, AFTER)["driver torque peak [N.m]"],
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


class Evaluator:
    """Evaluates populations of points on the cluster, each (point, draw) once: the rows of
    DIR/evaluations.csv answer again without a run."""

    def __init__(self, settings: Settings, out: Path, client, draws: list[dict], budget: int, progress: bool,
                 cache: dict[tuple, dict] | None = None):
        """`cache`: another evaluator's rows of the same table (read once, shared)."""
        self.s, self.client, self.draws = settings, client, draws
        self.path = out / "evaluations.csv"
        self.cols = columns(settings.targets)
        self.cache: dict[tuple, dict] = {} if cache is None else cache
        if cache is None and self.path.exists() and self.path.stat().st_size:
            drop_partial_line(self.path)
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
        from eps.montecarlo_cluster import completed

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
                for _, row, x in completed(self.client, evaluate, todo):
                    if x is not None:
                        raise RuntimeError(f"an evaluation was lost: {type(x).__name__}: {x}")
                    w.writerow({k: encode(v) for k, v in row.items()})
                    f.flush()
                    k = key_of([row[kn.name] for kn in KNOBS], row["draw"])
                    self.cache[k] = out[k] = row
                    self.ran += 1
                    if self.bar:
                        self.bar.update()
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
