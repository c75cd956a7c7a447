#!/usr/bin/python3
"""Plots one ftimu-sim flight: the truth attitude and the IMUs' readings.

    ftimu-sim --scenario config/sim/paper_gyro_bias.yaml --out /tmp/flight
    tools/plot_sim.py /tmp/flight --img-dir docs/img   (Debian /usr/bin/python3)

Writes IMG_DIR/sim_truth.png (truth attitude and body rates) and
IMG_DIR/sim_imus.png (accelerometer, gyroscope and magnetometer of every IMU, with
the faults of DIR/scenario.yaml marked). Needs Debian's python3-numpy and
python3-matplotlib only.
"""
import argparse
import glob
import os
import re

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def fault_lines(scenario_path):
    """(imu, text, t) of each fault in the echoed scenario (one flow mapping per line)."""
    faults = []
    if not os.path.exists(scenario_path):
        return faults
    for line in open(scenario_path, encoding="utf-8"):
        m = re.match(r"\s*- \{imu: (\d+), (.*)\}", line)
        if m:
            t = float(re.search(r"\bt: ([-0-9.e+]+)", m.group(2)).group(1))
            faults.append((int(m.group(1)), m.group(2), t))
    return faults


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="output directory of ftimu-sim")
    ap.add_argument("--img-dir", default="docs/img")
    ap.add_argument("--window", nargs=2, type=float, default=None,
                    help="time window [s] of the IMU plot (default: whole flight)")
    args = ap.parse_args()
    os.makedirs(args.img_dir, exist_ok=True)

    truth = read_csv(os.path.join(args.dir, "truth.csv"))
    imus = sorted(glob.glob(os.path.join(args.dir, "imu*.csv*")))
    logs = [read_csv(p) for p in imus]
    faults = fault_lines(os.path.join(args.dir, "scenario.yaml"))

    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for name, label in (("roll", "roll φ"), ("pitch", "pitch θ"), ("yaw", "yaw ψ")):
        ax[0].plot(truth["t"], np.degrees(truth[name]), label=label)
    ax[0].set_ylabel("deg")
    ax[0].set_title("Truth attitude (ZYX Euler, yaw wrapped)")
    ax[0].legend(loc="upper right")
    for name in ("p", "q", "r"):
        ax[1].plot(truth["t"], truth[name], label=name)
    ax[1].set_ylabel("rad/s")
    ax[1].set_xlabel("t [s]")
    ax[1].set_title("Truth body rates")
    ax[1].legend(loc="upper right")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.img_dir, "sim_truth.png"), dpi=110)
    plt.close(fig)

    sensors = (("a", "accelerometer [m/s²]"), ("g", "gyroscope [rad/s]"), ("m", "magnetometer [µT]"))
    fig, ax = plt.subplots(3, 3, figsize=(14, 9), sharex=True)
    for row, (prefix, label) in enumerate(sensors):
        for col, axis in enumerate("xyz"):
            a = ax[row][col]
            for i, log in enumerate(logs):
                col_name = prefix + axis
                ok = np.isfinite(log[col_name])
                a.plot(log["t"][ok], log[col_name][ok], lw=0.6, label="IMU %d" % (i + 1), alpha=0.8)
            for imu, text, t in faults:
                a.axvline(t, color="k", ls="--", lw=0.8)
            a.set_title("%s %s" % (label.split()[0], axis))
            if col == 0:
                a.set_ylabel(label)
            a.grid(alpha=0.3)
            if args.window:
                a.set_xlim(*args.window)
    for a in ax[2]:
        a.set_xlabel("t [s]")
    ax[0][0].legend(loc="upper left", fontsize=8)
    title = "; ".join("IMU %d: %s" % (imu, text) for imu, text, _ in faults) or "no fault"
    fig.suptitle("IMU readings — faults (dashed): " + title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(args.img_dir, "sim_imus.png"), dpi=110)
    plt.close(fig)
    print("wrote", os.path.join(args.img_dir, "sim_truth.png"), "and sim_imus.png")


if __name__ == "__main__":
    main()
