#!/usr/bin/env python3
"""Per seed, the steepest G = d ln sigma / d ln gdot between consecutive resolved rates
(sigma > 2 sigma_err) of a sweep.csv with a key column: the seed-to-seed spread of the jump.
Usage: per_seed.py SWEEP_CSV KEY > OUT.csv"""
import collections
import csv
import math
import sys

rows = list(csv.DictReader(open(sys.argv[1])))
key = sys.argv[2]
curves = collections.defaultdict(list)
for r in rows:
    if r["control"] == "rate":
        curves[(float(r[key]), float(r["p0"]), int(r["seed"]))].append(
            (float(r["gdot"]), float(r["sigma"]), float(r["sigma_err"])))
w = csv.writer(sys.stdout, lineterminator="\n")
w.writerow([key, "p0", "seed", "resolved", "points", "G_max", "gdot_lo", "gdot_hi", "stress_ratio"])
for k in sorted(curves):
    pts = sorted(p for p in curves[k] if p[1] > 2 * p[2])
    best = None
    for a, b in zip(pts, pts[1:]):
        G = math.log(b[1] / a[1]) / math.log(b[0] / a[0])
        if best is None or G > best[0]:
            best = (G, a[0], b[0], b[1] / a[1])
    if best:
        w.writerow([k[0], k[1], k[2], len(pts), len(curves[k]), "%.3g" % best[0], "%.3g" % best[1],
                    "%.3g" % best[2], "%.3g" % best[3]])
    else:
        w.writerow([k[0], k[1], k[2], len(pts), len(curves[k]), "nan", "nan", "nan", "nan"])
