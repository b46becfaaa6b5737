#!/usr/bin/env python3
"""Fig. 2(a) of the paper: rate-controlled flow curves at T = 2e-4 (shear thickening).

The points of `vmrheo sweep` (vmrheo.sweep: for every p0 and seed a tissue is
prepared once and sheared at each rate from that prepared state, each point on
its own noise stream); the steady stresses are averaged over the seeds and
drawn against the rate with error bars on both axes (vmrheo.plot.flow_curve). As the
paper describes: a yield-stress plateau at small p0, and at larger p0 a
Newtonian branch at small rates that jumps to a solid-like branch above a
critical rate (DST), the jump softening into CST as p0 grows.

The points run on a pool of --workers processes; with the same parameters
they are those of examples/paper/figure.sh 2 (its fig2/sweep/sweep.csv).

Scales: reduced = figure.sh's (examples/paper/fig2_T2e-4_flowcurves.ini:
N = 100, p0 = 3.84 ... 4.06, seeds 1, 2, 7 rates 1e-4 ... 1e-1, strain 3 each
with 1 cut: minutes on two cores); smoke N = 16, p0 = 3.88, 3.96, seed 1,
rates 1e-2, 1e-1, strain 0.4 (its points are mostly not steady: all are drawn).
Outputs: OUT/fig2a_points.csv (every point, the columns of sweep.csv),
OUT/fig2a_flowcurves.{png,svg}.
"""
import os

from _common import PAPER, Clock, import_vmrheo, parser, save

INI = PAPER / "fig2_T2e-4_flowcurves.ini"


def log_range(lo, hi, n):
    """The rates of the program's log range ([flowcurve] min, max, points), to the bit."""
    return [lo if n == 1 else lo * (hi / lo) ** (i / (n - 1)) for i in range(n)]


def main(argv=None):
    p = parser(__doc__)
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    args = p.parse_args(argv)
    vmrheo = import_vmrheo()
    import matplotlib.pyplot as plt
    from vmrheo import plot

    clock = Clock("Fig. 2(a)")
    smoke = args.scale == "smoke"
    if smoke:
        params = vmrheo.Params.from_ini(str(INI), {"tissue.N": 16})
        df = vmrheo.sweep(params, [1e-2, 1e-1], p0=[3.88, 3.96], seeds=[1], workers=args.workers,
                          point_strain=0.4, transient_strain=0.1, min_blocks=4, time_hot=10)
    else:
        # p0, seeds and the point length from the file; its rates 1e-4 ... 1e-1
        params = vmrheo.Params.from_ini(str(INI))
        df = vmrheo.sweep(params, log_range(1e-4, 1e-1, 7), workers=args.workers)
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "fig2a_points.csv"), index=False)
    print(f"{len(df)} points, {int(df['steady'].sum())} steady")

    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot.flow_curve(df, ax=ax, group="p0", steady_only=not smoke, cmap="viridis")
    ax.set_title("Fig. 2(a): rate control, T = 2e-4, N = %d (%s)"
                 % (16 if smoke else 100, "all points" if smoke else "steady points, mean over seeds"))
    clock.done(save(fig, args.out, "fig2a_flowcurves"))


if __name__ == "__main__":
    main()
