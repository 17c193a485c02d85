"""The Monte Carlo study on Dask (python/eps/montecarlo.py): a small study end to end
on a LocalCluster, rows rerun alone, a deliberately unstable draw, resuming on a cluster
started separately (`dask scheduler` + `dask worker`), and the checks on its settings."""

import csv
import math
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import eps
from eps import montecarlo, montecarlo_cluster
from eps import parking

SCRIPT = Path(montecarlo.__file__)
PY = sys.executable
UNSTABLE = 5          # the run whose load PI gain is set 50 times too high
N = 8


def cli(*args, check=True, **kw):
    p = subprocess.run([PY, str(SCRIPT), *map(str, args)], capture_output=True, text=True, timeout=600, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"montecarlo {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    return p


def table(path: Path) -> list[dict]:
    """runs.csv read here with the csv module (not the script's reader)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def numbers(row: dict) -> dict:
    """Every column but the wall time, numbers as floats (NaN compares equal to NaN)."""
    out = {}
    for k, v in row.items():
        if k == "wallTime":
            continue
        try:
            x = float(v)
            out[k] = "nan" if math.isnan(x) else x
        except ValueError:
            out[k] = v
    return out


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc") / "study"
    p = cli("--runs", N, "--workers", 2, "--out", out, "--no-progress",
            "--override", f"{UNSTABLE}:loadController.proportionalGain=5")
    print(p.stdout)
    return out, p.stdout


def test_every_row_is_present_with_its_draw(study):
    out, stdout = study
    rows = table(out / "runs.csv")
    assert [int(r["run"]) for r in rows] == list(range(N))
    for col in ["run", "seed", *montecarlo.PLANT, "driverTorqueEstimateRms", "rackForceEstimateRms",
                "rackForceTrackingRms", "diverged", "reason", "wallTime"]:
        assert col in rows[0], col
    assert len({r["seed"] for r in rows}) == N
    # the draws: within ±20 % of the EpsPlant FMU's defaults, read from its description
    start = eps.start_values("EpsPlant")
    dev = np.array([[float(r[n]) / start[n] - 1.0 for n in montecarlo.PLANT] for r in rows])
    assert np.all(np.abs(dev) <= 0.2)
    assert np.all(np.ptp(dev, axis=0) > 0.1)  # and spread over the range, each parameter
    ok = [r for r in rows if r["outcome"] == "ok"]
    assert len(ok) == N - 1
    for r in ok:
        assert r["diverged"] == "False" and float(r["wallTime"]) > 0.0
        # the estimates err more than nominally (0.285 N·m) but the loop holds
        assert 0.2 < float(r["driverTorqueEstimateRms"]) < 10.0
        assert float(r["rackForceTrackingRms"]) < 0.3
    assert f"{N} runs in" in stdout
    for name in ("histograms.png", "sensitivity.png", "outcomes.png", "nominal.csv", "study.json"):
        assert (out / name).stat().st_size > 0, name


def test_an_unstable_draw_is_a_diverged_row_with_its_reason(study):
    out, stdout = study
    row = table(out / "runs.csv")[UNSTABLE]
    assert row["outcome"] == "diverged" and row["diverged"] == "True"
    assert "rackForceError" in row["reason"] and "outside ±4000" in row["reason"]
    assert 0.5 <= float(row["divergedAt"]) < parking.STOP
    assert math.isnan(float(row["driverTorqueEstimateRms"]))
    assert f"run {UNSTABLE} (seed {row['seed']}) diverged" in stdout


@pytest.mark.parametrize("run", [2, UNSTABLE])
def test_a_row_rerun_alone_from_its_seed_is_identical(study, run):
    out, _ = study
    p = cli("--rerun", run, "--out", out)
    assert f"identical to row {run}" in p.stdout, p.stdout
    # and independently of the script's own comparison
    again, _ = montecarlo.rerun(out, run)
    stored = table(out / "runs.csv")[run]
    assert numbers({k: str(v) for k, v in again.items()}) == numbers(stored)


def test_the_nominal_point_is_the_parking_run(study):
    """With no spread and no noise, a run is Case 1 as parking.py prints it."""
    out, _ = study
    r, _ = parking.run("nominal", 2)
    e = parking.errors(r)
    nominal = table(out / "nominal.csv")[0]
    for col, key in montecarlo.Study().metrics().items():
        assert float(nominal[col]) == e[key], col
    plan = montecarlo.plan(montecarlo.Study(runs=3, spread=0.0, noise="off"),
                           montecarlo.nominal_values(montecarlo.Study()))
    for task in plan:
        row = montecarlo.run_row(task)
        assert row["outcome"] == "ok"
        assert all(row[col] == e[key] for col, key in montecarlo.Study().metrics().items())


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_resuming_on_a_separately_started_cluster(study, tmp_path):
    """A `dask scheduler` and a `dask worker` started here, the worker in an empty folder:
    the study's code and FMUs reach it through the plugin, which loads the shipped `eps`
    package in place of the one installed in the venv.
    The study is cut to 3 rows and resumed there; the table is the LocalCluster's."""
    out, _ = study
    resumed = tmp_path / "resumed"
    resumed.mkdir()
    (resumed / "study.json").write_bytes((out / "study.json").read_bytes())
    full = (out / "runs.csv").read_text().splitlines(keepends=True)
    (resumed / "runs.csv").write_text("".join(full[:4]))
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(PY).parent / "dask")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 text=True, env=env, cwd=tmp_path)
    workdir = tmp_path / "worker"
    workdir.mkdir()
    worker = None
    try:
        worker = subprocess.Popen([dask, "worker", address, "--host", "127.0.0.1", "--nworkers", "1",
                                   "--nthreads", "1", "--no-dashboard", "--local-directory", str(workdir)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                  env=env, cwd=workdir)
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(1, timeout=60)
        p = cli("--runs", N, "--out", resumed, "--resume", "--scheduler", address, "--no-progress", "--no-plots",
                "--override", f"{UNSTABLE}:loadController.proportionalGain=5")
        print(p.stdout)
        assert f"resuming: 3 rows in {resumed / 'runs.csv'}, {N - 3} to run" in p.stdout
        assert f"on {address} (1 workers)" in p.stdout
        got = [numbers(r) for r in table(resumed / "runs.csv")]
        want = [numbers(r) for r in table(out / "runs.csv")]
        assert got == want
        # the worker ran from its own copy of the bundle: the FMUs and the `eps` package the
        # plugin loaded in place of the one installed in the venv
        assert any(workdir.rglob("EpsPlant.fmu"))
        with Client(address, timeout="30s") as c:
            files = c.run(lambda: sorted(str(getattr(m, "__file__", "")) for name, m in sys.modules.items()
                                         if name == "eps" or name.startswith("eps.")))
        [loaded] = files.values()
        names = {Path(f).relative_to(workdir).parts[-3:] for f in loaded if f.startswith(str(workdir))}
        assert len(names) == len(loaded), loaded
        assert {("python", "eps", "__init__.py"), ("python", "eps", "parking.py")} <= names, names
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                proc.terminate()
                try:
                    proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    proc.kill()


def test_uniform_draws_belong_to_their_run_and_the_hypercube_fills_its_strata():
    a = montecarlo.draws(montecarlo.Study(runs=5, seed=3))
    b = montecarlo.draws(montecarlo.Study(runs=20, seed=3))
    assert np.array_equal(a, b[:5])  # a row does not depend on how many runs the study has
    assert not np.array_equal(a, montecarlo.draws(montecarlo.Study(runs=5, seed=4)))
    n = 50
    h = montecarlo.draws(montecarlo.Study(runs=n, seed=3, sampling="lhs", vary={"observer.columnPole1": [-12, -6]}))
    assert h.shape == (n, len(montecarlo.PLANT) + 1)
    for j in range(h.shape[1]):
        assert sorted(np.floor(h[:, j] * n).astype(int)) == list(range(n))


def test_a_varied_parameter_is_drawn_within_its_range_and_recorded():
    s = montecarlo.Study(runs=6, vary={"observer.columnPole1": [-12.0, -6.0]}, set={"loadController.integralGain": 3.0})
    montecarlo.validate(s)
    tasks = montecarlo.plan(s, montecarlo.nominal_values(s))
    poles = [t["columns"]["observer.columnPole1"] for t in tasks]
    assert all(-12.0 <= x <= -6.0 for x in poles) and len(set(poles)) == 6
    assert all(t["params"]["observer"]["columnPole1"] == t["columns"]["observer.columnPole1"] for t in tasks)
    assert all(t["params"]["loadController"]["integralGain"] == 3.0 for t in tasks)
    assert "observer.columnPole1" in s.columns()


@pytest.mark.parametrize("args, message", [
    (["--vary", "observer.columnPol=-2:-1"], "observer has no numeric parameter 'columnPol'"),
    (["--vary", "observr.columnPole1=-12:-6"], "no instance 'observr' in Case 1"),
    (["--vary", "observer.columnPole1=-6:-12"], "LOW must be below HIGH"),
    (["--vary", "observer.columnPole1=-12:1"], "'observer.columnPole1' = 1.0: allowed [-10000, -0.001]"),
    (["--vary", "plant.rackMass=30:40"], "drawn within --spread already"),
    (["--set", "loadController.proportionalGain=-1"], "allowed [0, 1000]"),
    (["--override", "9:loadController.proportionalGain=5"], "there are runs 0 to 7"),
    (["--override", "x:loadController.proportionalGain=5"], "expected RUN:COMPONENT.PARAMETER=VALUE"),
    (["--spread", "1.5"], "spread 1.5: allowed [0, 1)"),
    (["--set", "loadController.proportionalGain=fast"], "'fast' is not a number"),
    (["--case", "weave"], "'weave': allowed 1, 2, 3, parking, cornering, on-centre"),
    (["--case", "on-centre", "--set", "loadControler.proportionalGain=1"],
     "no instance 'loadControler' in the on-centre weave test"),
])
def test_bad_settings_are_refused_before_any_run(tmp_path, args, message):
    p = cli("--runs", N, "--out", tmp_path / "x", *args, check=False)
    assert p.returncode != 0 and message in p.stderr, p.stderr
    assert not (tmp_path / "x" / "runs.csv").exists()


def test_a_finished_study_is_not_overwritten_and_resume_needs_the_same_settings(study, tmp_path):
    out, _ = study
    p = cli("--runs", N, "--out", out, check=False)
    assert p.returncode != 0 and "pass --resume" in p.stderr
    p = cli("--runs", N, "--out", out, "--resume", "--seed", 2, check=False)
    assert p.returncode != 0 and "other settings (seed, override" in p.stderr, p.stderr
    p = cli("--runs", N, "--out", tmp_path / "none", "--resume", check=False)
    assert p.returncode != 0 and "no study to continue" in p.stderr


def test_a_cornering_study(tmp_path):
    """--case 2: the same rows on Case 2 (systems/cornering.toml), the path columns too,
    here with the study's own options choosing the neuromuscular driver (--set
    driver.driverMode=3) and putting the assist in the loop (any AssistController value:
    its boostScale, the shipped curve as it is). Both drawn runs take the track within the
    path bounds with an assisted driver's torque (unassisted it peaks at 8-10 N·m), and the
    nominal point is cornering.run with the same values."""
    from eps import cornering

    out = tmp_path / "c2"
    p = cli("--case", 2, "--runs", 2, "--workers", 2, "--out", out, "--no-progress", "--no-plots",
            "--set", "driver.driverMode=3", "--set", "assistController.boostScale=1")
    print(p.stdout)
    # --no-plots: the table, the nominal point and the summary, no figure
    assert "no plots: --report" in p.stdout and not list(out.glob("*.png"))
    rows = table(out / "runs.csv")
    assert [r["outcome"] for r in rows] == ["ok", "ok"], rows
    for r in rows:
        assert float(r["trackDistance"]) >= cornering.TRACK_LENGTH - 1.0
        assert float(r["lateralErrorMax"]) < 0.5
        assert float(r["driverTorqueMax"]) < 4.0
    r, _ = cornering.run("nominal", 2, params={"driver": {"driverMode": 3}, "assistController": {"boostScale": 1.0}})
    assert "assistCurrentReference" in r
    e = cornering.errors(r)
    nominal = table(out / "nominal.csv")[0]
    for col, key in montecarlo.Study(case=2).metrics().items():
        assert float(nominal[col]) == e[key], col


def test_an_on_centre_study(tmp_path):
    """--case on-centre: the weave test's figures as the rows' outcomes, here for the shipped
    curve (--set assistController.boostScale=1 puts it in). Each run searches its own
    amplitude for 2 m/s²; a row rerun alone is the table's, and the nominal point is
    on_centre.measure with the same values."""
    from eps import on_centre

    out = tmp_path / "oc"
    p = cli("--case", "on-centre", "--runs", 2, "--workers", 2, "--out", out, "--no-progress", "--no-plots",
            "--set", "assistController.boostScale=1")
    print(p.stdout)
    assert "The on-centre weave test, 2 runs" in p.stdout
    rows = table(out / "runs.csv")
    assert [r["outcome"] for r in rows] == ["ok", "ok"], rows
    for r in rows:
        assert float(r["lateralAccelerationPeak"]) == pytest.approx(2.0, abs=0.04)
        # the plant's draws move the feel, not the car: the sensitivity stays within 10 %
        assert 0.2 < float(r["steeringSensitivity"]) < 0.27
    _, f, _, _ = on_centre.measure(2, params={"assistController": {"boostScale": 1.0}})
    nominal = table(out / "nominal.csv")[0]
    for col in on_centre.FIGURES:
        assert float(nominal[col]) == f[col], col
    q = cli("--rerun", 1, "--out", out)
    assert "identical to row 1" in q.stdout


def test_the_sensitivity_index_sees_a_v_shaped_dependence():
    """An error that grows with |x| either way (as with the torsion-bar stiffness) has no
    correlation with x, but x explains most of its variance; an unrelated parameter
    explains about (bins − 1) / N of it."""
    rng = np.random.default_rng(5)
    n = 200
    x1, x2 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    rows = [{"a": a, "b": b, "y": abs(a) + 0.05 * rng.standard_normal()} for a, b in zip(x1, x2)]
    s1, s2 = montecarlo.sensitivities(rows, "y", ["a", "b"])
    assert abs(np.corrcoef(x1, [r["y"] for r in rows])[0, 1]) < 0.2
    assert s1 > 0.9 and s2 < 0.12
    assert math.isnan(montecarlo.sensitivities([{"a": 1.0, "y": 1.0}] * 30, "y", ["a"])[0])


def test_a_value_an_fmu_refuses_is_an_error_row_with_the_fmu_message():
    """What validation lets through and an FMU refuses (here a value written straight into
    a task) ends as a row: outcome error, the FMU's own message as the reason."""
    s = montecarlo.Study(runs=1)
    task = montecarlo.plan(s, montecarlo.nominal_values(s))[0]
    task["params"]["observer"] = {"columnPole1": 5.0}
    row = montecarlo.run_row(task)
    assert row["outcome"] == "error" and not row["diverged"]
    assert "'columnPole1'" in row["reason"] and "out of range" in row["reason"], row["reason"]
    assert math.isnan(row["driverTorqueEstimateRms"])


def test_a_task_that_raises_on_its_worker_is_an_error_row(tmp_path, monkeypatch):
    """A task that never returns a row (its worker raises, as a lost worker would) is
    still written, as outcome error with the exception as the reason; the other rows
    are unaffected."""
    s = montecarlo.Study(runs=2)
    tasks = montecarlo.plan(s, montecarlo.nominal_values(s))
    real = montecarlo.run_row

    def flaky(task):
        if task["run"] == 1:
            raise RuntimeError("worker went away")
        return real(task)

    # threads of this process: the patched function is the one the workers call
    monkeypatch.setattr(montecarlo_cluster, "run_row", flaky)
    client, cluster = montecarlo.connect(None, 2, "native")
    try:
        montecarlo.execute(s, tasks, client, tmp_path, progress=False)
    finally:
        client.close()
        cluster.close()
    rows = {int(r["run"]): r for r in table(tmp_path / "runs.csv")}
    assert sorted(rows) == [0, 1]
    assert rows[1]["outcome"] == "error" and rows[1]["reason"] == "RuntimeError: worker went away"
    assert all(math.isnan(float(rows[1][k])) for k in s.metrics()), rows[1]
    assert rows[0]["outcome"] == "ok", rows[0]


def test_ctrl_c_stops_the_study_cleanly_and_resume_completes_it(study, tmp_path):
    """SIGINT to the whole process group, as Ctrl-C in a terminal, once two rows are
    written: the study stops with a message and no worker traceback; --resume runs the
    rest, and the table is the uninterrupted study's."""
    from interrupt import interrupted

    out, _ = study
    cut = tmp_path / "cut"
    args = ["--runs", N, "--workers", 2, "--out", cut, "--no-progress", "--no-plots",
            "--override", f"{UNSTABLE}:loadController.proportionalGain=5"]
    code, stdout, stderr = interrupted([PY, SCRIPT, *args], cut, "runs.csv", 2)
    assert code == 1, (stdout, stderr)
    assert "interrupted:" in stderr and "--resume continues" in stderr
    assert "Traceback" not in stderr, stderr
    written = len(table(cut / "runs.csv"))
    assert 2 <= written < N
    q = cli(*args, "--resume")
    assert f"resuming: {written} rows in {cut / 'runs.csv'}, {N - written} to run" in q.stdout
    assert [numbers(r) for r in table(cut / "runs.csv")] == [numbers(r) for r in table(out / "runs.csv")]


def test_the_scenario_hooks_refuse_what_they_cannot_apply():
    from eps import cornering

    with pytest.raises(ValueError, match=r"params for \['vehicle'\]: not an instance"):
        parking.run("nominal", 2, stop=0.01, params={"vehicle": {"mass": 1.0}})
    with pytest.raises(ValueError, match=r"params for \['hardwareAdapter'\]"):
        parking.run("nominal", 2, stop=0.01, adapter="none", params={"hardwareAdapter": {}})
    with pytest.raises(ValueError, match="provided for the in-process adapters"):
        parking.run("nominal", 2, adapter="udp", limits={"rackPosition": 0.08})
    with pytest.raises(ValueError, match="limit on 'yaw': not a recorded signal"):
        cornering.run("nominal", 2, stop=0.01, limits={"yaw": 1.0})
    with pytest.raises(ValueError, match="params for 'pilot': not a component"):
        cornering.run("nominal", 2, stop=0.01, params={"pilot": {}})


def process_tree(pid: int) -> set[int]:
    """`pid` and its descendants, from /proc."""
    children: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                ppid = int(Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d))
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        out.add(p)
        todo += children.get(p, [])
    return out


@pytest.mark.parametrize("master", ["native", "fmpy"])
def test_the_studys_cluster_listens_on_loopback_only(master):
    """Dask starts HTTP servers even without a dashboard, on every interface by default:
    the study's LocalCluster (threads or processes) keeps every socket on 127.0.0.1."""
    client, cluster = montecarlo.connect(None, 2, master)
    try:
        pids = process_tree(os.getpid())
        lines = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout.splitlines()
        mine = [ln.split()[3] for ln in lines if any(f"pid={p}," in ln for p in pids)]
    finally:
        client.close()
        cluster.close()
    assert len(mine) >= 2, lines
    assert all(a.startswith("127.0.0.1:") for a in mine), mine


def test_the_summary_says_when_the_sensitivity_indices_are_rough(study):
    """Below 100 ok runs the index has fewer than 5 bins: the summary says so, with the
    bins and the score of a parameter that does not matter."""
    from eps import montecarlo_report

    out, _ = study
    s = montecarlo.load_study(out)
    rows = montecarlo.read_rows(out / "runs.csv")
    ok = [r for r in rows if r["outcome"] == "ok"]
    text = montecarlo_report.summary(s, rows)
    assert len(ok) < montecarlo_report.TRUSTED_RUNS
    assert f"note: {len(ok)} ok runs give 2 bins of about {len(ok) // 2} runs" in text, text
    assert f"an idle parameter scores about {1 / len(ok):.2f}" in text
    many = [dict(r, run=i) for i in range(15) for r in ok][:120]
    assert "note:" not in montecarlo_report.summary(s, many)
