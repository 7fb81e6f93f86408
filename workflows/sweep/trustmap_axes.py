"""The trust map's axes: each parameter's label with its unit, its scale, its cells, readable tick labels.

Shared by the static trust map (:mod:`workflows.sweep.trustmap`, matplotlib) and the interactive one
(:mod:`workflows.sweep.trustmap_interactive`, plotly), so both draw a parameter alike:

* the label names the unit the case field declares (``baseplate.h [m]``; ``speed [rpm]``);
* a parameter whose values are log-spaced (``log:`` grids, or listed values with a constant ratio) is drawn
  on a log axis, where its points are evenly spaced, as the sweep placed them;
* heatmap cells are centred on the values, their edges half-way in the axis's own scale;
* tick labels that would overlap are thinned (:func:`declutter_ticks`).

Example
-------
>>> axis_label("baseplate.h"), axis_label("speed_rpm"), axis_label("joint.diagonal")
('baseplate.h [m]', 'speed [rpm]', 'joint.diagonal [-]')
>>> is_log_spaced([1e-4, 1e-3, 1e-2]), is_log_spaced([1.0, 2.0, 3.0])
(True, False)
"""
from __future__ import annotations

import re
import warnings

import numpy as np

from diskxval.case import SECTIONS

from .definition import DERIVED, SPEED_DIM

#: the smallest max/min ratio for a log axis: below it a log and a linear axis look alike
LOG_MIN_RATIO = 4.0
TICK_PAD_PX = 2.0  #: two tick labels closer than this are overlapping
MAX_SLICES = 6  #: pictures of a third dimension drawn (its first values)


def field_unit(key: str) -> str:
    """The unit a case field's doc states (``[m]`` -> ``"m"``); ``""`` when it states none.

    Example
    -------
    >>> field_unit("rotor.ktheta"), field_unit("disk.E"), field_unit("nowhere.x")
    ('N m/rad', 'Pa', '')
    """
    if key == SPEED_DIM or key == "speed":
        return "rpm"
    if key in DERIVED:
        return "-"
    sec, _, name = key.partition(".")
    f = getattr(SECTIONS.get(sec), "__dataclass_fields__", {}).get(name)
    m = re.search(r"\[([^\]]+)\]", f.metadata.get("doc", "")) if f is not None else None
    return m.group(1) if m else ""


def axis_label(key: str) -> str:
    """``key [unit]`` for an axis (the speed dimension as ``speed [rpm]``; no brackets without a unit).

    Example
    -------
    >>> axis_label("rotor.kr"), axis_label("fem.n_modes")
    ('rotor.kr [N/m]', 'fem.n_modes')
    """
    unit = field_unit(key)
    name = "speed" if key == SPEED_DIM else key
    return f"{name} [{unit}]" if unit else name


def is_log_spaced(values, spec: str = "") -> bool:
    """Whether ``values`` belong on a log axis: a ``log:`` grid, or positive values spanning at least
    :data:`LOG_MIN_RATIO` whose steps are more even in ``log`` than in value.

    Parameters
    ----------
    values : array_like
    spec : str
        The parameter's SPEC (``log:0.3e-3:5e-3:11``), if known.

    Returns
    -------
    bool

    Example
    -------
    >>> is_log_spaced([0.2e-3, 0.4e-3, 0.8e-3]), is_log_spaced([0, 3000, 6000]), is_log_spaced([1, 2], "log:1:2:2")
    (True, False, True)
    """
    x = np.sort(np.asarray(values, float))
    if spec.startswith("log:"):
        return bool(len(x) and np.all(x > 0))
    if len(x) < 3 or not np.all(x > 0) or x[-1] / x[0] < LOG_MIN_RATIO:
        return False
    lin, log = np.diff(x), np.diff(np.log(x))
    return bool(np.std(log) / np.mean(log) < np.std(lin) / np.mean(lin))


def cell_edges(values, log: bool) -> np.ndarray:
    """Edges of cells centred on sorted ``values``: half-way between neighbours in the axis's scale.

    Example
    -------
    >>> cell_edges([1.0, 2.0, 4.0], False).tolist(), cell_edges([1.0, 100.0], True).tolist()
    ([0.5, 1.5, 3.0, 5.0], [0.1, 10.0, 1000.0])
    """
    x = np.asarray(values, float)
    t = np.log10(x) if log else x
    if len(t) == 1:
        half = 0.5 if log else 0.05 * max(abs(t[0]), 1e-30)
        e = np.array([t[0] - half, t[0] + half])
    else:
        mid = 0.5 * (t[1:] + t[:-1])
        e = np.concatenate([[t[0] - (mid[0] - t[0])], mid, [t[-1] + (t[-1] - mid[-1])]])
    return 10.0 ** e if log else e


def no_offset(*axes) -> None:
    """Plain tick labels on every linear axis of ``axes`` (matplotlib ``Axes``): no offset notation
    (``1e-3 + 0.9998`` helps nobody read a MAC) and no common factor for ordinary numbers.

    Example
    -------
    >>> from diskxval.workflows.figure_agg import subplots
    >>> fig, ax = subplots()
    >>> _ = ax.plot([0, 1], [0.99998, 0.99999]); no_offset(ax); fig.canvas.draw()
    >>> ax.yaxis.get_offset_text().get_text()
    ''
    """
    from matplotlib.ticker import ScalarFormatter
    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "linear":
                f = ScalarFormatter(useOffset=False)
                f.set_powerlimits((-4, 5))
                axis.set_major_formatter(f)


def _drawn(axis, which: str, side: int, renderer) -> list:
    """``(location, box)`` of the tick labels drawn on one side (1: bottom/left, 2: top/right) of an axis."""
    locs = axis.get_majorticklocs() if which == "major" else axis.get_minorticklocs()
    ticks = axis.get_major_ticks(len(locs)) if which == "major" else axis.get_minor_ticks(len(locs))
    lo, hi = sorted(axis.get_view_interval())
    tol = 1e-9 * max(abs(lo), abs(hi), 1e-300)
    out = []
    for loc, t in zip(locs, ticks):
        lab = t.label1 if side == 1 else t.label2
        if lo - tol <= loc <= hi + tol and lab.get_visible() and lab.get_text():
            out.append((float(loc), lab.get_window_extent(renderer)))
    return out


def _start(box, along: int) -> float:
    return box.x0 if along == 0 else box.y0


def _end(box, along: int) -> float:
    return box.x1 if along == 0 else box.y1


def _collisions(items, along: int) -> list:
    """Neighbouring pairs (in order along the axis) of ``(location, box)`` closer than :data:`TICK_PAD_PX`."""
    b = sorted(items, key=lambda it: _start(it[1], along))
    return [(p, q) for p, q in zip(b, b[1:]) if _start(q[1], along) - _end(p[1], along) < TICK_PAD_PX]


def _axes_sides(fig):
    for k, ax in enumerate(fig.axes):
        for name, axis, along in (("x", ax.xaxis, 0), ("y", ax.yaxis, 1)):
            for side in (1, 2):
                yield k, name, axis, along, side


def overlapping_ticks(fig) -> list:
    """``(axes index, "x"/"y", location, location)`` of each pair of drawn tick labels that overlap.

    Example
    -------
    >>> from diskxval.workflows.figure_agg import subplots
    >>> fig, ax = subplots(figsize=(1.0, 1.0))
    >>> _ = ax.set_xlim(0, 29), ax.set_xticks(np.arange(30))   # 30 labels on a one-inch axis
    >>> overlapping_ticks(fig)[0]
    (0, 'x', 0.0, 1.0)
    >>> declutter_ticks(fig); overlapping_ticks(fig)
    []
    """
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    out = []
    for k, name, axis, along, side in _axes_sides(fig):
        items = _drawn(axis, "major", side, r) + _drawn(axis, "minor", side, r)
        out += [(k, name, p[0], q[0]) for p, q in _collisions(items, along)]
    return out


def declutter_ticks(fig) -> None:
    """Thin the tick labels of every axis of ``fig`` so that no two overlap (drawn once to measure them).

    Minor labels (a log axis spanning less than a decade labels its minor ticks) go first when any label
    collides with another; then, in order along the axis, each major label that would touch the last kept
    one is left unlabelled (its tick is dropped, the others stay where the locator put them).

    Example
    -------
    >>> from diskxval.workflows.figure_agg import subplots
    >>> fig, ax = subplots(figsize=(1.0, 1.0))
    >>> _ = ax.set_xlim(0, 29), ax.set_xticks(np.arange(30))
    >>> declutter_ticks(fig); overlapping_ticks(fig), len(ax.get_xticks()) < 30
    ([], True)
    """
    from matplotlib.ticker import FixedLocator, NullFormatter
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for _, _, axis, along, side in _axes_sides(fig):
        major, minor = _drawn(axis, "major", side, r), _drawn(axis, "minor", side, r)
        if minor and _collisions(major + minor, along):
            axis.set_minor_formatter(NullFormatter())
        if not _collisions(major, along):
            continue
        kept, last = [], None
        for loc, box in sorted(major, key=lambda it: _start(it[1], along)):
            if last is None or _start(box, along) - _end(last, along) >= TICK_PAD_PX:
                kept.append(loc)
                last = box
        axis.set_major_locator(FixedLocator(sorted(kept)))


# ----------------------------------------------------------------------------- the grid the maps are drawn on
def axis_values(res, i: int) -> np.ndarray:
    """The values along dimension ``i`` of a sweep result (sample numbers for the ``sample`` dimension).

    Example
    -------
    >>> axis_values(res, 0)          # doctest: +SKIP
    array([0.0002, 0.0004, 0.0008])
    """
    d = res.definition
    if d.dims[i] == "sample":
        return np.arange(d.samples, dtype=float)
    return np.asarray(d.grid[i - (1 if d.sampled else 0)].values, dtype=float)


def axis_spec(res, i: int) -> str:
    """The SPEC of grid dimension ``i`` (``""`` for the sample dimension).

    Example
    -------
    >>> axis_spec(res, 0)            # doctest: +SKIP
    'log:0.2e-3:1e-3:4'
    """
    d = res.definition
    if d.dims[i] == "sample":
        return ""
    return d.grid[i - (1 if d.sampled else 0)].spec


def fe_axes(res) -> list:
    """Index arrays, one per dimension, of the regular FE sub-grid (every K-th value; adaptive extras aside).

    Example
    -------
    >>> fe_axes(res)                 # doctest: +SKIP
    [array([0, 2]), array([0, 2])]
    """
    from .definition import fe_step
    step = fe_step(res.definition.fe) or 1
    return [np.arange(0, n, step) for n in res.definition.shape]


def slice_2d(shape, s3: int) -> tuple:
    """The index of the 2-D picture number ``s3``: the first two dimensions whole, the third at ``s3``, the rest
    at their first value.

    Example
    -------
    >>> slice_2d((4, 3), 0), slice_2d((4, 3, 2, 5), 1)
    ((slice(None, None, None), slice(None, None, None)), (slice(None, None, None), slice(None, None, None), 1, 0))
    """
    sl = (slice(None), slice(None)) + (s3,) + (0,) * max(len(shape) - 3, 0)
    return sl[:len(shape)]


def lowest_of_family(res, sl, fam: str) -> np.ndarray:
    """The reduced model's lowest frequency [Hz] of family ``fam`` at every point of the slice ``sl`` (NaN: none).

    Example
    -------
    >>> lowest_of_family(res, slice_2d(res.definition.shape, 0), "disk").shape   # doctest: +SKIP
    (4, 4)
    """
    ds = res.dataset
    part, fred = ds["reduced_part"].values[sl].astype(str), ds["reduced_hz"].values[sl]
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a point without a mode of this family: NaN
        return np.nanmin(np.where(part == fam, fred, np.nan), axis=-1)
