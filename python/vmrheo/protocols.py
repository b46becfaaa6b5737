"""The protocols of the CLI as functions returning pandas DataFrames.

Each runs the library's protocol (point.h, flowcurve.h, relax.h) in a
directory (``out``; default a new temporary directory, removed afterwards
unless ``keep=True``) and returns the table the CLI writes, read back with
pandas: same columns, same numbers.
"""
import contextlib
import os
import shutil
import tempfile

from . import _core

__all__ = ["steady_point", "flow_curve", "relax"]


@contextlib.contextmanager
def _workdir(out, keep):
    if out is not None:
        os.makedirs(out, exist_ok=True)
        yield os.fspath(out)
        return
    d = tempfile.mkdtemp(prefix="vmrheo-")
    try:
        yield d
    finally:
        if not keep:
            shutil.rmtree(d, ignore_errors=True)


def _read(path):
    import pandas as pd

    return pd.read_csv(path)


def steady_point(params, control="rate", value=None, *, start=None, out=None, keep=False, **options):
    """One steady-state point at a fixed shear rate or stress (``vmr_point_run``).

    Parameters
    ----------
    params : Params or dict
        The parameters; the ``[flowcurve]``, ``[run]`` and ``[prepare]`` keys
        of ``Params.from_ini`` apply as defaults of the options.
    control : {'rate', 'stress'}
    value : float
        The imposed shear rate or shear stress.
    start : Simulation, optional
        Start from a copy of this state (default: prepared from params as
        ``vmrheo flowcurve`` prepares).
    out : path, optional
        Directory of the point (``out/point``: its time series, checkpoints,
        ``result.json``) and of ``out/points.csv``.
    **options
        ``point_strain`` (3), ``point_steps`` (0), ``transient_strain`` (1),
        ``min_blocks`` (8), ``drift_threshold`` (3), ``output_every`` (100),
        ``checkpoint_every``, ``checkpoint_wall``, ``check_every`` and the
        preparation options of :meth:`Simulation.prepare`.

    Returns
    -------
    pandas.DataFrame
        One row with the columns of flowcurve.csv.
    """
    if value is None:
        raise ValueError("steady_point: give value (the imposed rate or stress)")
    with _workdir(out, keep) as d:
        return _read(_core.steady_point(params, d, control, float(value), start, **options))


def flow_curve(params, values=None, control="rate", *, start=None, out=None, keep=False, **options):
    """A flow curve (``vmr_flowcurve_run``), as ``vmrheo flowcurve``.

    Parameters
    ----------
    params : Params or dict
    values : sequence of float, optional
        The control values; default ``points`` values log-spaced from ``min``
        to ``max`` (1e-4, 1e-1, 7).
    control : {'rate', 'stress'}
    start : Simulation, optional
        The start state (default: prepared from params).
    out : path, optional
        The flow curve's directory (``prepared.state``, ``points/p000`` ...,
        ``flowcurve.csv``); running again over it continues an interrupted
        curve, as the CLI does.
    **options
        ``ramp`` ('up', 'down', 'updown'), ``start_rule`` ('previous',
        'prepared'), ``min``, ``max``, ``points`` and the options of
        :func:`steady_point`.

    Returns
    -------
    pandas.DataFrame
        flowcurve.csv.
    """
    with _workdir(out, keep) as d:
        return _read(_core.flow_curve(params, d, control, values, start, **options))


def relax(params, p0=None, runs=4, *, out=None, keep=False, table="relax", **options):
    """Relaxation of unsheared tissues (``vmr_relax_table_run``), as ``vmrheo relax``.

    Parameters
    ----------
    params : Params or dict
    p0 : sequence of float, optional
        Shape indices (default: ``tissue.p0``).
    runs : int
        Independent tissues per p0 (seeds tissue.seed, tissue.seed + 1, ...).
    table : {'relax', 'overlap', 'both'}
        Which table to return: relax.csv (tau per p0), overlap.csv (Q(t) and
        the MSD per p0 and lag) or both as a tuple (relax, overlap).
    **options
        ``time`` (1000), ``equilibrate`` (100), ``sample_every`` (10),
        ``samples`` (20000), ``cutoff`` (0.3), ``centre`` ('vertices',
        'centroid'), ``lags`` (40), ``origins`` (64), ``tau_level`` (1/3) and
        the preparation options of :meth:`Simulation.prepare`.

    Returns
    -------
    pandas.DataFrame or tuple of DataFrame
    """
    if table not in ("relax", "overlap", "both"):
        raise ValueError("table: %r is not one of relax, overlap, both" % (table,))
    with _workdir(out, keep) as d:
        ov, rx = _core.relax(params, d, p0, int(runs), **options)
        if table == "relax":
            return _read(rx)
        if table == "overlap":
            return _read(ov)
        return _read(rx), _read(ov)
