"""The Campbell figure: branches over speed beside their decay rates (Agg backend, written atomically).

Left: frequency ``|f|`` of each tracked branch (this model solid, another dashed), coloured by
the dominant part at each speed, so a veering shows as a colour exchange; veerings circled,
crossings ``x``, ambiguous intervals shaded grey-red, instability zones shaded orange, critical
speeds as red diamonds, excitation orders dotted, exact curves (if given) black dots.  Right: the
decay rate ``-Re(lambda)`` of the same branches (negative = growing; round-off shown as 0).
Branch labels are written at the right end of the branches and spread vertically so that no two
overlap (a leader line joins a moved label to its branch end).
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from diskxval.io import atomic_path

PART_COLORS = {"disk": "tab:blue", "rocking": "tab:orange", "axial": "tab:green", "baseplate": "tab:red"}
LABEL_FONT = 6        #: points
LABEL_SPACING = 1.25  #: minimum vertical distance between two labels, in label heights


def spread_labels(y, lo: float, hi: float, gap: float) -> np.ndarray:
    """Positions as close as possible to ``y`` with neighbours at least ``gap`` apart, inside ``[lo, hi]``.

    Sorted order is kept; a forward pass pushes labels up, a backward pass pushes them down from
    the top, then each run is centred on its targets where there is room (the classic "label
    de-overlap" sweep).

    Parameters
    ----------
    y : array_like
        Wanted positions.
    lo, hi : float
        Axis limits.
    gap : float
        Smallest spacing.

    Returns
    -------
    ndarray
        Positions in the order of ``y``.

    Example
    -------
    >>> spread_labels([1.0, 1.1, 5.0], 0.0, 10.0, 1.0).round(2).tolist()
    [0.55, 1.55, 5.0]
    """
    y = np.asarray(y, float)
    order = np.argsort(y, kind="stable")
    t = y[order]
    p = t.copy()
    if len(p) == 0:
        return p
    # clusters of labels closer than gap are placed as blocks centred on their mean target
    blocks = [[i] for i in range(len(p))]
    changed = True
    while changed:
        changed = False
        pos = []
        for blk in blocks:
            centre = np.mean(t[blk])
            start = centre - 0.5 * gap * (len(blk) - 1)
            start = min(max(start, lo), hi - gap * (len(blk) - 1))
            pos.append(start)
        merged = [blocks[0]]
        mpos = [pos[0]]
        for blk, st in zip(blocks[1:], pos[1:]):
            prev_end = mpos[-1] + gap * (len(merged[-1]) - 1)
            if st < prev_end + gap - 1e-12:
                merged[-1] = merged[-1] + blk
                changed = True
                centre = np.mean(t[merged[-1]])
                s = centre - 0.5 * gap * (len(merged[-1]) - 1)
                mpos[-1] = min(max(s, lo), hi - gap * (len(merged[-1]) - 1))
            else:
                merged.append(blk)
                mpos.append(st)
        blocks = merged
    for blk, st in zip(blocks, pos if not changed else mpos):
        for j, i in enumerate(blk):
            p[i] = st + j * gap
    out = np.empty_like(p)
    out[order] = p
    return out


def _end_labels(tr, fmax):
    """(speed, |f|, text) at each branch's last finite point, one per distinct text and end frequency."""
    out = []
    for b in range(tr.n_branches):
        good = np.flatnonzero(np.isfinite(tr.freq[b]))
        if not len(good):
            continue
        k = good[-1]
        f = float(tr.freq[b, k])
        if fmax is not None and f > fmax:
            continue
        text = tr.labels[b][k]
        if any(t == text and abs(f - g) < 1e-3 * max(f, 1.0) for _, g, t in out):
            continue  # a degenerate pair ends at one point with one label
        out.append((float(tr.speeds[k]), f, text))
    return out


def plot_campbell(tr, path, other=None, fmax: float | None = None, title: str | None = None,
                  orders: Sequence[float] = (), critical: Sequence[tuple] = (), branch_labels: bool = False,
                  zones: Sequence[tuple] = (), exact: Sequence[tuple] = ()) -> Path:
    """Draw the Campbell figure of ``tr`` (and ``other``) into ``path``.

    Parameters
    ----------
    tr : compare.tracking.Tracked
        Drawn solid; its branch labels are written when ``branch_labels``.
    path : str or Path
        Image file (format from the suffix), written atomically.
    other : Tracked, optional
        Second model drawn dashed.
    fmax : float, optional
        Upper frequency limit [Hz].
    title : str, optional
    orders : sequence of float
        Excitation orders ``k`` drawn as ``f = k rpm / 60`` (labelled ``kX``).
    critical : sequence of (speed_rpm, freq_hz, text)
        Critical speeds (red diamonds).
    branch_labels : bool
        Label this model's branches at their right ends, without overlaps.
    zones : sequence of (speed_from, speed_to, text)
        Instability zones (shaded on both panels).
    exact : sequence of (speeds_rpm, freqs_hz, text)
        Reference curves (black dots).

    Returns
    -------
    Path

    Example
    -------
    >>> plot_campbell(tr, "campbell.png", fmax=1200, orders=(1,), branch_labels=True)  # doctest: +SKIP
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(11.0, 5.8))
    FigureCanvasAgg(fig)
    gs = fig.add_gridspec(1, 2, width_ratios=(3.2, 1.0), wspace=0.42)
    ax, axd = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
    handles = []
    for t, ls, alpha in ((tr, "-", 1.0), (other, "--", 0.8)):
        if t is None:
            continue
        _draw_branches(ax, axd, t, ls, alpha)
        for v in t.veerings:
            ax.plot([v.speed_rpm], [v.freq_hz], "o", mfc="none", mec="k", ms=12)
        for c in t.crossings:
            ax.plot([c.speed_rpm], [c.freq_hz], "x", color="0.3", ms=6)
        for a in t.ambiguous:
            ax.axvspan(a.speed_from, a.speed_to, color="red", alpha=0.08, lw=0)
        handles.append(Line2D([], [], color="k", ls=ls, label=t.model))
    for s0, s1, text in zones:
        for a in (ax, axd):
            a.axvspan(s0, s1, color="orange", alpha=0.18, lw=0)
        ax.annotate(text, (0.5 * (s0 + s1), 0.98), xycoords=("data", "axes fraction"), fontsize=6, color="darkorange",
                    ha="center", va="top", rotation=90)
    s_end = np.array([tr.speeds[0], tr.speeds[-1]])
    order_ends = []
    for k in orders:
        if k == 0:
            continue
        ax.plot(s_end, k * s_end / 60.0, ":", color="0.5", lw=0.8)
        f_end = k * s_end[1] / 60.0
        if fmax is None or f_end <= fmax:
            order_ends.append((float(s_end[1]), float(f_end), f"{k:g}X"))   # spread with the branch labels
        else:  # the line leaves through the top: label it there
            ax.annotate(f"{k:g}X", (60.0 * fmax / k, fmax), fontsize=6, color="0.4", xytext=(-2, -2),
                        textcoords="offset points", ha="right", va="top")
    for s, f, text in exact:
        ax.plot(s, f, ".", color="k", ms=2.5)
    if len(exact):
        handles.append(Line2D([], [], color="k", marker=".", ls="none", label="exact"))
    for rpm, f, text in critical:
        ax.plot([rpm], [f], "D", color="crimson", ms=5)
    if fmax is not None:
        ax.set_ylim(0, fmax)
    ax.set_xlim(tr.speeds[0], tr.speeds[-1])
    _write_labels(fig, ax, tr if branch_labels else None, fmax, order_ends)
    _critical_labels(fig, ax, critical)
    used = {p for t in (tr, other) if t is not None for b in range(t.n_branches) for p in t.branch_part(b)}
    handles += [Line2D([], [], color=c, label=p) for p, c in PART_COLORS.items() if p in used]
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("frequency |f| [Hz]")
    ax.set_title(title or f"Campbell diagram, system {tr.system}", fontsize=10)
    ax.grid(alpha=0.3)
    span = max([1.0] + [float(np.nanmax(np.abs(_decay(t)))) for t in (tr, other) if t is not None
                        and np.any(np.isfinite(_decay(t)))])
    axd.set_ylim(-1.05 * span, 1.05 * span)
    axd.axhline(0.0, color="k", lw=0.6)
    axd.set_xlabel("speed [rpm]")
    axd.yaxis.tick_right()
    axd.yaxis.set_label_position("right")
    axd.set_ylabel("decay rate -Re(lambda) [1/s]")
    axd.set_title("stability (below 0: growing)", fontsize=9)
    axd.grid(alpha=0.3)
    fig.subplots_adjust(left=0.07, right=0.92, bottom=0.1, top=0.92)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    return Path(path)


def _decay(t) -> np.ndarray:
    """Decay rates with round-off (below 1e-9 |lambda|) shown as exactly 0."""
    d = t.decay_rate
    return np.where(np.abs(d) <= 1e-9 * 2 * np.pi * np.abs(t.freq), 0.0, d)


def _draw_branches(ax, axd, t, ls, alpha):
    """One line segment per run of constant dominant part (left) and the decay rates (right)."""
    for b in range(t.n_branches):
        parts = t.branch_part(b)
        k0 = 0
        for k in range(1, len(t.speeds) + 1):
            if k == len(t.speeds) or parts[k] != parts[k0]:
                sl = slice(k0, min(k + 1, len(t.speeds)))
                colour = PART_COLORS.get(parts[k0], "gray")
                ax.plot(t.speeds[sl], t.freq[b, sl], ls, color=colour, lw=1.3, alpha=alpha)
                axd.plot(t.speeds[sl], _decay(t)[b, sl], ls, color=colour, lw=1.0, alpha=alpha)
                k0 = k


def _critical_labels(fig, ax, critical) -> None:
    """Vertical critical-speed labels, spread along the speed axis so that none overlaps another.

    Critical speeds a few hundred rpm apart (a cos/sin pair split by the mesh, two families meeting 0 Hz
    close together) printed their labels on top of each other; each label now stands at least a label
    height from the next, joined to its diamond by a leader line where it had to move.
    """
    if not critical:
        return
    lo, hi = ax.get_xlim()
    width_pt = ax.get_window_extent().width * 72.0 / fig.dpi
    gap = LABEL_SPACING * LABEL_FONT * (hi - lo) / max(width_pt, 1.0)
    xs = spread_labels([rpm for rpm, _, _ in critical], lo + 0.5 * gap, hi - 0.5 * gap, gap)
    y0, y1 = ax.get_ylim()
    height_pt = ax.get_window_extent().height * 72.0 / fig.dpi
    lift = 8.0 * (y1 - y0) / max(height_pt, 1.0)   # 8 pt above the diamond
    for (rpm, f, text), x in zip(critical, xs):
        ax.annotate(text, xy=(rpm, f), xytext=(x, f + lift), textcoords="data", fontsize=LABEL_FONT,
                    color="crimson", rotation=90, ha="center", va="bottom", annotation_clip=False,
                    arrowprops=dict(arrowstyle="-", lw=0.4, color="crimson") if abs(x - rpm) > 0.3 * gap else None)


def _write_labels(fig, ax, tr, fmax, extra=()):
    """Branch-end and order labels spread so that none overlaps another (in points, from the axis height)."""
    ends = (_end_labels(tr, fmax) if tr is not None else []) + list(extra)
    if not ends:
        return
    lo, hi = ax.get_ylim()
    height_pt = ax.get_window_extent().height * 72.0 / fig.dpi
    gap = LABEL_SPACING * LABEL_FONT * (hi - lo) / max(height_pt, 1.0)
    ys = spread_labels([f for _, f, _ in ends], lo + 0.5 * gap, hi - 0.5 * gap, gap)
    x_text = ax.get_xlim()[1]
    for (s, f, text), y in zip(ends, ys):
        grey = text.endswith("X") and not text.startswith("(")
        ax.annotate(text, xy=(s, f), xytext=(x_text, y), textcoords="data", fontsize=LABEL_FONT, va="center",
                    ha="left", annotation_clip=False, color="0.4" if grey else "k",
                    arrowprops=dict(arrowstyle="-", lw=0.4, color="0.5") if abs(y - f) > 0.3 * gap else None)
