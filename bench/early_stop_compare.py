#!/usr/bin/env python3
"""Are the error bars of points stopped on precision honest?

    python3 bench/early_stop_compare.py [--transient G] [--all] REF RUN [RUN ...]

REF and each RUN are sweep (or flow-curve) output directories, or their
sweep.csv / flowcurve.csv, of the same points (same noise, the same order):
REF at full length, RUN with flowcurve.target_rel_err (docs/steady.md
"Stopping on precision"). A point of RUN that stopped early (column
`stop` = precision) averaged exactly the first part of REF's series, so
for honest errors of a stationary series

    var(m_run - m_ref) = err_run^2 - err_ref^2        (nested averages)

and err_run should be about err_ref sqrt(L_ref / L_run), L the averaged
strain (strain - transient). Printed per RUN, over its stopped points:

  steps       sum of `steps` and its ratio to REF's
  stopped     points with stop = precision
  err<ref     stopped points whose reported error is at most REF's (impossible
              for honest errors of a shorter prefix, up to the errors' noise)
  err/honest  median of err_run / (err_ref sqrt(L_ref / L_run))
  z_err       rms of (m_run - m_ref) / sqrt(err_run^2 - err_ref^2) over the
              points where it is defined (about 1 for honest errors, below 1
              for conservative ones)
  z_len       rms of (m_run - m_ref) / (err_ref sqrt(L_ref / L_run - 1)): the
              same test with REF's error scaled to the shorter length (tests
              the means, whatever the stopped point reports)
  rel err     median (max) of the stopped points' response_rel_err, and the
              median of REF's for the same points

The response is the stress under rate control, the rate under stress
control (column `control`). With --all every point of RUN counts as stopped:
the same tests for a RUN of shorter fixed length (e.g. point_strain 3 against
6), i.e. of the blocking errors themselves, without any stopping rule.
Standard library only; columns read by name.
"""
import csv
import math
import os
import statistics
import sys


def table(path):
    if os.path.isdir(path):
        for name in ("sweep.csv", "flowcurve.csv"):
            p = os.path.join(path, name)
            if os.path.exists(p):
                path = p
                break
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def response(row):
    if row["control"] == "stress":
        return float(row["gdot"]), float(row["gdot_err"])
    return float(row["sigma"]), float(row["sigma_err"])


def rms(z):
    return math.sqrt(sum(q * q for q in z) / len(z)) if z else float("nan")


def key(row):
    return tuple(row.get(k) for k in ("point", "control", "target", "p0", "T", "seed"))


def compare(ref, run, transient, all_points=False):
    if [key(r) for r in ref] != [key(r) for r in run]:
        raise SystemExit("the two tables do not hold the same points in the same order")
    steps_ref = sum(int(r["steps"]) for r in ref)
    steps_run = sum(int(r["steps"]) for r in run)
    z_err, z_len, ratio, rel, rel_ref = [], [], [], [], []
    stopped = below = undefined = 0
    for a, b in zip(ref, run):
        if b["stop"] != "precision" and not all_points:
            continue
        stopped += 1
        (ma, ea), (mb, eb) = response(a), response(b)
        la, lb = float(a["strain"]) - transient, float(b["strain"]) - transient
        d = mb - ma
        below += eb <= ea
        v = eb * eb - ea * ea
        if v > 0:
            z_err.append(d / math.sqrt(v))
        else:
            undefined += 1
        if lb > 0 and la > lb and ea > 0:
            z_len.append(d / (ea * math.sqrt(la / lb - 1)))
            ratio.append(eb / (ea * math.sqrt(la / lb)))
        rel.append(float(b["response_rel_err"]))
        rel_ref.append(float(a["response_rel_err"]))
    med = lambda v: statistics.median(v) if v else float("nan")
    return {
        "steps": steps_run, "steps_ref": steps_ref, "ratio": steps_run / steps_ref, "stopped": stopped,
        "points": len(run), "below": below, "err_honest": med(ratio), "z_err": rms(z_err), "n_z_err": len(z_err),
        "undefined": undefined, "z_len": rms(z_len), "rel": med(rel), "rel_max": max(rel) if rel else float("nan"),
        "rel_ref": med(rel_ref),
    }


def main(argv):
    transient, all_points = 1.0, False
    while argv and argv[0] in ("--transient", "--all"):
        if argv[0] == "--all":
            all_points, argv = True, argv[1:]
        else:
            transient, argv = float(argv[1]), argv[2:]
    if len(argv) < 2:
        print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
        return 2
    ref = table(argv[0])
    print("ref %s: steps %.4g, points %d" % (argv[0], sum(int(r["steps"]) for r in ref), len(ref)))
    for path in argv[1:]:
        c = compare(ref, table(path), transient, all_points)
        print("%s: steps %.4g (ratio %.3f), stopped %d/%d, err<ref %d, err/honest %.2f, z_err %.2f (%d points; "
              "undefined %d), z_len %.2f, rel err %.3f (max %.3f; ref %.3f)"
              % (path, c["steps"], c["ratio"], c["stopped"], c["points"], c["below"], c["err_honest"], c["z_err"],
                 c["n_z_err"], c["undefined"], c["z_len"], c["rel"], c["rel_max"], c["rel_ref"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
