"""vmrheo.plot on outputs of the program (Agg backend): the artists each helper draws."""
import os

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection, QuadMesh  # noqa: E402

from vmrheo import io, plot  # noqa: E402

import cli_outputs  # noqa: E402


@pytest.fixture(scope="module")
def out(cli, source_dir, tmp_path_factory):
    return cli_outputs.generate(cli, tmp_path_factory.mktemp("cli"), source_dir)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _xy(container):
    line = container.lines[0]
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def test_flow_curve_groups_and_errors(out):
    df = io.read_sweep(out["sw"])
    ax = plot.flow_curve(df, steady_only=False)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    # one series per p0, seeds averaged (2 seeds at each rate)
    assert len(ax.containers) == 2
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["$p_0$ = 3.7", "$p_0$ = 3.9"]
    for cont, p0 in zip(ax.containers, (3.7, 3.9)):
        x, y = _xy(cont)
        sub = df[df["p0"] == p0]
        means = sub.groupby("target", sort=False)["sigma"].mean()
        assert np.allclose(x, means.index.to_numpy())
        assert np.allclose(y, means.to_numpy())
        assert cont.has_xerr and cont.has_yerr               # error bars on both axes
    # without averaging every row is a point
    ax2 = plot.flow_curve(df, steady_only=False, average=False, group=["p0", "seed"])
    assert len(ax2.containers) == 4
    assert sum(len(_xy(c)[0]) for c in ax2.containers) == 8


def test_flow_curve_stress_control(out):
    df = io.read_flowcurve(out["fcs"])
    ax = plot.flow_curve(df, steady_only=False)
    (cont,) = ax.containers
    x, y = _xy(cont)
    keep = (df["gdot"] > 0) & (df["sigma"] > 0)
    assert np.array_equal(x, df["gdot"][keep].to_numpy())
    # the x error bars are the measured rate's errors (stress control)
    seg = cont.lines[2][0].get_segments()
    half = np.array([abs(s[1][0] - s[0][0]) / 2 for s in seg])
    assert np.allclose(half, df["gdot_err"][keep].to_numpy())


def test_flow_curve_filters_and_paths(out):
    df = io.read_sweep(out["sw"])
    ax = plot.flow_curve(out["sw"])                        # a directory: steady points only
    n = sum(len(_xy(c)[0]) for c in ax.containers)
    steady = df[df["steady"] == 1]
    assert n == len(steady.groupby(["p0", "target"]))
    ax = plot.flow_curve([out["fc"], out["fcs"]], steady_only=False, group="control")
    assert len(ax.containers) == 2


def test_flow_curve_log_drops_nonpositive(out):
    df = io.read_flowcurve(out["fc"]).copy()
    df.loc[0, "sigma"] = -1.0
    ax = plot.flow_curve(df, steady_only=False)
    assert len(_xy(ax.containers[0])[0]) == len(df) - 1
    assert any("not shown" in t.get_text() for t in ax.texts)


def test_viscosity(out):
    df = io.read_sweep(out["swhb"])
    ax = plot.viscosity(df, steady_only=False)
    assert len(ax.containers) == 2
    x, y = _xy(ax.containers[0])
    sub = df[df["p0"] == 3.7]
    assert np.allclose(y, sub["eta"].to_numpy()) and np.allclose(x, sub["gdot"].to_numpy())
    assert "eta" in ax.get_ylabel()


def test_model_curves(out):
    df = io.read_model_flowcurve(out["mf"])
    ax = plot.model_curves(df)
    assert len(ax.lines) == 2                                   # p0 = 3.88, 3.9
    assert len(ax.lines[0].get_xdata()) == 40
    ax = plot.model_curves(out["mf"], x="sigma", y="eta")
    assert len(ax.lines) == 2


def test_stress_strain(out):
    ax = plot.stress_strain([out["run"], os.path.join(out["fc"], "points", "p000")], label=["run", "point"])
    assert len(ax.lines) == 2
    ts = io.read_timeseries(out["run"])
    assert np.array_equal(ax.lines[0].get_ydata(), ts["sigma_xy"].to_numpy())


def _need_h5(out):
    pytest.importorskip("h5py")
    if not os.path.exists(out["h5"]):
        pytest.skip("this build writes no HDF5 (VMR_WITH_HDF5 off)")


def _cells_coll(ax):
    colls = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(colls) == 1
    return colls[0]


def test_tissue_from_frame(out):
    _need_h5(out)
    fr = io.read_frame(out["h5"])
    ax = plot.tissue(fr, "aspect_ratio", periodic=False)
    coll = _cells_coll(ax)
    assert len(coll.get_paths()) == fr.n_cells == 16          # one polygon per cell, whole
    assert np.array_equal(coll.cell_index, np.arange(16))
    assert np.array_equal(coll.get_array(), fr.fields["aspect_ratio"])
    assert len(ax.figure.axes) == 2                            # the colour bar
    # the polygons are the frame's unwrapped cells
    for path, p in zip(coll.get_paths(), fr.cell_polygons()):
        assert np.allclose(path.vertices[: len(p)], p)


def test_tissue_periodic_images(out):
    _need_h5(out)
    fr = io.read_frame(out["h5"])
    ax = plot.tissue(fr, "shape_index")
    coll = _cells_coll(ax)
    idx = coll.cell_index
    assert len(coll.get_paths()) == len(idx) >= 16
    assert set(idx) == set(range(16))                          # every cell drawn
    assert np.array_equal(coll.get_array(), fr.fields["shape_index"][idx])
    # clipped to the box (a rectangle clips through the clip box)
    cb = coll.get_clip_box()
    assert cb is not None
    lo, hi = ax.transData.inverted().transform(cb.get_points())
    assert np.allclose(lo, (0, 0)) and np.allclose(hi, (fr.box["Lx"], fr.box["Ly"]))
    assert ax.get_xlim() == (0, fr.box["Lx"]) and ax.get_ylim() == (0, fr.box["Ly"])
    # the images (i Lx + j offset, j Ly) of a cell that overlap the box cover
    # it once: the areas inside the box of all images sum to Lx Ly. Check on a
    # fine grid of points: each is inside exactly one drawn polygon.
    from matplotlib.path import Path
    Lx, Ly = fr.box["Lx"], fr.box["Ly"]
    g = (np.arange(40) + 0.5) / 40
    pts = np.array([(a * Lx, b * Ly) for a in g for b in g])
    hits = np.zeros(len(pts), int)
    for path in coll.get_paths():
        hits += Path(path.vertices).contains_points(pts)
    assert (hits == 1).mean() > 0.99                           # points on an edge may count twice


def test_tissue_classes_and_arrays(out):
    _need_h5(out)
    fr = io.read_frame(out["h5"])
    ax = plot.tissue(fr, "perimeter_class")
    coll = _cells_coll(ax)
    assert ax.get_legend() is not None and len(ax.figure.axes) == 1   # legend, no colour bar
    fc = coll.get_facecolors()
    cls = fr.fields["perimeter_class"][coll.cell_index] >= 0.5
    blue = matplotlib.colors.to_rgba(plot.CLASS_COLOURS[0])
    assert all(np.allclose(c, blue) != k for c, k in zip(fc, cls))
    # arrays: a dict, a (polygons, box) pair, an explicit field
    d = {"polygons": fr.cell_polygons(), "box": fr.box, "fields": fr.fields}
    ax = plot.tissue(d, "area", periodic=False)
    assert len(_cells_coll(ax).get_paths()) == 16
    vals = np.arange(16.0)
    ax = plot.tissue((fr.cell_polygons(), [fr.box["Lx"], fr.box["Ly"], fr.box["offset"]]), vals,
                     periodic=False)
    assert np.array_equal(_cells_coll(ax).get_array(), vals)
    ax = plot.tissue(fr, None, periodic=False)
    assert len(ax.figure.axes) == 1
    with pytest.raises(KeyError):
        plot.tissue(fr, "nosuch")
    with pytest.raises(ValueError):
        plot.tissue(fr, np.arange(3.0))


def test_tissue_from_simulation(out):
    _need_h5(out)
    pytest.importorskip("vmrheo._core")
    sim = io.read_state(os.path.join(out["run"], "final.state"))
    ax = plot.tissue(sim, "aspect_ratio", periodic=False)
    coll = _cells_coll(ax)
    assert len(coll.get_paths()) == sim.n_cells
    fr = io.read_frame(out["h5"])
    assert np.allclose(coll.get_array(), fr.fields["aspect_ratio"], rtol=1e-12)
    ax = plot.tissue(sim, "stress_class")
    assert set(_cells_coll(ax).cell_index) == set(range(sim.n_cells))


def test_phase_diagram(out):
    ax = plot.phase_diagram(out["mp"], simulations=out["classes"] if os.path.exists(out["classes"]) else None)
    meshes = [c for c in ax.collections if isinstance(c, QuadMesh)]
    assert len(meshes) == 1
    assert meshes[0].get_array().size == 12 * 15
    assert ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["DST-CST", "CST-Newtonian"]         # the boundaries file next to mp.csv
    assert any(lab.startswith("$T_c$") for lab in labels)
    b = io.read_model_boundaries(out["mpb"])
    assert np.allclose(ax.lines[0].get_xdata(), b["p0_dst_cst"].to_numpy(), equal_nan=True)


def test_phase_diagram_simulations():
    import pandas as pd
    ph = pd.DataFrame({"T": np.repeat([1e-4, 1e-3], 3), "p0": np.tile([3.8, 3.9, 4.0], 2),
                       "G_max": [np.inf, 5, 0.5, 3, 1.1, 0.4], "class": ["DST"] * 6})
    sims = pd.DataFrame({"p0": [3.8, 3.9, 4.0, 3.9], "T": [1e-4, 1e-4, 1e-3, 0.0],
                         "class": ["DST", "CST", "Newtonian", "DST"]})
    ax = plot.phase_diagram(ph, simulations=sims)
    assert len(ax.lines) == 3                                   # T = 0 left out
    assert [ln.get_marker() for ln in ax.lines] == ["^", "s", "o"]
    z = [c for c in ax.collections if isinstance(c, QuadMesh)][0].get_array()
    assert z.max() == 100.0                                     # infinite G_max: the top colour


def test_axes_reused():
    import pandas as pd
    fig, axs = plt.subplots(1, 2)
    df = pd.DataFrame({"gdot": [1e-3, 1e-2], "sigma": [1e-3, 2e-3], "sigma_err": [1e-4, 1e-4]})
    assert plot.flow_curve(df, ax=axs[1]) is axs[1]
    assert plot.viscosity(df.assign(eta=df.sigma / df.gdot), ax=axs[0]) is axs[0]


def test_average_ramp_order():
    """Seed means in ramp order: a seed missing at one rate does not reorder the line,
    and the up and down branches of a ramp are not merged."""
    import pandas as pd
    rows = []
    for seed in (1, 2):
        for d, vals in (("up", [1e-3, 1e-2, 1e-1]), ("down", [1e-2, 1e-3])):
            for v in vals:
                if seed == 1 and d == "up" and v == 1e-2:
                    continue                                   # not steady for seed 1
                rows.append({"direction": d, "target": v, "seed": seed, "gdot": v, "gdot_err": 0.0,
                             "sigma": v ** 0.5 * (1.1 if d == "down" else 1.0) * (1 + 0.01 * seed),
                             "sigma_err": 1e-3, "p0": 3.9, "T": 2e-4, "steady": 1})
    df = pd.DataFrame(rows)
    ax = plot.flow_curve(df)
    (cont,) = ax.containers
    x, y = _xy(cont)
    assert np.allclose(x, [1e-3, 1e-2, 1e-1, 1e-2, 1e-3])       # up increasing, then down decreasing
    assert y[3] > y[1]                                           # the down branch kept apart
    assert np.isclose(y[1], 1e-1 * 1.02)                         # one seed: its own value
