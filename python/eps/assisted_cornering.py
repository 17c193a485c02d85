"""Case 2 under assistance laws, with both drivers: the paper's two-point visual driver
(`pathFollowing`, the nominal set's) and the neuromuscular driver (`pathFollowingNeuromuscular`:
a preview path controller giving an angle demand to a neuromuscular arm), each with one set
of its parameters, on the rig of systems/assisted_cornering.toml (nominal, load motor; the
driver's mode and step as each driver needs):

* laws: assist off; the shipped boost curve; the curve with boostScale 2; a linear boost of
  G = 1 and G = 3 (a table written into --out), all on the torque sensor; and the shipped
  curve on the virtual torque sensor (the torsion-bar torque of the Observer's state
  estimate, with the Observer at 1 ms: the rig's `virtual` set, eps.rig.VIRTUAL_SENSOR_OBSERVER);
* FrontAssembly's rack friction smoothed over the nominal set's 20 mm/s, and over the FMU's
  own default of 2 mm/s.

For each run: whether the track is completed, and after 3 s the lateral error (max, rms), the
steering-wheel angle band-passed to 0.3-1.5 Hz (rms, the weave) and the driver's torque
(rms, max); a run 1.5 m off the path stops there (`lost`). Written: results.json, a Markdown
table (table.md), and plots of the lateral error and the driver's torque along the track for
each law.

    eps-assisted-cornering [--drivers paper,neuromuscular]
        [--laws off,curve,...] [--friction 0.02,0.002] [--fmi 2|3] [--master native|fmpy]
        [--workers N] [--assist-file FILE] [--out DIR]
"""

from __future__ import annotations

import json
import multiprocessing
from pathlib import Path


from eps.fmu import ROOT
from eps import cornering
from eps.rig import VIRTUAL_SENSOR_OBSERVER
from eps import law as lawfile
from eps.system import Diverged, add_master_option, add_param_option, params_of
from eps.cli import LAW, OUTPUT, RUN, STUDY, group, parser

# law: (label, AssistController parameters or a linear gain, the Observer's)
LAWS = {
    "off": ("assist off", None, None),
    "curve": ("shipped curve", {}, None),
    "curve2": ("shipped curve × 2", {"boostScale": 2.0}, None),
    "linear1": ("linear G = 1", 1.0, None),
    "linear3": ("linear G = 3", 3.0, None),
    "virtual": ("shipped curve, virtual torque sensor", {"torqueSource": cornering.TORQUE_SOURCES["virtual"]},
                VIRTUAL_SENSOR_OBSERVER),
}
FRICTION = {0.02: "20 mm/s (nominal set)", 0.002: "2 mm/s (FrontAssembly's default)"}
FILE_LABEL = "the law of --assist-file"
BOUNDS = {"lateralErrorMax": 0.5, "lateralErrorRms": 0.2, "weaveRms": 1.5}


def label_of(law: str) -> str:
    return FILE_LABEL if law == "file" else LAWS[law][0]


def one(task: dict) -> dict:
    """One run to its row (and the traces the plots need)."""
    driver_name, law, friction, version, folder = (task[k] for k in ("driver", "law", "friction", "fmi", "out"))
    master = task.get("master", "native")
    if law == "file":
        # --assist-file's law, its table's path already absolute
        label, assist, observer = FILE_LABEL, dict(task["assistFile"]), None
    else:
        label, assist, observer = LAWS[law]
    if isinstance(assist, float):
        # a folder of the run's own: runs in parallel must not rewrite each other's table
        own = Path(folder) / f"{driver_name}_{law}_{friction:g}"
        own.mkdir(parents=True, exist_ok=True)
        assist, _ = cornering.linear_assist(assist, own, adapted=False)
    row = {"driver": driver_name, "law": law, "friction": friction}
    errors = []

    def log(status, message):
        if status >= 3:
            errors.append(message)

    given = task.get("params") or {}
    if assist is not None:
        assist = {**assist, **given.get("assistController", {})}
    others = {c: v for c, v in given.items() if c != "assistController"}
    try:
        r, wall = cornering.run("nominal", version, driver={"driverMode": cornering.DRIVERS[driver_name]},
                                assist=assist, observer=observer, front={"rackFrictionSpeed": friction},
                                limits={"lateralError": 1.5}, log=log, master=master, params=others or None)
    except Diverged as d:
        return {**row, "completed": False, "lost": str(d), "lostAt": d.time}
    except Exception as x:  # noqa: BLE001 - a run that fails is a row with the FMU's reason
        reason = errors[0] if errors else f"{type(x).__name__}: {x}"
        return {**row, "completed": False, "lost": f"error: {reason}", "lostAt": float("nan")}
    f = cornering.driving_figures(r)
    e = cornering.errors(r)
    row.update(f, lost="", wallTime=wall,
               driverTorqueEstimateRms=e["Td estimate rms [N.m]"],
               rackForceEstimateRms=e["Fr estimate rms [N]"])
    keep = r["time"] >= cornering.FIGURES_FROM
    step = 10  # the traces at 100 Hz are enough to plot
    row["trace"] = {k: r[k][keep][::step].tolist() for k in ("trackDistance", "lateralError", "driverTorque")}
    return row


def study(drivers, laws, frictions, version=2, workers=2, out: Path = Path("."), master: str = "native",
          assist_file: dict | None = None, params: dict[str, dict] | None = None) -> list[dict]:
    """`laws` by name (LAWS, or "file": `assist_file`'s parameters); `params` (start values
    by component) on every run, an assistController's on the assisted ones."""
    tasks = [{"driver": d, "law": law, "friction": f, "fmi": version, "out": str(out), "master": master,
              "assistFile": assist_file, "params": params} for d in drivers for f in frictions for law in laws]
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            return pool.map(one, tasks, chunksize=1)
    return [one(t) for t in tasks]


def within(row: dict) -> bool:
    """The issue's bounds: the track completed, |e_y| ≤ 0.5 m max and ≤ 0.2 m rms after 3 s,
    the weave ≤ 1.5°."""
    return bool(row["completed"]) and all(row[k] <= v for k, v in BOUNDS.items())


def table(rows: list[dict]) -> str:
    lines = ["| driver | rack friction smoothing | law | lateral error max / rms [m] | "
             "wheel angle 0.3-1.5 Hz rms [deg] | driver torque rms / max [N·m] | T̂d − Td, F̂r − Fr rms |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        head = f"| {r['driver']} | {FRICTION[r['friction']]} | {label_of(r['law'])} |"
        if not r["completed"]:
            lines.append(f"{head} lost: {r['lost']} | | | |")
        else:
            lines.append(f"{head} {r['lateralErrorMax']:.3f} / {r['lateralErrorRms']:.3f} | {r['weaveRms']:.2f} | "
                         f"{r['driverTorqueRms']:.2f} / {r['driverTorqueMax']:.2f} | "
                         f"{r['driverTorqueEstimateRms']:.3f} N·m, {r['rackForceEstimateRms']:.1f} N |")
    return "\n".join(lines)


def plot(rows: list[dict], out: Path, driver: str = "neuromuscular", friction: float = 0.02):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = [r for r in rows if r["driver"] == driver and r["friction"] == friction and r["completed"]]
    if not shown:
        return None
    fig, ax = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    for r in shown:
        tr, style = r["trace"], "--" if r["law"] == "virtual" else "-"
        for a, key in zip(ax, ("lateralError", "driverTorque")):
            a.plot(tr["trackDistance"], tr[key], style, lw=0.9, label=label_of(r["law"]))
    ax[0].set(ylabel="lateral error [m]",
              title=f"Case 2, {driver} driver, one parameter set, rack friction over {friction * 1e3:g} mm/s")
    ax[1].set(ylabel="driver torque [N·m]", xlabel="track distance [m]")
    for a in ax:
        a.grid(True)
        a.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    name = f"assisted_cornering_{driver}_{friction * 1e3:g}mm.png"
    fig.savefig(out / name, dpi=100)
    plt.close(fig)
    return out / name


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--drivers", default="paper,neuromuscular")
    group(ap, LAW).add_argument("--laws", default=None, help=f"of {', '.join(LAWS)} (default all; with --assist-file: file)")
    group(ap, RUN).add_argument("--friction", default="0.02,0.002")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, STUDY).add_argument("--workers", type=int, default=None,
                    help="processes running the runs (default: 1 with the native master, 2 with fmpy)")
    lawfile.add_option(ap)
    add_param_option(ap)
    add_master_option(ap, default="native")
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "assisted_cornering")
    args = ap.parse_args(argv)
    own_law = lawfile.from_args(ap, args, args.fmi)
    given = params_of(ap, args, cornering.system("motor", assisted=True), args.fmi)
    drivers = [d.strip() for d in args.drivers.split(",")]
    if args.laws is None:
        laws = ["file"] if own_law is not None else list(LAWS)
    else:
        laws = [law.strip() for law in args.laws.split(",")] + (["file"] if own_law is not None else [])
    for d in drivers:
        if d not in cornering.DRIVERS:
            ap.error(f"--drivers: {d!r} is not one of {', '.join(cornering.DRIVERS)}")
    for law in laws:
        if law not in LAWS and not (law == "file" and own_law is not None):
            ap.error(f"--laws: {law!r} is not one of {', '.join(LAWS)}")
    try:
        frictions = [float(f) for f in args.friction.split(",")]
    except ValueError:
        ap.error(f"--friction {args.friction!r}: expected speeds in m/s separated by commas")
    for f in frictions:
        if f not in FRICTION:
            ap.error(f"--friction: {f} is not one of {', '.join(map(str, FRICTION))}")
    workers = args.workers if args.workers is not None else (1 if args.master == "native" else 2)
    if workers < 1:
        ap.error("--workers: at least 1")
    args.out.mkdir(parents=True, exist_ok=True)
    rows = study(drivers, laws, frictions, args.fmi, workers, args.out, args.master, own_law, given)
    text = table(rows)
    print(text)
    for r in rows:
        if r["completed"] and not within(r):
            print(f"outside the bounds: {r['driver']}, {label_of(r['law'])}, friction {r['friction']}")
    (args.out / "table.md").write_text(text + "\n")
    (args.out / "results.json").write_text(json.dumps([{k: v for k, v in r.items() if k != "trace"} for r in rows],
                                                      indent=1))
    for d in drivers:
        for f in frictions:
            plot(rows, args.out, d, f)
    print(f"wrote {args.out}")
    return rows


if __name__ == "__main__":
    main()
