"""Matplotlib helpers for the paper's figure types.

Each function draws into ``ax`` (a new figure's Axes when None) and returns
the Axes, so that panels compose: ``plot.flow_curve(df, ax=axs[0])``.

- :func:`flow_curve`: steady shear stress against shear rate, log axes,
  error bars on both axes, one series per (p0, T) group (the flow curves of
  Figs. 1(d), 2(a, c), 6(a));
- :func:`viscosity`: eta = sigma / gdot against the rate (Figs. 1(e), 2(b, d));
- :func:`model_curves`: flow curves of the constitutive model, lines in file
  order so that an S-curve stays one line (Figs. 5, 6(d));
- :func:`stress_strain`: sigma_xy against strain from a time series (Fig. 1(a));
- :func:`tissue`: a snapshot of the tissue, cells coloured by a per-cell field,
  cells whole across the Lees-Edwards boundary (Figs. 1(b), 3(b-d), 4(c-e));
- :func:`phase_diagram`: the model's (p0, T) phase diagram coloured by G_max
  with its boundaries and classified simulations on top (Figs. 4(e), 6(e)).

Tables may be given as DataFrames (from :mod:`vmrheo.io` or the protocols of
``vmrheo``) or as paths, which are read with :mod:`vmrheo.io`.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pandas as pd

from . import io as _io

__all__ = ["flow_curve", "viscosity", "model_curves", "stress_strain", "tissue",
           "phase_diagram", "CLASS_COLOURS", "CLASS_MARKERS"]

GDOT = r"shear rate $\dot\gamma$"
SIGMA = r"shear stress $\sigma$"
ETA = r"viscosity $\eta = \sigma/\dot\gamma$"

# The pictures' class colours (docs/pictures.md: class 0 blue, liquid-like;
# class 1 yellow, solid-like) and the paper's phase-diagram symbols.
CLASS_COLOURS = ("#3b6fd8", "#f2d13a")
CLASS_MARKERS = {"DST": "^", "CST": "s", "Newtonian": "o"}
_LABELS = {"p0": "$p_0$", "T": "$T$", "seed": "seed", "control": "control",
           "precise": "precise", "steady": "steady"}


def _axes(ax):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt
    return plt.figure().add_subplot()


def _table(data, reader=None):
    """A DataFrame from a DataFrame, a path, or a list of either (concatenated)."""
    if isinstance(data, pd.DataFrame):
        return data
    if isinstance(data, (str, os.PathLike)):
        return reader(data) if reader else _io.read_table(data)
    if isinstance(data, (list, tuple)):
        return pd.concat([_table(d, reader) for d in data], ignore_index=True)
    raise TypeError(f"expected a DataFrame, a path or a list of them, not {type(data).__name__}")


def _colours(cmap, n):
    """N colours from a colour map (None: None, the colour cycle)."""
    if cmap is None:
        return None
    import matplotlib
    cm = matplotlib.colormaps[cmap] if isinstance(cmap, str) else cmap
    return [cm(t) for t in (np.linspace(0.0, 0.9, n) if n > 1 else [0.0])]


def _fmt_value(v):
    if isinstance(v, (float, np.floating)):
        return f"{v:g}"
    return str(v)


def _group_label(keys, vals):
    return ", ".join(f"{_LABELS.get(k, k)} = {_fmt_value(v)}" for k, v in zip(keys, vals))


def _groups(df, group):
    """(keys, [(values, sub-frame)]) for GROUP: a column, a list of columns, None or "auto"."""
    if group == "auto":
        group = [c for c in ("p0", "T") if c in df.columns and df[c].nunique(dropna=False) > 1]
        extra = [c for c in df.columns if "." in c]  # a sweep.key column
        group += [c for c in extra if df[c].nunique(dropna=False) > 1]
    elif group is None:
        group = []
    elif isinstance(group, str):
        group = [group]
    group = list(group)
    for g in group:
        if g not in df.columns:
            raise KeyError(f"no column '{g}' to group by (columns: {', '.join(df.columns)})")
    if not group:
        return group, [((), df)]
    by = group[0] if len(group) == 1 else group
    return group, [((k,) if not isinstance(k, tuple) else k, sub)
                   for k, sub in df.groupby(by, sort=True)]


def _average_keys(df, x):
    """The columns that name one control value of a series: (direction,) target, else x."""
    by = ["target"] if "target" in df.columns else [x]
    if "direction" in df.columns:
        by = ["direction"] + by
    return by


def _average(sub, x, y, xerr, yerr, by):
    """Rows with the same control value (BY) -> mean, standard error of the mean.

    The means come in ramp order: directions in the order they first appear,
    the values of each increasing (``up``, ``-``) or decreasing (``down``), so
    that a seed missing at some value does not put the line out of order.
    """
    rows = []
    for key, s in sub.groupby(by if len(by) > 1 else by[0], sort=False):
        n = len(s)
        r = {x: s[x].mean(), y: s[y].mean(), "_n": n, "_dir": s[by[0]].iloc[0] if len(by) > 1 else "-",
             "_val": s[by[-1]].iloc[0]}
        if n > 1:
            r["_xerr"] = s[x].std(ddof=1) / math.sqrt(n)
            r["_yerr"] = s[y].std(ddof=1) / math.sqrt(n)
        else:
            r["_xerr"] = s[xerr].iloc[0] if xerr else 0.0
            r["_yerr"] = s[yerr].iloc[0] if yerr else 0.0
        rows.append(r)
    out = pd.DataFrame(rows)
    if out.empty:
        return out.reindex(columns=[x, y, "_xerr", "_yerr"])
    parts = []
    for d in dict.fromkeys(out["_dir"]):
        q = out[out["_dir"] == d]
        parts.append(q.sort_values("_val", ascending=(d != "down"), kind="stable"))
    return pd.concat(parts, ignore_index=True)


def flow_curve(data, ax=None, *, x="gdot", y="sigma", xerr="auto", yerr="auto",
               group="auto", steady_only=True, precise_only=False, average="auto",
               logx=True, logy=True, fmt="o-", label=None, sort=False,
               show_dropped=True, cmap=None, **kw):
    """Flow curve: sigma against gdot with error bars on both axes, one series per group.

    Parameters
    ----------
    data : DataFrame, path or list of them
        A points table (``flowcurve.csv``, ``sweep.csv``, the DataFrame of
        ``vmrheo.flow_curve``/``steady_point``); paths are read with
        :func:`vmrheo.io.read_points`-like readers, lists concatenated.
    ax : matplotlib Axes, optional
    x, y : str
        Columns (default the rate and the stress).
    xerr, yerr : str, None or "auto"
        Error-bar columns; "auto" takes ``X_err``/``Y_err`` when present (under
        rate control ``gdot_err`` is 0, under stress control it is the
        measured rate's error).  None: no bars in that direction.
    group : "auto", str, list of str or None
        One series per distinct value of these columns.  "auto": those of
        ``p0``, ``T`` (and a ``sweep.key`` column) that take several values.
    steady_only : bool
        Keep only rows with ``steady == 1`` (when the column exists).
    precise_only : bool
        Keep only rows with ``precise == 1`` (measured value known to 20 %).
    average : bool or "auto"
        Rows of one series at the same control value (``direction`` and
        ``target``, else x) are replaced by their mean, with the standard
        error of the mean as error bars (seeds), as ``vmrheo plot --average``;
        the means come in ramp order (up: increasing values, down:
        decreasing).  "auto" (default): when some series has several rows at
        one control value (several seeds); a value with one row keeps its own
        error bars.
    logx, logy : bool
        Log axes; rows with a non-positive value on a log axis are left out
        and, with ``show_dropped``, counted in a note in the corner.
    fmt : str
        Matplotlib format of every series (``"o-"``, ``"s"``, ``"-"``).
    label : str or callable, optional
        Legend text (a callable gets the group's dict of values); default
        "p0 = ..., T = ...".
    sort : bool
        Order each series by x (default: table order, so an S-curve stays one line).
    cmap : str or Colormap, optional
        Colour the series in group order from this colour map (e.g.
        ``"viridis"`` for a sequence of p0); default the colour cycle.
    **kw
        Passed to ``Axes.errorbar`` (``capsize``, ``markersize``, ``color``...).

    Returns
    -------
    matplotlib.axes.Axes
        With one ``ErrorbarContainer`` per series in ``ax.containers``.
    """
    ax = _axes(ax)
    df = _table(data, _io.read_points if not isinstance(data, pd.DataFrame) else None)
    for c in (x, y):
        if c not in df.columns:
            raise KeyError(f"no column '{c}' (columns: {', '.join(map(str, df.columns))})")
    if xerr == "auto":
        xerr = f"{x}_err" if f"{x}_err" in df.columns else None
    if yerr == "auto":
        yerr = f"{y}_err" if f"{y}_err" in df.columns else None
    if steady_only and "steady" in df.columns:
        df = df[df["steady"].astype(int) == 1]
    if precise_only and "precise" in df.columns:
        df = df[df["precise"].astype(int) == 1]
    keys, groups = _groups(df, group)
    dropped = 0
    kw.setdefault("capsize", 2)
    by = _average_keys(df, x)
    if average == "auto":
        average = any(sub.duplicated(subset=by).any() for _, sub in groups)
    colours = _colours(cmap, len(groups))
    for gi, (vals, sub) in enumerate(groups):
        if average:
            sub = _average(sub, x, y, xerr, yerr, by)
            ex, ey = "_xerr", "_yerr"
        else:
            ex, ey = xerr, yerr
        keep = np.isfinite(sub[x].to_numpy(float)) & np.isfinite(sub[y].to_numpy(float))
        if logx:
            keep &= sub[x].to_numpy(float) > 0
        if logy:
            keep &= sub[y].to_numpy(float) > 0
        dropped += int((~keep).sum())
        sub = sub[keep]
        if sort:
            sub = sub.sort_values(x)
        if callable(label):
            lab = label(dict(zip(keys, vals)))
        elif label is not None:
            lab = label
        else:
            lab = _group_label(keys, vals) if keys else None
        xe = sub[ex].to_numpy(float) if ex else None
        ye = sub[ey].to_numpy(float) if ey else None
        ckw = {"color": colours[gi]} if colours is not None and "color" not in kw else {}
        ax.errorbar(sub[x].to_numpy(float), sub[y].to_numpy(float), xerr=xe, yerr=ye,
                    fmt=fmt, label=lab, **ckw, **kw)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(GDOT if x == "gdot" else x)
    ax.set_ylabel(SIGMA if y == "sigma" else (ETA if y == "eta" else y))
    if show_dropped and dropped:
        ax.text(0.99, 0.01, f"{dropped} point(s) not shown (non-positive on a log axis)",
                transform=ax.transAxes, ha="right", va="bottom", fontsize="x-small")
    if any(k for k, _ in groups) or label is not None:
        ax.legend(fontsize="small")
    return ax


def viscosity(data, ax=None, **kw):
    """Viscosity eta = sigma / gdot against the shear rate (log-log), error bars on both axes.

    The same options as :func:`flow_curve` (``y`` is ``eta``, its error
    ``eta_err``).
    """
    kw.setdefault("y", "eta")
    return flow_curve(data, ax, **kw)


def model_curves(data, ax=None, *, x="gdot", y="sigma", group=("p0", "T"), logx=True,
                 logy=True, fmt="-", label=None, cmap=None, **kw):
    """Flow curves of the constitutive model (``vmrheo model flowcurve`` / ``vmrheo.model``).

    Lines in table order (the model's stress grid), so that an S-shaped
    curve, whose rate falls back on its unstable branch, stays one line; one
    line per (p0, T).  Rows with a non-finite or, on a log axis, non-positive
    value break the line there.  ``cmap`` colours the lines in group order
    (as in :func:`flow_curve`); ``**kw`` go to ``Axes.plot``.
    """
    ax = _axes(ax)
    df = _table(data, _io.read_model_flowcurve if not isinstance(data, pd.DataFrame) else None)
    group = [g for g in ([group] if isinstance(group, str) else list(group or [])) if g in df.columns]
    keys, groups = _groups(df, group)
    colours = _colours(cmap, len(groups))
    for gi, (vals, sub) in enumerate(groups):
        xv = sub[x].to_numpy(float).copy()
        yv = sub[y].to_numpy(float).copy()
        bad = ~(np.isfinite(xv) & np.isfinite(yv))
        if logx:
            bad |= ~(xv > 0)
        if logy:
            bad |= ~(yv > 0)
        xv[bad] = np.nan
        yv[bad] = np.nan
        if callable(label):
            lab = label(dict(zip(keys, vals)))
        else:
            lab = label if label is not None else (_group_label(keys, vals) if keys else None)
        ckw = {"color": colours[gi]} if colours is not None and "color" not in kw else {}
        ax.plot(xv, yv, fmt, label=lab, **ckw, **kw)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(GDOT if x == "gdot" else x)
    ax.set_ylabel(SIGMA if y == "sigma" else y)
    if keys or label is not None:
        ax.legend(fontsize="small")
    return ax


def stress_strain(data, ax=None, *, x="strain", y="sigma_xy", label=None, **kw):
    """Shear stress against strain from a time series (``timeseries.csv`` or a run directory).

    ``data`` may be a list of series (one line each; ``label`` a list too).
    """
    ax = _axes(ax)
    items = data if isinstance(data, (list, tuple)) else [data]
    labels = label if isinstance(label, (list, tuple)) else [label] * len(items)
    for d, lab in zip(items, labels):
        df = d if isinstance(d, pd.DataFrame) else _io.read_timeseries(d)
        ax.plot(df[x].to_numpy(float), df[y].to_numpy(float), label=lab, **kw)
    ax.set_xlabel(r"strain $\gamma$" if x == "strain" else x)
    ax.set_ylabel(r"shear stress $\sigma_{xy}$" if y == "sigma_xy" else y)
    if any(lab is not None for lab in labels):
        ax.legend(fontsize="small")
    return ax


# ---------------------------------------------------------------------------
# Snapshots

def _tissue_source(source, field):
    """(polygons, box dict, values or None, field name) from a Simulation, Frame, dict or tuple."""
    values = None
    name = field if isinstance(field, str) else None
    if isinstance(source, dict):
        polys = source["polygons"]
        box = source["box"]
        if isinstance(field, str) and field in source.get("fields", {}):
            values = source["fields"][field]
        elif isinstance(field, str) and field in source:
            values = source[field]
    elif isinstance(source, (tuple, list)) and len(source) == 2:
        polys, box = source
    elif hasattr(source, "cell_polygons") and hasattr(source, "box"):
        polys = source.cell_polygons()
        box = source.box() if callable(source.box) else source.box
        if isinstance(field, str):
            fields = getattr(source, "fields", None)
            if isinstance(fields, dict) and field in fields:        # an io.Frame
                values = fields[field]
            elif hasattr(source, "cell_table"):                     # a Simulation
                tab = source.cell_table()
                if field not in tab.columns:
                    raise KeyError(f"no cell field '{field}' (fields: {', '.join(map(str, tab.columns))})")
                values = tab[field].to_numpy(float)
            if values is None:
                raise KeyError(f"no cell field '{field}'")
    else:
        raise TypeError("tissue() takes a vmrheo.Simulation, a vmrheo.io.Frame, a dict with "
                        "'polygons' and 'box', or a (polygons, box) pair")
    if isinstance(box, dict):
        box = {"Lx": float(box["Lx"]), "Ly": float(box["Ly"]), "offset": float(box.get("offset", 0.0))}
    else:
        b = list(box) + [0.0] * (3 - len(box))
        box = {"Lx": float(b[0]), "Ly": float(b[1]), "offset": float(b[2])}
    if field is not None and not isinstance(field, str):
        values = field
    polys = [np.asarray(p, dtype=float).reshape(-1, 2) for p in polys]
    if values is not None:
        values = np.asarray(values, dtype=float).ravel()
        if len(values) != len(polys):
            raise ValueError(f"{len(values)} field values for {len(polys)} cells")
    return polys, box, values, name


def _images(p, Lx, Ly, off):
    """Shifts (dx, dy) of the periodic images of polygon P that overlap the box (src/picture.c)."""
    xmin, ymin = p.min(axis=0)
    xmax, ymax = p.max(axis=0)
    out = []
    for j in range(int(math.floor(-ymax / Ly)), int(math.ceil((Ly - ymin) / Ly)) + 1):
        dy = j * Ly
        if ymax + dy <= 0.0 or ymin + dy >= Ly:
            continue
        sh = j * off
        for i in range(int(math.floor((-xmax - sh) / Lx)), int(math.ceil((Lx - xmin - sh) / Lx)) + 1):
            dx = i * Lx + sh
            if xmax + dx <= 0.0 or xmin + dx >= Lx:
                continue
            out.append((dx, dy))
    return out


def tissue(source, field="aspect_ratio", ax=None, *, periodic=True, cmap="viridis",
           vmin=None, vmax=None, colorbar=True, classes=None, edgecolor="k",
           linewidth=0.5, facecolor="#dddddd", box_outline=True, label=None, caption=None):
    """Snapshot of the tissue, cells coloured by a per-cell field.

    Parameters
    ----------
    source : vmrheo.Simulation, vmrheo.io.Frame, dict or (polygons, box)
        A simulation (``cell_polygons()``, ``box``, ``cell_table()``), an
        HDF5 frame (:func:`vmrheo.io.read_frame`), a dict with ``polygons``
        (list of (k, 2) arrays), ``box`` (dict ``Lx, Ly, offset`` or a
        sequence) and optionally ``fields`` (name -> N values), or a pair
        (polygons, box).  Polygons are the cells unwrapped (whole across the
        boundary), as the library returns them.
    field : str, array of N values or None
        The colouring: a cell field by name (docs/observables.md: area,
        perimeter, shape_index, aspect_ratio, angle, sigma_xx, sigma_xy,
        sigma_yy, pressure, stress_measure, perimeter_class, stress_class,
        species), the values themselves, or None for plain cells.
    periodic : bool
        True (default): as the program's pictures, every periodic image of a
        cell that overlaps the box, shifted by (i Lx + j offset, j Ly), clipped
        to the box, so the box is filled and cells at the top continue at the
        bottom displaced by the Lees-Edwards offset.  False: each cell drawn
        once, whole, sticking out of the box where it crosses the boundary.
    classes : bool, optional
        Two classes (0 blue liquid-like, 1 yellow solid-like) with a legend
        instead of a colour map; default True for ``*_class`` fields.
    cmap, vmin, vmax, colorbar
        Colour map and range (default: the data's) and whether to add a
        colour bar.
    edgecolor, linewidth, facecolor
        Cell edges, and the fill of plain cells.
    box_outline : bool
        Draw the simulation box.
    label : str, optional
        Colour-bar label (default: the field's name).
    caption : str, optional
        Axes title.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax.collections[0]`` is the ``PolyCollection`` of the cells: N
        polygons when ``periodic`` is False, one per drawn image otherwise;
        its ``cell_index`` attribute gives the cell of every polygon.
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Patch, Rectangle

    ax = _axes(ax)
    polys, box, values, name = _tissue_source(source, field)
    Lx, Ly, off = box["Lx"], box["Ly"], box["offset"]
    if classes is None:
        classes = bool(name and name.endswith("_class"))
    verts, index = [], []
    for c, p in enumerate(polys):
        shifts = _images(p, Lx, Ly, off) if periodic else [(0.0, 0.0)]
        for dx, dy in shifts:
            verts.append(p + (dx, dy))
            index.append(c)
    index = np.asarray(index, dtype=np.int64)
    coll = PolyCollection(verts, edgecolors=edgecolor, linewidths=linewidth)
    coll.cell_index = index
    if values is None:
        coll.set_facecolor(facecolor)
    elif classes:
        cls = (values[index] >= 0.5).astype(int)
        coll.set_facecolor([CLASS_COLOURS[k] for k in cls])
    else:
        coll.set_array(values[index])
        coll.set_cmap(cmap)
        fin = values[np.isfinite(values)]
        lo = vmin if vmin is not None else (fin.min() if fin.size else 0.0)
        hi = vmax if vmax is not None else (fin.max() if fin.size else 1.0)
        if not hi > lo:
            hi = lo + 1.0
        coll.set_clim(lo, hi)
    ax.add_collection(coll)
    if periodic:
        clip = Rectangle((0, 0), Lx, Ly, transform=ax.transData)
        coll.set_clip_path(clip)
    if box_outline:
        ax.add_patch(Rectangle((0, 0), Lx, Ly, fill=False, edgecolor="0.3", linewidth=1.0))
    if periodic:
        ax.set_xlim(0, Lx)
        ax.set_ylim(0, Ly)
    else:
        allv = np.concatenate(verts) if verts else np.zeros((1, 2))
        ax.set_xlim(min(0, allv[:, 0].min()), max(Lx, allv[:, 0].max()))
        ax.set_ylim(min(0, allv[:, 1].min()), max(Ly, allv[:, 1].max()))
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if values is not None and classes:
        ax.legend(handles=[Patch(color=CLASS_COLOURS[0], label="liquid-like"),
                           Patch(color=CLASS_COLOURS[1], label="solid-like")],
                  loc="upper left", bbox_to_anchor=(0.0, 0.0), ncol=2, fontsize="small",
                  frameon=False)
    elif values is not None and colorbar:
        ax.figure.colorbar(coll, ax=ax, label=label if label is not None else (name or ""))
    if caption:
        ax.set_title(caption)
    return ax


# ---------------------------------------------------------------------------
# Phase diagram

def phase_diagram(phase, ax=None, *, boundaries=None, simulations=None, zmin=0.3, zmax=100.0,
                  cmap="viridis", colorbar=True, show_tc=True, legend=True):
    """The model's phase diagram in the (p0, T) plane, coloured by G_max, log T axis.

    Parameters
    ----------
    phase : DataFrame, (grid, boundaries) pair or path
        ``T,p0,G_max,class`` on a grid (``vmrheo model phase``, or the pair
        that ``vmrheo.model.phase_diagram`` returns);
        a path ``OUT.csv`` also reads ``OUT_boundaries.csv`` when it exists
        and ``boundaries`` is not given.
    boundaries : DataFrame or path, optional
        ``T,p0_dst_cst,p0_cst_newtonian,Tc``: drawn as the DST-CST (dashed)
        and CST-Newtonian (solid) lines and T_c (dotted; the ``Tc`` column, or
        ``boundaries.attrs["Tc"]``).
    simulations : DataFrame or path, optional
        Classified simulated curves (``vmrheo fit classify``: ``p0,T,class``):
        triangles DST, squares CST, circles Newtonian, as the paper's symbols;
        rows with T <= 0 cannot go on the log axis and are left out, and rows
        without a class (curves the classification skipped:
        ``vmrheo.classify_curves``' ``status`` other than ``used``) too.  The
        axes widen to show simulations outside the model's grid.
    zmin, zmax : float
        Colour range of G_max, logarithmic (the program's: 0.3 to 100); an
        infinite G_max (a turning S-curve, DST) takes the top colour.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax.collections[0]`` is the ``QuadMesh`` of the grid.
    """
    from matplotlib.colors import LogNorm

    ax = _axes(ax)
    if isinstance(phase, tuple):
        phase, b = phase
        boundaries = b if boundaries is None else boundaries
    if not isinstance(phase, pd.DataFrame):
        path = os.fspath(phase)
        bpath = (path[:-4] if path.endswith(".csv") else path) + "_boundaries.csv"
        phase = _io.read_model_phase(path)
        if boundaries is None and os.path.exists(bpath):
            boundaries = bpath
    T = np.unique(phase["T"].to_numpy(float))
    p0 = np.unique(phase["p0"].to_numpy(float))
    grid = phase.pivot_table(index="T", columns="p0", values="G_max", aggfunc="first")
    grid = grid.reindex(index=T, columns=p0)
    z = grid.to_numpy(float)
    z = np.where(np.isposinf(z), zmax, z)
    z = np.clip(z, zmin, zmax)
    z = np.ma.masked_invalid(z)
    mesh = ax.pcolormesh(_edges(p0, False), _edges(T, True), z, cmap=cmap,
                         norm=LogNorm(vmin=zmin, vmax=zmax), shading="flat", rasterized=True)
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=r"$G_{max}$ (DST: top colour)")
    if boundaries is not None:
        b = boundaries if isinstance(boundaries, pd.DataFrame) else _io.read_model_boundaries(boundaries)
        ax.plot(b["p0_dst_cst"], b["T"], "--", color="w", lw=1.5, label="DST-CST")
        ax.plot(b["p0_cst_newtonian"], b["T"], "-", color="k", lw=1.5, label="CST-Newtonian")
        # Tc: the file's column, or the attrs of vmrheo.model.phase_diagram's table
        tc = b["Tc"].to_numpy(float) if "Tc" in b.columns else np.array([b.attrs.get("Tc", np.nan)], float)
        tc = tc[np.isfinite(tc)]
        if show_tc and tc.size:
            ax.axhline(tc[0], ls=":", color="r", lw=1.2, label=f"$T_c$ = {tc[0]:.3g}")
    xe, ye = _edges(p0, False), _edges(T, True)
    xlo, xhi, ylo, yhi = xe[0], xe[-1], ye[0], ye[-1]
    if simulations is not None:
        s = simulations if isinstance(simulations, pd.DataFrame) else _io.read_table(simulations)
        s = s[(s["T"] > 0) & s["class"].isin(list(CLASS_MARKERS))]
        for cls, mk in CLASS_MARKERS.items():
            q = s[s["class"] == cls]
            if len(q):
                ax.plot(q["p0"], q["T"], mk, mfc="w", mec="k", ms=7, label=f"{cls} (simulation)")
        if len(s):   # the axes take in simulations outside the model's grid
            pad = 0.02 * (xhi - xlo)
            xlo, xhi = min(xlo, s["p0"].min() - pad), max(xhi, s["p0"].max() + pad)
            ylo, yhi = min(ylo, s["T"].min() / 1.5), max(yhi, s["T"].max() * 1.5)
    ax.set_yscale("log")
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    ax.set_xlabel("$p_0$")
    ax.set_ylabel("$T$")
    if legend and (boundaries is not None or simulations is not None):
        ax.legend(fontsize="small", loc="best")
    return ax


def _edges(c, log):
    """Cell edges of a grid of centres C (geometric midpoints on a log axis)."""
    c = np.asarray(c, dtype=float)
    if len(c) == 1:
        return np.array([c[0] / 1.5, c[0] * 1.5]) if log else np.array([c[0] - 0.5, c[0] + 0.5])
    if log:
        lc = np.log(c)
        m = 0.5 * (lc[1:] + lc[:-1])
        return np.exp(np.concatenate([[2 * lc[0] - m[0]], m, [2 * lc[-1] - m[-1]]]))
    m = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - m[0]], m, [2 * c[-1] - m[-1]]])
