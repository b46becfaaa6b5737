"""The protocols of the CLI as functions returning pandas DataFrames.

Each runs the library's protocol (point.h, flowcurve.h, relax.h,
oscillate.h, rheometer.h) in a
directory (``out``; default a new temporary directory, removed afterwards
unless ``keep=True``) and returns the table the CLI writes, read back with
pandas: same columns, same numbers.
"""
import contextlib
import os
import shutil
import tempfile

from . import _core

__all__ = ["steady_point", "flow_curve", "relax", "sweep", "oscillate", "creep", "startup", "step_strain", "reversal",
           "hexagonal_shear_modulus"]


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


# ---------------------------------------------------------------------------
# The virtual rheometer: oscillatory shear and the transient tests
# (vmrheo/oscillate.h, vmrheo/rheometer.h; docs/protocols.md). Each runs in
# ``out`` the directory layout of its CLI command and returns the CLI's tables.

_RUN_KEYS = {"output_every": int, "checkpoint_every": int, "checkpoint_wall": float, "check_every": int}

_SECTION_KEYS = {
    "oscillate": {"control": str, "cycles": int, "transient_cycles": int, "samples_per_cycle": int,
                  "harmonics": int},
    "creep": {"time": float, "recovery_time": float, "B": float, "late_fraction": float, "flow_strain": float},
    "startup": {"strain": float, "linear_strain": float, "peak_window": int, "late_fraction": float},
    "step_strain": {"time": float, "late_fraction": float},
    "reversal": {"strain_forward": float, "strain_reverse": float, "late_fraction": float,
                 "recover_fraction": float},
}


def _as_number(text, typ, key):
    if typ is str:
        return text.strip()
    try:
        x = float(text)
    except ValueError:
        raise ValueError("%s: '%s' is not a number" % (key, text)) from None
    if typ is int:
        if x != int(x):
            raise ValueError("%s: '%s' is not an integer" % (key, text))
        return int(x)
    return x


# the keys of each section that are the functions' arguments, not options
_SECTION_VALUES = {"oscillate": ("amplitudes", "frequencies"), "creep": ("stress",), "startup": ("rates",),
                   "step_strain": ("gamma0",), "reversal": ("rate",)}


def _with_program(params, section, options, run_keys=True):
    """options with the [section] and [run] keys of Params.from_ini as defaults."""
    prog = getattr(params, "program", None) or {}
    known = set(_SECTION_KEYS[section]) | set(_SECTION_VALUES[section])
    for k in prog:
        sec, _, name = k.partition(".")
        if sec == section and name not in known:
            raise ValueError("unknown key %s (the keys of [%s]: %s)" % (k, section, ", ".join(sorted(known))))
    keys = [(section, k, t) for k, t in _SECTION_KEYS[section].items()]
    if run_keys:
        keys += [("run", k, t) for k, t in _RUN_KEYS.items()
                 if not (section == "oscillate" and k == "output_every")]
    opts = dict(options)
    for sec, k, t in keys:
        v = prog.get(sec + "." + k)
        if v is not None and v.strip() and k not in opts:
            opts[k] = _as_number(v, t, sec + "." + k)
    return opts


def _program_list(params, key):
    v = _program(params, key)
    if v is None or not v.strip():
        return None
    return [_as_number(x, float, key) for x in v.split(",") if x.strip()]


def _values(v, name):
    import numpy as np

    a = np.atleast_1d(np.asarray(v, dtype=float))
    if a.ndim != 1 or a.size < 1:
        raise ValueError("%s: one number or a sequence of numbers" % name)
    return a


def _params(params):
    return params if isinstance(params, _core.Params) else _core.Params(params)



def _check_table(table, summary="summary"):
    names = (summary, "series", "both")
    if table not in names:
        raise ValueError("table: %r is not one of %s" % (table, ", ".join(names)))


_CALL = "python_call.txt"


def _continuing(d, test, par, values, opts):
    """Whether d holds an earlier call of the same test and configuration.

    A fresh directory: its configuration is recorded (``python_call.txt``)
    and False returned. The same configuration (an interrupted or a finished
    call): True, the run continues from ``prepared.state`` and the tests'
    checkpoints, as the CLI continues. Anything else is refused.
    """
    def norm(v):  # time=50 and time=50.0 are the same option
        return repr(float(v)) if isinstance(v, (int, float)) and not isinstance(v, bool) else repr(v)
    key = "%s\n%s\nvalues = %r\noptions = %r\n" % (test, par.to_ini(), [float(x) for x in values],
                                                    sorted((k, norm(v)) for k, v in opts.items()))
    tag = os.path.join(d, _CALL)
    if not os.path.exists(os.path.join(d, "prepared.state")):
        tmp = tag + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(key)
        os.replace(tmp, tag)
        return False
    old = None
    if os.path.exists(tag):
        with open(tag, encoding="utf-8") as f:
            old = f.read()
    if old != key:
        raise ValueError("%s holds a %s of another configuration (or outputs not written by vmrheo.%s): nothing "
                         "was changed; choose another out" % (d, "test" if old is None else old.split("\n")[0],
                                                               test))
    return True


def _series(d, n, name):
    from . import io

    return [io.read_table(os.path.join(d, "points", "p%03d" % i, name + ".csv"), name) for i in range(n)]


def oscillate(params, amplitudes=None, frequencies=None, *, start=None, out=None, keep=False, table="summary",
              **options):
    """Oscillatory shear: one point, an amplitude or a frequency sweep, as ``vmrheo oscillate``.

    Runs ``vmr_oscillate_sweep``: point i from a copy of the start state on
    the noise stream ``VMR_STREAM_POINT_BASE + i``, in ``out/points/p%03d``
    (timeseries.csv, lissajous.csv, result.json), then writes
    ``out/oscillate.csv`` (``vmr_oscillate_csv``). Strain control:
    gamma(t) = gamma0 sin(omega t); stress control: the stress feedback
    towards sigma0 sin(omega t) (docs/protocols.md, "Oscillatory shear").

    Parameters
    ----------
    params : Params or dict
        The parameters; the ``[oscillate]``, ``[run]`` and ``[prepare]`` keys
        of ``Params.from_ini`` apply as defaults of the options.
    amplitudes : float or sequence of float, optional
        gamma0 (strain control) or sigma0 (stress control) of the points;
        default ``oscillate.amplitudes``, else ``shear.amplitude``.
    frequencies : float or sequence of float, optional
        Angular frequencies omega; default ``oscillate.frequencies``, else
        ``shear.frequency``. A list of amplitudes runs at one frequency and a
        list of frequencies at one amplitude; two lists of the same length
        run the pairs (amplitudes[i], frequencies[i]).
    start : Simulation, optional
        Start from a copy of this state (default: prepared from params as
        the CLI prepares).
    out : path, optional
        The directory (``prepared.state``, ``points/pNNN``, ``oscillate.csv``,
        ``python_call.txt``: the call's configuration); default a temporary
        directory, removed unless ``keep=True``. Calling again with the same
        configuration over the same ``out`` continues an interrupted run
        (the done points are read back, the stopped one resumes from its
        checkpoint) and gives the table of an uninterrupted one, bit for
        bit; a directory of another configuration is refused (ValueError).
    table : {'summary', 'series', 'both'}
        Return oscillate.csv, the list of each point's lissajous.csv, or both
        as a tuple (summary, [series ...]).
    **options
        ``control`` ('strain' or 'stress', default 'strain'), ``cycles`` (8),
        ``transient_cycles`` (2), ``samples_per_cycle`` (64), ``harmonics``
        (7), ``checkpoint_every``, ``checkpoint_wall``, ``check_every`` and
        the preparation options of :meth:`Simulation.prepare`. The steps and
        the output interval are the protocol's (a period's steps /
        samples_per_cycle).

    Returns
    -------
    pandas.DataFrame or list of pandas.DataFrame or tuple
        oscillate.csv: one row per point, the CLI's columns (``point``,
        ``control``, ``amplitude``, ``gamma0``, ``omega``, ``G_storage``,
        ``G_loss`` ... ``t1_events``; :func:`vmrheo.io.read_oscillate`).

    Raises
    ------
    ValueError
        An option out of its range (named), a point the library refuses
        (``vmr_oscillate_check``: too large a strain per step, too few
        samples per cycle for the harmonics ...).
    KeyboardInterrupt
        Ctrl-C: the run stops within about 50 ms, a checkpoint written in
        ``out``; the same call over the same ``out`` continues it.
    """
    _check_table(table)
    par = _params(params)
    opts = _with_program(params, "oscillate", options)
    if amplitudes is None:
        amplitudes = _program_list(params, "oscillate.amplitudes")
    if frequencies is None:
        frequencies = _program_list(params, "oscillate.frequencies")
    a = _values(par["shear.amplitude"] if amplitudes is None else amplitudes, "amplitudes")
    w = _values(par["shear.frequency"] if frequencies is None else frequencies, "frequencies")
    if a.size > 1 and w.size > 1 and a.size != w.size:
        raise ValueError("oscillate: %d amplitudes and %d frequencies: give one list, or two of the same length"
                         % (a.size, w.size))
    n = max(a.size, w.size)
    if a.size == 1:
        a = a.repeat(n)
    if w.size == 1:
        w = w.repeat(n)
    with _workdir(out, keep) as d:
        resume = _continuing(d, "oscillate", par, list(a) + list(w), opts)
        csv = _core.oscillate(par, d, a, w, start, resume, **opts)
        summary = _read(csv) if table != "series" else None
        series = _series(d, n, "lissajous") if table != "summary" else None
        return summary if table == "summary" else series if table == "series" else (summary, series)


def _rheo(test, params, values, start, out, keep, table, options, single):
    _check_table(table)
    par = _params(params)
    opts = _with_program(params, test, options)
    with _workdir(out, keep) as d:
        resume = _continuing(d, test, par, values, opts)
        csv = _core.rheometer(test, par, d, values, start, resume, **opts)
        summary = _read(csv) if table != "series" else None
        series = _series(d, len(values), test) if table != "summary" else None
        if single and series is not None:
            series = series[0]
        return summary if table == "summary" else series if table == "series" else (summary, series)


def creep(params, stress=None, *, start=None, out=None, keep=False, table="summary", **options):
    """Creep and recovery at one or more step stresses, as ``vmrheo creep``.

    For each sigma0 (``vmr_creep_run``, in ``out/points/p%03d`` from the same
    start state): the shear rate set to 0, stress control at sigma0 for
    ``time``, then at sigma = 0 for ``recovery_time`` (docs/protocols.md,
    "Creep and recovery").

    Parameters
    ----------
    params : Params or dict
        The ``[creep]``, ``[run]`` and ``[prepare]`` keys of
        ``Params.from_ini`` apply as defaults of the options.
    stress : float or sequence of float, optional
        The step stresses (nonzero); default ``creep.stress``, else
        ``shear.stress``.
    start, out, keep
        As for :func:`oscillate`.
    table : {'summary', 'series', 'both'}
        creep_summary.csv, the list of each test's creep.csv, or both.
    **options
        ``time`` (500), ``recovery_time`` (500; 0: none), ``B`` (0: the
        parameters' shear.B), ``late_fraction`` (0.5), ``flow_strain``
        (0.02), ``output_every`` (100), ``checkpoint_every``,
        ``checkpoint_wall``, ``check_every`` and the preparation options.

    Returns
    -------
    pandas.DataFrame or list of pandas.DataFrame or tuple
        creep_summary.csv: ``sigma0``, ``strain_creep``, ``compliance``,
        ``compliance_late``, ``creep_rate``, ``creep_rate_err``,
        ``viscosity``, ``viscosity_err``, ``flows``, ``strain_end``,
        ``recovered_strain``, ``recovered_fraction``, ``steps``; the series
        creep.csv: ``t``, ``strain``, ``compliance``, ``sigma_xy``,
        ``shear_rate``, ``phase`` ('creep', 'recovery').

    Raises
    ------
    ValueError
        A zero stress, an option out of its range (named), a stress the
        stress control cannot follow (``vmr_point_check``).
    KeyboardInterrupt
        Ctrl-C (a checkpoint written; the same call over the same ``out``
        continues), as for :func:`oscillate`.
    """
    if stress is None:
        stress = _program_list(params, "creep.stress")
    v = _values(_params(params)["shear.stress"] if stress is None else stress, "stress")
    return _rheo("creep", params, v, start, out, keep, table, options, False)


def startup(params, rates=None, *, start=None, out=None, keep=False, table="summary", **options):
    """Start-up of steady shear at one or more rates, as ``vmrheo startup``.

    For each rate (``vmr_startup_run``, in ``out/points/p%03d`` from the same
    start state): rate control from rest to ``strain``; the start-up modulus,
    the stress overshoot and the steady stress (docs/protocols.md).

    Parameters
    ----------
    params : Params or dict
        The ``[startup]``, ``[run]`` and ``[prepare]`` keys of
        ``Params.from_ini`` apply as defaults of the options.
    rates : float or sequence of float, optional
        Shear rates (nonzero); default ``startup.rates``, else ``shear.rate``.
    start, out, keep
        As for :func:`oscillate`.
    table : {'summary', 'series', 'both'}
        startup_summary.csv, the list of each test's startup.csv, or both.
    **options
        ``strain`` (2), ``linear_strain`` (0.02), ``peak_window`` (11, odd),
        ``late_fraction`` (0.5), ``output_every`` (100), ``checkpoint_every``,
        ``checkpoint_wall``, ``check_every`` and the preparation options.

    Returns
    -------
    pandas.DataFrame or list of pandas.DataFrame or tuple
        startup_summary.csv: ``rate``, ``sigma_start``, ``modulus``,
        ``peak_stress``, ``peak_strain``, ``steady_stress``,
        ``steady_stress_err``, ``overshoot``, ``steps``; the series
        startup.csv: ``t``, ``strain``, ``sigma_xy``, ``shear_rate``.

    Raises
    ------
    ValueError
        A zero rate, an even ``peak_window``, an option out of its range.
    KeyboardInterrupt
        Ctrl-C (a checkpoint written; the same call over the same ``out``
        continues), as for :func:`oscillate`.
    """
    if rates is None:
        rates = _program_list(params, "startup.rates")
    v = _values(_params(params)["shear.rate"] if rates is None else rates, "rates")
    return _rheo("startup", params, v, start, out, keep, table, options, False)


def step_strain(params, gamma0=None, *, start=None, out=None, keep=False, table="summary", **options):
    """Step strain (stress relaxation), as ``vmrheo step-strain``.

    Every vertex and the box sheared affinely by gamma0 at once, then the
    strain held for ``time`` (``vmr_step_strain_run``, in ``out/points/p000``);
    G(t) = sigma_xy(t) / gamma0.

    Parameters
    ----------
    params : Params or dict
        The ``[step_strain]``, ``[run]`` and ``[prepare]`` keys of
        ``Params.from_ini`` apply as defaults.
    gamma0 : float, optional
        The step (nonzero, |gamma0| <= 1); default ``step_strain.gamma0``,
        else 0.01.
    start, out, keep
        As for :func:`oscillate`.
    table : {'summary', 'series', 'both'}
        step_strain_summary.csv, the series step_strain.csv (a DataFrame), or
        both.
    **options
        ``time`` (200), ``late_fraction`` (0.5), ``output_every`` (100),
        ``checkpoint_every``, ``checkpoint_wall``, ``check_every`` and the
        preparation options.

    Returns
    -------
    pandas.DataFrame or tuple
        step_strain_summary.csv: ``gamma0``, ``sigma_before``, ``G0``,
        ``G_plateau``, ``G_plateau_err``, ``tau``, ``steps``; the series:
        ``t``, ``strain``, ``sigma_xy``, ``modulus``.

    Raises
    ------
    ValueError
        A zero or too large step, an option out of its range.
    KeyboardInterrupt
        Ctrl-C (a checkpoint written; the same call over the same ``out``
        continues), as for :func:`oscillate`.
    """
    if gamma0 is None:
        g = _program_list(params, "step_strain.gamma0")
        gamma0 = g[0] if g else 0.01
    return _rheo("step_strain", params, _values(gamma0, "gamma0"), start, out, keep, table, options, True)


def reversal(params, rate=None, *, start=None, out=None, keep=False, table="summary", **options):
    """Shear reversal (Bauschinger test), as ``vmrheo reversal``.

    Rate control at +rate to ``strain_forward``, then at -rate for
    ``strain_reverse`` (``vmr_reversal_run``, in ``out/points/p000``).

    Parameters
    ----------
    params : Params or dict
        The ``[reversal]``, ``[run]`` and ``[prepare]`` keys of
        ``Params.from_ini`` apply as defaults.
    rate : float, optional
        |gdot| (> 0); default ``reversal.rate`` when positive, else
        ``shear.rate``.
    start, out, keep
        As for :func:`oscillate`.
    table : {'summary', 'series', 'both'}
        reversal_summary.csv, the series reversal.csv (a DataFrame), or both.
    **options
        ``strain_forward`` (2), ``strain_reverse`` (2), ``late_fraction``
        (0.5), ``recover_fraction`` (0.9), ``output_every`` (100),
        ``checkpoint_every``, ``checkpoint_wall``, ``check_every`` and the
        preparation options.

    Returns
    -------
    pandas.DataFrame or tuple
        reversal_summary.csv: ``rate``, ``sigma_forward``,
        ``sigma_forward_err``, ``sigma_reverse``, ``sigma_reverse_err``,
        ``strain_zero``, ``strain_recover``, ``strain_startup``,
        ``bauschinger_ratio``, ``steps``; the series: ``t``, ``strain``,
        ``strain_since_reversal``, ``sigma_xy``, ``shear_rate``, ``phase``
        ('forward', 'reverse').

    Raises
    ------
    ValueError
        A rate that is not positive, an option out of its range.
    KeyboardInterrupt
        Ctrl-C (a checkpoint written; the same call over the same ``out``
        continues), as for :func:`oscillate`.
    """
    if rate is None:
        r = _program_list(params, "reversal.rate")
        rate = r[0] if r and r[0] > 0 else _params(params)["shear.rate"]
    return _rheo("reversal", params, _values(rate, "rate"), start, out, keep, table, options, True)


def hexagonal_shear_modulus(params, convention=None):
    """The analytic shear modulus of the relaxed regular hexagonal tissue.

    ``vmr_hexagonal_shear_modulus``: the reference of G' at T = 0 for
    ``tissue.initial = hexagonal`` below the rigidity transition.

    Parameters
    ----------
    params : Params or dict
    convention : {'paper', 'virial'}, optional
        The stress convention (default the parameters' ``stress.convention``;
        the paper's is half the virial one).

    Returns
    -------
    float
    """
    return _core.hexagonal_shear_modulus(_params(params), convention)
