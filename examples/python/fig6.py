#!/usr/bin/env python3
"""Fig. 6(e) of the paper: the phase diagram in the (p0, T) plane.

The constitutive model's flow curves on a (T, p0) grid, coloured by
G_max = max d ln sigma / d ln gdot (vmrheo.model.phase_diagram; an S-curve,
DST, has G_max = infinity and takes the top colour), with the DST-CST boundary
(dashed), the CST-Newtonian boundary p0*(T) (solid) and the temperature T^c
above which shear thickening is gone (dotted).

On top, as in the paper, simulated flow curves classified by their G_max
(vmrheo.classify_curves, the criterion of `vmrheo fit classify`): triangles
DST, squares CST, circles Newtonian. They come from the sweep of
examples/paper/figure.sh 6 (fig6_temperature.ini: p0 = 3.70 ... 3.90,
T = 0 ... 1e-3, 7 rates, N = 100; vmrheo.sweep on --workers processes;
minutes), run here unless --no-sim; T = 0 curves cannot go on the log axis.
--classes FILE takes them from a table of `vmrheo fit classify` instead
(e.g. figure.sh 6's fig6e_sim_classes.csv).

The same panel from the program: examples/paper/figure.sh 6 (fig6e_phase.*).
Outputs: OUT/fig6e_phase.csv, OUT/fig6e_phase_boundaries.csv,
OUT/fig6e_sim_points.csv (the sweep's points), OUT/fig6e_sim_classes.csv,
OUT/fig6e_phase.{png,svg}.
"""
import os

from _common import PAPER, Clock, import_vmrheo, parser, save


def simulations(vmrheo, smoke, workers, out):
    """The sweep of figure.sh 6 and the class of each (p0, T, control) curve."""
    ini = str(PAPER / "fig6_temperature.ini")
    if smoke:
        # (noise version 1: the smoke scale's few tiny points were checked on its realisation)
        params = vmrheo.Params.from_ini(ini, {"tissue.N": 16, "dynamics.noise": 1})
        pts = vmrheo.sweep(params, [1e-2, 1e-1], p0=[3.70, 3.90], T=[0, 1e-3], seeds=[1], workers=workers,
                           point_strain=0.4, transient_strain=0.1, min_blocks=4, time_hot=10)
    else:
        pts = vmrheo.sweep(vmrheo.Params.from_ini(ini), workers=workers)
    pts.to_csv(os.path.join(out, "fig6e_sim_points.csv"), index=False)
    cls = vmrheo.classify_curves(pts)
    cls.to_csv(os.path.join(out, "fig6e_sim_classes.csv"), index=False)
    for _, r in cls.iterrows():
        used = r["status"] == "used"
        what = f"{r['class']} G_max={r['G_max']:.3g}" if used else f"skipped ({r['detail']})"
        print(f"simulation p0={r['p0']:g} T={r['T']:g} {r['control']}: {what}")
    return cls[cls["status"] == "used"]


def main(argv=None):
    p = parser(__doc__)
    p.add_argument("--classes", help="classified simulations (CSV of vmrheo fit classify) instead of the sweep")
    p.add_argument("--no-sim", action="store_true", help="the model only, no simulations")
    p.add_argument("--workers", type=int, default=2, help="processes of the sweep (default 2)")
    args = p.parse_args(argv)
    vmrheo = import_vmrheo()
    import matplotlib.pyplot as plt
    from vmrheo import plot

    clock = Clock("Fig. 6(e)")
    n = 30 if args.scale == "smoke" else 200
    grid, bounds = vmrheo.model.phase_diagram(None, T_min=1e-6, T_max=0.1, nT=n,
                                              p0_min=3.65, p0_max=4.1, np0=n)
    print(f"Tc={bounds.attrs['Tc']:.10g}")
    os.makedirs(args.out, exist_ok=True)
    grid.to_csv(os.path.join(args.out, "fig6e_phase.csv"), index=False)
    bounds.assign(Tc=bounds.attrs["Tc"]).to_csv(os.path.join(args.out, "fig6e_phase_boundaries.csv"),
                                                index=False)
    sims = args.classes
    if sims is None and not args.no_sim:
        sims = simulations(vmrheo, args.scale == "smoke", args.workers, args.out)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot.phase_diagram((grid, bounds), ax=ax, simulations=sims)
    ax.set_title("Fig. 6(e): phase diagram of the model")
    clock.done(save(fig, args.out, "fig6e_phase"))


if __name__ == "__main__":
    main()
