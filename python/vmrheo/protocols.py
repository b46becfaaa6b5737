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

__all__ = ["steady_point", "flow_curve", "relax", "sweep"]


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
    # the readers of vmrheo.io: by column name, exact floats (pandas' default
    # parser is an ulp off for about a quarter of them), the tables' dtypes
    from . import io

    return io.read_table(path)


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


def _program(params, key):
    prog = getattr(params, "program", None)
    return prog.get(key) if prog else None


def flow_curve(params, values=None, control=None, *, start=None, out=None, keep=False, **options):
    """A flow curve (``vmr_flowcurve_run``), as ``vmrheo flowcurve``.

    Parameters
    ----------
    params : Params or dict
    values : sequence of float, optional
        The control values; default ``flowcurve.values`` of a
        ``Params.from_ini`` file, else ``points`` values log-spaced from
        ``min`` to ``max`` (1e-4, 1e-1, 7).
    control : {'rate', 'stress'}, optional
        Default ``flowcurve.control`` of the INI file, else 'rate'.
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
    if values is None:
        v = _program(params, "flowcurve.values")
        if v is not None and v.strip():
            values = [float(x) for x in v.split(",")]
    for k in ("min", "max", "points", "ramp", "start"):
        v = _program(params, "flowcurve." + k)
        opt = "start_rule" if k == "start" else k
        if v is not None and opt not in options:
            options[opt] = v if k in ("ramp", "start") else (int(v) if k == "points" else float(v))
    if control is None:
        control = _program(params, "flowcurve.control") or "rate"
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


def _sweep_one(args):
    params, d, index, p0, T, seed, value, control, options = args
    _core.sweep_point(params, d, index, p0, T, seed, value, control, **options)
    return index


def _list_of(v, default):
    if v is None:
        return [default]
    if isinstance(v, str):
        return [float(x) for x in v.split(",") if x.strip()] or [default]
    try:
        return list(v)
    except TypeError:
        return [v]


def sweep(params, values=None, p0=None, T=None, seeds=None, control=None, *, workers=None, out=None, keep=False,
          **options):
    """Steady points over a Cartesian product (p0, T, seed, value) on a process pool.

    The points of ``vmrheo sweep`` (``vmr_sweep_point_run``): point k of the
    product (p0 outermost, then T, seed, value: the CLI's order) runs in
    ``out/points/pt%04d`` on its own noise stream, from a tissue prepared
    once per (p0, seed) (``out/prepared``) and shared by its points; the
    table is ``sweep.csv``. Running again over the same ``out`` runs only
    the points without a result (an interrupted sweep continues).

    Parameters
    ----------
    params : Params or dict
        Every parameter but the swept ones; ``[sweep]``, ``[flowcurve]``,
        ``[run]`` and ``[prepare]`` keys of ``Params.from_ini`` apply.
    values : sequence of float, optional
        Control values (default ``sweep.values``, else those of the flow curve).
    p0, T, seeds : sequence, optional
        Default ``sweep.p0`` / ``sweep.T`` / ``sweep.seeds``, else the parameters' value.
    control : {'rate', 'stress'}, optional
    workers : int, optional
        Worker processes (default ``sweep.workers``, else one per usable
        CPU; 1 runs in this process).
    **options
        Those of :func:`steady_point`.

    Returns
    -------
    pandas.DataFrame
        sweep.csv: one row per point, the columns of flowcurve.csv.
    """
    import concurrent.futures as cf

    prog = getattr(params, "program", None) or {}
    par = params if isinstance(params, _core.Params) else _core.Params(params)
    p0s = _list_of(p0 if p0 is not None else prog.get("sweep.p0") or None, par["tissue.p0"])
    Ts = _list_of(T if T is not None else prog.get("sweep.T") or None, par["dynamics.T"])
    sds = [int(float(s)) for s in _list_of(seeds if seeds is not None else prog.get("sweep.seeds") or None,
                                           par["tissue.seed"])]
    if control is None:
        control = prog.get("flowcurve.control") or "rate"
    if values is None:
        v = prog.get("sweep.values") or prog.get("flowcurve.values")
        values = [float(x) for x in v.split(",")] if v and v.strip() else None
    if values is None:
        raise ValueError("sweep: give values (the control values)")
    vals = [float(v) for v in values]
    if workers is None:
        w = prog.get("sweep.workers")
        workers = int(w) if w and int(w) > 0 else len(os.sched_getaffinity(0))
    pts = []
    k = 0
    for a in p0s:
        for b in Ts:
            for s in sds:
                for v in vals:
                    pts.append((k, float(a), float(b), s, v))
                    k += 1
    with _workdir(out, keep) as d:
        os.makedirs(os.path.join(d, "prepared"), exist_ok=True)
        todo = [(par, d, i, a, b, s, v, control, options) for (i, a, b, s, v) in pts
                if not os.path.exists(os.path.join(d, "points", "pt%04d" % i, "result.json"))]
        if workers <= 1 or len(todo) <= 1:
            for t in todo:
                _sweep_one(t)
        else:
            # the first point of each shared tissue first, so that no two
            # workers prepare the same tissue
            firsts, rest, seen = [], [], set()
            for t in todo:
                key = (t[3], t[5])
                (rest if key in seen else firsts).append(t)
                seen.add(key)
            with cf.ProcessPoolExecutor(max_workers=workers) as ex:
                for batch in (firsts, rest):
                    for f in [ex.submit(_sweep_one, t) for t in batch]:
                        f.result()
        csv, _done = _core.sweep_merge(d, len(pts))
        return _read(csv)
