"""The paper's Case 1, parking at standstill: the six FMUs of systems/parking.toml in an
fmpy master (FMU2Slave/FMU3Slave):

    Driver --driverTorque--> EpsPlant --steeringWheelAngle, loadMotorAngle, torsionBarTorque--> HardwareAdapter
    HardwareAdapter --steeringWheelAngleMeasured, rackPositionMeasured--> Observer
    EpsPlant --rackPosition, rackSpeed--> FrontAssembly --rackForceReference--> LoadController
    Observer --rackForceEstimated--> LoadController --loadCurrentReference--> HardwareAdapter
    HardwareAdapter --loadCurrent, assistCurrent--> EpsPlant
    EpsPlant --steeringWheelAngle, steeringWheelSpeed--> Driver

Assist off (ia = 0), as in the paper; `--assist sensor|estimate|virtual` puts the AssistController
in the loop (python/eps/assisted_parking.py compares them), `--assist linear --assist-gain G`
a linear boost on the torque sensor; every law keeps the controller's lead filter, damping
and fade unless `--no-lead`, `--damping K`, `--fade T` say otherwise. `--param C.N=V` sets
any component's parameter, checked against its FMU's description. Rates: plant, adapter and controller 1 ms, observer
5 ms, driver and front assembly 10 ms. `--adapter simulated` (default) puts the
HardwareAdapter's in-process rig between the controllers and the plant: the description in
the Gauss-Seidel master of system.py, the variant being its parameter set of that name;
`--adapter udp` puts the plant and the driver in rig-emulator (the master runs
FrontAssembly, Observer, LoadController and the adapter over UDP on loopback);
`--adapter none` gives ideal sensors (the measured signals straight from the plant, the
rack through the load-motor angle), in a hand-ordered loop of the same schedule.

Each FMU is stepped on its own grid; at a communication point its outputs are read after
the inputs they depend on are set from the latest outputs of the others (the driver, the
front assembly and the adapter have direct feedthrough, and the plant's rack force from
the currents), then its other inputs are set and it steps.

    eps-parking [--variant nominal|uncertain|noise] [--fmi 2|3]
                                      [--adapter simulated|udp|none] [--ideal]
                                      [--assist off|sensor|estimate|virtual|linear] [--assist-gain G]
                                      [--no-lead] [--damping K] [--fade T] [--param C.N=V ...]
                                      [--fmu C=PATH ...] [--assist-file FILE] [--master fmpy|native]
                                      [--out DIR]
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np



from eps.cli import LAW, OUTPUT, RIG, RUN, group, parser
from eps.fmu import ROOT
from eps.fmu import Slave, start_values
from eps import law as lawfile
from eps.parking_osp import run_jacobi
from eps.parking_plots import plot
from eps.parking_udp import run_udp
from eps.rig import (ADAPTER_OUT, ASSISTED_PARKING, ASSIST_SOURCES, OBS_OUT, PLANT_OUT, SOURCE_NAMES,
                     VIRTUAL_SENSOR_OBSERVER, estimation_errors, force_error_limit, observer_instants, rms,
                     write_csv)
from eps.rig import add_law_options, law_extras, linear_assist
from eps.system import (MASTERS, Limit, System, add_fmu_option, add_master_option, add_param_option,
                        check_places, diverged, fmus_of, params_of)

# the rig: systems/parking.toml (its FMUs, rates, connections and sets)
SYSTEM = System.load("parking")
STOP = SYSTEM.stop_time        # two periods of the 12 s reference
H = SYSTEM.base_step           # base tick: plant, adapter and controller
# the HardwareAdapter's watchdogTimeout against rig-emulator. The 20 ms default guards a
# real rig; the emulator is a process on a shared machine that now and then answers tens of
# ms late, and in lockstep the run's numbers do not depend on when the answer comes.
OBSERVER_EVERY = SYSTEM.every("observer")      # 5 ms
SLOW_EVERY = SYSTEM.every("driver")            # 10 ms: driver and front assembly
if SYSTEM.every("frontAssembly") != SLOW_EVERY or any(
        SYSTEM.every(c) != 1 for c in ("plant", "loadController", "hardwareAdapter")):
    raise ValueError("systems/parking.toml: this master steps the driver and the front assembly together, "
                     "and the plant, the adapter and the load PI at the base step")
# the instances of Case 1 and their models
INSTANCES = {c.name: c.model for c in SYSTEM.components.values()}
# docs/sources.md §6.4: +20 % on these plant parameters while the observer keeps the nominal
# (the description's uncertain set)
UNCERTAIN = [k.split(".", 1)[1] for k in SYSTEM.parameter_sets["uncertain"]["scaled"]]
if (SYSTEM.parameter_sets["uncertain"]["scale"] != 1.2
        or any(not k.startswith("plant.") for k in SYSTEM.parameter_sets["uncertain"]["scaled"])):
    raise ValueError("systems/parking.toml: the uncertain set is the plant's parameters times 1.2 here")
# 12-bit encoder angle noise (the description's noise set) and a fine rack sensor for the
# ideal sensors (docs/sources.md §6.4)
NOISE = {"angle": SYSTEM.parameter_sets["noise"]["values"]["hardwareAdapter.angleNoise"], "rack": 1e-6}


def plant_parameters(variant: str, nominal: dict[str, float]) -> dict[str, float]:
    if variant == "uncertain":
        return {k: 1.2 * nominal[k] for k in UNCERTAIN}
    return {}


def rack_per_radian(version: int = 2) -> float:
    """Rack travel per load-motor radian, screwLead / beltRatio / 2π, as the HardwareAdapter
    converts it (the rig measures the rack through the load-motor encoder): the drive's
    constants (src/models/load_drive.rs), read from EpsPlant's description, whose
    parameters default to them."""
    p = start_values("EpsPlant", version)
    return p["screwLead"] / p["beltRatio"] / (2.0 * math.pi)


def adapter_parameters(variant: str, ideal: bool, extra: dict | None, seed: int = 1) -> dict:
    """The simulated adapter's settings: quantisation, delay and current loop as the rig
    has them, or ideal (no quantisation, no delay, an instantaneous current loop)."""
    p = {}
    if ideal:
        p.update(quantization=False, transportDelay=0, currentLoopBandwidth=1e7)
    if variant == "noise":
        p.update(angleNoise=NOISE["angle"], noiseSeed=seed)
    p.update(extra or {})
    return p


def check_limits(t: float, values: dict, limits: dict[str, float]):
    for name, bound in limits.items():
        v = values[name]
        if not abs(v) <= bound:  # also NaN
            raise diverged(t, name, bound, v)


def run(variant: str = "nominal", version: int = 2, seed: int = 1, stop: float = STOP,
        scheme: str = "gauss-seidel", driver: dict | None = None, adapter: str = "simulated",
        adapter_params: dict | None = None, ideal: bool = False, front: str | None = None,
        emulator_args: list[str] | None = None, ports: tuple[int, int] = (20000, 20001),
        params: dict[str, dict] | None = None, limits: dict[str, float] | None = None,
        limits_from: float = 0.0, log=None, assist: dict | None = None,
        fmus: dict[str, Path] | None = None, out: Path | None = None, master: str = "fmpy"):
    """One run of Case 1. `adapter`: "none" (the measured signals straight from the plant),
    "simulated" (the HardwareAdapter's in-process rig between the controllers and the plant)
    or "udp" (the HardwareAdapter over UDP to rig-emulator, which holds plant and driver).
    `front`: where FrontAssembly reads the rack: "plant" (default with the plant in the
    master) or "measured" (the adapter's; always so over UDP).
    `params`: start values by instance name (plant, frontAssembly, observer, loadController,
    driver, hardwareAdapter), applied after the variant's. `limits`: bounds on |signal| for
    plant outputs, driverTorque, rackForceReference, loadCurrentReference and
    rackForceError (rackForce − rackForceReference), checked every 10 ms from `limits_from`;
    leaving one raises `eps.system.Diverged` naming the time, the signal and its value. `log`: the
    FMUs' message handler (eps.Slave). `assist`: None (assist off, as in the paper) or the
    AssistController's parameters ({} for its defaults): it reads the adapter's torque
    sensor, angle and speed (or the plant's, without adapter) and the Observer's T̂d, and
    sets the adapter's assist current reference (or the plant's assist current). `fmus`:
    FMU files of one's own in components' places ({component: path}, the simulated adapter
    only; docs/swap_a_block.md); an own assistController adds the AssistController's place
    to the rig, with `assist` or no parameters of its own. `out`: over UDP, the folder that
    keeps the emulator's trace and its record of the frames (r["emulatorFrames"]); without
    it they are read and removed. `master`: "fmpy" or "native" (the compiled master, the
    same numbers; the described rig only, the simulated adapter)."""
    if master not in MASTERS:
        raise ValueError(f"master {master!r}: allowed {', '.join(MASTERS)}")
    if master == "native" and (scheme == "jacobi" or adapter != "simulated"):
        raise ValueError("the native master runs the described rig: the simulated adapter, Gauss-Seidel")
    if scheme == "jacobi":
        if params or limits or assist is not None:
            raise ValueError("params and limits are provided for the Gauss-Seidel schedule")
        return run_jacobi(variant, version, stop, driver or {})
    if adapter not in ("none", "simulated", "udp"):
        raise ValueError(f"adapter {adapter!r}: allowed none, simulated, udp")
    front = front or ("measured" if adapter == "udp" else "plant")
    params = params or {}
    if adapter == "udp":
        if params or limits or assist is not None:
            raise ValueError("params and limits are provided for the in-process adapters")
        return run_udp(variant, version, stop, driver or {}, adapter_params or {}, emulator_args or [], ports, out)
    if "assistController" in params:
        # the assist's parameters given with the others' (a study's --set)
        if assist is not None:
            raise ValueError("give the AssistController's parameters as `assist` or in `params`, not both")
        assist = dict(params["assistController"])
        params = {c: v for c, v in params.items() if c != "assistController"}
    unknown = set(params) - (set(INSTANCES) - ({"hardwareAdapter"} if adapter == "none" else set()))
    if unknown:
        raise ValueError(f"params for {sorted(unknown)}: not an instance of this run")
    if fmus and adapter != "simulated":
        raise ValueError("FMUs of one's own (--fmu) go into the described rig: the simulated adapter")
    if adapter == "simulated":
        if fmus and "assistController" in fmus and assist is None:
            assist = {}
        return run_described(variant, version, seed, stop, driver or {}, adapter_params, ideal, front,
                             params, limits, limits_from, log, assist, fmus, master)
    return run_ideal(variant, version, seed, stop, driver or {}, params, limits, limits_from, log, assist)


def run_ideal(variant, version, seed, stop, driver, params, limits, limits_from, log, assist):
    """Case 1 with ideal sensors (`adapter="none"`): no HardwareAdapter, the measured
    signals straight from the plant and the rack through the load-motor angle as the rig
    measures it, the currents straight to the plant. A hand-ordered Gauss-Seidel loop in
    the schedule of system.py (the variants as the description's sets say, plus a seeded
    rack noise): an FMU's outputs are read after the inputs they depend on are set, so the
    plant's rack force after this instant's currents."""
    if variant not in ("nominal", "uncertain", "noise"):
        raise ValueError(f"variant {variant!r}: allowed nominal, uncertain, noise")
    plant = Slave("EpsPlant", version, instance_name="plant", log=log)
    fa = Slave("FrontAssembly", version, instance_name="frontAssembly", log=log)
    obs = Slave("Observer", version, instance_name="observer", log=log)
    ctl = Slave("LoadController", version, instance_name="loadController", log=log)
    drv = Slave("Driver", version, instance_name="driver", log=log)
    slaves = [plant, fa, obs, ctl, drv]
    asc = None
    if assist is not None:
        asc = Slave("AssistController", version, instance_name="assistController", log=log)
        slaves.append(asc)
    try:
        nominal = dict(zip(UNCERTAIN, [plant.vars[n].start for n in UNCERTAIN]))
        nominal = {k: float(v) for k, v in nominal.items()}
        plant.init(**{**plant_parameters(variant, nominal), **params.get("plant", {})})
        gain, = plant.get("loadForceGain")
        fa.init(**params.get("frontAssembly", {}))
        obs.init(**params.get("observer", {}))
        drv.init(**{**driver, **params.get("driver", {})})
        ctl.init(**{"loadForceGain": gain, **params.get("loadController", {})})
        if asc:
            asc.init(**assist)
        rng = np.random.default_rng(seed)
        n = round(stop / H)
        # the master steps the observer at its own internal step
        obs_every = max(1, round(params.get("observer", {}).get("observerStep", OBSERVER_EVERY * H) / H))
        rows = []
        td = fr_ref = 0.0
        est = obs.get(*OBS_OUT)
        # the virtual torque sensor, read only for the assist (Case 1's columns stay)
        tcc_est = obs.get("torsionBarTorqueEstimated")[0] if asc else 0.0
        meas = [0.0] * len(ADAPTER_OUT)
        rack_per_rad = rack_per_radian(version)
        wall = time.perf_counter()
        for k in range(n + 1):
            t = k * H
            y = dict(zip(PLANT_OUT, plant.get(*PLANT_OUT)))
            # an ideal rack sensor on the rig's load motor, as the adapter converts it
            theta_l, = plant.get("loadMotorAngle")
            theta_m, rack_m = y["steeringWheelAngle"], theta_l * rack_per_rad
            if variant == "noise":
                theta_m += NOISE["angle"] * rng.standard_normal()
                rack_m += NOISE["rack"] * rng.standard_normal()
            if k % SLOW_EVERY == 0:
                drv.set(steeringWheelAngle=y["steeringWheelAngle"], steeringWheelSpeed=y["steeringWheelSpeed"])
                td, ref = drv.get("driverTorque", "steeringWheelAngleReference")
                fa.set(rackPosition=y["rackPosition"], rackSpeed=y["rackSpeed"])
                fr_ref, = fa.get("rackForceReference")
            if k % obs_every == 0:
                est = obs.get(*OBS_OUT)
                if asc:
                    tcc_est, = obs.get("torsionBarTorqueEstimated")
            il, = ctl.get("loadCurrentReference")
            ia = asc.get("assistCurrentReference")[0] if asc else 0.0
            # the rack force depends on the currents: read after they are set
            plant.set(driverTorque=td, assistCurrent=ia, loadCurrent=il)
            y["rackForce"], = plant.get("rackForce")
            if limits and k % SLOW_EVERY == 0 and t >= limits_from:
                check_limits(t, {**y, "driverTorque": td, "rackForceReference": fr_ref,
                                 "rackForceError": y["rackForce"] - fr_ref, "loadCurrentReference": il}, limits)
            rows.append((t, ref, td, fr_ref, il, ia, *y.values(), *est, *meas))
            if k == n:
                break
            # inputs, then steps
            if k % SLOW_EVERY == 0:
                drv.step(SLOW_EVERY * H)
                fa.step(SLOW_EVERY * H)
            if k % obs_every == 0:
                obs.set(steeringWheelAngleMeasured=theta_m, rackPositionMeasured=rack_m, assistCurrent=ia)
                obs.step(obs_every * H)
            ctl.set(rackForceReference=fr_ref, rackForceEstimated=est[5])
            ctl.step(H)
            if asc:
                asc.set(torsionBarTorqueMeasured=y["torsionBarTorque"], steeringWheelAngleMeasured=y["steeringWheelAngle"],
                        steeringWheelSpeedMeasured=y["steeringWheelSpeed"], driverTorqueEstimated=est[4],
                        torsionBarTorqueEstimated=tcc_est)
                asc.step(H)
            plant.step(H)
        wall = time.perf_counter() - wall
    finally:
        for s in slaves:
            s.close()
    names = ["time", "steeringWheelAngleReference", "driverTorque", "rackForceReference",
             "loadCurrentReference", "assistCurrentReference", *PLANT_OUT, *OBS_OUT, *ADAPTER_OUT]
    data = np.array(rows, dtype=float)
    return {name: data[:, i] for i, name in enumerate(names)}, wall


# FrontAssembly on the rack as the rig measures it (as it must be over UDP)
MEASURED_RACK = {"remove": ["plant.rackPosition -> frontAssembly.rackPosition",
                            "plant.rackSpeed -> frontAssembly.rackSpeed"],
                 "add": ["hardwareAdapter.rackPositionMeasured -> frontAssembly.rackPosition",
                         "hardwareAdapter.rackSpeedMeasured -> frontAssembly.rackSpeed"]}
# the recorded columns, by component, in the order of the returned table
RECORD = {"driver": ["steeringWheelAngleReference", "driverTorque"], "frontAssembly": ["rackForceReference"],
          "loadController": ["loadCurrentReference"], "assistController": ["assistCurrentReference"],
          "plant": PLANT_OUT, "observer": OBS_OUT, "hardwareAdapter": ADAPTER_OUT}
# the signals `limits` may bound (rackForceError: rackForce − rackForceReference)
LIMITED = {**{n: ("plant", n) for n in PLANT_OUT}, "driverTorque": ("driver", "driverTorque"),
           "rackForceReference": ("frontAssembly", "rackForceReference"),
           "loadCurrentReference": ("loadController", "loadCurrentReference")}


def described(front: str = "plant", assisted: bool = False, observer_step: float | None = None) -> System:
    """systems/parking.toml (`assisted`: systems/assisted_parking.toml, the AssistController
    in), with FrontAssembly on the measured rack (`front`) or the Observer at another rate."""
    s = ASSISTED_PARKING if assisted else SYSTEM
    if front == "measured":
        s = s.variant(**MEASURED_RACK)
    elif front != "plant":
        raise ValueError(f"front {front!r}: allowed plant, measured")
    if observer_step is not None:
        s = s.variant(steps={"observer": observer_step})
    return s


def run_described(variant, version, seed, stop, driver, adapter_params, ideal, front, params, limits,
                  limits_from, log, assist, fmus=None, master="fmpy"):
    """Case 1 with the simulated adapter: systems/parking.toml in a master of system.py
    (Gauss-Seidel), the variant being the description's parameter set of that name, with
    `fmus` in their components' places. The load PI's feed-forward gain is the plant's own,
    as read after the plant's initialisation, under the plant's parameters."""
    from eps import system

    if variant not in SYSTEM.parameter_sets:
        raise ValueError(f"variant {variant!r}: allowed {', '.join(SYSTEM.parameter_sets)}")
    sys_ = described(front, assist is not None, params.get("observer", {}).get("observerStep"))
    if fmus:
        sys_ = sys_.variant(fmus=fmus)
    extra = {c: dict(v) for c, v in params.items()}
    extra["driver"] = {**driver, **extra.get("driver", {})}
    extra["hardwareAdapter"] = {**adapter_parameters(variant, ideal, adapter_params, seed),
                                **extra.get("hardwareAdapter", {})}
    if assist is not None:
        extra["assistController"] = dict(assist)
    record = {c: names for c, names in RECORD.items() if c in sys_.components}
    if "assistController" in record and has_output(sys_, version, "assistController", "assistTorque"):
        record["assistController"] = [*record["assistController"], "assistTorque"]
    r, wall = system.simulate(sys_, version, variant, extra, stop=stop, record=record,
                              limits=limit_list(limits), limits_from=limits_from, limits_every=SLOW_EVERY,
                              param_from={"loadController.loadForceGain": "plant.loadForceGain"},
                              log=log, master=master)
    if "assistCurrentReference" not in r:
        r["assistCurrentReference"] = np.zeros_like(r["time"])
    order = ["time", *[n for names in RECORD.values() for n in names], *(["assistTorque"] if "assistTorque" in r else [])]
    return {n: r[n] for n in order}, wall


# places the rig has only when asked for, and how to ask
OPTIONAL_PLACES = {"assistController": "the AssistController's place joins Case 1 with --assist, --assist-file or "
                                       "--fmu assistController=..."}


def has_output(sys_: System, version: int, component: str, name: str) -> bool:
    """Whether the component's FMU (the project's, or one's own in its place) has that output."""
    from eps.fmu import fmu_path, unzipped

    c = sys_.components[component]
    md, _ = unzipped(Path(c.fmu) if c.fmu else fmu_path(c.model, version))
    return any(v.name == name and v.causality == "output" for v in md.modelVariables)


def limit_list(limits: dict[str, float] | None) -> list[Limit]:
    """`run`'s limits ({name: bound}) as the masters check them, every 10 ms."""
    out = []
    for name, bound in (limits or {}).items():
        if name == "rackForceError":
            out.append(force_error_limit(bound))
        elif name in LIMITED:
            out.append(Limit(name, LIMITED[name], bound))
        else:
            raise ValueError(f"limit on '{name}': allowed {', '.join([*LIMITED, 'rackForceError'])}")
    return out


def errors(r, after=0.5):
    """Estimation and tracking errors; estimates at the observer's instants after `after`."""
    m = observer_instants(r, after)
    track = r["rackForce"] - r["rackForceReference"]
    peak = float(np.max(np.abs(r["rackForceReference"])))
    return {
        **estimation_errors(r, m),
        "angle estimate max [rad]": float(np.max(np.abs(r["steeringWheelAngleEstimated"][m] - r["steeringWheelAngle"][m]))),
        "rack estimate max [m]": float(np.max(np.abs(r["rackPositionEstimated"][m] - r["rackPosition"][m]))),
        "Fr tracking rms / peak [-]": rms(track) / peak,
        "Fr reference peak [N]": peak,
        "angle tracking max [rad]": float(np.max(np.abs(r["steeringWheelAngleReference"] - r["steeringWheelAngle"]))),
    }


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--variant", choices=["nominal", "uncertain", "noise"], default="nominal")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    group(ap, RUN).add_argument("--seed", type=int, default=1)
    group(ap, RUN).add_argument("--stop", type=float, default=STOP)
    group(ap, RIG).add_argument("--adapter", choices=["simulated", "udp", "none"], default="simulated",
                    help="simulated: HardwareAdapter with its in-process rig (default); udp: over "
                         "UDP to rig-emulator (plant and driver there); none: ideal sensors")
    group(ap, RIG).add_argument("--udp-ports", default="20000,20001", metavar="EMULATOR,ADAPTER",
                    help="with --adapter udp: the loopback ports of rig-emulator and of the adapter (default 20000,20001)")
    group(ap, RIG).add_argument("--ideal", action="store_true",
                    help="simulated adapter without quantisation, delay or current-loop lag")
    group(ap, LAW).add_argument("--assist", choices=[*ASSIST_SOURCES, "linear"], default="off",
                    help="the AssistController (default curve) on the torque sensor, on the "
                         "driver-torque estimate, or on the virtual torque sensor (the torsion-bar "
                         "torque of the observer's state estimate); linear: a boost of --assist-gain "
                         "times the torque sensor's; off: assist off, as in the paper. Every law keeps "
                         "the controller's lead filter, damping and fade unless switched off")
    group(ap, LAW).add_argument("--assist-gain", type=float, default=1.0, help="with --assist linear: the boost's gain G (default 1)")
    add_law_options(ap)
    lawfile.add_option(ap)
    add_fmu_option(ap)
    add_param_option(ap)
    add_master_option(ap)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "parking")
    args = ap.parse_args(argv)
    fmus = fmus_of(ap, args)
    check_places(ap, fmus, [*SYSTEM.components, *OPTIONAL_PLACES], "Case 1")
    own_law = lawfile.from_args(ap, args, args.fmi)
    if own_law is not None and args.assist not in ("off", "sensor"):
        ap.error("--assist-file: the file's law (its own torqueSource); leave --assist out")
    if args.master == "native" and args.adapter != "simulated":
        ap.error("--master native runs the described rig: --adapter simulated")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.assist == "linear":
        try:
            assist, _ = linear_assist(args.assist_gain, args.out, adapted=False)
        except ValueError as e:
            ap.error(f"--assist-gain: {e}")
    else:
        assist = ASSIST_SOURCES[args.assist] if own_law is None else own_law
    assisted = assist is not None or "assistController" in fmus
    extras = law_extras(ap, args)
    if extras and not assisted:
        ap.error("--no-lead, --damping and --fade set the AssistController's extras: give --assist "
                 "(or --fmu assistController=...) too")
    try:
        rig = described("measured" if args.adapter == "udp" else "plant", assisted).variant(fmus=fmus)
    except ValueError as e:
        ap.error(f"--fmu: {e}")
    given = params_of(ap, args, rig, args.fmi, optional=OPTIONAL_PLACES)
    if given and args.adapter == "udp":
        ap.error("--param: over UDP the plant and the driver are the emulator's; use the simulated adapter")
    if assisted:
        # the law's own values, then the switches, then --param
        assist = {**(assist or {}), **extras, **given.pop("assistController", {})}
    params = {**given, "observer": {**(VIRTUAL_SENSOR_OBSERVER if args.assist == "virtual" else {}),
                                    **given.get("observer", {})}}
    params = {c: v for c, v in params.items() if v} or None
    try:
        ports = tuple(int(x) for x in args.udp_ports.split(","))
        if len(ports) != 2 or not all(1024 <= x <= 65535 for x in ports) or ports[0] == ports[1]:
            raise ValueError
    except ValueError:
        ap.error(f"--udp-ports {args.udp_ports}: expected two different ports in 1024-65535, e.g. 20000,20001")
    r, wall = run(args.variant, args.fmi, args.seed, args.stop, adapter=args.adapter, ideal=args.ideal,
                  assist=assist, params=params, fmus=fmus, master=args.master, ports=ports)
    r = {k: v for k, v in r.items() if isinstance(v, np.ndarray)}
    write_csv(r, args.out / f"parking_{args.variant}.csv")
    plot(r, args.out, args.variant)
    e = errors(r)
    sensors = {"none": "ideal sensors", "simulated": "simulated rig" + (" (ideal)" if args.ideal else ""),
               "udp": "rig-emulator over UDP"}[args.adapter]
    if own_law is not None:
        sensors += f", assisted by the law of {args.assist_file}"
    elif args.assist == "linear":
        sensors += f", assisted by a linear boost G = {args.assist_gain:g} on the torque sensor"
    elif args.assist != "off":
        sensors += f", assisted on the {SOURCE_NAMES[args.assist]}"
    for comp, path in fmus.items():
        sensors += f", {comp} from {path}"
    if args.master == "native":
        sensors += ", compiled master"
    print(f"Parking at standstill, {args.variant}, FMI {args.fmi}, {sensors}: {args.stop:g} s simulated "
          f"in {wall:.2f} s (wall/simulated = {wall / args.stop:.3f})")
    print(f"{'quantity (after 0.5 s)':32s} {'value':>12s}")
    for k, v in e.items():
        print(f"{k:32s} {v:12.4g}")
    for k, v in effort(r).items():
        print(f"{k:32s} {v:12.4g}")
    print(f"wrote {args.out}")
    return r, e, wall


def effort(r, after: float = 0.5) -> dict[str, float]:
    """What an assist is judged by, after the start-up (the assist's fade-in): the driver's
    torque, and the assist's torque at the pinion where it is recorded."""
    late = r["time"] >= after
    out = {"driver torque peak [N.m]": float(np.max(np.abs(r["driverTorque"][late]))),
           "driver torque rms [N.m]": rms(r["driverTorque"][late])}
    if "assistTorque" in r:
        out.update({"assist torque peak [N.m]": float(np.max(np.abs(r["assistTorque"][late]))),
                    "assist torque rms [N.m]": rms(r["assistTorque"][late])})
    return out


if __name__ == "__main__":
    main()
