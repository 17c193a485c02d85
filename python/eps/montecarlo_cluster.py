"""A Monte Carlo study's runs on a Dask cluster: a LocalCluster of threads (the compiled
master) or processes (the fmpy master), or a scheduler of one's own; the worker plugin that
ships the package, the descriptions, the FMUs and eps-run to workers that lack them; the
tasks submitted and each row appended as it completes."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path


from eps.fmu import ROOT
from eps.montecarlo_study import Study, encode, run_row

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

    # the study's functions (run_row) travel by value: workers import only what the plugin ships
    cloudpickle.register_pickle_by_value(sys.modules[run_row.__module__])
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


def completed(client, function, tasks: list, keys: list[str] | None = None):
    """(task, result, error) of each task as it completes on the cluster (error: the
    exception of a lost worker or a cancelled task, else None); the tasks left are
    cancelled when the caller stops. `keys`: the futures' keys (default: fresh ones)."""
    from distributed import as_completed

    futures = {(client.submit(function, t, key=k, retries=0) if k else client.submit(function, t, pure=False)): t
               for t, k in zip(tasks, keys or [None] * len(tasks))}
    try:
        # results gathered on the client's loop, not by fut.result() here: a Ctrl-C then
        # lands in a plain queue wait, never inside distributed's sync(), whose cancel
        # callback fails (and logs a traceback) when interrupted before it starts
        for fut, result in as_completed(futures, with_results=True, raise_errors=False):
            if fut.status == "finished":
                yield futures[fut], result, None
            else:
                yield futures[fut], None, result[1] if isinstance(result, tuple) else result
    finally:
        client.cancel(list(futures))


def execute(study: Study, tasks: list[dict], client, out: Path, progress: bool = True) -> float:
    """Runs the tasks on the cluster, appending each row to out/runs.csv as it completes;
    returns the wall time."""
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
        keys = [f"eps-run-{tag}-{t['run']}" for t in tasks]
        bar, bad = None, 0
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(tasks), unit="run", file=sys.stderr, dynamic_ncols=True)
        try:
            for t, row, x in completed(client, run_row, tasks, keys):
                if x is not None:  # a lost worker, a cancelled task: a row too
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
    return time.perf_counter() - wall


def in_process(client) -> bool:
    """Whether the client's workers are threads of this process (a LocalCluster without
    processes)."""
    cluster = getattr(client, "cluster", None)
    return cluster is not None and not getattr(cluster, "processes", True)
