"""The trust map's interactive figures (plotly), drawn from the sweep's dataset: nothing is solved again.

* 1-D sweep: the worst |error| per family over the parameter (the tolerance dashed) above the lowest MAC;
* 2-D sweep (and each picture of a third dimension, as the PNGs): per family, the FE points coloured by the
  worst |error| (outlined where it passes the tolerance), the reduced model's lowest frequency of the family
  at every point beside it as grey dots;
* sampled designs: the worst |error| of each family against each sampled parameter.

A point's hover names the family, the parameter values, the worst |error| and the mode it is at (label and
whirl), the lowest MAC and the reduced modes without an FE partner.  Axes carry the parameters' units and a
log-spaced parameter gets a log axis (:mod:`workflows.sweep.trustmap_axes`, as the PNGs); every 2-D figure
spans the whole grid.  Div ids are fixed (``trust-...``) so a page is the same for the same store.

Example
-------
>>> import numpy as np
>>> worst_labels(np.array([[5.0, -9.0]]), np.array([["(0,1) disk forward", "(0,2) disk backward"]]),
...              np.array([[True, True]])).tolist()
['(0,2) disk backward']
"""
from __future__ import annotations

import numpy as np

from ..report_interactive import figure_div, plotly_script, whirl_of
from .trustmap_axes import (MAX_SLICES, axis_label, axis_spec, axis_values, cell_edges, is_log_spaced,
                            lowest_of_family, slice_2d)

COLORS = {"disk": "#1f77b4", "rocking": "#ff7f0e", "axial": "#2ca02c", "baseplate": "#d62728"}
MAX_TICKS = 7  #: tick labels on a log axis, at most
HOVER = ("<b>%{customdata[0]}</b> family at %{customdata[1]}<br>worst |error| %{customdata[2]} at "
         "%{customdata[3]} (whirl: %{customdata[4]})<br>lowest MAC %{customdata[5]}<br>"
         "reduced modes without an FE partner: %{customdata[6]}<extra></extra>")


def worst_labels(err, labels, mask) -> np.ndarray:
    """Per point (all but the last axis), the label of the masked mode with the largest ``|err|`` (``""``: none).

    Parameters
    ----------
    err : ndarray, shape (..., modes)
        Signed errors [%].
    labels : ndarray of str, same shape
    mask : ndarray of bool, same shape
        The modes that count (the family's in-band, paired modes).

    Returns
    -------
    ndarray of str, shape (...)

    Example
    -------
    >>> worst_labels(np.array([[1.0, 2.0]]), np.array([["a", "b"]]), np.array([[False, False]])).tolist()
    ['']
    """
    score = np.where(mask & np.isfinite(err), np.abs(err), -1.0)
    k = np.argmax(score, axis=-1)
    got = np.take_along_axis(labels.astype(str), k[..., None], axis=-1)[..., 0]
    return np.where(np.take_along_axis(score, k[..., None], axis=-1)[..., 0] >= 0, got, "")


def _family_labels(res) -> dict:
    """``{family: worst-mode label on the grid}`` from the dataset (the mode :meth:`family_errors` took)."""
    ds = res.dataset
    part = ds["reduced_part"].values.astype(str)
    mask = ds["in_band"].values & ds["paired"].values
    return {f: worst_labels(ds["error_pct"].values, ds["reduced_label"].values, mask & (part == f))
            for f in res.family_errors()}


def _num(v, fmt: str) -> str:
    return "-" if v is None or not np.isfinite(v) else format(float(v), fmt)


def _custom(f, where, e, lab, mac, un) -> list:
    return [f, where, _num(e, ".3g") + " %", lab or "-", whirl_of(lab) if lab else "-", _num(mac, ".5f"),
            "-" if un < 0 else str(int(un))]


def _axis(values, spec: str, key: str, edges: bool = False) -> dict:
    """A plotly axis for a parameter: its label with units, log when log-spaced, the grid's whole extent."""
    log = is_log_spaced(values, spec)
    out = {"title": axis_label(key), "type": "log" if log else "linear", "exponentformat": "power"}
    if log:  # ticks at the sweep's own values (plotly labels every minor tick of a log axis under a decade)
        v = np.unique(np.asarray(values, float))
        v = v[::max(1, int(np.ceil(len(v) / MAX_TICKS)))]
        out.update(tickvals=v.tolist(), ticktext=[f"{x:.3g}" for x in v])
    if edges:
        e = cell_edges(np.sort(np.asarray(values, float)), log)
        out["range"] = [float(np.log10(e[0])), float(np.log10(e[-1]))] if log else [float(e[0]), float(e[-1])]
    return out


def _figure_1d(go, res, fams, labels):
    from plotly.subplots import make_subplots
    x, key = axis_values(res, 0), res.definition.dims[0]
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08)
    for f, (e, mac, un) in fams.items():
        k = np.flatnonzero(np.isfinite(e))
        custom = [_custom(f, f"{key} = {x[i]:.4g}", e[i], labels[f][i], mac[i], un[i]) for i in k]
        for row, y in ((1, e), (2, mac)):
            fig.add_trace(go.Scatter(x=x[k].tolist(), y=y[k].tolist(), mode="lines+markers", name=f, legendgroup=f,
                                     showlegend=row == 1, line=dict(color=COLORS.get(f)), customdata=custom,
                                     hovertemplate=HOVER), row=row, col=1)
    fig.add_hline(y=res.tol_pct, line=dict(dash="dash", color="black", width=1), row=1, col=1,
                  annotation_text=f"tolerance {res.tol_pct:g} %", annotation_position="top left")
    ax = _axis(x, axis_spec(res, 0), key)
    fig.update_xaxes(**ax, row=2, col=1)
    fig.update_xaxes(**{k: v for k, v in ax.items() if k != "title"}, row=1, col=1)
    fig.update_yaxes(title="worst |reduced - FE| / FE [%]", row=1, col=1)
    fig.update_yaxes(title="lowest MAC [-]", exponentformat="none", row=2, col=1)  # plotly has no offset notation
    fig.update_layout(title=f"trust map: {res.case.name}, system {res.system}")
    return fig


def _figure_2d(go, res, f, e, mac, un, labels, s3):
    d = res.definition
    xv, yv = axis_values(res, 0), axis_values(res, 1)   # drawn as y and x, as the PNGs
    sl = slice_2d(d.shape, s3)
    e, mac, un, lab = e[sl], mac[sl], un[sl], labels[f][sl]
    ii, jj = np.nonzero(np.isfinite(e))
    custom = [_custom(f, f"{d.dims[0]} = {xv[i]:.4g}, {d.dims[1]} = {yv[j]:.4g}", e[i, j], lab[i, j], mac[i, j],
                      un[i, j]) for i, j in zip(ii, jj)]
    bad = [bool(e[i, j] > res.tol_pct or un[i, j] > 0) for i, j in zip(ii, jj)]
    low = lowest_of_family(res, sl, f)
    gi, gj = np.nonzero(np.isfinite(low))
    fig = go.Figure()
    fig.add_trace(go.Scatter(
        x=yv[gj].tolist(), y=xv[gi].tolist(), mode="markers", name=f"reduced: lowest {f} mode",
        marker=dict(size=5, color="#aaaaaa"), customdata=[[f"{low[i, j]:.1f}"] for i, j in zip(gi, gj)],
        hovertemplate=f"reduced, lowest {f} mode: %{{customdata[0]}} Hz<extra></extra>"))
    fig.add_trace(go.Scatter(
        x=yv[jj].tolist(), y=xv[ii].tolist(), mode="markers", name=f"FE points: worst |error| of {f}",
        marker=dict(symbol="square", size=16, color=e[ii, jj].tolist(), colorscale="Magma", reversescale=True,
                    colorbar=dict(title="|error| [%]", exponentformat="power"),
                    line=dict(color=["cyan" if b else "rgba(0,0,0,0)" for b in bad], width=3)),
        customdata=custom, hovertemplate=HOVER))
    extra = f", {d.dims[2]} = {axis_values(res, 2)[s3]:.4g}" if len(d.dims) > 2 else ""
    fig.update_layout(title=f"{f}: worst |reduced - FE| / FE on the FE points (cyan outline: above "
                            f"{res.tol_pct:g} % or unpaired){extra}",
                      xaxis=_axis(yv, axis_spec(res, 1), d.dims[1], edges=True),
                      yaxis=_axis(xv, axis_spec(res, 0), d.dims[0], edges=True))
    return fig


def _figures_sampled(go, res, fams, labels):
    out = []
    for prm in res.definition.sampled:
        x = np.asarray(res.dataset[prm.dim].values, float)
        fig = go.Figure()
        for f, (e, mac, un) in fams.items():
            e2, m2, u2 = (a.reshape(len(x), -1) for a in (e, mac, un))
            l2 = labels[f].reshape(len(x), -1)
            for j in range(e2.shape[1]):   # one trace per combination of the grid dimensions
                k = np.flatnonzero(np.isfinite(e2[:, j]))
                custom = [_custom(f, f"{prm.key} = {x[i]:.4g}", e2[i, j], l2[i, j], m2[i, j], u2[i, j]) for i in k]
                fig.add_trace(go.Scatter(x=x[k].tolist(), y=e2[k, j].tolist(), mode="markers", name=f, legendgroup=f,
                                         showlegend=j == 0, marker=dict(color=COLORS.get(f)), customdata=custom,
                                         hovertemplate=HOVER))
        fig.add_hline(y=res.tol_pct, line=dict(dash="dash", color="black", width=1))
        fig.update_layout(xaxis=dict(title=axis_label(prm.key)), yaxis=dict(title="worst |error| [%]"))
        out.append((f"trust-sampled-{len(out)}", fig))
    return out


def trust_figures(res) -> list:
    """``[(div id, plotly Figure)]`` of the trust map of a :class:`~workflows.sweep.result.SweepResult`.

    Returns
    -------
    list
        Empty when no family was judged (no FE point).

    Example
    -------
    >>> [div_id for div_id, _ in trust_figures(res)]     # doctest: +SKIP
    ['trust-2d-0-disk', 'trust-2d-0-axial']
    """
    import plotly.graph_objects as go
    fams = res.family_errors()
    if not fams:
        return []
    labels = _family_labels(res)
    d = res.definition
    if d.sampled:
        figs = _figures_sampled(go, res, fams, labels)
    elif len(d.dims) == 1:
        figs = [("trust-1d", _figure_1d(go, res, fams, labels))]
    else:
        n3 = d.shape[2] if len(d.shape) > 2 else 1
        figs = [(f"trust-2d-{s3}-{f}", _figure_2d(go, res, f, e, mac, un, labels, s3))
                for s3 in range(min(n3, MAX_SLICES)) for f, (e, mac, un) in fams.items()]
    for _, fig in figs:
        fig.update_layout(template="plotly_white", hovermode="closest", height=520,
                          margin=dict(l=70, r=20, t=60, b=60), font=dict(size=11),
                          legend=dict(orientation="h", yanchor="top", y=-0.14, x=0))  # clear of the colour bar
    return figs


def trust_html(res) -> tuple:
    """``(head, body)`` HTML of the interactive trust map: plotly.js for the page's ``<head>`` (empty when
    there is no figure) and the figures' divs.

    Example
    -------
    >>> head, body = trust_html(res); 'id="trust-1d"' in body   # doctest: +SKIP
    True
    """
    figs = trust_figures(res)
    if not figs:
        return "", ""
    body = "".join(figure_div(fig, div_id, height_px=520) for div_id, fig in figs)
    return plotly_script(), ("<h2>Interactive</h2><p>Hover a point for its family, worst |error| and the mode it "
                             "is at (label, whirl), lowest MAC and unpaired modes; click a legend entry to hide "
                             "or show its trace.</p>" + body)
