"""Monte Carlo robustness study of the paper's Case 1 (parking) or Case 2 (cornering), or of
the on-centre weave test's steering-feel figures (`--case on-centre`, on_centre.py), on a
Dask cluster: N closed-loop runs over a set of plant parameters drawn about their
defaults, one summary row per run.

Each run draws the seven plant parameters of the paper's uncertainty study (docs/sources.md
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
import json
import math
import os
import time
from dataclasses import asdict
from pathlib import Path


from eps.cli import BLOCKS, LAW, OUTPUT, RUN, STUDY, group, parser
from eps.fmu import ROOT
from eps.system import MASTERS
from eps.montecarlo_cluster import connect, execute
from eps.montecarlo_report import plot, report, sensitivities, summary
from eps.montecarlo_study import (CASES, LIMITS, LIMITS_FROM, PLANT, SETTINGS, Study, draws, drop_partial_line,
                                  fmu_digest, load_study,
                                  nominal_run, nominal_values, plan, read_rows, rerun, run_row, sort_table, title,
                                  validate)

# the study's parts, under this module's names (montecarlo.Study, montecarlo.run_row, …)
__all__ = ["LIMITS", "LIMITS_FROM", "PLANT", "Study", "connect", "draws", "execute", "main", "nominal_values", "plan",
           "read_rows", "rerun", "run_row", "same", "sensitivities", "validate"]

# ---- command line ------------------------------------------------------------------------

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


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


def main(argv=None):
    began = time.perf_counter()
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--case", type=case_number, default=1, metavar="CASE",
                    help="1 or parking (default), 2 or cornering, on-centre (or 3): the weave test's figures")
    group(ap, STUDY).add_argument("--runs", type=int, default=200, help="number of runs N (default 200)")
    group(ap, STUDY).add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="worker processes of the LocalCluster (default: one per core)")
    group(ap, STUDY).add_argument("--spread", type=float, default=0.2,
                    help="plant parameters within ±spread of their defaults (default 0.2)")
    group(ap, STUDY).add_argument("--sampling", choices=["uniform", "lhs"], default="uniform")
    group(ap, STUDY).add_argument("--seed", type=int, default=1, help="the study's seed (default 1)")
    group(ap, RUN).add_argument("--noise", choices=["on", "off"], default="on",
                    help="angle-encoder noise on the HardwareAdapter, seeded per run (default on)")
    group(ap, STUDY).add_argument("--vary", action="append", default=[], metavar="C.P=LO:HI",
                    help="also draw parameter P of instance C within [LO, HI] (repeatable)")
    group(ap, BLOCKS).add_argument("--set", "--param", dest="set", action="append", default=[], metavar="C.P=V",
                    help="set a parameter in every run (repeatable)")
    group(ap, STUDY).add_argument("--override", action="append", default=[], metavar="R:C.P=V",
                    help="set a parameter in run R only (repeatable): probe a suspect point")
    group(ap, BLOCKS).add_argument("--fmu", action="append", default=[], metavar="COMPONENT=PATH",
                    help="an FMU of your own in a component's place, in every run (repeatable); an "
                         "assistController puts the assist's place into Case 1")
    group(ap, LAW).add_argument("--assist-file", type=Path, default=None, metavar="FILE",
                    help="an assistance law (assist.toml of eps-calibrate) in every run; in Case 1 it puts "
                         "the assist's place in")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, RUN).add_argument("--master", choices=MASTERS, default="native",
                    help="native (default): the compiled master, eps-run; fmpy: the fmpy master (the same rows)")
    group(ap, STUDY).add_argument("--scheduler", metavar="ADDRESS", help="an existing cluster, tcp://host:port")
    group(ap, STUDY).add_argument("--resume", action="store_true", help="continue the study in --out, skipping its rows")
    group(ap, STUDY).add_argument("--rerun", type=int, metavar="R", help="run row R alone, print it and compare it with the table")
    group(ap, OUTPUT).add_argument("--report", action="store_true",
                    help="no runs: print the summary and redraw the plots of the study in --out")
    group(ap, OUTPUT).add_argument("--no-progress", action="store_true", help="no progress bar")
    group(ap, OUTPUT).add_argument("--no-plots", action="store_true",
                    help="the table and the summary only (a headless batch); --report draws the plots later")
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "montecarlo")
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
            if drop_partial_line(table):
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
