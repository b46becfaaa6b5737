"""The constitutive model of DST (model.h, docs/model.md) with parameters as dicts.

Every function takes ``params``: None (the paper's constants) or a dict of
``[model]`` keys (``A``, ``alpha``, ``p0m``, ``C``, ``B``, ``n``, ``c``, ``a``,
``b``, ``pstar``, ``sigma_star``, ``kappa``, ``delta``, ``beta``, ``f_form``;
``model.A`` is accepted too; None unsets pstar / sigma_star). Bad keys or
values raise ValueError naming the key.
"""
import numpy as np

from . import _core

__all__ = ["params", "flow_curve", "rate_curve", "classify", "dst", "phase_diagram", "scalars"]


def params(p=None):
    """The complete, checked parameter set (dict) of p over the defaults."""
    return _core.model_params(p)


def flow_curve(params=None, p0=3.9, T=1e-3, sigma=None):
    """Stress-controlled flow curve at the stresses ``sigma`` (default 200 log-spaced from 1e-4 to 1).

    Returns
    -------
    pandas.DataFrame
        Columns sigma, gdot, eta, f, dlog_gdot_dlog_sigma, log_gdot, p0, T
        (those of ``vmrheo model flowcurve``'s CSV plus log_gdot).
    """
    import pandas as pd

    if sigma is None:
        sigma = np.logspace(-4, 0, 200)
    d = _core.model_flowcurve(params, float(p0), float(T), np.asarray(sigma, dtype=float))
    df = pd.DataFrame(d)
    df["p0"] = float(p0)
    df["T"] = float(T)
    return df


def rate_curve(params=None, p0=3.9, T=1e-3, gdot=None):
    """Rate-controlled prediction at the (increasing) rates ``gdot``.

    Returns
    -------
    pandas.DataFrame
        Columns gdot, sigma_up, sigma_down, n_sol and sigma_K, stable_K per
        solution K = 1 ... (NaN / False where a rate has fewer solutions).
    """
    import pandas as pd

    if gdot is None:
        gdot = np.logspace(-6, 0, 200)
    d = _core.model_ratecurve(params, float(p0), float(T), np.asarray(gdot, dtype=float))
    df = pd.DataFrame({k: d[k] for k in ("gdot", "sigma_up", "sigma_down", "n_sol")})
    for k in range(d["sigma"].shape[1]):
        df["sigma_%d" % (k + 1)] = d["sigma"][:, k]
        df["stable_%d" % (k + 1)] = d["stable"][:, k]
    df.attrs["sigma_turn"] = d["sigma_turn"]
    df.attrs["gdot_turn"] = d["gdot_turn"]
    return df


def classify(params=None, p0=3.9, T=1e-3):
    """Classification of the curve at (p0, T): dict with class ('newtonian', 'cst', 'dst'), G_max, ..."""
    return _core.model_classify(params, float(p0), float(T))


def dst(params=None, p0=3.9, T=1e-3):
    """DST region and the stress jumps at (p0, T) (dict; docs/model.md)."""
    return _core.model_dst(params, float(p0), float(T))


def scalars(params=None, p0=3.9, T=1e-3):
    """p0*(T), the yield stress, sigma* and Tc at (p0, T) (dict)."""
    return _core.model_scalars(params, float(p0), float(T))


def phase_diagram(params=None, T_min=1e-6, T_max=1e-1, nT=200, p0_min=3.75, p0_max=4.1, np0=200):
    """The (T, p0) phase diagram.

    Returns
    -------
    grid : pandas.DataFrame
        One row per (T, p0): T, p0, G_max, class (as ``vmrheo model phase``).
    boundaries : pandas.DataFrame
        One row per T: T, p0_dst_cst, p0_cst_newtonian. ``boundaries.attrs['Tc']`` is Tc.
    """
    import pandas as pd

    d = _core.model_phase(params, T_min, T_max, int(nT), p0_min, p0_max, int(np0))
    T, p0 = d["T"], d["p0"]
    grid = pd.DataFrame({"T": np.repeat(T, len(p0)), "p0": np.tile(p0, len(T)), "G_max": d["G_max"],
                         "class": d["class"]})
    b = pd.DataFrame({"T": T, "p0_dst_cst": d["p0_dst"], "p0_cst_newtonian": d["p0_cst"]})
    b.attrs["Tc"] = d["Tc"]
    return grid, b
