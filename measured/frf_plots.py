"""Pictures of a hammer test: the stability diagram of its identification and the Bode overlay with the models.

Figures are :class:`matplotlib.figure.Figure` on their own Agg canvas (no pyplot: the caller's backend and figure
list are left alone, as ``workflows.figure_agg`` does for the commands), saved whole or not at all.

Example
-------
>>> fig = _figure(1, 1, (2, 1))[0]
>>> fig.canvas.get_width_height()
(200, 100)
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path


def _figure(nrows, ncols, size, **kw):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=size, dpi=100)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **kw)


def save_png(fig, path) -> Path:
    """Write ``fig`` as PNG atomically (no timestamp in the metadata: the same figure gives the same bytes)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", metadata={"Software": None})
    return Path(path)


def stability_figure(ident):
    """The stability diagram: every pole in the band per model order (grey dots), the stable ones (blue crosses),
    the chosen ones circled (red) and named by frequency, the sum of the FRFs' magnitudes on a second axis.

    Parameters
    ----------
    ident : measured.frf_ident.Identification

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _figure(1, 1, (10, 5.5))
    st = ident.pole_stable
    ax.plot(ident.pole_hz[~st], ident.pole_order[~st], ".", ms=2.5, color="0.65", label="pole (not stable)")
    ax.plot(ident.pole_hz[st], ident.pole_order[st], "+", ms=5, mew=1, color="C0",
            label=f"stable (df/f < {ident.settings.freq_tol:g}, dzeta/zeta < {ident.settings.damping_tol:g})")
    sel = ident.selected
    ax.plot(ident.pole_hz[sel], ident.pole_order[sel], "o", ms=11, mfc="none", mew=1.5, color="C3",
            label="chosen (one per mode)")
    for k, j in enumerate(sel):
        ax.annotate(f"{ident.frequency_hz[k]:.1f} Hz\n{100 * ident.damping_ratio[k]:.2f} %",
                    (ident.pole_hz[j], ident.pole_order[j]), xytext=(4, 8), textcoords="offset points", fontsize=6,
                    color="C3")
    ax.set_xlim(*ident.band_hz)
    ax.set_ylim(0, 2 * ident.settings.max_order + 2)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order (denominator degree)")
    ax2 = ax.twinx()
    ax2.semilogy(ident.lines_hz, np.sum(np.abs(ident.measured), axis=0), color="k", lw=0.9, label="sum |H| (test)")
    ax2.semilogy(ident.lines_hz, np.sum(np.abs(ident.synthesised), axis=0), color="C1", lw=0.8, ls="--",
                 label="sum |H| (identified modes + residuals)")
    ax2.set_ylabel(f"sum of |H| over {ident.frf.npoints} points [{_units(ident.frf.kind)}]")
    lines = ax.get_legend_handles_labels()
    more = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="upper left", framealpha=0.85)
    ax.set_title(f"stability diagram, LSCF: {Path(ident.frf.source).name}, {len(sel)} modes chosen", fontsize=9)
    fig.tight_layout()
    return fig


def _units(kind: str) -> str:
    from diskxval.receptance import KINDS
    return KINDS[kind][1]


def overlay_figure(overlay):
    """A Bode overlay per test DOF: magnitude (log) over phase, the test and each model, the FRAC in each title.

    Parameters
    ----------
    overlay : measured.frf_overlay.Overlay

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(overlay.names)
    ncols = min(4, n)
    nrows = math.ceil(n / ncols)
    fig, axes = _figure(2 * nrows, ncols, (3.3 * ncols, 3.6 * nrows), squeeze=False, sharex=True,
                        gridspec_kw={"height_ratios": [2, 1] * nrows})
    fracs = {m: overlay.metrics(m)["frac"] for m in overlay.models}
    f = overlay.lines_hz
    for k, name in enumerate(overlay.names):
        mag, ph = axes[2 * (k // ncols), k % ncols], axes[2 * (k // ncols) + 1, k % ncols]
        mag.semilogy(f, np.abs(overlay.measured[k]), color="k", lw=1.1, label="test")
        ph.plot(f, np.degrees(np.angle(overlay.measured[k])), color="k", lw=0.9)
        for c, (m, H) in enumerate(overlay.models.items()):
            mag.semilogy(f, np.abs(H[k]), color=f"C{c}", lw=0.9, ls="--", label=m)
            ph.plot(f, np.degrees(np.angle(H[k])), color=f"C{c}", lw=0.8, ls="--")
        mag.set_title(f"{name} / {overlay.fixed}: " + ", ".join(f"FRAC {m} {fracs[m][k]:.3f}" for m in fracs),
                      fontsize=7)
        mag.grid(alpha=0.3, which="both")
        ph.grid(alpha=0.3)
        ph.set_ylim(-185, 185)
        if k % ncols == 0:
            mag.set_ylabel(f"|H| [{overlay.units}]", fontsize=7)
            ph.set_ylabel("phase [deg]", fontsize=7)
        if k == 0:
            mag.legend(fontsize=7)
        for a in (mag, ph):
            a.tick_params(labelsize=6)
    for k in range(n, nrows * ncols):      # empty panels of the last row
        axes[2 * (k // ncols), k % ncols].set_visible(False)
        axes[2 * (k // ncols) + 1, k % ncols].set_visible(False)
    for c in range(ncols):
        axes[-1, c].set_xlabel("frequency [Hz]", fontsize=7)
    fig.suptitle(f"{overlay.kind}: test vs models at the test's DOFs; "
                 + "; ".join(f"{m}: {d}" for m, d in overlay.damping.items()), fontsize=8)
    fig.tight_layout()
    return fig
