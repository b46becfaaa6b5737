"""vmrheo.fit: every fit of the model's constants (fit.h's vmr_fit_all_run)."""
import math
import os
import tempfile

from . import _core

__all__ = ["fit", "classify_curves"]


def _files(data, p0, T, tmp):
    import pandas as pd

    items = data if isinstance(data, (list, tuple)) else [data]
    files = []
    for it in items:
        if isinstance(it, pd.DataFrame):
            fd, path = tempfile.mkstemp(suffix=".csv", prefix="vmrheo-fit-")
            os.close(fd)
            it.to_csv(path, index=False)
            tmp.append(path)
        else:
            path = os.fspath(it)
        files.append((path, math.nan if p0 is None else float(p0), math.nan if T is None else float(T)))
    return files


def fit(data, relax=None, p0=None, T=None):
    """Fit the constitutive model to measured flow curves (``vmrheo fit all``).

    Parameters
    ----------
    data : path, DataFrame, or list of them
        Flow-curve tables (flowcurve.csv, sweep.csv: columns sigma, gdot and
        optionally sigma_err, gdot_err, control, steady, p0, T). A table
        without p0 / T columns takes the ``p0`` / ``T`` given here.
    relax : DataFrame or dict, optional
        Relaxation times (columns p0, T, tau, tau_err; relax.csv) for the tau step.

    Returns
    -------
    pandas.DataFrame
        One row per model constant (index: the ``[model]`` keys): ``value``
        and ``error`` (NaN: not fitted). ``attrs['steps']``: dict step ->
        (status, detail) of the liquid, hb, fstar and tau steps (status 0:
        fitted, -1: not run, else the vmr_status that skipped it).
        ``attrs['hb_curves']``: DataFrame of the Herschel-Bulkley fit of each
        curve (p0, T, status, npoints, sigma_y, B, n and their errors).
    """
    import pandas as pd

    tmp = []
    try:
        files = _files(data, p0, T, tmp)
        rx = None
        if relax is not None:
            rx = {k: list(map(float, relax[k])) for k in ("p0", "T", "tau", "tau_err")}
        par, err, steps, hb = _core.fit_all(files, rx)
    finally:
        for t in tmp:
            os.unlink(t)
    errors = {k: float(v) if isinstance(v, (int, float)) and k != "f_form" else math.nan for k, v in err.items()}
    df = pd.DataFrame({"value": pd.Series(par, dtype=object), "error": pd.Series(errors, dtype=float)})
    df.index.name = "key"
    df.attrs["steps"] = steps
    df.attrs["hb_curves"] = pd.DataFrame(hb, columns=["p0", "T", "status", "npoints", "sigma_y", "sigma_y_err",
                                                      "B", "B_err", "n", "n_err", "detail"])
    return df


def classify_curves(data, p0=None, T=None):
    """Classify measured flow curves: DST, CST or Newtonian-like per (p0, T) and control (``vmrheo fit classify``).

    Parameters
    ----------
    data : path, DataFrame, or list of them
        As for :func:`fit`.

    Returns
    -------
    pandas.DataFrame
        One row per curve: p0, T, control, status, class, G_max, G_lo,
        G_hi, from, to (the steepest interval), npoints, uncertain, detail.
    """
    import pandas as pd

    tmp = []
    try:
        rows = _core.fit_classify(_files(data, p0, T, tmp))
    finally:
        for t in tmp:
            os.unlink(t)
    return pd.DataFrame(rows, columns=["p0", "T", "control", "status", "class", "G_max", "G_lo", "G_hi", "from",
                                       "to", "npoints", "uncertain", "detail"])
