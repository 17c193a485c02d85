"""The paper's Case 2, cornering along a road (§V-C, Figs. 10-11): the seven FMUs of
systems/cornering.toml in an fmpy master (FMU2Slave/FMU3Slave, python/eps/system.py):

    Driver --driverTorque--> EpsPlant --steeringWheelAngle, loadMotorAngle, torsionBarTorque--> HardwareAdapter
    Driver --longitudinalSpeedReference--> Vehicle --positionX/Y, yawAngle, longitudinalSpeed--> Driver
    Vehicle --longitudinalSpeed, lateralSpeed, yawRate, wheelLoadFrontLeft/Right--> FrontAssembly
    FrontAssembly --tyreForceX/Y, tyreMomentZ (both front wheels)--> Vehicle
    EpsPlant --rackPosition, rackSpeed--> FrontAssembly --rackForceReference--> LoadController
    HardwareAdapter --steeringWheelAngleMeasured, rackPositionMeasured--> Observer
    Observer --rackForceEstimated, rackSpeedEstimated--> LoadController --loadCurrentReference--> HardwareAdapter
    HardwareAdapter --loadCurrent, assistCurrent--> EpsPlant
    EpsPlant --steeringWheelAngle, steeringWheelSpeed--> Driver

The Driver follows the synthetic track of docs/sources.md §7.3 (its default `trackFile`) with
the two-point visual driver of §5.2; the Vehicle starts on it at the track's 25 m/s. Assist
off (ia = 0), as in the paper. The rack is loaded by the load motor, which the
LoadController drives on the Observer's estimate, as in the paper.

What the set-up adds to the paper's (all in systems/cornering.toml):

* The LoadController's feed-forward takes the load side's inertia and damping out of the
  rack force (`inertiaCompensation`, `dampingCompensation`: the ball screw, belt and
  load motor weigh 2132 kg at the rack), with the Observer's rack speed and its filtered
  derivative, and fades the estimate terms in over the first 2 s (`estimateFadeIn`) while
  the Observer converges from its initial error. Without the compensation the loop
  diverges in the first bend; without the fade-in, at the start.
* FrontAssembly's rack friction keeps its 300 N but is smoothed over 20 mm/s
  (`rackFrictionSpeed`; the parking default is 2 mm/s). Rack speeds in cornering are a
  few mm/s, and with the sharp characteristic the friction sticks and slips. With the
  driver of docs/sources.md §5.2 (its tuned gains, unchanged) that makes a weaving limit cycle,
  which diverges in the S-bend.

`--load direct` replaces the load loop by FrontAssembly's reference as EpsPlant's external
rack load: the steering feel without the load motor.

`--assist linear --assist-gain G` puts the AssistController in the loop (not the paper's
rig): a boost of G times the input torque at every speed, on the torque sensor (or
`--torque-source estimate`), with the controller's default filter and damping. The
driver's gains Ka, Kc and KD are divided by 1 + G (a driver used to the lighter steering)
unless `--unadapted-driver`. `--assist curve` uses the shipped speed-dependent curve
instead, with the driver unchanged (`--boost-scale S` scales it). The unassisted
driver-vehicle loop is lightly damped (it weaves at about 0.6 Hz); the driver's gains fit
one steering gain, and the boost multiplies it by 1 + G. `--torque-source virtual` puts the
assist on the Observer's torsion-bar torque estimate, with the Observer at 1 ms.

`--driver neuromuscular` drives with the Driver's pathFollowingNeuromuscular mode instead:
a preview path controller gives a steering-wheel angle demand to a neuromuscular arm, with
one parameter set (the Driver's defaults) for every law; the master steps it at 1 ms (its
arm holds the wheel). `--friction-speed V` sets FrontAssembly's rackFrictionSpeed (the
FMU's default is 2 mm/s). After the run it prints the path errors, the steering-wheel
angle's weave (rms, band-passed to 0.3-1.5 Hz) and the driver's torque, after 3 s.
python/eps/assisted_cornering.py compares both drivers under the laws.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


from eps.fmu import ROOT
from eps.rig import (ASSISTED_CORNERING, CORNERING, ADAPTER_OUT, OBS_OUT, PLANT_OUT, TORQUE_SOURCES,
                     VIRTUAL_SENSOR_OBSERVER, cornering_system, estimation_errors, linear_assist,
                     observer_instants, recorded_limits, rms, write_csv)
from eps import law as lawfile
from eps.rig import add_law_options, law_extras
from eps.system import Diverged, Until, add_param_option, check_places, params_of, add_fmu_option, add_master_option, fmus_of, simulate
from eps.cli import LAW, OUTPUT, RIG, RUN, group, parser

TRACK_LENGTH = 2050.0
JACOBI_STOP = 102.5    # a Jacobi run (libcosim) cannot stop on an output: just past the end
VEH_OUT = ["positionX", "positionY", "yawAngle", "longitudinalSpeed", "lateralSpeed", "yawRate",
           "wheelLoadFrontLeft", "wheelLoadFrontRight", "lateralAcceleration"]
DRV_OUT = ["driverTorque", "longitudinalSpeedReference", "lateralError", "headingError",
           "trackDistance"]


SYSTEM = CORNERING
# the rig and its variants (eps.rig), under the scenario's name
system = cornering_system
limit_list = recorded_limits
# the track takes 101.8 s at its speed profile; a Gauss-Seidel run ends at its end
STOP = SYSTEM.stop_time
RECORD = {"driver": DRV_OUT, "vehicle": VEH_OUT, "frontAssembly": ["rackForceReference"],
          "loadController": ["loadCurrentReference"], "plant": PLANT_OUT, "observer": OBS_OUT,
          "hardwareAdapter": ADAPTER_OUT}
ASSIST_OUT = ["assistCurrentReference", "assistTorque"]
# the drivers: the paper's (pathFollowing, the nominal set's; this scenario's under any
# law) and the neuromuscular one (the assisted rig's nominal set's), with the Driver's
# default parameters
DRIVERS = {"paper": 2, "neuromuscular": 3}
# the neuromuscular driver's arm holds the wheel: it is stepped at the plant's rate (the
# assisted rig's driver step); the paper's driver at the unassisted rig's
ARM_STEP = ASSISTED_CORNERING.components["driver"].step
PAPER_DRIVER_STEP = SYSTEM.components["driver"].step
# the steering-feel figures are taken after the start-up
FIGURES_FROM = 3.0


def run(variant: str = "nominal", version: int = 2, stop: float = STOP, load: str = "motor",
        driver: dict | None = None, vehicle: dict | None = None, controller: dict | None = None,
        front: dict | None = None, scheme: str = "gauss-seidel", sample: int = 1,
        observer: dict | None = None, params: dict[str, dict] | None = None,
        limits: dict[str, float] | None = None, limits_from: float = 2.0, log=None,
        assist: dict | None = None, fmus: dict[str, Path] | None = None, master: str = "fmpy"):
    """`variant` is a parameter set of the system (nominal, uncertain); `load`: "motor"
    (the described rig: the load motor tracks FrontAssembly's reference through the
    observer and the PI, as in the paper) or "direct" (EpsPlant's external rack load is
    the reference itself: the steering feel without the load loop).
    `scheme`: "gauss-seidel" (ends at the end of the track) or "jacobi" (libcosim's
    schedule, recorded every `sample` base steps, runs to `stop`).
    `params`: start values by component, on top of the others. `limits`: bounds on |signal|
    of recorded outputs (by name) and rackForceError (rackForce − rackForceReference),
    checked at every base step from `limits_from` (Gauss-Seidel only); leaving one raises
    eps.system.Diverged. `log`: the FMUs' message handler (eps.Slave). `assist`: None (assist
    off, as in the paper, unless `params` has values for "assistController") or the
    AssistController's parameters (see `linear_assist`): the rig of
    systems/assisted_cornering.toml. The driver is the paper's (pathFollowing, 2) unless
    `driver` or `params` give another mode, with the neuromuscular one or not; in
    pathFollowingNeuromuscular mode (3) the master steps it at the plant's rate (its arm
    holds the wheel), else at 10 ms. An `observerStep` for the observer sets the
    observer's rate too.
    `fmus`: FMU files of one's own in components' places ({component: path};
    docs/swap_a_block.md); an own assistController adds the assist's place to the rig, with
    `assist` or no parameters of its own. `master`: "fmpy" or "native" (the compiled
    master: the same numbers)."""
    if assist is None and "assistController" in (params or {}):
        # an assist given through params (the Monte Carlo study's --set): the controller
        # with those values
        assist = {}
    if fmus and "assistController" in fmus and assist is None:
        assist = {}
    sys_ = cornering_system(load, assisted=assist is not None)
    if fmus:
        sys_ = sys_.variant(fmus=fmus)
    extra = {"driver": driver or {}, "vehicle": vehicle or {}, "loadController": controller or {},
             "frontAssembly": front or {}, "observer": observer or {}}
    record = RECORD
    if assist is not None:
        extra["assistController"] = dict(assist)
        record = {**RECORD, "assistController": ASSIST_OUT}
    for comp, values in (params or {}).items():
        if comp not in sys_.components:
            raise ValueError(f"params for '{comp}': not a component of {sys_.name} "
                             f"({', '.join(sys_.components)})")
        extra[comp] = {**extra.get(comp, {}), **values}
    # the paper's driver unless asked for another (the assisted rig's own is the
    # neuromuscular one)
    extra["driver"] = {"driverMode": DRIVERS["paper"], **extra["driver"]}
    steps = {"driver": PAPER_DRIVER_STEP}
    if extra["driver"]["driverMode"] == DRIVERS["neuromuscular"]:
        # its arm at the plant's rate, and its angle demand recorded
        steps["driver"] = ARM_STEP
        record = {**record, "driver": DRV_OUT + ["steeringWheelAngleReference"]}
    if "observerStep" in extra["observer"]:
        # the master steps the observer at its own internal step
        steps["observer"] = extra["observer"]["observerStep"]
    sys_ = sys_.variant(steps=steps)
    bounds = recorded_limits(limits or {}, record)
    if scheme == "jacobi":
        if bounds:
            raise ValueError("limits are checked in the Gauss-Seidel schedule")
        return simulate(sys_, version, variant, extra, stop=stop, record=record, scheme="jacobi", sample=sample,
                        log=log, master=master)
    if scheme != "gauss-seidel":
        raise ValueError(f"scheme '{scheme}': expected gauss-seidel or jacobi")
    return simulate(sys_, version, variant, extra, stop=stop, record=record, limits=bounds,
                    limits_from=limits_from, until=Until(("driver", "trackDistance"), TRACK_LENGTH - 1.0),
                    log=log, master=master)


def band_passed(t, x, low=0.3, high=1.5):
    """x band-passed from `low` to `high` Hz: a 2nd-order Butterworth run forwards and
    backwards (zero phase), on the recorded (uniform) samples."""
    from scipy.signal import butter, sosfiltfilt

    fs = 1.0 / float(np.median(np.diff(t)))
    return sosfiltfilt(butter(2, [low, high], btype="bandpass", fs=fs, output="sos"), x)


def driving_figures(r, after: float = FIGURES_FROM) -> dict[str, float]:
    """What a driver in the loop is judged by, after `after` seconds: the path errors, the
    steering-wheel angle's weave (its rms band-passed to 0.3-1.5 Hz, in degrees) and the
    driver's effort (rms torque)."""
    late = r["time"] >= after
    weave = band_passed(r["time"], np.degrees(r["steeringWheelAngle"]))
    return {
        "completed": bool(r["trackDistance"][-1] >= TRACK_LENGTH - 1.0),
        "lateralErrorMax": float(np.max(np.abs(r["lateralError"][late]))),
        "lateralErrorRms": rms(r["lateralError"][late]),
        "weaveRms": rms(weave[late]),
        "driverTorqueRms": rms(r["driverTorque"][late]),
        "driverTorqueMax": float(np.max(np.abs(r["driverTorque"][late]))),
    }


def errors(r, after=2.0, load: str = "motor"):
    """Path, estimation and tracking errors. The truth is the plant's (Td as applied, Fr).
    Estimates are compared at the observer's sample instants, after its convergence."""
    late = r["time"] >= after
    track = r["rackForce"][late] - r["rackForceReference"][late]
    peak = float(np.max(np.abs(r["rackForceReference"])))
    ey = r["lateralError"][late]
    return {
        "track distance [m]": float(r["trackDistance"][-1]),
        "time on the track [s]": float(r["time"][-1]),
        "lateral error max [m]": float(np.max(np.abs(ey))),
        "lateral error rms [m]": rms(ey),
        "Td max [N.m]": float(np.max(np.abs(r["driverTorque"]))),
        "wheel angle max [deg]": float(np.degrees(np.max(np.abs(r["steeringWheelAngle"])))),
        "lateral acceleration max [m/s2]": float(np.max(np.abs(r["lateralAcceleration"]))),
        **estimation_errors(r, observer_instants(r, after)),
        **({"Fr tracking rms / peak [-]": rms(track) / peak} if load == "motor" else {}),
        "Fr reference peak [N]": peak,
        **({"assist current max [A]": float(np.max(np.abs(r["assistCurrentReference"])))}
           if "assistCurrentReference" in r else {}),
    }


def plot(r, out: Path, variant: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = r["time"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 7.5))
    ax[0, 0].plot(r["positionX"], r["positionY"], lw=1.2)
    ax[0, 0].set(xlabel="X [m]", ylabel="Y [m]", title="Path (Fig. 10)")
    ax[0, 0].axis("equal")
    ax[0, 1].plot(r["trackDistance"], r["lateralError"], lw=1)
    ax[0, 1].set(xlabel="track distance [m]", ylabel="lateral error [m]", title="Lateral error")
    a2 = ax[1, 0]
    a2.plot(t, 3.6 * r["longitudinalSpeed"], label="speed")
    a2.plot(t, 3.6 * r["longitudinalSpeedReference"], "--", label="reference")
    a2.set(xlabel="time [s]", ylabel="speed [km/h]", title="Speed")
    a2.legend()
    a3 = ax[1, 1]
    a3.plot(t, r["lateralAcceleration"], lw=1)
    a3.set(xlabel="time [s]", ylabel="lateral acceleration [m/s²]", title="Lateral acceleration")
    fig.suptitle(f"Case 2, cornering: path ({variant})")
    fig.tight_layout()
    fig.savefig(out / f"cornering_{variant}_path.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    ax[0].plot(t, r["driverTorque"], label="Td")
    ax[0].plot(t, r["driverTorqueEstimated"], "--", label="T̂d")
    ax[0].set(ylabel="driver torque [N·m]", title="Driver torque and its estimate (Fig. 11)")
    ax[0].legend()
    ax[1].plot(t, r["rackForceReference"], label="Fr,ref (FrontAssembly)")
    ax[1].plot(t, r["rackForce"], label="Fr")
    ax[1].plot(t, r["rackForceEstimated"], "--", label="F̂r")
    ax[1].set(ylabel="rack force [N]", title="Rack force, its reference and its estimate")
    ax[1].legend()
    ax[2].plot(t, np.degrees(r["steeringWheelAngle"]), label="θc")
    ax[2].set(xlabel="time [s]", ylabel="steering-wheel angle [deg]")
    fig.suptitle(f"Case 2, cornering: estimation ({variant})")
    fig.tight_layout()
    fig.savefig(out / f"cornering_{variant}_estimation.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--variant", choices=["nominal", "uncertain"], default="nominal")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, RUN).add_argument("--stop", type=float, default=STOP)
    group(ap, RIG).add_argument("--load", choices=["motor", "direct"], default="motor",
                    help="motor (default, the paper's): the load motor tracks FrontAssembly's "
                         "reference through the observer; direct: the plant's rack load is the reference")
    group(ap, LAW).add_argument("--assist", choices=["off", "linear", "curve"], default="off",
                    help="off (default, the paper's); linear: a boost of --assist-gain times the "
                         "input torque, the driver adapted to it; curve: the shipped boost curve. Every law "
                         "keeps the controller's lead filter, damping and fade unless switched off")
    group(ap, LAW).add_argument("--assist-gain", type=float, default=0.3, help="the linear boost's gain G (default 0.3)")
    group(ap, RUN).add_argument("--unadapted-driver", action="store_true",
                    help="with --assist linear: keep the driver's gains (they fit the unassisted steering)")
    group(ap, LAW).add_argument("--torque-source", choices=list(TORQUE_SOURCES), default="sensor",
                    help="what the assist acts on: the torque sensor (default), the observer's "
                         "driver-torque estimate, or the virtual torque sensor (the torsion-bar torque "
                         "of the observer's state estimate)")
    group(ap, LAW).add_argument("--boost-scale", type=float, default=1.0,
                    help="with --assist curve: the AssistController's boostScale (default 1)")
    group(ap, RUN).add_argument("--driver", choices=list(DRIVERS), default="paper",
                    help="paper (default): the two-point visual driver of the nominal set, whose torque "
                         "gains fit one steering; neuromuscular: a preview path controller and a "
                         "neuromuscular arm, one parameter set for any assistance law")
    group(ap, RIG).add_argument("--friction-speed", type=float, default=None,
                    help="FrontAssembly's rackFrictionSpeed [m/s] (the nominal set's 0.02 if not given; "
                         "the FMU's default is 0.002)")
    add_law_options(ap)
    lawfile.add_option(ap)
    add_fmu_option(ap)
    add_param_option(ap)
    add_master_option(ap)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "cornering")
    args = ap.parse_args(argv)
    fmus = fmus_of(ap, args)
    check_places(ap, fmus, list(system("motor", assisted=True).components), "Case 2")
    extras = law_extras(ap, args)
    own_law = lawfile.from_args(ap, args, args.fmi)
    if own_law is not None and args.assist != "off":
        ap.error("--assist-file is the law: leave --assist out")
    args.out.mkdir(parents=True, exist_ok=True)
    assist, driver, limits, label, observer = None, {}, None, args.variant, None
    if "assistController" in fmus and args.assist == "off":
        # an assistance law of one's own, with its own parameters
        limits = {"lateralError": 1.5}
        label = f"{args.variant}_assist_own"
        print(f"assist: {fmus['assistController']}")
    neuromuscular = args.driver == "neuromuscular"
    if own_law is not None:
        assist = own_law
        limits = {"lateralError": 1.5}
        label = f"{args.variant}_assist_file"
        print(f"assist: the law of {args.assist_file}")
    if args.assist != "off":
        if args.assist == "linear":
            # the neuromuscular driver keeps its one parameter set under every law
            adapted = not (args.unadapted_driver or neuromuscular)
            assist, driver = linear_assist(args.assist_gain, args.out, adapted)
            how = (f"linear boost {args.assist_gain:g}"
                   + ("" if neuromuscular else f", driver {'adapted' if adapted else 'unadapted'}"))
        else:
            if not (np.isfinite(args.boost_scale) and 0.0 <= args.boost_scale <= 10.0):
                ap.error(f"--boost-scale {args.boost_scale}: expected a number in [0, 10]")
            assist = {"boostScale": args.boost_scale}
            how = "the shipped boost curve" + (f" x {args.boost_scale:g}" if args.boost_scale != 1 else "")
        assist["torqueSource"] = TORQUE_SOURCES[args.torque_source]
        if args.torque_source == "virtual":
            observer = dict(VIRTUAL_SENSOR_OBSERVER)
        # an assisted run that loses the car ends with the time and the signal, not with an
        # FMU's range error some seconds later
        limits = {"lateralError": 1.5}
        label = f"{args.variant}_assist_{args.assist}"
        print(f"assist on the {args.torque_source}: {how}")
    if neuromuscular:
        driver = {**driver, "driverMode": DRIVERS["neuromuscular"]}
        label += "_neuromuscular"
        limits = limits or {"lateralError": 1.5}
    assisted = assist is not None or "assistController" in fmus
    if extras and not assisted:
        ap.error("--no-lead, --damping and --fade set the AssistController's extras: give --assist "
                 "(or --fmu assistController=...) too")
    try:
        rig = system(args.load, assisted).variant(fmus=fmus)
    except ValueError as e:
        ap.error(f"--fmu: {e}")
    given = params_of(ap, args, rig, args.fmi,
                      optional={"assistController": "the AssistController's place joins Case 2 with --assist, "
                                                    "--assist-file or --fmu assistController=..."})
    if assisted:
        assist = {**(assist or {}), **extras, **given.pop("assistController", {})}
    front = {}
    if args.friction_speed is not None:
        if not (np.isfinite(args.friction_speed) and args.friction_speed > 0):
            ap.error(f"--friction-speed {args.friction_speed}: expected a positive speed in m/s")
        front["rackFrictionSpeed"] = args.friction_speed
    try:
        r, wall = run(args.variant, args.fmi, args.stop, args.load, driver=driver, assist=assist,
                      limits=limits, front=front, observer=observer, fmus=fmus, master=args.master,
                      params=given or None)
    except Diverged as d:
        print(f"diverged: {d}")
        return None, None, None
    write_csv(r, args.out / f"cornering_{label}.csv")
    plot(r, args.out, label)
    e = errors(r, load=args.load)
    sim = float(r["time"][-1])
    print(f"Cornering on the synthetic track, {args.variant}, FMI {args.fmi}, simulated rig, {args.load} rack load"
          f"{', compiled master' if args.master == 'native' else ''}: {sim:.1f} s "
          f"simulated in {wall:.2f} s (wall/simulated = {wall / sim:.3f})")
    print(f"{'quantity (after 2 s)':34s} {'value':>12s}")
    for k, v in e.items():
        print(f"{k:34s} {v:12.4g}")
    f = driving_figures(r)
    print(f"after {FIGURES_FROM:g} s: lateral error max {f['lateralErrorMax']:.3f} m, rms {f['lateralErrorRms']:.3f} m; "
          f"wheel angle 0.3-1.5 Hz rms {f['weaveRms']:.2f} deg; driver torque rms {f['driverTorqueRms']:.2f} N.m, "
          f"max {f['driverTorqueMax']:.2f} N.m")
    print(f"wrote {args.out}")
    return r, e, wall


if __name__ == "__main__":
    main()
