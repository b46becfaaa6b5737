"""examples/python/fig{1,2,5,6}.py at the smoke scale: they run and write their panel and tables."""
import os
import subprocess
import sys

import pytest

from vmrheo import io

pytest.importorskip("vmrheo._core")


def _run(source_dir, name, out, *extra):
    script = source_dir / "examples" / "python" / name
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(script), "--scale", "smoke", "--out", str(out), *extra],
                       env=env, capture_output=True, text=True, cwd=str(out.parent))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    return r.stdout


def _panel(out, base):
    for ext in ("png", "svg"):
        p = out / f"{base}.{ext}"
        assert p.exists() and p.stat().st_size > 1000, p


def test_fig1(source_dir, tmp_path):
    out = tmp_path / "fig1"
    txt = _run(source_dir, "fig1.py", out)
    _panel(out, "fig1b_snapshots")
    for g in ("0.05", "0.1", "0.3"):
        cells = io.read_table(out / f"fig1b_gamma{g}_cells.csv")
        assert len(cells) == 16 and (cells["aspect_ratio"] >= 1).all()
        sim = io.read_state(out / f"fig1b_gamma{g}.state")
        assert sim.strain == pytest.approx(float(g), abs=1e-9)
    assert txt.count("mean aspect ratio") == 3


def test_fig2(source_dir, tmp_path):
    out = tmp_path / "fig2"
    _run(source_dir, "fig2.py", out, "--workers", "1")
    _panel(out, "fig2a_flowcurves")
    df = io.read_table(out / "fig2a_points.csv", "points")
    assert len(df) == 4                                        # 2 p0 x 1 seed x 2 rates
    assert sorted(set(df["p0"])) == [3.88, 3.96] and sorted(set(df["target"])) == [0.01, 0.1]


def test_fig5(source_dir, tmp_path):
    out = tmp_path / "fig5"
    txt = _run(source_dir, "fig5.py", out)
    _panel(out, "fig5d_model")
    df = io.read_model_flowcurve(out / "fig5d_model.csv")
    assert len(df) == 11 * 100 and df["p0"].nunique() == 11
    classes = [ln.split("class=")[1].split()[0] for ln in txt.splitlines() if "class=" in ln]
    # DST at the smaller p0 above p0m, Newtonian from p0* on (the paper's Fig. 5(d))
    assert classes[2] == "DST" and classes[-1] == "Newtonian"


def test_fig6(source_dir, tmp_path):
    out = tmp_path / "fig6"
    txt = _run(source_dir, "fig6.py", out)
    _panel(out, "fig6e_phase")
    ph = io.read_model_phase(out / "fig6e_phase.csv")
    assert len(ph) == 30 * 30
    b = io.read_model_boundaries(out / "fig6e_phase_boundaries.csv")
    assert len(b) == 30
    assert "Tc=" in txt and b["Tc"].iloc[0] == pytest.approx(float(txt.split("Tc=")[1].split()[0]))
    # the simulations: the 8 points of the smoke sweep, each (p0, T) curve classified
    pts = io.read_table(out / "fig6e_sim_points.csv", "points")
    assert len(pts) == 2 * 2 * 2
    cls = io.read_table(out / "fig6e_sim_classes.csv")
    used = cls[cls["status"] == "used"]
    assert len(used) >= 1 and set(used["class"]) <= {"DST", "CST", "Newtonian"}
    assert txt.count("simulation p0=") == len(cls)
