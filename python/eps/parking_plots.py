"""Case 1's plots (a part of parking.py): the inputs, the sensors, the states and their
estimates, and the torque against the angle (cf. the paper's Fig. 7(c))."""

from __future__ import annotations

from pathlib import Path

import numpy as np

def plot(r, out: Path, variant: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = r["time"]
    deg = np.degrees
    # Fig. 7(c): driver torque and torsion-bar torque against the steering-wheel angle
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(deg(r["steeringWheelAngle"]), r["driverTorque"], label="driver torque Td")
    ax.plot(deg(r["steeringWheelAngle"]), r["torsionBarTorque"], "--", label="torsion-bar torque Tcc")
    ax.set_xlabel("steering-wheel angle θc [deg]")
    ax.set_ylabel("N·m")
    ax.grid(True)
    ax.legend()
    ax.set_title(f"Parking at standstill ({variant}): torque vs angle (cf. Fig. 7(c))")
    fig.tight_layout()
    fig.savefig(out / f"parking_{variant}_torque_angle.png", dpi=110)
    plt.close(fig)
    # Fig. 8: states and estimates
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    pairs = [("steeringWheelAngle", "steeringWheelAngleEstimated", "θc [deg]", deg),
             ("steeringWheelSpeed", "steeringWheelSpeedEstimated", "θ̇c [deg/s]", deg),
             ("rackPosition", "rackPositionEstimated", "ur [mm]", lambda x: 1e3 * x),
             ("rackSpeed", "rackSpeedEstimated", "u̇r [mm/s]", lambda x: 1e3 * x)]
    for a, (true, est, label, f) in zip(ax, pairs):
        a.plot(t, f(r[true]), label="plant")
        a.plot(t, f(r[est]), "--", label="estimate")
        a.set_ylabel(label)
        a.grid(True)
    ax[0].legend(loc="upper right")
    ax[-1].set_xlabel("time [s]")
    fig.suptitle(f"States and their estimates ({variant}, cf. Fig. 8)")
    fig.tight_layout()
    fig.savefig(out / f"parking_{variant}_states.png", dpi=110)
    plt.close(fig)
    # Fig. 9: unknown inputs and their estimates, and the load-force tracking
    fig, ax = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    ax[0].plot(t, r["driverTorque"], label="driver torque Td (applied)")
    ax[0].plot(t, r["driverTorqueEstimated"], "--", label="estimate")
    ax[0].set_ylabel("N·m")
    ax[1].plot(t, 1e-3 * r["rackForceReference"], label="rackForceReference (front assembly)")
    ax[1].plot(t, 1e-3 * r["rackForce"], label="rackForce (plant)")
    ax[1].plot(t, 1e-3 * r["rackForceEstimated"], "--", label="estimate")
    ax[1].set_ylabel("kN")
    ax[1].set_xlabel("time [s]")
    for a in ax:
        a.grid(True)
        a.legend(loc="upper right", fontsize=8)
    fig.suptitle(f"Unknown inputs and their estimates ({variant}, cf. Fig. 9)")
    fig.tight_layout()
    fig.savefig(out / f"parking_{variant}_inputs.png", dpi=110)
    plt.close(fig)
    # the adapter's sensors: measured against true over a short window, and the errors
    if "steeringWheelAngleMeasured" in r and np.any(r["steeringWheelAngleMeasured"] != 0.0):
        w = (t >= 2.9) & (t <= 3.1)  # about the turn at the first peak, where the wheel is slow
        fig, ax = plt.subplots(2, 2, figsize=(10, 6))
        ax[0, 0].plot(t[w], deg(r["steeringWheelAngle"][w]), label="plant θc")
        ax[0, 0].step(t[w], deg(r["steeringWheelAngleMeasured"][w]), where="post", label="encoder (4096/rev)")
        ax[0, 0].set_ylabel("θc [deg]")
        ax[1, 0].plot(t[w], 1e3 * r["rackPosition"][w], label="plant ur")
        ax[1, 0].step(t[w], 1e3 * r["rackPositionMeasured"][w], where="post", label="load-motor encoder")
        ax[1, 0].set_ylabel("ur [mm]")
        ax[1, 0].set_xlabel("time [s]")
        e_th = deg(r["steeringWheelAngleMeasured"] - r["steeringWheelAngle"])
        e_ur = 1e6 * (r["rackPositionMeasured"] - r["rackPosition"])
        ax[0, 1].hist(e_th, bins=60)
        ax[0, 1].set_xlabel("θc measured − true [deg]")
        ax[1, 1].hist(e_ur, bins=60)
        ax[1, 1].set_xlabel("ur measured − true [µm]")
        for a in ax[:, 0]:
            a.grid(True)
            a.legend(loc="upper left", fontsize=8)
        fig.suptitle(f"HardwareAdapter sensors ({variant}): quantisation as the rig's frames carry it")
        fig.tight_layout()
        fig.savefig(out / f"parking_{variant}_sensors.png", dpi=110)
        plt.close(fig)


# the AssistController's parameters for each --assist, and what each acts on
