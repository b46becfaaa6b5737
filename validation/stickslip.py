#!/usr/bin/python3
"""Stick-slip statistics and stationarity of the stress-controlled points of a flow-curve part
(issue 17 item 1; definitions in docs/validation.md, "Item 1").

For every finished point (result.json and timeseries.csv) of RUNDIR/points/pNNN it writes
RESDIR/points/pNNN/stickslip.json:

- the kept series: the shear rate gdot(t) (column shear_rate, one row per output interval) after
  the first `cut` fraction of the point's time (default 0.1: the response to the stress step);
- its mean with a blocking error (the largest standard error of the block means over the levels
  of successive halving that keep at least 16 blocks: conservative for the long correlations of
  stick-slip);
- the means over the four quarters of the kept series, each with the error 2 x the whole series'
  blocking error (a quarter has a fourth of the samples and the same correlation time), chi2 of
  the four against their mean (3 degrees of freedom) and the largest deviation in errors;
  `stationary` = chi2 < 11.34 (p > 0.01) and the same for the two halves (1 degree: chi2 < 6.63);
- stuck windows: the kept series cut into non-overlapping windows of `window` time units
  (default 500); a window is stuck when |mean gdot| over it is below `threshold` (default 2e-5);
  a stuck episode is a run of consecutive stuck windows, its duration (the waiting time) their
  number x window. Reported: the fraction of windows stuck, the number of episodes, their mean,
  median and longest duration, and the fraction stuck at half and twice the threshold (how much
  the numbers depend on it).

Usage: validation/stickslip.py RUNDIR RESDIR [--window W] [--threshold G] [--cut F]
numpy only; /usr/bin/python3.
"""
import json
import math
import os
import sys

import numpy as np


def blocking_error(x, min_blocks=16):
    """The largest standard error of the mean over the halving levels with >= min_blocks blocks."""
    x = np.asarray(x, dtype=float)
    best = 0.0
    b = 1
    while len(x) // b >= min_blocks:
        n = len(x) // b
        m = x[: n * b].reshape(n, b).mean(axis=1)
        se = m.std(ddof=1) / math.sqrt(n)
        best = max(best, se)
        b *= 2
    return best


def chi2_of(means, err):
    means = np.asarray(means)
    mu = means.mean()
    if not err > 0:
        return float("nan"), float("nan")
    d = (means - mu) / err
    return float((d ** 2).sum()), float(np.abs(d).max())


def episodes(stuck):
    """Lengths (in windows) of the runs of True in a boolean array."""
    out, k = [], 0
    for s in stuck:
        if s:
            k += 1
        elif k:
            out.append(k)
            k = 0
    if k:
        out.append(k)
    return out


def analyse(ts, window, threshold, cut):
    d = np.genfromtxt(ts, delimiter=",", names=True)
    t, g = d["time"], d["shear_rate"]
    dt_out = float(t[1] - t[0])
    i0 = int(math.ceil(cut * len(t)))
    t, g = t[i0:], g[i0:]
    span = float(t[-1] - t[0] + dt_out)
    err = blocking_error(g)
    q = np.array_split(g, 4)
    h = np.array_split(g, 2)
    qm = [float(x.mean()) for x in q]
    hm = [float(x.mean()) for x in h]
    chi2q, maxq = chi2_of(qm, 2 * err)
    chi2h, maxh = chi2_of(hm, math.sqrt(2) * err)
    if not err > 0:  # too short a series for a blocking error (the smoke scale): no verdict
        chi2q = maxq = chi2h = maxh = None
    w = max(1, int(round(window / dt_out)))
    nw = len(g) // w
    wm = g[: nw * w].reshape(nw, w).mean(axis=1)
    res = {}
    for name, thr in (("", threshold), ("_half_threshold", threshold / 2), ("_twice_threshold", threshold * 2)):
        st = np.abs(wm) < thr
        ep = episodes(st)
        res["frac_stuck" + name] = float(st.mean()) if nw else None
        if name == "":
            dur = [k * w * dt_out for k in ep]
            res.update(
                n_stuck_episodes=len(ep),
                stuck_mean_duration=float(np.mean(dur)) if dur else 0.0,
                stuck_median_duration=float(np.median(dur)) if dur else 0.0,
                stuck_max_duration=float(max(dur)) if dur else 0.0,
                n_flowing_episodes=len(episodes(~st)),
                flowing_mean_duration=float(np.mean([k * w * dt_out for k in episodes(~st)])) if (~st).any() else 0.0,
            )
    out = {
        "definition": {
            "cut_fraction": cut,
            "window": window,
            "threshold": threshold,
            "stuck": "a window of `window` time units with |mean gdot| < threshold",
            "error": "blocking, largest standard error over levels with >= 16 blocks",
            "stationary": "chi2 of the 4 quarter means (errors 2 err) < 11.34 and of the 2 halves (errors sqrt2 err) < 6.63",
        },
        "t_start": float(t[0]),
        "t_kept": span,
        "n_windows": int(nw),
        "gdot": float(g.mean()),
        "gdot_err": err,
        "gdot_quarters": qm,
        "gdot_quarter_err": 2 * err,
        "chi2_quarters": chi2q,
        "max_dev_quarters": maxq,
        "gdot_halves": hm,
        "chi2_halves": chi2h,
        "max_dev_halves": maxh,
        "stationary": bool(chi2q is not None and chi2q < 11.34 and chi2h < 6.63),
        "sigma": float(d["sigma_xy"][i0:].mean()),
    }
    out.update(res)
    return out


def main(argv):
    opts = {"--window": 500.0, "--threshold": 2e-5, "--cut": 0.1}
    pos = []
    i = 0
    while i < len(argv):
        if argv[i] in opts:
            opts[argv[i]] = float(argv[i + 1])
            i += 2
        elif argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            pos.append(argv[i])
            i += 1
    if len(pos) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run, resd = pos
    pts = os.path.join(run, "points")
    n = 0
    for p in sorted(os.listdir(pts)) if os.path.isdir(pts) else []:
        rj, ts = os.path.join(pts, p, "result.json"), os.path.join(pts, p, "timeseries.csv")
        if not (os.path.exists(rj) and os.path.exists(ts)):
            continue
        r = json.load(open(rj))
        s = analyse(ts, opts["--window"], opts["--threshold"], opts["--cut"])
        s = {"point": p, "direction": r.get("direction"), "target": r.get("target"), "p0": r.get("p0"),
             "T": r.get("T"), "seed": r.get("seed"), **s}
        od = os.path.join(resd, "points", p)
        os.makedirs(od, exist_ok=True)
        f = os.path.join(od, "stickslip.json")
        with open(f + ".tmp", "w") as fh:
            json.dump(s, fh, indent=1)
            fh.write("\n")
        os.replace(f + ".tmp", f)
        n += 1
    print(f"[stickslip] {n} points in {resd}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
