"""vmrheo.oscillate / creep / startup / step_strain / reversal: the CLI's tables, bit for bit.

Each test runs ``build/vmrheo <command>`` and the Python function with the
same configuration and seed, and compares the CSV files byte for byte and
the returned DataFrames exactly with the CLI's tables read by vmrheo.io.
"""
import pathlib
import subprocess
import textwrap

import numpy as np
import pandas as pd
import pytest

import vmrheo
from vmrheo import io

# a small disordered tissue, as tests/cli_rheometer.sh
DIS = {"tissue.N": 36, "tissue.p0": 3.7}
DIS_PREP = {"time_hot": 2, "max_iter": 20000}
DIS_SET = ["tissue.N=36", "tissue.p0=3.7", "prepare.time_hot=2", "prepare.max_iter=20000"]
HEX = {"tissue.initial": "hexagonal", "tissue.A0": 1, "tissue.p0": 3.6, "tissue.N": 36, "dynamics.T": 0}


def _cli(cli, command, out, sets, ini=None):
    args = [cli, command] + ([str(ini)] if ini else []) + ["--out", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return pathlib.Path(out)


def _same_files(a, b, names):
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def _same_frame(df, path, kind):
    ref = io.read_table(path, kind)
    assert list(df.columns) == list(ref.columns)
    pd.testing.assert_frame_equal(df, ref, check_exact=True, check_like=False)


OSC_INI = textwrap.dedent("""\
    [tissue]
    N = 36
    seed = 4
    [prepare]
    time_hot = 2
    [dynamics]
    T = 1e-3
    [shear]
    frequency = 0.2
    [oscillate]
    cycles = 3
    transient_cycles = 1
    samples_per_cycle = 32
    amplitudes = 0.02, 0.2
    """)


def test_oscillate_equals_cli(cli, tmp_path):
    ini = tmp_path / "osc.ini"
    ini.write_text(OSC_INI)
    c = _cli(cli, "oscillate", tmp_path / "cli", [], ini)
    # from the INI's [oscillate] keys
    df, lis = vmrheo.oscillate(vmrheo.Params.from_ini(ini), out=tmp_path / "py", table="both")
    _same_files(c, tmp_path / "py", ["oscillate.csv", "points/p000/lissajous.csv", "points/p001/lissajous.csv"])
    _same_frame(df, c / "oscillate.csv", "oscillate")
    assert df.attrs["kind"] == "oscillate" and list(df["gamma0"]) == [0.02, 0.2]
    assert len(lis) == 2
    for i in range(2):
        _same_frame(lis[i], c / ("points/p%03d/lissajous.csv" % i), "lissajous")
        assert sorted(set(lis[i]["cycle"])) == [1, 2, 3]
    # the same from arguments and keyword options
    p = vmrheo.Params({"tissue.N": 36, "tissue.seed": 4, "dynamics.T": 1e-3, "shear.frequency": 0.2})
    df2 = vmrheo.oscillate(p, [0.02, 0.2], time_hot=2, cycles=3, transient_cycles=1, samples_per_cycle=32)
    pd.testing.assert_frame_equal(df2, df, check_exact=True)
    # io.read_rheometer reads the CLI's directory into the same tables
    s, ser = io.read_rheometer(c)
    pd.testing.assert_frame_equal(s, df, check_exact=True, check_like=True)
    assert len(ser) == 2


def test_oscillate_stress_control_frequency_sweep_equals_cli(cli, tmp_path):
    sets = ["tissue.N=36", "tissue.seed=2", "prepare.time_hot=2", "dynamics.T=1e-3", "shear.amplitude=0.02",
            "oscillate.control=stress", "oscillate.cycles=2", "oscillate.transient_cycles=1",
            "oscillate.samples_per_cycle=32", "oscillate.frequencies=0.2,0.4"]
    c = _cli(cli, "oscillate", tmp_path / "cli", sets)
    p = vmrheo.Params({"tissue.N": 36, "tissue.seed": 2, "dynamics.T": 1e-3, "shear.amplitude": 0.02})
    df = vmrheo.oscillate(p, frequencies=[0.2, 0.4], control="stress", cycles=2, transient_cycles=1,
                          samples_per_cycle=32, time_hot=2, out=tmp_path / "py")
    _same_files(c, tmp_path / "py", ["oscillate.csv", "points/p001/lissajous.csv"])
    _same_frame(df, c / "oscillate.csv", "oscillate")
    assert list(df["control"]) == ["stress", "stress"] and list(df["omega"]) == [0.2, 0.4]


def test_creep_equals_cli(cli, tmp_path):
    sets = DIS_SET + ["creep.stress=0.05,0.5", "creep.time=150", "creep.recovery_time=150", "run.output_every=50"]
    c = _cli(cli, "creep", tmp_path / "cli", sets)
    summ, ser = vmrheo.creep(vmrheo.Params(DIS), [0.05, 0.5], time=150, recovery_time=150, output_every=50,
                             out=tmp_path / "py", table="both", **DIS_PREP)
    _same_files(c, tmp_path / "py", ["creep_summary.csv", "points/p000/creep.csv", "points/p001/creep.csv"])
    _same_frame(summ, c / "creep_summary.csv", "creep_summary")
    for i in range(2):
        _same_frame(ser[i], c / ("points/p%03d/creep.csv" % i), "creep")
    assert set(ser[0]["phase"]) == {"creep", "recovery"}
    # sigma0 x J(t) is the strain
    np.testing.assert_allclose(ser[1]["compliance"] * 0.5, ser[1]["strain"], rtol=1e-8)


def test_startup_equals_cli(cli, tmp_path):
    ini = tmp_path / "su.ini"
    ini.write_text("[tissue]\nN = 36\np0 = 3.7\n[prepare]\ntime_hot = 2\nmax_iter = 20000\n"
                   "[startup]\nrates = 0.1, 0.02\nstrain = 1\n[run]\noutput_every = 20\n")
    c = _cli(cli, "startup", tmp_path / "cli", [], ini)
    summ, ser = vmrheo.startup(vmrheo.Params.from_ini(ini), out=tmp_path / "py", table="both")
    _same_files(c, tmp_path / "py", ["startup_summary.csv", "points/p000/startup.csv", "points/p001/startup.csv"])
    _same_frame(summ, c / "startup_summary.csv", "startup_summary")
    _same_frame(ser[1], c / "points/p001/startup.csv", "startup")
    assert list(summ["rate"]) == [0.1, 0.02]


def test_step_strain_equals_cli(cli, tmp_path):
    sets = ["tissue.initial=hexagonal", "tissue.A0=1", "tissue.p0=3.6", "tissue.N=36", "dynamics.T=0",
            "step_strain.time=30", "run.output_every=10"]
    c = _cli(cli, "step-strain", tmp_path / "cli", sets)
    summ, ser = vmrheo.step_strain(vmrheo.Params(HEX), time=30, output_every=10, out=tmp_path / "py",
                                   table="both")
    _same_files(c, tmp_path / "py", ["step_strain_summary.csv", "points/p000/step_strain.csv"])
    _same_frame(summ, c / "step_strain_summary.csv", "step_strain_summary")
    _same_frame(ser, c / "points/p000/step_strain.csv", "step_strain")
    # the relaxed hexagonal tissue: the plateau is the analytic modulus
    G = vmrheo.hexagonal_shear_modulus(vmrheo.Params(HEX))
    assert abs(summ["G_plateau"][0] / G - 1) < 0.02


def test_reversal_equals_cli(cli, tmp_path):
    sets = DIS_SET + ["reversal.rate=0.1", "reversal.strain_forward=1", "reversal.strain_reverse=1",
                      "run.output_every=20"]
    c = _cli(cli, "reversal", tmp_path / "cli", sets)
    summ, ser = vmrheo.reversal(vmrheo.Params(DIS), 0.1, strain_forward=1, strain_reverse=1, output_every=20,
                                out=tmp_path / "py", table="both", **DIS_PREP)
    _same_files(c, tmp_path / "py", ["reversal_summary.csv", "points/p000/reversal.csv"])
    _same_frame(summ, c / "reversal_summary.csv", "reversal_summary")
    _same_frame(ser, c / "points/p000/reversal.csv", "reversal")
    assert set(ser["phase"]) == {"forward", "reverse"}


@pytest.mark.parametrize("active", [{"active.model": "abp", "active.v0": 0.05, "active.Dr": 1.0},
                                    {"active.model": "aoup", "active.T": 1e-3, "active.tau": 2.0}],
                         ids=["abp", "aoup"])
def test_active_startup_equals_cli(cli, tmp_path, active):
    """An active tissue through Params: the Python run is the CLI's, bit for bit."""
    sets = DIS_SET + ["%s=%s" % kv for kv in active.items()] + ["startup.rates=0.1", "startup.strain=0.5",
                                                                 "run.output_every=20"]
    c = _cli(cli, "startup", tmp_path / "cli", sets)
    summ = vmrheo.startup(vmrheo.Params({**DIS, **active}), 0.1, strain=0.5, output_every=20,
                          out=tmp_path / "py", **DIS_PREP)
    _same_files(c, tmp_path / "py", ["startup_summary.csv", "points/p000/startup.csv"])
    _same_frame(summ, c / "startup_summary.csv", "startup_summary")
    # and the active forces act: the passive tissue's series differs
    passive = vmrheo.startup(vmrheo.Params(DIS), 0.1, strain=0.5, output_every=20, table="series", **DIS_PREP)[0]
    assert not np.array_equal(passive["sigma_xy"].to_numpy(),
                              io.read_startup(c / "points/p000")["sigma_xy"].to_numpy())


def test_hexagonal_storage_modulus():
    """T = 0, the hexagonal tissue at a small amplitude and a slow oscillation: G' is the analytic G
    (vmr_hexagonal_shear_modulus) within 2 %, the loss modulus small."""
    h = vmrheo.Params(HEX)
    G = vmrheo.hexagonal_shear_modulus(h)
    assert G > 0
    assert vmrheo.hexagonal_shear_modulus(h, "virial") == pytest.approx(2 * vmrheo.hexagonal_shear_modulus(h, "paper"))
    df = vmrheo.oscillate(h, 0.01, 0.05, cycles=2, transient_cycles=1)
    assert abs(df["G_storage"][0] / G - 1) < 0.02, (df["G_storage"][0], G)
    assert abs(df["G_loss"][0]) < 0.1 * G


def test_bad_options_name_the_option():
    p = vmrheo.Params(DIS)
    cases = [
        (vmrheo.oscillate, (), {"cycles": 0}, "cycles"),
        (vmrheo.oscillate, (), {"harmonics": 16}, "harmonics"),
        (vmrheo.oscillate, (), {"control": "sideways"}, "control"),
        (vmrheo.oscillate, ([0.1, 0.2, 0.3], [0.1, 0.2]), {}, "amplitudes"),
        (vmrheo.oscillate, (-1.0,), {}, "amplitude"),
        (vmrheo.creep, (0.0,), {}, "stress"),
        (vmrheo.creep, (0.1,), {"late_fraction": 0}, "late_fraction"),
        (vmrheo.creep, (0.1,), {"time": -1}, "time"),
        (vmrheo.startup, (0.0,), {}, "rate"),
        (vmrheo.startup, (0.1,), {"peak_window": 4}, "peak_window"),
        (vmrheo.startup, (0.1,), {"output_every": 0}, "output_every"),
        (vmrheo.step_strain, (0.0,), {}, "gamma0"),
        (vmrheo.step_strain, (2.0,), {}, "gamma0"),
        (vmrheo.reversal, (0.1,), {"late_fraction": 0}, "late_fraction"),
        (vmrheo.reversal, (0.1,), {"recover_fraction": 2}, "recover_fraction"),
        (vmrheo.reversal, (-0.1,), {}, "rate"),
        (vmrheo.creep, (0.1,), {"table": "nope"}, "table"),
    ]
    for fn, args, kw, name in cases:
        with pytest.raises(ValueError, match=name):
            fn(p, *args, **kw)
    # a rate the integrator cannot follow (vmr_point_check), before any work
    with pytest.raises(ValueError, match="startup"):
        vmrheo.startup(p, 1e5)
    # an option of another test is a typo here
    with pytest.raises(TypeError, match="strain_forward"):
        vmrheo.creep(p, 0.1, strain_forward=1)
    # a bad value in the INI names its key
    q = vmrheo.Params(DIS)
    q.program["creep.time"] = "soon"
    with pytest.raises(ValueError, match="creep.time"):
        vmrheo.creep(q, 0.1)
    # and a key the section does not have (a typo in the INI file)
    r = vmrheo.Params(DIS)
    r.program["startup.strian"] = "1"
    with pytest.raises(ValueError, match="unknown key startup.strian"):
        vmrheo.startup(r, 0.1)


def _interrupt_after(path, delay):
    """SIGINT to this process `delay` s after `path` appears (the preparation done)."""
    import os
    import signal
    import threading
    import time

    def fire():
        t0 = time.monotonic()
        while not path.exists() and time.monotonic() - t0 < 60:
            time.sleep(0.01)
        time.sleep(delay)
        os.kill(os.getpid(), signal.SIGINT)
    th = threading.Thread(target=fire)
    th.start()
    return th


def test_interrupted_creep_continues_bit_for_bit(tmp_path):
    """Ctrl-C -> KeyboardInterrupt (a checkpoint written); the same call over the same out
    continues and gives the uninterrupted tables, bit for bit."""
    p = vmrheo.Params({"tissue.N": 400, "tissue.p0": 3.9, "dynamics.T": 2e-4})
    opts = dict(time_hot=5, time=100, recovery_time=100, output_every=50, table="both")
    th = _interrupt_after(tmp_path / "a" / "prepared.state", 0.15)
    with pytest.raises(KeyboardInterrupt):
        vmrheo.creep(p, [0.05, 0.1], out=tmp_path / "a", **opts)
    th.join()
    assert not (tmp_path / "a" / "creep_summary.csv").exists()
    a, sa = vmrheo.creep(p, [0.05, 0.1], out=tmp_path / "a", **opts)  # continues
    b, sb = vmrheo.creep(p, [0.05, 0.1], out=tmp_path / "b", **opts)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    for x, y in zip(sa, sb):
        pd.testing.assert_frame_equal(x, y, check_exact=True)
    # another configuration over the same directory is refused, nothing changed
    with pytest.raises(ValueError, match="another configuration"):
        vmrheo.creep(p, [0.05], out=tmp_path / "a", **opts)


def test_interrupted_oscillation_continues_bit_for_bit(tmp_path):
    p = vmrheo.Params({"tissue.N": 400, "tissue.p0": 3.9, "dynamics.T": 1e-3})
    opts = dict(time_hot=5, cycles=2, transient_cycles=1, samples_per_cycle=32)
    th = _interrupt_after(tmp_path / "a" / "prepared.state", 0.15)
    with pytest.raises(KeyboardInterrupt):
        vmrheo.oscillate(p, [0.02, 0.1], 0.1, out=tmp_path / "a", **opts)
    th.join()
    a = vmrheo.oscillate(p, [0.02, 0.1], 0.1, out=tmp_path / "a", **opts)
    b = vmrheo.oscillate(p, [0.02, 0.1], 0.1, out=tmp_path / "b", **opts)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_start_state_equals_cli_from(cli, tmp_path):
    """start=Simulation is the CLI's --from STATE: the state copied, the call's parameters set."""
    s = vmrheo.Simulation(vmrheo.Params(DIS))
    s.prepare(**DIS_PREP)
    s.run(steps=200)
    s.save(str(tmp_path / "start.state"))
    sets = DIS_SET + ["dynamics.T=1e-3", "reversal.rate=0.1", "reversal.strain_forward=0.5",
                      "reversal.strain_reverse=0.5", "run.output_every=20"]
    r = subprocess.run([cli, "reversal", "--from", str(tmp_path / "start.state"), "--out", str(tmp_path / "cli"),
                        "--quiet"] + sum((["--set", x] for x in sets), []), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    df = vmrheo.reversal(vmrheo.Params({**DIS, "dynamics.T": 1e-3}), 0.1, start=s, strain_forward=0.5,
                         strain_reverse=0.5, output_every=20, out=tmp_path / "py")
    _same_files(tmp_path / "cli", tmp_path / "py", ["reversal_summary.csv", "points/p000/reversal.csv"])
    _same_frame(df, tmp_path / "cli" / "reversal_summary.csv", "reversal_summary")
    assert s.step_count == 200  # the Simulation itself is not changed


@pytest.mark.parametrize("fn,value,kw", [
    (vmrheo.oscillate, [0.02], {"cycles": 2, "transient_cycles": 1}),
    (vmrheo.creep, [0.05, 0.5], {"time": 50, "recovery_time": 50}),
    (vmrheo.startup, [0.1], {"strain": 0.3}),
    (vmrheo.step_strain, 0.01, {"time": 5}),
    (vmrheo.reversal, 0.1, {"strain_forward": 0.3, "strain_reverse": 0.3}),
], ids=["oscillate", "creep", "startup", "step_strain", "reversal"])
def test_finished_call_again_reads_the_same_tables(tmp_path, fn, value, kw):
    p = vmrheo.Params(DIS)
    a = fn(p, value, out=tmp_path, table="both", **DIS_PREP, **kw)
    # the same call (50 == 50.0) over its finished directory: nothing rerun, the same tables
    kw2 = {k: float(v) if k not in ("cycles", "transient_cycles") else v for k, v in kw.items()}
    b = fn(p, value, out=tmp_path, table="both", **DIS_PREP, **kw2)
    pd.testing.assert_frame_equal(a[0], b[0], check_exact=True)
    sa, sb = (a[1], b[1]) if isinstance(a[1], list) else ([a[1]], [b[1]])
    for x, y in zip(sa, sb):
        pd.testing.assert_frame_equal(x, y, check_exact=True)
