"""vmrheo.io against files the vmrheo program wrote in a temporary directory.

Every table: the documented columns in the file's order with their dtypes,
as many rows as the file has lines, every value equal to the text of its
cell; JSON files; HDF5 frames against the export of the same state (and
against the state loaded by the core when the extension is built).
"""
import csv
import json
import math
import os
import pathlib

import numpy as np
import pytest

from vmrheo import io

import cli_outputs


@pytest.fixture(scope="module")
def out(cli, source_dir, tmp_path_factory):
    return cli_outputs.generate(cli, tmp_path_factory.mktemp("cli"), source_dir)


def _raw(path):
    """Header and rows of a CSV as text (the csv module, no interpretation)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def _check_table(df, path, kind):
    header, rows = _raw(path)
    schema = io.SCHEMAS[kind]
    names = [c for c, _ in schema]
    assert list(df.columns) == header
    if kind != "model_ratecurve":
        assert header[: len(names)] == names
    assert len(df) == len(rows)
    want = {"i": np.int64, "u": np.uint64, "f": np.float64}
    for c, t in schema:
        if t == "s":
            assert df[c].dtype == object, c
            assert all(isinstance(v, str) for v in df[c]), c
        else:
            assert df[c].dtype == want[t], (c, df[c].dtype)
    # every value equals the text of its cell, by column name
    for j, c in enumerate(header):
        for i, r in enumerate(rows):
            v, s = df[c].iloc[i], r[j]
            if isinstance(v, str):
                assert v == s, (c, i)
            elif s in ("nan", ""):
                assert math.isnan(v), (c, i)
            else:
                assert float(v) == float(s), (c, i, v, s)
    assert df.attrs["kind"] == kind


TABLES = [
    ("run/timeseries.csv", "timeseries", io.read_timeseries),
    ("run/stress_hist.csv", "stress_hist", io.read_stress_hist),
    ("run/orientation.csv", "orientation", io.read_orientation),
    ("fc/flowcurve.csv", "points", io.read_flowcurve),
    ("fcs/flowcurve.csv", "points", io.read_flowcurve),
    ("fc/points/p001/timeseries.csv", "timeseries", io.read_timeseries),
    ("sw/sweep.csv", "points", io.read_sweep),
    ("swk/sweep.csv", "points", io.read_sweep),
    ("swhb/sweep.csv", "points", io.read_points),
    ("cells.csv", "cells", io.read_cells),
    ("rl/relax.csv", "relax", io.read_relax),
    ("rl/overlap.csv", "overlap", io.read_overlap),
    ("mf.csv", "model_flowcurve", io.read_model_flowcurve),
    ("mr.csv", "model_ratecurve", io.read_model_ratecurve),
    ("md.csv", "model_dst", io.read_model_dst),
    ("mp.csv", "model_phase", io.read_model_phase),
    ("mp_boundaries.csv", "model_boundaries", io.read_model_boundaries),
    ("hb_hb.csv", "fit_hb", io.read_fit_hb),
    ("hb_pstar.csv", "fit_pstar", io.read_fit_pstar),
    ("tau_tau.csv", "fit_tau", io.read_fit_tau),
    ("fstar_fstar.csv", "fit_fstar", io.read_fit_fstar),
    ("classes.csv", "classes", io.read_classes),
    ("osc/oscillate.csv", "oscillate", io.read_oscillate),
    ("osc/points/p001/lissajous.csv", "lissajous", io.read_lissajous),
    ("cr/creep_summary.csv", "creep_summary", io.read_creep_summary),
    ("cr/points/p001/creep.csv", "creep", io.read_creep),
    ("su/startup_summary.csv", "startup_summary", io.read_startup_summary),
    ("su/points/p000/startup.csv", "startup", io.read_startup),
    ("ss/step_strain_summary.csv", "step_strain_summary", io.read_step_strain_summary),
    ("ss/points/p000/step_strain.csv", "step_strain", io.read_step_strain),
    ("rv/reversal_summary.csv", "reversal_summary", io.read_reversal_summary),
    ("rv/points/p000/reversal.csv", "reversal", io.read_reversal),
]


@pytest.mark.parametrize("rel,kind,reader", TABLES, ids=[t[0] for t in TABLES])
def test_tables(out, rel, kind, reader):
    path = os.path.join(out["dir"], rel)
    if not os.path.exists(path):
        pytest.skip("%s was not written (a fit without enough data)" % rel)
    df = reader(path)
    _check_table(df, path, kind)
    # the generic reader recognises the kind from the header
    auto = io.read_table(path)
    assert auto.attrs["kind"] == kind
    assert auto.equals(df)


def test_directories(out):
    """A directory stands for its file of fixed name."""
    assert io.read_timeseries(out["run"]).equals(io.read_timeseries(os.path.join(out["run"], "timeseries.csv")))
    assert io.read_flowcurve(out["fc"]).equals(io.read_points(out["fc"]))
    assert io.read_sweep(out["sw"]).equals(io.read_points(out["sw"]))
    assert io.read_stress_hist(out["run"]).shape[0] > 0
    assert len(io.read_relax(out["rl"])) == 2


def test_rheometer_directories(out):
    """The rheometer's directories: summaries by directory, one series per point."""
    for key, test, n in (("osc", "oscillate", 2), ("cr", "creep", 2), ("su", "startup", 1),
                         ("ss", "step_strain", 1), ("rv", "reversal", 1)):
        summary, series = io.read_rheometer(out[key])
        assert len(summary) == n and len(series) == n, key
        assert summary.attrs["kind"] == ("oscillate" if test == "oscillate" else test + "_summary")
        assert io.read_rheometer(out[key], test)[0].equals(summary)
    assert io.read_oscillate(out["osc"]).equals(io.read_rheometer(out["osc"])[0])
    assert io.read_lissajous(os.path.join(out["osc"], "points", "p000")).shape[0] > 0
    assert set(io.read_creep(os.path.join(out["cr"], "points", "p000"))["phase"]) == {"creep", "recovery"}
    with pytest.raises(FileNotFoundError):
        io.read_rheometer(out["run"])
    with pytest.raises(ValueError, match="test"):
        io.read_rheometer(out["osc"], "nope")


def test_row_counts(out):
    """Rows as the runs made them: one per output row, point, bin, grid node."""
    ts = io.read_timeseries(out["run"])
    run = io.read_run(out["run"])
    assert ts["step"].iloc[0] == 0 and ts["step"].iloc[-1] == run["final"]["step"]
    assert len(ts) == run["final"]["step"] // 100 + 1          # run.output_every = 100
    assert ts["strain"].iloc[-1] == pytest.approx(0.2)
    assert len(io.read_flowcurve(out["fc"])) == 3
    sw = io.read_sweep(out["sw"])
    assert len(sw) == 8                                        # 2 p0 x 2 seeds x 2 rates
    assert sorted(set(sw["p0"])) == [3.7, 3.9] and set(sw["seed"]) == {1, 2}
    assert set(sw["direction"]) == {"-"} and set(sw["control"]) == {"rate"}
    assert len(io.read_stress_hist(out["run"])) == 80           # observe.hist_bins
    assert len(io.read_orientation(out["run"])) == 18           # observe.orient_bins
    assert len(io.read_model_phase(out["mp"])) == 12 * 15
    assert len(io.read_model_boundaries(out["mpb"])) == 12
    assert len(io.read_cells(out["cells"])) == 16


def test_sweep_key_column(out):
    """sweep.key adds a last column named by the key, read as a float."""
    df = io.read_sweep(out["swk"])
    assert df.columns[-1] == "tissue.KP"
    assert df["tissue.KP"].dtype == np.float64
    assert list(df["tissue.KP"]) == [1.0, 1.5]


def test_ratecurve_solutions(out):
    df = io.read_model_ratecurve(out["mr"])
    k = [c for c in df.columns if c.startswith("sigma_") and c[6:].isdigit()]
    assert k and all(df["stable_" + c[6:]].dtype == np.int64 for c in k)
    assert (df["n_sol"] <= len(k)).all()


def test_json(out):
    run = io.read_run(out["run"])
    with open(os.path.join(out["run"], "run.json")) as f:
        assert run == json.load(f)
    assert run["command"] == "run" and run["status"] == "completed"
    assert isinstance(run["seed"], str)
    assert run["config"]["tissue"]["N"] == 16
    res = io.read_result(os.path.join(out["fc"], "points", "p000"))
    fc = io.read_flowcurve(out["fc"])
    assert res["sigma"] == pytest.approx(fc["sigma"].iloc[0], rel=1e-9)
    assert res["steps"] == fc["steps"].iloc[0]
    m = io.read_manifest(out["sw"])
    assert m["summary"]["done"] == 8
    pts = io.manifest_points(m)
    assert len(pts) == 8 and set(pts["state"]) == {"done"}
    assert pts["seed"].dtype == np.uint64
    assert list(pts.columns[:1]) == ["index"]
    fj = io.read_manifest(out["fc"])                   # flowcurve.json
    assert len(fj["points"]) == 3


def test_point_results(out):
    """Every point's result.json, one row per manifest point, equal to the table."""
    pr = io.read_point_results(out["sw"])
    sw = io.read_sweep(out["sw"])
    assert len(pr) == len(sw) == 8
    assert np.allclose(pr["sigma"].to_numpy(float), sw["sigma"].to_numpy(), rtol=1e-9)
    assert list(pr["seed"].astype(int)) == list(sw["seed"].astype(int))
    assert set(pr["state"]) == {"done"}


def test_params(out):
    p = io.read_params(out["params"])
    assert set(p) == {"model"}
    assert p["model"]["p0m"] == 3.823 and p["model"]["pstar"] is None
    assert p["model"]["f_form"] == "exp" and p["model"]["b"] == 304667
    f = io.read_params(out["fstar_ini"])
    assert "fit" in f and "kappa_err" in f["fit"]
    # fit fstar on the model's own curves gives back the model's kappa
    assert f["model"]["kappa"] == pytest.approx(p["model"]["kappa"], rel=1e-6)


def test_partial_timeseries(out, tmp_path):
    src = pathlib.Path(out["run"], "timeseries.csv").read_bytes()
    (tmp_path / "timeseries.csv.partial").write_bytes(src[:-7])  # a cut last line
    with pytest.raises(FileNotFoundError):
        io.read_timeseries(tmp_path)
    df = io.read_timeseries(tmp_path, partial=True)
    assert len(df) == len(io.read_timeseries(out["run"])) - 1


def test_errors(out, tmp_path):
    bad = tmp_path / "bad.csv"
    header, rows = _raw(os.path.join(out["fc"], "flowcurve.csv"))
    i = header.index("gdot_err")
    with open(bad, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header[:i] + header[i + 1:])
        for r in rows:
            w.writerow(r[:i] + r[i + 1:])
    with pytest.raises(ValueError, match="gdot_err"):
        io.read_flowcurve(bad)
    rows[1][header.index("sigma")] = "abc"
    with open(bad, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    with pytest.raises(ValueError, match=r"'sigma'.*line 3"):
        io.read_flowcurve(bad)
    with pytest.raises(FileNotFoundError):
        io.read_timeseries(tmp_path / "nothing")
    with pytest.raises(ValueError, match="unknown table kind"):
        io.read_table(out["cells"], "nonsense")


# ---------------------------------------------------------------------------
# HDF5

def _need_h5(out):
    pytest.importorskip("h5py")
    if not os.path.exists(out["h5"]):
        pytest.skip("this build writes no HDF5 (VMR_WITH_HDF5 off)")


def _shoelace(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def test_frame(out):
    _need_h5(out)
    fr = io.read_frame(out["h5"])
    info = io.trajectory_info(out["h5"])
    run = io.read_run(out["run"])
    assert info["format"] == "vmrheo-trajectory" and info["version"] == 1
    assert info["N"] == fr.n_cells == 16
    assert fr.positions.shape == (info["n_vertices"], 2) and fr.positions.dtype == np.float64
    assert fr.step == run["final"]["step"] and fr.strain == pytest.approx(0.2)
    assert fr.box["Lx"] * fr.box["Ly"] == pytest.approx(16 * 1.0)   # mean A0 = 1
    polys = fr.cell_polygons()
    assert len(polys) == 16 and all(p.shape[1] == 2 for p in polys)
    # polygon corner k is a periodic image of vertex cell_vertices[k]:
    # the difference is i (Lx, 0) + j (offset, Ly) with integers i, j
    Lx, Ly, off = fr.box["Lx"], fr.box["Ly"], fr.box["offset"]
    for ids, p in zip(fr.cells(), polys):
        d = p - fr.positions[ids]
        j = d[:, 1] / Ly
        assert np.allclose(j, np.round(j), atol=1e-9)
        i = (d[:, 0] - np.round(j) * off) / Lx
        assert np.allclose(i, np.round(i), atol=1e-9)
    # the polygons are whole: their areas are the cells' areas, and tile the box
    areas = np.array([_shoelace(p) for p in polys])
    assert np.allclose(areas, fr.fields["area"], rtol=1e-10)
    assert areas.sum() == pytest.approx(Lx * Ly, rel=1e-10)
    # the fields equal the cell table of the same state (CSV: 10 digits)
    cells = io.read_cells(out["cells"])
    for name in cells.columns[1:]:
        assert np.allclose(fr.fields[name], cells[name].to_numpy(float), rtol=1e-9, atol=1e-12), name
    tab = fr.cell_table()
    assert len(tab) == 16 and "aspect_ratio" in tab.columns
    only = io.read_frame(out["h5"], fields=["area"])
    assert list(only.fields) == ["area"]
    with pytest.raises(KeyError, match="nosuch"):
        io.read_frame(out["h5"], fields=["nosuch"])
    with pytest.raises(IndexError):
        io.read_frame(out["h5"], index=5)


def test_trajectory(out):
    _need_h5(out)
    files = io.trajectory_files(out["run"])
    steps = [int(os.path.basename(f)[6:-3]) for f in files]
    assert steps == list(range(0, 2001, 500))                  # observe.trajectory_every = 500
    frames = io.read_trajectory(out["run"])
    assert [f.step for f in frames] == steps
    assert all(f.n_cells == 16 for f in frames)
    assert frames[0].strain == 0 and frames[-1].strain == pytest.approx(0.2)
    # the last frame is the final state, as the export of final.state has it
    last, exp = frames[-1], io.read_frame(out["h5"])
    assert np.array_equal(last.positions, exp.positions)
    assert np.array_equal(last.cell_vertices, exp.cell_vertices)


def test_not_a_trajectory(tmp_path):
    h5py = pytest.importorskip("h5py")
    p = tmp_path / "x.h5"
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "something-else"
        f.create_group("frames")
    with pytest.raises(ValueError, match="not a vmrheo trajectory"):
        io.read_frame(p)


# ---------------------------------------------------------------------------
# State files: through the core extension

def test_read_state(out):
    _need_h5(out)
    pytest.importorskip("vmrheo._core")
    sim = io.read_state(os.path.join(out["run"], "final.state"))
    fr = io.read_frame(out["h5"])
    assert sim.n_cells == fr.n_cells
    assert np.array_equal(np.asarray(sim.positions), fr.positions)       # bit for bit
    for a, b in zip(sim.cell_polygons(), fr.cell_polygons()):
        assert np.array_equal(np.asarray(a), b)
    assert sim.box == pytest.approx(fr.box)
    assert sim.strain == fr.strain and sim.t1_count == fr.t1_count
    tab, ftab = sim.cell_table(), fr.cell_table()
    assert list(ftab.columns) == sorted(tab.columns) and ftab.index.name == tab.index.name == "cell"
    for c in tab.columns:
        assert ftab[c].dtype == tab[c].dtype, c
        assert np.allclose(tab[c].to_numpy(), ftab[c].to_numpy(), rtol=1e-12, atol=1e-15), c


def test_read_state_bad(tmp_path):
    pytest.importorskip("vmrheo._core")
    p = tmp_path / "bad.state"
    p.write_bytes(b"NOTASTATE" * 10)
    with pytest.raises(Exception, match="(?i)magic|state"):
        io.read_state(p)


def test_point_timeseries(out):
    """The points' time series in one table, each block prefixed by its manifest point."""
    d = io.read_point_timeseries(out["sw"])
    pts = io.manifest_points(out["sw"])
    n = 0
    for _, pt in pts.iterrows():
        ts = io.read_timeseries(os.path.join(out["sw"], pt["dir"]))
        block = d[d["index"] == pt["index"]]
        assert len(block) == len(ts)
        assert (block["p0"] == pt["p0"]).all() and (block["seed"] == pt["seed"]).all()
        assert np.array_equal(block["sigma_xy"].to_numpy(), ts["sigma_xy"].to_numpy())
        n += len(ts)
    assert len(d) == n and d["seed"].dtype == np.uint64
    assert list(d.columns[5:]) == [c for c, _ in io.SCHEMAS["timeseries"]]
