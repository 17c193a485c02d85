"""Steering feel on the bench: the on-centre weave test of ISO 13674-1 (after Norman, SAE
840069) on the rig of systems/cornering.toml, in an fmpy master.

The car runs at 100 km/h (the Vehicle's speed controller holds it); the Driver, in
angleTracking mode, turns the wheel through its arm impedance to a sine of 0.2 Hz whose
amplitude is searched so that the peak lateral acceleration of the steady cycles is
2.0 m/s² (within `--tolerance`, 0.5 % by default). The run lasts four cycles (20 s); the
figures come from the last two.

What loads the rack (`--load`):

* `direct` (default): FrontAssembly's rack force is EpsPlant's external load (eq 20, the
  rack alone): the car's own steering, which is what the test measures. The load motor's
  inertia (2132 kg at the rack) and the load loop's tracking error would otherwise be in
  the loops.
* `motor`: the paper's rig, the load motor driven by the LoadController on the Observer's
  estimate (as Case 2): the feel as the bench's driver gets it.

FrontAssembly's rack friction keeps its own smoothing (2 mm/s) unless `--friction-speed`
says otherwise: the weave's rack speeds are about 2 mm/s, and the nominal set's 20 mm/s
(there for the path-following driver) would turn the friction into a damper and hide the
hysteresis the test is about.

`--assist off|curve|linear [--assist-gain G] [--boost-scale S] [--torque-source …]`
puts the AssistController in (as in cornering.py). `--compare off curve linear:1 …`
measures several laws (`off`, `curve`, `curve:S` for a boost scale S, `linear:G`) and writes
one table and Norman's plots (torque against lateral acceleration, lateral acceleration
against the steering-wheel angle) overlaid.

The figures (`figures`), over the last two full cycles; a branch is the set of samples where
the steering-wheel angle rises, or falls; gradients are magnitudes:

* lateralAccelerationPeak [m/s²]: max |a_y|;
* steeringSensitivity [(m/s²)/deg]: least-squares slope of a_y against the angle over the
  samples of a branch with |a_y ∓ 1| ≤ 0.2 m/s², averaged over both branches and signs;
* torqueGradientAtZero [N·m/(m/s²)]: slope of the driver's torque against a_y over
  |a_y| ≤ 0.2 m/s², averaged over both branches; torqueGradientAtOne the same about
  |a_y| = 1 ± 0.2, both signs;
* torqueAtZero [N·m]: half the difference of the branches' torques where a_y crosses 0
  (linear interpolation between samples, averaged over the crossings of a branch);
* angleHysteresis [deg]: the difference of the branches' angles where a_y crosses 0;
* torqueDeadband [deg]: the difference of the branches' angles where the torque crosses 0;
* yawRateLag [s]: the lag of the yaw rate's fundamental behind the angle's;
* amplitude [deg]: the sine's amplitude the search found; steeringWheelAngleAmplitude
  [deg]: the wheel's own (the arm impedance gives way by Td/K).

Written into --out: on_centre_<label>.csv (sampled at the Vehicle's 10 ms: time,
steeringWheelAngle [rad], driverTorque [N·m], lateralAcceleration [m/s²], yawRate [rad/s],
…) and metrics.json, and with --compare table.md, results.json and the plots.

    eps-on-centre [--assist off|curve|linear] [--assist-gain G]
        [--boost-scale S] [--torque-source sensor|estimate|virtual] [--load direct|motor]
        [--friction-speed V] [--fmi 2|3] [--master fmpy|native] [--out DIR] [--compare LAW ...]
        [--plots DIR] [--assist-file FILE]
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np


from eps.fmu import ROOT
from eps import law as lawfile
from eps.rig import (CORNERING, SOURCE_NAMES, TORQUE_SOURCES, VIRTUAL_SENSOR_OBSERVER, cornering_system, linear_assist,
                     recorded_limits, write_csv)
from eps.rig import add_law_options, law_extras
from eps.system import Diverged, add_master_option, add_param_option, params_of, simulate
from eps.cli import LAW, OUTPUT, RIG, RUN, group, parser

SPEED = 100.0 / 3.6        # ISO 13674-1: 100 km/h
FREQUENCY = 0.2            # Hz
PERIOD = 1.0 / FREQUENCY
TARGET_PEAK = 2.0          # m/s²
CYCLES = 4                 # the run; the figures take the last two
FIGURE_CYCLES = 2
TOLERANCE = 0.005          # of the search, relative (the test allows 2 %)
SEARCH_RUNS = 8
# the rows kept: the Vehicle's and the Driver's samples (every 10 ms), where every FMU's
# outputs are of the same instant
SAMPLE = 0.01
# the path-following inputs and the speed reference leave the Driver: it tracks an angle,
# and the Vehicle's speed reference is set once, to the test's speed
PATH_CONNECTIONS = [
    "vehicle.positionX -> driver.positionX",
    "vehicle.positionY -> driver.positionY",
    "vehicle.yawAngle -> driver.yawAngle",
    "vehicle.longitudinalSpeed -> driver.longitudinalSpeed",
    "driver.longitudinalSpeedReference -> vehicle.longitudinalSpeedReference",
]
RECORD = {"driver": ["driverTorque", "steeringWheelAngleReference"],
          "plant": ["steeringWheelAngle", "torsionBarTorque", "rackPosition", "rackForce"],
          "vehicle": ["lateralAcceleration", "yawRate", "longitudinalSpeed"]}
# a run that loses the car or the rack stops with the time and the signal
LIMITS = {"rackPosition": 0.08, "lateralAcceleration": 8.0, "driverTorque": 30.0}
LIMITS_FROM = 0.5
# the figures, in metrics.json's order, with their units
FIGURES = {"lateralAccelerationPeak": "m/s2", "steeringSensitivity": "(m/s2)/deg",
           "torqueGradientAtZero": "N.m/(m/s2)", "torqueGradientAtOne": "N.m/(m/s2)",
           "torqueAtZero": "N.m", "angleHysteresis": "deg", "torqueDeadband": "deg",
           "yawRateLag": "s", "amplitude": "deg", "steeringWheelAngleAmplitude": "deg"}
# the car's steady-state steering as the neuromuscular driver knows it (its defaults): the
# search's first guess, δ = (L/u² + K_us)·a_y at the wheel times the steering ratio
def first_guess(speed: float = SPEED) -> float:
    return 18.3 * (2.76 / speed ** 2 + 0.0025) * TARGET_PEAK


FIRST_GUESS = first_guess(SPEED)


# ---- the figures -------------------------------------------------------------------------

def _segments(mask: np.ndarray) -> list[np.ndarray]:
    """The runs of consecutive True in `mask`, as index arrays."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)


def crossings(x: np.ndarray, y: np.ndarray, mask: np.ndarray) -> list[float]:
    """y where x crosses 0 within the runs of `mask`, interpolated linearly between the two
    samples either side."""
    out = []
    for seg in _segments(mask):
        a, b = x[seg[:-1]], x[seg[1:]]
        for j in np.flatnonzero(((a <= 0) & (b > 0)) | ((a >= 0) & (b < 0))):
            i = seg[j]
            f = x[i] / (x[i] - x[i + 1])
            out.append(float(y[i] + f * (y[i + 1] - y[i])))
    return out


def _slope(x: np.ndarray, y: np.ndarray, mask: np.ndarray, what: str) -> float:
    if np.count_nonzero(mask) < 3:
        raise ValueError(f"{what}: {np.count_nonzero(mask)} samples in its window, too few for a slope")
    return abs(float(np.polyfit(x[mask], y[mask], 1)[0]))


def _branch_difference(values: dict[str, list[float]], what: str) -> float:
    for b, v in values.items():
        if not v:
            raise ValueError(f"{what}: no crossing on the {b} branch")
    return abs(float(np.mean(values["rising"]) - np.mean(values["falling"])))


def fundamental_phase(t: np.ndarray, x: np.ndarray, frequency: float) -> complex:
    """The complex amplitude of x's component at `frequency` (samples over whole cycles)."""
    return complex(np.mean(x * np.exp(-2j * math.pi * frequency * t)))


def figures(t, angle, torque, ay, yaw_rate, period: float = PERIOD, cycles: int = FIGURE_CYCLES) -> dict:
    """The weave test's figures over the last `cycles` full periods of the series (angle in
    rad; see the module's description)."""
    t, angle, torque, ay, yaw_rate = (np.asarray(a, dtype=float) for a in (t, angle, torque, ay, yaw_rate))
    dt = float(np.median(np.diff(t)))
    n = int(round(cycles * period / dt))
    if n > len(t) or n < 20:
        raise ValueError(f"{cycles} cycles of {period:g} s need {n} samples at {dt:g} s; the series has {len(t)}")
    t, angle, torque, ay, yaw_rate = (a[-n:] for a in (t, angle, torque, ay, yaw_rate))
    deg = np.degrees(angle)
    rate = np.gradient(deg, t)
    branch = {"rising": rate > 0, "falling": rate < 0}
    sens, at_one = [], []
    for name, m in branch.items():
        for sign in (1.0, -1.0):
            near = m & (np.abs(ay - sign) <= 0.2)
            sens.append(_slope(deg, ay, near, f"steeringSensitivity ({name}, {sign:+g} m/s2)"))
            at_one.append(_slope(ay, torque, near, f"torqueGradientAtOne ({name}, {sign:+g} m/s2)"))
    at_zero = [_slope(ay, torque, m & (np.abs(ay) <= 0.2), f"torqueGradientAtZero ({name})")
               for name, m in branch.items()]
    torque_at_zero = {b: crossings(ay, torque, m) for b, m in branch.items()}
    angle_at_zero = {b: crossings(ay, deg, m) for b, m in branch.items()}
    angle_at_no_torque = {b: crossings(torque, deg, m) for b, m in branch.items()}
    # the yaw rate's fundamental against the angle's; a yaw rate of the other sign (another
    # axis convention) is turned first
    ca, cr = fundamental_phase(t, deg, 1.0 / period), fundamental_phase(t, yaw_rate, 1.0 / period)
    if (cr / ca).real < 0:
        cr = -cr
    lag = float(np.angle(ca / cr)) / (2.0 * math.pi / period)
    return {
        "lateralAccelerationPeak": float(np.max(np.abs(ay))),
        "steeringSensitivity": float(np.mean(sens)),
        "torqueGradientAtZero": float(np.mean(at_zero)),
        "torqueGradientAtOne": float(np.mean(at_one)),
        "torqueAtZero": 0.5 * _branch_difference(torque_at_zero, "torqueAtZero"),
        "angleHysteresis": _branch_difference(angle_at_zero, "angleHysteresis"),
        "torqueDeadband": _branch_difference(angle_at_no_torque, "torqueDeadband"),
        "yawRateLag": lag,
        "steeringWheelAngleAmplitude": float(np.max(np.abs(deg))),
    }


def series_figures(r: dict, period: float = PERIOD) -> dict:
    return figures(r["time"], r["steeringWheelAngle"], r["driverTorque"], r["lateralAcceleration"],
                   r["yawRate"], period)


# ---- the runs ----------------------------------------------------------------------------

def parse_law(text: str) -> tuple[str, float | None]:
    """'off', 'curve', 'curve:S' (a boost scale), 'linear:G' (a linear boost of gain G)."""
    kind, _, value = text.partition(":")
    if kind == "off" and not value:
        return "off", None
    if kind == "file" and value:
        # a law file (eps.law), read when the law runs
        return kind, value
    if kind in ("curve", "linear"):
        if not value:
            return kind, 1.0
        try:
            x = float(value)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and 0.0 <= x <= 10.0):
            raise ValueError(f"law '{text}': {kind}'s value must be a number in [0, 10]")
        return kind, x
    raise ValueError(f"law '{text}': expected off, curve, curve:S, linear:G or file:PATH")


def law_label(kind: str, value: float | None, source: str = "sensor") -> str:
    if kind == "off":
        return "assist off"
    if kind == "file":
        return f"the law of {value}"
    label = f"linear G = {value:g}" if kind == "linear" else "shipped curve" + (f" × {value:g}" if value != 1.0 else "")
    return label if source == "sensor" else f"{label}, {SOURCE_NAMES[source]}"


def assist_parameters(kind: str, value: float | None, folder: Path, source: str = "sensor"):
    """(AssistController parameters or None, Observer parameters) for a law."""
    if kind == "off":
        return None, {}
    if source not in TORQUE_SOURCES:
        raise ValueError(f"torque source '{source}': expected {', '.join(TORQUE_SOURCES)}")
    if kind == "linear":
        assist, _ = linear_assist(value, folder, adapted=False)
    elif kind == "file":
        assist = lawfile.load(value)
        if "torqueSource" in assist:
            return assist, (dict(VIRTUAL_SENSOR_OBSERVER) if assist["torqueSource"] == 3 else {})
    else:
        assist = {"boostScale": value}
    assist["torqueSource"] = TORQUE_SOURCES[source]
    return assist, (dict(VIRTUAL_SENSOR_OBSERVER) if source == "virtual" else {})


def system(load: str = "direct", assisted: bool = False):
    """The rig of systems/cornering.toml (`assisted`: systems/assisted_cornering.toml)
    without the path-following connections, the driver (angle tracking) at the unassisted
    rig's 10 ms."""
    return cornering_system(load, assisted).variant(remove=PATH_CONNECTIONS,
                                                    steps={"driver": CORNERING.components["driver"].step})


def run(amplitude: float, version: int = 2, load: str = "direct", assist: dict | None = None,
        observer: dict | None = None, friction_speed: float | None = None,
        params: dict[str, dict] | None = None, cycles: int = CYCLES, log=None,
        limits: dict[str, float] | None = None, master: str = "fmpy", fmus: dict | None = None,
        speed: float = SPEED):
    """One weave run of `cycles` periods with the sine's `amplitude` [rad] at `speed` [m/s]
    (the test's 100 km/h by default); returns
    ({column: values every 10 ms}, wall time). `params`: start values by component on top
    (a Monte Carlo row's draws); an "assistController" entry puts the controller in.
    `master`: "fmpy" or "native" (the compiled master: the same numbers). `fmus`: FMU files
    of one's own in components' places; an own assistController puts the assist in."""
    from eps.fmu import start_values

    if not (math.isfinite(amplitude) and 0.0 < amplitude <= 50.0):
        raise ValueError(f"amplitude {amplitude!r} rad: expected a number in (0, 50]")
    if not (math.isfinite(speed) and 5.0 <= speed <= 60.0):
        raise ValueError(f"speed {speed!r} m/s: expected a number in [5, 60] (18 to 216 km/h)")
    if assist is None and ("assistController" in (params or {}) or "assistController" in (fmus or {})):
        assist = {}
    sys_ = system(load, assisted=assist is not None)
    if fmus:
        sys_ = sys_.variant(fmus=fmus)
    if friction_speed is None:
        friction_speed = start_values("FrontAssembly", version)["rackFrictionSpeed"]
    if not (math.isfinite(friction_speed) and friction_speed > 0):
        raise ValueError(f"friction speed {friction_speed!r}: expected a positive speed in m/s")
    extra = {
        "driver": {"driverMode": 1, "referenceProfile": 1, "referenceAmplitude": amplitude,
                   "referencePeriod": PERIOD},
        "vehicle": {"longitudinalSpeedInitial": speed, "longitudinalSpeedReference": speed},
        "frontAssembly": {"rackFrictionSpeed": friction_speed},
        "observer": dict(observer or {}),
    }
    record = dict(RECORD)
    if assist is not None:
        extra["assistController"] = dict(assist)
        record["assistController"] = ["assistTorque"]
    for comp, values in (params or {}).items():
        if comp not in sys_.components:
            raise ValueError(f"params for '{comp}': not a component of the on-centre rig "
                             f"({', '.join(sys_.components)})")
        extra[comp] = {**extra.get(comp, {}), **values}
    if "observerStep" in extra["observer"]:
        sys_ = sys_.variant(steps={"observer": extra["observer"]["observerStep"]})
    limits = LIMITS if limits is None else limits
    return simulate(sys_, version, "nominal", extra, stop=cycles * PERIOD, record=record,
                    sample=round(SAMPLE / sys_.base_step), limits=recorded_limits(limits, record),
                    limits_from=LIMITS_FROM, log=log, master=master)


def measure(version: int = 2, target: float = TARGET_PEAK, tolerance: float = TOLERANCE,
            first: float | None = None, **kw):
    """The amplitude search: runs until the peak lateral acceleration of the last two cycles
    is `target` within `tolerance` (relative). Returns (series, figures, [(amplitude,
    peak) of each run], wall time of all runs). `kw` goes to run() (a `speed` among them)."""
    tried, wall = [], 0.0
    amplitude = first_guess(kw.get("speed", SPEED)) if first is None else first
    for _ in range(SEARCH_RUNS):
        r, w = run(amplitude, version, **kw)
        wall += w
        peak = float(np.max(np.abs(r["lateralAcceleration"][-int(round(FIGURE_CYCLES * PERIOD / SAMPLE)):])))
        tried.append((amplitude, peak))
        if abs(peak / target - 1.0) <= tolerance:
            f = series_figures(r)
            f["amplitude"] = math.degrees(amplitude)
            return r, {k: f[k] for k in FIGURES}, tried, wall
        if len(tried) >= 2 and tried[-1][1] != tried[-2][1]:
            # secant through the last two runs (the response is nearly proportional)
            (a0, p0), (a1, p1) = tried[-2], tried[-1]
            amplitude = a1 + (target - p1) * (a1 - a0) / (p1 - p0)
        else:
            amplitude = amplitude * target / peak
        if not (math.isfinite(amplitude) and amplitude > 0):
            break
    raise RuntimeError(f"the amplitude search did not reach a peak lateral acceleration of {target:g} m/s2 "
                       f"within {100 * tolerance:g} % in {len(tried)} runs: "
                       + ", ".join(f"{math.degrees(a):.3f} deg -> {p:.4f}" for a, p in tried))


# ---- the comparison ----------------------------------------------------------------------

TABLE_COLUMNS = [("law", "law", None), ("amplitude", "amplitude [deg]", 2),
                 ("lateralAccelerationPeak", "a_y peak [m/s²]", 3),
                 ("steeringSensitivity", "sensitivity [(m/s²)/deg]", 4),
                 ("torqueGradientAtZero", "torque gradient at 0 [N·m/(m/s²)]", 3),
                 ("torqueGradientAtOne", "torque gradient at 1 m/s² [N·m/(m/s²)]", 3),
                 ("torqueAtZero", "torque at 0 [N·m]", 3), ("angleHysteresis", "angle hysteresis [deg]", 2),
                 ("torqueDeadband", "torque dead band [deg]", 2), ("yawRateLag", "yaw-rate lag [s]", 3)]


def table(rows: list[dict]) -> str:
    head = "| " + " | ".join(h for _, h, _ in TABLE_COLUMNS) + " |"
    lines = [head, "|" + "|".join(["---"] + ["---:"] * (len(TABLE_COLUMNS) - 1)) + "|"]
    for r in rows:
        cells = [r["label"]] + [f"{r['figures'][k]:.{d}f}" for k, _, d in TABLE_COLUMNS[1:]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(rows: list[dict], out: Path, name: str = "on_centre_comparison.png") -> Path:
    """Norman's plots, the laws overlaid: torque against a_y, a_y against the angle."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 5))
    n = int(round(FIGURE_CYCLES * PERIOD / SAMPLE))
    for r in rows:
        s = r["series"]
        ay = s["lateralAcceleration"][-n:]
        ax[0].plot(ay, s["driverTorque"][-n:], lw=1.2, label=r["label"])
        ax[1].plot(np.degrees(s["steeringWheelAngle"][-n:]), ay, lw=1.2, label=r["label"])
    ax[0].set(xlabel="lateral acceleration [m/s²]", ylabel="driver torque [N·m]",
              title="Torque against lateral acceleration")
    ax[1].set(xlabel="steering-wheel angle [deg]", ylabel="lateral acceleration [m/s²]",
              title="Lateral acceleration against angle")
    for a in ax:
        a.grid(True, lw=0.4)
        a.axhline(0, color="k", lw=0.5)
        a.axvline(0, color="k", lw=0.5)
        a.legend(fontsize=8)
    fig.suptitle("On-centre weave test (ISO 13674-1): 100 km/h, 0.2 Hz, 2 m/s², last two cycles")
    fig.tight_layout()
    path = out / name
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def compare(laws: list[str], version: int = 2, out: Path = Path("."), source: str = "sensor",
            load: str = "direct", friction_speed: float | None = None, master: str = "fmpy",
            extras: dict | None = None, params: dict[str, dict] | None = None) -> list[dict]:
    """The laws measured; `extras` (the AssistController's parameters) on every assisted law,
    `params` (start values by component) on every run, an assistController's on the
    assisted ones only."""
    rows = []
    for text in laws:
        kind, value = parse_law(text)
        assist, observer = assist_parameters(kind, value, out, source)
        own = {c: v for c, v in (params or {}).items() if c != "assistController"}
        if assist is not None:
            assist = {**assist, **(extras or {}), **(params or {}).get("assistController", {})}
        r, f, tried, wall = measure(version, load=load, assist=assist, observer=observer,
                                    friction_speed=friction_speed, master=master, params=own or None)
        rows.append({"law": text, "label": law_label(kind, value, source), "figures": f,
                     "search": tried, "wall": wall, "series": r})
    return rows


def slug(law: str) -> str:
    """A law's part of its CSV's name (a law file's: assist_file)."""
    return "assist_file" if law.startswith("file:") else law.replace(":", "_").replace(".", "p")


def main(argv=None):
    ap = parser(__doc__)
    group(ap, LAW).add_argument("--assist", choices=["off", "curve", "linear"], default="off")
    group(ap, LAW).add_argument("--assist-gain", type=float, default=1.0, help="with --assist linear: the boost's gain G (default 1)")
    group(ap, LAW).add_argument("--boost-scale", type=float, default=1.0, help="with --assist curve: its boostScale (default 1)")
    group(ap, LAW).add_argument("--torque-source", choices=list(TORQUE_SOURCES), default="sensor",
                    help="what the assist acts on: the torque sensor (default), the observer's driver-torque "
                         "estimate, or the virtual torque sensor")
    group(ap, RIG).add_argument("--load", choices=["direct", "motor"], default="direct",
                    help="direct (default): FrontAssembly's rack force on the rack; motor: the load motor "
                         "and its loop, as in Case 2")
    group(ap, RIG).add_argument("--friction-speed", type=float, default=None,
                    help="FrontAssembly's rackFrictionSpeed [m/s] (default: the FMU's, 0.002)")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    add_master_option(ap)
    group(ap, LAW).add_argument("--compare", nargs="+", metavar="LAW",
                    help="measure these laws (off, curve, curve:S, linear:G, file:PATH of an assist.toml) "
                         "and write the table and plots")
    lawfile.add_option(ap)
    add_law_options(ap)
    add_param_option(ap)
    group(ap, OUTPUT).add_argument("--plots", type=Path, default=None, help="with --compare: where the comparison plot goes "
                    "(default --out)")
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "on_centre")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.friction_speed is not None and not (math.isfinite(args.friction_speed) and args.friction_speed > 0):
        ap.error(f"--friction-speed {args.friction_speed}: expected a positive speed in m/s")
    own = [f"file:{args.assist_file}"] if args.assist_file is not None else []
    if args.compare:
        laws = args.compare + own
    elif own:
        laws = own
    else:
        value = {"off": None, "curve": args.boost_scale, "linear": args.assist_gain}[args.assist]
        laws = [args.assist if value in (None, 1.0) else f"{args.assist}:{value:g}"]
    for law in laws:
        try:
            kind, value = parse_law(law)
            if kind == "file":
                lawfile.load(value, args.fmi)
        except ValueError as e:
            ap.error(str(e))
    extras = law_extras(ap, args)
    assisted = any(parse_law(law)[0] != "off" for law in laws)
    if extras and not assisted:
        ap.error("--no-lead, --damping and --fade set the AssistController's extras: give an assisted law too")
    given = params_of(ap, args, system(args.load, assisted=assisted), args.fmi,
                      optional={"assistController": "the AssistController's place joins with an assisted law "
                                                    "(--assist, --compare, --assist-file)"})
    try:
        rows = compare(laws, args.fmi, args.out, args.torque_source, args.load, args.friction_speed, args.master,
                       extras, given)
    except Diverged as d:
        print(f"diverged: {d}")
        return None
    print(f"On-centre weave test, FMI {args.fmi}, {args.load} rack load: {SPEED * 3.6:g} km/h, "
          f"{FREQUENCY:g} Hz, peak a_y {TARGET_PEAK:g} m/s2")
    for r in rows:
        write_csv(r["series"], args.out / f"on_centre_{slug(r['law'])}.csv")
        search = ", ".join(f"{math.degrees(a):.3f} deg -> {p:.4f} m/s2" for a, p in r["search"])
        print(f"{r['label']}: search {search}; {len(r['search'])} runs in {r['wall']:.2f} s")
    metrics = {r["law"]: {"label": r["label"], "csv": f"on_centre_{slug(r['law'])}.csv",
                          **r["figures"]} for r in rows}
    meta = {"fmi": args.fmi, "load": args.load, "torqueSource": args.torque_source,
            "speed": SPEED, "frequency": FREQUENCY, "units": FIGURES}
    (args.out / "metrics.json").write_text(json.dumps({**meta, "laws": metrics}, indent=1) + "\n")
    text = table(rows)
    print(text)
    if args.compare:
        (args.out / "table.md").write_text(text + "\n")
        print(f"plot: {plot(rows, args.plots or args.out)}")
    print(f"wrote {args.out}")
    return rows


if __name__ == "__main__":
    main()
