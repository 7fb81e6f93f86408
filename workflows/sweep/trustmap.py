"""The trust map: where the reduced model's error against the FE passes the tolerance, in pictures and words.

* 1-D sweep: per mode family (disk, axial, rocking, baseplate) the worst |error| and lowest MAC against
  the parameter, the tolerance as a dashed line;
* 2-D sweep: per family a heatmap of the worst |error| on the FE points with the tolerance contour, beside
  the reduced model's lowest frequency of that family on every point (the cheap map the FE checks);
* more dimensions: the 2-D picture for each value of the third dimension (the rest at their first value);
* sampled designs: |error| against each sampled parameter (scatter).

The words are computed from the same numbers (:func:`answer`).  Axes carry the parameters' units, a
log-spaced parameter is drawn on a log axis, both panels of a 2-D row span the whole grid and no two tick
labels overlap (:mod:`workflows.sweep.trustmap_axes`); ``index.html`` shows the same maps as interactive
plotly figures above the PNGs (:mod:`workflows.sweep.trustmap_interactive`, plotly.js inline: offline).

Example
-------
>>> _ranges(np.array([1., 2., 3., 4.]), np.array([False, False, True, True]), "h")
'for h >= 3'
"""
from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path, atomic_write_text

from .trustmap_axes import (MAX_SLICES, axis_label, axis_spec, axis_values, cell_edges, declutter_ticks, fe_axes,
                            is_log_spaced, lowest_of_family, no_offset, slice_2d)
from .trustmap_interactive import trust_html
from ..figure_agg import tight_layout


def _g(v: float) -> str:
    return f"{v:.4g}"


def _ranges(x, ok, name: str, whole: bool = True) -> str:
    """Where ``ok`` holds along a sorted axis ``x``, in words (a threshold when it is one)."""
    order = np.argsort(x)
    x, ok = np.asarray(x)[order], np.asarray(ok)[order]
    if len(x) == 1:
        return f"{'' if ok[0] else 'not '}at {name} = {_g(x[0])} (the one FE point it has)"
    if ok.all():
        return f"over {'the whole range ' if whole else ''}{name} = {_g(x[0])} .. {_g(x[-1])}"
    if not ok.any():
        return f"nowhere in {name} = {_g(x[0])} .. {_g(x[-1])}"
    first, last = np.flatnonzero(ok)[[0, -1]]
    if ok[first:].all():
        return f"for {name} >= {_g(x[first])}"
    if ok[:last + 1].all():
        return f"for {name} <= {_g(x[last])}"
    runs, start = [], None
    for i, v in enumerate(ok):
        if v and start is None:
            start = i
        if start is not None and (not v or i == len(ok) - 1):
            end = i if v else i - 1
            runs.append(f"{_g(x[start])} .. {_g(x[end])}" if end > start else _g(x[start]))
            start = None
    return f"for {name} in " + ", ".join(runs)


def answer(res) -> list:
    """The answer in words: overall, then per family; computed from the stored numbers."""
    tol = res.tol_pct
    fams = res.family_errors()
    fe = res.dataset["fe"].values
    if not fe.any():
        return ["no FE point: the reduced model is not judged (use --fe all or every:K)"]
    lines = []
    worst = {f: np.where(np.isfinite(e), e, -1.0) for f, (e, _, _) in fams.items()}
    bad_unpaired = sum(int((u > 0).sum()) for _, (_, _, u) in fams.items())
    all_ok = np.ones(fe.shape, bool)
    for f, (e, _, u) in fams.items():
        all_ok &= ~(np.isfinite(e) & (e > tol)) & ~(u > 0)
    n_fe = int(fe.sum())
    n_ok = int((all_ok & fe).sum())
    lines.append(f"the reduced model is within {tol:g} % of the FE at {n_ok} of {n_fe} FE points"
                 + (f" ({bad_unpaired} in-band reduced modes without an FE partner)" if bad_unpaired else ""))
    if fams:
        f_w, e_w = max(((f, w.max()) for f, w in worst.items()), key=lambda t: t[1])
        if e_w >= 0:
            idx = np.unravel_index(int(np.argmax(worst[f_w])), fe.shape)
            lines.append(f"worst: {e_w:.3g} % ({f_w} family) at {_where(res, idx)}")
    dims = res.definition.dims
    if len(dims) == 1 and dims[0] != "sample":
        x = axis_values(res, 0)
        k = np.flatnonzero(fe)
        lines.append(f"all families: within {tol:g} % " + _ranges(x[k], all_ok[k], dims[0]))
        for f, (e, _, u) in fams.items():
            kk = k[np.isfinite(e[k])]
            if len(kk):
                ok = (e[kk] <= tol) & ~(u[kk] > 0)
                text = f"{f}: within {tol:g} % " + _ranges(x[kk], ok, dims[0], whole=len(kk) == len(k))
                if 1 < len(kk) < len(k):  # the family left the recorded modes at some FE points
                    text += f" (judged at {len(kk)} of {len(k)} FE points: elsewhere not among the recorded modes)"
                lines.append(text)
    else:
        for f, (e, _, u) in fams.items():
            m = fe & np.isfinite(e)
            if not m.any():
                continue
            bad = m & ((e > tol) | (u > 0))
            text = f"{f}: within {tol:g} % at {int((m & ~bad).sum())} of {int(m.sum())} FE points"
            if bad[m].all():
                text += " (breaks at every one)"
            elif not bad.any():
                pass
            elif not (m & ~bad & _in_box(res, bad)).any():  # the failing points fill a box: name it
                text += "; breaks where " + _box(res, bad)
            else:
                text += "; breaks at " + "; ".join(p.describe() for p in res.points if bad[p.index])[:400]
            lines.append(text)
    return lines


def _where(res, idx) -> str:
    p = next(p for p in res.points if p.index == tuple(int(i) for i in idx))
    return p.describe() or "the base case"


def _box(res, mask) -> str:
    """The smallest box of parameter values holding every masked point, in words."""
    vals = {}
    for p in res.points:
        if mask[p.index]:
            for k, v in p.values.items():
                vals.setdefault(k, []).append(v)
    parts = []
    for k, v in vals.items():
        lo, hi = min(v), max(v)
        parts.append(f"{k} = {_g(lo)}" if lo == hi else f"{_g(lo)} <= {k} <= {_g(hi)}")
    return ", ".join(parts)


def _in_box(res, mask):
    """Points inside the smallest box of parameter values holding every masked point."""
    lo, hi = {}, {}
    for p in res.points:
        if mask[p.index]:
            for k, v in p.values.items():
                lo[k], hi[k] = min(lo.get(k, v), v), max(hi.get(k, v), v)
    out = np.zeros(mask.shape, bool)
    for p in res.points:
        out[p.index] = all(lo[k] <= v <= hi[k] for k, v in p.values.items() if k in lo)
    return out


def _savefig(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    return path


def head_has_plotly(page: str) -> bool:
    """Whether a page loads plotly.js (:func:`workflows.report_interactive.plotly_script`)."""
    from ..report_interactive import plotly_script
    return plotly_script() in page


def write_trust_map(res, out) -> list:
    """PNGs of the trust map and ``index.html`` showing them, its interactive figures and the answer in words."""
    from ..figure_agg import subplots  # no pyplot: the caller's backend and figure list are untouched
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fams = res.family_errors()
    d = res.definition
    pngs = []
    if not fams:
        pass
    elif d.sampled:
        pngs.append(_savefig(_plot_sampled(subplots, res, fams), out / "trust_sampled.png"))
    elif len(d.dims) == 1:
        pngs.append(_savefig(_plot_1d(subplots, res, fams), out / "trust_1d.png"))
    else:
        n3 = d.shape[2] if len(d.shape) > 2 else 1
        for s in range(min(n3, MAX_SLICES)):
            pngs.append(_savefig(_plot_2d(subplots, res, fams, s), out / f"trust_2d_{s}.png"))
    page = _html(res, pngs)
    extra = []
    if head_has_plotly(page):   # interactive figures: their library beside the page
        from ..report_interactive import write_plotly_js
        extra.append(write_plotly_js(out))
    return pngs + extra + [atomic_write_text(out / "index.html", page)]


def trust_map_figures(res) -> list:
    """The trust map's matplotlib figures, as :func:`write_trust_map` saves them (1-D: one; 2-D: one per
    picture of a third dimension; sampled: one), without writing anything.

    Example
    -------
    >>> fig = trust_map_figures(res)[0]; fig.axes[1].get_xlabel()   # doctest: +SKIP
    'baseplate.h [m]'
    """
    from ..figure_agg import subplots
    fams, d = res.family_errors(), res.definition
    if not fams:
        return []
    if d.sampled:
        return [_plot_sampled(subplots, res, fams)]
    if len(d.dims) == 1:
        return [_plot_1d(subplots, res, fams)]
    n3 = d.shape[2] if len(d.shape) > 2 else 1
    return [_plot_2d(subplots, res, fams, s) for s in range(min(n3, MAX_SLICES))]


def _plot_1d(subplots, res, fams):
    x = axis_values(res, 0)
    name = res.definition.dims[0]
    fig, (ax1, ax2) = subplots(2, 1, figsize=(7, 6), sharex=True)
    for f, (e, mac, _) in fams.items():
        k = np.isfinite(e)
        ax1.plot(x[k], e[k], "o-", label=f)
        ax2.plot(x[k], mac[k], "o-", label=f)
    ax1.axhline(res.tol_pct, ls="--", c="k", lw=1, label=f"tolerance {res.tol_pct:g} %")
    ax1.set_ylabel("worst |reduced - FE| / FE [%]")
    ax2.set_ylabel("lowest MAC [-]")
    ax2.set_xlabel(axis_label(name))
    if is_log_spaced(x, axis_spec(res, 0)):  # shared: both panels
        ax1.set_xscale("log")
    no_offset(ax1, ax2)  # a MAC of 0.99998 reads as itself, not as "+0.9999" and 1e-5 steps
    ax1.legend(fontsize=8)
    ax1.set_title(f"trust map: {res.case.name}, system {res.system}")
    tight_layout(fig)
    declutter_ticks(fig)
    return fig


def _error_limits(es):
    lim = (np.nanmin(es), np.nanmax(es)) if np.isfinite(es).any() else (0.0, 1.0)
    if lim[1] - lim[0] < 1e-3 * max(abs(lim[1]), 1e-3):  # flat to round-off: a readable colour scale
        pad = 0.05 * max(abs(lim[1]), 1e-3)
        lim = (lim[0] - pad, lim[1] + pad)
    return lim


def _plot_2d(subplots, res, fams, s3):
    """Per family: the reduced model's lowest frequency on every point beside the worst error on the FE points.

    Both panels of a row show the same extent (the whole grid's cells, in the axes' own scales): the FE
    sub-grid stops short of the grid's end when K does not divide it, and its panel used to end there.
    """
    d = res.definition
    xv, yv = axis_values(res, 0), axis_values(res, 1)   # drawn as y and x
    logy, logx = is_log_spaced(xv, axis_spec(res, 0)), is_log_spaced(yv, axis_spec(res, 1))
    ex, ey = fe_axes(res)[:2]
    sl = slice_2d(d.shape, s3)
    fe = res.dataset["fe"].values[sl]
    fig, axes = subplots(len(fams), 2, figsize=(10, 3.6 * len(fams)), squeeze=False)
    for row, (f, (e, _, _)) in zip(axes, fams.items()):
        m = row[0].pcolormesh(cell_edges(yv, logx), cell_edges(xv, logy), lowest_of_family(res, sl, f))
        cb = fig.colorbar(m, ax=row[0], label="lowest frequency [Hz]")
        cb.formatter.set_useOffset(False)
        row[0].set_title(f"reduced: lowest {f} mode")
        sub, es = e[sl][np.ix_(ex, ey)], e[sl]
        lim = _error_limits(es)
        m = row[1].pcolormesh(cell_edges(yv[ey], logx), cell_edges(xv[ex], logy), sub, cmap="magma_r",
                              vmin=lim[0], vmax=lim[1])
        if not np.isfinite(es).any():
            row[1].text(0.5, 0.5, "no FE point in this slice", ha="center", va="center", transform=row[1].transAxes)
        cb = fig.colorbar(m, ax=row[1], label="|error| [%]")
        cb.formatter.set_useOffset(False)
        extra = np.isfinite(es)
        extra[np.ix_(ex, ey)] = False  # adaptive FE points off the regular sub-grid: drawn as dots
        ii, jj = np.nonzero(extra)
        if len(ii):
            row[1].scatter(yv[jj], xv[ii], c=es[ii, jj], cmap="magma_r", vmin=lim[0], vmax=lim[1], s=60,
                           edgecolors="c", label="adaptive FE points")
        if len(ex) > 1 and len(ey) > 1 and np.isfinite(sub).sum() > 3 and np.nanmin(sub) < res.tol_pct < np.nanmax(sub):
            for ax in row:  # the tolerance contour on both: where the cheap map stops being trustworthy
                ax.contour(yv[ey], xv[ex], sub, levels=[res.tol_pct], colors="c", linewidths=2)
        ii, jj = np.nonzero(fe)
        row[0].plot(yv[jj], xv[ii], "w.", ms=4, label="FE points")
        row[1].set_title(f"{f}: worst |reduced - FE| / FE, contour {res.tol_pct:g} %")
        for ax in row:
            _grid_axes(ax, d, (yv, logx), (xv, logy))
    extra = f", {d.dims[2]} = {_g(axis_values(res, 2)[s3])}" if len(d.dims) > 2 else ""
    fig.suptitle(f"trust map: {res.case.name}, system {res.system}{extra}")
    tight_layout(fig)
    declutter_ticks(fig)
    return fig


def _grid_axes(ax, d, x, y):
    """A 2-D panel's scales, labels (with units) and extent: the whole grid's cells, the same on every panel."""
    for (values, log), set_scale, set_lim, set_label, dim in (
            (x, ax.set_xscale, ax.set_xlim, ax.set_xlabel, d.dims[1]),
            (y, ax.set_yscale, ax.set_ylim, ax.set_ylabel, d.dims[0])):
        if log:
            set_scale("log")
        edges = cell_edges(values, log)
        set_lim(edges[0], edges[-1])
        set_label(axis_label(dim))
    no_offset(ax)


def _plot_sampled(subplots, res, fams):
    d = res.definition
    fig, axes = subplots(1, len(d.sampled), figsize=(5 * len(d.sampled), 4), squeeze=False)
    for ax, prm in zip(axes[0], d.sampled):
        x = np.asarray(res.dataset[prm.dim].values)
        for c, (f, (e, _, _)) in enumerate(fams.items()):
            e2 = e.reshape(len(x), -1)  # one column per combination of the grid dimensions (e.g. speeds)
            for j in range(e2.shape[1]):
                k = np.isfinite(e2[:, j])
                ax.plot(x[k], e2[k, j], "osd^v<>"[j % 7], color=f"C{c}", label=f if j == 0 else None, alpha=0.7)
        ax.axhline(res.tol_pct, ls="--", c="k", lw=1)
        ax.set_xlabel(axis_label(prm.key))  # a sampled design is uniform in value: a linear axis
        ax.set_ylabel("worst |error| [%]")
        no_offset(ax)
    axes[0][0].legend(fontsize=8)
    tight_layout(fig)
    declutter_ticks(fig)
    return fig


def _cell(v, fmt: str) -> str:
    if isinstance(v, float) and not math.isfinite(v):
        return "-"
    return format(v, fmt)


def _html(res, pngs) -> str:
    words = "".join(f"<li>{html.escape(s)}</li>" for s in answer(res))
    imgs = "".join(f'<p><a href="{html.escape(p.name)}"><img src="{html.escape(p.name)}" style="max-width:100%">'
                   "</a></p>" for p in pngs)
    head, live = trust_html(res)
    d = res.definition
    rows = "".join(f"<tr><td>{html.escape(p.key)}</td><td>{html.escape(p.spec)}</td></tr>" for p in d.params)
    fails = "".join(f"<li>point {p.flat} ({html.escape(p.describe())}): {html.escape(m)}</li>"
                    for p, m in res.failed())
    fe_rows = []
    for p in res.points:  # the FE points, the evidence behind the map (first 300)
        r = res.records[p.flat]
        if r["fe"] and len(fe_rows) < 300:
            cells = [html.escape(p.describe())] + [_cell(r[k], f) for k, f in (
                ("max_abs_error_pct", ".3g"), ("min_mac", ".4f"), ("n_unpaired_reduced", "d"),
                ("n_unpaired_fem", "d"))]
            fe_rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    table = ("<h2>FE points</h2><table border=1 cellpadding=3><tr><th>point</th><th>worst |error| %</th>"
             "<th>lowest MAC</th><th>reduced unpaired</th><th>FE unpaired</th></tr>" + "".join(fe_rows)
             + "</table>") if fe_rows else ""
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>diskxval sweep: {html.escape(res.case.name)}"
            f"</title>{head}</head><body style='font-family:sans-serif;max-width:1100px'>"
            f"<h1>Trust map: {html.escape(res.case.name)}, system {html.escape(res.system)}</h1>"
            f"<h2>Answer</h2><ul>{words}</ul>"
            f"<h2>Sweep</h2><table border=1 cellpadding=3><tr><th>parameter</th><th>spec</th></tr>{rows}</table>"
            f"<p>FE: {html.escape(d.fe)}; {len(res.points)} points; tolerance {res.tol_pct:g} %; "
            f"store <code>sweep.zarr</code>, summary <code>sweep.json</code>.</p>{live}{imgs}{table}"
            + (f"<h2>Failed points</h2><ul>{fails}</ul>" if fails else "") + "</body></html>\n")
