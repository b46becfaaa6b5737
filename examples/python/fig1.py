#!/usr/bin/env python3
"""Fig. 1(b) of the paper: snapshots of the sheared tissue at T = 0, cells coloured by aspect ratio.

A disordered tissue (p0 = 3.90, T = 0; examples/paper/fig1a_stress_strain.ini)
is prepared as the program prepares it (vmrheo.Simulation.prepare) and sheared
at gdot = 1e-3; at three strains the tissue is drawn with every cell coloured
by its aspect ratio, on one colour scale for the three, cells whole across the
Lees-Edwards boundary (vmrheo.plot.tissue). As the paper describes: the cells
elongate and their major axes turn towards the flow as the strain grows.

At T = 0 the dynamics is deterministic, so one simulation continued from
strain to strain passes through the states that examples/paper/figure.sh 1
reaches with one run per strain from the same prepared state.

Scales: reduced N = 100, strains 0.05, 0.5, 3 (figure.sh's reduced scale);
smoke N = 16, gdot = 1e-2, strains 0.05, 0.1, 0.3.
Outputs: OUT/fig1b_snapshots.{png,svg}, OUT/fig1b_gamma*_cells.csv (per-cell
fields of each state), OUT/fig1b_gamma*.state.
"""
import os

from _common import PAPER, Clock, import_vmrheo, parser, save


def main(argv=None):
    args = parser(__doc__).parse_args(argv)
    vmrheo = import_vmrheo()
    import matplotlib.pyplot as plt
    import numpy as np
    from vmrheo import plot

    clock = Clock("Fig. 1(b)")
    ini = PAPER / "fig1a_stress_strain.ini"
    if args.scale == "smoke":
        over, strains, prep = {"tissue.N": 16, "shear.rate": 1e-2}, [0.05, 0.1, 0.3], {"time_hot": 10}
    else:
        over, strains, prep = {}, [0.05, 0.5, 3.0], {}
    params = vmrheo.Params.from_ini(str(ini), over)
    sim = vmrheo.Simulation(params)
    sim.prepare(**prep)
    os.makedirs(args.out, exist_ok=True)
    states = []
    for g in strains:
        sim.run(strain=g - sim.strain)
        tab = sim.cell_table()
        tab.to_csv(os.path.join(args.out, f"fig1b_gamma{g:g}_cells.csv"))
        sim.save(os.path.join(args.out, f"fig1b_gamma{g:g}.state"))
        states.append((g, sim.copy(), tab))
        print(f"strain {sim.strain:.4g}: sigma_xy = {sim.stress()['xy']:.5g}, "
              f"mean aspect ratio {tab['aspect_ratio'].mean():.4f}, T1s {sim.t1_count}")
    # one colour scale for the three states
    ar = np.concatenate([t["aspect_ratio"].to_numpy() for _, _, t in states])
    vmin, vmax = float(ar.min()), float(ar.max())
    fig, axs = plt.subplots(1, len(states), figsize=(4.2 * len(states), 4.4), constrained_layout=True)
    for ax, (g, s, _) in zip(axs, states):
        plot.tissue(s, "aspect_ratio", ax=ax, vmin=vmin, vmax=vmax, colorbar=False,
                    caption=f"strain {g:g}")
    fig.colorbar(axs[0].collections[0], ax=list(axs), label="aspect ratio", shrink=0.8)
    fig.suptitle(f"Fig. 1(b): p0 = {params.to_dict()['tissue.p0']:g}, T = 0, "
                 f"N = {sim.n_cells}, shear rate {params.to_dict()['shear.rate']:g}")
    clock.done(save(fig, args.out, "fig1b_snapshots"))


if __name__ == "__main__":
    main()
