#!/usr/bin/python3
"""Draws the detection time against false-alarm rate of the paper's 45 rows
(issue 18, item 3) from `ftimu-tune --curve` files.

    tools/plot_tune_curve.py OUT.png LABEL=CURVE.csv [LABEL=CURVE.csv ...]
    tools/plot_tune_curve.py --table LABEL=CURVE.csv [LABEL=CURVE.csv ...]

One row of panels per CSV (e.g. real=curve_ansfl.csv sim=curve_sim.csv), one panel per
automaton; in each, one line per fault row of that sensor: the mean time to isolation (of the runs
isolated) against the false alarms per hour that the automaton's threshold scale
predicts; a scale at which no run of the row was isolated is left out. The
shipped thresholds (scale 1) are ringed. Rates below 1e-6 per hour are drawn at 1e-6.
--table prints instead the markdown tables of docs/FDIR.md: the rates per automaton and
scale, and per row its isolations and mean t_d at the scales 0.5, 1, 2 and 4.
Needs Debian's python3-matplotlib (hence /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SENSORS = ["accel", "gyro", "mag"]
# The axis by colour (the last letter of the paper's symbol), the fault by marker.
AXIS_COLOURS = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green",
                "p": "tab:blue", "q": "tab:orange", "r": "tab:green"}
FAULT_MARKERS = {"bias": "o", "slow drift": "v", "fast drift": "^", "zero": "s", "frozen": "x"}
FLOOR = 1e-6


def read(path):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            key = (r["sensor"], r["symbol"], r["fault"])
            rows.setdefault(key, []).append(
                (float(r["scale"]), float(r["alarms_per_hour"]), int(r["runs"]),
                 int(r["isolated"]), float(r["td_mean"])))
    return rows


TABLE_SCALES = [0.5, 1.0, 2.0, 4.0]


def rate_text(r):
    if r != r:
        return "-"
    return "< 1e-6" if r < FLOOR else f"{r:.2g}"


def table(sets):
    data = [(label, read(path)) for label, path in sets]
    print("| data | automaton | " + " | ".join(f"/h at ×{k:g}" for k in TABLE_SCALES) + " |")
    print("| --- | --- |" + " --- |" * len(TABLE_SCALES))
    for label, rows in data:
        for sensor in SENSORS:
            rates = {}
            for (s, _, _), points in rows.items():
                if s == sensor:
                    for scale, rate, *_ in points:
                        rates[scale] = rate
            print(f"| {label} | {sensor} | " +
                  " | ".join(rate_text(rates.get(k, float("nan"))) for k in TABLE_SCALES) + " |")
    print()
    head = " | ".join(f"{label} ×{k:g}" for label, _ in data for k in TABLE_SCALES)
    print("| row | fault | " + head + " |")
    print("| --- | --- |" + " --- |" * (len(TABLE_SCALES) * len(data)))
    keys = list(data[0][1].keys())
    for key in keys:
        cells = []
        for _, rows in data:
            by_scale = {p[0]: p for p in rows.get(key, [])}
            for k in TABLE_SCALES:
                p = by_scale.get(k)
                if p is None or p[2] == 0:
                    cells.append("-")
                else:
                    td = f" {p[4]:.2f}" if p[3] else ""
                    cells.append(f"{p[3]}/{p[2]}{td}")
        print(f"| {key[1]} | {key[2]} | " + " | ".join(cells) + " |")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    if sys.argv[1] == "--table":
        table([a.split("=", 1) for a in sys.argv[2:]])
        return
    out = sys.argv[1]
    sets = [a.split("=", 1) for a in sys.argv[2:]]
    fig, axes = plt.subplots(len(sets), 3, figsize=(15, 4.2 * len(sets)), squeeze=False)
    for row_axes, (label, path) in zip(axes, sets):
        data = read(path)
        for ax, sensor in zip(row_axes, SENSORS):
            drawn = 0
            for (s, symbol, fault), points in sorted(data.items()):
                if s != sensor:
                    continue
                points.sort()
                xs, ys = [], []
                for scale, rate, runs, isolated, td in points:
                    if runs == 0 or rate != rate or isolated == 0:
                        continue
                    xs.append(max(rate, FLOOR))
                    ys.append(td)
                    if scale == 1.0:
                        ax.plot([max(rate, FLOOR)], [td], "o", mfc="none", mec="k", ms=10)
                if xs:
                    drawn += 1
                    ax.plot(xs, ys, lw=1, color=AXIS_COLOURS[symbol[-1]],
                            marker=FAULT_MARKERS[fault], ms=4, label=f"{symbol} {fault}")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("false alarms per hour (predicted; 1e-6 and below at 1e-6)")
            ax.set_ylabel("mean t_d [s] of the runs isolated")
            ax.set_title(f"{label}: {sensor} automaton")
            ax.grid(True, which="both", alpha=0.3)
            if drawn:
                ax.legend(fontsize=6, ncol=3)
            else:
                ax.text(0.5, 0.5, "no fault of this sensor isolated\n(no pair with two of them?)",
                        ha="center", va="center", transform=ax.transAxes)
    fig.suptitle("Detection time against false-alarm rate (ftimu-tune --curve); ringed: shipped thresholds")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
