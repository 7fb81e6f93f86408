"""Matplotlib figures without pyplot: no backend switched, no global figure list, nothing to close.

``matplotlib.use("Agg")`` in a library switches the caller's backend (a notebook's inline or widget
backend, a GUI session's), and ``pyplot`` figures live in pyplot's global list until closed.  A
:class:`matplotlib.figure.Figure` with its own Agg canvas needs neither: it draws and saves like a
pyplot figure under Agg (same size, dpi and pixels) and is freed with its last reference.

Example
-------
>>> fig, ax = subplots(figsize=(2, 1), dpi=50)
>>> ax.plot([0, 1], [0, 1])[0].get_xydata().shape, fig.canvas.get_width_height()
((2, 2), (100, 50))
"""
from __future__ import annotations


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, dpi=None, **kwargs):
    """``pyplot.subplots`` without pyplot: a new Figure on an Agg canvas and its axes.

    Parameters
    ----------
    nrows, ncols : int
    figsize : (float, float), optional
        Inches; default ``rcParams["figure.figsize"]``, as pyplot.
    dpi : float, optional
        Default ``rcParams["figure.dpi"]``, as pyplot.
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``squeeze``, ...).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : Axes or array of Axes
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)  # draws, measures text (tight_layout) and saves PNG as the Agg backend does
    return fig, fig.subplots(nrows, ncols, **kwargs)


def tight_layout(fig, **kwargs) -> None:
    """``fig.tight_layout(**kwargs)``'s subplot parameters, and no layout engine left on the figure.

    ``Figure.tight_layout`` leaves a placeholder layout engine behind, and ``savefig`` draws a figure that has one
    twice (the first time only to lay it out, which the fixed parameters make a repetition): matplotlib's
    :class:`~matplotlib.layout_engine.TightLayoutEngine` run once gives the same parameters, so the same pixels
    from one draw (the convergence figures: 0.33 s less for five, docs/validate.md, Benchmark).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    **kwargs
        ``pad``, ``h_pad``, ``w_pad``, ``rect``, as :meth:`matplotlib.figure.Figure.tight_layout`.

    Example
    -------
    >>> fig, ax = subplots(figsize=(2, 1), dpi=50)
    >>> tight_layout(fig, rect=(0, 0.1, 1, 1)); fig.get_layout_engine() is None
    True
    """
    from matplotlib.layout_engine import TightLayoutEngine
    TightLayoutEngine(**kwargs).execute(fig)
