"""The Monte Carlo study (montecarlo.py's), as data: its settings (`Study`), the FMUs and
parameters of its instances and their checks, the draws and the plan of tasks, one run to
its row (`run_row`, which a worker runs), the table's rows read and written, and a row
rerun alone."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from eps.fmu import ROOT
from eps import parking

# the paper's uncertain plant parameters (docs/sources.md §6.4), by their EpsPlant names
PLANT = parking.UNCERTAIN
# When a run has lost the loop. The rack beyond the plant's rackTravelLimit (80 mm: the
# rig's end stops, which the plant does not model); the load force off its reference by
# about the reference's own peak (4.1 kN in parking, 1.3 kN in cornering; the nominal
# runs stay within 0.3 and 0.07 kN after the observer's start-up); in cornering, the car a
# lane's half-width off the path. Checked from the end of the start-up the summaries skip.
LIMITS = {1: {"rackPosition": 0.08, "rackForceError": 4000.0},
          2: {"rackPosition": 0.08, "rackForceError": 2000.0, "lateralError": 1.5}}
LIMITS_FROM = {1: 0.5, 2: 2.0}
# the on-centre weave test (on_centre.py) is case 3; its bounds are its own (on_centre.LIMITS)
CASES = {"1": 1, "2": 2, "3": 3, "parking": 1, "cornering": 2, "on-centre": 3}
CASE_NAMES = {1: "Case 1 (parking)", 2: "Case 2 (cornering)", 3: "the on-centre weave test"}
# summary columns: the parking and cornering summaries' quantities under column names
METRICS = {
    "driverTorqueEstimateRms": "Td estimate rms [N.m]",
    "driverTorqueEstimateMax": "Td estimate max [N.m]",
    "rackForceEstimateRms": "Fr estimate rms [N]",
    "rackForceEstimateMax": "Fr estimate max [N]",
    "rackForceTrackingRms": "Fr tracking rms / peak [-]",
    "rackForceReferencePeak": "Fr reference peak [N]",
}
METRICS_1 = {"steeringWheelAngleEstimateMax": "angle estimate max [rad]",
             "rackPositionEstimateMax": "rack estimate max [m]",
             "steeringWheelAngleTrackingMax": "angle tracking max [rad]"}
METRICS_2 = {"lateralErrorMax": "lateral error max [m]", "lateralErrorRms": "lateral error rms [m]",
             "trackDistance": "track distance [m]", "driverTorqueMax": "Td max [N.m]"}
SHOWN = {1: ["driverTorqueEstimateRms", "rackForceEstimateRms", "rackForceTrackingRms"],
         3: ["torqueGradientAtOne", "torqueAtZero", "angleHysteresis"]}
SHOWN[2] = SHOWN[1]
LABELS = {"driverTorqueEstimateRms": "rms(T̂d − Td) [N·m]", "rackForceEstimateRms": "rms(F̂r − Fr) [N]",
          "rackForceTrackingRms": "rms(Fr − Fr,ref) / peak [%]",
          "torqueGradientAtOne": "torque gradient at 1 m/s² [N·m/(m/s²)]", "torqueAtZero": "torque at 0 [N·m]",
          "angleHysteresis": "angle hysteresis [deg]"}
SETTINGS = ["case", "fmi", "runs", "seed", "spread", "sampling", "noise", "vary", "set", "override", "own",
            "assist"]


@dataclass
class Study:
    """The settings that determine every row (saved as DIR/study.json)."""
    case: int = 1
    fmi: int = 2
    runs: int = 200
    seed: int = 1
    spread: float = 0.2
    sampling: str = "uniform"
    noise: str = "on"
    vary: dict = field(default_factory=dict)       # "comp.param" -> [low, high]
    set: dict = field(default_factory=dict)        # "comp.param" -> value, every row
    override: dict = field(default_factory=dict)   # "run" -> {"comp.param": value}
    own: dict = field(default_factory=dict)        # "comp" -> an FMU file of one's own in its place
    assist: dict = field(default_factory=dict)     # an assistance law (eps.law.portable), every row
    fmus: str = ""                                 # digest of the FMU files used

    def metrics(self) -> dict[str, str]:
        if self.case == 3:
            from eps import on_centre

            return {k: k for k in on_centre.FIGURES}
        return {**METRICS, **(METRICS_1 if self.case == 1 else METRICS_2)}

    def columns(self) -> list[str]:
        return (["run", "seed", *PLANT, *self.vary, *self.metrics(),
                 "outcome", "diverged", "divergedAt", "reason", "warnings", "wallTime"])


def instances(case: int, own: dict | None = None, assisted: bool = False) -> dict[str, str]:
    """The study's instances and their models; an own assistController, or a law
    (`assisted`), puts the assist's place into Case 1."""
    if case == 1:
        return {**parking.INSTANCES, **({"assistController": "AssistController"}
                                       if assisted or "assistController" in (own or {}) else {})}
    if case == 3:
        from eps import on_centre

        return {c.name: c.model for c in on_centre.system(assisted=True).components.values()}
    from eps import cornering

    # the rig with the AssistController, which --set assistController.P=V puts in the loop
    return {c.name: c.model for c in cornering.system(assisted=True).components.values()}


def fmu_files(case: int, version: int, own: dict | None = None, assisted: bool = False) -> dict[str, Path]:
    """Each instance's FMU file: the project's, or one's own in its place."""
    from eps.fmu import fmu_path

    return {inst: Path(own[inst]) if inst in (own or {}) else fmu_path(model, version)
            for inst, model in instances(case, own, assisted).items()}


def starts(case: int, version: int, own: dict | None = None, assisted: bool = False) -> dict[str, dict]:
    """Every instance's variables with their declarations (fmpy's), from the FMU files."""
    from eps.fmu import unzipped

    return {inst: {v.name: v for v in unzipped(path)[0].modelVariables}
            for inst, path in fmu_files(case, version, own, assisted).items()}


def fmu_digest(case: int, version: int, own: dict | None = None, assisted: bool = False) -> str:
    h = hashlib.sha256()
    for path in sorted(set(fmu_files(case, version, own, assisted).values())):
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def own_file(component: str, path: str) -> Path:
    """An own FMU as a task names it: the file where it is, or the copy a study shipped to its
    worker (fmus/own/<component>/)."""
    p = Path(path)
    return p if p.is_file() else ROOT / "fmus" / "own" / component / p.name


def check_parameter(study: Study, decl: dict, key: str, values) -> None:
    """Refuses a `comp.param` that is not a parameter of the study's FMUs, or values out of
    its declared range, naming what is allowed."""
    comp, _, name = key.partition(".")
    if comp not in decl:
        raise ValueError(f"'{key}': no instance '{comp}' in {CASE_NAMES[study.case]} (allowed {', '.join(decl)})")
    v = decl[comp].get(name)
    if v is None or v.causality != "parameter" or v.type not in ("Real", "Float64", "Integer", "Int32"):
        raise ValueError(f"'{key}': {comp} has no numeric parameter '{name}'")
    lo = float(v.min) if v.min is not None else -math.inf
    hi = float(v.max) if v.max is not None else math.inf
    for x in values:
        if not (math.isfinite(x) and lo <= x <= hi):
            raise ValueError(f"'{key}' = {x!r}: allowed [{lo:g}, {hi:g}]")


def validate(study: Study) -> None:
    if study.case not in CASE_NAMES:
        raise ValueError(f"case {study.case}: allowed 1 (parking), 2 (cornering) or 3 (on-centre)")
    if study.runs < 1:
        raise ValueError(f"runs {study.runs}: at least 1")
    if not 0.0 <= study.spread < 1.0:
        raise ValueError(f"spread {study.spread!r}: allowed [0, 1) (a fraction of the default)")
    if study.sampling not in ("uniform", "lhs"):
        raise ValueError(f"sampling '{study.sampling}': allowed uniform, lhs")
    if study.noise not in ("on", "off"):
        raise ValueError(f"noise '{study.noise}': allowed on, off")
    places = instances(study.case, study.own, bool(study.assist))
    for comp, path in study.own.items():
        if comp not in places:
            raise ValueError(f"--fmu {comp}={path}: no instance '{comp}' in {CASE_NAMES[study.case]} "
                             f"(allowed {', '.join(places)})")
        if not Path(path).is_file():
            raise ValueError(f"--fmu {comp}={path}: not a file")
    decl = starts(study.case, study.fmi, study.own, bool(study.assist))
    if study.assist and "assistController" in study.own:
        raise ValueError("--assist-file and --fmu assistController=...: one law or the other")
    for key, (lo, hi) in study.vary.items():
        if key.startswith("plant.") and key[len("plant."):] in PLANT:
            raise ValueError(f"--vary {key}: drawn within --spread already")
        if not lo < hi:
            raise ValueError(f"--vary {key}={lo}:{hi}: LOW must be below HIGH")
        check_parameter(study, decl, key, (lo, hi))
    for key, value in study.set.items():
        check_parameter(study, decl, key, (value,))
    for run, values in study.override.items():
        if not 0 <= int(run) < study.runs:
            raise ValueError(f"--override {run}: there are runs 0 to {study.runs - 1}")
        for key, value in values.items():
            check_parameter(study, decl, key, (value,))


def row_seed(study_seed: int, run: int) -> int:
    """The run's own seed: independent streams per run (numpy's SeedSequence spawn keys),
    in the HardwareAdapter's noiseSeed range."""
    return int(np.random.SeedSequence(study_seed, spawn_key=(run,)).generate_state(1)[0] & 0x7FFFFFFF)


def draws(study: Study) -> np.ndarray:
    """Unit draws in [0, 1) for every run and dimension (the plant's, then --vary's).
    Uniform: from the run's seed alone. Latin hypercube: each dimension's N strata in a
    permutation drawn from the study's seed, a uniform point in each."""
    dims = len(PLANT) + len(study.vary)
    if study.sampling == "uniform":
        return np.array([np.random.default_rng(row_seed(study.seed, r)).random(dims)
                         for r in range(study.runs)]).reshape(study.runs, dims)
    rng = np.random.default_rng(np.random.SeedSequence(study.seed, spawn_key=(1 << 30,)))
    strata = np.column_stack([rng.permutation(study.runs) for _ in range(dims)])
    return (strata + rng.random((study.runs, dims))) / study.runs


def plan(study: Study, nominal: dict[str, float], master: str = "native") -> list[dict]:
    """One task per run: its seed and every start value it sets, by instance, and the
    master that runs it."""
    u = draws(study)
    tasks = []
    for r in range(study.runs):
        seed = row_seed(study.seed, r)
        drawn = {name: nominal[name] * (1.0 + study.spread * (2.0 * float(u[r, i]) - 1.0))
                 for i, name in enumerate(PLANT)}
        varied = {key: lo + (hi - lo) * float(u[r, len(PLANT) + j])
                  for j, (key, (lo, hi)) in enumerate(study.vary.items())}
        params: dict[str, dict] = {"plant": dict(drawn)}
        if study.noise == "on":
            params["hardwareAdapter"] = {"angleNoise": parking.NOISE["angle"], "noiseSeed": seed}
        for key, value in {**varied, **study.set, **study.override.get(str(r), {})}.items():
            comp, _, name = key.partition(".")
            params.setdefault(comp, {})[name] = value
        # the columns show what the run used, an override included
        columns = {**{n: params["plant"][n] for n in PLANT},
                   **{k: params[k.split(".")[0]][k.split(".", 1)[1]] for k in study.vary}}
        tasks.append({"run": r, "seed": seed, "case": study.case, "fmi": study.fmi, "master": master,
                      "fmus": dict(study.own), "columns": columns, "params": params, "metrics": study.metrics(),
                      "law": study.assist})
    return tasks


def run_row(task: dict) -> dict:
    """One closed-loop run to its summary row; never raises (a worker's result is a row)."""
    # imported here, not through the module's globals: this function travels by value, and
    # a global module would make the scheduler import it to read the task graph (the
    # scenario scripts reach only the workers, through the plugin)
    from eps.native import Crashed
    from eps.system import Diverged

    warnings: list[str] = []
    errors: list[str] = []

    def log(status, message):
        if status == 1:
            warnings.append(message)
        elif status >= 3:
            errors.append(message)

    row = {"run": task["run"], "seed": task["seed"], **task["columns"],
           **{k: math.nan for k in task["metrics"]},
           "outcome": "ok", "diverged": False, "divergedAt": math.nan, "reason": ""}
    wall = time.perf_counter()
    master = task.get("master", "native")
    from eps.montecarlo_study import own_file

    fmus = {c: own_file(c, p) for c, p in task.get("fmus", {}).items()}
    try:
        if task.get("law"):
            from eps import law as lawfile

            # the law's table written on this machine; --set values for the assist on top
            task = {**task, "params": {**task["params"], "assistController": {
                **lawfile.unpacked(task["law"]), **task["params"].get("assistController", {})}}}
        case = task["case"]
        if case == 1:
            from eps import parking

            r, _ = parking.run("nominal", task["fmi"], params=task["params"], limits=LIMITS[1],
                               limits_from=LIMITS_FROM[1], log=log, master=master, fmus=fmus)
            e = parking.errors(r, after=LIMITS_FROM[1])
        elif case == 3:
            from eps import on_centre

            # the amplitude is searched for 2 m/s² in each run, as the test asks
            _, e, _, _ = on_centre.measure(task["fmi"], params=task["params"], log=log, master=master,
                                           fmus=fmus)
        else:
            from eps import cornering

            r, _ = cornering.run("nominal", task["fmi"], params=task["params"], limits=LIMITS[2],
                                 limits_from=LIMITS_FROM[2], log=log, master=master, fmus=fmus)
            e = cornering.errors(r, after=LIMITS_FROM[2])
        for col, key in task["metrics"].items():
            row[col] = float(e[key])
    except Diverged as d:
        row.update(outcome="diverged", diverged=True, reason=str(d), divergedAt=d.time)
    except Crashed as x:
        row.update(outcome="crashed", reason=str(x))
    except Exception as x:  # noqa: BLE001 - every failure becomes a row with its reason
        fmu = next((m for m in errors if "must be finite" in m), None)
        if fmu is not None:
            row.update(outcome="diverged", diverged=True, reason=f"non-finite signal: {fmu}")
        else:
            row.update(outcome="error", reason=errors[0] if errors else f"{type(x).__name__}: {x}")
    row["warnings"] = len(warnings)
    if warnings and row["outcome"] == "ok":
        row["reason"] = f"first FMU warning: {warnings[0]}"
    row["wallTime"] = time.perf_counter() - wall
    return row


def encode(row: dict) -> dict:
    """CSV text that reads back to the same floats (repr is round-trip exact)."""
    return {k: (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for k, v in row.items()}


def drop_partial_line(path: Path) -> bool:
    """A process killed in the middle of a row leaves a part of it: drops that part.
    Whether there was one."""
    text = path.read_text()
    if not text or text.endswith("\n"):
        return False
    path.write_text(text[:text.rfind("\n") + 1])
    return True


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if k in ("outcome", "reason"):
                continue
            if k == "diverged":
                r[k] = v == "True"
            elif k in ("run", "seed", "warnings"):
                r[k] = int(v)
            else:
                r[k] = float(v)
    return rows


def sort_table(path: Path) -> list[dict]:
    """Rewrites runs.csv in run order, one row per run (the last written wins)."""
    rows = {r["run"]: r for r in read_rows(path)}
    ordered = [rows[k] for k in sorted(rows)]
    with open(path, newline="") as f:
        cols = next(csv.reader(f))
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in ordered:
            w.writerow(encode(r))
    os.replace(tmp, path)
    return ordered


def nominal_values(study: Study) -> dict[str, float]:
    decl = starts(study.case, study.fmi, study.own, bool(study.assist))
    return {**{n: float(decl["plant"][n].start) for n in PLANT},
            **{k: float(decl[k.split(".")[0]][k.split(".", 1)[1]].start) for k in study.vary}}


def nominal_run(study: Study, out: Path, master: str = "native") -> dict:
    """The nominal point (every parameter at its default, the study's --set values, no
    noise), run here and written to out/nominal.csv: the reference of the summary."""
    nominal = Study(**{**asdict(study), "runs": 1, "spread": 0.0, "noise": "off", "vary": {}, "override": {}})
    row = run_row(plan(nominal, nominal_values(nominal), master)[0])
    with open(out / "nominal.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        w.writeheader()
        w.writerow(encode(row))
    return row


def load_study(out: Path) -> Study | None:
    p = out / "study.json"
    return Study(**json.loads(p.read_text())) if p.exists() else None


def rerun(out: Path, run: int, study: Study | None = None, master: str = "native") -> tuple[dict, dict | None]:
    """Row `run` computed alone in this process (by `master`), from the study in `out` (or
    `study`), and the table's row for it if there is one."""
    study = load_study(out) or study
    if study is None:
        raise SystemExit(f"{out / 'study.json'} is missing: give the study's settings or its --out")
    if not 0 <= run < study.runs:
        raise SystemExit(f"--rerun {run}: the study has runs 0 to {study.runs - 1}")
    task = plan(study, nominal_values(study), master)[run]
    row = run_row(task)
    table = out / "runs.csv"
    stored = next((r for r in read_rows(table) if r["run"] == run), None) if table.exists() else None
    return row, stored


def title(case: int) -> str:
    name = CASE_NAMES[case]
    return name[0].upper() + name[1:]
