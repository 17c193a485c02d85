"""A Monte Carlo study's results: the summary of its rows, the sensitivity indices, the
histograms and the sensitivity plots, and the report of a finished study from its files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from eps.montecarlo_study import LABELS, PLANT, SHOWN, Study, load_study, nominal_values, read_rows, title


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
            if len(ok) < TRUSTED_RUNS:
                b = bins_for(len(ok))
                lines.append(f"note: {len(ok)} ok runs give {b} bins of about {len(ok) // b} runs: the indices "
                             f"above are rough (an idle parameter scores about {(b - 1) / len(ok):.2f}, and a "
                             f"strong one may score far from its value in a larger study); {TRUSTED_RUNS} runs "
                             f"or more give {bins_for(TRUSTED_RUNS)} bins of 20")
    for r in rows:
        if r["outcome"] != "ok":
            lines.append(f"run {r['run']} (seed {r['seed']}) {r['outcome']}: {r['reason']}")
    return "\n".join(lines)


def short(name: str) -> str:
    """A column label of at most 8 characters: initials of the camel-case words."""
    base = name.split(".")[-1]
    words = [base[0]] + [c for c in base[1:] if c.isupper()]
    return "".join(words).lower()[:8] if len(base) > 8 else base


# the sensitivity index bins its runs in groups of about 20 (2 to 10 bins); below this many
# runs it has fewer than 5 bins, and the summary says the indices are rough
TRUSTED_RUNS = 100


def bins_for(runs: int) -> int:
    return max(2, min(10, runs // 20))


def sensitivities(rows: list[dict], col: str, names: list[str]) -> list[float]:
    """First-order sensitivity index of `col` to each parameter: the share of its variance
    that the parameter explains alone, Var(E[y | x]) / Var(y), with E[y | x] the mean over
    equal-count bins of x. Unlike a correlation it sees an error that grows with |x| either
    way. A parameter that does not matter scores about (bins − 1) / N (0.045 at N = 200)."""
    y = np.array([r[col] for r in rows])
    var = float(np.sum((y - y.mean()) ** 2))
    bins = bins_for(len(rows))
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
