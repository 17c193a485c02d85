"""FrontAssembly sweeps through fmpy (FMU2Slave/FMU3Slave):

1. kinematics: the rack over its travel; steer angle δe and camber γ of both wheels
   against the rack position, like the paper's Fig. 7(a) and (b);
2. parking: a standstill sinusoidal rack sweep (±65 mm, 0.1 Hz, zero speed); the
   reference rack force against the rack position shows the tyre's hysteresis loop.

Writes CSVs and plots.

    eps-front-assembly-sweep [--out DIR] [--fmi 2|3]
"""

from __future__ import annotations

import csv
import math
from pathlib import Path


from eps.system import add_param_option, block, params_of
from eps.fmu import ROOT
from eps.fmu import Slave
from eps.cli import OUTPUT, RUN, group, parser

KIN = ["steerAngleFrontLeft", "steerAngleFrontRight", "camberFrontLeft", "camberFrontRight",
       "kingpinAngleFrontLeft", "kingpinAngleFrontRight", "steeringGearRatioFrontLeft",
       "steeringGearRatioFrontRight"]
AMPLITUDE = 0.065  # [m]
FREQUENCY = 0.1    # [Hz]


def kinematic_sweep(version=2, n=321, travel=0.08, **params):
    s = Slave("FrontAssembly", version, instance_name="kinematics")
    try:
        s.init(**params)
        rows = []
        for k in range(n):
            ur = -travel + 2 * travel * k / (n - 1)
            s.set(rackPosition=ur)
            rows.append({"rackPosition": ur, **dict(zip(KIN, s.get(*KIN)))})
        return rows
    finally:
        s.close()


def parking_sweep(version=2, step=1e-3, periods=2, **params):
    """Rack position and speed imposed at every communication point; standstill."""
    s = Slave("FrontAssembly", version, instance_name="parking")
    try:
        s.init(**params)
        rows = []
        n = round(periods / FREQUENCY / step)
        w = 2 * math.pi * FREQUENCY
        for k in range(n + 1):
            t = k * step
            ur, vr = AMPLITUDE * math.sin(w * t), AMPLITUDE * w * math.cos(w * t)
            s.set(rackPosition=ur, rackSpeed=vr)
            fr, bl, br = s.get("rackForceReference", "boreTorqueFrontLeft", "boreTorqueFrontRight")
            rows.append({"time": t, "rackPosition": ur, "rackSpeed": vr, "rackForceReference": fr,
                         "boreTorqueFrontLeft": bl, "boreTorqueFrontRight": br})
            if k < n:
                s.step(step)
        return rows
    finally:
        s.close()


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def plot(kin, park, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ur = [1e3 * r["rackPosition"] for r in kin]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for side, style in (("Left", "-"), ("Right", "--")):
        ax[0].plot(ur, [math.degrees(r[f"steerAngleFront{side}"]) for r in kin], style, label=f"{side.lower()} wheel")
        ax[1].plot(ur, [math.degrees(r[f"camberFront{side}"]) for r in kin], style, label=f"{side.lower()} wheel")
    ax[0].set_ylabel("steer angle δe [deg]")
    ax[1].set_ylabel("camber γ [deg] (top outboard > 0)")
    for a in ax:
        a.set_xlabel("rack position ur [mm]")
        a.grid(True)
        a.legend()
    fig.suptitle("FrontAssembly kinematics (cf. paper Fig. 7(a), (b))")
    fig.tight_layout()
    fig.savefig(out / "front_assembly_kinematics.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot([1e3 * r["rackPosition"] for r in park], [1e-3 * r["rackForceReference"] for r in park])
    ax.set_xlabel("rack position ur [mm]")
    ax.set_ylabel("rackForceReference [kN]")
    ax.set_title(f"Standstill rack sweep ±{AMPLITUDE * 1e3:.0f} mm at {FREQUENCY} Hz: tyre hysteresis")
    ax.grid(True)
    fig.tight_layout()
    fig.savefig(out / "front_assembly_parking_loop.png", dpi=110)
    plt.close(fig)


def loop_half_width(rows):
    """Half the jump of the rack force between the rising and falling crossings of ur = 0
    in the last period."""
    last = rows[len(rows) // 2:]
    up = [r["rackForceReference"] for a, r in zip(last, last[1:])
          if a["rackPosition"] < 0 <= r["rackPosition"]]
    down = [r["rackForceReference"] for a, r in zip(last, last[1:])
            if a["rackPosition"] > 0 >= r["rackPosition"]]
    return 0.5 * (up[0] - down[0])


def main(argv=None):
    ap = parser(__doc__)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "front_assembly")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    add_param_option(ap)
    args = ap.parse_args(argv)
    given = params_of(ap, args, block("frontAssembly", "FrontAssembly"), args.fmi).get("frontAssembly", {})
    args.out.mkdir(parents=True, exist_ok=True)
    kin = kinematic_sweep(args.fmi, **given)
    park = parking_sweep(args.fmi, **given)
    write_csv(kin, args.out / "front_assembly_kinematics.csv")
    write_csv(park, args.out / "front_assembly_parking.csv")
    plot(kin, park, args.out)
    peak = max(abs(r["rackForceReference"]) for r in park)
    print(f"FrontAssembly (FMI {args.fmi}): steer at ur = -80 mm: left {math.degrees(kin[0]['steerAngleFrontLeft']):.2f} deg, "
          f"right {math.degrees(kin[0]['steerAngleFrontRight']):.2f} deg")
    print(f"parking loop: half width at ur = 0: {loop_half_width(park):.0f} N, peak |Fr| = {peak:.0f} N")
    print(f"wrote {args.out}")
    return kin, park


if __name__ == "__main__":
    main()
