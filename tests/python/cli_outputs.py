"""Small outputs of every kind the vmrheo program writes, for the reader and plot tests.

``generate(cli, dest)`` runs the program (N = 16 tissues, short runs: a few
seconds on one core) and returns a dict name -> path.
"""
import os
import subprocess

SMALL = ["--set", "tissue.N=16", "--set", "prepare.time_hot=10"]
POINTS = ["--set", "flowcurve.point_strain=0.4", "--set", "flowcurve.transient_strain=0.1",
          "--set", "flowcurve.min_blocks=4"]


def _run(cli, *args, cwd, ok=(0,)):
    r = subprocess.run([cli, *args], cwd=cwd, capture_output=True, text=True)
    if r.returncode not in ok:
        raise RuntimeError("vmrheo %s: exit %d\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return r


def generate(cli, dest, source_dir):
    d = os.fspath(dest)
    os.makedirs(d, exist_ok=True)
    p = lambda *a: os.path.join(d, *a)  # noqa: E731
    paper = os.path.join(os.fspath(source_dir), "examples", "paper")
    _run(cli, "run", *SMALL, "--set", "run.strain=0.2", "--set", "shear.rate=1e-2",
         "--set", "observe.trajectory_every=500", "--set", "observe.from_strain=0.1",
         "--out", "run", "--quiet", cwd=d)
    _run(cli, "flowcurve", *SMALL, *POINTS, "--set", "flowcurve.min=1e-2", "--set", "flowcurve.points=3",
         "--out", "fc", "--quiet", cwd=d)
    _run(cli, "flowcurve", os.path.join(paper, "fig2cd_stress_control.ini"), "--set", "tissue.N=16",
         "--set", "flowcurve.points=3", "--set", "flowcurve.point_steps=2000",
         "--set", "flowcurve.min_blocks=4", "--out", "fcs", "--quiet", cwd=d)
    _run(cli, "sweep", *SMALL, *POINTS, "--set", "sweep.p0=3.7,3.9", "--set", "sweep.seeds=1,2",
         "--set", "sweep.values=1e-2,1e-1", "--workers", "1", "--out", "sw", "--quiet", cwd=d)
    # a sweep over a key: sweep.csv gets a last column named by it
    _run(cli, "sweep", *SMALL, *POINTS, "--set", "sweep.values=1e-1", "--set", "sweep.key=tissue.KP",
         "--set", "sweep.key_values=1,1.5", "--workers", "1", "--out", "swk", "--quiet", cwd=d)
    # T = 0 rate sweep with 4 rates: enough for fit hb and fit classify
    _run(cli, "sweep", os.path.join(paper, "fig1_T0_flowcurves.ini"), "--set", "tissue.N=16",
         "--set", "sweep.p0=3.70,3.90", "--set", "sweep.seeds=1", "--set", "flowcurve.min=1e-2",
         "--set", "flowcurve.points=4", "--set", "flowcurve.point_strain=1.5",
         "--set", "flowcurve.transient_strain=0.3", "--set", "flowcurve.min_blocks=4",
         "--workers", "1", "--out", "swhb", "--quiet", cwd=d)
    _run(cli, "export", p("run", "final.state"), "--cells", "cells.csv", cwd=d)
    # a build without HDF5 (VMR_WITH_HDF5 off) refuses --h5: the HDF5 tests then skip
    _run(cli, "export", p("run", "final.state"), "--h5", "final.h5", cwd=d, ok=(0, 1, 2))
    _run(cli, "relax", *SMALL, "--set", "relax.p0=3.7,3.9", "--set", "relax.runs=2",
         "--set", "relax.time=50", "--set", "relax.equilibrate=10", "--out", "rl", "--quiet", cwd=d)
    _run(cli, "model", "flowcurve", "--p0", "3.88,3.9", "--points", "40", "--out", "mf.csv", "--no-plot", cwd=d)
    _run(cli, "model", "ratecurve", "--p0", "3.9", "--points", "40", "--out", "mr.csv", "--no-plot", cwd=d)
    _run(cli, "model", "dst", "--p0-min", "3.80", "--p0-max", "3.96", "--points", "20",
         "--out", "md.csv", "--no-plot", cwd=d)
    _run(cli, "model", "phase", "--nT", "12", "--np0", "15", "--out", "mp.csv", "--no-plot", cwd=d)
    _run(cli, "model", "params", "--out", "params.ini", cwd=d)
    _run(cli, "fit", "hb", p("swhb", "sweep.csv"), "--include-unsteady", "--no-plot", "--out", "hb.ini",
         cwd=d, ok=(0, 1, 2))
    _run(cli, "fit", "classify", p("swhb", "sweep.csv"), "--out", "classes.csv", cwd=d, ok=(0, 2))
    # fit tau on a small table of relaxation times; fit fstar on the model's
    # own stress-controlled curves (it recovers the model's kappa)
    with open(p("relax_in.csv"), "w") as f:
        f.write("p0,T,tau,tau_err\n3.85,2e-4,1100,50\n3.9,2e-4,450,20\n3.95,2e-4,230,10\n4.0,2e-4,140,8\n")
    _run(cli, "fit", "tau", p("relax_in.csv"), "--no-plot", "--out", "tau.ini", cwd=d)
    _run(cli, "model", "flowcurve", "--p0", "3.86,3.88,3.9", "--points", "60", "--out", "mfs.csv",
         "--no-plot", cwd=d)
    _run(cli, "fit", "fstar", p("mfs.csv"), "--no-plot", "--out", "fstar.ini", cwd=d)
    # the virtual rheometer: an amplitude sweep, creep and recovery at two
    # stresses, start-up, step strain and reversal (N = 16, short)
    _run(cli, "oscillate", *SMALL, "--set", "dynamics.T=1e-3", "--set", "shear.frequency=0.2",
         "--set", "oscillate.cycles=2", "--set", "oscillate.transient_cycles=1",
         "--set", "oscillate.samples_per_cycle=32", "--amplitudes", "0.02,0.2", "--out", "osc", "--quiet", cwd=d)
    _run(cli, "creep", *SMALL, "--set", "creep.stress=0.05,0.5", "--set", "creep.time=60",
         "--set", "creep.recovery_time=60", "--set", "run.output_every=50", "--out", "cr", "--quiet", cwd=d)
    _run(cli, "startup", *SMALL, "--set", "startup.rates=0.1", "--set", "startup.strain=0.5",
         "--set", "run.output_every=20", "--out", "su", "--quiet", cwd=d)
    _run(cli, "step-strain", *SMALL, "--set", "step_strain.time=10", "--set", "run.output_every=20",
         "--out", "ss", "--quiet", cwd=d)
    _run(cli, "reversal", *SMALL, "--set", "reversal.rate=0.1", "--set", "reversal.strain_forward=0.5",
         "--set", "reversal.strain_reverse=0.5", "--set", "run.output_every=20", "--out", "rv", "--quiet", cwd=d)
    return {
        "osc": p("osc"), "cr": p("cr"), "su": p("su"), "ss": p("ss"), "rv": p("rv"),
        "tau": p("tau_tau.csv"), "tau_ini": p("tau.ini"), "fstar": p("fstar_fstar.csv"),
        "fstar_ini": p("fstar.ini"),
        "dir": d, "run": p("run"), "fc": p("fc"), "fcs": p("fcs"), "sw": p("sw"), "swk": p("swk"),
        "swhb": p("swhb"), "h5": p("final.h5"), "cells": p("cells.csv"), "rl": p("rl"),
        "mf": p("mf.csv"), "mr": p("mr.csv"), "md": p("md.csv"), "mp": p("mp.csv"),
        "mpb": p("mp_boundaries.csv"), "params": p("params.ini"), "hb": p("hb_hb.csv"),
        "pstar": p("hb_pstar.csv"), "hb_ini": p("hb.ini"), "classes": p("classes.csv"),
    }
