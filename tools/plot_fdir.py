#!/usr/bin/python3
"""Redraws the paper's Figures 2-7 from ftimu-bench-fdir runs.

    tools/plot_fdir.py FIG_DIR [OUT_DIR]

FIG_DIR holds the CSVs written by `ftimu-bench-fdir --figures FIG_DIR`
(t, healthy, faulty, voted: one Euler angle of the healthy IMU's filter, the
faulty IMU's filter and the voted output, rad). Writes OUT_DIR/fdir_<name>.png
(default docs/img). Needs Debian's python3-matplotlib (hence /usr/bin/python3).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TITLES = {
    "fig2_bias_ax_theta": ("Fig. 2: bias on a_x (0.2 g), fault 10 s after take-off (t = 10 + 5 s)", "θ"),
    "fig3_drift_p_phi": ("Fig. 3: drift on Ω_p (0.2 rad/s²), fault 15 s after take-off (t = 15 + 5 s)", "φ"),
    "fig4_drift_r_psi": ("Fig. 4: drift on Ω_r (0.2 rad/s²), fault 21 s after take-off (t = 21 + 5 s)", "ψ"),
    "fig5_zero_mx_psi": ("Fig. 5: M_x set to zero, fault 10 s after take-off (t = 10 + 5 s)", "ψ"),
    "fig6_drift_my_psi": ("Fig. 6: drift on M_y (0.2 |M_E|/s), fault 12 s after take-off (t = 12 + 5 s)", "ψ"),
    "fig7_zero_mz_psi": ("Fig. 7: M_z set to zero, fault 26 s after take-off (t = 26 + 5 s)", "ψ"),
}


def read(path):
    cols = {"t": [], "healthy": [], "faulty": [], "voted": []}
    with open(path) as f:
        for row in csv.DictReader(f):
            for k in cols:
                cols[k].append(float(row[k]))
    return cols


def unwrap(v):
    out, off = [], 0.0
    for i, x in enumerate(v):
        if i and not math.isnan(x) and not math.isnan(v[i - 1]):
            d = x - v[i - 1]
            if d > math.pi:
                off -= 2 * math.pi
            elif d < -math.pi:
                off += 2 * math.pi
        out.append(x + off)
    return out


def main():
    fig_dir = sys.argv[1]
    out_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/img"
    os.makedirs(out_dir, exist_ok=True)
    for name, (title, angle) in TITLES.items():
        path = os.path.join(fig_dir, name + ".csv")
        if not os.path.exists(path):
            continue
        c = read(path)
        fig, ax = plt.subplots(figsize=(8, 3.9))
        for key, style, label in (("healthy", "g-", angle + "_h (healthy IMU)"),
                                  ("faulty", "r--", angle + "_f (faulty IMU)"),
                                  ("voted", "k-", angle + "_v (voted)")):
            ax.plot(c["t"], [math.degrees(x) for x in unwrap(c[key])], style, lw=1.0, label=label)
        # The faulty filter may run away (a drifting gyro): keep the healthy and
        # voted traces readable, as the paper's figures do.
        ref = [math.degrees(x) for x in unwrap(c["healthy"]) + unwrap(c["voted"]) if not math.isnan(x)]
        ax.set_ylim(min(ref) - 15.0, max(ref) + 15.0)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(angle + " [deg]")
        # Two lines: the longest title did not fit the figure's width on one.
        ax.set_title(title + "\n(duplex, simulated paper profile)", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "fdir_" + name + ".png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
