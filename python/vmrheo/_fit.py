"""vmrheo.fit: every fit of the model's constants (fit.h's vmr_fit_all_run)."""
import math
import os
import tempfile

from . import _core

__all__ = ["fit"]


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
        One row per model constant: value and error (NaN: not fitted), and
        ``attrs['steps']``: dict step -> (status, detail) of the liquid, hb,
        fstar and tau steps (status 0: fitted, -1: not run).
    """
    import pandas as pd

    items = data if isinstance(data, (list, tuple)) else [data]
    files, tmp = [], []
    try:
        for it in items:
            if isinstance(it, pd.DataFrame):
                fd, path = tempfile.mkstemp(suffix=".csv", prefix="vmrheo-fit-")
                os.close(fd)
                it.to_csv(path, index=False)
                tmp.append(path)
            else:
                path = os.fspath(it)
            files.append((path, math.nan if p0 is None else float(p0), math.nan if T is None else float(T)))
        rx = None
        if relax is not None:
            rx = {k: list(map(float, relax[k])) for k in ("p0", "T", "tau", "tau_err")}
        par, err, steps = _core.fit_all(files, rx)
    finally:
        for t in tmp:
            os.unlink(t)
    df = pd.DataFrame({"value": pd.Series(par), "error": pd.Series(err)})
    df.index.name = "key"
    df.attrs["steps"] = steps
    return df
