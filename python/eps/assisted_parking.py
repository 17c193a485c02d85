"""The paper's Case 1 with the assist motor on (systems/assisted_parking.toml): the
AssistController FMU between the HardwareAdapter's sensors and its assist current, on the torque sensor (as a production
EPS) or on the Observer's driver-torque estimate; the assist law's stability with and
without its phase-lead filter.

* `compare()`: parking at standstill unassisted, assisted on the torque sensor, on the
  estimate (at the default boost, a fifth and a tenth of it) and on the virtual torque
  sensor (the Observer at 1 ms), with the parking summary's figures, the driver's peak
  torque and the column speed's spectrum above 5 Hz.
* `hands_free(filter)`: the wheel let go with the torsion bar twisted by 0.1 rad (17 N·m),
  EpsPlant + HardwareAdapter + AssistController at the default boost, no driver, load
  motor off: the classic hands-free stability check of an EPS.
* `linear_loop(gain, filter)`: the same loop linearised about a point of the boost curve
  of local slope `gain`, from the plant's matrices of eq (24) (python/eps/__init__.py, an
  independent model), the drive's lag, the controller's sample delay and the filter: the
  oscillatory closed-loop eigenvalues, and the largest stable gain.

    eps-assisted-parking [--fmi 2|3] [--master fmpy|native] [--assist-file FILE] [--out DIR]
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


from eps.fmu import ROOT
from eps import parking
from eps import law as lawfile
from eps.system import add_master_option, add_param_option, params_of
from eps.cli import OUTPUT, RUN, group, parser

H = parking.H
# the runs of the comparison: name, AssistController parameters (None: assist off) and
# the Observer's
RUNS = [
    ("unassisted", None, None),
    ("torque sensor", {}, None),
    ("driver-torque estimate", {"torqueSource": 2}, None),
    ("driver-torque estimate, boost × 0.2", {"torqueSource": 2, "boostScale": 0.2}, None),
    ("driver-torque estimate, boost × 0.1", {"torqueSource": 2, "boostScale": 0.1}, None),
    ("virtual torque sensor", parking.ASSIST_SOURCES["virtual"], parking.VIRTUAL_SENSOR_OBSERVER),
]
AFTER = 0.5  # the observer's start-up and the assist's fade-in, skipped as in the summaries


def quiet(status, message):
    pass


def high_frequency_share(x: np.ndarray, above: float = 5.0) -> float:
    """The share of the signal's variance above `above` Hz (Hann-windowed periodogram)."""
    y = (x - x.mean()) * np.hanning(len(x))
    p = np.abs(np.fft.rfft(y)) ** 2
    f = np.fft.rfftfreq(len(y), H)
    return float(p[f > above].sum() / p.sum())


def summary(r) -> dict:
    e = parking.errors(r, after=AFTER)
    effort = parking.effort(r, after=AFTER)
    late = r["time"] >= AFTER
    td = r["driverTorque"]
    return {
        "Td peak, whole run [N.m]": float(np.max(np.abs(td))),
        f"Td peak after {AFTER} s [N.m]": effort["driver torque peak [N.m]"],
        "Td rms [N.m]": effort["driver torque rms [N.m]"],
        "dTd/dt rms [N.m/s]": parking.rms(np.diff(td[late]) / H),
        "column speed above 5 Hz [share]": high_frequency_share(r["steeringWheelSpeed"][late]),
        "assist current peak [A]": float(np.max(np.abs(r["assistCurrent"]))),
        "Td estimate rms [N.m]": e["Td estimate rms [N.m]"],
        "Fr estimate rms [N]": e["Fr estimate rms [N]"],
        "Fr tracking rms / peak [-]": e["Fr tracking rms / peak [-]"],
    }


def compare(version: int = 2, runs=RUNS, master: str = "fmpy", given: dict[str, dict] | None = None):
    """{name: (record, summary)} of the parking runs; `given` (start values by component)
    on every run, an assistController's on the assisted ones."""
    out = {}
    given = given or {}
    for name, assist, observer in runs:
        params = {c: dict(v) for c, v in given.items() if c != "assistController"}
        if observer:
            params["observer"] = {**observer, **params.get("observer", {})}
        if assist is not None:
            assist = {**assist, **given.get("assistController", {})}
        r, _ = parking.run("nominal", version, assist=assist, params=params or None, log=quiet, master=master)
        out[name] = (r, summary(r))
    return out


def hands_free(filter: bool, version: int = 2, stop: float = 2.0, twist: float = 0.1,
               assist: dict | None = None):
    """The wheel released at t = 0 with the torsion bar twisted by `twist` rad; returns
    time, torsion-bar torque, steering-wheel speed and the applied assist current."""
    from eps.fmu import Slave

    plant = Slave("EpsPlant", version, instance_name="plant", log=quiet)
    hw = Slave("HardwareAdapter", version, instance_name="hardwareAdapter", log=quiet)
    asc = Slave("AssistController", version, instance_name="assistController", log=quiet)
    try:
        plant.init(steeringWheelAngleInitial=twist)
        hw.init()
        asc.init(compensationFilter=filter, **(assist or {}))
        rows = []
        for k in range(round(stop / H) + 1):
            th, w, ts, thl = plant.get("steeringWheelAngle", "steeringWheelSpeed", "torsionBarTorque",
                                       "loadMotorAngle")
            hw.set(steeringWheelAngle=th, loadMotorAngle=thl, torsionBarTorque=ts)
            hw.set(loadCurrentReference=0.0, assistCurrentReference=asc.get("assistCurrentReference")[0])
            ia, tsm, thm, wm = hw.get("assistCurrent", "torsionBarTorqueMeasured",
                                      "steeringWheelAngleMeasured", "steeringWheelSpeedMeasured")
            rows.append((k * H, ts, w, ia))
            asc.set(torsionBarTorqueMeasured=tsm, steeringWheelAngleMeasured=thm, steeringWheelSpeedMeasured=wm)
            asc.step(H)
            hw.step(H)
            plant.set(driverTorque=0.0, assistCurrent=ia, loadCurrent=0.0)
            plant.step(H)
    finally:
        for s in (plant, hw, asc):
            s.close()
    d = np.array(rows)
    return {"time": d[:, 0], "torsionBarTorque": d[:, 1], "steeringWheelSpeed": d[:, 2], "assistCurrent": d[:, 3]}


def linear_loop(gain: float, filter: bool, damping: float | None = None, h: float = H,
                hold: int | None = None) -> list[complex]:
    """Closed-loop eigenvalues per sample of the hands-free loop linearised at a local boost
    slope `gain` (assist torque per input torque), without the rigid-body eigenvalue 1
    (the free wheel has no centring force). Built independently of the FMUs: the plant of
    eq (24) from python/eps/__init__.py, zero-order hold over h; the drive's first-order
    lag; one sample of controller delay (the output of a sample is applied from the next
    step); the lead filter by the Tustin transform; the damping on the column speed.

    `hold` (steps): the input torque is the torsion-bar torque as the Observer's state estimate
    gives it (the virtual torque sensor), taken as exact at the Observer's samples but
    sampled every `hold` steps and seen one Observer step late, as the masters schedule it:
    the value in use over samples [j·hold, (j+1)·hold) is Tcc at (j − 1)·hold. The loop is
    then periodic; the eigenvalues are those of one period's map, taken to the power
    1/hold (per sample, as without hold)."""
    from eps.fmu import start_values
    from eps.linear_plant import PARAMETERS, matrices
    from scipy.linalg import expm

    plant = start_values("EpsPlant")
    p = {k: plant[k] for k in PARAMETERS}
    c = start_values("AssistController")
    m = matrices(p)
    a, b = m["As"], m["Bs"][:, 1]
    big = np.zeros((5, 5))
    big[:4, :4], big[:4, 4] = a * h, b * h
    e = expm(big)
    ad, bd = e[:4, :4], e[:4, 4]
    kc, rp = p["torsionBarStiffness"], p["pinionRadius"]
    per_amp = p["assistGearRatio"] * p["assistMotorTorqueConstant"]
    sensor = np.array([0.0, kc, 0.0, -kc / rp])   # Tcc = Kc(θc − ur/rp), eq (16)
    speed = np.array([1.0, 0.0, 0.0, 0.0])
    kd = c["dampingGain"] if damping is None else damping
    fc = start_values("HardwareAdapter")["currentLoopBandwidth"]
    alpha = 1.0 - math.exp(-2.0 * math.pi * fc * h)
    if filter:
        s = 2.0 / h
        wz, wp = 2 * math.pi * c["leadZeroFrequency"], 2 * math.pi * c["leadPoleFrequency"]
        d = 1.0 + s / wp
        b0, b1, a1 = (1.0 + s / wz) / d, (1.0 - s / wz) / d, (1.0 - s / wp) / d
    else:
        b0, b1, a1 = 1.0, 0.0, 0.0
    # state [x (4), drive current i(k−1), command c(k−1), filter input u(k−1), output y(k−1)],
    # and with a hold the torque in use and the last sample [h, s]
    n = 8 if hold is None else 10
    # the controller's input torque: the sensor on x, or the held register h
    torque = np.zeros(n)
    if hold is None:
        torque[:4] = sensor
    else:
        torque[8] = 1.0
    S = np.eye(n)
    S[:8, :8] = 0.0
    S[:4, :4] = ad
    S[:4, 4] = bd * (1.0 - alpha)
    S[:4, 5] = bd * alpha
    S[4, 4], S[4, 5] = 1.0 - alpha, alpha
    S[5, :] = gain * b0 * torque / per_amp
    S[5, :4] -= kd * speed / per_amp
    S[5, 6] += gain * b1 / per_amp
    S[5, 7] += -gain * a1 / per_amp
    S[6, :] = torque
    S[7, :] = b0 * torque
    S[7, 6] += b1
    S[7, 7] += -a1
    if hold is not None:
        # at a period's first sample the register takes the last sample, and x is sampled
        take = np.eye(n)
        take[8, 8], take[8, 9] = 0.0, 1.0
        take[9, 9], take[9, :4] = 0.0, sensor
        period = S @ take
        for _ in range(hold - 1):
            period = S @ period
        ev = np.linalg.eigvals(period).astype(complex) ** (1.0 / hold)
    else:
        ev = np.linalg.eigvals(S)
    k = int(np.argmin(np.abs(ev - 1.0)))
    return [z for i, z in enumerate(ev) if i != k]


def spectral_radius(gain: float, filter: bool, hold: int | None = None) -> tuple[float, float]:
    """The largest |eigenvalue| of `linear_loop` and its frequency in Hz (with a hold, the
    frequency is known only modulo the Observer's sampling rate)."""
    ev = linear_loop(gain, filter, hold=hold)
    z = max(ev, key=abs)
    return float(abs(z)), float(abs(np.angle(z)) / (2 * math.pi * H))


def largest_stable_gain(filter: bool, high: float = 400.0, hold: int | None = None) -> float:
    """The local boost slope where the loop loses stability (bisection on the radius)."""
    lo, hi = 0.0, high
    if spectral_radius(hi, filter, hold)[0] < 1.0:
        return math.inf
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if spectral_radius(mid, filter, hold)[0] < 1.0:
            lo = mid
        else:
            hi = mid
    return lo


def default_max_slope() -> float:
    """The steepest slope of the shipped boost curve (resources/assist/boost_curve.csv)."""
    path = ROOT / "resources" / "assist" / "boost_curve.csv"
    rows = [line.split("#")[0].strip() for line in path.read_text().splitlines()]
    rows = [[float(x) for x in r.split(",")] for r in rows if r and r[0].isdigit()]
    best = 0.0
    for a, b in zip(rows, rows[1:]):
        best = max(best, max((y - x) / (b[0] - a[0]) for x, y in zip(a[1:], b[1:])))
    return best


def plot(results: dict, free: dict, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8))
    for name in ("unassisted", "torque sensor", "driver-torque estimate, boost × 0.1", "the law of --assist-file"):
        if name not in results:
            continue
        r, _ = results[name]
        late = r["time"] >= AFTER
        ax.plot(np.degrees(r["steeringWheelAngle"][late]), r["driverTorque"][late], label=name, lw=1)
    ax.set(xlabel="steering-wheel angle θc [deg]", ylabel="driver torque Td [N·m]",
           title=f"Parking at standstill: driver torque against angle (cf. Fig. 7(c)), after {AFTER} s")
    ax.grid(True)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "assisted_parking_torque_angle.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for filt, r in free.items():
        label = "with the lead filter" if filt else "without the filter"
        ax[0].plot(r["time"], r["torsionBarTorque"], label=label, lw=0.8)
        ax[1].plot(r["time"], r["assistCurrent"], label=label, lw=0.8)
    ax[0].set(ylabel="torsion-bar torque [N·m]", title="Hands-free release at the default boost (17 N·m twist)")
    ax[1].set(ylabel="assist current [A]", xlabel="time [s]")
    for a in ax:
        a.grid(True)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "assist_hands_free.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    lawfile.add_option(ap)
    add_param_option(ap)
    add_master_option(ap)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "assist")
    args = ap.parse_args(argv)
    own_law = lawfile.from_args(ap, args, args.fmi)
    given = params_of(ap, args, parking.described(assisted=True), args.fmi)
    args.out.mkdir(parents=True, exist_ok=True)
    runs = RUNS + ([("the law of --assist-file", own_law, None)] if own_law is not None else [])
    results = compare(args.fmi, runs, master=args.master, given=given)
    names = list(results)
    print(f"Parking at standstill, FMI {args.fmi}, simulated rig, default boost curve (figures after {AFTER} s)"
          + (f"; 'file': the law of {args.assist_file}" if own_law is not None else "") + ":")
    short = ["off", "sensor", "estimate", "estimate ×0.2", "estimate ×0.1", "virtual", "file"]
    print(f"{'quantity':34s}" + "".join(f"{n:>14s}" for n in short[:len(names)]))
    for key in results[names[0]][1]:
        print(f"{key:34s}" + "".join(f"{results[n][1][key]:14.4g}" for n in names))
    free = {f: hands_free(f, args.fmi) for f in (False, True)}
    late = lambda r: np.max(np.abs(r["torsionBarTorque"][r["time"] >= 1.0]))  # noqa: E731
    print(f"hands-free release, |Tcc| peak after 1 s: {late(free[False]):.3g} N·m without the filter, "
          f"{late(free[True]):.3g} N·m with it")
    k = default_max_slope()
    for f in (False, True):
        rho, hz = spectral_radius(k, f)
        print(f"linearised hands-free loop at the default's steepest slope {k:g}, "
              f"{'with' if f else 'without'} the filter: |λ| = {rho:.5f} per sample at {hz:.1f} Hz; "
              f"stable up to a slope of {largest_stable_gain(f):.3g}")
    at = {hold: largest_stable_gain(True, hold=hold) for hold in (5, 1)}
    print(f"linearised hands-free loop on the virtual torque sensor, with the filter: stable up to a slope "
          f"of {at[5]:.3g} with the Observer at 5 ms, {at[1]:.3g} at 1 ms")
    plot(results, free, args.out)
    print(f"wrote {args.out}")
    return results, free


if __name__ == "__main__":
    main()
