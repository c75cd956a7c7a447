#!/usr/bin/python3
"""Plot the attitude error of one BROAD trial over time (from `ftimu-eval --error-csv`).

usage: tools/plot_accuracy.py ERROR_CSV OUT_PNG [TITLE]
Uses Debian's python3-numpy and python3-matplotlib only.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    data = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    title = sys.argv[3] if len(sys.argv) > 3 else "ftimu attitude UKF on BROAD"
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax1.plot(data["t"], data["error_deg"], lw=0.6, color="tab:red")
    ax1.set_ylabel("total error [°]\n(heading offset removed)")
    ax1.grid(alpha=0.3)
    ax1.set_title(title)
    def unwrapped(column):
        # Roll and yaw jump at ±180° (BROAD's board lies upside down): unwrap for reading.
        values = np.radians(data[column])
        finite = np.isfinite(values)
        values[finite] = np.unwrap(values[finite])
        return np.degrees(values)

    for name, color in (("roll", "tab:blue"), ("pitch", "tab:orange"), ("yaw", "tab:green")):
        ax2.plot(data["t"], unwrapped(name), lw=0.6, color=color, label=f"{name} (ftimu)")
        ax2.plot(data["t"], unwrapped(name + "_ref"), lw=0.6, ls="--", color=color, alpha=0.6, label=f"{name} (truth)")
    ax2.set_ylabel("angle [°]")
    ax2.set_xlabel("t [s]")
    ax2.legend(ncol=3, fontsize=7, loc="upper right")
    ax2.grid(alpha=0.3)
    fig.text(0.01, 0.005, "Data: BROAD (Laidig, Caruso, Cereatti, Seel; Data 6(7), 2021), CC BY 4.0", fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
