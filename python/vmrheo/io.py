"""Readers for the files the ``vmrheo`` program writes.

Every table is read by column name: the readers check that the columns a
format documents (docs/formats.md, docs/cli.md, docs/model.md) are present,
give them fixed dtypes, and keep any further column (formats grow at the end,
e.g. the column named by ``sweep.key`` in ``sweep.csv``).  JSON files become
dicts, HDF5 trajectories :class:`Frame` objects, and state files are loaded
by the core extension (``vmrheo.Simulation.load``): this module does not parse
them, so there is one implementation of that format, the library's.

A reader accepts the file itself or, where the file has a fixed name, the
output directory that holds it (``read_timeseries("run1")`` reads
``run1/timeseries.csv``).

Only NumPy, pandas and (for trajectories) h5py are needed; h5py is imported
when a trajectory is read.
"""

from __future__ import annotations

import configparser
import glob
import json
import math
import os
import re

import numpy as np
import pandas as pd

__all__ = [
    "read_table",
    "read_timeseries",
    "read_flowcurve",
    "read_sweep",
    "read_points",
    "read_point_results",
    "read_point_timeseries",
    "read_result",
    "read_run",
    "read_manifest",
    "manifest_points",
    "read_stress_hist",
    "read_orientation",
    "read_relax",
    "read_overlap",
    "read_cells",
    "read_model_flowcurve",
    "read_model_ratecurve",
    "read_model_dst",
    "read_model_phase",
    "read_model_boundaries",
    "read_fit_hb",
    "read_fit_pstar",
    "read_fit_fstar",
    "read_fit_tau",
    "read_classes",
    "read_oscillate",
    "read_lissajous",
    "read_creep",
    "read_creep_summary",
    "read_startup",
    "read_startup_summary",
    "read_step_strain",
    "read_step_strain_summary",
    "read_reversal",
    "read_reversal_summary",
    "read_rheometer",
    "read_params",
    "Frame",
    "read_frame",
    "read_trajectory",
    "trajectory_info",
    "trajectory_files",
    "read_state",
    "SCHEMAS",
]

# ---------------------------------------------------------------------------
# The tables: name -> (columns in file order, dtype of each).  "i" int64,
# "u" uint64 (seeds: 64-bit unsigned), "f" float64, "s" str.  The columns are
# the ones the program writes today, in its order; a reader requires them and
# keeps any extra column.

_POINT_COLS = [
    ("point", "i"), ("control", "s"), ("direction", "s"), ("target", "f"),
    ("p0", "f"), ("T", "f"), ("seed", "u"), ("sigma", "f"), ("sigma_err", "f"),
    ("gdot", "f"), ("gdot_err", "f"), ("eta", "f"), ("eta_err", "f"),
    ("strain", "f"), ("steps", "i"), ("steady", "i"), ("reason", "s"),
    ("n_blocks", "i"), ("plateau", "i"), ("drift", "f"), ("t1_rate", "f"),
    ("frac_solid_perimeter", "f"), ("frac_solid_perimeter_err", "f"),
    ("frac_solid_stress", "f"), ("frac_solid_stress_err", "f"),
    ("precise", "i"), ("prepared_converged", "i"), ("t1_refused", "i"),
]

SCHEMAS = {
    "timeseries": [
        ("step", "i"), ("time", "f"), ("strain", "f"), ("shear_rate", "f"),
        ("sigma_xy", "f"), ("sigma_xx", "f"), ("sigma_yy", "f"), ("energy", "f"),
        ("mean_shape_index", "f"), ("t1_events", "i"),
        ("frac_solid_perimeter", "f"), ("frac_solid_stress", "f"),
        ("t1_refused", "i"),
    ],
    "points": _POINT_COLS,
    "stress_hist": [
        ("bin_lo", "f"), ("bin_hi", "f"), ("center", "f"), ("count", "i"),
        ("density", "f"),
    ],
    "orientation": [
        ("angle_lo", "f"), ("angle_hi", "f"), ("angle_center", "f"),
        ("count", "i"), ("fraction", "f"), ("mean_aspect_ratio", "f"),
    ],
    "relax": [
        ("p0", "f"), ("T", "f"), ("tau", "f"), ("tau_err", "f"), ("runs", "i"),
        ("runs_reached", "i"), ("cutoff", "f"), ("time", "f"),
    ],
    "overlap": [
        ("p0", "f"), ("T", "f"), ("t", "f"), ("Q", "f"), ("Q_err", "f"),
        ("msd", "f"), ("msd_err", "f"), ("runs", "i"),
    ],
    "cells": [
        ("cell", "i"), ("area", "f"), ("perimeter", "f"), ("shape_index", "f"),
        ("aspect_ratio", "f"), ("angle", "f"), ("sigma_xx", "f"),
        ("sigma_xy", "f"), ("sigma_yy", "f"), ("pressure", "f"),
        ("stress_measure", "f"), ("perimeter_class", "i"),
        ("stress_class", "i"), ("species", "i"),
    ],
    "model_flowcurve": [
        ("sigma", "f"), ("gdot", "f"), ("eta", "f"), ("f", "f"),
        ("dlog_gdot_dlog_sigma", "f"), ("p0", "f"), ("T", "f"),
    ],
    # plus sigma_K, stable_K for K = 1 .. (the most solutions at one rate)
    "model_ratecurve": [
        ("gdot", "f"), ("sigma_up", "f"), ("sigma_down", "f"), ("n_sol", "i"),
        ("p0", "f"), ("T", "f"),
    ],
    "model_dst": [
        ("p0", "f"), ("T", "f"), ("dst", "i"), ("sigma_lo", "f"),
        ("sigma_hi", "f"), ("gdot_lo", "f"), ("gdot_hi", "f"),
        ("sigma_up_to", "f"), ("sigma_down_to", "f"), ("delta_sigma", "f"),
        ("delta_sigma_down", "f"),
    ],
    "model_phase": [("T", "f"), ("p0", "f"), ("G_max", "f"), ("class", "s")],
    "model_boundaries": [
        ("T", "f"), ("p0_dst_cst", "f"), ("p0_cst_newtonian", "f"), ("Tc", "f"),
    ],
    "fit_hb": [
        ("p0", "f"), ("T", "f"), ("sigma_y", "f"), ("sigma_y_err", "f"),
        ("B", "f"), ("B_err", "f"), ("n", "f"), ("n_err", "f"), ("chi2", "f"),
        ("dof", "i"), ("npoints", "i"),
    ],
    "fit_pstar": [
        ("T", "f"), ("C", "f"), ("C_err", "f"), ("pstar", "f"), ("pstar_err", "f"),
    ],
    "fit_fstar": [
        ("p0", "f"), ("T", "f"), ("sigma_star", "f"), ("sigma_star_err", "f"),
    ],
    "fit_tau": [
        ("p0", "f"), ("T", "f"), ("tau", "f"), ("tau_err", "f"), ("gdot_c", "f"),
    ],
    "classes": [
        ("p0", "f"), ("T", "f"), ("control", "s"), ("points", "i"),
        ("G_max", "f"), ("G_lo", "f"), ("G_hi", "f"), ("class", "s"),
        ("uncertain", "i"), ("from", "f"), ("to", "f"),
    ],
    # the virtual rheometer (docs/protocols.md, docs/cli.md): vmrheo oscillate
    # (oscillate.csv, points/pNNN/lissajous.csv) and the transient tests
    # (points/pNNN/<test>.csv, <test>_summary.csv)
    "oscillate": [
        ("point", "i"), ("control", "s"), ("amplitude", "f"), ("gamma0", "f"),
        ("omega", "f"), ("G_storage", "f"), ("G_storage_err", "f"),
        ("G_loss", "f"), ("G_loss_err", "f"), ("G_star", "f"),
        ("G_star_err", "f"), ("tan_delta", "f"), ("tan_delta_err", "f"),
        ("delta", "f"), ("I3_I1", "f"), ("I3_I1_err", "f"), ("I5_I1", "f"),
        ("I5_I1_err", "f"), ("sigma_amp", "f"), ("gamma_amp", "f"),
        ("sigma_mean", "f"), ("cycles", "i"), ("p0", "f"), ("T", "f"),
        ("seed", "u"), ("steps", "i"), ("t1_events", "i"),
    ],
    "lissajous": [
        ("cycle", "i"), ("time", "f"), ("phase", "f"), ("strain", "f"),
        ("shear_rate", "f"), ("sigma_xy", "f"), ("sigma_linear", "f"),
    ],
    "creep": [
        ("t", "f"), ("strain", "f"), ("compliance", "f"), ("sigma_xy", "f"),
        ("shear_rate", "f"), ("phase", "s"),
    ],
    "creep_summary": [
        ("sigma0", "f"), ("strain_creep", "f"), ("compliance", "f"),
        ("compliance_late", "f"), ("creep_rate", "f"), ("creep_rate_err", "f"),
        ("viscosity", "f"), ("viscosity_err", "f"), ("flows", "i"),
        ("strain_end", "f"), ("recovered_strain", "f"),
        ("recovered_fraction", "f"), ("steps", "i"),
    ],
    "startup": [
        ("t", "f"), ("strain", "f"), ("sigma_xy", "f"), ("shear_rate", "f"),
    ],
    "startup_summary": [
        ("rate", "f"), ("sigma_start", "f"), ("modulus", "f"),
        ("peak_stress", "f"), ("peak_strain", "f"), ("steady_stress", "f"),
        ("steady_stress_err", "f"), ("overshoot", "f"), ("steps", "i"),
    ],
    "step_strain": [
        ("t", "f"), ("strain", "f"), ("sigma_xy", "f"), ("modulus", "f"),
    ],
    "step_strain_summary": [
        ("gamma0", "f"), ("sigma_before", "f"), ("G0", "f"), ("G_plateau", "f"),
        ("G_plateau_err", "f"), ("tau", "f"), ("steps", "i"),
    ],
    "reversal": [
        ("t", "f"), ("strain", "f"), ("strain_since_reversal", "f"),
        ("sigma_xy", "f"), ("shear_rate", "f"), ("phase", "s"),
    ],
    "reversal_summary": [
        ("rate", "f"), ("sigma_forward", "f"), ("sigma_forward_err", "f"),
        ("sigma_reverse", "f"), ("sigma_reverse_err", "f"), ("strain_zero", "f"),
        ("strain_recover", "f"), ("strain_startup", "f"),
        ("bauschinger_ratio", "f"), ("steps", "i"),
    ],
}

# Fixed file names of the tables in an output directory.
_DEFAULT_NAME = {
    "timeseries": "timeseries.csv",
    "stress_hist": "stress_hist.csv",
    "orientation": "orientation.csv",
    "relax": "relax.csv",
    "overlap": "overlap.csv",
    "oscillate": "oscillate.csv",
    "lissajous": "lissajous.csv",
    "creep": "creep.csv",
    "creep_summary": "creep_summary.csv",
    "startup": "startup.csv",
    "startup_summary": "startup_summary.csv",
    "step_strain": "step_strain.csv",
    "step_strain_summary": "step_strain_summary.csv",
    "reversal": "reversal.csv",
    "reversal_summary": "reversal_summary.csv",
}

_NUMPY = {"i": np.int64, "u": np.uint64, "f": np.float64}


def _resolve(path, name):
    """PATH, or PATH/NAME when PATH is a directory."""
    path = os.fspath(path)
    if os.path.isdir(path):
        return os.path.join(path, name)
    return path


def _schema_of_header(cols):
    """The schema whose columns start the header COLS (the longest match)."""
    best, nbest = None, 0
    for kind, sch in SCHEMAS.items():
        names = [c for c, _ in sch]
        if kind == "model_ratecurve":
            ok = cols[:4] == names[:4] and set(names[4:]) <= set(cols)
        else:
            ok = cols[: len(names)] == names
        if ok and len(names) > nbest:
            best, nbest = kind, len(names)
    return best


def _coerce(df, path, kind, schema):
    """Give the columns of SCHEMA their dtypes; name the file and column on failure."""
    for col, t in schema:
        if t == "s":
            df[col] = df[col].astype(str)
            continue
        s = df[col]
        if t == "f":
            if s.dtype != np.float64:
                s = pd.to_numeric(s, errors="coerce")
                bad = s.isna() & df[col].notna()
                if bad.any():
                    row = int(np.flatnonzero(bad.to_numpy())[0])
                    raise ValueError(
                        f"{path}: column '{col}' of a {kind} table: "
                        f"'{df[col].iloc[row]}' on line {row + 2} is not a number")
            df[col] = s.astype(np.float64)
        else:
            if s.isna().any():
                row = int(np.flatnonzero(s.isna().to_numpy())[0])
                raise ValueError(f"{path}: column '{col}' of a {kind} table: "
                                 f"empty or nan on line {row + 2}, an integer is expected")
            try:
                df[col] = s.astype(_NUMPY[t])
            except (ValueError, TypeError, OverflowError) as e:
                raise ValueError(f"{path}: column '{col}' of a {kind} table: "
                                 f"not an integer ({e})") from None
    return df


def read_table(path, kind=None):
    """Read a CSV table of vmrheo by column name.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    kind : str, optional
        One of :data:`SCHEMAS` (``"timeseries"``, ``"points"`` for
        flowcurve.csv and sweep.csv, ``"stress_hist"``, ``"orientation"``,
        ``"relax"``, ``"overlap"``, ``"cells"``, ``"model_flowcurve"``,
        ``"model_ratecurve"``, ``"model_dst"``, ``"model_phase"``,
        ``"model_boundaries"``, ``"fit_hb"``, ``"fit_pstar"``, ``"fit_fstar"``,
        ``"fit_tau"``, ``"classes"``, and the rheometer's ``"oscillate"``,
        ``"lissajous"``, ``"creep"``, ``"creep_summary"``, ``"startup"``,
        ``"startup_summary"``, ``"step_strain"``, ``"step_strain_summary"``,
        ``"reversal"``, ``"reversal_summary"``).  None: recognised from the header, and
        a header that matches no kind is read as plain CSV.

    Returns
    -------
    pandas.DataFrame
        One row per line, numbers parsed exactly (pandas' ``round_trip``
        float parser: every value is the double the text denotes, as strtod
        gives; the default parser may be off by an ulp); the documented
        columns with their dtypes (int64,
        uint64 for seeds, float64 with NaN for ``nan`` or empty cells, str),
        every extra column as pandas reads it.  ``df.attrs["kind"]`` and
        ``df.attrs["path"]`` say what was read.

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        A documented column is missing (the message names it and the file) or
        holds a value of the wrong type.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    # seeds are 64-bit unsigned: read that column as text, convert below
    df = pd.read_csv(path, dtype={"seed": str, "control": str, "direction": str,
                                  "reason": str, "class": str, "kind": str},
                     keep_default_na=False, na_values=["", "nan", "NaN", "-nan"],
                     float_precision="round_trip")
    cols = list(df.columns)
    if kind is None:
        kind = _schema_of_header(cols)
        if kind is None:
            df.attrs.update(kind=None, path=path)
            return df
    if kind not in SCHEMAS:
        raise ValueError(f"unknown table kind '{kind}' (known: {', '.join(SCHEMAS)})")
    schema = list(SCHEMAS[kind])
    missing = [c for c, _ in schema if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: not a {kind} table: no column "
                         + ", ".join(f"'{c}'" for c in missing))
    if kind == "model_ratecurve":
        for c in cols:
            if re.fullmatch(r"sigma_\d+", c):
                schema.append((c, "f"))
            elif re.fullmatch(r"stable_\d+", c):
                schema.append((c, "i"))
    if kind == "points" and "direction" in df.columns:
        # a sweep writes "-"; keep it as the string it is
        df["direction"] = df["direction"].fillna("-")
    df = _coerce(df, path, kind, schema)
    df.attrs.update(kind=kind, path=path)
    return df


def read_timeseries(path, partial=False):
    """``timeseries.csv`` of a run or of a point (a file or its directory).

    With ``partial=True`` and a directory, read ``timeseries.csv.partial``
    when the final file is missing (a run that is going on or was
    interrupted; its last line may be incomplete and is then left out).
    """
    p = _resolve(path, "timeseries.csv")
    if partial and not os.path.exists(p) and os.path.exists(p + ".partial"):
        return _read_partial(p + ".partial")
    return read_table(p, "timeseries")


def _read_partial(path):
    with open(path, "rb") as f:
        data = f.read()
    if not data.endswith(b"\n"):
        data = data[: data.rfind(b"\n") + 1]
    import io as _io
    tmp = _io.StringIO(data.decode())
    df = pd.read_csv(tmp, float_precision="round_trip")
    names = [c for c, _ in SCHEMAS["timeseries"]]
    missing = [c for c in names if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: not a timeseries table: no column " + ", ".join(missing))
    df = _coerce(df, path, "timeseries", SCHEMAS["timeseries"])
    df.attrs.update(kind="timeseries", path=path)
    return df


def read_flowcurve(path):
    """``flowcurve.csv`` (a file or the flow curve's directory): one row per point."""
    return read_table(_resolve(path, "flowcurve.csv"), "points")


def read_sweep(path):
    """``sweep.csv`` (a file or the sweep's directory): one row per done point.

    A sweep over ``sweep.key`` has one more column, named by the key (e.g.
    ``active.v0``), kept as float.
    """
    return read_table(_resolve(path, "sweep.csv"), "points")


def read_points(path):
    """Any points table (flowcurve.csv, sweep.csv, or a directory holding one)."""
    p = os.fspath(path)
    if os.path.isdir(p):
        for name in ("flowcurve.csv", "sweep.csv"):
            if os.path.exists(os.path.join(p, name)):
                return read_table(os.path.join(p, name), "points")
        raise FileNotFoundError(f"{p}: no flowcurve.csv or sweep.csv")
    return read_table(p, "points")


def _read_json(path):
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    with open(path, encoding="utf-8") as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not valid JSON: {e}") from None


def read_run(path):
    """``run.json`` (or ``prepare.json``) as a dict; a run directory is accepted.

    ``seed`` stays a string (64-bit).  See docs/formats.md, "run.json".
    """
    p = os.fspath(path)
    if os.path.isdir(p):
        for name in ("run.json", "prepare.json"):
            if os.path.exists(os.path.join(p, name)):
                return _read_json(os.path.join(p, name))
        raise FileNotFoundError(f"{p}: no run.json or prepare.json")
    return _read_json(p)


def read_result(path):
    """``result.json`` of one point (the file or the point directory) as a dict."""
    return _read_json(_resolve(path, "result.json"))


def read_manifest(path):
    """``manifest.json`` of a sweep or ``flowcurve.json`` of a flow curve, as a dict.

    A directory is accepted (either file name).  The points are under
    ``"points"``; :func:`manifest_points` makes a table of them.
    """
    p = os.fspath(path)
    if os.path.isdir(p):
        for name in ("manifest.json", "flowcurve.json"):
            if os.path.exists(os.path.join(p, name)):
                return _read_json(os.path.join(p, name))
        raise FileNotFoundError(f"{p}: no manifest.json or flowcurve.json")
    return _read_json(p)


def manifest_points(manifest):
    """The points of a manifest (a dict from :func:`read_manifest`, or a path) as a DataFrame.

    Columns as in the file (``index``, ``dir``, ``state`` and the point's
    parameters: ``p0``, ``T``, ``seed``, ``value`` for a sweep, ``direction``,
    ``value`` for a flow curve, the ``sweep.key`` value under its name).
    """
    if not isinstance(manifest, dict):
        manifest = read_manifest(manifest)
    df = pd.DataFrame(manifest.get("points", []))
    if "seed" in df.columns:
        df["seed"] = df["seed"].astype(str).astype(np.uint64)
    return df


def read_point_results(path):
    """Every point of a flow curve or sweep directory from its ``result.json``.

    Unlike ``flowcurve.csv``/``sweep.csv`` this includes the points of an
    unfinished run: one row per manifest point, its ``index``, ``dir`` and
    ``state``, then the fields of its ``result.json`` (NaN where the point has
    none yet; ``checks`` and the like included).
    """
    base = os.fspath(path)
    m = read_manifest(base)
    rows = []
    for pt in m.get("points", []):
        row = {"index": pt.get("index"), "dir": pt.get("dir"), "state": pt.get("state")}
        rp = os.path.join(base, pt.get("dir", ""), "result.json")
        if os.path.exists(rp):
            for k, v in _read_json(rp).items():
                row.setdefault(k, v)
        rows.append(row)
    df = pd.DataFrame(rows)
    if "seed" in df.columns:
        df["seed"] = pd.array([np.uint64(int(s)) if isinstance(s, str) else pd.NA
                               for s in df["seed"]], dtype="UInt64")
    return df


def read_point_timeseries(path, partial=False):
    """The time series of every point of a flow-curve or sweep directory, in one long table.

    One block of rows per manifest point that has a ``timeseries.csv`` (with
    ``partial=True`` also a running point's ``timeseries.csv.partial``),
    prefixed by the point's manifest columns (``index``, ``p0``, ``T``,
    ``seed``, ``value`` for a sweep, ``direction``, ``value`` for a flow
    curve; not ``dir`` or ``state``), then the columns of timeseries.csv.
    """
    base = os.fspath(path)
    pts = manifest_points(base)
    parts = []
    for _, pt in pts.iterrows():
        d = os.path.join(base, pt["dir"])
        f = os.path.join(d, "timeseries.csv")
        if not (os.path.exists(f) or (partial and os.path.exists(f + ".partial"))):
            continue
        ts = read_timeseries(d, partial=partial)
        for k in reversed([c for c in pts.columns if c not in ("dir", "state")]):
            ts.insert(0, k, pt[k])
        parts.append(ts)
    if not parts:
        raise FileNotFoundError(f"{base}: no point has a time series yet")
    df = pd.concat(parts, ignore_index=True)
    if "seed" in df.columns:
        df["seed"] = df["seed"].astype(np.uint64)
    df.attrs.update(kind="point_timeseries", path=base)
    return df


def read_stress_hist(path):
    """``stress_hist.csv`` (a file or the run/point directory): P(sigma_i)."""
    return read_table(_resolve(path, "stress_hist.csv"), "stress_hist")


def read_orientation(path):
    """``orientation.csv`` (a file or the run/point directory): major-axis angles (degrees)."""
    return read_table(_resolve(path, "orientation.csv"), "orientation")


def read_relax(path):
    """``relax.csv`` of ``vmrheo relax`` (a file or its directory)."""
    return read_table(_resolve(path, "relax.csv"), "relax")


def read_overlap(path):
    """``overlap.csv`` of ``vmrheo relax`` (long format: one row per p0 and lag)."""
    return read_table(_resolve(path, "overlap.csv"), "overlap")


def read_cells(path):
    """The per-cell CSV of ``vmrheo export --cells`` (``cell`` then one column per field)."""
    return read_table(path, "cells")


def read_model_flowcurve(path):
    """CSV of ``vmrheo model flowcurve``: ``sigma,gdot,eta,f,dlog_gdot_dlog_sigma,p0,T``."""
    return read_table(path, "model_flowcurve")


def read_model_ratecurve(path):
    """CSV of ``vmrheo model ratecurve``: ``gdot,sigma_up,sigma_down,n_sol,sigma_K,stable_K...,p0,T``."""
    return read_table(path, "model_ratecurve")


def read_model_dst(path):
    """CSV of ``vmrheo model dst``: the DST region and the jumps, one row per p0."""
    return read_table(path, "model_dst")


def read_model_phase(path, boundaries=False):
    """CSV of ``vmrheo model phase``: ``T,p0,G_max,class`` on the (T, p0) grid.

    With ``boundaries=True`` returns ``(phase, boundaries)``, the second being
    ``OUT_boundaries.csv`` next to it (:func:`read_model_boundaries`).
    """
    df = read_table(path, "model_phase")
    if not boundaries:
        return df
    p = os.fspath(path)
    b = (p[:-4] if p.endswith(".csv") else p) + "_boundaries.csv"
    return df, read_model_boundaries(b)


def read_model_boundaries(path):
    """``OUT_boundaries.csv`` of ``vmrheo model phase``: ``T,p0_dst_cst,p0_cst_newtonian,Tc``."""
    return read_table(path, "model_boundaries")


def read_fit_hb(path):
    """``OUT_hb.csv`` of ``vmrheo fit hb``: the Herschel-Bulkley constants per (p0, T)."""
    return read_table(path, "fit_hb")


def read_fit_pstar(path):
    """``OUT_pstar.csv`` of ``vmrheo fit hb``: C and p0* per temperature."""
    return read_table(path, "fit_pstar")


def read_fit_fstar(path):
    """``OUT_fstar.csv`` of ``vmrheo fit fstar``: sigma* per (p0, T)."""
    return read_table(path, "fit_fstar")


def read_fit_tau(path):
    """``OUT_tau.csv`` of ``vmrheo fit tau``: tau and gdot_c per (p0, T)."""
    return read_table(path, "fit_tau")


def read_classes(path):
    """The table of ``vmrheo fit classify`` (default ``classes.csv``)."""
    return read_table(path, "classes")


def read_oscillate(path):
    """``oscillate.csv`` of ``vmrheo oscillate`` (a file or its directory): one row per point.

    Columns ``point``, ``control`` ('strain' or 'stress'), ``amplitude``,
    ``gamma0``, ``omega``, the moduli ``G_storage``, ``G_loss``, ``G_star``,
    ``tan_delta``, ``delta``, the nonlinearity ``I3_I1``, ``I5_I1`` (each
    with its ``_err``), ``sigma_amp``, ``gamma_amp``, ``sigma_mean``,
    ``cycles``, ``p0``, ``T``, ``seed``, ``steps``, ``t1_events``
    (docs/protocols.md, "Oscillatory shear").
    """
    return read_table(_resolve(path, "oscillate.csv"), "oscillate")


def read_lissajous(path):
    """``lissajous.csv`` of one oscillation point (the file or ``points/pNNN``).

    The kept cycles: ``cycle``, ``time``, ``phase`` (omega t modulo 2 pi),
    ``strain``, ``shear_rate``, ``sigma_xy`` and ``sigma_linear`` (the
    first-harmonic stress).
    """
    return read_table(_resolve(path, "lissajous.csv"), "lissajous")


def read_creep(path):
    """``creep.csv`` of one creep test (the file or ``points/pNNN``): t, strain, compliance, sigma_xy, shear_rate, phase."""
    return read_table(_resolve(path, "creep.csv"), "creep")


def read_creep_summary(path):
    """``creep_summary.csv`` of ``vmrheo creep`` (a file or its directory): one row per stress."""
    return read_table(_resolve(path, "creep_summary.csv"), "creep_summary")


def read_startup(path):
    """``startup.csv`` of one start-up (the file or ``points/pNNN``): t, strain, sigma_xy, shear_rate."""
    return read_table(_resolve(path, "startup.csv"), "startup")


def read_startup_summary(path):
    """``startup_summary.csv`` of ``vmrheo startup`` (a file or its directory): one row per rate."""
    return read_table(_resolve(path, "startup_summary.csv"), "startup_summary")


def read_step_strain(path):
    """``step_strain.csv`` (the file or ``points/p000``): t, strain, sigma_xy, modulus (G(t))."""
    return read_table(_resolve(path, "step_strain.csv"), "step_strain")


def read_step_strain_summary(path):
    """``step_strain_summary.csv`` of ``vmrheo step-strain`` (a file or its directory)."""
    return read_table(_resolve(path, "step_strain_summary.csv"), "step_strain_summary")


def read_reversal(path):
    """``reversal.csv`` (the file or ``points/p000``): t, strain, strain_since_reversal, sigma_xy, shear_rate, phase."""
    return read_table(_resolve(path, "reversal.csv"), "reversal")


def read_reversal_summary(path):
    """``reversal_summary.csv`` of ``vmrheo reversal`` (a file or its directory)."""
    return read_table(_resolve(path, "reversal_summary.csv"), "reversal_summary")


_RHEO_TESTS = ("oscillate", "creep", "startup", "step_strain", "reversal")


def read_rheometer(path, test=None):
    """The tables of a rheometer test's directory: ``(summary, [series per point])``.

    Parameters
    ----------
    path : str or os.PathLike
        The output directory of ``vmrheo oscillate``, ``creep``, ``startup``,
        ``step-strain`` or ``reversal``.
    test : {'oscillate', 'creep', 'startup', 'step_strain', 'reversal'}, optional
        Default: the one whose summary table the directory holds.

    Returns
    -------
    tuple (pandas.DataFrame, list of pandas.DataFrame)
        The summary (``oscillate.csv`` or ``<test>_summary.csv``) and, in
        point order, each point's series (``points/pNNN/lissajous.csv`` or
        ``points/pNNN/<test>.csv``).
    """
    base = os.fspath(path)
    if test is None:
        for t in _RHEO_TESTS:
            name = "oscillate.csv" if t == "oscillate" else t + "_summary.csv"
            if os.path.exists(os.path.join(base, name)):
                test = t
                break
        else:
            raise FileNotFoundError(f"{base}: no oscillate.csv or <test>_summary.csv")
    if test not in _RHEO_TESTS:
        raise ValueError(f"test: '{test}' is not one of {', '.join(_RHEO_TESTS)}")
    if test == "oscillate":
        summary = read_oscillate(base)
        kind = "lissajous"
    else:
        summary = read_table(os.path.join(base, test + "_summary.csv"), test + "_summary")
        kind = test
    series = [read_table(os.path.join(base, "points", "p%03d" % i, _DEFAULT_NAME[kind]), kind)
              for i in range(len(summary))]
    return summary, series


def _ini_value(v):
    v = v.strip()
    if v == "none":
        return None
    try:
        if re.fullmatch(r"[+-]?\d+", v):
            return int(v)
        return float(v)
    except ValueError:
        return v


def read_params(path):
    """A parameter file of ``vmrheo model params`` / ``vmrheo fit`` (INI) as a dict.

    Returns ``{"model": {...}, "fit": {...}}`` (the sections present), values
    as numbers, ``None`` for ``none``, other text as str.  Keys keep their
    case (``A``, ``p0m``, ``sigma_star_err``).  A configuration file of the
    simulation reads the same way (``{"tissue": {"N": 100, ...}, ...}``).
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    cp = configparser.ConfigParser(interpolation=None, comment_prefixes=("#", ";"),
                                   inline_comment_prefixes=None, strict=True)
    cp.optionxform = str
    with open(path, encoding="utf-8") as f:
        try:
            cp.read_file(f)
        except configparser.Error as e:
            raise ValueError(f"{path}: {e}") from None
    return {s: {k: _ini_value(v) for k, v in cp.items(s)} for s in cp.sections()}


# ---------------------------------------------------------------------------
# HDF5 trajectories (docs/pictures.md, "HDF5 trajectory")

_FRAME_ATTRS = ("step", "t1_count", "time", "strain", "shear_rate")


class Frame:
    """One frame of an HDF5 trajectory (``vmrheo export --h5``, ``observe.trajectory_every``).

    Attributes
    ----------
    step, t1_count : int
        Clock and T1 count of the frame.
    time, strain, shear_rate : float
    box : dict
        ``{"Lx": ..., "Ly": ..., "offset": ...}`` (Lees-Edwards offset).
    positions : ndarray, float64 (n_vertices, 2)
        Vertex positions as the simulation stores them (wrapped into the box).
    cell_offsets : ndarray, int32 (N + 1,)
        Cell c owns entries ``cell_offsets[c]:cell_offsets[c + 1]`` of
        ``cell_vertices`` and of the polygon corners.
    cell_vertices : ndarray, int32
        Vertex ids of each cell, counter-clockwise.
    polygon_x, polygon_y : ndarray, float64
        The cells' unwrapped corners (cells whole across the Lees-Edwards
        boundary), same offsets.
    species : ndarray, int32 (N,)
    fields : dict of str -> ndarray float64 (N,)
        The per-cell fields stored with the frame (``cells/<name>``).
    attrs : dict
        The file's root attributes (``N``, ``n_vertices``, ``p0``, ``T``,
        ``dt``, ``seed``, ``creator``, ...).
    path : str, index : int
        Where the frame came from.
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    @property
    def n_cells(self):
        """Number of cells N."""
        return len(self.cell_offsets) - 1

    @property
    def n_vertices(self):
        """Number of vertices."""
        return len(self.positions)

    def cells(self):
        """Vertex ids of each cell: a list of N int arrays (counter-clockwise)."""
        o = self.cell_offsets
        return [self.cell_vertices[o[c]:o[c + 1]] for c in range(self.n_cells)]

    def cell_polygons(self):
        """The cells' polygons, whole across the boundary: a list of N (k, 2) float arrays.

        The same form as ``Simulation.cell_polygons()``.
        """
        o = self.cell_offsets
        xy = np.column_stack([self.polygon_x, self.polygon_y])
        return [xy[o[c]:o[c + 1]] for c in range(self.n_cells)]

    def cell_table(self):
        """The per-cell fields as a DataFrame (index: cell id), with ``species``.

        As ``Simulation.cell_table()``: ``perimeter_class``, ``stress_class``
        and ``species`` as int64, the other fields float64.
        """
        d = {"cell": np.arange(self.n_cells)}
        d.update(self.fields)
        if "species" not in d:
            d["species"] = self.species
        df = pd.DataFrame(d).set_index("cell")
        for c in ("perimeter_class", "stress_class", "species"):
            if c in df.columns:
                df[c] = df[c].astype(np.int64)
        return df

    def __repr__(self):
        return (f"<vmrheo.io.Frame step={self.step} strain={self.strain:.6g} "
                f"N={self.n_cells} fields={sorted(self.fields)}>")


def _h5py():
    try:
        import h5py
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("reading HDF5 trajectories needs h5py "
                          "(Debian: apt-get install python3-h5py)") from e
    return h5py


def _check_traj(f, path):
    fmt = f.attrs.get("format")
    if isinstance(fmt, bytes):
        fmt = fmt.decode()
    if fmt != "vmrheo-trajectory":
        raise ValueError(f"{path}: not a vmrheo trajectory (format attribute {fmt!r})")
    ver = int(f.attrs.get("version", -1))
    if ver != 1:
        raise ValueError(f"{path}: trajectory format version {ver}, this reader knows 1")


def _attrs(obj):
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def trajectory_info(path):
    """The root attributes of a trajectory file as a dict (``N``, ``n_frames``, ``p0``, ...)."""
    h5py = _h5py()
    path = os.fspath(path)
    with h5py.File(path, "r") as f:
        _check_traj(f, path)
        info = _attrs(f)
        info["frames"] = sorted(f["frames"].keys()) if "frames" in f else []
    return info


def _frame_from_group(g, root, path, index, fields):
    a = _attrs(g)
    box = np.asarray(g["box"][:], dtype=np.float64)
    names = sorted(g["cells"].keys()) if "cells" in g else []
    if fields is not None:
        unknown = [n for n in fields if n not in names]
        if unknown:
            raise KeyError(f"{path}: frame {index} has no field "
                           + ", ".join(f"'{n}'" for n in unknown)
                           + f" (it has: {', '.join(names) or 'none'})")
        names = list(fields)
    return Frame(
        step=int(a.get("step", 0)), t1_count=int(a.get("t1_count", 0)),
        time=float(a.get("time", math.nan)), strain=float(a.get("strain", math.nan)),
        shear_rate=float(a.get("shear_rate", math.nan)),
        box={"Lx": float(box[0]), "Ly": float(box[1]), "offset": float(box[2])},
        positions=np.column_stack([g["x"][:], g["y"][:]]).astype(np.float64),
        cell_offsets=np.asarray(g["cell_offsets"][:], dtype=np.int32),
        cell_vertices=np.asarray(g["cell_vertices"][:], dtype=np.int32),
        polygon_x=np.asarray(g["polygon_x"][:], dtype=np.float64),
        polygon_y=np.asarray(g["polygon_y"][:], dtype=np.float64),
        species=np.asarray(g["species"][:], dtype=np.int32),
        fields={n: np.asarray(g["cells"][n][:], dtype=np.float64) for n in names},
        attrs=root, path=path, index=index)


def read_frame(path, index=0, fields=None):
    """One frame of an HDF5 trajectory file.

    Parameters
    ----------
    path : str
        An ``.h5`` file in the vmrheo trajectory layout (``vmrheo export
        --h5``, ``trajectory/frame_STEP.h5`` of a run, or a file of
        ``vmr_traj_append``).
    index : int
        Frame number in the file (negative counts from the end).
    fields : list of str, optional
        Only these cell fields (KeyError naming a missing one); default all.

    Returns
    -------
    Frame
    """
    h5py = _h5py()
    path = os.fspath(path)
    with h5py.File(path, "r") as f:
        _check_traj(f, path)
        keys = sorted(f["frames"].keys())
        if not keys:
            raise IndexError(f"{path}: no frames")
        try:
            key = keys[index]
        except IndexError:
            raise IndexError(f"{path}: frame {index} out of range ({len(keys)} frames)") from None
        return _frame_from_group(f["frames"][key], _attrs(f), path, int(key), fields)


def trajectory_files(path):
    """The ``frame_STEP.h5`` files of a ``trajectory/`` directory (or of a run directory), by step."""
    p = os.fspath(path)
    if os.path.isdir(os.path.join(p, "trajectory")):
        p = os.path.join(p, "trajectory")
    files = glob.glob(os.path.join(glob.escape(p), "frame_*.h5"))

    def step(f):
        m = re.search(r"frame_(\d+)\.h5$", f)
        return int(m.group(1)) if m else -1
    return sorted(files, key=step)


def read_trajectory(path, fields=None):
    """Every frame of a trajectory, in order, as a list of :class:`Frame`.

    ``path`` is one ``.h5`` file (all its frames), a ``trajectory/``
    directory of ``frame_STEP.h5`` files, or a run directory holding one.
    ``*.partial`` files (a frame being written) are not read.
    """
    h5py = _h5py()
    p = os.fspath(path)
    files = trajectory_files(p) if os.path.isdir(p) else [p]
    if os.path.isdir(p) and not files:
        raise FileNotFoundError(f"{p}: no trajectory frames (frame_*.h5)")
    frames = []
    for fn in files:
        with h5py.File(fn, "r") as f:
            _check_traj(f, fn)
            root = _attrs(f)
            for key in sorted(f["frames"].keys()):
                frames.append(_frame_from_group(f["frames"][key], root, fn, int(key), fields))
    return frames


# ---------------------------------------------------------------------------
# State files: the library reads them (one implementation of the format).

def read_state(path):
    """A state file (``prepared.state``, ``final.state``, a checkpoint) as a ``vmrheo.Simulation``.

    The core extension loads it (``vmrheo.Simulation.load``) with the
    library's checks (magic, version, size, CRC-32, topology); a bad file
    raises the library's error.  This module does not parse state files.
    """
    try:
        from . import _core  # noqa: F401
        from . import Simulation
    except ImportError as e:
        raise ImportError("read_state needs the compiled extension vmrheo._core "
                          "(build it: make python)") from e
    return Simulation.load(os.fspath(path))
