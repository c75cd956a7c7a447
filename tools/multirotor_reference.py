#!/usr/bin/env python3
"""The single-IMU filter against a ground-truth-free reference on multirotor flights.

Flights without ground truth (the ANSFL four-DOT flights, ../shared/data/ansfl-mimu) still
obey one law: the vehicle's velocity stays bounded. A tilt error e makes the integrated
earth-frame acceleration R f + g grow as g e t, so the gyro's integration, with the one
constant bias and the one initial tilt that keep the velocity's variation over the
flight smallest (least squares, the bias's effect linearised and relinearised three
times), is a reference attitude. It is not the truth: on these flights the four units'
references agree within 2-4 deg (median), and each unit's bias comes out the same on
every flight (DOT 1 about (-0.014, 0.008) rad/s in x, y). A periodic flight suits it; a
flight that ends at another speed than it started (straight-1111) does not, and is
reported but left out of the median.

For each flight and IMU this runs `ftimu-replay --mode single` and reports, from 5 s on:
the tilt error against the IMU's own reference (median, 95th percentile), the tilt
spread between the four filters, and the largest gyro bias the filter learned.

    tools/multirotor_reference.py --replay build/release/ftimu-replay \
        --config config/ftimu.yaml --data ../shared/data/ansfl-mimu

Needs python3-numpy and python3-scipy (Debian). Writes only under a temporary folder.
"""
import argparse
import concurrent.futures as futures
import glob
import gzip
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import least_squares

G = 9.80665
SKIP_S = 5.0


def skew(v):
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


def exp_so3(v):
    th = np.linalg.norm(v, axis=-1)[..., None, None]
    k = skew(v)
    safe = np.maximum(th, 1e-12)
    a = np.where(th > 1e-12, np.sin(th) / safe, 1.0)
    b = np.where(th > 1e-12, (1 - np.cos(th)) / safe**2, 0.5)
    return np.eye(3) + a * k + b * (k @ k)


def integrate(w, dt):
    """Body-to-earth rotations of the gyro's integration, the first the identity."""
    steps = exp_so3(w[:-1] * dt[:, None])
    r = np.empty((len(w), 3, 3))
    r[0] = np.eye(3)
    for k in range(len(steps)):
        r[k + 1] = r[k] @ steps[k]
    return r


def roll_pitch(roll, pitch):
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return ry @ rx


def reference(t, w, f):
    """Body-to-NED rotations of the reference attitude, and its gyro bias."""
    dt = np.diff(t)
    a0 = f[: max(2, int(0.5 / np.median(dt)))].mean(0)
    x = np.array([np.arctan2(-a0[1], -a0[2]), np.arctan2(a0[0], np.hypot(a0[1], a0[2])), 0, 0, 0])
    bias = np.zeros(3)
    for _ in range(3):
        rg = integrate(w - bias, dt)
        # A bias change db turns the body by phi(t) = Rg(t)^T (integral of Rg) db.
        acc = np.r_[np.zeros((1, 3, 3)), np.cumsum(rg[:-1] * dt[:, None, None], 0)]
        jac = np.einsum("nji,njk->nik", rg, acc)

        def velocity_variation(p):
            phi = np.einsum("nij,j->ni", jac, p[2:])
            fb = f - np.cross(phi, f)
            a = np.einsum("ij,njk,nk->ni", roll_pitch(p[0], p[1]), rg, fb) + np.array([0, 0, G])
            v = np.r_[np.zeros((1, 3)), np.cumsum(a[:-1] * dt[:, None], 0)][::6]
            return (v - v.mean(0)).ravel()

        p = least_squares(velocity_variation, np.r_[x[:2], 0, 0, 0]).x
        x[:2] = p[:2]
        bias = bias + p[2:]
    rg = integrate(w - bias, dt)
    return np.einsum("ij,njk->nik", roll_pitch(x[0], x[1]), rg), bias


def read_imu(path):
    """The CSV contract's columns, rows with a repeated time stamp dropped (a DOT artefact)."""
    a = np.genfromtxt(gzip.open(path, "rt") if path.endswith(".gz") else path, delimiter=",",
                      names=True)
    keep = np.r_[True, np.diff(a["t"]) > 0]
    return a[keep]


def quat_to_rotation(q):
    w, x, y, z = q.T
    r = np.empty((len(w), 3, 3))
    r[:, 0] = np.c_[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)]
    r[:, 1] = np.c_[2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)]
    r[:, 2] = np.c_[2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]
    return r


def tilt_deg(down_a, down_b):
    return np.degrees(np.arccos(np.clip(np.sum(down_a * down_b, 1), -1, 1)))


def run_imu(args, work, flight, imu):
    a = read_imu(f"{flight}/imu{imu}.csv.gz")
    clean = os.path.join(work, f"{os.path.basename(flight)}_{imu}.csv")
    names = a.dtype.names
    np.savetxt(clean, np.c_[[a[n] for n in names]].T, delimiter=",", header=",".join(names),
               comments="", fmt="%.9g")
    out = clean + ".out.csv"
    subprocess.run([args.replay, "--config", args.config, "--imu", clean, "--out", out, "--mode",
                    "single", "--quiet"], check=True)
    o = np.genfromtxt(out, delimiter=",", names=True)
    ref, bias = reference(a["t"], np.c_[a["gx"], a["gy"], a["gz"]],
                          np.c_[a["ax"], a["ay"], a["az"]])
    idx = np.clip(np.searchsorted(a["t"], o["t"] - 1e-6), 0, len(a) - 1)
    down = quat_to_rotation(np.c_[o["qw"], o["qx"], o["qy"], o["qz"]])[:, 2, :]
    learned = np.abs(np.c_[o["bx"], o["by"], o["bz"]][o["t"] >= SKIP_S]).max()
    return o["t"], down, ref[idx, 2, :], bias, learned


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--replay", required=True, help="the ftimu-replay binary")
    p.add_argument("--config", required=True)
    p.add_argument("--data", required=True, help="folder of flights with imu1..imu4.csv.gz")
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    flights = sorted(os.path.dirname(f) for f in glob.glob(f"{args.data}/**/imu4.csv.gz",
                                                             recursive=True))
    if not flights:
        sys.exit(f"multirotor_reference: no flight with imu1..imu4.csv.gz under {args.data}")
    print("| flight | tilt error vs reference, median [°] | p95 [°] | spread of the 4 filters, "
          "median [°] | p95 [°] | largest learned bias [rad/s] | reference biases [rad/s] |")
    print("|---|---:|---:|---:|---:|---:|---|")
    medians = []
    with tempfile.TemporaryDirectory() as work, futures.ThreadPoolExecutor(args.jobs) as pool:
        for flight in flights:
            runs = list(pool.map(lambda i: run_imu(args, work, flight, i), (1, 2, 3, 4)))
            t0 = runs[0][0]
            errors, downs = [], []
            for t, down, ref, _, _ in runs:
                m = t >= SKIP_S
                errors.append(tilt_deg(down[m], ref[m]))
                downs.append(down[np.clip(np.searchsorted(t, t0 - 1e-6), 0, len(t) - 1)])
            m0 = t0 >= SKIP_S
            spread = np.concatenate([tilt_deg(downs[i][m0], downs[j][m0])
                                     for i in range(4) for j in range(i + 1, 4)])
            err = np.concatenate(errors)
            row = (np.median(err), np.percentile(err, 95), np.median(spread),
                   np.percentile(spread, 95), max(r[4] for r in runs))
            name = os.path.relpath(flight, args.data)
            biases = " ".join("(%.3f %.3f %.3f)" % tuple(r[3]) for r in runs)
            print("| %s | %.1f | %.1f | %.1f | %.1f | %.3f | %s |" % ((name,) + row + (biases,)),
                  flush=True)
            if "straight" not in name:
                medians.append(row)
    m = np.median(np.array(medians), 0)
    print("| **median of the periodic flights** | **%.1f** | %.1f | **%.1f** | %.1f | %.3f | |" %
          tuple(m))


if __name__ == "__main__":
    main()
