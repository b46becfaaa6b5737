#!/usr/bin/env python3
"""Tables of the validation campaign (validation/README.md) from the committed
results: read results/PART/sweep.csv by column name, write results/PART/*.csv
and print them as markdown.

  jump: per (p0, seed) the steepest rise of ln sigma between consecutive rates
        (gdot_c their geometric mean, the stress ratio), per p0 the mean gdot_c
        over seeds with its standard error, and the steadiness of every point.
  size, size1600: per (N, gdot) the seed mean of sigma with its standard error.
  scurve390, scurve388, scurve396, scurve390s2 (item 1): per stress-controlled point (up and
        down ramps) the mean shear rate with its error, the quarter means, chi2 and the
        stationarity verdict, the stick-slip statistics (results/PART/points/*/stickslip.json of
        validation/stickslip.py) and the model's gdot at the same sigma0
        (results/model_scurve.csv of `vmrheo model flowcurve`, interpolated in log-log).
  solid (item 4): the solid branch sigma = sigma_y + B gdot^n with sigma_y fixed to the paper's
        yield line C (p0*(T) - p0), C = 0.52, p0*(T) = c [1 - a ln(1 + b T)] (docs/model.md): per p0
        and pooled, a least-squares line of ln(sigma - sigma_y) against ln gdot through the seed
        means (slope n, intercept ln B, errors from the residuals); the free Herschel-Bulkley fit
        is `vmrheo fit hb results/solid/sweep.csv` (results/solid/fit_hb_hb.csv).
  tau (item 4): results/tau/p*/relax.csv merged into results/tau/relax.csv (the input of
        `vmrheo fit tau`).

Usage: validation/tables.py [--root DIR] [PART...]   (default: every part with a sweep.csv;
       DIR: where results/ is, default validation/)
"""
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))  # --root changes it


def rows(part):
    p = os.path.join(HERE, "results", part, "sweep.csv")
    if not os.path.exists(p):
        return None
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def write(part, name, header, table):
    p = os.path.join(HERE, "results", part, name)
    with open(p + ".tmp", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(table)
    os.replace(p + ".tmp", p)
    print(f"\n{part}/{name}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in table:
        print("| " + " | ".join(str(x) for x in r) + " |")


def mean_se(xs):
    n = len(xs)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(xs) / n
    if n < 2:
        return m, float("nan")
    v = sum((x - m) ** 2 for x in xs) / (n - 1)
    return m, math.sqrt(v / n)


def jump(r):
    steady = [(x["p0"], x["seed"], x["target"], x["steady"], x["reason"], x["drift"]) for x in r]
    write("jump", "steadiness.csv", ["p0", "seed", "gdot", "steady", "reason", "drift"], steady)
    by = {}
    for x in r:
        by.setdefault((float(x["p0"]), int(x["seed"])), []).append((float(x["gdot"]), float(x["sigma"])))
    per = []
    for (p0, seed), pts in sorted(by.items()):
        pts.sort()
        best = None
        for (g1, s1), (g2, s2) in zip(pts, pts[1:]):
            if s1 > 0 and s2 > 0:
                slope = math.log(s2 / s1) / math.log(g2 / g1)
                if best is None or slope > best[0]:
                    best = (slope, g1, g2, s2 / s1)
        if best:
            per.append((p0, seed, best))
    write("jump", "jump_per_seed.csv", ["p0", "seed", "G_max", "gdot_lo", "gdot_hi", "gdot_c", "stress_ratio"],
          [(p0, s, "%.3g" % b[0], "%.3g" % b[1], "%.3g" % b[2], "%.3g" % math.sqrt(b[1] * b[2]), "%.3g" % b[3])
           for p0, s, b in per])
    out = []
    for p0 in sorted({p for p, _, _ in per}):
        lg = [math.log(math.sqrt(b[1] * b[2])) for p, _, b in per if p == p0]
        m, se = mean_se(lg)
        G = [b[0] for p, _, b in per if p == p0]
        out.append((p0, len(lg), "%.3g" % math.exp(m), "%.2g" % (math.exp(m) * se) if se == se else "nan",
                    "%.3g" % min(G), "%.3g" % max(G)))
    write("jump", "gdot_c.csv", ["p0", "seeds", "gdot_c", "gdot_c_err", "G_max_min", "G_max_max"], out)


def size(part, r):
    by = {}
    for x in r:
        by.setdefault((int(float(x["tissue.N"])), float(x["gdot"])), []).append(float(x["sigma"]))
    out = []
    for (n, g), s in sorted(by.items()):
        m, se = mean_se(s)
        out.append((n, "%.3g" % g, len(s), "%.4g" % m, "%.2g" % se if se == se else "nan"))
    write(part, "sigma_by_N.csv", ["N", "gdot", "seeds", "sigma", "sigma_err"], out)


def model_gdot(p0, sigma):
    """The model's gdot(sigma0) at p0 from results/model_scurve.csv (log-log interpolation)."""
    p = os.path.join(HERE, "results", "model_scurve.csv")
    if not os.path.exists(p):
        return float("nan")
    with open(p, newline="") as f:
        r = [(float(x["sigma"]), float(x["gdot"])) for x in csv.DictReader(f) if abs(float(x["p0"]) - p0) < 1e-9]
    r.sort()
    for (s1, g1), (s2, g2) in zip(r, r[1:]):
        if s1 <= sigma <= s2 and g1 > 0 and g2 > 0:
            u = math.log(sigma / s1) / math.log(s2 / s1)
            return math.exp(math.log(g1) + u * (math.log(g2) - math.log(g1)))
    return float("nan")


def fm(fmt, v):
    return "nan" if v is None else fmt % v


def scurve(part):
    import json
    d = os.path.join(HERE, "results", part, "points")
    if not os.path.isdir(d):
        return
    out = []
    for pt in sorted(os.listdir(d)):
        f = os.path.join(d, pt, "stickslip.json")
        if not os.path.exists(f):
            continue
        x = json.load(open(f))
        q = x["gdot_quarters"]
        m = model_gdot(float(x["p0"]), float(x["target"]))
        out.append((pt, x["direction"], "%.3g" % x["target"], "%.3g" % x["gdot"], "%.1g" % x["gdot_err"],
                    " / ".join("%.3g" % v for v in q), "%.1g" % x["gdot_quarter_err"], fm("%.1f", x["chi2_quarters"]),
                    int(x["stationary"]), fm("%.2f", x["frac_stuck"]), x["n_stuck_episodes"],
                    "%.0f" % x["stuck_mean_duration"], "%.0f" % x["stuck_max_duration"],
                    fm("%.2f", x["frac_stuck_half_threshold"]) + "/" + fm("%.2f", x["frac_stuck_twice_threshold"]),
                    "%.3g" % m))
    write(part, "scurve.csv", ["point", "ramp", "sigma0", "gdot", "gdot_err", "quarters", "quarter_err", "chi2_q",
                               "stationary", "frac_stuck", "stuck_episodes", "stuck_mean_t", "stuck_max_t",
                               "frac_stuck_thr/2,x2", "model_gdot"], out)


def tau(part):
    d = os.path.join(HERE, "results", part)
    if not os.path.isdir(d):
        return
    rows_, header = [], None
    for q in sorted(os.listdir(d)):
        f = os.path.join(d, q, "relax.csv")
        if not os.path.exists(f):
            continue
        with open(f, newline="") as fh:
            r = list(csv.reader(fh))
        header = r[0]
        rows_ += r[1:]
    if header:
        rows_.sort(key=lambda r: float(r[0]))
        write(part, "relax.csv", header, rows_)


# the paper's yield line (docs/model.md; src/model_params.c defaults)
PAPER_C, PAPER_c, PAPER_a, PAPER_b = 0.52, 4.06, 0.0064, 304667.0


def line_fit(xs, ys):
    """Least-squares line y = k x + d (statistics.linear_regression) and the standard
    errors of k and d from the residuals."""
    import statistics
    k, d = statistics.linear_regression(xs, ys)
    n = len(xs)
    if n < 3:
        return k, d, float("nan"), float("nan")
    mx = sum(xs) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    s2 = sum((y - (k * x + d)) ** 2 for x, y in zip(xs, ys)) / (n - 2)
    return k, d, math.sqrt(s2 / sxx), math.sqrt(s2 * (1.0 / n + mx * mx / sxx))


def solid(part):
    r = rows(part)
    if r is None:
        return
    by = {}
    for x in r:
        if x["steady"] != "1":
            continue
        by.setdefault((float(x["p0"]), float(x["T"]), float(x["target"])), []).append(
            (float(x["sigma"]), float(x["gdot"])))
    means = {}
    for (p0, T, g), v in sorted(by.items()):
        ms, es = mean_se([a for a, _ in v])
        mg, _ = mean_se([b for _, b in v])
        means.setdefault((p0, T), []).append((mg, ms, es, len(v)))
    table, pooled = [], []
    for (p0, T), pts in sorted(means.items()):
        pstar = PAPER_c * (1.0 - PAPER_a * math.log(1.0 + PAPER_b * T))
        sy = PAPER_C * (pstar - p0)
        use = [(g, s) for g, s, _, _ in pts if s > sy]
        xs = [math.log(g) for g, _ in use]
        ys = [math.log(s - sy) for _, s in use]
        pooled += list(zip(xs, ys))
        k, d, ek, ed = line_fit(xs, ys)
        table.append([p0, T, f"{sy:.4f}", len(use), f"{k:.3f}", f"{ek:.3f}", f"{math.exp(d):.3f}",
                      f"{math.exp(d) * ed:.3f}"])
    if len(means) > 1:
        k, d, ek, ed = line_fit([a for a, _ in pooled], [b for _, b in pooled])
        table.append(["pooled", "", "", len(pooled), f"{k:.3f}", f"{ek:.3f}", f"{math.exp(d):.3f}",
                      f"{math.exp(d) * ed:.3f}"])
    write(part, "solid_Bn.csv", ["p0", "T", "sigma_y_paper", "rates", "n", "n_err", "B", "B_err"], table)


def main(argv):
    global HERE
    if argv[:1] == ["--root"]:
        HERE, argv = argv[1], argv[2:]
    parts = argv or ["jump", "size", "size1600", "size100b", "size1600b", "scurve390", "scurve388", "scurve396",
                     "scurve390s2", "pstar", "solid", "tau"]
    for p in parts:
        if p.startswith("scurve"):
            scurve(p)
            continue
        if p == "tau":
            tau(p)
            continue
        if p == "solid":
            solid(p)
            continue
        if p == "pstar":
            continue  # fitted by `vmrheo fit hb` (docs/validation.md); the sweep.csv is the table
        r = rows(p)
        if r is None:
            continue
        if p == "jump":
            jump(r)
        else:
            size(p, r)


if __name__ == "__main__":
    main(sys.argv[1:])
