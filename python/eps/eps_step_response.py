"""EpsPlant steer response: the driver applies a torque step to the steering wheel (assist
off, as in the paper) while the load motor reproduces a rack-centring spring
Fr = Kr * ur (the master commands il = -Fr / K_F, K_F = 2*pi*eta*Nl*kt,l/p, docs/sources.md §1.5
and the sign convention of §1.1).

At rest the torques balance: Tcc = Td, Fr = Td/rp, ur = Fr/Kr, thetac = ur/rp + Td/Kc,
which the summary compares with the simulation. Writes a CSV and a plot.

    eps-step-response [--out DIR] [--fmi 2|3]
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path


from eps.cli import OUTPUT, RUN, group, parser
from eps.fmu import ROOT
from eps.fmu import Slave
from eps.system import add_param_option, block, params_of
from eps.linear_plant import read_parameters

KR = 23_900.0  # rack-centring stiffness to emulate [N/m] (docs/sources.md §1.3, Parmar & Hung)
TD = 5.0       # driver torque step [N.m]
T_STEP = 0.5   # [s]
STOP = 20.0    # [s]
H = 1e-3       # communication step [s]
OUT = ["steeringWheelAngle", "steeringWheelSpeed", "rackPosition", "rackSpeed",
       "torsionBarTorque", "rackForce", "loadMotorSpeed"]


def run(version: int = 2, params: dict | None = None):
    """The step response; `params`: EpsPlant's parameters over its defaults (the
    reference reads them back from the FMU)."""
    s = Slave("EpsPlant", version, instance_name="steer")
    try:
        s.init(**(params or {}))
        p = read_parameters(s)
        kf = 2 * math.pi * p["screwEfficiency"] * p["beltRatio"] * p["loadMotorTorqueConstant"] / p["screwLead"]
        rows = []
        n = round(STOP / H)
        il = 0.0
        for k in range(n + 1):
            t = k * H
            td = TD if t >= T_STEP else 0.0
            s.set(driverTorque=td, loadCurrent=il)
            y = dict(zip(OUT, s.get(*OUT)))
            rows.append({"time": t, "driverTorque": td, "loadCurrent": il, **y})
            # the load motor emulates the spring from the measured rack position
            il = -KR * y["rackPosition"] / kf
            if k < n:
                s.step(H)
        return p, kf, rows
    finally:
        s.close()


def summary(p, rows):
    last = rows[-1]
    rp, kc = p["pinionRadius"], p["torsionBarStiffness"]
    fr = TD / rp
    expected = {
        "torsionBarTorque": TD,
        "rackForce": fr,
        "rackPosition": fr / KR,
        "steeringWheelAngle": fr / KR / rp + TD / kc,
    }
    return [(name, last[name], want, abs(last[name] - want) / abs(want)) for name, want in expected.items()]


def plot(rows, path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [r["time"] for r in rows]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, [r["driverTorque"] for r in rows], label="driverTorque Td")
    ax[0].plot(t, [r["torsionBarTorque"] for r in rows], label="torsionBarTorque Tcc")
    ax[0].set_ylabel("N·m")
    ax[1].plot(t, [math.degrees(r["steeringWheelAngle"]) for r in rows])
    ax[1].set_ylabel("steeringWheelAngle [deg]")
    ax[2].plot(t, [1e3 * r["rackPosition"] for r in rows])
    ax[2].set_ylabel("rackPosition [mm]")
    ax[3].plot(t, [1e-3 * r["rackForce"] for r in rows], label="rackForce (plant)")
    ax[3].plot(t, [1e-3 * KR * r["rackPosition"] for r in rows], "--", label="Kr·ur (emulated spring)")
    ax[3].set_ylabel("kN")
    ax[3].set_xlabel("time [s]")
    for a in (ax[0], ax[3]):
        a.legend(loc="lower right")
    for a in ax:
        a.grid(True)
    fig.suptitle(f"EpsPlant: {TD} N·m driver-torque step against a {KR / 1e3:.1f} kN/m rack spring (assist off)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = parser(__doc__)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=ROOT / "out" / "eps_step_response")
    group(ap, RUN).add_argument("--fmi", type=int, choices=[2, 3], default=2)
    add_param_option(ap)
    args = ap.parse_args(argv)
    given = params_of(ap, args, block("plant", "EpsPlant"), args.fmi)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    p, kf, rows = run(args.fmi, given.get("plant"))
    wall = time.perf_counter() - t0
    with open(args.out / "eps_step_response.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, args.out / "eps_step_response.png")
    print(f"EpsPlant (FMI {args.fmi}) steer response, {STOP:g} s at {H * 1e3:g} ms, wall {wall:.2f} s; K_F = {kf:.1f} N/A")
    print(f"{'final value':22s} {'simulated':>12s} {'at rest':>12s} {'rel. diff':>10s}")
    worst = 0.0
    for name, got, want, rel in summary(p, rows):
        print(f"{name:22s} {got:12.6g} {want:12.6g} {rel:10.2e}")
        worst = max(worst, rel)
    print(f"wrote {args.out / 'eps_step_response.csv'} and {args.out / 'eps_step_response.png'}")
    return worst


if __name__ == "__main__":
    main()
