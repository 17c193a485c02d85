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

import json
import time
from dataclasses import asdict
from pathlib import Path


from eps import law as lawfile
from eps.calibrate_report import fmt, point_params, report
from eps.calibrate_search import KNOBS, Evaluator, Settings, boost_table, search, shipped_point
from eps.calibrate_targets import FAILED, TargetsError, loss_of, meets, onCentre_figures, read_targets
from eps.cli import OUTPUT, RUN, STUDY, group, parser

# the parts, under this module's names (calibrate.read_targets, calibrate.KNOBS, …)
__all__ = ["FAILED", "KNOBS", "TargetsError", "boost_table", "loss_of", "main", "meets", "onCentre_figures",
           "read_targets", "shipped_point"]

# ---- the command -------------------------------------------------------------------------

def main(argv=None):
    ap = parser(__doc__, epilog="docs/calibration.md: the targets, what is tuned, how to read the report")
    group(ap, STUDY).add_argument("--targets", type=Path, required=True, help="the targets file (TOML)")
    group(ap, OUTPUT).add_argument("--out", type=Path, required=True, help="where the law and the report go; a second call continues")
    group(ap, STUDY).add_argument("--workers", type=int, default=2, help="evaluations in parallel (threads, default 2)")
    group(ap, STUDY).add_argument("--budget", type=int, default=300, help="laws to evaluate at most (default 300)")
    group(ap, STUDY).add_argument("--population", type=int, default=12, help="laws per generation of the search (default 12)")
    group(ap, STUDY).add_argument("--seed", type=int, default=1, help="the search's seed (default 1)")
    group(ap, STUDY).add_argument("--robust", type=int, default=0, metavar="DRAWS", help="run the final law over this many plant draws")
    group(ap, STUDY).add_argument("--spread", type=float, default=0.1, help="the draws' spread, a fraction of each default (0.1)")
    group(ap, STUDY).add_argument("--robust-objective", choices=["nominal", "worst"], default="nominal",
                    help="calibrate on the nominal plant (default), or for the worst of the draws")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, OUTPUT).add_argument("--no-progress", action="store_true")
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
        from eps import montecarlo_study

        study = montecarlo_study.Study(case=1, fmi=args.fmi, runs=args.robust, seed=args.seed, spread=args.spread,
                                 noise="off")
        draws = [t["params"]["plant"] for t in montecarlo_study.plan(study, montecarlo_study.nominal_values(study))]

    from eps.montecarlo_cluster import connect

    client, cluster = connect(None, args.workers, "native")
    ev = Evaluator(settings, out, client, draws if args.robust_objective == "worst" else [], args.budget,
                   progress=not args.no_progress)
    try:
        try:
            x, loss, generations = search(settings, ev, args.budget, args.population)
            robust_rows = None
            if args.robust:
                # the final law over the draws: rows too (numbered 0), replayed by a second call
                robust = Evaluator(settings, out, client, draws, args.robust, progress=False, cache=ev.cache)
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
