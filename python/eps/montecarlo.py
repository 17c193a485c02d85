"""Monte Carlo robustness study of the paper's Case 1 (parking) or Case 2 (cornering), or of
the on-centre weave test's steering-feel figures (`--case on-centre`, on_centre.py), on a
Dask cluster: N closed-loop runs over a set of plant parameters drawn about their
defaults, one summary row per run.

Each run draws the seven plant parameters of the paper's uncertainty study (DOMAIN.md
§6.4: columnInertia, columnDamping, torsionBarStiffness, rackMass, rackDamping,
assistMotorInertia, assistMotorDamping) uniformly within ±spread of the EpsPlant FMU's
defaults, or on a Latin hypercube, while the Observer keeps the nominal model. `--vary
COMPONENT.PARAMETER=LOW:HIGH` adds other dimensions (observer poles, controller gains);
`--noise on` (default) puts the angle-encoder noise of the paper's noise run on the
HardwareAdapter, seeded per run. Every run has its seed: a row is a function of the
study's settings and its run number only, so `--rerun R` recomputes row R alone and
compares it with the table, bit for bit.

The runs go to a `dask.distributed` cluster: a LocalCluster of `--workers` threads of this
process with the compiled master (each thread's runs in an eps-run of its own) or of
`--workers` processes with the fmpy master (default: one per core), or the scheduler at
`--scheduler tcp://host:port`. The FMUs, the scenario scripts, the system descriptions and
eps-run travel to each worker process with the study (a worker plugin), so a worker needs
only the Python packages of requirements.txt; each FMU is unzipped once per machine. Rows are appended to DIR/runs.csv as they complete;
`--resume` continues an interrupted study, skipping the rows already there. A run that
leaves its bounds (`LIMITS`) is a row with outcome `diverged` and the reason; one that
fails (an FMU refusing a drawn value, a lost worker) is a row with outcome `error`; one
whose FMU kills the compiled master's process (a segfault in an FMU of one's own) is a row
with outcome `crashed`, naming the component, and the study goes on.

The runs go to the compiled master (`--master native`, the default: `eps-run`, the same
numbers bit for bit at the FMUs' own speed) or to the fmpy master (`--master fmpy`). The
master is not a setting of the study: its rows are the same with either.

    eps-montecarlo [--case 1|2|on-centre] [--runs N] [--workers W] [--spread S]
        [--sampling uniform|lhs] [--seed K] [--noise on|off] [--vary C.P=LO:HI ...]
        [--set C.P=V ...] [--override R:C.P=V ...] [--fmu COMPONENT=PATH ...]
        [--assist-file FILE] [--fmi 2|3]
        [--master native|fmpy]
        [--scheduler ADDRESS] [--resume] [--out DIR] [--rerun R]
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from eps.fmu import ROOT
from eps import parking
from eps.system import MASTERS

# the paper's uncertain plant parameters (DOMAIN.md §6.4), by their EpsPlant names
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
    from eps.montecarlo import own_file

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


# ---- the cluster -------------------------------------------------------------------------

SHIPPED = ["python/eps/*.py", "systems/*.toml"]
# the compiled master, where a shipped package looks for it first (eps.native.binary)
MASTER = "bin/eps-run"


def bundle(version: int, master: str = "native", own: dict | None = None) -> dict[str, bytes]:
    """The files a worker needs, by path in the repository: the `eps` package, the system
    descriptions, the FMUs of one FMI version, one's own FMUs (under fmus/own/<component>/)
    and, for the native master, eps-run."""
    files = {}
    for pattern in [*SHIPPED, f"fmus/fmi{version}/*.fmu"]:
        for p in sorted(ROOT.glob(pattern)):
            files[p.relative_to(ROOT).as_posix()] = p.read_bytes()
    for comp, path in (own or {}).items():
        files[f"fmus/own/{comp}/{Path(path).name}"] = Path(path).read_bytes()
    if master == "native":
        from eps import native

        files[MASTER] = native.binary().resolve().read_bytes()
    return files


def bench_plugin(files: dict[str, bytes]):
    """A worker plugin that writes `files` (paths in the repository) into the worker's
    local directory once, a tree like the repository's, and loads the `eps` package shipped
    there under its own name: a worker needs neither a copy of the repository nor the package
    installed, and one that has either runs the study's copy all the same. Defined here, so
    that it travels by value."""
    from distributed import WorkerPlugin

    digest = hashlib.sha256(b"".join(k.encode() + v for k, v in sorted(files.items()))).hexdigest()[:16]

    class Bench(WorkerPlugin):
        name = f"eps-bench-{digest}"

        def setup(self, worker):
            import importlib.util

            root = Path(worker.local_directory) / self.name
            for rel, data in files.items():
                p = root / rel
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_bytes(data)
                if rel == "bin/eps-run":
                    p.chmod(0o755)
            # the modules of an `eps` from elsewhere (installed, or another study's build)
            # are forgotten; the package is then loaded from the shipped files, its
            # submodules found through its __path__ (no change to the import path)
            package = root / "python" / "eps"
            for name in [n for n in sys.modules if n == "eps" or n.startswith("eps.")]:
                if not str(getattr(sys.modules[name], "__file__", "")).startswith(str(root)):
                    del sys.modules[name]
            if "eps" not in sys.modules:
                spec = importlib.util.spec_from_file_location(
                    "eps", package / "__init__.py", submodule_search_locations=[str(package)])
                module = importlib.util.module_from_spec(spec)
                sys.modules["eps"] = module
                spec.loader.exec_module(module)
            importlib.invalidate_caches()

    return Bench()


# The cluster's HTTP servers (the scheduler's and each worker's, which Dask starts even
# without a dashboard) on loopback, at a free port: by default they listen on every
# interface, the scheduler's at 8787
LOOPBACK = {"dashboard_address": "127.0.0.1:0", "worker_dashboard_address": "127.0.0.1:0"}


def connect(scheduler: str | None, workers: int, master: str = "native"):
    """A client on the given scheduler, or on a new LocalCluster: for the fmpy master
    `workers` processes of one thread each (its FMU loops hold the interpreter lock), for
    the native one `workers` threads of this process (the FMUs step in each thread's
    eps-run, and a cluster of threads starts in a fraction of a second, a cluster of
    processes in seconds)."""
    import logging
    import signal
    import threading

    import cloudpickle
    from distributed import Client, LocalCluster

    # this module's functions travel by value: workers import only what the plugin ships
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    if scheduler:
        return Client(scheduler, timeout="20s"), None
    if master == "native":
        cluster = LocalCluster(n_workers=1, threads_per_worker=workers, processes=False,
                               silence_logs=logging.ERROR, **LOOPBACK)
        return Client(cluster), cluster
    # the worker processes inherit an ignored SIGINT: Ctrl-C stops the study here, in one
    # place, and the cluster is then closed, instead of every worker printing a traceback
    main_thread = threading.current_thread() is threading.main_thread()
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN) if main_thread else None
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               silence_logs=logging.ERROR, **LOOPBACK)
    finally:
        if main_thread:
            signal.signal(signal.SIGINT, handler)
    return Client(cluster), cluster


def execute(study: Study, tasks: list[dict], client, out: Path, progress: bool = True) -> float:
    """Runs the tasks on the cluster, appending each row to out/runs.csv as it completes;
    returns the wall time."""
    from distributed import as_completed

    if not in_process(client):
        # workers of their own get the study's files; threads of this process have them
        client.register_plugin(bench_plugin(bundle(study.fmi, tasks[0]["master"] if tasks else "native",
                                                   study.own)))
    path = out / "runs.csv"
    fresh = not path.exists() or path.stat().st_size == 0
    cols = study.columns()
    wall = time.perf_counter()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        if fresh:
            w.writeheader()
        # keys unique to the study, so that two studies sharing a cluster never share a result
        tag = hashlib.sha256(json.dumps(asdict(study), sort_keys=True).encode()).hexdigest()[:12]
        futures = {client.submit(run_row, t, key=f"eps-run-{tag}-{t['run']}", retries=0): t for t in tasks}
        bar, bad = None, 0
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(tasks), unit="run", file=sys.stderr, dynamic_ncols=True)
        try:
            # results gathered on the client's loop, not by fut.result() here: a Ctrl-C then
            # lands in a plain queue wait, never inside distributed's sync(), whose cancel
            # callback fails (and logs a traceback) when interrupted before it starts
            for fut, result in as_completed(futures, with_results=True, raise_errors=False):
                t = futures[fut]
                if fut.status == "finished":
                    row = result
                else:  # a lost worker, a cancelled task: a row too
                    x = result[1] if isinstance(result, tuple) else result
                    row = {"run": t["run"], "seed": t["seed"], **t["columns"],
                           **{k: math.nan for k in t["metrics"]}, "outcome": "error",
                           "diverged": False, "divergedAt": math.nan,
                           "reason": f"{type(x).__name__}: {x}", "warnings": 0, "wallTime": math.nan}
                w.writerow(encode(row))
                f.flush()
                bad += row["outcome"] != "ok"
                if bar:
                    bar.set_postfix(notOk=bad, refresh=False)
                    bar.update()
        finally:
            if bar:
                bar.close()
            client.cancel(list(futures))
    return time.perf_counter() - wall


def in_process(client) -> bool:
    """Whether the client's workers are threads of this process (a LocalCluster without
    processes)."""
    cluster = getattr(client, "cluster", None)
    return cluster is not None and not getattr(cluster, "processes", True)


def encode(row: dict) -> dict:
    """CSV text that reads back to the same floats (repr is round-trip exact)."""
    return {k: (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for k, v in row.items()}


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


# ---- results -----------------------------------------------------------------------------

def summary(study: Study, rows: list[dict], nominal_row: dict | None = None) -> str:
    ok = [r for r in rows if r["outcome"] == "ok"]
    lines = [f"{title(study.case)}, {len(rows)} runs, ±{100 * study.spread:g} % {study.sampling}, "
             f"noise {study.noise}, seed {study.seed}: {len(ok)} ok, "
             f"{sum(r['outcome'] == 'diverged' for r in rows)} diverged, "
             f"{sum(r['outcome'] == 'error' for r in rows)} errors"
             + (f", {crashed} crashed" if (crashed := sum(r['outcome'] == 'crashed' for r in rows)) else "")]
    if ok:
        lines.append(f"{'quantity':26s} {'nominal':>10s} {'median':>10s} {'95th pct':>10s} "
                     f"{'worst':>10s}  worst run (seed)")
        for col in study.metrics():
            x = np.array([r[col] for r in ok])
            worst = ok[int(np.argmax(x))]
            nom = f"{nominal_row[col]:10.4g}" if nominal_row else f"{'':10s}"
            lines.append(f"{col:26s} {nom} {np.median(x):10.4g} {np.percentile(x, 95):10.4g} "
                         f"{x.max():10.4g}  {worst['run']} ({worst['seed']})")
        if study.spread > 0 and len(ok) > 2:
            lines.append("share of each quantity's variance explained by each parameter alone "
                         "(first-order sensitivity index, ok runs):")
            names = [*PLANT, *study.vary]
            lines.append(f"{'':26s} " + " ".join(f"{short(n):>8s}" for n in names))
            for col in SHOWN[study.case]:
                c = sensitivities(ok, col, names)
                lines.append(f"{col:26s} " + " ".join(f"{v:8.2f}" for v in c))
    for r in rows:
        if r["outcome"] != "ok":
            lines.append(f"run {r['run']} (seed {r['seed']}) {r['outcome']}: {r['reason']}")
    return "\n".join(lines)


def short(name: str) -> str:
    """A column label of at most 8 characters: initials of the camel-case words."""
    base = name.split(".")[-1]
    words = [base[0]] + [c for c in base[1:] if c.isupper()]
    return "".join(words).lower()[:8] if len(base) > 8 else base


def sensitivities(rows: list[dict], col: str, names: list[str]) -> list[float]:
    """First-order sensitivity index of `col` to each parameter: the share of its variance
    that the parameter explains alone, Var(E[y | x]) / Var(y), with E[y | x] the mean over
    equal-count bins of x. Unlike a correlation it sees an error that grows with |x| either
    way. A parameter that does not matter scores about (bins − 1) / N (0.045 at N = 200)."""
    y = np.array([r[col] for r in rows])
    var = float(np.sum((y - y.mean()) ** 2))
    bins = max(2, min(10, len(rows) // 20))
    out = []
    for n in names:
        x = np.array([r[n] for r in rows])
        if var == 0.0 or np.ptp(x) == 0.0:
            out.append(math.nan)
            continue
        groups = np.array_split(np.argsort(x, kind="stable"), bins)
        out.append(sum(len(g) * (y[g].mean() - y.mean()) ** 2 for g in groups) / var)
    return out


def plot(study: Study, rows: list[dict], nominal: dict[str, float], out: Path, nominal_row=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r["outcome"] == "ok"]
    shown = SHOWN[study.case]
    labels = LABELS
    scale = {"rackForceTrackingRms": 100.0}
    tag = f"{title(study.case)}, {len(rows)} runs, ±{100 * study.spread:g} % ({study.sampling}), noise {study.noise}"
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    for a, col in zip(ax, shown):
        x = scale.get(col, 1.0) * np.array([r[col] for r in ok])
        a.hist(x, bins=max(5, min(40, len(ok) // 5)), color="tab:blue", alpha=0.8)
        if nominal_row:
            a.axvline(scale.get(col, 1.0) * nominal_row[col], color="k", ls="--", label="nominal")
            a.legend(fontsize=8)
        a.set(xlabel=labels[col], ylabel="runs")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{'Steering-feel figures' if study.case == 3 else 'Estimation and tracking errors'}: {tag}")
    fig.tight_layout()
    fig.savefig(out / "histograms.png", dpi=100)
    plt.close(fig)

    names = [*PLANT, *study.vary]
    fig, ax = plt.subplots(len(shown), len(names), figsize=(2.1 * len(names) + 1, 7), sharey="row",
                           squeeze=False)
    for j, n in enumerate(names):
        if n in PLANT:  # drawn about the default; --vary dimensions on their own scale
            dev = lambda r: 100.0 * (r[n] / nominal[n] - 1.0)  # noqa: E731
            xl = f"{n}\n[% from default]"
        else:
            dev = lambda r: r[n]  # noqa: E731
            xl = n
        for i, col in enumerate(shown):
            a = ax[i, j]
            a.scatter([dev(r) for r in ok], [scale.get(col, 1.0) * r[col] for r in ok], s=6)
            bad = [r for r in rows if r["outcome"] == "diverged"]
            if bad:  # where the loop was lost: a red cross above the others
                top = 1.08 * max((scale.get(col, 1.0) * r[col] for r in ok), default=1.0)
                a.scatter([dev(r) for r in bad], [top] * len(bad), marker="x", color="tab:red", s=18,
                          label="diverged")
                if i == 0 and j == 0:
                    a.legend(fontsize=7)
            c = sensitivities(ok, col, [n])[0] if len(ok) > 2 else math.nan
            a.set_title(f"sensitivity index {c:.2f}", fontsize=8)
            a.grid(True, alpha=0.3)
            if j == 0:
                a.set_ylabel(labels[col], fontsize=8)
            if i == len(shown) - 1:
                a.set_xlabel(xl, fontsize=8)
    fig.suptitle(f"Which parameter matters: each error against each parameter's deviation ({tag})")
    fig.tight_layout()
    fig.savefig(out / "sensitivity.png", dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.2))
    kinds = ["ok", "diverged", "error", "crashed"]
    counts = [sum(r["outcome"] == k for r in rows) for k in kinds]
    bars = ax.bar(kinds, [100.0 * c / len(rows) for c in counts],
                  color=["tab:green", "tab:red", "tab:gray", "tab:purple"])
    for b, c in zip(bars, counts):
        ax.annotate(f"{c}", (b.get_x() + b.get_width() / 2, b.get_height()), ha="center", va="bottom")
    ax.set(ylabel="% of runs", ylim=(0, 110), title=f"Outcomes ({tag})")
    ax.title.set_fontsize(8)
    fig.tight_layout()
    fig.savefig(out / "outcomes.png", dpi=100)
    plt.close(fig)


# ---- command line ------------------------------------------------------------------------

def title(case: int) -> str:
    name = CASE_NAMES[case]
    return name[0].upper() + name[1:]


def case_number(text: str) -> int:
    if text not in CASES:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed {', '.join(CASES)}")
    return CASES[text]


def parse_assignment(text: str, option: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or "." not in key:
        raise SystemExit(f"{option} {text!r}: expected COMPONENT.PARAMETER=VALUE")
    return key.strip(), value.strip()


def number(text: str, option: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise SystemExit(f"{option}: {text!r} is not a number") from None


def study_from(args) -> Study:
    vary = {}
    for item in args.vary:
        key, rng = parse_assignment(item, "--vary")
        lo, sep, hi = rng.partition(":")
        if not sep:
            raise SystemExit(f"--vary {item!r}: expected COMPONENT.PARAMETER=LOW:HIGH")
        vary[key] = [number(lo, "--vary"), number(hi, "--vary")]
    fixed = {}
    for item in args.set:
        key, value = parse_assignment(item, "--set")
        fixed[key] = number(value, "--set")
    override: dict[str, dict] = {}
    for item in args.override:
        run, sep, rest = item.partition(":")
        if not sep or not run.strip().isdigit():
            raise SystemExit(f"--override {item!r}: expected RUN:COMPONENT.PARAMETER=VALUE")
        key, value = parse_assignment(rest, "--override")
        override.setdefault(str(int(run)), {})[key] = number(value, "--override")
    own = {}
    for item in args.fmu:
        comp, sep, path = item.partition("=")
        if not (sep and comp and path):
            raise SystemExit(f"--fmu {item!r}: expected COMPONENT=PATH, e.g. assistController=MyAssist.fmu")
        own[comp.strip()] = str(Path(path).expanduser().resolve())
    assist = {}
    if getattr(args, "assist_file", None) is not None:
        from eps import law as lawfile

        try:
            assist = lawfile.portable(lawfile.load(args.assist_file, args.fmi))
        except lawfile.LawError as e:
            raise SystemExit(f"montecarlo: {e}") from None
    return Study(case=args.case, fmi=args.fmi, runs=args.runs, seed=args.seed, spread=args.spread,
                 sampling=args.sampling, noise=args.noise, vary=vary, set=fixed, override=override, own=own,
                 assist=assist)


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


def report(out: Path):
    """The summary and plots of a study from its files (study.json, runs.csv, nominal.csv)."""
    study = load_study(out)
    if study is None or not (out / "runs.csv").exists():
        raise SystemExit(f"--report: {out} holds no study (study.json and runs.csv)")
    rows = read_rows(out / "runs.csv")
    nominal_row = read_rows(out / "nominal.csv")[0] if (out / "nominal.csv").exists() else None
    print(summary(study, rows, nominal_row))
    plot(study, rows, nominal_values(study), out, nominal_row)
    print(f"wrote {out / 'histograms.png'}, {out / 'sensitivity.png'}, {out / 'outcomes.png'}")
    return rows


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


def main(argv=None):
    began = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", type=case_number, default=1, metavar="CASE",
                    help="1 or parking (default), 2 or cornering, on-centre (or 3): the weave test's figures")
    ap.add_argument("--runs", type=int, default=200, help="number of runs N (default 200)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="worker processes of the LocalCluster (default: one per core)")
    ap.add_argument("--spread", type=float, default=0.2,
                    help="plant parameters within ±spread of their defaults (default 0.2)")
    ap.add_argument("--sampling", choices=["uniform", "lhs"], default="uniform")
    ap.add_argument("--seed", type=int, default=1, help="the study's seed (default 1)")
    ap.add_argument("--noise", choices=["on", "off"], default="on",
                    help="angle-encoder noise on the HardwareAdapter, seeded per run (default on)")
    ap.add_argument("--vary", action="append", default=[], metavar="C.P=LO:HI",
                    help="also draw parameter P of instance C within [LO, HI] (repeatable)")
    ap.add_argument("--set", action="append", default=[], metavar="C.P=V",
                    help="set a parameter in every run (repeatable)")
    ap.add_argument("--override", action="append", default=[], metavar="R:C.P=V",
                    help="set a parameter in run R only (repeatable): probe a suspect point")
    ap.add_argument("--fmu", action="append", default=[], metavar="COMPONENT=PATH",
                    help="an FMU of your own in a component's place, in every run (repeatable); an "
                         "assistController puts the assist's place into Case 1")
    ap.add_argument("--assist-file", type=Path, default=None, metavar="FILE",
                    help="an assistance law (assist.toml of eps-calibrate) in every run; in Case 1 it puts "
                         "the assist's place in")
    ap.add_argument("--fmi", type=int, choices=[2, 3], default=2)
    ap.add_argument("--master", choices=MASTERS, default="native",
                    help="native (default): the compiled master, eps-run; fmpy: the fmpy master (the same rows)")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="an existing cluster, tcp://host:port")
    ap.add_argument("--resume", action="store_true", help="continue the study in --out, skipping its rows")
    ap.add_argument("--rerun", type=int, metavar="R", help="run row R alone, print it and compare it with the table")
    ap.add_argument("--report", action="store_true",
                    help="no runs: print the summary and redraw the plots of the study in --out")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--no-plots", action="store_true",
                    help="the table and the summary only (a headless batch); --report draws the plots later")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "montecarlo")
    args = ap.parse_args(argv)
    out = args.out
    if args.report:
        return report(out)

    if args.rerun is not None:
        given = study_from(args) if not (out / "study.json").exists() else None
        row, stored = rerun(out, args.rerun, given, args.master)
        print(f"run {args.rerun} alone:")
        for k, v in row.items():
            print(f"  {k:32s} {v!r}")
        if stored is None:
            print("(no table row to compare with)")
            return row
        diff = [k for k in row if k != "wallTime" and not same(row[k], stored.get(k))]
        if diff:
            print(f"differs from {out / 'runs.csv'} in: {', '.join(diff)}")
            raise SystemExit(1)
        print(f"identical to row {args.rerun} of {out / 'runs.csv'} (all columns but wallTime)")
        return row

    study = study_from(args)
    try:
        validate(study)
    except ValueError as x:
        raise SystemExit(f"montecarlo: {x}") from None
    study.fmus = fmu_digest(study.case, study.fmi, study.own, bool(study.assist))
    out.mkdir(parents=True, exist_ok=True)
    table = out / "runs.csv"
    done: set[int] = set()
    if args.resume:
        old = load_study(out)
        if old is None:
            raise SystemExit(f"--resume: {out / 'study.json'} is missing (no study to continue)")
        if {k: getattr(old, k) for k in SETTINGS} != {k: getattr(study, k) for k in SETTINGS}:
            changed = [k for k in SETTINGS if getattr(old, k) != getattr(study, k)]
            raise SystemExit(f"--resume: the study in {out} has other settings ({', '.join(changed)}: "
                             f"{', '.join(repr(getattr(old, k)) for k in changed)})")
        if old.fmus != study.fmus:
            raise SystemExit(f"--resume: the FMUs changed since the study in {out} began; "
                             "its rows would mix two builds")
        if table.exists():
            text = table.read_text()
            if text and not text.endswith("\n"):
                # a process killed in the middle of a row leaves a part of it: drop that part
                table.write_text(text[:text.rfind("\n") + 1])
                print(f"resuming: dropped an incomplete last line of {table}")
            try:
                done = {r["run"] for r in read_rows(table)}
            except (ValueError, KeyError) as x:
                raise SystemExit(f"--resume: {table} does not read as this study's table ({x})") from None
    elif table.exists():
        raise SystemExit(f"{table} exists: pass --resume to continue that study, or choose another --out")
    (out / "study.json").write_text(json.dumps(asdict(study), indent=1) + "\n")

    nominal = nominal_values(study)
    tasks = [t for t in plan(study, nominal, args.master) if t["run"] not in done]
    if done:
        print(f"resuming: {len(done)} rows in {table}, {len(tasks)} to run")
    marks = {"settings": time.perf_counter() - began}
    mark = time.perf_counter()
    client, cluster = connect(args.scheduler, args.workers, args.master)
    marks["cluster"] = time.perf_counter() - mark
    try:
        n_workers = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        where = args.scheduler or (f"a LocalCluster of {args.workers} worker threads (each with its eps-run)"
                                   if args.master == "native" else f"a LocalCluster of {args.workers} worker processes")
        print(f"{title(study.case)}: {len(tasks)} runs on {where} ({n_workers} workers)")
        try:
            mark = time.perf_counter()
            wall = execute(study, tasks, client, out, progress=not args.no_progress)
            # the workers' files (a cluster of processes) before the first task
            marks["shipping"] = time.perf_counter() - mark - wall
        except KeyboardInterrupt:
            rows = len(read_rows(table)) if table.exists() else 0
            raise SystemExit(f"interrupted: {rows} rows in {table}; --resume continues") from None
    finally:
        # a worker's last heartbeat can race the scheduler's shutdown: not worth a traceback
        import logging

        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        mark = time.perf_counter()
        client.close()
        if cluster is not None:
            cluster.close()
        marks["closing"] = time.perf_counter() - mark
    mark = time.perf_counter()
    rows = sort_table(table)
    rate = len(tasks) / wall if wall > 0 else math.inf
    nominal_row = nominal_run(study, out, args.master)
    marks["nominal"] = time.perf_counter() - mark
    print(f"{len(tasks)} runs in {wall:.1f} s: {rate:.3f} runs/s with {n_workers} workers")
    mark = time.perf_counter()
    print(summary(study, rows, nominal_row))
    if args.no_plots:
        print(f"wrote {table} (no plots: --report --out {out} draws them)")
    else:
        plot(study, rows, nominal, out, nominal_row)
        print(f"wrote {table}, {out / 'histograms.png'}, {out / 'sensitivity.png'}, {out / 'outcomes.png'}")
    marks["report"] = time.perf_counter() - mark
    print("time: " + ", ".join(f"{k} {v:.2f} s" for k, v in
                              {**marks, "runs": wall}.items()) + " (the interpreter's start and imports before)")
    return rows, rate


if __name__ == "__main__":
    main()
