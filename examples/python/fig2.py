#!/usr/bin/env python3
"""Fig. 2(a) of the paper: rate-controlled flow curves at T = 2e-4 (shear thickening).

For every p0 and seed a tissue is prepared and sheared at each rate from that
prepared state (vmrheo.flow_curve with start_rule="prepared", as the points of
`vmrheo sweep`); the steady stresses are averaged over the seeds and drawn
against the rate with error bars on both axes (vmrheo.plot.flow_curve). As the
paper describes: a yield-stress plateau at small p0, and at larger p0 a
Newtonian branch at small rates that jumps to a solid-like branch above a
critical rate (DST), the jump softening into CST as p0 grows.

The (p0, seed) curves run on a pool of --workers processes.

Scales: reduced = figure.sh's (examples/paper/fig2_T2e-4_flowcurves.ini:
N = 100, p0 = 3.84 ... 4.06, seeds 1, 2, 7 rates 1e-4 ... 1e-1, strain 3 each
with 1 cut: minutes on two cores); smoke N = 16, p0 = 3.88, 3.96, seed 1,
rates 1e-2, 1e-1, strain 0.4 (its points are mostly not steady: all are drawn).
Outputs: OUT/fig2a_points.csv (every point, the columns of sweep.csv),
OUT/fig2a_flowcurves.{png,svg}.
"""
import os
from concurrent.futures import ProcessPoolExecutor

from _common import PAPER, Clock, import_vmrheo, parser, save

INI = PAPER / "fig2_T2e-4_flowcurves.ini"


def scale(name):
    import numpy as np
    if name == "smoke":
        return dict(p0=[3.88, 3.96], seeds=[1], values=[1e-2, 1e-1],
                    over={"tissue.N": 16},
                    opts={"point_strain": 0.4, "transient_strain": 0.1, "min_blocks": 4,
                          "time_hot": 10})
    return dict(p0=[3.84, 3.88, 3.92, 3.96, 4.00, 4.06], seeds=[1, 2],
                values=list(np.logspace(-4, -1, 7)), over={}, opts={})


def one_curve(job):
    """The flow curve of one (p0, seed): a DataFrame with the columns of flowcurve.csv."""
    p0, seed, values, over, opts = job
    vmrheo = import_vmrheo()
    params = vmrheo.Params.from_ini(str(INI), {**over, "tissue.p0": p0, "tissue.seed": seed})
    # the [flowcurve] keys of the file apply; opts (the smoke scale's) over them
    return vmrheo.flow_curve(params, values, "rate", start_rule="prepared", **opts)


def main(argv=None):
    p = parser(__doc__)
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    args = p.parse_args(argv)
    import_vmrheo()
    import matplotlib.pyplot as plt
    import pandas as pd
    from vmrheo import plot

    clock = Clock("Fig. 2(a)")
    sc = scale(args.scale)
    jobs = [(p0, s, sc["values"], sc["over"], sc["opts"]) for p0 in sc["p0"] for s in sc["seeds"]]
    if args.workers > 1:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            curves = list(pool.map(one_curve, jobs))
    else:
        curves = [one_curve(j) for j in jobs]
    df = pd.concat(curves, ignore_index=True)
    df["point"] = range(len(df))
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "fig2a_points.csv"), index=False)
    steady = int(df["steady"].sum())
    print(f"{len(df)} points, {steady} steady")

    fig, ax = plt.subplots(figsize=(6, 4.5))
    smoke = args.scale == "smoke"
    plot.flow_curve(df, ax=ax, group="p0", steady_only=not smoke, cmap="viridis")
    ax.set_title("Fig. 2(a): rate control, T = 2e-4, N = %d (%s)"
                 % (16 if smoke else 100, "all points" if smoke else "steady points, mean over seeds"))
    clock.done(save(fig, args.out, "fig2a_flowcurves"))


if __name__ == "__main__":
    main()
