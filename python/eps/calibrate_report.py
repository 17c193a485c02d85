"""eps-calibrate's report (calibrate.py): each target reached or not and by how much, what
holds an unmet one back, the law's figures in every scenario before and after, the
on-centre loops overlaid, and the robust bands over plant draws."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from eps import law as lawfile
from eps.calibrate_search import KNOBS, Evaluator, Settings, figure_names, law_of, run_scenarios, shipped_point
from eps.calibrate_targets import SCENARIOS, describe, meets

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
