#!/usr/bin/env python3
"""Fig. 6(e) of the paper: the phase diagram in the (p0, T) plane.

The constitutive model's flow curves on a (T, p0) grid, coloured by
G_max = max d ln sigma / d ln gdot (vmrheo.model.phase_diagram; an S-curve,
DST, has G_max = infinity and takes the top colour), with the DST-CST boundary
(dashed), the CST-Newtonian boundary p0*(T) (solid) and the temperature T^c
above which shear thickening is gone (dotted).

With --classes FILE the classified simulated curves of `vmrheo fit classify`
(e.g. fig6e_sim_classes.csv of examples/paper/figure.sh 6) go on top:
triangles DST, squares CST, circles Newtonian, as in the paper.

The same panel from the program: examples/paper/figure.sh 6 (fig6e_phase.*).
Outputs: OUT/fig6e_phase.csv, OUT/fig6e_phase_boundaries.csv,
OUT/fig6e_phase.{png,svg}.
"""
import os

from _common import Clock, import_vmrheo, parser, save


def main(argv=None):
    p = parser(__doc__)
    p.add_argument("--classes", help="classified simulations (CSV of vmrheo fit classify)")
    args = p.parse_args(argv)
    vmrheo = import_vmrheo()
    import matplotlib.pyplot as plt
    from vmrheo import plot

    clock = Clock("Fig. 6(e)")
    n = 30 if args.scale == "smoke" else 200
    grid, bounds = vmrheo.model.phase_diagram(None, T_min=1e-6, T_max=0.1, nT=n,
                                              p0_min=3.75, p0_max=4.1, np0=n)
    print(f"Tc={bounds.attrs['Tc']:.10g}")
    os.makedirs(args.out, exist_ok=True)
    grid.to_csv(os.path.join(args.out, "fig6e_phase.csv"), index=False)
    bounds.assign(Tc=bounds.attrs["Tc"]).to_csv(os.path.join(args.out, "fig6e_phase_boundaries.csv"),
                                                index=False)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot.phase_diagram((grid, bounds), ax=ax, simulations=args.classes)
    ax.set_title("Fig. 6(e): phase diagram of the model")
    clock.done(save(fig, args.out, "fig6e_phase"))


if __name__ == "__main__":
    main()
