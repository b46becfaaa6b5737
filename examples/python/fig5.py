#!/usr/bin/env python3
"""Fig. 5(d) of the paper: the constitutive model's flow curves over a broad p0 range.

sigma against gdot from the model with its default (the paper's) constants:
sigma* = kappa T^1.5 (p0 - p0m)^1.5, delta = 0.6, at T = 2e-4, for
p0 = 3.80 ... 4.10 (vmrheo.model.flow_curve, stress-controlled: each stress
gives one rate, so the S-shaped DST curves come out whole). As the paper
describes: DST (S-curves) at the smaller p0, then CST, then near-Newtonian
curves as p0 approaches and passes p0* = 4.06.

The same panel from the program: examples/paper/figure.sh 5 (fig5d_model.*).
Outputs: OUT/fig5d_model.{csv,png,svg}; prints each curve's class and G_max.
"""
import os

from _common import Clock, import_vmrheo, parser, save

P0 = [3.80, 3.84, 3.86, 3.88, 3.90, 3.92, 3.94, 3.96, 4.00, 4.06, 4.10]
T = 2e-4


def main(argv=None):
    args = parser(__doc__).parse_args(argv)
    vmrheo = import_vmrheo()
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd
    from vmrheo import plot

    clock = Clock("Fig. 5(d)")
    points = 100 if args.scale == "smoke" else 400
    sigma = np.logspace(-4, np.log10(0.3), points)
    curves = []
    for p0 in P0:
        curves.append(vmrheo.model.flow_curve(None, p0, T, sigma))
        c = vmrheo.model.classify(None, p0, T)
        print(f"p0={p0:.2f} T={T:g} class={c['class']} G_max={c['G_max']:.4g}")
    df = pd.concat(curves, ignore_index=True)
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "fig5d_model.csv"), index=False)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot.model_curves(df, ax=ax, group="p0", cmap="viridis")
    ax.set_xlim(1e-6, 0.2)
    ax.set_title(f"Fig. 5(d): model, default constants, T = {T:g}")
    ax.legend(fontsize="x-small", ncol=2, loc="lower right")
    clock.done(save(fig, args.out, "fig5d_model"))


if __name__ == "__main__":
    main()
