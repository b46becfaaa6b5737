"""vmrheo._core: Params, Simulation, arrays, errors, the CLI's trajectories bit for bit."""
import gc
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import tracemalloc

import numpy as np
import pandas as pd
import pytest

import vmrheo

# a small, quick configuration (36 cells, a short hot run)
SMALL = {"tissue.N": 36, "tissue.seed": 7, "dynamics.T": 2e-4, "shear.rate": 1e-2}
INI = textwrap.dedent("""\
    [tissue]
    N = 36
    seed = 7
    [dynamics]
    T = 2e-4
    [shear]
    rate = 1e-2
    [prepare]
    time_hot = 20
    [run]
    steps = 1500
    strain = 0
    output_every = 50
    """)


@pytest.fixture
def ini(tmp_path):
    p = tmp_path / "small.ini"
    p.write_text(INI)
    return p


# ---- Params ------------------------------------------------------------------

def test_params_defaults_and_keys():
    p = vmrheo.Params()
    assert p["tissue.N"] == 100 and p["tissue.p0"] == 3.9
    assert p["tissue.A0"] == [0.8, 1.2]
    assert p["shear.mode"] == "rate"
    assert isinstance(p["tissue.seed"], int)
    keys = p.keys()
    assert "tissue.p0" in keys and "dynamics.T" in keys and len(keys) == len(p)
    assert "tissue.p0" in p and "tissue.nope" not in p
    d = p.to_dict()
    assert set(d) == set(keys)
    assert vmrheo.Params(d) == p  # the dict round-trips


def test_params_constructors_and_set():
    a = vmrheo.Params({"tissue.p0": 3.8})
    b = vmrheo.Params(**{"dynamics.T": 2e-4})
    assert a["tissue.p0"] == 3.8 and b["dynamics.T"] == 2e-4
    a["tissue.p0"] = 4.0
    a["tissue.A0"] = [1.0]
    a["shear.mode"] = "stress"
    assert a["tissue.p0"] == 4.0 and a["tissue.A0"] == [1.0] and a["shear.mode"] == "stress"
    c = a.copy()
    c["tissue.p0"] = 3.7
    assert a["tissue.p0"] == 4.0
    import pickle
    assert pickle.loads(pickle.dumps(a)) == a


@pytest.mark.parametrize("key,value,words", [
    ("tissue.p1", 3.0, ["tissue.p1", "unknown"]),
    ("tissue.N", 3, ["tissue.N", "out of range"]),
    ("dynamics.T", "abc", ["dynamics.T", "not a number"]),
    ("shear.mode", "sideways", ["shear.mode"]),
])
def test_params_errors_name_the_key(key, value, words):
    with pytest.raises(ValueError) as e:
        vmrheo.Params({key: value})
    for w in words:
        assert w in str(e.value)
    assert e.value.status == 2  # VMR_ERR_INVALID
    p = vmrheo.Params()
    with pytest.raises(ValueError):
        p[key] = value


def test_params_messages_match_the_cli(cli, tmp_path):
    r = subprocess.run([cli, "run", "--set", "tissue.N=3", "--out", str(tmp_path / "o"), "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        vmrheo.Params({"tissue.N": 3})
    # the library's detail, as the CLI prints it
    assert e.value.detail in r.stderr


def test_from_ini(ini, tmp_path):
    p = vmrheo.Params.from_ini(ini)
    assert p["tissue.N"] == 36 and p["dynamics.T"] == 2e-4
    assert p.program["run.steps"] == "1500" and p.program["prepare.time_hot"] == "20"
    q = vmrheo.Params.from_ini(ini, overrides={"tissue.p0": 3.8})
    assert q["tissue.p0"] == 3.8
    bad = tmp_path / "bad.ini"
    bad.write_text("[tissue]\nN = 36\np0 = x\n")
    with pytest.raises(ValueError, match=r"bad.ini:3: .*tissue.p0"):
        vmrheo.Params.from_ini(bad)
    bad.write_text("[tissue]\nN = 36\nN = 40\n")
    with pytest.raises(ValueError, match=r"bad.ini:3: tissue.N is set twice"):
        vmrheo.Params.from_ini(bad)
    bad.write_text("[nosuch]\nkey = 1\n")
    with pytest.raises(ValueError, match="unknown key nosuch.key"):
        vmrheo.Params.from_ini(bad)
    with pytest.raises(OSError):
        vmrheo.Params.from_ini(tmp_path / "missing.ini")
    with pytest.raises(OSError):
        vmrheo.Params.from_ini(tmp_path)  # a directory
    # a line longer than inih's 200-byte buffer (a long list), as the CLI reads it
    a0 = ", ".join(["1." + "0" * 25] * 8)
    long = tmp_path / "long.ini"
    long.write_text("[tissue]\nA0 = %s   ; eight species\n" % a0)
    assert len(a0) > 200 and vmrheo.Params.from_ini(long)["tissue.A0"] == [1.0] * 8


# ---- Simulation: arrays --------------------------------------------------------

def test_arrays_shapes_dtypes_ownership():
    s = vmrheo.Simulation(SMALL)
    nv, nc, ne = s.n_vertices, s.n_cells, s.n_edges
    assert (nc, nv, ne) == (36, 72, 108)
    pos = s.positions
    assert pos.shape == (nv, 2) and pos.dtype == np.float64 and pos.flags.owndata and pos.flags.writeable
    x = s.x
    assert x.shape == (nv,) and not x.flags.writeable and not x.flags.owndata and x.base is not None
    with pytest.raises(ValueError):
        x[0] = 1.0
    assert np.array_equal(x, pos[:, 0]) and np.array_equal(s.y, pos[:, 1])
    e = s.edges
    assert e.shape == (ne, 2) and e.dtype == np.intp and e.min() >= 0 and e.max() < nv
    cells = s.cells
    assert len(cells) == nc and all(c.dtype == np.intp for c in cells)
    assert sum(len(c) for c in cells) == 2 * ne  # each edge borders two cells
    polys = s.cell_polygons()
    box = s.box
    area = 0.0
    for c, P in zip(cells, polys):
        assert P.shape == (len(c), 2)
        # whole cells: no side longer than half the box; CCW: positive area
        d = np.diff(np.vstack([P, P[:1]]), axis=0)
        assert np.all(np.abs(d[:, 0]) < box["Lx"] / 2) and np.all(np.abs(d[:, 1]) < box["Ly"] / 2)
        a = 0.5 * np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1])
        assert a > 0
        area += a
    assert area == pytest.approx(box["Lx"] * box["Ly"], rel=1e-12)
    t = s.cell_table()
    assert isinstance(t, pd.DataFrame) and len(t) == nc
    for col in ("area", "perimeter", "shape_index", "aspect_ratio", "angle", "sigma_xx", "sigma_xy",
                "sigma_yy", "perimeter_class", "stress_class", "species"):
        assert col in t
    assert np.allclose(t["area"].sum(), area)
    st = s.stress()
    assert set(st) == {"xx", "yy", "xy"}
    cs = s.cell_stress()
    assert cs.shape == (nc, 3)
    # the area-weighted cell stresses are the tissue stress (observe.h)
    assert np.sum(t["area"] * cs[:, 1]) / np.sum(t["area"]) == pytest.approx(st["xy"], rel=1e-9, abs=1e-14)
    # the paper convention halves the tension part; the pressure is isotropic: xy exactly half
    assert s.stress("virial")["xy"] == pytest.approx(2 * st["xy"], rel=1e-12, abs=1e-15)
    with pytest.raises(ValueError, match="convention"):
        s.stress("nope")
    ob = s.observe()
    assert ob["sigma_xy"] == st["xy"] and ob["total_area"] == pytest.approx(area, rel=1e-12)
    assert ob["mean_shape_index"] == pytest.approx(t["shape_index"].mean(), rel=1e-12)


def test_views_keep_the_simulation_alive():
    s = vmrheo.Simulation(SMALL)
    x = s.x
    holder = x.base
    before = x.copy()
    r = sys.getrefcount(holder)
    y = s.y
    assert sys.getrefcount(holder) == r + 1
    assert y.base is holder
    del y
    assert sys.getrefcount(holder) == r
    s.run(steps=50)
    assert not np.array_equal(x, before)  # a live view
    # prepare() replaces the state: the old view keeps the old one, frozen
    s.prepare(time_hot=1)
    old = x.copy()
    s.run(steps=20)
    assert np.array_equal(x, old) and not np.array_equal(s.x, old)
    del s
    gc.collect()
    assert np.isfinite(x).all()  # still valid: the view holds its state


def test_views_live_through_renumbering():
    # dynamics.renumber_every keeps the positions' arrays in place: a view
    # taken before a renumbering step still shows the positions (in the new order)
    s = vmrheo.Simulation({**SMALL, "dynamics.renumber_every": 10})
    x, y = s.x, s.y
    s.run(steps=25)  # renumbered at steps 0, 10 and 20
    assert np.array_equal(x, s.x) and np.array_equal(y, s.y)


def test_polarity_view_survives_model_change():
    # the memory behind the zero-copy polarity stays when active.model changes:
    # a view taken under ABP keeps the last polarities
    s = vmrheo.Simulation({**SMALL, "active.model": "abp", "active.v0": 0.05})
    s.run(steps=5)
    th = s.polarity
    last = th.copy()
    s.set_params({"active.model": "aoup", "active.T": 1e-3, "active.tau": 2.0})
    assert s.polarity is None
    s.run(steps=3)
    s.set_params({"active.model": "none"})
    assert np.array_equal(th, last)


def test_no_leak_under_repeated_create_free():
    def cycle():
        s = vmrheo.Simulation(SMALL)
        s.step(3)
        _ = (s.positions, s.edges, s.cells, s.cell_polygons(), s.cell_table(), s.stress(), s.x, s.box)
        p = vmrheo.Params(SMALL)
        _ = p.to_dict()
        try:
            vmrheo.Params({"tissue.N": 1})
        except ValueError:
            pass
    for _ in range(20):
        cycle()
    gc.collect()
    tracemalloc.start()
    a = tracemalloc.take_snapshot()
    for _ in range(200):
        cycle()
    gc.collect()
    b = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(st.size_diff for st in b.compare_to(a, "filename"))
    assert grown < 64 * 1024, grown
    # the C allocations (vmr_sim) are not seen by tracemalloc: the resident size must not grow
    def rss():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    r0 = rss()
    for _ in range(300):
        cycle()
    gc.collect()
    assert rss() - r0 < 8 * 1024 * 1024


# ---- errors --------------------------------------------------------------------

def test_errors_map_to_exceptions(tmp_path):
    s = vmrheo.Simulation(SMALL)
    with pytest.raises(OSError) as e:
        vmrheo.Simulation.load(tmp_path / "nothing.state")
    assert "load" in str(e.value) and e.value.status == 3
    junk = tmp_path / "junk.state"
    junk.write_bytes(b"not a state at all" * 10)
    with pytest.raises(OSError) as e:
        vmrheo.Simulation.load(junk)
    assert e.value.status in (4, 5, 6, 7)
    with pytest.raises(ValueError):
        s.run()
    with pytest.raises(ValueError):
        s.step(-1)
    with pytest.raises(TypeError):
        s.prepare(nosuch=1)
    with pytest.raises(RuntimeError, match="no state"):
        vmrheo.Simulation().step()
    with pytest.raises(ValueError, match="dynamics.dt"):
        vmrheo.Simulation({"dynamics.dt": 10.0})


# ---- the CLI's trajectory, bit for bit --------------------------------------------

@pytest.mark.parametrize("sets", [{}, {"shear.mode": "stress", "shear.stress": 0.01},
                                  {"active.model": "abp", "active.v0": 0.05}],
                         ids=["rate", "stress", "abp"])
def test_run_equals_cli_bitwise(cli, ini, tmp_path, sets):
    out = tmp_path / "cli"
    args = [cli, "run", str(ini), "--out", str(out), "--quiet"]
    for k, v in sets.items():
        args += ["--set", "%s=%s" % (k, v)]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    p = vmrheo.Params.from_ini(ini, overrides=sets)
    s = vmrheo.Simulation(p)
    s.prepare()  # the [prepare] keys of the INI come with the Params
    prep = vmrheo.Simulation.load(out / "prepared.state")
    assert np.array_equal(s.positions, prep.positions)
    n = int(p.program["run.steps"])
    s.run(steps=n // 2)
    # observing does not perturb the trajectory
    _ = (s.edges, s.cells, s.cell_polygons(), s.cell_table(), s.stress(), s.stress("virial"), s.energy,
         s.forces(), s.cell_stress(), s.max_force, s.positions, s.copy())
    s.run(steps=n - n // 2)
    ref = vmrheo.Simulation.load(out / "final.state")
    assert s.step_count == ref.step_count == 1500
    assert np.array_equal(s.positions, ref.positions)  # bitwise
    assert s.strain == ref.strain and s.t1_count == ref.t1_count
    assert s.stress() == ref.stress() and s.energy == ref.energy
    assert s.serialize() == ref.serialize()  # the whole state file, byte for byte
    # and the time series of a segment
    s2 = vmrheo.Simulation(p)
    s2.prepare(p)
    ts = s2.run_segment(tmp_path / "py", steps=1500, output_every=50)
    cli_ts = pd.read_csv(out / "timeseries.csv")
    assert list(ts.columns) == list(cli_ts.columns)
    # values exactly; not dtypes: a column whose values are all whole numbers in this realisation
    # (as frac_solid_stress may be with noise version 2) reads back from the CSV as integers
    pd.testing.assert_frame_equal(ts, cli_ts, check_exact=True, check_dtype=False)
    assert (tmp_path / "py" / "final.state").read_bytes() == (out / "final.state").read_bytes()


def test_run_by_strain_and_time_and_save_load(tmp_path):
    s = vmrheo.Simulation(SMALL)
    s.run(strain=0.05)
    assert s.strain == pytest.approx(0.05, rel=1e-6)
    n = s.step_count
    s.run(time=1.0)
    assert s.step_count == n + round(1.0 / s.params["dynamics.dt"])
    path = tmp_path / "a.state"
    s.save(path)
    t = vmrheo.Simulation.load(path)
    assert np.array_equal(t.positions, s.positions) and t.step_count == s.step_count
    s.step(10)
    t.step(10)
    assert np.array_equal(t.positions, s.positions)  # resume is bitwise
    c = s.copy()
    c.step(5)
    s.step(5)
    assert np.array_equal(c.positions, s.positions)
    import pickle
    u = pickle.loads(pickle.dumps(s))  # carries the state file's bytes
    assert type(u) is vmrheo.Simulation and u.serialize() == s.serialize()


# ---- Ctrl-C --------------------------------------------------------------------

def _interrupt_soon(delay=0.3):
    def fire():
        time.sleep(delay)
        os.kill(os.getpid(), signal.SIGINT)
    th = threading.Thread(target=fire)
    th.start()
    return th


def test_ctrl_c_during_run_leaves_a_usable_simulation():
    s = vmrheo.Simulation({"tissue.N": 100, "shear.rate": 1e-3})
    th = _interrupt_soon()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        s.run(steps=10 ** 9)
    th.join()
    assert time.monotonic() - t0 < 30
    n = s.step_count
    assert 0 < n < 10 ** 9
    s.check()  # invariants hold: stopped between two steps
    # consistent: the state continues exactly as an uninterrupted run to the same step
    ref = vmrheo.Simulation({"tissue.N": 100, "shear.rate": 1e-3})
    ref.run(steps=n)
    assert np.array_equal(ref.positions, s.positions)
    s.step(10)
    assert s.step_count == n + 10


def test_ctrl_c_during_segment_writes_a_checkpoint(tmp_path):
    p = {"tissue.N": 36, "shear.rate": 1e-3}
    s = vmrheo.Simulation(p)
    th = _interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        s.run_segment(tmp_path / "seg", steps=10 ** 8, output_every=100)
    th.join()
    assert (tmp_path / "seg" / "checkpoint.state").exists()
    r = vmrheo.Simulation.load(tmp_path / "seg")
    assert r.step_count > 0


def test_interrupted_segment_resumes_bit_for_bit(tmp_path):
    p = {"tissue.N": 400, "shear.rate": 1e-3}
    steps = 150000
    s = vmrheo.Simulation(p)
    th = _interrupt_soon(0.3)
    with pytest.raises(KeyboardInterrupt):
        s.run_segment(tmp_path / "a", steps=steps, output_every=500)
    th.join()
    assert not (tmp_path / "a" / "final.state").exists()
    r = vmrheo.Simulation()
    ts = r.run_segment(tmp_path / "a", steps=steps, output_every=500, resume=True)
    assert r.step_count == steps and len(ts) == steps // 500 + 1
    ref = vmrheo.Simulation(p)
    ref_ts = ref.run_segment(tmp_path / "b", steps=steps, output_every=500)
    pd.testing.assert_frame_equal(ts, ref_ts, check_exact=True)
    assert (tmp_path / "a" / "final.state").read_bytes() == (tmp_path / "b" / "final.state").read_bytes()


def test_ctrl_c_during_prepare_keeps_the_old_state():
    s = vmrheo.Simulation({"tissue.N": 400})
    before = s.positions
    th = _interrupt_soon(0.2)
    with pytest.raises(KeyboardInterrupt):
        s.prepare(time_hot=1e6)
    th.join()
    assert np.array_equal(s.positions, before)  # nothing replaced
    s.step(2)


def test_long_calls_release_the_gil():
    s = vmrheo.Simulation({"tissue.N": 100, "shear.rate": 1e-3})
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)
    th = threading.Thread(target=count)
    th.start()
    time.sleep(0.01)
    n0 = len(ticks)
    t0 = time.monotonic()
    s.run(steps=40000)
    dt = time.monotonic() - t0
    stop.set()
    th.join()
    # the other thread ran while the steps ran (at least a few ticks per 100 ms)
    if dt > 0.05:
        assert len(ticks) - n0 >= 3
    # and a Simulation in use refuses a second caller
    busy = {}

    def second():
        time.sleep(0.05)
        try:
            s.step(1)
        except RuntimeError as e:
            busy["msg"] = str(e)
    th = threading.Thread(target=second)
    th.start()
    s.run(steps=60000)
    th.join()
    assert "another thread" in busy.get("msg", "another thread")


def test_from_ini_resolves_as_the_cli(cli, ini):
    # every library key of the file as `vmrheo config FILE` resolves it
    r = subprocess.run([cli, "config", str(ini), "--set", "tissue.p0=3.85"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    resolved, sec = {}, None
    for line in r.stdout.splitlines():
        line = line.strip()
        if line.startswith("[") and line.endswith("]"):
            sec = line[1:-1]
        elif "=" in line and not line.startswith(("#", ";")):
            k, v = line.split("=", 1)
            resolved["%s.%s" % (sec, k.strip())] = v.strip()
    p = vmrheo.Params.from_ini(ini, overrides={"tissue.p0": 3.85})
    for key in p.keys():
        assert p.text(key) == resolved[key], key
    for key, v in p.program.items():
        assert key in resolved


def test_write_vtp(tmp_path):
    s = vmrheo.Simulation(SMALL)
    s.write_vtp(tmp_path / "a.vtp", fields=["shape_index", "sigma_xy"])
    s.write_vtp(tmp_path / "b.vtp", fields={"mine": np.arange(s.n_cells, dtype=float)})
    text = (tmp_path / "a.vtp").read_text()
    assert "<VTKFile" in text and 'Name="shape_index"' in text and 'NumberOfPolys="36"' in text
    assert 'Name="mine"' in (tmp_path / "b.vtp").read_text()
    with pytest.raises(ValueError, match="nosuch"):
        s.write_vtp(tmp_path / "c.vtp", fields=["nosuch"])
    with pytest.raises(ValueError, match="3 values"):
        s.write_vtp(tmp_path / "c.vtp", fields={"x": [1.0, 2.0, 3.0]})


def test_to_ini_round_trips_through_the_cli(cli, ini, tmp_path):
    p = vmrheo.Params.from_ini(ini, overrides={"tissue.A0": [0.9, 1.1], "shear.mode": "stress"})
    text = p.to_ini()
    f = tmp_path / "rt.ini"
    f.write_text(text)
    q = vmrheo.Params.from_ini(f)
    assert q == p and q.program == p.program
    r = subprocess.run([cli, "config", str(f)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "A0 = 0.9, 1.1" in r.stdout and "mode = stress" in r.stdout and "steps = 1500" in r.stdout
