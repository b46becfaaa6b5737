"""vmrheo.steady_point / flow_curve / relax / model / fit: the CLI's tables, bit for bit."""
import subprocess
import textwrap

import numpy as np
import pandas as pd
import pytest

import vmrheo

FC_INI = textwrap.dedent("""\
    [tissue]
    N = 36
    seed = 3
    [dynamics]
    T = 2e-4
    [prepare]
    time_hot = 20
    [flowcurve]
    values = 0.01, 0.03
    point_strain = 0.6
    transient_strain = 0.2
    min_blocks = 4
    [run]
    output_every = 20
    """)

RELAX_INI = textwrap.dedent("""\
    [tissue]
    N = 36
    seed = 5
    [dynamics]
    T = 0.02
    [prepare]
    time_hot = 10
    [relax]
    p0 = 3.9, 4.0
    runs = 2
    time = 20
    equilibrate = 2
    lags = 10
    """)


def _cli(cli, *args, quiet=True):
    r = subprocess.run([cli, *map(str, args)] + (["--quiet"] if quiet else []), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def test_flow_curve_equals_cli(cli, tmp_path):
    ini = tmp_path / "fc.ini"
    ini.write_text(FC_INI)
    _cli(cli, "flowcurve", ini, "--out", tmp_path / "cli")
    ref = vmrheo.io.read_table(tmp_path / "cli" / "flowcurve.csv")
    p = vmrheo.Params.from_ini(ini)
    df = vmrheo.flow_curve(p, values=[0.01, 0.03], out=tmp_path / "py")
    assert list(df.columns) == list(ref.columns)
    pd.testing.assert_frame_equal(df, ref, check_exact=True)
    # the same from keyword options instead of the INI's program keys
    q = vmrheo.Params({"tissue.N": 36, "tissue.seed": 3, "dynamics.T": 2e-4})
    df2 = vmrheo.flow_curve(q, [0.01, 0.03], "rate", time_hot=20, point_strain=0.6, transient_strain=0.2,
                            min_blocks=4, output_every=20)
    pd.testing.assert_frame_equal(df2, ref, check_exact=True)


def test_steady_point_is_the_first_point_of_a_curve(cli, tmp_path):
    ini = tmp_path / "fc.ini"
    ini.write_text(FC_INI.replace("values = 0.01, 0.03", "values = 0.01"))
    _cli(cli, "flowcurve", ini, "--out", tmp_path / "cli")
    ref = vmrheo.io.read_table(tmp_path / "cli" / "flowcurve.csv")
    df = vmrheo.steady_point(vmrheo.Params.from_ini(ini), "rate", 0.01)
    assert list(df.columns) == list(ref.columns) and len(df) == 1
    for c in ("sigma", "sigma_err", "gdot", "eta", "strain", "steps", "t1_rate", "frac_solid_perimeter"):
        assert df[c][0] == ref[c][0], c


def test_stress_control_and_errors(tmp_path):
    p = vmrheo.Params({"tissue.N": 36, "dynamics.T": 2e-4})
    df = vmrheo.steady_point(p, "stress", 0.05, time_hot=10, point_steps=2000, point_strain=0,
                             transient_strain=0, min_blocks=4, output_every=20)
    assert df["control"][0] == "stress" and df["target"][0] == 0.05
    with pytest.raises(ValueError, match="control"):
        vmrheo.steady_point(p, "sideways", 0.1)
    with pytest.raises(TypeError, match="point_strian"):
        vmrheo.steady_point(p, "rate", 0.1, point_strian=1)
    with pytest.raises(ValueError):
        vmrheo.steady_point(p, "rate", 0.1, point_strain=0, point_steps=0)


def test_relax_equals_cli(cli, tmp_path):
    ini = tmp_path / "rx.ini"
    ini.write_text(RELAX_INI)
    _cli(cli, "relax", ini, "--out", tmp_path / "cli")
    p = vmrheo.Params.from_ini(ini)
    rx, ov = vmrheo.relax(p, p0=[3.9, 4.0], runs=2, table="both")
    ref_rx = vmrheo.io.read_table(tmp_path / "cli" / "relax.csv")
    ref_ov = vmrheo.io.read_table(tmp_path / "cli" / "overlap.csv")
    pd.testing.assert_frame_equal(rx, ref_rx, check_exact=True)
    pd.testing.assert_frame_equal(ov, ref_ov, check_exact=True)


def test_model_against_cli(cli, tmp_path):
    out = tmp_path / "m.csv"
    _cli(cli, "model", "flowcurve", "--p0", "3.9", "--T", "1e-4", "--out", out, "--no-plot", quiet=False)
    ref = pd.read_csv(out)
    df = vmrheo.model.flow_curve(None, 3.9, 1e-4, ref["sigma"].to_numpy())
    for c in ("gdot", "eta", "f"):
        np.testing.assert_allclose(df[c], ref[c], rtol=1e-9)  # the CSV has 10 digits
    cl = vmrheo.model.classify(None, 3.9, 1e-4)
    assert cl["class"] == "DST"
    with pytest.raises(ValueError, match="Q"):
        vmrheo.model.classify({"Q": 1.0}, 3.9, 1e-4)


def test_fit_recovers_the_model(tmp_path):
    # synthetic rate-controlled flow curves from the model itself: the liquid
    # branch fit must give back A and alpha (fit.h, vmrheo fit liquid)
    truth = vmrheo.model.params()
    rows = []
    for p0 in (3.95, 4.0, 4.05):
        gd = np.logspace(-3, -1, 8)
        sig = truth["A"] * gd / (p0 - truth["p0m"]) ** truth["alpha"]
        rows.append(pd.DataFrame({"p0": p0, "T": 1e-2, "gdot": gd, "sigma": sig, "control": "rate",
                                  "steady": 1}))
    data = pd.concat(rows)
    res = vmrheo.fit(data)
    assert isinstance(res, pd.DataFrame) and "value" in res
    steps = res.attrs["steps"]
    assert steps["liquid"][0] == 0, steps
    assert res.loc["A", "value"] == pytest.approx(truth["A"], rel=1e-3)
    assert res.loc["alpha", "value"] == pytest.approx(truth["alpha"], rel=1e-3)
    assert np.isnan(res.loc["kappa", "error"])  # not fitted
    hb = res.attrs["hb_curves"]
    assert len(hb) == 3 and set(hb["status"]) == {"liquid"}  # no solid branch in a liquid-only curve
    cl = vmrheo.classify_curves(data)
    assert list(cl["class"]) == ["Newtonian"] * 3  # sigma proportional to gdot
    assert np.allclose(cl["G_max"], 1.0)


SWEEP_INI = textwrap.dedent("""\
    [tissue]
    N = 25
    [dynamics]
    T = 1e-3
    [prepare]
    time_hot = 2
    [sweep]
    p0 = 3.85, 3.95
    values = 0.01, 0.03
    workers = 2
    [flowcurve]
    point_strain = 0.3
    transient_strain = 0.1
    min_blocks = 4
    [run]
    output_every = 20
    """)


def test_sweep_equals_cli(cli, tmp_path):
    ini = tmp_path / "sw.ini"
    ini.write_text(SWEEP_INI)
    _cli(cli, "sweep", ini, "--out", tmp_path / "cli")
    ref = vmrheo.io.read_table(tmp_path / "cli" / "sweep.csv")
    p = vmrheo.Params.from_ini(ini)
    df = vmrheo.sweep(p, out=tmp_path / "py")  # two worker processes
    assert len(df) == 4 and list(df.columns) == list(ref.columns)
    pd.testing.assert_frame_equal(df, ref, check_exact=True)
    one = vmrheo.sweep(p, workers=1)  # in this process
    pd.testing.assert_frame_equal(one, ref, check_exact=True)


def test_interrupted_flow_curve_continues_bit_for_bit(tmp_path):
    import os
    import signal
    import threading
    import time

    p = vmrheo.Params({"tissue.N": 400, "dynamics.T": 2e-4})
    opts = dict(time_hot=10, point_strain=4.0, transient_strain=1.0, min_blocks=4, output_every=50)

    def fire():
        time.sleep(0.4)
        os.kill(os.getpid(), signal.SIGINT)
    th = threading.Thread(target=fire)
    th.start()
    with pytest.raises(KeyboardInterrupt):
        vmrheo.flow_curve(p, [0.01, 0.02], out=tmp_path / "a", **opts)
    th.join()
    assert not (tmp_path / "a" / "flowcurve.csv").exists()
    a = vmrheo.flow_curve(p, [0.01, 0.02], out=tmp_path / "a", **opts)  # continues
    b = vmrheo.flow_curve(p, [0.01, 0.02], out=tmp_path / "b", **opts)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
